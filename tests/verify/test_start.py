"""The one sampler of a trial's start (lama.sim.start): every draw within the
cell's declared bounds, the bounds reached, what follows what, and the same
start for every backend of a seed (issue 9)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lama.cli import example_path
from lama.geometry.frame import Frame
from lama.sim.start import SENSOR_BIAS_FORCE, SENSOR_BIAS_TORQUE, Sampling, draw_start, nominal_start
from lama.units import INCH
from tests._shared import world_from

TILT = math.radians(0.2)
FREE_POSITION, FREE_ANGLE = 0.02 * INCH, math.radians(5.0)


def _cell_text() -> str:
    """The Inoue cell (a pin in the hand, a block in the vise) with a tilt on the
    block's uncertainty and a free cube (with a lid on it) resting on the table."""
    text = example_path("inoue", "cell.lama").read_text()
    text = text.replace("(UNCERTAINTY (POSITION 0.005) (ANGLE (DEGREES 0.5)))",
                        "(UNCERTAINTY (POSITION 0.005) (ANGLE (DEGREES 0.5)) (TILT (DEGREES 0.2)))")
    assert "(TILT (DEGREES 0.2))" in text
    return text + """
(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 0.5) (NAME CUBE-BODY))
(PART CUBE CUBE-BODY)
(OBJECT (TYPE RECT) (X 0.5) (Y 0.5) (Z 0.1) (NAME LID-BODY))
(PART LID LID-BODY)
(PLACE CUBE (AT 6 6 0.25) (UNCERTAINTY (POSITION 0.02) (ANGLE (DEGREES 5)) (TILT (DEGREES 1))))
(PLACE LID (AT 6 6 0.55))
"""


@pytest.fixture(scope="module")
def world():
    w = world_from(_cell_text())
    return w.attach("LID", "CUBE")  # the lid rides on the cube


def _angles(R: np.ndarray) -> tuple[float, float, float]:
    """R = Rz(az) Ry(ay) Rx(ax): (ax, ay, az)."""
    ay = -math.asin(max(-1.0, min(1.0, R[2, 0])))
    return math.atan2(R[2, 1], R[2, 2]), ay, math.atan2(R[1, 0], R[0, 0])


@pytest.fixture(scope="module")
def starts(world):
    return [draw_start(world, seed) for seed in range(1000)]


def test_every_draw_lies_within_its_declared_bound_and_the_bounds_are_reached(world, starts):
    acc = world.manipulator.accuracy
    block_u = world.parts["BLOCK"].uncertainty
    nominal = {n: p.pose for n, p in world.parts.items()}
    hand, bias, cube_d, cube_a, block_d, block_a = [], [], [], [], [], []
    for s in starts:
        hand.append(s.hand_error)
        bias.append(s.sensor_bias)
        # The free cube: x and y within its POSITION, no z, its ANGLE about z, no tilt.
        cube = s.world.parts["CUBE"].pose
        d = cube.translation - nominal["CUBE"].translation
        ax, ay, az = _angles(cube.rotation @ nominal["CUBE"].rotation.T)
        assert d[2] == 0.0 and ax == pytest.approx(0.0, abs=1e-15) and ay == pytest.approx(0.0, abs=1e-15)
        cube_d.append(d[:2])
        cube_a.append(az)
        # The lid rides on the cube: the same rigid motion.
        e = s.part_errors["CUBE"]
        assert np.allclose((e @ nominal["LID"]).translation, s.world.parts["LID"].pose.translation, atol=1e-15)
        # The block in the vise: x, y, z within POSITION, ANGLE about z and TILT about x and y.
        block = s.world.parts["BLOCK"].pose
        block_d.append(block.translation - nominal["BLOCK"].translation)
        block_a.append(_angles(block.rotation @ nominal["BLOCK"].rotation.T))
        # The vise moves with what it clamps; the pin in the hand moves by the hand's offset.
        assert np.allclose(s.world.fixtures["VISE"].pose.matrix(), (s.vise_error @ world.fixtures["VISE"].pose).matrix())
        assert np.allclose(s.world.parts["PIN"].pose.translation - nominal["PIN"].translation, s.hand_error, atol=1e-15)
        for i, axis in enumerate("XYZ"):
            assert s.axes[axis] == pytest.approx(s.commanded[axis] + s.hand_error[i], abs=1e-15)
        assert s.axes["R"] == s.commanded["R"]
    hand, bias = np.array(hand), np.array(bias)
    cube_d, cube_a = np.array(cube_d), np.array(cube_a)
    block_d, block_a = np.array(block_d), np.array(block_a)
    for values, bound in ((hand, acc), (bias[:, :3], SENSOR_BIAS_FORCE), (bias[:, 3:], SENSOR_BIAS_TORQUE),
                          (cube_d, FREE_POSITION), (cube_a, FREE_ANGLE), (block_d, block_u.position),
                          (block_a[:, :2], TILT), (block_a[:, 2], block_u.angle)):
        worst = np.abs(values).max(axis=0)
        assert np.all(worst <= bound * (1 + 1e-12)), (worst, bound)
        # 1000 uniform draws: the largest is within 1 % of the bound, on either side.
        assert np.all(worst >= 0.99 * bound), (worst, bound)
        assert np.all(values.max(axis=0) > 0.9 * bound) and np.all(values.min(axis=0) < -0.9 * bound)


def test_the_same_seed_draws_the_same_start_and_another_seed_another(world):
    a, b, c = draw_start(world, 5), draw_start(world, 5), draw_start(world, 6)
    assert a.hand_error == b.hand_error and a.sensor_bias == b.sensor_bias
    assert a.world.parts["BLOCK"].pose.matrix().tolist() == b.world.parts["BLOCK"].pose.matrix().tolist()
    assert a.noise_generator().uniform() == b.noise_generator().uniform()
    assert a.hand_error != c.hand_error


def test_switched_off_errors_are_not_drawn(world):
    s = draw_start(world, 3, Sampling(uncertainty=False))
    assert not s.part_errors and s.vise_error == Frame.identity()
    assert s.world.parts["CUBE"].pose.matrix().tolist() == world.parts["CUBE"].pose.matrix().tolist()
    assert any(s.hand_error)
    n = nominal_start(world)
    assert n.hand_error == (0.0, 0.0, 0.0) and n.sensor_bias == (0.0,) * 6
    assert dict(n.axes) == dict(n.commanded)
    for name, placed in world.parts.items():
        assert n.world.parts[name].pose.matrix().tolist() == placed.pose.matrix().tolist()
