"""The kinematic backend: LLAMA's motions on exact geometry, without dynamics.

DESIGN.md 10: a backend of :class:`lama.sim.protocol.ManipulatorBackend` over a
:class:`lama.spatial.world.World`.  The hand is the thesis's disembodied hand
(IV.5, :meth:`lama.spatial.world.Manipulator.hand`): a wrist and two fingers;
the parts it holds move with it (``World.attach`` / ``World.moved``).  The
vise's jaws (VG) and its rotation about the table's y axis (VRY) move the
vise and the parts it clamps.  Collisions are decided by coal's signed
distance between the convex pieces of :class:`lama.spatial.intersection.Solid`
(true cylinders, circumscribed bores), the project's one collision model.

The model (deterministic; every constant is documented where it is defined, in
:mod:`~lama.sim.kinematic.contact`, :mod:`~lama.sim.kinematic.compliance` and
:mod:`~lama.sim.kinematic.backend`, and re-exported here):

- *Rigid stops.*  A motion moves its solids until one of them first touches
  something it moves toward.  Touching is a gap of at most
  :data:`CONTACT_GAP`; moving along a surface one already touches (a part held
  on the table and slid over it) is not moving toward it.  For a translation
  the first contact is found exactly: for two convex pieces the signed
  distance along a straight translation is a convex function of the distance
  travelled, so Newton's method from the start never passes the root, and a
  pair whose distance is not decreasing at the start never meets
  (:func:`~lama.sim.kinematic.contact.toi_translation`).  For a rotation the
  first contact is found by conservative advancement on the signed distance,
  bounded by the fastest closing speed along the separating direction
  (Mirtich's), and located to within :data:`PROBE_FRACTION` of the
  manipulator's RESOLUTION (:func:`~lama.sim.kinematic.contact.toi_general`).
- *Quasi-static force.*  Away from contact every reading is 0 (no gravity,
  no inertia) except the squeeze of a grip (or vise) that holds a part.  At a
  rigid stop the force rises from 0 (docs/semantics.md 7): the contacts push
  back with the least forces that resist the driven axes and leave each
  complying axis at its commanded force
  (:func:`~lama.sim.kinematic.compliance.jam_wrench`), so the force sits on
  the driven axis (exactly its threshold at a face normal to the motion), an
  oblique face shares it with the axes that hold still, and a complying axis
  carries none of it (a jam: a 30 degree incline into a wall, Z driven and X
  complying, reads its force on Z and 0 on X).  The wrist's torque is those
  forces' about the hand's origin, each at coal's witness point of its
  contact (one point per touching pair of pieces; for a face contact, one
  point of the face).  A grip or the vise pushes along its own axis, VRY about
  its own.  The motion ends by FORCE at the least force at which its WHILE
  condition fails, its WITH push force is reached, or a wrist reading or the
  moving axes' own reading reaches the emergency stop (forces EMERGENCY-STOP,
  torques the command's :attr:`~lama.sim.protocol.MotionCommand.torque_bound`;
  a grip's steady squeeze on a held part does not count); the readings
  reported, and read after the motion, are those at that force (the
  threshold).  If none of these happens below :data:`MAX_FORCE`, the servo's
  limit, the axes the force rises on stall there (the others go on) and the
  motion ends by TIME, :data:`STALL_TIME` seconds after the rest stopped
  (thesis V.3.2).  A motion whose WHILE condition fails at its start does not
  move: FORCE, no displacement, no time.
- *Compliance* (WITH (YFORCE = 0.) while X moves: Y complies).  An axis told
  to hold a force of 0 is free: contacts move it, nothing else does, and it
  carries no force.  When a contact would block the motion, the hand's
  velocity over the complying axes is changed to the least one that keeps
  every touching contact from closing (a small quadratic programme solved
  exactly by active sets,
  :func:`~lama.sim.kinematic.compliance.compliant_velocity`; a moving jaw or
  finger closes on the hand with its own velocity), so the hand slides along
  inclined surfaces and chamfers and stays where it was pushed; if no such
  velocity exists (a face square to the motion, a jam) the motion is blocked
  and the force rises as above.  An axis told to hold a non-zero force f
  presses: before the motion and every :data:`PRESS_SEGMENT_RESOLUTIONS`
  resolutions of travel it moves in the direction of f's sign until it touches
  (at most to its limit), at the physical backend's admittance speed
  (ADMITTANCE_TRANSLATION times ``|f|`` less COMPLY_DEADBAND, at most
  COMPLY_MAX_SPEED), then
  complies as a free axis; it reads f while it touches and 0 when there is
  nothing to press on.  A complying axis stops at its limit as at a wall.
- *Compliance in rotation* (thesis V.1.1, fig. 5.2: MATE's ``(CHANGE R BY
  (RADIAN -0.1) WITH (AND (XFORCE = f) (ZFORCE = 0) (YFORCE = -f)))``, PUSH-INTO's
  ``(RFORCE = 0)``).  A hand motion that turns R while X, Y or Z comply, or
  moves while R complies (holding a torque of 0, or pressing with one: R then
  turns at the physical rotational admittance's speed until it touches), or
  turns while an axis holds below a force limit (it yields once a jam's
  reading would pass the limit), goes in steps that move no
  point of the hand more than :data:`TURN_STEP_RESOLUTIONS` resolutions: the
  driven axes take their step, the complying ones the least correction (a
  rotation weighed by :data:`TURN_ROTATION_RADIUS`, the physical admittances'
  ratio) that keeps every contact, its signed distance linearised in X Y Z R,
  from closing (least-distance programming,
  :func:`~lama.sim.kinematic.compliance.least_correction`); the state reached
  is checked on the true distances and corrected again, the step halved where
  that fails.  A pressing axis's correction is the nearest to its press at its
  admittance speed over the step (so it advances as far as the contacts let
  it), and it reads f while a touching contact resists it.  Where no
  correction lets the driven step through the motion is blocked and the force
  rises as at any jam (R's torque held at 0 when R complies).  Compliance is
  instantaneous here: a complying axis follows whatever the geometry asks,
  where the physical backend's follows at its admittance and speed limit
  (docs/semantics.md 10).
- *Grip.*  Closing G moves the fingers toward each other.  A finger that meets
  a free part (one held by nothing) pushes it along (a centring grasp); when
  the part meets the other finger the grip is squeezing it: the force rises
  as at any stop and, when the motion ends by FORCE or TIME, the part is held
  (attached to the HAND) with that squeeze, which GFORCE then reads.  Closing
  on nothing stops at 0, the minimum, by POSITION.  Opening G releases every
  part the hand holds; a released part stays where it is (no gravity).  The
  vise's VG does the same with its two jaws, which move symmetrically about the
  vise's grip frame, each by half the change of opening (the world's
  :class:`lama.spatial.world.Vise`): a part between them is pushed to the
  centre and clamped (held by the VISE) when both squeeze it, whether the hand
  holds it or not (a part the hand holds, the hand standing still, slips along
  the fingers' pads to the centre); one the hand still holds stays HELD-BY the HAND, fixed to
  the vise as well (a hand motion is then a rigid stop), and is clamped when
  the hand opens (opening the vise leaves it in the hand).  Parts that start
  HELD-BY HAND or CLAMPED-BY VISE are squeezed from the start with the
  physical backend's :data:`~lama.sim.physics.constants.GRIP_FORCE` and
  :data:`~lama.sim.physics.constants.CLAMP_FORCE`
  (:class:`KinematicOptions`), which GFORCE and VGFORCE read (importing them
  loads the physical package, MuJoCo with it).  VRY turns the jaws and what they clamp about
  the table's y axis through the vise's grip frame, while the base stays on
  the table and is no obstacle to what the jaws turn.  A hand motion does not
  push parts: a part in the way is a rigid stop.  The hand's own pieces (the
  fingers slide under the wrist) and the vise's never collide with each other.
- *Limits.*  A target of X Y Z R or VRY beyond its limit is refused
  (:class:`~lama.sim.protocol.MotionRejected`) before anything moves, unless
  its distance is a maximum (a guarded, pushing or WITH motion,
  :attr:`~lama.sim.protocol.AxisMotion.distance_is_maximum`, appendix 1: it
  "serves as a maximum"): then it is cut to the limit, where the axis stops by
  POSITION if nothing stopped it first (docs/semantics.md 8).  G and VG targets
  are clamped to their range (fingers close fully, open fully).  A
  force-driven motion with no distance pushes at most to the axis's limit.
- *SIMULT and time.*  Each axis moves at its own speed, the physical
  backend's (:data:`SPEED_FREE`, :data:`ROTATION_SPEED_FREE`,
  :data:`GRIP_SPEED_FREE`, or the ``*_GUARDED`` ones for a motion with a force
  test), independently servoed (thesis V.1.3): the motion is a sequence of
  phases, each ending where an axis arrives, and an axis that has arrived holds
  while the others go on.  Hand and vise axes, R and G, VRY and VG move
  together in one SIMULT (a finger slides along the turning hand's x, a jaw
  along the turning vise's y).  A motion's duration is its phases', plus
  :data:`STALL_TIME` (:attr:`KinematicOptions.stall_time`) when it ends by TIME.
- *Errors.*  The backend starts from a trial's :class:`lama.sim.start.StartState`,
  the same draw the physical backend starts from: the parts and the vise where
  their drawn errors put them, the hand at its commanded position plus the
  drawn positioning error (its encoders read the commanded position, without
  the error).  Motions are then exact (no RESOLUTION rounding), readings exact
  (the drawn sensor bias and noise are the physical sensor's).
- *Complying within a range* (:attr:`~lama.sim.protocol.MotionCommand.comply_range`,
  docs/semantics.md 3).  A range that holds 0 (WITH (ZFORCE < 1): a force
  limit) leaves the axis holding still until, at a block, its reading would
  pass the range before anything ends the motion; from there it complies as a
  free axis and reads the bound it passed while a contact pushes it.  A range
  that does not (WITH (ZFORCE > 2)) presses with its bound nearest 0, as above,
  never yields back, and holds at a jam (its reading may rise past the bound).
- *Pose samples* (for replay, docs/views.md): with a sampler set
  (:meth:`KinematicBackend.set_sampler`) the axes are kept after every step of
  a motion's computation and interpolated linearly between those keyframes
  (every axis moves at a constant velocity between two events) at the
  sampler's rate of simulated time; the solids follow the axes exactly.
- Not modelled: rotations other than R and VRY, friction, pushing by the
  hand; complying within a range while R turns or complies (refused), pressing
  with a torque (RFORCE other than 0 while R complies, refused), complying in
  rotation while the grip or the vise moves (refused).
"""

