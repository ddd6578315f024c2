"""The physical backend: LLAMA's motions on a MuJoCo simulation of the Little Robot.

DESIGN.md 10 and 11: the judge of every planner.  :class:`PhysicsBackend` is a
:class:`lama.sim.protocol.ManipulatorBackend` over the model of
:mod:`lama.sim.mjcf`: the thesis's Little Robot (I.1; appendix 1: hand axes X Y
Z R G, vise VRY VG) with a wrist force/torque sensor, the parts as rigid bodies
of their exact convex pieces, gravity, friction and contact at the settings
measured in ../shared/PHYSICS.md.

The controller (thesis V.3.2, appendix 1), at 1 kHz (:data:`CONTROL_PERIOD`),
ten physics steps a tick:

- Every axis is a position servo (a MuJoCo position actuator, integrated every
  0.1 ms: the servo amplifier) whose set point the controller moves.  A driven
  axis's set point travels to its target with a trapezoidal profile at the
  axis's speed: :data:`SPEED_FREE` for a motion bounded only by the emergency
  stop, :data:`SPEED_GUARDED` for one with a WHILE test, a WITH push or a
  complying axis (rotations and the grip likewise).  The set point never runs
  further ahead of the axis than its servo's force limit over its stiffness
  (a saturated amplifier).
- *Guarded motions* (WHILE): the tests are evaluated on every tick's reading;
  the motion stops on the first tick a test fails (FORCE), and each stopped
  axis then holds where it is, for :data:`STOP_SETTLE_TIME` while the contact
  relaxes.  The emergency stop bounds the wrist's readings and those of the
  axes the motion moves (a grip's steady squeeze does not stop a hand motion).
- *Force-driven pushes* (WITH on the axis's own force): the axis moves toward
  its maximum displacement (or its limit) and stops by FORCE on the first tick
  the magnitude of its force reaches the push force.  It then holds its set
  point where the stop left it, beyond the contact by the compression the push
  made (here mostly its servo's: the push over the servo's stiffness), so it
  goes on pushing: the reading after the stop is the push's force (the
  protocol's convention).  The other axes hold where they are, as after a
  guarded stop.
- *Compliance* (WITH (YFORCE = f) while others move): each complying axis is
  servoed to its force by admittance: its set point moves at
  ``-K (reading - f)`` (:data:`ADMITTANCE_TRANSLATION`,
  :data:`ADMITTANCE_ROTATION`), at most :data:`COMPLY_MAX_SPEED`, with a
  deadband of :data:`COMPLY_DEADBAND` (:data:`COMPLY_DEADBAND_TORQUE`).  X, Y, Z and R
  may comply, with hand motions and with vise motions alike.
- *SIMULT*: the axes move together, each at its own speed (the Little Robot's
  axes are servoed independently, thesis V.1.3); the motion ends when every axis
  has reached its target (POSITION) or on the first test that ends it.
- *TIME*: a motion during which no driven or complying axis has moved more than
  :data:`STALL_DISTANCE` (a rotation: :data:`STALL_ANGLE`) in the last
  :data:`STALL_TIME` seconds has stalled (a jam: the servos saturate against it
  and no test trips) and is aborted (thesis V.3.2).  :data:`MAX_MOTION_TIME`
  bounds any motion.

Readings (the protocol's conventions: the force the manipulator exerts, table
axes, torques about the hand's origin between the fingertips):

- the wrist sensor's force and torque (the force the arm exerts on the hand
  body, so the hand's contacts and what it holds, its inertia included) less
  the weight of the hand and of what it holds (a tared, payload-compensated
  sensor: see "What the reading subtracts" below), plus a bias
  sampled once per run uniformly within :data:`SENSOR_BIAS_FORCE` /
  :data:`SENSOR_BIAS_TORQUE` and Gaussian noise of :data:`SENSOR_NOISE_FORCE` /
  :data:`SENSOR_NOISE_TORQUE` on every tick (MuJoCo's sensors are noiseless);
- GFORCE: the grip servo's squeeze (positive pressing); VGFORCE likewise for
  the vise; VRYFORCE: the vise servo's torque.  Noise of :data:`SENSOR_NOISE_GRIP`.

What the reading subtracts.  The weight of a part is compensated from the
moment the hand holds it (it touches both fingers while the grip squeezes, as
the backend finds at the end of each motion: so from the end of the grip
that closed on it), whatever else still carries it, because that is what a
payload-compensated wrist sensor does: the controller knows its payload, not
the contact forces on it.  While a support still carries a held part the
reading is therefore minus its weight along z (the hand seems to press it down
with its weight: -0.50 N for the 51 g block gripped on the table), and it comes
to 0 as a lift takes the weight off the support.  A guard above the weight
(DETECT-CONTACT, 4 oz, 1.11 N, against the block's 0.50 N) lifts a part gripped
on its support; a lighter guard would stop such a lift on its first tick, as it
would on a real payload-compensated arm.

Positioning error (the manipulator's ACCURACY and RESOLUTION, thesis I.1): each
of X, Y and Z has a constant error sampled uniformly within the ACCURACY: the
hand really is at its commanded position plus that error (the start too, with
what it holds).  Targets are rounded to the RESOLUTION, and positions are read
through encoders of that resolution (a rotation's resolution is the
RESOLUTION over :data:`ROTATION_RADIUS`).  R, G and the vise have no offset.

Uncertainty of the parts (LANGUAGE.md 4: "physical runs sample inside it"):
each part's declared UNCERTAINTY is sampled uniformly: a displacement within
POSITION along each table axis and a rotation within ANGLE about the vertical
(and within TILT about x and y) through the part's origin.  A part resting on
something keeps its support (its z error and tilt are 0).  A part clamped in the
vise carries the vise with it (the jaws keep it square: the sampled error moves
the whole vise and what it clamps).  A part held in the hand is not sampled
(the hand's positioning error moves it).

Grasping (thesis IV.4, IV.6).  The fingers close symmetrically (a centring
grasp); a part touching both fingers while the grip squeezes is held.  Three
grasp models (:attr:`PhysicsOptions.grasp`):

- ``"friction"`` (the default): the part is held by the fingers' friction only
  (mu 0.8 and :data:`lama.sim.mjcf.GRIP_SOLIMP` on the pads, 15 N; PHYSICS.md: that held a
  pin through Inoue's insertion, 20/20 assembled).  It can slip, turn and creep in
  the grip as the contact physics says (the Little Robot's fingers are 0.1 in
  wide: a pin gripped across them turns under a wedging moment); it is the
  honest model, and the default because it is.
- ``"weld"``: the part is welded to the hand where it was gripped, so the grip
  does not creep.  It slips when
  the grip cannot hold: on every tick the load the rest of the world puts on
  the part (its contact forces other than the fingers', and its weight) is
  compared with what friction at the fingers can hold, ``2 mu squeeze`` across
  the squeeze axis and ``2 mu squeeze`` times :data:`GRIP_TORSION_RADIUS` about
  it; beyond either the weld lets go and the fingers' own friction contacts
  (still squeezing) govern, so the part slides; it is welded again where it is
  once the load has stayed below :data:`REGRIP_FRACTION` of the limit for
  :data:`REGRIP_TICKS` ticks.
- ``"rigid"``: the weld without slipping (PHYSICS.md's rigid grasp: a peg that
  cannot turn in the hand, which jams where the geometry says).

The vise (:attr:`PhysicsOptions.clamp`) holds the same two ways.  Its default is
``"weld"``: a clamped part is welded to the vise and its contacts with the vise
are switched off (MuJoCo's cost is in those contacts: a block of nine convex
pieces between two jaws makes some fifty, and welding it makes the simulation
about three times faster), VGFORCE reads the squeeze it was clamped with, and it
slips as the weld grasp does (``2 mu squeeze`` across the jaws' axis and that
times :data:`CLAMP_TORSION_FRACTION` of the jaws' smaller side about it), after
which the jaws' friction contacts, squeezing again, hold it for the rest of the
clamp.  ``"friction"`` keeps the jaws' contacts all along.

The pads.  MuJoCo scales a contact's stiffness with the inertia it acts on, so
at a constant impedance of 0.9999 (as every other contact's) a pad pressing on something heavy hardly sinks into it: the
51 g block squeezed with 5 N a tenth of a micrometre, the fingertips of the
0.5 kg carriage pressing on the table a few nanometres.  A tilt of the part by
tens of microradians across a pad's 12.8 mm, or one timestep's travel at the
residual speeds, is more than that, so the pads' flat contacts flickered on and off.  A
block gripped on the table (seed 0: the hand's 35 um offset makes the first
finger push it across the table before the second meets it) bore on one pad's
top edge and on the other's bottom edge; the squeeze's couple turned it over to
the opposite edges, the grip's servo (its set point 0.25 mm inside the part)
drove the fingers 15-25 um into it after it, and it never came to rest (noise
off, every axis holding for 0.3 s after the grip: the block rocked between -720
and +190 urad, 19 um in x and 14 um in z; the wrist read XFORCE -7.9 to 1.2 N
and ZFORCE 0 to -6.8 N, past DETECT-CONTACT's 1.11 N on 132 of the 300 ticks;
a guarded lift stopped on its first tick).  Fingertips sliding on the table
under a 2 N press lost contact on one tick in six (ZFORCE's standard
deviation 0.9 N).  :data:`lama.sim.mjcf.GRIP_SOLIMP` gives the pads a compliant skin instead:
their impedance rises from 0.9 at first touch to 0.9999 at 2 um (MuJoCo's
solimp ramp), so a heavy part sinks a micrometre or two into them and its load
spreads over their faces (the same run: the block still within 0.4 um, its
tilt within 4 urad, XFORCE -0.26 to -0.18 N and ZFORCE -0.80 to -0.72 N, the
weight's -0.50 N included; the press slides on the table with ZFORCE steady
within 0.01 N), while the 1.6 g pin sinks through the skin (2 um at 15 N)
and is held as hard as before (Inoue's campaign: 20/20, pin-block
penetration at most 2.42 um, as before).  The other contacts keep the model's
impedance: the bore's clearance needs it.

A part held at the start (holder HAND in the World) is gripped with
:attr:`PhysicsOptions.grip_force`: the fingers are placed on it and the weld
holds it for :data:`SETTLE_TIME` while the squeeze ramps up (in the friction
model the weld is then released).  A part clamped at the start (holder VISE)
is squeezed by the jaws with :attr:`PhysicsOptions.clamp_force`.

Penetration is measured geometrically on every control tick
(:attr:`PhysicsOptions.penetration_every`), never from MuJoCo's reported depths
(PHYSICS.md: those report points at the far end of a bore box, 12-25 um deep,
where the true overlap is below 1.5 um).  The pairs MuJoCo finds in contact are
measured on the true solids (:func:`cylinder_depth`, :func:`polytope_depth`):
a true cylinder against a convex piece (its planes first: exact for a face
contact and a cheap rejection; then coal's signed distance of the true
cylinder), or two convex pieces (the separating axis theorem, exact).  MuJoCo
meshes a cylinder as its fine inscribed polygon
(within :data:`lama.tolerances.CYLINDER_SAGITTA`), so a true overlap it does not
see as a contact is at most that deep.  :attr:`PhysicsBackend.penetration`
reports the deepest per pair of solids since the start settled (or the last
reset); when it exceeds a fraction of the clearance, a "success" is a
soft-contact false pass.

The final state: :attr:`PhysicsBackend.world` is the cell now (parts at their
simulated poses, what the hand and the vise hold attached), for
:func:`lama.constraints.evaluate.evaluate`.

Not modelled: rotations RX, RY, VRX, VRZ (the Little Robot lacks them); errors
of R, G and the vise; the servos' own dynamics beyond a stiff position loop.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace
from types import MappingProxyType
from typing import Mapping

import coal
import mujoco
import numpy as np

from lama.errors import LamaModelError
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame, rot_x, rot_y, rot_z
from lama.sim import mjcf
from lama.sim.protocol import (
    AXIS_FIELD,
    ManipulatorViews,
    AllOf,
    Forces,
    MotionCommand,
    MotionRejected,
    MotionResult,
    Termination,
)
from lama.spatial.intersection import Solid
from lama.spatial.world import INCH, Placed, World
from lama.tolerances import DIRECTION_EPS, LENGTH_EPS, OVERLAP_EPS

# --- the controller's constants (new tolerances and gains of this package) ---------------------

#: The controller's period, seconds (1 kHz); the physics runs TIMESTEP under it.
CONTROL_PERIOD = 1e-3
#: Speeds of a motion bounded only by the emergency stop: X Y Z (m/s), R and VRY
#: (rad/s), G and VG (m/s).
SPEED_FREE = 10e-3
ROTATION_SPEED_FREE = 0.5
GRIP_SPEED_FREE = 10e-3
#: Speeds of a guarded, force-driven or complying motion (PHYSICS.md: 2 mm/s
#: approaches; thresholds and speeds of 2-10 mm/s made little difference).
SPEED_GUARDED = 2e-3
ROTATION_SPEED_GUARDED = 0.1
GRIP_SPEED_GUARDED = 5e-3
#: Acceleration of a set point's profile: m/s^2 (rad/s^2 for rotations, per
#: :data:`ROTATION_RADIUS`).
ACCELERATION = 0.1
#: Admittance gains of complying axes: (m/s)/N and (rad/s)/(N m) (PHYSICS.md:
#: 1e-3 to 5e-3 (m/s)/N made little difference).
ADMITTANCE_TRANSLATION = 2e-3
ADMITTANCE_ROTATION = 50.0
#: The fastest a complying axis moves: m/s (rotations: this over ROTATION_RADIUS).
COMPLY_MAX_SPEED = 5e-3
#: A complying axis whose force is within this of its goal does not move (N,
#: N m): without it the sensor's bias (SENSOR_BIAS_*) drives a complying axis
#: in free space (2e-3 (m/s)/N times 0.02 N is 40 um/s).  The thesis's servo
#: to a force also stops "within some global value of the force destination"
#: (V.1.1).
COMPLY_DEADBAND = 0.1
COMPLY_DEADBAND_TORQUE = 1e-3
#: A motion is stalled when no axis moved more than this in STALL_TIME (metres;
#: the thesis's "without perceptible motion", one RESOLUTION step) ...
STALL_DISTANCE = 0.001 * INCH
#: ... or, for rotations, this (radians).
STALL_ANGLE = 1e-3
#: Seconds without perceptible motion after which a motion is aborted (TIME).
STALL_TIME = 0.25
#: The longest any motion runs, seconds of simulated time (then TIME).
MAX_MOTION_TIME = 60.0
#: After a motion stopped on a contact (FORCE, TIME) the axes hold where they
#: stopped for this long (seconds) while the contact force relaxes, so that the
#: next motion's tests start from the reading at rest, not from the one that
#: stopped this motion (which MotionResult.forces reports); a push that reached
#: its force goes on pushing meanwhile (module notes).
STOP_SETTLE_TIME = 0.02
#: The radius (metres) that turns a rotation into a length: the RESOLUTION of
#: R and VRY is the manipulator's over it, and rotation speeds are per it.
ROTATION_RADIUS = 1.0 * INCH
#: A driven axis has reached its target when within this fraction of the
#: RESOLUTION of it (its encoder cannot tell closer).
POSITION_FRACTION = 0.5
#: Sensor bias (sampled once a run, uniform within +-) and noise (standard
#: deviation, every tick): newtons, newton-metres.
SENSOR_BIAS_FORCE = 0.02
SENSOR_BIAS_TORQUE = 2e-4
SENSOR_NOISE_FORCE = 0.01
SENSOR_NOISE_TORQUE = 1e-4
SENSOR_NOISE_GRIP = 0.02
#: The squeeze (N) of a grip and of the vise on the parts they hold at the start
#: (the grip's: PHYSICS.md's 15 N).
GRIP_FORCE = 15.0
CLAMP_FORCE = 20.0
#: A part touching both fingers (jaws) is held while the squeeze exceeds this (N).
HOLD_MIN_SQUEEZE = 0.1
#: A held part at the start must be centred between the fingers within this (m).
GRASP_CENTRE_TOL = 1e-5
#: Seconds the start is simulated before the first motion, the grasps welded,
#: so that squeezes build and parts settle; the squeezes ramp up over the first
#: SETTLE_RAMP seconds (a step would slam the pads into the parts).
SETTLE_TIME = 0.04
SETTLE_RAMP = 0.02
#: The weld grasp model: the lever (m) of the fingers' friction about the
#: squeeze axis (half a pad's narrower side would be the most; a quarter is
#: taken), and the fraction of the grip's limit below which a slipped part is
#: welded again.
GRIP_TORSION_RADIUS = 0.25 * 0.1 * INCH
REGRIP_FRACTION = 0.8
#: ... for this many control ticks in a row (a slipping part bounces off what
#: loads it; re-welding on the first light tick would let it slip by a tick at a
#: time).
REGRIP_TICKS = 50
#: The weld clamp model: the lever (m) of the jaws' friction about their
#: squeeze axis, as a fraction of the jaws' smaller side.
CLAMP_TORSION_FRACTION = 0.25


_TRANSLATIONS = ("X", "Y", "Z")
_ROTATIONS = ("R", "VRY")
_GRIPS = ("G", "VG")
_ALL = ("X", "Y", "Z", "R", "G", "VRY", "VG")
_FIELD_OF = {"X": 0, "Y": 1, "Z": 2, "R": 5}


@dataclass(frozen=True)
class PhysicsOptions:
    """Every knob of a physical run (defaults: the module constants).

    ``grasp`` (the hand): ``"friction"``, ``"weld"`` or ``"rigid"``; ``clamp``
    (the vise): ``"friction"`` or ``"weld"`` (the module notes).  ``sample_uncertainty``,
    ``positioning_error``, ``sensor_noise``: switch the sampled errors off for
    tests on nominal geometry.  ``penetration_every``: control ticks between
    penetration measurements (1: every tick; 0: never).  ``record``: keep a
    :class:`TickSample` per control tick of the last motion
    (:attr:`PhysicsBackend.trace`).
    """

    grasp: str = "friction"
    clamp: str = "weld"
    grip_force: float = GRIP_FORCE
    clamp_force: float = CLAMP_FORCE
    sample_uncertainty: bool = True
    positioning_error: bool = True
    sensor_noise: bool = True
    stall_time: float = STALL_TIME
    penetration_every: int = 1
    speed_free: float = SPEED_FREE
    speed_guarded: float = SPEED_GUARDED
    record: bool = False

    def __post_init__(self):
        if self.grasp not in ("friction", "weld", "rigid"):
            raise ValueError(f"expected a grasp model of friction, weld or rigid, found {self.grasp}")
        if self.clamp not in ("friction", "weld"):
            raise ValueError(f"expected a clamp model of friction or weld, found {self.clamp}")
        if self.penetration_every < 0:
            raise ValueError("expected penetration_every >= 0")


@dataclass(frozen=True)
class TickSample:
    """One control tick of a motion: the simulated time, every axis's true
    position, the reading the controller saw, and what the hand (and what it
    holds) touched."""

    time: float
    positions: Mapping[str, float]
    forces: Forces
    touching: tuple[str, ...]


@dataclass(frozen=True)
class SampledErrors:
    """What a run's seed drew: the hand's X Y Z offsets (metres), the wrist sensor's
    bias (fx fy fz tx ty tz), each sampled part's pose error (a world-to-world
    frame applied to its nominal pose) and the vise's."""

    hand: tuple[float, float, float]
    sensor_bias: tuple[float, ...]
    parts: Mapping[str, Frame]
    vise: Frame

    def __post_init__(self):
        object.__setattr__(self, "parts", MappingProxyType(dict(self.parts)))


