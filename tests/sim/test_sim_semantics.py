"""docs/semantics.md, case by case, on every backend.

Each case runs on the backends of :data:`tests.sim.cell.BACKENDS` (the same
programs, the same checks, each answer held to what that backend promises,
:class:`tests.sim.cell.Promises`), as tests/sim/test_sim_behaviour.py does.
Where the kinematic backend does not yet do what the semantics says, its case
is marked ``xfail(strict=True)`` with the reason, so that it turns into a
failure (to unmark) the day it does.  The cell is this module's own: a block,
a wall, a 20 degree ramp (as tests/sim/cell.py has them) and a reach that ends
1.5 in above the table, so that a motion past the reach meets its limit within
a few tenths of an inch.
"""

import math
from functools import lru_cache

import pytest

from lama.constraints.placement import build_world
from lama.llama import LlamaRuntimeError, read_program, run_program
from lama.read import loads
from lama.sim.protocol import Termination


from .cell import BACKENDS, INCH, inches

PREAMBLE = "(SETQ DETECT-CONTACT (OUNCE 4))\n"
OUNCE = 0.27801385095378

CELL = """
(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001) (REACH (-6 -6 0) (6 6 1.5)))
(TABLE (X 24) (Y 24))
(VISE (AT 0 -5) (JAW-LENGTH 1.5) (MAX-OPENING 2.0))
(PLACE BLOCK (AT 0 0 0.4))
(OBSTACLE WALL (TYPE RECT) (X 0.5) (Y 4) (Z 2) (AT -4 0 1))
(OBSTACLE RAMP (TYPE RECT) (X 4) (Y 4) (Z 0.2) (AT 5 0 0.8) (ANGLES 0 (DEGREES -20) 0))
"""
#: The reach's top (the hand's origin, between the fingertips), the block's top.
REACH_TOP = 1.5 * INCH
BLOCK_TOP = 0.8 * INCH


@lru_cache(maxsize=1)
def world():
    model = loads(CELL, "semantics.lama")
    w, _ = build_world(model.cell, dict(model.parts))
    return w


def backends(kinematic_fails: str | None = None):
    """Parametrize over :data:`BACKENDS`; ``kinematic_fails``: why the kinematic
    backend does not do this yet (its case is then a strict xfail)."""
    params = []
    for p in BACKENDS:
        marks = tuple(p.marks)
        if kinematic_fails is not None and p.id == "kinematic":
            marks += (pytest.mark.xfail(strict=True, reason=kinematic_fails),)
        params.append(pytest.param(*p.values, id=p.id, marks=marks))
    return pytest.mark.parametrize("make", params)


def run(make, program, **start):
    backend = make(world(), inches(**start))
    result = run_program(read_program(PREAMBLE + program, "semantics.llama"), backend)
    return backend, result


def run_with(make, program, **start):
    """As :func:`run`, the program's WITHs any boolean combination (no WHILE in it)."""
    backend = make(world(), inches(**start))
    result = run_program(read_program(PREAMBLE + program, "semantics.llama"), backend)
    return backend, result


# --- 7. the reading after a motion, forces at a stop and at a jam ------------------------------------


@backends()
def test_after_an_emergency_stop_gethf_reads_the_reading_the_trace_records(make):
    # Down onto the block's top with X and Y complying: the 20 N emergency stop
    # ends it, on Z, the driven axis; X and Y carry nothing (docs/semantics.md 7).
    tol = make.promises
    b, r = run(make, "(CHANGE Z BY -0.5 WITH (AND (XFORCE = 0) (YFORCE = 0)))\n(GETHF ZFORCE)", Z=1, G=0)
    (rec,) = r.trace
    f = rec.result.forces
    assert rec.result.termination is Termination.FORCE
    assert abs(f.z) == tol.tripped(20.0, tol.overshoot_guarded) and f.z < 0
    assert (f.x, f.y) == (tol.near(0.0, tol.comply), tol.near(0.0, tol.comply))
    assert r.value.si == f.z  # GETHF reads what the trace records, exactly
    assert b.forces() == f
    assert b.position("Z") == tol.near(BLOCK_TOP, tol.contact + tol.compliance * 20.0)


@backends()
def test_at_a_jam_the_force_sits_on_the_driven_axis_and_a_pressing_axis_reads_its_force(make):
    # X driven into the wall, Z pressing the table with 2 N; the emergency stop
    # lies beyond what the arm can push, so X stalls: TIME, with X at its servo's
    # limit and Z still at its 2 N; GETHF ZFORCE reads that same 2 N.
    tol = make.promises
    program = "(SETQ EMERGENCY-STOP (NEWTON 1000))\n(CHANGE X BY -0.5 WITH (ZFORCE = (NEWTON -2)))\n(GETHF ZFORCE)"
    b, r = run(make, program, X=-3, Z=0.02, G=0)
    (rec,) = r.trace
    f = rec.result.forces
    assert rec.result.termination is Termination.TIME
    assert f.x < -20.0  # the driven axis, toward -x, at its servo's limit
    assert f.z == tol.near(-2.0, tol.comply)
    assert r.value.si == f.z
    assert b.position("X") == tol.near((-3.75 + 0.5) * INCH, tol.contact + tol.compliance * abs(f.x))


