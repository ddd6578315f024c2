"""The kinematic backend's own model: the world it updates, pushing, compliance
limits, the vise, what it refuses, and its stop-force rule."""

import math
from pathlib import Path

import numpy as np
import pytest

from lama.constraints.placement import build_world
from lama.llama import read_file
from lama.read import loads
from lama.read.relations import read_relation
from lama.read.sexpr import parse
from lama.sim.start import Sampling
from lama.tolerances import OVERLAP_EPS
from lama.verify.trial import Goal, Outcome, Trial, run_trial

from lama.errors import LamaModelError
from lama.llama import LlamaRuntimeError, read_program, run_program
from lama.sim import kinematic as K
from lama.sim.registry import build_backend
from lama.sim.start import nominal_start


def KinematicBackend(world, start):  # noqa: N802 - the backend on the cell exactly as declared
    return build_backend("kinematic", nominal_start(world, start))
from lama.sim.kinematic.compliance import compliant_velocity, jam_wrench, stop_force
from lama.sim.protocol import (
    AxisMotion,
    Forces,
    ForceTest,
    MotionCommand,
    MotionRejected,
    Termination,
)

from .cell import HOLD_CELL, IN_VISE_CELL, INCH, inches, world, world_of

RES = 0.001 * INCH
PREAMBLE = "(SETQ DETECT-CONTACT (OUNCE 4))\n(SETQ GRIP-FORCE (NEWTON 5))\n"


def run(program, **start):
    backend = KinematicBackend(world(), inches(**start))
    return backend, run_program(read_program(PREAMBLE + program, "k.llama"), backend)


def test_a_held_part_moves_with_the_hand_in_the_world_and_falls_to_the_table_where_it_is_released():
    program = """
    (CHANGE Z BY -2.7)
    (MOVE G TO 0 WHILE (GFORCE < GRIP-FORCE))
    (CHANGE Z BY 1)
    (CHANGE Y BY 0.5)
    (CHANGE G BY 0.2)
    (CHANGE Z BY 1)
    """
    b, _ = run(program, Z=3)
    block = b.world.parts["BLOCK"]
    assert block.holder is None and b.held() == ()
    # Let go 1 in up, it falls straight down onto the table (docs/semantics.md 5).
    np.testing.assert_allclose(block.pose.translation, [0.0, 0.5 * INCH, 0.4 * INCH], atol=RES)
    assert world().parts["BLOCK"].pose.translation[2] == pytest.approx(0.4 * INCH)  # the cell itself is unchanged
    b, _ = run(program.rsplit("(CHANGE G", 1)[0], Z=3)
    assert b.held() == ("BLOCK",) and b.world.parts["BLOCK"].holder == "HAND"


def test_closing_off_centre_pushes_the_part_to_the_middle_of_the_grip():
    b, r = run("(CHANGE Z BY -2.7)\n(MOVE G TO 0 WHILE (GFORCE < GRIP-FORCE))", X=0.1, Z=3)
    assert r.trace[1].result.termination is Termination.FORCE
    assert b.position("G") == pytest.approx(1.0 * INCH, abs=RES)
    assert b.world.parts["BLOCK"].pose.translation[0] == pytest.approx(0.1 * INCH, abs=RES)
    assert b.held() == ("BLOCK",)


def test_a_held_part_is_a_rigid_stop_like_the_hand():
    # Carrying the block left into the wall: the fingers, outside the block
    # (0.75 in from the hand's axis), meet the wall first.
    program = "(CHANGE Z BY -2.7)\n(MOVE G TO 0 WHILE (GFORCE < GRIP-FORCE))\n(CHANGE Z BY 0.2)\n(CHANGE X BY -5 WHILE (XFORCE < DETECT-CONTACT))"
    b, r = run(program, Z=3)
    stop = r.trace[-1].result
    assert stop.termination is Termination.FORCE and stop.contacts == ("WALL",)
    assert b.position("X") == pytest.approx(-3.0 * INCH, abs=RES)
    assert b.world.parts["BLOCK"].pose.translation[0] == pytest.approx(-3.0 * INCH, abs=RES)


def test_compliance_does_not_pass_a_face_square_to_the_motion():
    b, r = run("(SETQ EMERGENCY-STOP (NEWTON 6))\n(CHANGE X BY -3 WITH (AND (YFORCE = 0) (ZFORCE = 0)))", X=-2, Z=1, G=0)
    stop = r.trace[0].result
    assert stop.termination is Termination.FORCE and stop.forces.x == pytest.approx(-6.0)
    assert b.position("X") == pytest.approx(-3.25 * INCH, abs=RES)
    assert stop.displacement("Y") == 0.0 and stop.displacement("Z") == 0.0


