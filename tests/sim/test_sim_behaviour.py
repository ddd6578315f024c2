"""What any backend must do with LLAMA's motions, on a real cell.

Parametrized over the backends of :data:`tests.sim.cell.BACKENDS` (STYLE.md: the
same behavioural suite on every backend): the same programs, the same checks,
each answer compared with the exact one within what that backend promises
(:class:`tests.sim.cell.Promises`: the kinematic backend's zero or a
RESOLUTION, the physical one's derived from its ACCURACY, RESOLUTION, control
rate, speeds and sensor noise).  The motions are short (tenths of an inch):
the physical backend simulates them at its guarded 2 mm/s.
"""

import math

import pytest

from lama.constraints.evaluate import evaluate
from lama.constraints.relations import Ref, Relation
from lama.llama import LlamaSyntaxError, read_program, run_program
from lama.sim.protocol import ManipulatorBackend, Termination

from lama.sim.physics.constants import CLAMP_FORCE, GRIP_FORCE, ROTATION_SPEED_GUARDED

from .cell import BACKENDS, HOLD_CELL, IN_VISE_CELL, INCH, JAM_CELL, inches, world, world_of

RES = 0.001 * INCH
OUNCE = 0.27801385095378
PREAMBLE = "(SETQ DETECT-CONTACT (OUNCE 4))\n(SETQ GRIP-FORCE (NEWTON 5))\n"

every_backend = pytest.mark.parametrize("make", BACKENDS)


def run(make, program, **start):
    backend = make(world(), inches(**start))
    result = run_program(read_program(PREAMBLE + program, "suite.llama"), backend)
    return backend, result


def run_in(make, cell, program, **start):
    """``program`` on the cell of text ``cell`` (tests.sim.cell), from its own START
    unless ``start`` is given."""
    backend = make(world_of(cell), inches(**start) if start else None)
    result = run_program(read_program(PREAMBLE + program, "suite.llama"), backend)
    return backend, result


@every_backend
def test_the_backend_has_the_protocols_shape_and_the_little_robots_axes(make):
    tol = make.promises
    b = make(world(), inches(Z=3))
    assert isinstance(b, ManipulatorBackend)
    assert b.axes == ("X", "Y", "Z", "R", "G", "VRY", "VG")
    assert set(b.rotations) == {"R", "VRY"}
    assert b.accuracy == pytest.approx(0.005 * INCH) and b.resolution == pytest.approx(RES)
    assert b.limits("G") == (0.0, pytest.approx(1.5 * INCH))
    assert b.position("Z") == tol.near(3 * INCH, tol.position)
    assert b.hand_pose().translation[2] == tol.near(3 * INCH, tol.position)


@every_backend
def test_a_free_motion_ends_by_position_exactly_where_it_was_sent(make):
    tol = make.promises
    b, r = run(make, "(CHANGE X BY 0.5 WHILE (XFORCE < DETECT-CONTACT))\n(MOVE Y TO -0.5)", X=1.5, Z=3)
    first, second = r.trace
    assert first.result.termination is Termination.POSITION and second.result.termination is Termination.POSITION
    assert first.result.displacement("X") == tol.near(0.5 * INCH, tol.position)
    assert (b.position("X"), b.position("Y")) == (tol.near(2 * INCH, tol.position), tol.near(-0.5 * INCH, tol.position))
    assert first.result.forces.largest() <= tol.quiet
    assert first.result.duration > 0


