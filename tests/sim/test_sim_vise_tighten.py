"""Tightening the vise (and the grip) on a part it already holds, on every backend.

docs/semantics.md 5 (the vise: "The jaws clamp whatever lies between them"; a
clamp of a part w wide ends at VG = w) and 7 (forces at a stop or a stall): a
closing VG motion on a part the jaws already clamp does not travel through it.
The jaws stay on the part while the squeeze rises with the servo's push, so a
WHILE test on VGFORCE ends the motion at its threshold (FORCE), the emergency
stop ends a plain one (FORCE), and a push no test stops stalls (TIME); the
clamp then holds with the new squeeze, and opening the jaws lets go.  The same
for the grip on a part the hand holds.

A user trial found the physical backend's weld clamp closing the jaws straight
through the 0.6 in block it clamped (VG to 0 by POSITION, VGFORCE a stale
8.2 N).  Each case runs on :data:`tests.sim.cell.BACKENDS`, each answer held to
that backend's :class:`tests.sim.cell.Promises`, as test_sim_behaviour.py does;
the last cases are the physical backend's own grasp models (weld, rigid).
"""

import pytest

from lama.llama import read_program, run_program
from lama.sim.protocol import Termination
from lama.sim.registry import backend_at

from .cell import BACKENDS, HOLD_CELL, INCH, PHYSICS, PHYSICS_SEED, ph, world_of

every_backend = pytest.mark.parametrize("make", BACKENDS)

#: A loose VBLOCK, 0.5 x 0.6 x 0.6 in, on the vise's base 0.05 in off its centre
#: toward +y, between jaws 0.8 in apart (they close along the table's y): the
#: +y jaw meets it first and pushes it to the centre, where the clamp ends at
#: VG = 0.6 in.
VISE_CELL = """
(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.5) (Y 0.6) (Z 0.6) (NAME VB-BODY))
(PART VBLOCK VB-BODY (MATERIAL STEEL))
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001) (START (X 0) (Y 5) (Z 5) (R 0) (G 1.0)))
(TABLE (X 24) (Y 24))
(VISE (AT 0 0) (JAW-LENGTH 1.0) (MAX-OPENING 2.0) (OPENING 0.8))
(PLACE VBLOCK (AT 0 0.05 1.3))
"""
WIDTH = 0.6 * INCH
CLAMP = "(MOVE VG TO 0.2 WHILE (VGFORCE < (NEWTON 8)))\n"
#: HOLD_CELL's JAWED, clamped from the start, is 0.75 in across the jaws; its
#: HELD, gripped from the start, 1.0 in across the fingers.
JAWED_WIDTH = 0.75 * INCH
HELD_WIDTH = 1.0 * INCH


def run_in(make, cell, program):
    backend = make(world_of(cell), None)
    return backend, run_program(read_program(program, "tighten.llama"), backend)


def assert_clamped_at(b, rec, width, tol, name, y):
    """The jaws stayed on the part: no travel, VG at its width, the part clamped where it was."""
    assert rec.result.displacement("VG") == tol.near(0.0, tol.grip)
    assert b.position("VG") == tol.near(width, tol.grip)
    part = b.world.parts[name]
    assert part.holder == "VISE"
    assert part.pose.translation[1] == tol.near(y, tol.contact)


@every_backend
def test_a_plain_close_on_a_clamped_part_is_stopped_by_the_emergency_stop(make):
    tol = make.promises
    b, r = run_in(make, VISE_CELL, "(SETQ EMERGENCY-STOP (NEWTON 12))\n" + CLAMP + "(MOVE VG TO 0)")
    clamp, tighten = r.trace
    assert clamp.result.termination is Termination.FORCE
    assert clamp.result.forces.vg == tol.tripped(8.0, tol.overshoot_grip)
    assert tighten.result.termination is Termination.FORCE
    assert tighten.result.forces.vg == tol.tripped(12.0, tol.overshoot_grip)
    assert_clamped_at(b, tighten, WIDTH, tol, "VBLOCK", 0.0)


@every_backend
def test_a_guarded_tightening_stops_at_its_threshold_and_opening_lets_go(make):
    # Clamped with 8 N, tightened to 15 N; then opening the jaws lets go.
    tol = make.promises
    program = ("(SETQ EMERGENCY-STOP (NEWTON 30))\n" + CLAMP + "(MOVE VG TO 0 WHILE (VGFORCE < (NEWTON 15)))\n"
               "(CHANGE VG BY 0.2)")
    b, r = run_in(make, VISE_CELL, program)
    clamp, tighten, release = r.trace
    assert clamp.result.termination is Termination.FORCE
    assert tighten.result.termination is Termination.FORCE
    assert tighten.result.forces.vg == tol.tripped(15.0, tol.overshoot_grip)
    assert tighten.result.displacement("VG") == tol.near(0.0, tol.grip)
    assert release.result.termination is Termination.POSITION
    assert release.result.displacement("VG") == tol.near(0.2 * INCH, tol.position)
    assert b.world.parts["VBLOCK"].holder is None
    assert release.result.forces.vg == tol.near(0.0, tol.quiet)