def test_a_pressing_axis_with_nothing_to_press_seeks_at_its_admittance_and_reads_zero():
    # X's 0.5 in at the guarded speed take 6.35 s; Z, pressing 2 N upward, seeks
    # at the physical backend's admittance (2e-3 (m/s)/N times 2 N less its 0.1 N
    # deadband: 3.8 mm/s) all that time.
    b, r = run("(CHANGE X BY 0.5 WITH (ZFORCE = 2))", X=2, Z=1, G=0)
    seconds = 0.5 * INCH / K.SPEED_GUARDED
    assert b.position("Z") == pytest.approx(1 * INCH + 3.8e-3 * seconds)
    assert r.trace[0].result.forces.z == 0.0
    # A longer press goes at most to the limit.
    b, r = run("(CHANGE X BY 6 WITH (ZFORCE = 2))", X=2, Z=1, G=0)
    assert b.position("Z") == pytest.approx(K.DEFAULT_REACH_Z)


def test_the_vise_clamps_a_part_and_turns_it():
    program = "(SETQ CLAMP (NEWTON 10))\n(MOVE VG TO 0 WHILE (VGFORCE < CLAMP))\n(CHANGE VRY BY (DEGREE 90))"
    b, r = run(program, Z=3)
    clamp, turn = r.trace
    assert clamp.result.termination is Termination.FORCE and clamp.result.forces.vg == pytest.approx(10.0)
    assert b.position("VG") == pytest.approx(0.8 * INCH, abs=RES)
    part = b.world.parts["CLAMPED"]
    assert part.holder == "VISE"
    # Pushed by the nearer jaw to the vise's centre (y = -6 in), where the jaws,
    # closing symmetrically, meet it together; then turned a quarter about the
    # vise's y axis through (0, -6, 1.5) in: its centre, 0.25 in below the axis,
    # swings to 0.25 in toward -x.
    assert turn.result.termination is Termination.POSITION
    np.testing.assert_allclose(part.pose.translation, [-0.25 * INCH, -6.0 * INCH, 1.5 * INCH], atol=RES)
    np.testing.assert_allclose(part.pose.rotation[:, 2], [1.0, 0.0, 0.0], atol=1e-9)
    # Opening the vise lets go.
    b2, _ = run(program + "\n(CHANGE VG BY 0.5)", Z=3)
    assert b2.world.parts["CLAMPED"].holder is None


def test_the_backend_refuses_what_it_cannot_do_before_moving():
    b = KinematicBackend(world(), inches(Z=3))
    with pytest.raises(MotionRejected, match="stay within"):
        b.execute(MotionCommand((AxisMotion("Z", 20 * INCH),), 20.0))
    with pytest.raises(MotionRejected, match="complies along X, Y, Z and R"):
        b.execute(MotionCommand((AxisMotion("Z", -INCH),), 20.0, {"VG": 0.0}))
    with pytest.raises(MotionRejected, match="expected an axis"):
        b.execute(MotionCommand((AxisMotion("RX", 0.1),), 20.0))
    assert b.position("Z") == pytest.approx(3 * INCH)
    # G and VG are clamped to their range instead: the fingers open fully.
    r = b.execute(MotionCommand((AxisMotion("G", 5 * INCH),), 20.0))
    assert r.termination is Termination.POSITION and b.position("G") == pytest.approx(1.5 * INCH)
    # Through the interpreter a refusal is a runtime error at the statement.
    with pytest.raises(LlamaRuntimeError, match=r"LITTLE-ROBOT refused \(CHANGE X BY 20\)"):
        run("(CHANGE X BY 20)", Z=3)


def test_the_hand_must_start_clear_of_the_cell():
    with pytest.raises(LamaModelError, match="into BLOCK"):
        KinematicBackend(world(), inches(Z=0.5, G=0))
    with pytest.raises(LamaModelError, match="start of Z"):
        KinematicBackend(world(), inches(Z=-1))


def test_a_guard_false_at_the_start_stops_the_motion_before_it_moves():
    b, r = run("(CHANGE Z BY -1 WHILE (ZFORCE > 1))", Z=3)
    res = r.trace[0].result
    assert res.termination is Termination.FORCE and res.displacements == {} and res.duration == 0.0


