"""What any backend must do with LLAMA's motions, on a real cell.

Parametrized over the backend factories of :data:`tests.sim.cell.BACKENDS`, so
the same suite runs on the kinematic backend now and a physical one later
(STYLE.md: the same behavioural suite on every backend).  Positions are checked
to within the manipulator's RESOLUTION.
"""

import math

import pytest

from lama.llama import LlamaSyntaxError, read_program, run_program
from lama.sim.protocol import ManipulatorBackend, Termination

from .cell import BACKENDS, INCH, inches, world

RES = 0.001 * INCH
OUNCE = 0.27801385095378
PREAMBLE = "(SETQ DETECT-CONTACT (OUNCE 4))\n(SETQ GRIP-FORCE (NEWTON 5))\n"

pytestmark = pytest.mark.parametrize("make", BACKENDS)


def run(make, program, **start):
    backend = make(world(), inches(**start))
    result = run_program(read_program(PREAMBLE + program, "suite.llama"), backend)
    return backend, result


def test_the_backend_has_the_protocols_shape_and_the_little_robots_axes(make):
    b = make(world(), inches(Z=3))
    assert isinstance(b, ManipulatorBackend)
    assert b.axes == ("X", "Y", "Z", "R", "G", "VRY", "VG")
    assert set(b.rotations) == {"R", "VRY"}
    assert b.accuracy == pytest.approx(0.005 * INCH) and b.resolution == pytest.approx(RES)
    assert b.limits("G") == (0.0, pytest.approx(1.5 * INCH))
    assert b.position("Z") == pytest.approx(3 * INCH)
    assert b.hand_pose().translation[2] == pytest.approx(3 * INCH)


def test_a_free_motion_ends_by_position_exactly_where_it_was_sent(make):
    b, r = run(make, "(CHANGE X BY 1.5 WHILE (XFORCE < DETECT-CONTACT))\n(MOVE Y TO -1)", X=1.5, Z=3)
    first, second = r.trace
    assert first.result.termination is Termination.POSITION and second.result.termination is Termination.POSITION
    assert first.result.displacement("X") == pytest.approx(1.5 * INCH, abs=1e-12)
    assert (b.position("X"), b.position("Y")) == (pytest.approx(3 * INCH), pytest.approx(-INCH))
    assert first.result.forces.largest() == 0.0
    assert first.result.duration > 0