@every_backend
def test_after_a_tightening_the_clamp_holds_with_the_new_squeeze(make):
    # Clamped with 8 N, tightened to 15 N: the vise turns with the part at that
    # squeeze, which the turn reads at rest, and back.
    tol = make.promises
    program = ("(SETQ EMERGENCY-STOP (NEWTON 30))\n" + CLAMP + "(MOVE VG TO 0 WHILE (VGFORCE < (NEWTON 15)))\n"
               "(CHANGE VRY BY (DEGREES 5))\n(CHANGE VRY BY (DEGREES -5))")
    b, r = run_in(make, VISE_CELL, program)
    _clamp, tighten, turn, back = r.trace
    assert tighten.result.termination is Termination.FORCE
    assert turn.result.termination is Termination.POSITION and back.result.termination is Termination.POSITION
    assert turn.result.forces.vg == tol.near(tighten.result.forces.vg, tol.squeeze + tol.grip_noise)
    assert back.result.forces.vg == tol.near(tighten.result.forces.vg, tol.squeeze + tol.grip_noise)
    assert_clamped_at(b, back, WIDTH, tol, "VBLOCK", 0.0)


@every_backend
def test_a_part_clamped_from_the_start_is_tightened_to_a_guard_without_travel(make):
    tol = make.promises
    b, r = run_in(make, HOLD_CELL, "(SETQ EMERGENCY-STOP (NEWTON 30))\n(MOVE VG TO 0 WHILE (VGFORCE < (NEWTON 25)))")
    (tighten,) = r.trace
    assert tighten.result.termination is Termination.FORCE
    assert tighten.result.forces.vg == tol.tripped(25.0, tol.overshoot_grip)
    assert_clamped_at(b, tighten, JAWED_WIDTH, tol, "JAWED", -6.0 * INCH)


@every_backend
def test_a_push_on_a_clamped_part_past_the_servos_limit_stalls(make):
    # No test stops it below the servo's saturation (the physical VG servo's
    # VG_SQUEEZE_LIMIT, the kinematic MAX_FORCE): the jaws stand on the part and
    # the motion is aborted (TIME), a contact.
    tol = make.promises
    b, r = run_in(make, HOLD_CELL, "(SETQ EMERGENCY-STOP (NEWTON 1000))\n(MOVE VG TO 0)\n(CONTACT? VG -1 0)")
    (push,) = r.trace
    assert push.result.termination is Termination.TIME and r.value is True
    assert push.result.forces.vg > 25.0  # well past the start's 20 N squeeze: the servo pushed
    assert_clamped_at(b, push, JAWED_WIDTH, tol, "JAWED", -6.0 * INCH)


@every_backend
def test_a_grip_tightened_on_the_part_it_holds_stays_on_it(make):
    tol = make.promises
    b, r = run_in(make, HOLD_CELL, "(SETQ EMERGENCY-STOP (NEWTON 30))\n(MOVE G TO 0 WHILE (GFORCE < (NEWTON 25)))")
    (tighten,) = r.trace
    assert tighten.result.termination is Termination.FORCE
    assert tighten.result.forces.g == tol.tripped(25.0, tol.overshoot_grip)
    assert tighten.result.displacement("G") == tol.near(0.0, tol.grip)
    assert b.position("G") == tol.near(HELD_WIDTH, tol.grip)
    assert b.world.parts["HELD"].holder == "HAND"


# --- the physical backend's grasp models: the weld holds the part, the fingers squeeze it --------


@pytest.mark.skipif(ph is None, reason="mujoco is not installed")
@pytest.mark.parametrize("grasp", ["weld", "rigid"])
def test_a_welded_grip_is_tightened_to_a_guard_and_its_part_does_not_move_in_the_hand(grasp):
    tol = PHYSICS
    b = backend_at("physics", world_of(HOLD_CELL), PHYSICS_SEED, None,
                   ph.PhysicsOptions(grasp=grasp, penetration_every=0))
    before = b.true_hand_pose().inverse().apply(b.part_pose("HELD").translation)
    r = run_program(read_program("(SETQ EMERGENCY-STOP (NEWTON 30))\n(MOVE G TO 0 WHILE (GFORCE < (NEWTON 25)))\n"
                                 "(CHANGE Z BY 0.2)", "tighten.llama"), b)
    tighten, lift = r.trace
    assert tighten.result.termination is Termination.FORCE
    assert tighten.result.forces.g == tol.tripped(25.0, tol.overshoot_grip)
    assert b.position("G") == tol.near(HELD_WIDTH, tol.grip)
    assert lift.result.termination is Termination.POSITION
    assert lift.result.forces.g == tol.near(tighten.result.forces.g, tol.squeeze + tol.grip_noise)
    after = b.true_hand_pose().inverse().apply(b.part_pose("HELD").translation)
    assert abs(after - before).max() < tol.grip  # held where it was gripped: no slip
    assert b.held() == ("HELD",)
