"""Pose samples for replay (issue 14; lama.sim.protocol's notes, docs/views.md).

On every backend (tests.sim.cell.BACKENDS): sampling changes nothing the
motions do; samples come every period of simulated time from each motion's
start (the first motion's start included) and once at its end; what the hand
holds moves rigidly with it between samples, on the arc of a turn (the
kinematic backend interpolates its axes, not the solids' chords); what the vise
clamps turns with the vise.  The helpers: the quaternion of a rotation, the
stream's grid and its end.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lama.geometry.frame import Frame, rot_y, rot_z
from lama.llama import read_program, run_program
from lama.llama.interpreter import RunOptions
from lama.sim.protocol import PoseSample, SampleStream, quaternion, sample_period

from tests._shared import random_rotation

from .cell import BACKENDS, HOLD_CELL, INCH, world_of

every_backend = pytest.mark.parametrize("make", BACKENDS)

#: Float rounding of summed times (s) and of composed frames (m).
TIME_EPS = 1e-9
EXACT = 1e-9

MOVES = """(UNITS INCH)
(CHANGE Z BY 0.1)
(CHANGE R BY (RADIAN 0.3))
(SIMULT (CHANGE X BY 0.1) (CHANGE Y BY -0.05))
"""


def _run(make, text: str, sampled: bool, rate: float | None = None):
    backend = make(world_of(HOLD_CELL), None)
    samples = []
    options = RunOptions() if rate is None else RunOptions(sample_rate=rate)
    result = run_program(read_program(text, "moves.llama"), backend, options,
                         on_sample=samples.append if sampled else None)
    return backend, result, samples


def _apart(a: Frame, b: Frame) -> float:
    """How far apart two poses put the corners of a 1 in cube about their origin (m)."""
    c = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * (0.5 * INCH)
    return float(np.max(np.linalg.norm(a.apply(c) - b.apply(c), axis=1)))


@every_backend
def test_sampling_changes_nothing_the_motions_do(make):
    plain, r0, none = _run(make, MOVES, sampled=False)
    sampled, r1, samples = _run(make, MOVES, sampled=True)
    assert none == [] and samples
    for a, b in zip(r0.trace, r1.trace, strict=True):
        assert a.result.termination is b.result.termination
        assert a.result.duration == b.result.duration
        assert dict(a.result.displacements) == dict(b.result.displacements)
        assert a.result.forces == b.result.forces
    for name in plain.world.parts:
        assert plain.world.parts[name].pose.is_close(sampled.world.parts[name].pose, 0.0)


@every_backend
def test_samples_come_every_period_from_each_motions_start_and_at_its_end(make):
    backend, result, samples = _run(make, MOVES, sampled=True, rate=100.0)
    period = sample_period(100.0)
    t0 = 0.0
    for i, rec in enumerate(result.trace):
        t1 = t0 + rec.result.duration
        mine = [s for s in samples if s.text == rec.text]
        assert mine[-1].sample.end and mine[-1].time == pytest.approx(t1, abs=TIME_EPS)
        grid = mine[:-1]
        k0 = 0 if i == 0 else 1
        assert [s.time for s in grid] == pytest.approx([t0 + (k0 + k) * period for k in range(len(grid))], abs=TIME_EPS)
        assert grid and grid[-1].time < t1 - TIME_EPS <= grid[-1].time + period
        assert all(s.span == rec.span for s in mine)
        t0 = t1
    # The last sample is where the backend left everything.
    last = samples[-1].sample
    for name, placed in backend.world.parts.items():
        assert _apart(last.poses[name], placed.pose) < EXACT
    # The run over, the backend's sampler is cleared: a motion now records nothing.
    n = len(samples)
    run_program(read_program("(UNITS INCH)\n(CHANGE Z BY 0.05)\n", "more.llama"), backend)
    assert len(samples) == n


@every_backend
def test_what_the_hand_holds_moves_rigidly_with_it_on_the_arc_of_a_turn(make):
    _b, _r, samples = _run(make, MOVES, sampled=True)
    first = samples[0].sample
    grip = first.poses["HAND"].inverse() @ first.poses["HELD"]
    turn = [s.sample for s in samples if "R BY" in s.text]
    assert len(turn) > 5
    # The held part's corners stand 0.5 in and more from the turn's axis: a chord
    # from the turn's start to its end would miss their arc by 0.5 in (1 - cos 0.15),
    # 5.6 mil at mid-turn, far beyond the physical grasp's slip.
    slip = make.promises.grip * 4
    for s in turn:
        assert _apart(s.poses["HAND"] @ grip, s.poses["HELD"]) <= max(slip, EXACT)
    # The hand turns about its own origin by R, at the samples' times.
    r = [math.atan2(s.poses["HAND"].rotation[1][0], s.poses["HAND"].rotation[0][0]) for s in turn]
    assert r == sorted(r) and r[-1] == pytest.approx(0.3, abs=1e-3)  # R started at 0


def test_what_the_vise_clamps_turns_with_it_kinematic():
    make = BACKENDS[0].values[0]
    backend, result, samples = _run(make, "(UNITS INCH)\n(CHANGE VRY BY (RADIAN 0.2))\n", sampled=True)
    assert result.trace[0].result.termination.value == "POSITION"
    first = samples[0].sample
    rel = first.poses["VISE"].inverse() @ first.poses["JAWED"]
    for rec in samples:
        s = rec.sample
        assert _apart(s.poses["VISE"] @ rel, s.poses["JAWED"]) < EXACT
        delta = s.poses["VISE"] @ first.poses["VISE"].inverse()
        assert np.allclose(delta.rotation, rot_y(s.vry), atol=1e-12)
    assert samples[-1].sample.vry == pytest.approx(0.2)
    assert samples[-1].sample.vg == pytest.approx(0.75 * INCH)


def test_a_motion_that_does_not_start_has_one_sample_at_its_start_kinematic():
    make = BACKENDS[0].values[0]
    _b, result, samples = _run(make, "(UNITS INCH)\n(CHANGE Z BY 0.1 WHILE (GFORCE < (NEWTON 1)))\n", sampled=True)
    assert result.trace[0].result.duration == 0.0
    assert [(s.time, s.sample.end) for s in samples] == [(0.0, True)]


def test_a_sample_rate_that_is_not_positive_is_refused():
    for bad in (0.0, -50.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="positive sample rate"):
            RunOptions(sample_rate=bad)


def test_the_quaternion_of_a_rotation_rebuilds_it():
    rng = np.random.default_rng(14)
    rotations = [random_rotation(rng) for _ in range(200)] + [rot_z(math.pi), rot_y(math.pi), np.diag([1.0, -1.0, -1.0])]
    for m in rotations:
        x, y, z, w = quaternion(m)
        assert w >= 0.0 and x * x + y * y + z * z + w * w == pytest.approx(1.0)
        back = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        assert np.allclose(back, m, atol=1e-12)


def test_the_stream_drops_a_grid_sample_on_the_motions_end():
    got = []
    stream = SampleStream(got.append, 0.02)

    def at(t):
        return PoseSample(t, {"HAND": Frame.identity()}, 0.0)

    stream.begin()
    for k in range(3):
        assert stream.next_time == pytest.approx(0.02 * k)
        stream.grid(at(0.02 * k))
    stream.end(at(0.04), 1e-9)  # the grid's 0.04 is the end's: one sample there, the end
    assert [(s.t, s.end) for s in got] == [(0.0, False), (0.02, False), (0.04, True)]
    stream.begin()  # a later motion starts at 1 period: its 0 is the last end
    assert stream.next_time == pytest.approx(0.02)
    with pytest.raises(ValueError):
        SampleStream(got.append, 0.0)