from lama.sim.kinematic.backend import (
    GRIP_SPEED_FREE,
    GRIP_SPEED_GUARDED,
    MAX_EVENTS,
    PRESS_SEGMENT_RESOLUTIONS,
    ROTATION_SPEED_FREE,
    ROTATION_SPEED_GUARDED,
    SPEED_FREE,
    SPEED_GUARDED,
    STALL_TIME,
    TURN_CORRECTIONS,
    TURN_MIN_STEP,
    TURN_ROTATION_RADIUS,
    TURN_STEP_RESOLUTIONS,
    KinematicBackend,
    KinematicOptions,
)
from lama.sim.kinematic.compliance import MAX_FORCE
from lama.sim.kinematic.contact import CONTACT_GAP
from lama.sim.protocol import DEFAULT_REACH_Z, DEFAULT_START_HEIGHT
from lama.tolerances import NORMAL_SNAP, PROBE_FRACTION, SLOPE_EPS

__all__ = [
    "CONTACT_GAP",
    "DEFAULT_REACH_Z",
    "DEFAULT_START_HEIGHT",
    "KinematicBackend",
    "KinematicOptions",
    "MAX_EVENTS",
    "MAX_FORCE",
    "NORMAL_SNAP",
    "PRESS_SEGMENT_RESOLUTIONS",
    "PROBE_FRACTION",
    "SLOPE_EPS",
    "GRIP_SPEED_FREE",
    "GRIP_SPEED_GUARDED",
    "ROTATION_SPEED_FREE",
    "ROTATION_SPEED_GUARDED",
    "SPEED_FREE",
    "SPEED_GUARDED",
    "STALL_TIME",
    "TURN_CORRECTIONS",
    "TURN_MIN_STEP",
    "TURN_ROTATION_RADIUS",
    "TURN_STEP_RESOLUTIONS",
]
