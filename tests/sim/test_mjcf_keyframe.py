"""`lama mjcf` writes the start state as a keyframe (issue 11, deliverable 9).

The model carries a keyframe START (lama.sim.mjcf.KEY_START): the hand at the
MANIPULATOR's START, the fingers closed on what it holds, the vise's jaws on
what they clamp, every servo's set point there (the grips' inside by their
squeeze).  Loaded with MuJoCo and stepped from that keyframe
(mj_resetDataKeyframe), nothing moves: the held pin does not fall.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from lama.sim import mjcf  # noqa: E402
from lama.sim.physics.constants import CLAMP_FORCE, GRIP_FORCE  # noqa: E402
from lama.units import INCH  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]

#: Simulated time stepped from the keyframe (seconds).
HOLD_TIME = 1.0
#: The most a held or clamped part may move over HOLD_TIME (metres): 10 um,
#: below the 12.7 um clearance of the Inoue insertion the cell starts (a part
#: that moved less still starts where the program believes it is).  Measured
#: (MuJoCo 4.0.1): the Inoue pin 1.6 um, its block 0.3 um; tests/data/start's
#: rods 1.2 and 1.7 um, blocks 0.1 um; the 40 g block of hand-to-vise 3.5 um
#: (the pads' 2 um compliant skin, mjcf.GRIP_SOLIMP, and the hand's servo
#: sagging under the part's weight by weight / HAND_KP).
HOLD_BOUND = 10e-6
#: ... and turn (radians): 1e-4 rad, 1 um across a 10 mm part.
HOLD_TURN = 1e-4
#: Without its squeeze the pin falls: more than 1 mm in HOLD_TIME.
FALL = 1e-3


def write_model(cell: str, tmp_path) -> tuple:
    out = tmp_path / "cell.xml"
    r = subprocess.run([sys.executable, "-m", "lama.cli", "mjcf", cell, "-o", str(out), "--json"], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return mujoco.MjModel.from_xml_path(str(out)), json.loads(r.stdout)


def at_start(md):
    d = mujoco.MjData(md)
    mujoco.mj_resetDataKeyframe(md, d, md.key(mjcf.KEY_START).id)
    mujoco.mj_forward(md, d)
    return d


def poses(md, d, names):
    return {n: (d.xpos[md.body(n).id].copy(), d.xmat[md.body(n).id].reshape(3, 3).copy()) for n in names}


def step(md, d, seconds=HOLD_TIME):
    mujoco.mj_step(md, d, nstep=int(round(seconds / md.opt.timestep)))


def moved(before, after):
    """(distance, turn) of each body between two readings of poses()."""
    out = {}
    for n, (p0, r0) in before.items():
        p1, r1 = after[n]
        turn = np.arccos(np.clip((np.trace(r0.T @ r1) - 1.0) / 2.0, -1.0, 1.0))
        out[n] = (float(np.linalg.norm(p1 - p0)), float(turn))
    return out


def joint(md, d, name):
    return float(d.qpos[md.jnt_qposadr[md.joint(name).id]])


def squeeze_between(md, d, pads, part):
    """The normal force (N) between each pad and ``part``'s geoms."""
    pad_ids = {md.geom(p).id: p for p in pads}
    out = dict.fromkeys(pads, 0.0)
    f = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        g1, g2 = int(c.geom1), int(c.geom2)
        for a, b in ((g1, g2), (g2, g1)):
            if a in pad_ids and mjcf.owner_of(md.geom(b).name) == part:
                mujoco.mj_contactForce(md, d, i, f)
                out[pad_ids[a]] += abs(f[0])
    return out