@every_backend
def test_a_guarded_descent_stops_at_the_contact_height(make):
    # Fingers closed, over the block: the fingertips stop on its top, 0.8 in up.
    tol = make.promises
    b, r = run(make, "(CHANGE Z BY -1 WHILE (ZFORCE < DETECT-CONTACT))\n(CONTACT? Z -1 0)", Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE and r.value is True
    assert b.position("Z") == tol.near(0.8 * INCH, tol.contact)
    assert b.position("Z") >= 0.8 * INCH - tol.inside  # stopped at, not in, the block
    assert abs(rec.result.forces.z) == tol.tripped(4 * OUNCE, tol.overshoot_guarded)
    assert rec.result.forces.z < 0  # the hand pushes down
    assert "BLOCK" in rec.result.contacts


@every_backend
def test_an_open_hand_straddles_the_block_and_lands_on_it_with_its_wrist(make):
    # Fingers 1.5 in apart around the 1.0 in block: the wrist, 0.75 in above the
    # fingertips, meets the block's top.
    tol = make.promises
    b, _ = run(make, "(CHANGE Z BY -0.3 WHILE (ZFORCE < DETECT-CONTACT))", Z=0.3)
    assert b.position("Z") == tol.near((0.8 - 0.75) * INCH, tol.contact)
    # Beside the block it goes down to the table.
    b, _ = run(make, "(CHANGE Z BY -0.2 WHILE (ZFORCE < DETECT-CONTACT))", X=2, Z=0.2, G=0)
    assert b.position("Z") == tol.near(0.0, tol.contact)


GRIP = """
(CHANGE Z BY -0.2 WHILE (ZFORCE < DETECT-CONTACT))
(MOVE G TO 0 WHILE (GFORCE < GRIP-FORCE))
(SETQ WIDTH (GETHF GPOS))
(SETQ SQUEEZE (GETHF GFORCE))
"""


@every_backend
def test_closing_the_grip_on_a_part_measures_its_width(make):
    tol = make.promises
    b, r = run(make, GRIP + "WIDTH", Z=0.5)
    descend, grip = r.trace
    assert descend.result.termination is Termination.POSITION  # 0.3 in above the table
    assert grip.result.termination is Termination.FORCE
    assert b.position("G") == tol.near(1.0 * INCH, tol.grip)
    assert r.value.si == tol.near(1.0 * INCH, tol.grip)
    assert grip.result.forces.g == tol.tripped(5.0, tol.overshoot_grip)


@every_backend
def test_a_part_gripped_on_the_table_is_lifted_still_squeezed(make):
    tol = make.promises
    b, r = run(make, GRIP + "(CHANGE Z BY 0.2 WHILE (ZFORCE < DETECT-CONTACT))\nWIDTH", Z=0.5)
    descend, grip, lift = r.trace
    assert lift.result.termination is Termination.POSITION
    assert lift.result.displacement("Z") == tol.near(0.2 * INCH, tol.position)
    assert b.forces().g == tol.near(5.0, tol.overshoot_grip + tol.grip_noise)  # still squeezing what it holds


@every_backend
def test_a_part_let_go_in_the_air_falls_back_onto_the_table(make):
    # Gripped, lifted 0.2 in and let go: nothing holds it, so it falls back
    # onto the table (docs/semantics.md 5), standing as it stood.
    tol = make.promises
    b, r = run(make, GRIP + "(CHANGE Z BY 0.2)\n(CHANGE G BY 0.3)", Z=0.5)
    release = r.trace[-1]
    assert release.result.termination is Termination.POSITION
    block = b.world.parts["BLOCK"]
    assert block.holder is None
    assert block.pose.translation[2] == tol.near(0.4 * INCH, tol.contact)
    verdict = evaluate(Relation("AGAINST", (Ref(("BLOCK", "BOTTOM")), Ref(("TABLE", "TOP")))), b.world,
                       length_tol=tol.contact + RES)
    assert verdict.holds, verdict


@every_backend
def test_closing_the_grip_on_nothing_stops_at_the_minimum(make):
    tol = make.promises
    b, r = run(make, "(MOVE G TO 0 WHILE (GFORCE < GRIP-FORCE))\n(CHANGE G BY -1 WHILE (GFORCE < GRIP-FORCE))",
               X=2, Z=3, G=0.3)
    first, second = r.trace
    assert first.result.termination is Termination.POSITION
    assert b.position("G") == tol.near(0.0, tol.position)
    assert abs(first.result.forces.g) <= tol.grip_noise
    assert second.result.displacement("G") == tol.near(0.0, tol.position)  # already at the minimum


@every_backend
def test_a_rotation_the_manipulator_lacks_is_rejected_at_its_statement(make):
    tol = make.promises
    b = make(world(), inches(Z=3))
    program = read_program(PREAMBLE + "(CHANGE Z BY -1)\n(CHANGE RX BY 0.1 WHILE (RXFORCE < DETECT-CONTACT))", "suite.llama")
    with pytest.raises(LlamaSyntaxError) as info:
        run_program(program, b)
    assert (info.value.span.line, info.value.span.column) == (4, 1)
    assert "has no rotation about x" in info.value.message
    assert b.position("Z") == tol.near(3 * INCH, tol.position)  # nothing moved, not even the first motion


@every_backend
def test_a_motion_with_no_force_option_is_stopped_by_the_emergency_stop(make):
    tol = make.promises
    b, r = run(make, "(SETQ EMERGENCY-STOP (NEWTON 8))\n(CHANGE Z BY -1)\n(CONTACT? Z -1 0)", Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE and r.value is True
    assert abs(rec.result.forces.z) == tol.tripped(8.0, tol.overshoot_free)  # at the free speed
    assert rec.result.forces.z < 0
    assert b.position("Z") == tol.near(0.8 * INCH, tol.contact)


@every_backend
def test_a_stall_no_test_ends_is_a_time_termination_and_a_contact(make):
    # The guard watches X, the block stops Z, and the emergency stop is set
    # beyond what the arm can push: the motion stalls and is aborted by TIME.
    tol = make.promises
    program = "(SETQ EMERGENCY-STOP (NEWTON 1000))\n(CHANGE Z BY -1 WHILE (XFORCE < DETECT-CONTACT))\n(CONTACT? Z -1 0)"
    b, r = run(make, program, Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.TIME and r.value is True
    assert b.position("Z") == tol.near(0.8 * INCH, tol.contact)


# Push toward the wall (its face at x = -3.75 in) until 3 N, no distance given:
# the wrist, 1 in wide, meets it first.
PUSH = "(CHANGE X WITH (XFORCE = (NEWTON -3)))\n(GETHF XFORCE)"


@every_backend
def test_a_force_driven_push_ends_when_its_force_is_reached(make):
    tol = make.promises
    b, r = run(make, PUSH, X=-3, Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    assert abs(rec.result.forces.x) == tol.tripped(3.0, tol.overshoot_guarded)
    assert rec.result.forces.x < 0
    assert b.position("X") == tol.near((-3.75 + 0.5) * INCH, tol.contact)
    assert "WALL" in rec.result.contacts


@every_backend
def test_after_a_force_driven_push_the_reading_is_the_push_force(make):
    tol = make.promises
    b, r = run(make, PUSH, X=-3, Z=1, G=0)
    assert r.value.si == tol.near(r.trace[0].result.forces.x, tol.noise)


@every_backend
def test_a_complying_axis_carries_no_force_and_slides_up_an_incline(make):
    # Fingertips 0.3 in up move +x into the ramp (its top's low end at x = 3.09 in,
    # z = 0.21 in, met after 0.18 in); Z complies (holds 0 force) and rides up it.
    tol = make.promises
    travel = 0.6 * INCH
    b, r = run(make, "(CHANGE X BY 0.6 WITH (ZFORCE = 0))", X=2.9, Z=0.3, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION
    assert rec.result.displacement("X") == tol.near(travel, tol.position)
    rise = rec.result.displacement("Z")
    assert rise > 0.1 * INCH
    slope = math.tan(math.radians(20))
    # Z follows the incline at tan(20) times X's speed.
    assert rec.result.forces.z == tol.near(0.0, tol.comply + tol.comply_lag * slope * tol.speed)
    # The same motion without compliance stops at the ramp.
    b2, r2 = run(make, "(CHANGE X BY 0.6 WHILE (XFORCE < DETECT-CONTACT))", X=2.9, Z=0.3, G=0)
    stop = r2.trace[0].result
    assert stop.termination is Termination.FORCE and stop.displacement("X") < 0.5 * travel
    # Riding up a 20 degree incline: the rise is tan(20) times the travel past the first contact.
    assert rise == tol.near(slope * (travel - stop.displacement("X")), tol.follow)


@every_backend
def test_a_pressing_axis_holds_its_force_along_the_surface_it_presses(make):
    # Press down with 2 N while moving +x: the hand, its fingers over the edge of
    # the STEP (fixed, 0.2 in high, x -0.5..0.5 in), seeks its top, slides along
    # it and, past its edge, follows down to the table.  (A fixed step, not the
    # free BLOCK: with friction a real hand pressing 2 N drags the 51 g block
    # along, as the physical backend does.)
    tol = make.promises
    b, r = run(make, "(CHANGE X BY 0.6 WITH (ZFORCE = (NEWTON -2)))\n(GETHF ZFORCE)", X=0.5, Y=8, Z=0.25, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION
    assert r.value.si == tol.near(-2.0, tol.comply)
    assert b.position("X") == tol.near(1.1 * INCH, tol.position)
    assert b.position("Z") == tol.near(0.0, tol.contact)
    # Stopping on the step instead, it stays on its top.
    b, r = run(make, "(CHANGE X BY 0.2 WITH (ZFORCE = (NEWTON -2)))", X=-0.3, Y=8, Z=0.25, G=0)
    assert b.position("Z") == tol.near(0.2 * INCH, tol.contact)


@every_backend
def test_a_blocked_rotation_stops_with_its_torque_at_the_threshold(make):
    # Closed fingers (0.5 x 0.1 in), turned to lie along y, 0.1 in from the wall's
    # face (x = -3.75 in): turning about the hand's axis, the corner 0.255 in out
    # meets the face at acos(-0.1 / 0.255) less its start angle, 11.8 degrees.
    # (The fixed wall, not the free BLOCK, which a real 0.05 N m turn pushes away.)
    tol = make.promises
    d, reach = 0.1, math.hypot(0.25, 0.05)
    b, r = run(make, "(CHANGE R BY (DEGREE 45) WHILE (RFORCE < 0.05))", X=-3.75 + d, Z=1.3, G=0, R=math.pi / 2)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    assert abs(rec.result.forces.rz) == tol.tripped(0.05, tol.overshoot_torque)
    expected = math.acos(-d / reach) - math.atan2(0.25, -0.05)
    # The corner moves toward the face by `lever` per radian; the contact's
    # force, the torque over that lever, makes the hand yield.
    lever = math.sqrt(reach**2 - d**2) * INCH
    force = (0.05 + tol.overshoot_torque) / lever
    assert b.position("R") - math.pi / 2 == tol.near(expected, (tol.contact + tol.compliance * force) / lever + tol.angle)
    assert "WALL" in rec.result.contacts


# --- the vise and the grip as the world has them --------------------------------------------


@every_backend
def test_parts_held_and_clamped_at_the_start_are_squeezed_from_the_start(make):
    tol = make.promises
    b, r = run_in(make, HOLD_CELL, "(GETHF VGFORCE)")
    assert r.value.si == tol.near(CLAMP_FORCE, tol.squeeze)
    assert b.forces().g == tol.near(GRIP_FORCE, tol.squeeze)


# JAWED, 0.75 in wide, clamped at the start between the vise's jaws (centred at y = -6 in).
RECLAMP = "(SETQ EMERGENCY-STOP (NEWTON 30))\n(CHANGE VG BY 0.5)\n(MOVE VG TO 0 WHILE (VGFORCE < (NEWTON 10)))"


@every_backend
def test_the_jaws_open_and_close_symmetrically_about_the_vises_centre(make):
    # Opened by 0.5 in, each jaw stands 0.25 in off the part: the clamp again
    # closes 0.5 in and leaves the part where it was, clamped.
    tol = make.promises
    b, r = run_in(make, HOLD_CELL, RECLAMP)
    opening, clamp = r.trace
    assert opening.result.termination is Termination.POSITION
    assert opening.result.displacement("VG") == tol.near(0.5 * INCH, tol.position)
    assert clamp.result.termination is Termination.FORCE
    assert clamp.result.displacement("VG") == tol.near(-0.5 * INCH, tol.grip)
    assert b.position("VG") == tol.near(0.75 * INCH, tol.grip)
    assert clamp.result.forces.vg == tol.tripped(10.0, tol.overshoot_grip)
    jawed = b.world.parts["JAWED"]
    assert jawed.holder == "VISE"
    assert jawed.pose.translation[1] == tol.near(-6.0 * INCH, tol.contact)


@every_backend
def test_the_vise_and_the_grip_open_from_their_squeeze_under_the_default_emergency_stop(make):
    # The vise clamps JAWED and the hand holds HELD from the start, at CLAMP_FORCE
    # (20 N) and GRIP_FORCE: opening either lets go, and its squeeze, as high as
    # the default EMERGENCY-STOP (20 N), does not stop it.
    tol = make.promises
    b, r = run_in(make, HOLD_CELL, "(CHANGE VG BY 0.5)\n(CHANGE G BY 0.2)")
    vise, grip = r.trace
    assert vise.result.termination is Termination.POSITION and grip.result.termination is Termination.POSITION
    assert vise.result.displacement("VG") == tol.near(0.5 * INCH, tol.position)
    assert grip.result.displacement("G") == tol.near(0.2 * INCH, tol.position)
    assert b.world.parts["JAWED"].holder is None and b.world.parts["HELD"].holder is None


@every_backend
def test_the_jaws_clamp_a_part_the_hand_holds_and_keep_it_when_the_hand_lets_go(make):
    # The hand holds JAWED centred between jaws 1.5 in apart: the jaws close on
    # it at its width, and it stays clamped, where it is, as the hand opens and rises.
    tol = make.promises
    program = ("(SETQ EMERGENCY-STOP (NEWTON 30))\n(MOVE VG TO 0 WHILE (VGFORCE < (NEWTON 10)))\n"
               "(CHANGE G BY 0.2)\n(CHANGE Z BY 0.5)")
    b, r = run_in(make, IN_VISE_CELL, program)
    clamp, release, rise = r.trace
    assert clamp.result.termination is Termination.FORCE
    assert b.position("VG") == tol.near(0.75 * INCH, tol.grip)
    assert release.result.termination is Termination.POSITION and rise.result.termination is Termination.POSITION
    jawed = b.world.parts["JAWED"]
    assert jawed.holder == "VISE"
    assert jawed.pose.translation[2] == tol.near(1.52 * INCH, tol.contact)
    assert b.forces().vg == tol.near(10.0, tol.overshoot_grip + tol.grip_noise)


@every_backend
def test_the_clamped_part_turns_with_the_base_and_the_jaws_and_meets_neither(make):
    # VRY turns the vise, base and jaws together, with JAWED clamped in it: no
    # solid of the cell enters another.
    tol = make.promises
    b, r = run_in(make, HOLD_CELL, "(CHANGE VRY BY (DEGREES 30))")
    (turn,) = r.trace
    assert turn.result.termination is Termination.POSITION
    assert turn.result.displacement("VRY") == tol.near(math.radians(30), tol.angle)
    assert b.world.parts["JAWED"].holder == "VISE"
    assert b.penetration.between("JAWED", "VISE") <= tol.inside + tol.contact


@every_backend
def test_a_jaw_stopping_on_a_part_puts_no_force_on_the_hand_moving_in_the_air(make):
    # The jaws re-clamp JAWED while the hand rises with HELD in free air: the
    # squeeze is VGFORCE's, the wrist reads nothing.
    tol = make.promises
    program = ("(SETQ EMERGENCY-STOP (NEWTON 30))\n(CHANGE VG BY 0.5)\n"
               "(SIMULT (MOVE VG TO 0 WHILE (VGFORCE < (NEWTON 10))) (CHANGE Z BY 0.4))")
    b, r = run_in(make, HOLD_CELL, program)
    _open, both = r.trace
    f = both.result.forces
    assert both.result.termination is Termination.FORCE
    assert f.vg == tol.tripped(10.0, tol.overshoot_grip)
    assert max(abs(f.x), abs(f.y), abs(f.z)) <= tol.quiet


# --- forces at a jam, and the reading after a motion ------------------------------------------


@every_backend
def test_at_a_jam_the_force_rises_on_the_driven_axis_and_the_complying_one_holds_its_own(make):
    # The closed fingers come down on a 30 degree incline (JAM_CELL), X complying:
    # a frictionless hand slides down it into the wall at its foot and jams
    # there, a physical one may stick on the incline.  Either way Z, driven,
    # pushes to its 5 N, and X, holding 0, reads 0 (not the incline's share).
    tol = make.promises
    b, r = run_in(make, JAM_CELL, "(CHANGE Z BY -0.2 WITH (AND (ZFORCE = 5) (XFORCE = 0)))\n(GETHF ZFORCE)",
                  X=-0.1, Y=0, Z=0.75, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    assert abs(rec.result.forces.z) == tol.tripped(5.0, tol.overshoot_guarded) and rec.result.forces.z < 0
    assert rec.result.forces.x == tol.near(0.0, tol.comply)
    assert r.value.si == tol.near(rec.result.forces.z, tol.noise)  # GETHF reads what the motion ended with


@every_backend
def test_after_an_emergency_stop_the_reading_is_the_one_the_motion_ended_with(make):
    # Driven into the wall (its face at x = -3.75 in) with Y and Z complying, the
    # hand is stopped by the emergency stop: GETHF reads what the trace records.
    tol = make.promises
    b, r = run(make, "(CHANGE X BY -1 WITH (AND (YFORCE = 0) (ZFORCE = 0)))\n(GETHF XFORCE)", X=-3, Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    assert abs(rec.result.forces.x) == tol.tripped(20.0, tol.overshoot_guarded)
    assert r.value.si == tol.near(rec.result.forces.x, tol.noise)
    assert b.forces().x == tol.near(rec.result.forces.x, tol.noise)


# --- SIMULT: every axis at its own speed, the hand and the vise together --------------------------


@every_backend
def test_in_a_simult_each_axis_moves_at_its_own_speed_to_its_own_destination(make):
    # The closed fingers, 0.2 in above the block, go down by at most 0.3 in while
    # R turns 10 degrees: R, independently servoed (thesis V.1.3), arrives before
    # Z meets the block and turns its whole 10 degrees, not the 2/3 of them a
    # straight-line interpolation would have turned when Z stopped.
    tol = make.promises
    b, r = run(make, "(SIMULT (CHANGE Z BY -0.3 WHILE (ZFORCE < DETECT-CONTACT)) (CHANGE R BY (DEGREE 10)))", Z=1, G=0)
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    assert b.position("Z") == tol.near(0.8 * INCH, tol.contact)
    assert b.position("R") == tol.near(math.radians(10), tol.angle + 1e-12)


@every_backend
def test_a_simult_turns_and_grips_at_once(make):
    tol = make.promises
    b, r = run(make, "(SIMULT (CHANGE R BY (DEGREE 30)) (CHANGE G BY -0.5))", X=2, Z=3, G=1)
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION
    assert b.position("R") == tol.near(math.radians(30), tol.angle + 1e-12)
    assert b.position("G") == tol.near(0.5 * INCH, tol.position)


@every_backend
def test_a_simult_moves_the_hand_and_the_vise_at_once(make):
    # Up with the part the hand holds while the vise opens on the one it clamps.
    tol = make.promises
    b, r = run_in(make, HOLD_CELL, "(SETQ EMERGENCY-STOP (NEWTON 30))\n(SIMULT (CHANGE Z BY 0.5) (CHANGE VG BY 0.5))")
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION
    assert (b.position("Z"), b.position("VG")) == (tol.near(3.3 * INCH, tol.position), tol.near(1.25 * INCH, tol.position))
    assert b.world.parts["HELD"].holder == "HAND" and b.world.parts["JAWED"].holder is None
    assert b.world.parts["HELD"].pose.translation[2] == tol.near(3.5 * INCH, tol.contact)


# --- compliance in rotation (thesis V.1.1, fig. 5.2: MATE and PUSH-INTO) ---------------------------


@every_backend
def test_r_complies_while_the_hand_pushes_and_turns_the_fingers_flat_on_a_wall(make):
    # The open fingers (1 in apart), turned 5 degrees off the wall's face, are
    # pushed into it with R holding no torque: the leading corner, 0.74 in from
    # the hand's axis, meets the face and R yields until both fingers lie flat on
    # it (R at 90 degrees, the fingers' 0.1 in thickness from the face); then X
    # pushes to its 3 N.
    tol = make.promises
    b, r = run(make, "(CHANGE X BY -0.3 WITH (AND (XFORCE = (NEWTON 3)) (RFORCE = 0)))",
               X=-3.5, Z=1.3, G=1, R=math.pi / 2 + math.radians(5))
    (rec,) = r.trace
    assert rec.result.termination is Termination.FORCE
    assert abs(rec.result.forces.x) == tol.tripped(3.0, tol.overshoot_guarded)
    # Flat to the contact's precision at the corner, 0.74 in out.
    assert b.position("R") == tol.near(math.pi / 2, tol.angle + tol.contact / (0.74 * INCH))
    assert b.position("X") == tol.near((-3.75 + 0.05) * INCH, tol.contact)
    assert "WALL" in rec.result.contacts


@every_backend
def test_a_turn_with_a_pressing_axis_keeps_pressing_the_surface_it_turns_against(make):
    # The closed fingers lie along y, 0.01 in from the wall's face; R turns 5
    # degrees while X presses 1 N toward the wall: X seeks the face and yields
    # to the turning corner, ending where the turned fingers reach,
    # 0.25 sin 5 + 0.05 cos 5 in from the face, still pressing.
    tol = make.promises
    b, r = run(make, "(CHANGE R BY (DEGREE 5) WITH (AND (XFORCE = (NEWTON -1)) (YFORCE = 0)))\n(GETHF XFORCE)",
               X=-3.69, Z=1.3, G=0, R=math.pi / 2)
    (rec,) = r.trace
    assert rec.result.termination is Termination.POSITION
    assert b.position("R") == tol.near(math.pi / 2 + math.radians(5), tol.angle + 1e-12)
    reach = 0.25 * math.sin(math.radians(5)) + 0.05 * math.cos(math.radians(5))
    assert b.position("X") == tol.near((-3.75 + reach) * INCH, tol.contact)
    # The corner runs from the face at R's speed times its 0.255 in lever; a
    # complying axis following it lags by that speed over its admittance.
    lag = tol.comply_lag * ROTATION_SPEED_GUARDED * 0.255 * INCH
    assert r.value.si == tol.near(-1.0, tol.comply + lag)