def test_runs_are_deterministic():
    program = "(CHANGE X BY 3 WITH (ZFORCE = 0))\n(CHANGE Z BY -0.5 WHILE (ZFORCE < DETECT-CONTACT))\n(CHANGE R BY 0.3)"
    a, ra = run(program, X=1.5, Z=0.3, G=0)
    b, rb = run(program, X=1.5, Z=0.3, G=0)
    assert a.positions() == b.positions()
    assert [t.result for t in ra.trace] == [t.result for t in rb.trace]


def test_duration_is_travel_over_speed_plus_the_stall_time():
    b, r = run("(CHANGE X BY -2)\n(SETQ EMERGENCY-STOP (NEWTON 1000))\n(CHANGE Z BY -3 WHILE (XFORCE < 1))", X=2, Z=3, G=0)
    free, stall = r.trace
    assert free.result.duration == pytest.approx(2 * INCH / K.SPEED_FREE)  # no force test: the free speed
    assert stall.result.termination is Termination.TIME
    assert stall.result.duration == pytest.approx(2.2 * INCH / K.SPEED_GUARDED + K.STALL_TIME, rel=1e-6)
    assert abs(stall.result.forces.z) == pytest.approx(K.MAX_FORCE)


@pytest.mark.parametrize(
    "guard, coeffs, expected",
    [
        (ForceTest("ZFORCE", "<", 2.0), {"z": -1.0}, 2.0),
        (ForceTest("XFORCE", "<", 2.0), {"x": math.sin(0.3), "z": -math.cos(0.3)}, 2.0 / math.sin(0.3)),
        (ForceTest("ZFORCE", "=", 0.0), {"z": 1.0}, 0.01),  # "while no force": ends just past the tolerance
        (None, {"z": 1.0}, 20.0),  # the emergency stop
        (ForceTest("XFORCE", "<", 2.0), {"z": 1.0}, 20.0),  # a guard on a force that does not rise
    ],
)
def test_the_stop_force_is_the_least_force_at_which_the_motion_ends(guard, coeffs, expected):
    lam, f = stop_force(Forces(), coeffs, guard, {}, 20.0)
    assert lam == pytest.approx(expected, rel=1e-9, abs=1e-9)
    if guard is not None and guard.force == "XFORCE" and "x" in coeffs:
        assert abs(f.x) == pytest.approx(2.0)
    lam, f = stop_force(Forces(), {"z": 1.0}, None, {}, 1000.0)
    assert lam is None and f.z == K.MAX_FORCE


def test_compliance_finds_the_least_velocity_keeping_contacts_open():
    u = np.array([1.0, 0.0, 0.0])
    incline = np.array([-math.sin(0.3), 0.0, math.cos(0.3)])  # a face rising to +x
    a = compliant_velocity(u, [2], [incline])
    assert a == pytest.approx([0.0, 0.0, math.tan(0.3)])
    assert compliant_velocity(u, [2], [np.array([-1.0, 0.0, 0.0])]) is None  # square to the motion
    assert compliant_velocity(u, [1, 2], [np.array([0.0, 0.0, 1.0])]) == pytest.approx([0.0, 0.0, 0.0])  # sliding on a floor
    # A V groove along x does not stop an x motion.
    v1, v2 = np.array([0.0, 0.6, 0.8]), np.array([0.0, -0.6, 0.8])
    assert compliant_velocity(u, [1, 2], [v1, v2]) == pytest.approx([0.0, 0.0, 0.0])


def test_an_oblique_stop_pushes_along_the_faces_normal():
    # Moving +x into the 20 degree ramp: the guard on XFORCE trips at 4 oz, and
    # the frictionless contact pushes along the ramp's normal, so ZFORCE is
    # XFORCE / tan(20) (downward: the ramp's face looks up and back).
    b, r = run("(CHANGE X BY 3 WHILE (XFORCE < DETECT-CONTACT))", X=1.5, Z=0.3, G=0)
    f = r.trace[0].result.forces
    assert f.x == pytest.approx(4 * 0.27801385095378)
    assert f.z == pytest.approx(-f.x / math.tan(math.radians(20)), rel=1e-6)
    assert f.y == 0.0