def test_the_inoue_start_holds_from_its_keyframe(tmp_path):
    md, doc = write_model("examples/inoue/cell.lama", tmp_path)
    assert doc["keyframe"]["name"] == mjcf.KEY_START and doc["keyframe"]["held"] == ["PIN"]
    assert doc["keyframe"]["clamped"] == ["BLOCK"]
    d = at_start(md)
    # the hand at START: X -0.85, Y 0, Z 1.4 in, R pi/2
    for axis, value in (("X", -0.85 * INCH), ("Y", 0.0), ("Z", 1.4 * INCH), ("R", np.pi / 2)):
        assert joint(md, d, axis) == pytest.approx(value, abs=1e-12)
    hand = d.xpos[md.body(mjcf.BODY_HAND).id]
    assert hand == pytest.approx([-0.85 * INCH, 0.0, 1.4 * INCH], abs=1e-12)
    # the fingers on the pin (0.161 in across; its pieces' polygon within 2 um),
    # the jaws on the block (0.75 in across)
    assert 2.0 * joint(md, d, "G1") == pytest.approx(0.161 * INCH, abs=2.5e-6)
    assert 2.0 * joint(md, d, "VG1") == pytest.approx(0.75 * INCH, abs=1e-9)
    before = poses(md, d, ["PIN", "BLOCK", mjcf.BODY_HAND])
    step(md, d)
    for name, (dist, turn) in moved(before, poses(md, d, before)).items():
        assert dist < HOLD_BOUND and turn < HOLD_TURN, (name, dist, turn)
    # held by the squeezes the physical backend starts with
    grip = squeeze_between(md, d, mjcf.FINGERS, "PIN")
    assert all(f == pytest.approx(GRIP_FORCE, rel=0.1) for f in grip.values()), grip
    clamp = squeeze_between(md, d, mjcf.JAWS, "BLOCK")
    assert all(f == pytest.approx(CLAMP_FORCE, rel=0.1) for f in clamp.values()), clamp


def test_without_the_squeeze_the_pin_falls(tmp_path):
    """The check above can fail: the keyframe's fingers set to stay where they
    touch the pin, without squeezing, let it fall."""
    md, _ = write_model("examples/inoue/cell.lama", tmp_path)
    d = at_start(md)
    d.ctrl[md.actuator("G").id] = joint(md, d, "G1")
    before = poses(md, d, ["PIN"])
    step(md, d)
    assert moved(before, poses(md, d, before))["PIN"][0] > FALL
    # and the model's plain start (no keyframe: every set point 0) drops it too
    d = mujoco.MjData(md)
    mujoco.mj_forward(md, d)
    step(md, d)
    assert moved(before, poses(md, d, before))["PIN"][0] > FALL


@pytest.mark.parametrize("cell", ["tests/data/start/cell.lama", "tests/data/start/cell-mm.lama",
                                  "benchmarks/agreement/hand-to-vise.lama"])
def test_held_and_clamped_parts_stay_put_from_the_keyframe(cell, tmp_path):
    md, doc = write_model(cell, tmp_path)
    names = doc["keyframe"]["held"] + doc["keyframe"]["clamped"]
    assert names
    d = at_start(md)
    before = poses(md, d, names)
    step(md, d)
    for name, (dist, turn) in moved(before, poses(md, d, before)).items():
        assert dist < HOLD_BOUND and turn < HOLD_TURN, (name, dist, turn)


def test_the_keyframe_sets_every_servo_and_the_backend_model_keeps_its_start():
    """model_xml with the physical backend's explicit start builds at that start
    (qpos0), as before; the keyframe is written there too, its set points the
    start's."""
    from lama.constraints.placement import build_world
    from lama.read.model import load

    model = load(str(ROOT / "tests/data/start/cell.lama"))
    world, _ = build_world(model.cell, dict(model.parts))
    start = {**mjcf.start_axes(world), "X": 3.01 * INCH}
    md = mujoco.MjModel.from_xml_string(mjcf.model_xml(world, start))
    assert md.nkey == 1 and md.key(mjcf.KEY_START).ctrl.shape == (md.nu,)
    d = mujoco.MjData(md)
    assert joint(md, d, "X") == pytest.approx(3.01 * INCH)
    assert md.key(mjcf.KEY_START).ctrl[md.actuator("X").id] == pytest.approx(3.01 * INCH)
    assert md.key(mjcf.KEY_START).qpos == pytest.approx(md.qpos0)