@dataclass(frozen=True)
class PenetrationReport:
    """The deepest geometric penetration (metres) of each pair of solids that met,
    keyed by their names in order, and the deepest of all with its pair."""

    pairs: Mapping[tuple[str, str], float]

    def __post_init__(self):
        object.__setattr__(self, "pairs", MappingProxyType(dict(self.pairs)))

    @property
    def deepest(self) -> float:
        return max(self.pairs.values(), default=0.0)

    @property
    def deepest_pair(self) -> tuple[str, str] | None:
        return max(self.pairs, key=self.pairs.get) if self.pairs else None

    def between(self, a: str, b: str) -> float:
        """The deepest penetration between ``a`` and ``b`` (0 if they never overlapped)."""
        return self.pairs.get(tuple(sorted((a, b))), 0.0)


# --- penetration on the true solids ------------------------------------------------------------

#: coal's GJK and EPA run to this (metres), as in lama.spatial.intersection.
DEPTH_TOLERANCE = LENGTH_EPS


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products (broadcasting), cheaper than numpy.cross on small arrays."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _unit_rows(a: np.ndarray) -> np.ndarray:
    n = np.sqrt(np.einsum("ij,ij->i", a, a))
    keep = n > DIRECTION_EPS
    return a[keep] / n[keep, None]