# --- 8. motions past the reach -------------------------------------------------------------------------


@backends()
def test_a_guarded_motion_past_the_reach_stops_at_its_contact(make):
    tol = make.promises
    b, r = run(make, "(CHANGE Z BY -30 WHILE (ZFORCE < DETECT-CONTACT))\n(CONTACT? Z -30 0)", Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE and r.value is True
    assert b.position("Z") == tol.near(BLOCK_TOP, tol.contact)


@backends()
def test_a_guarded_motion_past_the_reach_that_meets_nothing_ends_at_the_limit_by_position(make):
    tol = make.promises
    b, r = run(make, "(CHANGE Z BY 5 WHILE (ZFORCE < DETECT-CONTACT))\n(CONTACT? Z 0 5)", Z=1.3, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION and r.value is False
    assert b.position("Z") == tol.near(REACH_TOP, tol.position)
    assert rec.result.displacement("Z") == tol.near(0.2 * INCH, tol.position)


@backends()
def test_a_force_driven_push_past_the_reach_stops_at_its_force(make):
    tol = make.promises
    b, r = run(make, "(CHANGE X BY -30 WITH (XFORCE = (NEWTON 3)))", X=-3, Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    assert abs(rec.result.forces.x) == tol.tripped(3.0, tol.overshoot_guarded)
    assert b.position("X") == tol.near((-3.75 + 0.5) * INCH, tol.contact)


@backends()
def test_a_plain_motion_past_the_reach_is_refused_before_it_moves(make):
    tol = make.promises
    b = make(world(), inches(Z=1.3, G=0))
    with pytest.raises(LlamaRuntimeError) as info:
        run_program(read_program(PREAMBLE + "(CHANGE Z BY 5)", "semantics.llama"), b)
    assert (info.value.span.line, info.value.span.column) == (2, 1)
    assert "expected Z to stay within 0..1.5 in, found a target of 6.3 in" in info.value.message
    assert info.value.trace == ()
    assert b.position("Z") == tol.near(1.3 * INCH, tol.position)


@backends()
def test_a_with_that_only_makes_other_axes_comply_stops_at_the_limit_past_the_reach(make):
    tol = make.promises
    b, r = run(make, "(CHANGE Z BY 5 WITH (XFORCE = 0))", Z=1.3, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION
    assert b.position("Z") == tol.near(REACH_TOP, tol.position)


# --- 3. WITH: comparisons and ORs -------------------------------------------------------------------


@backends()
def test_a_with_or_ends_the_motion_once_it_holds_and_moves_no_other_axis(make):
    # Down onto the block until ZFORCE reaches 3 N or XFORCE passes 5 N: the
    # first, on Z; X does not comply (an OR makes no axis comply).
    tol = make.promises
    b, r = run_with(make, "(CHANGE Z BY -0.5 WITH (OR (ZFORCE = (NEWTON 3)) (XFORCE > (NEWTON 5))))", Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    assert abs(rec.result.forces.z) == tol.tripped(3.0, tol.overshoot_guarded)
    assert rec.result.displacement("X") == 0.0
    assert b.position("Z") == tol.near(BLOCK_TOP, tol.contact + tol.compliance * 3.0)


@backends()
def test_a_complying_axis_with_a_force_limit_yields_only_past_it_and_rides_up_the_incline(make):
    # As the behaviour suite's incline, with Z told to stay below 1 N rather
    # than to carry 0: it holds until the ramp presses it with 1 N, then rides
    # up the ramp pressing with about that.
    tol = make.promises
    travel = 0.6 * INCH
    b, r = run_with(make, "(CHANGE X BY 0.6 WITH (ZFORCE < (NEWTON 1)))", X=2.9, Z=0.3, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION
    assert rec.result.displacement("X") == tol.near(travel, tol.position)
    slope = math.tan(math.radians(20))
    assert abs(rec.result.forces.z) == tol.near(1.0, tol.comply + tol.comply_lag * slope * tol.speed)
    _, r2 = run(make, "(CHANGE X BY 0.6 WHILE (XFORCE < DETECT-CONTACT))", X=2.9, Z=0.3, G=0)
    first = r2.trace[0].result.displacement("X")
    assert rec.result.displacement("Z") == tol.near(slope * (travel - first), tol.follow + tol.compliance * 1.0)


# --- 9. torques -------------------------------------------------------------------------------------------


@backends()
def test_a_force_threshold_on_a_torque_is_that_force_at_one_inch(make):
    # The thesis's (CHANGE R BY ... WHILE (RFORCE < "detect-contact")), V.4:
    # closed fingers turned toward the wall stop when the torque reaches 4 oz at
    # one inch (0.028 N m), not 1.11 N m.
    tol = make.promises
    b, r = run(make, "(CHANGE R BY (DEGREE 45) WHILE (RFORCE < DETECT-CONTACT))\n(GETHF RFORCE)",
               X=-3.75 + 0.1, Z=1.3, G=0, R=math.pi / 2)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE and "WALL" in rec.result.contacts
    assert abs(rec.result.forces.rz) == tol.tripped(4 * OUNCE * INCH, tol.overshoot_torque)
    assert r.value.si == rec.result.forces.rz and r.value.dim.value == "torque"


# --- 3. R complies, presses and limits its torque as a translation does -------------------------------

#: The closed fingers 0.1 in from the wall, the hand turned a quarter: +R turns
#: them into the wall (as in the torque-threshold case above).
BY_THE_WALL = dict(X=-3.75 + 0.1, Z=1.3, G=0, R=math.pi / 2)


def _touching_angle(make) -> float:
    """R's turn at which the fingers meet the wall, by a guarded rotation."""
    _, r = run(make, "(CHANGE R BY (DEGREE 45) WHILE (RFORCE < DETECT-CONTACT))", **BY_THE_WALL)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE and "WALL" in rec.result.contacts
    return rec.result.displacement("R")


@pytest.mark.parametrize("test", ["(RFORCE = (NEWTON 0.5))", "(RFORCE > (NEWTON 0.5))"])
@backends()
def test_r_presses_with_a_torque_while_the_hand_translates_and_reads_it(make, test):
    # Y slides the hand along the wall while R presses the fingers on it with
    # 0.5 N at one inch (0.0127 N m): R turns until they touch, then holds the
    # torque; a range that excludes 0 presses with its bound nearest 0.
    tol = make.promises
    b, r = run(make, f"(CHANGE Y BY 0.3 WITH {test})\n(GETHF RFORCE)", **BY_THE_WALL)
    (rec,) = r.trace
    res = rec.result
    assert res.termination is Termination.POSITION and "WALL" in res.contacts
    assert res.displacement("Y") == tol.near(0.3 * INCH, tol.position)
    torque = 0.5 * INCH
    assert res.forces.rz == tol.near(torque, tol.comply_torque)
    assert r.value.si == res.forces.rz
    # It turned as far as the wall lets it: where a guarded turn meets the wall,
    # each contact found within the backend's contact promise at an inch.
    assert res.displacement("R") == tol.near(_touching_angle(make), 2 * (tol.angle + tol.contact / INCH))


@backends()
def test_a_force_limit_on_a_held_axis_yields_past_it_while_r_turns(make):
    # R turns the fingers into the wall while X holds below 1 N: X yields once
    # the wall presses it with 1 N, R completes its turn, and X reads that 1 N.
    tol = make.promises
    b, r = run(make, "(CHANGE R BY (DEGREE 45) WITH (XFORCE < (NEWTON 1)))", **BY_THE_WALL)
    (rec,) = r.trace
    res = rec.result
    assert res.termination is Termination.POSITION and "WALL" in res.contacts
    assert res.displacement("R") == tol.near(math.pi / 4, tol.angle)
    assert res.displacement("X") > 0.0  # pushed off the wall, to +x
    assert abs(res.forces.x) == tol.near(1.0, tol.comply + tol.comply_lag * tol.speed)


# --- 7. after a push ------------------------------------------------------------------------------------


@backends()
def test_a_push_that_reached_its_force_goes_on_pushing_until_its_axis_moves(make):
    # Down onto the block to 4 N with a WITH push: it goes on pushing, so a
    # guarded retreat under 2 N ends at once, with no travel and the push's
    # reading; a plain rise lets go, and the next guarded descent starts at rest.
    tol = make.promises
    program = ("(CHANGE Z BY -0.5 WITH (ZFORCE = (NEWTON 4)))\n"
               "(CHANGE Z BY 0.3 WHILE (ZFORCE < (NEWTON 2)))\n"
               "(CHANGE Z BY 0.1)\n"
               "(CHANGE Z BY -0.3 WHILE (ZFORCE < (NEWTON 2)))")
    b, r = run(make, program, Z=1, G=0)
    push, retreat, rise, descend = r.trace
    assert push.result.termination is Termination.FORCE
    assert retreat.result.termination is Termination.FORCE
    assert retreat.result.displacement("Z") == tol.near(0.0, tol.contact)
    assert abs(retreat.result.forces.z) >= 2.0
    assert abs(retreat.result.forces.z) == tol.near(4.0, 2 * tol.overshoot_guarded + tol.noise)
    assert rise.result.termination is Termination.POSITION
    assert descend.result.termination is Termination.FORCE
    assert descend.result.displacement("Z") == tol.near(-0.1 * INCH, tol.contact + tol.compliance * 4.0)
    assert abs(descend.result.forces.z) == tol.tripped(2.0, tol.overshoot_guarded)