def test_a_jams_force_rises_on_the_driven_axis_and_spares_the_complying_ones():
    # Z driven down into a corner of a 30 degree incline (normal toward the hand
    # (-sin 30, 0, cos 30)) and a wall (+x), X complying: the contacts share the
    # force so that X carries none; the hand reads its push on Z, -1 per unit.
    s, c = math.sin(math.radians(30)), math.cos(math.radians(30))
    point = np.array([0.0, 0.0, -0.01])
    rows = [-np.concatenate([n, np.cross(point, n)]) for n in (np.array([-s, 0.0, c]), np.array([1.0, 0.0, 0.0]))]
    jam = jam_wrench(rows, np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), [0])
    assert jam[2] == pytest.approx(-1.0) and jam[0] == 0.0
    # With X held instead, the least forces are the incline's alone: X reads its share
    # (the hand presses the incline down and toward +x).
    held = jam_wrench(rows, np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), [])
    assert held[2] == pytest.approx(-1.0) and held[0] == pytest.approx(s / c, rel=1e-6)
    # A contact that cannot resist the drive (a floor under a sideways motion) holds nothing.
    floor = [-np.concatenate([np.array([0.0, 0.0, 1.0]), np.zeros(3)])]
    assert jam_wrench(floor, np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0]), []) is None


def test_inoues_program_assembles_on_the_kinematic_backend_at_the_nominal_pose_and_from_20_draws():
    # examples/inoue/peg.llama (thesis V.1.1, fig. 5.2): DROP-INTO, MATE's turn with
    # X and Y pressing and Z complying, PUSH-INTO with Y, Z and R complying (issue
    # 10's acceptance: `lama run ... --backend kinematic --seed N` for N in 0..19).
    root = Path(__file__).resolve().parents[2] / "examples" / "inoue"
    model = loads((root / "cell.lama").read_text(), "cell.lama")
    cell, _ = build_world(model.cell, dict(model.parts))
    program = read_file(root / "peg.llama")
    text = "(FITS-IN [PIN] [BLOCK HOLE])"
    goal = Goal(read_relation(parse(text, "<goal>")[0], model.unit), text)
    trials = [Trial(program, cell, (goal,), sampling=Sampling.none(), unit=model.unit)]
    trials += [Trial(program, cell, (goal,), seed=seed, unit=model.unit) for seed in range(20)]
    outcomes = []
    for trial in trials:
        result = run_trial(trial)
        outcomes.append((trial.seed, result.outcome, result.message))
        assert result.penetration.deepest <= OVERLAP_EPS  # rigid stops: nothing sinks into anything
    assert all(o is Outcome.ASSEMBLED for _s, o, _m in outcomes), outcomes


def test_the_jaws_slide_a_held_part_off_the_vises_centre_along_the_pads_to_it():
    # The hand holds JAWED 0.003 in off the vise's centre along y (the jaws'
    # axis): the nearer jaw meets it first and slides it along the fingers' pads
    # (the grip squeezes along x) until both jaws clamp it at its width, centred.
    cell = world_of(IN_VISE_CELL.replace("(PLACE JAWED (AT 0 -6 1.52)", "(PLACE JAWED (AT 0 -6.003 1.52)"))
    b = build_backend("kinematic", nominal_start(cell))
    r = run_program(read_program("(MOVE VG TO 0 WHILE (VGFORCE < (NEWTON 10)))\n(CHANGE G BY 0.2)", "k.llama"), b)
    clamp, _release = r.trace
    assert clamp.result.termination is Termination.FORCE and b.position("VG") == pytest.approx(0.75 * INCH, abs=RES)
    assert b.world.parts["JAWED"].pose.translation[1] == pytest.approx(-6.0 * INCH, abs=RES)
    assert b.world.parts["JAWED"].holder == "VISE" and b.position("Y") == pytest.approx(-6.0 * INCH)


def test_a_held_part_turns_with_the_hand_and_is_stopped_by_what_it_meets():
    # HELD (1.0 x 0.5 in, in the hand) turns about the hand's axis; its corner
    # (0.5, 0.25) in, 0.559 in out, meets the POST's face y = 0.45 in at
    # asin(0.45 / 0.559) - atan2(0.25, 0.5) = 27.0 degrees, before the fingers do.
    text = HOLD_CELL + "(OBSTACLE POST (TYPE RECT) (X 0.2) (Y 0.2) (Z 0.5) (AT 0.4 0.55 3.0))\n"
    b = build_backend("kinematic", nominal_start(world_of(text)))
    r = run_program(read_program("(CHANGE R BY (DEGREE 45) WHILE (RFORCE < 0.01))", "k.llama"), b)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE and "POST" in rec.result.contacts
    expected = math.asin(0.45 / math.hypot(0.5, 0.25)) - math.atan2(0.25, 0.5)
    assert b.position("R") == pytest.approx(expected, abs=RES / (0.559 * INCH))
    assert abs(rec.result.forces.rz) == pytest.approx(0.01)
    held = b.world.parts["HELD"].pose
    assert held.rotation[:, 0] == pytest.approx([math.cos(b.position("R")), math.sin(b.position("R")), 0.0], abs=1e-9)