def _fibonacci_sphere(n: int) -> np.ndarray:
    """``n`` unit vectors spread evenly over the sphere (a Fibonacci lattice)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    rho = np.sqrt(1.0 - z * z)
    return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])


def _cylinder_overlap(U: np.ndarray, V: np.ndarray, c: np.ndarray, a: np.ndarray, r: float, h: float) -> np.ndarray:
    """The overlap along each unit row of U between the polytope of vertices V and
    the cylinder (centre c, unit axis a, radius r, half length h): the polytope's
    greatest extent along u less the cylinder's least (the distance the cylinder
    must move along u to separate).  Each is an upper bound of the penetration depth."""
    hp = (U @ V.T).max(axis=1)
    au = U @ a
    perp = np.sqrt(np.maximum(1.0 - au * au, 0.0))
    return hp - (U @ c - h * np.abs(au) - r * perp)


def _request() -> coal.DistanceRequest:
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    req.gjk_tolerance = DEPTH_TOLERANCE
    req.epa_tolerance = DEPTH_TOLERANCE
    return req


_REQUEST = _request()


def _axis_rotation(a: np.ndarray) -> np.ndarray:
    """A rotation taking z to the unit vector ``a``."""
    from lama.geometry.frame import rotation_between

    return rotation_between((0.0, 0.0, 1.0), a)


def _coal_convex(vertices: np.ndarray):
    points = coal.StdVec_Vec3s()
    points.extend(list(np.ascontiguousarray(vertices, dtype=float)))
    return coal.Convex.convexHull(points, True, "Qt")


def _coal_depth(ga, Ra, ta, gb, Rb, tb) -> tuple[float, np.ndarray]:
    """coal's penetration depth of two shapes at (R, t) (0 if apart) and the
    direction it found (which, in shallow contacts, is sometimes not the one of
    least overlap although the depth is right)."""
    res = coal.DistanceResult()
    d = coal.distance(ga, coal.Transform3s(Ra, ta), gb, coal.Transform3s(Rb, tb), _REQUEST, res)
    n = np.array(res.normal, dtype=float)
    norm = float(np.linalg.norm(n))
    return max(-float(d), 0.0), (n / norm if norm > 0 else np.array([1.0, 0.0, 0.0]))


def _cylinder_pair(c, a, r, h, V, N, E, floor, cylinder_shape, cylinder_rotation, polytope_shape) -> float:
    """The cylinder's depth into the polytope: coal's, capped by the least overlap
    over the planes' normals, the axis, the axis across each edge, the radii to
    the vertices and the direction coal found (each an upper bound)."""
    planes = float(_cylinder_overlap(N, V, c, a, r, h).min())
    if planes <= floor:
        return max(planes, 0.0)
    depth, n = _coal_depth(cylinder_shape, cylinder_rotation, c, polytope_shape, np.eye(3), np.zeros(3))
    w = V - c
    radial = _unit_rows(w - np.outer(w @ a, a))
    ex = _unit_rows(_cross(E, a[None, :]))
    cands = np.vstack([n[None, :], -n[None, :], a[None, :], -a[None, :], ex, -ex, radial, -radial])
    return max(min(depth, planes, float(_cylinder_overlap(cands, V, c, a, r, h).min())), 0.0)


def cylinder_depth(c, a, r: float, h: float, vertices: np.ndarray, normals: np.ndarray, edges: np.ndarray,
                   floor: float = 0.0, polytope=None) -> float:
    """How deep the true cylinder (centre ``c``, unit axis ``a``, radius ``r``, half
    length ``h``) penetrates the convex polytope of ``vertices`` with outward face
    ``normals`` (``edges``: its unit edge directions), all in one frame; 0 if apart.

    First the polytope's planes: the overlap along each face normal bounds the
    depth from above (exact for a face contact: a pin against a bore's flat), and
    one that is not positive separates them.  When the planes leave room for more,
    the depth is coal's signed distance of the true cylinder and the polytope
    (GJK and EPA to :data:`DEPTH_TOLERANCE`, the project's collision model: the
    least translation that separates them, which a rim against an edge needs; a
    search over directions gets stuck on the ridges of the polytope's support
    function), capped by the overlaps, computed exactly from both solids' support
    functions, along the planes' normals, the axis, the axis across each edge,
    the radii to the vertices and coal's direction: each bounds the depth from
    above (EPA can fail on deep overlaps, far beyond the micrometres measured
    here).  When the
    planes show it cannot exceed ``floor`` an upper bound no greater than
    ``floor`` is returned at once (a caller keeping a running maximum passes it).
    ``polytope``: the polytope's coal shape when the caller has it.
    """
    c = np.asarray(c, dtype=float)
    a = np.asarray(a, dtype=float)
    shape = polytope if polytope is not None else _coal_convex(vertices)
    return _cylinder_pair(c, a, r, h, vertices, normals, edges, floor, coal.Cylinder(r, 2.0 * h), _axis_rotation(a),
                          shape)


def _sat(axes: np.ndarray, va: np.ndarray, vb: np.ndarray) -> float:
    pa = axes @ va.T
    pb = axes @ vb.T
    return float(np.minimum(pa.max(axis=1) - pb.min(axis=1), pb.max(axis=1) - pa.min(axis=1)).min())


def polytope_depth(va: np.ndarray, na: np.ndarray, ea: np.ndarray, vb: np.ndarray, nb: np.ndarray, eb: np.ndarray,
                   floor: float = 0.0) -> float:
    """The penetration depth of two convex polytopes (vertices, outward face normals,
    unit edge directions, one frame) by the separating axis theorem on their face
    normals and edge cross products: exact; 0 if apart.  When it cannot exceed
    ``floor``, an upper bound no greater than ``floor`` is returned at once."""
    first = _sat(np.vstack([na, nb]), va, vb)
    if first <= floor:
        return max(first, 0.0)
    edges = _unit_rows(_cross(ea[:, None, :], eb[None, :, :]).reshape(-1, 3))
    return max(min(first, _sat(edges, va, vb)) if len(edges) else first, 0.0)


@dataclass(frozen=True)
class _Shape:
    """A geom's true solid in its body's frame: a polytope (vertices, normals,
    unit edges, its coal shape) or a true cylinder (centre, axis, radius, half
    length, its coal shape and that shape's rotation)."""

    vertices: np.ndarray
    normals: np.ndarray
    edges: np.ndarray
    coal_shape: object = None
    cylinder: tuple[np.ndarray, np.ndarray, float, float] | None = None
    coal_cylinder: object = None
    cylinder_rotation: np.ndarray | None = None


def _poly_shape(poly, frame: Frame | None = None) -> _Shape:
    if frame is not None:
        poly = poly.transformed(frame)
    V = np.asarray(poly.vertices, dtype=float)
    N = np.asarray(poly.planes[:, :3], dtype=float)
    edges = []
    for f in poly.faces:
        for i in range(len(f)):
            edges.append(V[f[(i + 1) % len(f)]] - V[f[i]])
    E = _unit_rows(np.array(edges))
    # Deduplicate parallel edges (each edge appears twice, reversed).
    keyed = {}
    for e in E:
        s = e if (e[np.argmax(np.abs(e))] > 0) else -e
        keyed[tuple(np.round(s, 9))] = s
    return _Shape(V, N, np.array(list(keyed.values())), _coal_convex(V))


def _box_shape(size) -> _Shape:
    from lama.geometry.primitives import Cuboid

    return _poly_shape(Cuboid(*size).polyhedron)


# --- the backend --------------------------------------------------------------------------------


def _over(forces: Forces, fields: tuple[str, ...], limit: float) -> bool:
    return any(abs(getattr(forces, k)) >= limit for k in fields)


@dataclass
class _Drive:
    axis: str
    target: float  # the true set point to reach
    speed: float
    push: float | None
    v: float = 0.0
    arrived: bool = False


class PhysicsBackend(ManipulatorViews):
    """The Little Robot simulated in MuJoCo (see the module notes).

    ``world`` is the cell as the program believes it (parts held by the HAND
    start gripped, by the VISE clamped); ``seed`` draws every error of the run
    (:class:`SampledErrors`); ``start`` gives the commanded axis positions
    (default :func:`lama.sim.mjcf.default_start`).
    """

    def __init__(self, world: World, seed: int, start: Mapping[str, float] | None = None,
                 options: PhysicsOptions = PhysicsOptions()):
        self._options = options
        self._rng = np.random.default_rng(seed)
        self._seed = seed
        self._nominal = world
        m = world.manipulator
        self._manipulator = m
        self._axes = tuple("R" if a == "RZ" else a for a in m.axes)
        self._limits = mjcf.axis_limits(world)
        commanded = mjcf.default_start(world)
        for k, v in dict(start or {}).items():
            key = "R" if k == "RZ" else k
            if key not in commanded:
                raise LamaModelError(f"expected a start position of an axis ({' '.join(commanded)}), found {k}")
            commanded[key] = float(v)
        self._errors = self._sample(world)
        true_world, true_start = self._true_start(world, commanded)
        self._world0 = true_world
        self._gripped = self._held_widths(true_world, true_start)
        xml = mjcf.model_xml(true_world, true_start)
        self._xml = xml
        self._model = mujoco.MjModel.from_xml_string(xml)
        self._data = mujoco.MjData(self._model)
        self._nstep = max(1, int(round(CONTROL_PERIOD / self._model.opt.timestep)))
        self._index()
        self._time = 0.0
        self._pen: dict[tuple[str, str], float] = {}
        self._tick_count = 0
        self._held: set[str] = set()
        self._clamped: set[str] = set()
        self._slipping: set[str] = set()
        self._calm: dict[str, int] = {}
        self._clamp_welded: dict[str, float] = {}  # part -> the squeeze it was clamped with
        self._trace: list[TickSample] = []
        self._setpoint = {a: true_start[a] for a in _ALL}
        self._forces = Forces()
        self._start_grasps(true_world, true_start)
        self._check_clear()
        self._settle()

    # --- setup ------------------------------------------------------------------------------
    def _sample(self, world: World) -> SampledErrors:
        rng = self._rng
        opt = self._options
        acc = self._manipulator.accuracy if opt.positioning_error else 0.0
        hand = tuple(float(rng.uniform(-acc, acc)) if acc > 0 else 0.0 for _ in range(3))
        if opt.sensor_noise:
            bias = tuple(float(rng.uniform(-SENSOR_BIAS_FORCE, SENSOR_BIAS_FORCE)) for _ in range(3)) + tuple(
                float(rng.uniform(-SENSOR_BIAS_TORQUE, SENSOR_BIAS_TORQUE)) for _ in range(3))
        else:
            bias = (0.0,) * 6
        parts: dict[str, Frame] = {}
        vise = Frame.identity()
        for name in sorted(world.parts):
            placed = world.parts[name]
            u = placed.uncertainty
            if not opt.sample_uncertainty or placed.holder == "HAND" or placed.holder not in (None, "VISE"):
                continue
            if u.position == 0.0 and u.angle == 0.0 and u.tilt == 0.0:
                continue
            resting = placed.holder is None
            d = np.array([rng.uniform(-u.position, u.position) if u.position > 0 else 0.0 for _ in range(3)])
            yaw = float(rng.uniform(-u.angle, u.angle)) if u.angle > 0 else 0.0
            tx = float(rng.uniform(-u.tilt, u.tilt)) if u.tilt > 0 else 0.0
            ty = float(rng.uniform(-u.tilt, u.tilt)) if u.tilt > 0 else 0.0
            if resting:
                d[2] = 0.0
                tx = ty = 0.0
            rot = rot_z(yaw) @ rot_y(ty) @ rot_x(tx)
            p = placed.pose.translation
            err = Frame(rot, d + p - rot @ p, check=False)
            parts[name] = err
            if placed.holder == "VISE" and vise == Frame.identity():
                vise = err
        return SampledErrors(hand, bias, parts, vise)

    def _true_start(self, world: World, commanded: dict[str, float]) -> tuple[World, dict[str, float]]:
        err = self._errors
        true_start = dict(commanded)
        for i, axis in enumerate(_TRANSLATIONS):
            true_start[axis] = commanded[axis] + err.hand[i]
        shift = Frame.translation_only(err.hand)
        parts = {}
        for name, placed in world.parts.items():
            pose = placed.pose
            if placed.holder == "HAND":
                pose = shift @ pose
            elif placed.holder == "VISE":
                pose = err.vise @ pose
            elif name in err.parts:
                pose = err.parts[name] @ pose
            parts[name] = replace(placed, pose=pose)
        fixtures = dict(world.fixtures)
        if "VISE" in fixtures:
            fixtures["VISE"] = replace(fixtures["VISE"], pose=err.vise @ fixtures["VISE"].pose)
        return replace(world, parts=parts, fixtures=fixtures), true_start

    def _held_widths(self, world: World, start: dict[str, float]) -> dict[str, float]:
        """For each part held at the start, place the fingers on it: the opening is
        its extent across the fingers (its meshes', which MuJoCo collides)."""
        held = [n for n, p in world.parts.items() if p.holder == "HAND"]
        if not held:
            return {}
        hand = Frame(rot_z(start["R"]), (start["X"], start["Y"], start["Z"]), check=False)
        inv = hand.inverse()
        m = self._manipulator
        fx, fy, fz = m.finger
        lo, hi = np.inf, -np.inf
        for name in held:
            placed = world.parts[name]
            for pc in decompose(placed.part).pieces:
                v = inv.apply((placed.pose @ Frame.identity()).apply(pc.polyhedron.vertices))
                lo, hi = min(lo, float(v[:, 0].min())), max(hi, float(v[:, 0].max()))
                if v[:, 1].max() < -fy / 2 or v[:, 1].min() > fy / 2 or v[:, 2].max() < 0.0 or v[:, 2].min() > fz:
                    raise LamaModelError(f"expected {name}, held at the start, between the fingers' pads")
        if abs(lo + hi) / 2.0 > GRASP_CENTRE_TOL:
            raise LamaModelError(
                f"expected the parts held at the start centred between the fingers, found them {(lo + hi) / 2:.3g} m "
                "off centre along the hand's x")
        width = hi - lo
        if width > m.max_opening:
            raise LamaModelError(f"expected a held part narrower than the hand's opening, found {width:.4g} m")
        start["G"] = width
        return {n: width for n in held}

    def _index(self) -> None:
        md = self._model
        self._qadr = {j: int(md.jnt_qposadr[md.joint(j).id]) for j in ("X", "Y", "Z", "R", "G1", "G2")}
        self._dadr = {j: int(md.jnt_dofadr[md.joint(j).id]) for j in ("X", "Y", "Z", "R", "G1", "G2")}
        self._has_vise = "VISE" in self._world0.fixtures and self._world0.vise is not None
        if self._has_vise:
            for j in ("VRY", "VG1", "VG2"):
                self._qadr[j] = int(md.jnt_qposadr[md.joint(j).id])
                self._dadr[j] = int(md.jnt_dofadr[md.joint(j).id])
        self._act = {md.actuator(i).name: i for i in range(md.nu)}
        self._body = {md.body(i).name: i for i in range(md.nbody)}
        self._hand_body = self._body[mjcf.BODY_HAND]
        self._site = md.site(mjcf.SITE_ORIGIN).id
        self._sensor_f = md.sensor_adr[md.sensor(mjcf.SENSOR_FORCE).id]
        self._sensor_t = md.sensor_adr[md.sensor(mjcf.SENSOR_TORQUE).id]
        self._geom_owner = [mjcf.owner_of(md.geom(i).name) for i in range(md.ngeom)]
        self._geom_name = [md.geom(i).name for i in range(md.ngeom)]
        self._finger_geoms = {md.geom(n).id for n in mjcf.FINGERS}
        self._jaw_geoms = {md.geom(n).id for n in mjcf.JAWS} if self._has_vise else set()
        self._hand_geoms = {md.geom(n).id for n in (mjcf.GEOM_WRIST,) + mjcf.FINGERS}
        self._grasp_eq = {n: md.equality(mjcf.grasp_weld(n)).id for n in self._world0.parts}
        self._clamp_eq = {n: md.equality(mjcf.clamp_weld(n)).id for n in self._world0.parts} if self._has_vise else {}
        self._part_geoms = {n: [i for i in range(md.ngeom) if self._geom_owner[i] == n] for n in self._world0.parts}
        self._part_mass = {n: float(md.body_mass[self._body[n]]) for n in self._world0.parts}
        self._shapes = self._true_shapes()

    def _true_shapes(self) -> list[_Shape | None]:
        """Each geom's true solid in its body's frame (cylinders true, holes exact)."""
        md = self._model
        shapes: list[_Shape | None] = [None] * md.ngeom
        w = self._world0
        for owner, placed in w.placed_all().items():
            if owner in ("TABLE", "VISE"):
                continue
            solid = Solid.from_part(placed.part, Frame.identity(), name=owner)
            for k, piece in enumerate(solid.pieces):
                gid = md.geom(mjcf.piece_name(owner, k)).id
                sh = _poly_shape(piece.polyhedron)
                if piece.cylinder is not None:
                    cf = piece.cylinder.frame
                    sh = _Shape(sh.vertices, sh.normals, sh.edges, sh.coal_shape,
                                (np.array(cf.translation), np.array(cf.axis(2)), piece.cylinder.radius, piece.cylinder.length / 2),
                                coal.Cylinder(piece.cylinder.radius, piece.cylinder.length), np.array(cf.rotation))
                shapes[gid] = sh
        for i in range(md.ngeom):
            if shapes[i] is None and md.geom_type[i] == mujoco.mjtGeom.mjGEOM_BOX:
                shapes[i] = _box_shape(2.0 * md.geom_size[i])
        return shapes

    def _start_grasps(self, world: World, start: dict[str, float]) -> None:
        d, md = self._data, self._model
        mujoco.mj_forward(md, d)
        for a in _ALL:
            if a in ("VRY", "VG") and not self._has_vise:
                continue
            self._setpoint[a] = start[a]
        self._squeeze_goal: dict[str, float] = {}
        if self._gripped:
            self._squeeze_goal["G"] = start["G"] - self._options.grip_force / mjcf.GRIP_KP
            for name in self._gripped:
                self._weld(name, True)
                self._held.add(name)
        clamped = [n for n, p in world.parts.items() if p.holder == "VISE"]
        if clamped and self._has_vise:
            if self._options.clamp == "weld":
                for name in clamped:
                    self._clamp(name, True, self._options.clamp_force)
            else:
                self._squeeze_goal["VG"] = start["VG"] - self._options.clamp_force / mjcf.VG_KP
            self._clamped.update(clamped)
        self._write_ctrl()
        mujoco.mj_forward(md, d)

    def _clamp(self, name: str, on: bool, squeeze: float = 0.0) -> None:
        """The weld clamp: weld ``name`` to the vise where it is and switch off its
        contacts with the vise (or undo both)."""
        md = self._model
        if on:
            self._weld(name, True, self._clamp_eq, self._body[mjcf.BODY_VISE])
            self._clamp_welded[name] = squeeze
            for g in self._part_geoms[name]:
                md.geom_contype[g] = mjcf.CLAMPED_CONTYPE
                md.geom_conaffinity[g] = mjcf.CLAMPED_CONAFFINITY
        else:
            self._weld(name, False, self._clamp_eq)
            self._clamp_welded.pop(name, None)
            for g in self._part_geoms[name]:
                md.geom_contype[g] = mjcf.CONTYPE
                md.geom_conaffinity[g] = mjcf.CONAFFINITY

    def _weld(self, name: str, on: bool, table: Mapping[str, int] | None = None, body: int | None = None) -> None:
        """Switch the weld of ``name`` (to the HAND, or in ``table`` to ``body``) on
        at the present relative pose, or off."""
        md, d = self._model, self._data
        eq = (self._grasp_eq if table is None else table)[name]
        if on:
            b1, b2 = self._body[name], (self._hand_body if body is None else body)
            p1, q1 = d.xpos[b1], d.xquat[b1]
            p2, q2 = d.xpos[b2], d.xquat[b2]
            q1i = np.zeros(4)
            mujoco.mju_negQuat(q1i, q1)
            rel = np.zeros(3)
            mujoco.mju_rotVecQuat(rel, p2 - p1, q1i)
            rq = np.zeros(4)
            mujoco.mju_mulQuat(rq, q1i, q2)
            md.eq_data[eq][3:6] = rel
            md.eq_data[eq][6:10] = rq
        d.eq_active[eq] = 1 if on else 0

    def _check_clear(self) -> None:
        """The hand must start touching nothing but what it holds."""
        d = self._data
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            o1, o2 = self._geom_owner[g1], self._geom_owner[g2]
            if "HAND" not in (o1, o2):
                continue
            other = o2 if o1 == "HAND" else o1
            if other in self._held and ({g1, g2} & self._finger_geoms):
                continue
            if c.dist < -OVERLAP_EPS:
                raise LamaModelError(f"expected the hand to start clear of the cell, found it {-c.dist:.3g} m into {other}")

    def _settle(self) -> None:
        first = {a: self._setpoint[a] for a in self._squeeze_goal}
        ramp = max(1, int(round(SETTLE_RAMP / CONTROL_PERIOD)))
        for k in range(max(ramp, int(round(SETTLE_TIME / CONTROL_PERIOD)))):
            u = min(1.0, (k + 1) / ramp)
            for a, goal in self._squeeze_goal.items():
                self._setpoint[a] = first[a] + u * (goal - first[a])
            self._tick()
        if self._options.grasp == "friction":
            for name in self._held:
                self._weld(name, False)
        self._forces = self._read()
        self._pen = {}

    # --- the protocol's views ---------------------------------------------------------------------
    @property
    def seed(self) -> int:
        return self._seed

    @property
    def errors(self) -> SampledErrors:
        """The errors this run's seed drew."""
        return self._errors

    @property
    def options(self) -> PhysicsOptions:
        return self._options

    @property
    def time(self) -> float:
        """Simulated seconds since the start (the settling included)."""
        return self._time

    @property
    def model(self) -> mujoco.MjModel:
        """The MuJoCo model (for inspection; do not step it)."""
        return self._model

    @property
    def data(self) -> mujoco.MjData:
        return self._data

    @property
    def xml(self) -> str:
        return self._xml

    def limits(self, axis: str) -> tuple[float, float]:
        if axis not in self._limits or axis not in self._axes:
            raise MotionRejected(f"expected an axis of {self.name} ({' '.join(self._axes)}), found {axis}", axis)
        return self._limits[axis]

    def _resolution(self, axis: str) -> float:
        res = self._manipulator.resolution
        return res / ROTATION_RADIUS if axis in _ROTATIONS else res

    def _offset(self, axis: str) -> float:
        return self._errors.hand[_TRANSLATIONS.index(axis)] if axis in _TRANSLATIONS else 0.0

    def true_position(self, axis: str) -> float:
        """Where the axis really is (no encoder, no offset)."""
        q, a = self._data.qpos, self._qadr
        if axis == "G":
            return float(q[a["G1"]] + q[a["G2"]])
        if axis == "VG":
            return float(q[a["VG1"]] + q[a["VG2"]]) if self._has_vise else 0.0
        if axis == "VRY":
            return float(q[a["VRY"]]) if self._has_vise else 0.0
        return float(q[a[axis]])

    def position(self, axis: str) -> float:
        """The encoder's reading: the true position less the hand's offset, to the RESOLUTION."""
        if axis not in self._axes or axis not in self._limits:
            raise MotionRejected(f"expected an axis of {self.name} ({' '.join(self._axes)}), found {axis}", axis)
        res = self._resolution(axis)
        v = self.true_position(axis) - self._offset(axis)
        return round(v / res) * res if res > 0 else v

    def positions(self) -> Mapping[str, float]:
        return {a: self.position(a) for a in self._axes if a in self._limits}

    def forces(self) -> Forces:
        return self._forces

    def hand_pose(self) -> Frame:
        """The hand's frame as the manipulator believes it (its encoders)."""
        return Frame(rot_z(self.position("R")), (self.position("X"), self.position("Y"), self.position("Z")), check=False)

    def true_hand_pose(self) -> Frame:
        """The hand's frame where it really is."""
        d = self._data
        return Frame(d.site_xmat[self._site].reshape(3, 3), d.site_xpos[self._site], check=False)

    def held(self) -> tuple[str, ...]:
        """The parts the hand holds."""
        return tuple(sorted(self._held))

    def clamped(self) -> tuple[str, ...]:
        """The parts the vise holds."""
        return tuple(sorted(self._clamped))

    @property
    def penetration(self) -> PenetrationReport:
        """The deepest geometric penetration of each pair since the start or the last reset."""
        return PenetrationReport(self._pen)

    @property
    def trace(self) -> tuple[TickSample, ...]:
        """The last motion tick by tick (empty unless :attr:`PhysicsOptions.record`)."""
        return tuple(self._trace)

    def reset_penetration(self) -> None:
        """Forget the penetrations measured so far."""
        self._pen = {}

    def part_pose(self, name: str) -> Frame:
        """A part's true pose now."""
        b = self._body[name]
        return Frame(self._data.xmat[b].reshape(3, 3), self._data.xpos[b], check=False)

    @property
    def world(self) -> World:
        """The cell now: every part at its simulated pose, what the hand holds
        attached to the HAND, what the vise clamps to the VISE, the vise at its
        opening and rotation (with its sampled error)."""
        w = self._world0
        parts = {}
        for name, placed in w.parts.items():
            holder = "HAND" if name in self._held else "VISE" if name in self._clamped else None
            parts[name] = replace(placed, pose=self.part_pose(name), holder=holder)
        fixtures = dict(w.fixtures)
        vise = w.vise
        if self._has_vise:
            vise = replace(w.vise, opening=min(max(self.true_position("VG"), 0.0), w.vise.max_opening))
            c = vise.grip_frame().translation
            turn = Frame.translation_only(c) @ Frame(rot_y(self.true_position("VRY")), None, check=False) @ Frame.translation_only(-c)
            fixtures["VISE"] = Placed(vise.part(), self._errors.vise @ turn)
        return replace(w, vise=vise, fixtures=fixtures, parts=parts)

    # --- one control tick -------------------------------------------------------------------------
    def _write_ctrl(self) -> None:
        d, act = self._data, self._act
        for axis in ("X", "Y", "Z", "R"):
            d.ctrl[act[axis]] = self._setpoint[axis]
        d.ctrl[act["G"]] = self._setpoint["G"] / 2.0
        if self._has_vise:
            d.ctrl[act["VRY"]] = self._setpoint["VRY"]
            d.ctrl[act["VG"]] = self._setpoint["VG"] / 2.0

    def _tick(self) -> None:
        self._write_ctrl()
        mujoco.mj_step(self._model, self._data, nstep=self._nstep)
        self._time += self._nstep * self._model.opt.timestep
        self._tick_count += 1
        if self._options.grasp == "weld" and self._held:
            self._slip_check()
        if self._clamp_welded:
            self._clamp_slip_check()
        every = self._options.penetration_every
        if every and self._tick_count % every == 0:
            self._measure_penetration()

    def _true_wrench(self) -> np.ndarray:
        """The force and torque the hand exerts (table axes, about its origin), tared."""
        d, md = self._data, self._model
        R = d.site_xmat[self._site].reshape(3, 3)
        p = d.site_xpos[self._site]
        f = R @ d.sensordata[self._sensor_f:self._sensor_f + 3]
        t = R @ d.sensordata[self._sensor_t:self._sensor_t + 3]
        g = np.array([0.0, 0.0, -mjcf.GRAVITY])
        m = float(md.body_subtreemass[self._hand_body])
        f = f + m * g
        t = t + np.cross(d.subtree_com[self._hand_body] - p, m * g)
        for name in self._held:
            b = self._body[name]
            mp = self._part_mass[name]
            f = f + mp * g
            t = t + np.cross(d.xipos[b] - p, mp * g)
        return np.concatenate([f, t])

    def _squeeze(self, actuator: str) -> float:
        # The servo acts on half the opening; its closing force is twice the squeeze.
        return -float(self._data.actuator_force[self._act[actuator]]) / 2.0

    def _read(self) -> Forces:
        w = self._true_wrench()
        g = self._squeeze("G")
        vg = self._squeeze("VG") if self._has_vise else 0.0
        if self._clamp_welded:
            vg = max(self._clamp_welded.values())
        vry = float(self._data.actuator_force[self._act["VRY"]]) if self._has_vise else 0.0
        if self._options.sensor_noise:
            rng = self._rng
            w = w + np.array(self._errors.sensor_bias) + np.concatenate(
                [rng.normal(0.0, SENSOR_NOISE_FORCE, 3), rng.normal(0.0, SENSOR_NOISE_TORQUE, 3)])
            g += float(rng.normal(0.0, SENSOR_NOISE_GRIP))
            vg += float(rng.normal(0.0, SENSOR_NOISE_GRIP))
        return Forces(x=float(w[0]), y=float(w[1]), z=float(w[2]), rx=float(w[3]), ry=float(w[4]), rz=float(w[5]),
                      g=g, vry=vry, vg=vg)

    # --- grasping ---------------------------------------------------------------------------------
    def _touching(self, name: str, pads: set[int]) -> set[int]:
        """The pads (finger or jaw geoms) touching part ``name``."""
        d = self._data
        out = set()
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 in pads and self._geom_owner[g2] == name:
                out.add(g1)
            elif g2 in pads and self._geom_owner[g1] == name:
                out.add(g2)
        return out

    def _update_holds(self) -> None:
        """Who holds what now.  A part is gripped when it touches both fingers while
        they squeeze; it stays held while the grip squeezes and it touches a finger
        (in the weld models, while the grip squeezes: the weld holds it)."""
        squeeze = self._squeeze("G")
        held = set()
        if squeeze > HOLD_MIN_SQUEEZE:
            welded = self._options.grasp in ("weld", "rigid")
            for name in self._world0.parts:
                touching = len(self._touching(name, self._finger_geoms))
                if touching == 2 or (name in self._held and (welded or touching == 1)):
                    held.add(name)
        if self._options.grasp in ("weld", "rigid"):
            for name in held - self._held:
                self._weld(name, True)
            for name in self._held - held:
                self._weld(name, False)
                self._slipping.discard(name)
        self._held = held
        if self._has_vise:
            clamped = set(self._clamp_welded)
            squeeze = self._squeeze("VG")
            if squeeze > HOLD_MIN_SQUEEZE:
                for name in self._world0.parts:
                    if name not in clamped and len(self._touching(name, self._jaw_geoms)) == 2:
                        clamped.add(name)
                        if self._options.clamp == "weld":
                            self._clamp(name, True, squeeze)
                            # The jaws hold where they are: the weld holds the part.
                            self._setpoint["VG"] = self.true_position("VG")
            self._clamped = clamped

    def _release(self) -> None:
        for name in list(self._held):
            if self._options.grasp in ("weld", "rigid"):
                self._weld(name, False)
        self._held = set()
        self._slipping = set()

    def _slip_check(self) -> None:
        """The weld grasp model: let go while the load exceeds the grip's friction."""
        d = self._data
        squeeze = max(self._squeeze("G"), 0.0)
        mu = mjcf.GRIP_FRICTION[0]
        limit_f = 2.0 * mu * squeeze
        limit_t = limit_f * GRIP_TORSION_RADIUS
        hand_x = d.site_xmat[self._site].reshape(3, 3)[:, 0]
        for name in list(self._held):
            load, torque = self._load(name, self._finger_geoms)
            across = load - (load @ hand_x) * hand_x
            twist = abs(float(torque @ hand_x))
            over = math.inf if limit_f <= 0.0 else max(float(np.linalg.norm(across)) / limit_f, twist / limit_t)
            if name in self._slipping:
                calm = self._calm.get(name, 0) + 1 if over < REGRIP_FRACTION else 0
                self._calm[name] = calm
                if calm >= REGRIP_TICKS:
                    self._weld(name, True)
                    self._slipping.discard(name)
            elif over > 1.0:
                self._weld(name, False)
                self._slipping.add(name)
                self._calm[name] = 0

    def _load(self, name: str, skip: set[int]) -> tuple[np.ndarray, np.ndarray]:
        """The force and torque (about its centre of mass) the world puts on part
        ``name`` through its contacts other than with the geoms ``skip``, and its weight."""
        d, md = self._data, self._model
        com = d.xipos[self._body[name]]
        load = np.array([0.0, 0.0, -mjcf.GRAVITY * self._part_mass[name]])
        torque = np.zeros(3)
        wrench = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            o1, o2 = self._geom_owner[g1], self._geom_owner[g2]
            if name not in (o1, o2) or g1 in skip or g2 in skip:
                continue
            mujoco.mj_contactForce(md, d, i, wrench)
            f = c.frame.reshape(3, 3).T @ wrench[:3]  # on geom2, from geom1
            if o1 == name:
                f = -f
            load += f
            torque += np.cross(c.pos - com, f)
        return load, torque

    def _clamp_slip_check(self) -> None:
        """The weld clamp model: beyond the jaws' friction the part slips; the jaws'
        contacts then hold it by friction, squeezing as it was clamped."""
        d = self._data
        mu = mjcf.GRIP_FRICTION[0]
        v = self._world0.vise
        axis = d.xmat[self._body[mjcf.BODY_VISE]].reshape(3, 3)[:, 1]
        for name, squeeze in list(self._clamp_welded.items()):
            load, torque = self._load(name, set())
            limit_f = 2.0 * mu * squeeze
            limit_t = limit_f * CLAMP_TORSION_FRACTION * min(v.jaw_length, v.jaw_height)
            across = load - (load @ axis) * axis
            twist = abs(float(torque @ axis))
            if float(np.linalg.norm(across)) > limit_f or twist > limit_t:
                self._clamp(name, False)
                self._setpoint["VG"] = self.true_position("VG") - squeeze / mjcf.VG_KP

    # --- penetration ------------------------------------------------------------------------------
    def _measure_penetration(self) -> None:
        d = self._data
        seen = set()
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            key = (min(g1, g2), max(g1, g2))
            if key in seen:
                continue
            seen.add(key)
            s1, s2 = self._shapes[g1], self._shapes[g2]
            if s1 is None or s2 is None:
                continue
            o1, o2 = self._geom_owner[g1], self._geom_owner[g2]
            pair = tuple(sorted((o1, o2)))
            known = self._pen.get(pair, 0.0)
            depth = self._pair_depth(g1, s1, g2, s2, known)
            if depth > known:
                self._pen[pair] = depth

    def _body_frame(self, g: int) -> tuple[np.ndarray, np.ndarray]:
        """(R, t) of geom ``g``'s shape frame in the world: its body's frame, or the
        geom's own for the primitive boxes (hand, vise, table)."""
        d, md = self._data, self._model
        if md.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            return d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g]
        b = md.geom_bodyid[g]
        return d.xmat[b].reshape(3, 3), d.xpos[b]

    def _pair_depth(self, g1: int, s1: _Shape, g2: int, s2: _Shape, floor: float = 0.0) -> float:
        if s2.cylinder is not None and s1.cylinder is None:
            g1, s1, g2, s2 = g2, s2, g1, s1
        R1, t1 = self._body_frame(g1)
        R2, t2 = self._body_frame(g2)
        # Shape 1 into shape 2's frame.
        Rr = R2.T @ R1
        tr = R2.T @ (t1 - t2)
        if s1.cylinder is not None and s2.cylinder is None:
            c, a, r, h = s1.cylinder
            return _cylinder_pair(Rr @ c + tr, Rr @ a, r, h, s2.vertices, s2.normals, s2.edges, floor, s1.coal_cylinder,
                                  Rr @ s1.cylinder_rotation, s2.coal_shape)
        return polytope_depth(s1.vertices @ Rr.T + tr, s1.normals @ Rr.T, s1.edges @ Rr.T, s2.vertices, s2.normals,
                              s2.edges, floor)

    # --- executing ----------------------------------------------------------------------------------
    def execute(self, command: MotionCommand) -> MotionResult:
        drives, guard = self._plan(command)
        comply = dict(command.comply)
        for axis in comply:
            if axis not in ("X", "Y", "Z", "R") or axis not in self._axes:
                raise MotionRejected(f"the physical backend complies along X, Y, Z and R, found {axis}", axis)
        emergency = command.emergency_stop
        # The emergency stop bounds the wrist's readings and the moving axes' own
        # (a grip's steady squeeze does not stop a hand motion).
        watched = ("x", "y", "z", "rx", "ry", "rz") + tuple(AXIS_FIELD[a] for a in drives if a in ("G", "VRY", "VG"))
        now = self._read()
        if _over(now, watched, emergency) or (guard is not None and not guard.holds(now)):
            self._forces = now
            return MotionResult(Termination.FORCE, {}, now, 0.0, self._contact_names())
        if "G" in drives and drives["G"].target > self.true_position("G"):
            self._release()
        if "VG" in drives and drives["VG"].target > self.true_position("VG"):
            for name in list(self._clamp_welded):
                self._clamp(name, False)
            self._clamped = set()
        before = {a: self.position(a) for a in self._axes if a in self._limits}
        t0 = self._time
        guarded = guard is not None or bool(comply) or any(dv.push is not None for dv in drives.values())
        for dv in drives.values():
            dv.speed = self._speed(dv.axis, guarded)
            if dv.axis in ("G", "VG"):
                # A grip's set point starts from where the fingers are (not from
                # a squeezing set point inside the part).
                self._setpoint[dv.axis] = self.true_position(dv.axis)
        moving = list(drives) + list(comply)
        stall_ticks = max(1, int(round(self._options.stall_time / CONTROL_PERIOD)))
        history: deque = deque(maxlen=stall_ticks + 1)
        history.append(np.array([self.true_position(a) for a in moving]))
        scale = np.array([STALL_ANGLE if a in _ROTATIONS else STALL_DISTANCE for a in moving])
        termination = Termination.POSITION
        pushed = False
        reading = now
        max_ticks = int(round(MAX_MOTION_TIME / CONTROL_PERIOD))
        record = self._options.record
        self._trace = []
        for _tick in range(max_ticks):
            for dv in drives.values():
                self._advance(dv)
            for axis, f in comply.items():
                self._comply(axis, f, reading)
            self._tick()
            reading = self._read()
            if record:
                self._trace.append(TickSample(self._time, {a: self.true_position(a) for a in _ALL}, reading,
                                              self._contact_names()))
            if _over(reading, watched, emergency):
                termination = Termination.FORCE
                break
            if guard is not None and not guard.holds(reading):
                termination = Termination.FORCE
                break
            if any(dv.push is not None and abs(reading.of_axis(dv.axis)) >= dv.push for dv in drives.values()):
                termination = Termination.FORCE
                pushed = True
                break
            if all(dv.arrived and self._at(dv) for dv in drives.values()):
                termination = Termination.POSITION
                break
            history.append(np.array([self.true_position(a) for a in moving]))
            if len(history) > stall_ticks:
                span = np.max(np.abs(history[-1] - history[0]) / scale)
                if span < 1.0:
                    termination = Termination.TIME
                    break
        else:
            termination = Termination.TIME
        self._finish(drives, comply, termination, pushed)
        if termination is not Termination.POSITION:
            for _ in range(int(round(STOP_SETTLE_TIME / CONTROL_PERIOD))):
                self._tick()
        self._update_holds()
        self._forces = self._read() if termination is not Termination.POSITION else reading
        after = {a: self.position(a) for a in self._axes if a in self._limits}
        displacements = {a: after[a] - before[a] for a in after if (a in drives or a in comply) and after[a] != before[a]}
        return MotionResult(termination, displacements, reading, self._time - t0, self._contact_names())

    def _plan(self, command: MotionCommand):
        drives: dict[str, _Drive] = {}
        guards = []
        for mo in command.motions:
            axis = mo.axis
            if axis not in self._axes or axis not in self._limits:
                raise MotionRejected(f"expected an axis of {self.name} ({' '.join(self._axes)}), found {axis}", axis)
            if axis in ("VRY", "VG") and not self._has_vise:
                raise MotionRejected("expected a vise in the cell", axis)
            lo, hi = self._limits[axis]
            q = self.position(axis)
            if mo.displacement is None:
                goal = hi if mo.direction > 0 else lo
            else:
                goal = q + mo.displacement
                if not lo - LENGTH_EPS <= goal <= hi + LENGTH_EPS:
                    if axis in _GRIPS:
                        goal = min(max(goal, lo), hi)
                    else:
                        raise MotionRejected(
                            f"expected {axis} to stay within {lo:.6g}..{hi:.6g}, found a target of {goal:.6g}", axis,
                            limits=(lo, hi), target=goal)
                res = self._resolution(axis)
                goal = round(goal / res) * res if res > 0 else goal
                goal = min(max(goal, lo), hi)
            drives[axis] = _Drive(axis, goal + self._offset(axis), 0.0, mo.push)
            if mo.guard is not None:
                guards.append(mo.guard)
        guard = AllOf(tuple(guards)) if guards else None
        return drives, guard

    def _speed(self, axis: str, guarded: bool) -> float:
        o = self._options
        if axis in _ROTATIONS:
            return ROTATION_SPEED_GUARDED if guarded else ROTATION_SPEED_FREE
        if axis in _GRIPS:
            return GRIP_SPEED_GUARDED if guarded else GRIP_SPEED_FREE
        return o.speed_guarded if guarded else o.speed_free

    def _follow_limit(self, axis: str) -> float:
        """How far a set point may run ahead of its axis: the servo's saturation."""
        if axis in _TRANSLATIONS:
            return mjcf.HAND_FORCE_LIMIT / mjcf.HAND_KP
        if axis == "R":
            return mjcf.R_TORQUE_LIMIT / mjcf.R_KP
        if axis == "G":
            return mjcf.GRIP_SQUEEZE_LIMIT / mjcf.GRIP_KP
        if axis == "VG":
            return mjcf.VG_SQUEEZE_LIMIT / mjcf.VG_KP
        return mjcf.VRY_TORQUE_LIMIT / mjcf.VRY_KP

    def _advance(self, dv: _Drive) -> None:
        """One tick of a driven axis's trapezoidal set point profile."""
        dt = CONTROL_PERIOD
        s = self._setpoint[dv.axis]
        accel = ACCELERATION / ROTATION_RADIUS if dv.axis in _ROTATIONS else ACCELERATION
        remaining = dv.target - s
        if abs(remaining) <= abs(dv.v) * dt or remaining == 0.0:
            s, dv.v, dv.arrived = dv.target, 0.0, True
        else:
            direction = 1.0 if remaining > 0 else -1.0
            v_stop = math.sqrt(2.0 * accel * abs(remaining))
            v_want = direction * min(dv.speed, v_stop)
            dv.v += max(-accel * dt, min(accel * dt, v_want - dv.v))
            if dv.v * direction <= 0.0:
                dv.v = direction * accel * dt
            s += dv.v * dt
        actual = self.true_position(dv.axis)
        lim = self._follow_limit(dv.axis)
        s = min(max(s, actual - lim), actual + lim)
        self._setpoint[dv.axis] = s

    def _comply(self, axis: str, f: float, reading: Forces) -> None:
        """One tick of admittance: move the set point to bring the axis's force to ``f``."""
        if axis == "R":
            e = reading.rz - f
            e = math.copysign(max(abs(e) - COMPLY_DEADBAND_TORQUE, 0.0), e)
            v = -ADMITTANCE_ROTATION * e
            vmax = COMPLY_MAX_SPEED / ROTATION_RADIUS
        else:
            e = reading.of_axis(axis) - f
            e = math.copysign(max(abs(e) - COMPLY_DEADBAND, 0.0), e)
            v = -ADMITTANCE_TRANSLATION * e
            vmax = COMPLY_MAX_SPEED
        v = max(-vmax, min(vmax, v))
        s = self._setpoint[axis] + v * CONTROL_PERIOD
        lo, hi = self._limits[axis]
        lo += self._offset(axis)
        hi += self._offset(axis)
        actual = self.true_position(axis)
        lim = self._follow_limit(axis)
        self._setpoint[axis] = min(max(s, actual - lim, lo), actual + lim, hi)

    def _at(self, dv: _Drive) -> bool:
        tol = POSITION_FRACTION * self._resolution(dv.axis)
        return abs(self.true_position(dv.axis) - dv.target) <= tol

    def _finish(self, drives: Mapping[str, _Drive], comply: Mapping[str, float], termination: Termination,
                pushed: bool = False) -> None:
        """After a motion every hand axis holds where it is; a grip (or the vise's
        jaws) stopped on something keeps squeezing; when a push ended the motion
        by reaching its force (``pushed``), each pushing axis holds its set point
        and goes on pushing (the protocol's convention)."""
        for axis in list(drives) + list(comply):
            if axis in _GRIPS and termination is not Termination.POSITION:
                continue
            if axis in _GRIPS:
                self._setpoint[axis] = drives[axis].target
                continue
            if termination is Termination.POSITION and axis in drives:
                self._setpoint[axis] = drives[axis].target
            elif pushed and axis in drives and drives[axis].push is not None:
                continue  # a push that reached its force holds its set point: it goes on pushing
            else:
                self._setpoint[axis] = self.true_position(axis)
        self._write_ctrl()

    def _contact_names(self) -> tuple[str, ...]:
        """What the hand and what it holds touch now."""
        d = self._data
        mine = {"HAND"} | self._held
        out = set()
        for i in range(d.ncon):
            c = d.contact[i]
            o1, o2 = self._geom_owner[int(c.geom1)], self._geom_owner[int(c.geom2)]
            if o1 in mine and o2 not in mine:
                out.add(o2)
            elif o2 in mine and o1 not in mine:
                out.add(o1)
        return tuple(sorted(out))

    # --- running without a motion -------------------------------------------------------------------
    def wait(self, seconds: float) -> Forces:
        """Let time pass with every axis holding (the thesis's WAIT); the reading after."""
        for _ in range(max(0, int(round(seconds / CONTROL_PERIOD)))):
            self._tick()
        self._update_holds()
        self._forces = self._read()
        return self._forces


def hand_start_holding(world: World, part: str, grasp_at: float, height: float, rotation: float = math.pi / 2) -> dict[str, float]:
    """The hand's start (X Y Z R) holding ``part``, a cylinder lying along the hand's
    -y direction: its fingers centred on the part's axis, ``grasp_at`` metres from
    the part's BOTTOM end (its -z end) along the axis, the hand's origin ``height``
    metres below the axis, turned by ``rotation`` about z (the thesis's Inoue
    layout, V.1.1: R = 90 degrees, the fingers squeezing along the table's y)."""
    placed = world.parts[part]
    pose = placed.pose
    root = placed.part.root_object
    length = root.primitive.length
    axis_frame = pose @ root.frame
    p = axis_frame.apply(np.array([0.0, 0.0, -length / 2.0 + grasp_at]))
    return {"X": float(p[0]), "Y": float(p[1]), "Z": float(p[2] - height), "R": rotation}


def inoue_start(world: World) -> tuple[World, dict[str, float]]:
    """The start of ``examples/inoue/cell.lama`` (its comments): the PIN held by the
    HAND on its rear 0.1 in, the hand's origin 0.1 in below its axis; the BLOCK
    clamped in the VISE.  Returns the World with those holders and the start."""
    fy = world.manipulator.finger[1]
    start = hand_start_holding(world, "PIN", fy / 2.0, 0.1 * INCH)
    w = world.attach("PIN", "HAND").attach("BLOCK", "VISE")
    return w, start


__all__ = [
    "ACCELERATION",
    "ADMITTANCE_ROTATION",
    "ADMITTANCE_TRANSLATION",
    "CLAMP_FORCE",
    "COMPLY_MAX_SPEED",
    "CONTROL_PERIOD",
    "GRIP_FORCE",
    "MAX_MOTION_TIME",
    "PenetrationReport",
    "PhysicsBackend",
    "PhysicsOptions",
    "SampledErrors",
    "SENSOR_BIAS_FORCE",
    "SENSOR_BIAS_TORQUE",
    "SENSOR_NOISE_FORCE",
    "SENSOR_NOISE_TORQUE",
    "SPEED_FREE",
    "SPEED_GUARDED",
    "STALL_DISTANCE",
    "STALL_TIME",
    "TickSample",
    "cylinder_depth",
    "hand_start_holding",
    "inoue_start",
    "polytope_depth",
]