def test_a_guarded_descent_stops_at_the_contact_height(make):
    # Fingers closed, over the block: the fingertips stop on its top, 0.8 in up.
    b, r = run(make, "(CHANGE Z BY -3 WHILE (ZFORCE < DETECT-CONTACT))\n(CONTACT? Z -3 0)", Z=3, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE and r.value is True
    assert b.position("Z") == pytest.approx(0.8 * INCH, abs=RES)
    assert b.position("Z") >= 0.8 * INCH - 1e-7  # stopped at, not in, the block
    assert abs(rec.result.forces.z) == pytest.approx(4 * OUNCE)
    assert rec.result.forces.z < 0  # the hand pushes down
    assert "BLOCK" in rec.result.contacts


def test_an_open_hand_straddles_the_block_and_lands_on_it_with_its_wrist(make):
    # Fingers 1.5 in apart around the 1.0 in block: the wrist, 0.75 in above the
    # fingertips, meets the block's top.
    b, _ = run(make, "(CHANGE Z BY -3 WHILE (ZFORCE < DETECT-CONTACT))", Z=3)
    assert b.position("Z") == pytest.approx((0.8 - 0.75) * INCH, abs=RES)
    # Beside the block it goes down to the table.
    b, _ = run(make, "(CHANGE Z BY -3 WHILE (ZFORCE < DETECT-CONTACT))", X=2, Z=3, G=0)
    assert b.position("Z") == pytest.approx(0.0, abs=RES)


def test_closing_the_grip_on_a_part_measures_its_width_and_holds_it(make):
    program = """
    (CHANGE Z BY -2.7 WHILE (ZFORCE < DETECT-CONTACT))
    (MOVE G TO 0 WHILE (GFORCE < GRIP-FORCE))
    (SETQ WIDTH (GETHF GPOS))
    (SETQ SQUEEZE (GETHF GFORCE))
    (CHANGE Z BY 1 WHILE (ZFORCE < DETECT-CONTACT))
    WIDTH
    """
    b, r = run(make, program, Z=3)
    descend, grip, lift = r.trace
    assert descend.result.termination is Termination.POSITION  # 0.3 in above the table
    assert grip.result.termination is Termination.FORCE
    assert b.position("G") == pytest.approx(1.0 * INCH, abs=RES)
    assert r.value.si == pytest.approx(1.0 * INCH, abs=RES)
    assert grip.result.forces.g == pytest.approx(5.0)
    assert lift.result.termination is Termination.POSITION
    assert b.forces().g == pytest.approx(5.0)  # still squeezing what it holds


def test_closing_the_grip_on_nothing_stops_at_the_minimum(make):
    b, r = run(make, "(MOVE G TO 0 WHILE (GFORCE < GRIP-FORCE))\n(CHANGE G BY -1 WHILE (GFORCE < GRIP-FORCE))", X=2, Z=3)
    first, second = r.trace
    assert first.result.termination is Termination.POSITION
    assert b.position("G") == 0.0
    assert first.result.forces.g == 0.0
    assert second.result.displacement("G") == 0.0  # already at the minimum


def test_a_rotation_the_manipulator_lacks_is_rejected_at_its_statement(make):
    b = make(world(), inches(Z=3))
    program = read_program(PREAMBLE + "(CHANGE Z BY -1)\n(CHANGE RX BY 0.1 WHILE (RXFORCE < DETECT-CONTACT))", "suite.llama")
    with pytest.raises(LlamaSyntaxError) as info:
        run_program(program, b)
    assert (info.value.span.line, info.value.span.column) == (4, 1)
    assert "has no rotation about x" in info.value.message
    assert b.position("Z") == pytest.approx(3 * INCH)  # nothing moved, not even the first motion


def test_a_motion_with_no_force_option_is_stopped_by_the_emergency_stop(make):
    b, r = run(make, "(SETQ EMERGENCY-STOP (NEWTON 8))\n(CHANGE Z BY -3)\n(CONTACT? Z -3 0)", Z=3, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE and r.value is True
    assert rec.result.forces.z == pytest.approx(-8.0)
    assert b.position("Z") == pytest.approx(0.8 * INCH, abs=RES)


def test_a_stall_no_test_ends_is_a_time_termination_and_a_contact(make):
    # The guard watches X, the block stops Z, and the emergency stop is set
    # beyond what the arm can push: the motion stalls and is aborted by TIME.
    program = "(SETQ EMERGENCY-STOP (NEWTON 1000))\n(CHANGE Z BY -3 WHILE (XFORCE < DETECT-CONTACT))\n(CONTACT? Z -3 0)"
    b, r = run(make, program, Z=3, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.TIME and r.value is True
    assert b.position("Z") == pytest.approx(0.8 * INCH, abs=RES)


def test_a_force_driven_push_ends_when_its_force_is_reached(make):
    # Push toward the wall (its face at x = -3.75 in) until 3 N, no distance given:
    # the wrist, 1 in wide, meets it first.
    b, r = run(make, "(CHANGE X WITH (XFORCE = (NEWTON -3)))\n(GETHF XFORCE)", X=-2, Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    assert rec.result.forces.x == pytest.approx(-3.0)
    assert b.position("X") == pytest.approx((-3.75 + 0.5) * INCH, abs=RES)
    assert r.value.si == pytest.approx(-3.0)


def test_a_complying_axis_carries_no_force_and_slides_up_an_incline(make):
    # Fingertips 0.3 in up move +x into the ramp; Z complies (holds 0 force) and rides up it.
    b, r = run(make, "(CHANGE X BY 3 WITH (ZFORCE = 0))", X=1.5, Z=0.3, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION
    assert rec.result.displacement("X") == pytest.approx(3 * INCH, abs=1e-12)
    rise = rec.result.displacement("Z")
    assert rise > 0.4 * INCH
    assert rec.result.forces.z == 0.0
    # The same motion without compliance stops at the ramp.
    b2, r2 = run(make, "(CHANGE X BY 3 WHILE (XFORCE < DETECT-CONTACT))", X=1.5, Z=0.3, G=0)
    stop = r2.trace[0].result
    assert stop.termination is Termination.FORCE and stop.displacement("X") < 2 * INCH
    # Riding up a 20 degree incline: the rise is tan(20) times the travel past the first contact.
    assert rise == pytest.approx(math.tan(math.radians(20)) * (3 * INCH - stop.displacement("X")), abs=5 * RES)


def test_a_pressing_axis_holds_its_force_along_the_surface_it_presses(make):
    # Press down with 2 N while moving +x: the hand seeks the block's top, slides
    # along it and, past its edge, follows down to the table.
    b, r = run(make, "(CHANGE X BY 2 WITH (ZFORCE = (NEWTON -2)))\n(GETHF ZFORCE)", X=-0.3, Z=2, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION
    assert r.value.si == pytest.approx(-2.0)
    assert b.position("X") == pytest.approx(1.7 * INCH, abs=1e-9)
    assert b.position("Z") == pytest.approx(0.0, abs=RES)
    # Stopping on the block instead, it stays on its top.
    b, r = run(make, "(CHANGE X BY 0.4 WITH (ZFORCE = (NEWTON -2)))", X=-0.3, Z=2, G=0)
    assert b.position("Z") == pytest.approx(0.8 * INCH, abs=RES)


def test_a_blocked_rotation_stops_with_its_torque_at_the_threshold(make):
    # Closed fingers (0.5 x 0.1 in) beside the block's +y face (0.25 in): turning
    # about the hand's axis 0.5 in from it, a corner meets the face at 67.38 degrees.
    b, r = run(make, "(CHANGE R BY (DEGREE 90) WHILE (RFORCE < 0.05))", Y=0.5, Z=0.3, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    expected = math.asin(1 / math.sqrt(1.04)) - math.atan(0.2)
    reach = math.hypot(0.25, 0.05) * INCH
    assert b.position("R") == pytest.approx(expected, abs=RES / reach)
    assert abs(rec.result.forces.rz) == pytest.approx(0.05)
