"""The manipulator interface LLAMA runs on (thesis appendix 1, V.3.2; DESIGN.md 9, 10).

A backend (the kinematic one in :mod:`lama.sim.kinematic`, a physical one
later) is anything with the :class:`ManipulatorBackend` shape: its axes and
their limits, the rotations it has, its positions, its force readings, and one
method, :meth:`ManipulatorBackend.execute`, that makes one motion statement
(a single axis motion or a SIMULT group) and returns a frozen
:class:`MotionResult`.

This module is plain values and one Protocol; it imports nothing of the
interpreter, so a backend does not depend on the language, and the
interpreter (:mod:`lama.llama.interpreter`) depends only on this module of
``lama.sim``.

Conventions (SI: metres, radians, newtons, newton-metres):

- Axes are named as in :mod:`lama.llama.names`: hand ``X Y Z`` (the table's
  axes), rotations ``RX RY R`` (``R`` is the rotation about z, the thesis's
  ``RZ``), grip ``G`` (the opening between the fingers), vise ``VRX VRY VRZ``
  and ``VG``.  The Little Robot has ``X Y Z R G VRY VG`` (thesis I.1,
  appendix 1).
- A force reading is the force (or torque) *the manipulator exerts* on what it
  touches, along (or about) the axis's positive direction, so pushing down on
  the table reads a negative ZFORCE.  The grip's ``g`` and the vise grip's
  ``vg`` read the squeeze: positive when the fingers (jaws) press on something.
- In a guard (WHILE) and in the force a driven axis pushes to, a test reads the
  *magnitude* of its force: the thesis writes one positive threshold for a
  motion in either direction ("(CHANGE Y BY "y" WHILE (YFORCE < "detect-contact"))"
  with y of either sign, V.4).  The force an axis is told to *hold* while
  another moves (``comply``) is signed: the direction it presses in.
- Every motion ends by POSITION (it reached its target), FORCE (a force test
  or the emergency stop ended it) or TIME (it stalled against something
  without any test ending it, and was aborted after the stall time; thesis
  V.3.2: "a motion is aborted after a time greater than a global threshold
  elapses without perceptible motion").
- After a motion every axis holds, and ``forces()`` is the reading the motion
  ended with, ``MotionResult.forces`` (docs/semantics.md 7): the reading that
  ended it (FORCE), the one at the stall (TIME) or on arrival (POSITION), until
  the next motion starts.  A force-driven push (WITH on the moving axis's own
  force) that reached its force holds its servo's set point where the stop
  left it, beyond the contact by the compression the push made (the
  contact's, the servo's, the arm's), as a position-held manipulator does:
  nothing relaxes the compression, so it goes on pushing, and a later motion
  starts from the push's force.  After a guarded stop (WHILE, the emergency
  stop) or a stall (TIME) the stopped axes hold where they are and the next
  motion starts from the contact at rest: the physical backend lets it relax
  at that motion's start (lama.sim.physics, ``STOP_SETTLE_TIME``); the
  kinematic backend is quasi-static, each of its motions' forces rising from
  rest.
- A guarded or force-driven axis motion's displacement is a maximum
  (:attr:`AxisMotion.distance_is_maximum`, appendix 1: it "serves as a
  maximum"): a target past the axis's limit is cut to the limit, and the axis
  stops there (POSITION) if nothing stops it first.  A plain one past its
  limit is refused (:class:`MotionRejected`).
- Torques (``rx ry rz``, the vise's ``vrx vry vrz``) are newton-metres, with
  their own emergency bound (:attr:`MotionCommand.torque_bound`).
- Pose samples (issue 14, docs/views.md): a backend given a sampler
  (:meth:`ManipulatorBackend.set_sampler`) calls it with a :class:`PoseSample`
  every ``period`` seconds of simulated time during each motion (from the
  motion's start: 0, period, 2 period ...) and once at its end, the first
  sampled motion also at its start; the sample's time counts from the
  motion's start.  Without a sampler a backend records nothing.
"""

from __future__ import annotations

import math

from dataclasses import dataclass, field, replace
from enum import Enum
from types import MappingProxyType
from typing import TYPE_CHECKING, Callable, Mapping, Protocol, Union, runtime_checkable

import lama.spatial.world as _world
from lama.errors import LamaError
from lama.geometry.frame import Frame
from lama.tolerances import FORCE_EQ_TOL

if TYPE_CHECKING:  # the world is a value the backends are built from
    from lama.spatial.world import World

# FORCE_EQ_TOL (the ``=`` of force tests) lives in lama.tolerances; re-exported here.


class Termination(Enum):
    """How a motion ended (thesis V.3.2)."""

    POSITION = "POSITION"
    FORCE = "FORCE"
    TIME = "TIME"

    @property
    def is_contact(self) -> bool:
        """FORCE and TIME "indicate a contact occurred" (V.3.2)."""
        return self is not Termination.POSITION


#: Force name -> the field of :class:`Forces` that holds it.
FORCE_FIELDS: Mapping[str, str] = MappingProxyType(
    {
        "XFORCE": "x",
        "YFORCE": "y",
        "ZFORCE": "z",
        "RXFORCE": "rx",
        "RYFORCE": "ry",
        "RFORCE": "rz",
        "RZFORCE": "rz",
        "GFORCE": "g",
        "VRXFORCE": "vrx",
        "VRYFORCE": "vry",
        "VRZFORCE": "vrz",
        "VGFORCE": "vg",
    }
)

#: Axis -> its force's field in :class:`Forces`.
AXIS_FIELD: Mapping[str, str] = MappingProxyType(
    {"X": "x", "Y": "y", "Z": "z", "RX": "rx", "RY": "ry", "R": "rz", "G": "g", "VRX": "vrx", "VRY": "vry", "VRZ": "vrz", "VG": "vg"}
)


@dataclass(frozen=True, slots=True)
class Forces:
    """One reading: the wrist's six-axis force/torque (``x y z`` newtons, ``rx ry
    rz`` newton-metres, table axes, about the hand's origin between the
    fingertips), the grip's squeeze ``g`` and the vise's torques and squeeze."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    rx: float = 0.0
    ry: float = 0.0
    rz: float = 0.0
    g: float = 0.0
    vrx: float = 0.0
    vry: float = 0.0
    vrz: float = 0.0
    vg: float = 0.0

    def of(self, name: str) -> float:
        """The reading called ``name`` (``XFORCE``, ``RFORCE``, ``GFORCE`` ...)."""
        return getattr(self, FORCE_FIELDS[name])

    def of_axis(self, axis: str) -> float:
        """The force along or about ``axis``."""
        return getattr(self, AXIS_FIELD[axis])

    def wrist(self) -> tuple[float, float, float, float, float, float]:
        """The six-axis reading (fx, fy, fz, tx, ty, tz)."""
        return (self.x, self.y, self.z, self.rx, self.ry, self.rz)

    def largest(self) -> float:
        """The largest magnitude of any reading."""
        return max(abs(self.x), abs(self.y), abs(self.z), abs(self.rx), abs(self.ry), abs(self.rz),
                   abs(self.g), abs(self.vrx), abs(self.vry), abs(self.vrz), abs(self.vg))


# --- force conditions, resolved to numbers ----------------------------------------------


@dataclass(frozen=True, slots=True)
class ForceTest:
    """``|reading| op threshold`` (``op`` one of ``< > = <= >=``; ``=`` within
    :data:`FORCE_EQ_TOL`)."""

    force: str
    op: str
    threshold: float

    def holds(self, forces: Forces) -> bool:
        v = abs(forces.of(self.force))
        t = self.threshold
        op = self.op
        if op == "<":
            return v < t
        if op == ">":
            return v > t
        if op == "<=":
            return v <= t
        if op == ">=":
            return v >= t
        return abs(v - t) <= FORCE_EQ_TOL

    def forces(self) -> tuple[str, ...]:
        return (self.force,)


@dataclass(frozen=True, slots=True)
class AllOf:
    items: tuple["Condition", ...]

    def holds(self, forces: Forces) -> bool:
        return all(i.holds(forces) for i in self.items)

    def forces(self) -> tuple[str, ...]:
        return tuple(f for i in self.items for f in i.forces())


@dataclass(frozen=True, slots=True)
class AnyOf:
    items: tuple["Condition", ...]

    def holds(self, forces: Forces) -> bool:
        return any(i.holds(forces) for i in self.items)

    def forces(self) -> tuple[str, ...]:
        return tuple(f for i in self.items for f in i.forces())


@dataclass(frozen=True, slots=True)
class NoneOf:
    """NOT of one condition."""

    item: "Condition"

    def holds(self, forces: Forces) -> bool:
        return not self.item.holds(forces)

    def forces(self) -> tuple[str, ...]:
        return self.item.forces()


Condition = Union[ForceTest, AllOf, AnyOf, NoneOf]


def thresholds(cond: "Condition") -> tuple[ForceTest, ...]:
    """Every test inside ``cond``."""
    if isinstance(cond, ForceTest):
        return (cond,)
    if isinstance(cond, NoneOf):
        return thresholds(cond.item)
    return tuple(t for i in cond.items for t in thresholds(i))


# --- commands and results ---------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class AxisMotion:
    """One axis of a motion statement, in the manipulator's own axes.

    ``displacement`` is the relative move (signed); None for a force-driven
    motion with no distance (it pushes in ``direction`` at most to the axis's
    limit).  ``guard`` (WHILE) keeps the axis moving only while it holds.
    ``push`` (WITH on this axis's own force) makes the axis push until its
    force's magnitude reaches ``push``; the displacement is then a maximum.
    ``force_driven``: the statement is a WITH (appendix 1's "force-driven"
    motion), so the displacement is a maximum even where this axis pushes to no
    force of its own (its WITH makes other axes comply).
    """

    axis: str
    displacement: float | None
    direction: int = 1
    guard: Condition | None = None
    push: float | None = None
    force_driven: bool = False

    def __post_init__(self):
        if self.direction not in (1, -1):
            raise ValueError(f"expected a direction of 1 or -1, found {self.direction}")
        if self.displacement is None and self.push is None:
            raise ValueError("expected a displacement, or a force to push to")

    @property
    def distance_is_maximum(self) -> bool:
        """Whether the displacement is a maximum rather than a destination
        (thesis appendix 1, l. 5881: the distance of a force-driven motion
        "serves as a maximum"; V.3.2, l. 4118: a guarded one moves "until either
        a distance ... is covered or the force threshold is exceeded"): a guarded
        (WHILE), pushing or force-driven (WITH) motion.  Its target past the
        axis's limit is cut to the limit, never refused (docs/semantics.md 8)."""
        return self.guard is not None or self.push is not None or self.force_driven


@dataclass(frozen=True)
class MotionCommand:
    """One motion statement: its axes together (SIMULT) and what bounds them.

    ``comply`` maps an axis that is not moved to the signed force it must hold
    while the others move (WITH (YFORCE = 0.): Y complies, carrying no force).
    ``comply_range`` maps an axis that is not moved to the signed forces
    ``(low, high)`` it holds still within and yields only to stay within
    (WITH (YFORCE < 2): (-2, 2), a force limit; WITH (YFORCE > 2): (2, inf),
    pressing with at least 2 N toward +y; docs/semantics.md 3).
    ``emergency_stop`` bounds the magnitude of the wrist's forces and of the
    moving axes' own readings: no motion is unguarded (LANGUAGE.md 8);
    ``emergency_torque`` bounds the torques' (newton-metres), see
    :attr:`torque_bound`.
    """

    motions: tuple[AxisMotion, ...]
    emergency_stop: float
    comply: Mapping[str, float] = field(default_factory=dict)
    comply_range: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    emergency_torque: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "comply", MappingProxyType(dict(self.comply)))
        object.__setattr__(self, "comply_range",
                           MappingProxyType({a: (float(lo), float(hi)) for a, (lo, hi) in self.comply_range.items()}))
        if not self.motions:
            raise ValueError("expected at least one axis in a motion")
        axes = [m.axis for m in self.motions]
        if len(set(axes)) != len(axes):
            raise ValueError(f"expected each axis once in a motion, found {axes}")
        both = set(axes) & (set(self.comply) | set(self.comply_range))
        if both:
            raise ValueError(f"expected an axis either moved or complying, found {sorted(both)} both")
        twice = set(self.comply) & set(self.comply_range)
        if twice:
            raise ValueError(f"expected a complying axis to hold a force or a range, found {sorted(twice)} both")
        for a, (lo, hi) in self.comply_range.items():
            if not lo <= hi:
                raise ValueError(f"expected a range low <= high for {a} to comply within, found ({lo}, {hi})")
        if not self.emergency_stop > 0:
            raise ValueError(f"expected a positive emergency stop, found {self.emergency_stop}")
        if self.emergency_torque is not None and not self.emergency_torque > 0:
            raise ValueError(f"expected a positive emergency torque, found {self.emergency_torque}")

    @property
    def torque_bound(self) -> float:
        """The emergency stop's bound on the torques' magnitudes (N m):
        ``emergency_torque``, or, when a caller gives none, the number
        ``emergency_stop`` itself (the bound before torques had their own)."""
        return self.emergency_stop if self.emergency_torque is None else self.emergency_torque

    @property
    def complying(self) -> tuple[str, ...]:
        """Every axis that complies (to a force or within a range)."""
        return tuple(self.comply) + tuple(self.comply_range)

    @property
    def axes(self) -> tuple[str, ...]:
        return tuple(m.axis for m in self.motions)


@dataclass(frozen=True)
class MotionResult:
    """How one motion statement ended (thesis V.3.2).

    ``displacements``: how far each axis moved (the driven ones and any that
    complied), signed; ``forces``: the reading at the end; ``duration``:
    seconds of (simulated) time it took; ``contacts``: names of what the
    moving solids touch at the end, for reports.
    """

    termination: Termination
    displacements: Mapping[str, float]
    forces: Forces
    duration: float
    contacts: tuple[str, ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "displacements", MappingProxyType(dict(self.displacements)))

    def displacement(self, axis: str) -> float:
        """How far ``axis`` moved (0 for an axis the motion did not move)."""
        return self.displacements.get(axis, 0.0)


@dataclass(frozen=True)
class PenetrationReport:
    """The deepest geometric penetration (metres) of each pair of solids that met,
    keyed by their names in order, and the deepest of all with its pair.

    Solids are the parts by name, the fixtures (TABLE, VISE, obstacles) and the
    HAND."""

    pairs: Mapping[tuple[str, str], float] = field(default_factory=dict)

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

    def among(self, names) -> tuple[float, tuple[str, str] | None]:
        """The deepest penetration between two of ``names`` (the parts, say:
        apart from the hand and the fixtures that hold them), and its pair."""
        names = set(names)
        inside = {k: v for k, v in self.pairs.items() if k[0] in names and k[1] in names}
        if not inside:
            return 0.0, None
        pair = max(inside, key=inside.get)
        return inside[pair], pair


#: Pose samples a second of simulated time when a caller asks for none
#: (docs/views.md: the replay's rate).
SAMPLE_RATE = 50.0


def quaternion(rotation) -> tuple[float, float, float, float]:
    """The unit quaternion ``(qx, qy, qz, qw)`` of a rotation matrix, ``qw >= 0``
    (Shepperd's method: the largest of the four diagonal combinations first)."""
    m = rotation
    t = m[0][0] + m[1][1] + m[2][2]
    if t > 0.0:
        s = math.sqrt(t + 1.0) * 2.0
        q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2.0
        q = (0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s)
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2.0
        q = ((m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s)
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2.0
        q = ((m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s, (m[1][0] - m[0][1]) / s)
    n = math.sqrt(sum(c * c for c in q))
    sign = -1.0 if q[3] < 0.0 else 1.0
    return tuple(float(sign * c / n) for c in q)


@dataclass(frozen=True)
class PoseSample:
    """Where everything stands at one moment of a motion (the replay's sample).

    ``t``: seconds of simulated time since the motion's start; ``poses``: the
    true frames in the table's (metres) of ``HAND`` (the hand's origin between
    the fingertips, the thesis's ARM-REFF, without the encoders' view of it),
    of every part, and of ``VISE`` where the cell has one (the vise turned by
    VRY about its grip frame, with its drawn error); ``g`` and ``vg`` the grip's
    and the vise's true openings (metres), ``vry`` the vise's turn (radians);
    ``end``: the sample taken once the motion has ended.
    """

    t: float
    poses: Mapping[str, Frame]
    g: float
    vg: float = 0.0
    vry: float = 0.0
    end: bool = False

    def __post_init__(self):
        object.__setattr__(self, "poses", MappingProxyType(dict(self.poses)))

    def vector(self, name: str) -> tuple[float, ...]:
        """``name``'s pose as ``(x, y, z, qx, qy, qz, qw)``, metres and a unit quaternion."""
        f = self.poses[name]
        return (*(float(v) for v in f.translation), *quaternion(f.rotation))


#: What a backend calls with each :class:`PoseSample`.
Sampler = Callable[[PoseSample], None]


def sample_period(rate: float) -> float:
    """The seconds between samples at ``rate`` samples a second (a positive, finite rate)."""
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0.0):
        raise ValueError(f"expected a positive sample rate (Hz), found {rate}")
    return 1.0 / float(rate)


class SampleStream:
    """A backend's sampler over its motions (the module notes): each motion's grid
    of times ``0, period, 2 period ...`` from its start (0 only on the first
    sampled motion: later ones start where the last ended, whose end sample
    stands there), and its end sample.  A grid sample that falls on the
    motion's end is dropped for the end sample (which sees what the motion's
    end did: a released part settled), so samples never share a time.
    """

    def __init__(self, sampler: Sampler, period: float):
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f"expected a positive sample period (s), found {period}")
        self.sampler = sampler
        self.period = float(period)
        self._first = True
        self._k = 0
        self._pending: PoseSample | None = None

    def begin(self) -> None:
        """A motion starts."""
        self._k = 0 if self._first else 1
        self._first = False
        self._pending = None

    @property
    def next_time(self) -> float:
        """The next grid time, seconds from the motion's start."""
        return self._k * self.period

    def grid(self, sample: PoseSample) -> None:
        """The sample of the grid's next time (``sample.t`` may differ from
        :attr:`next_time` by the backend's own step)."""
        if self._pending is not None:
            self.sampler(self._pending)
        self._pending = sample
        self._k += 1

    def end(self, sample: PoseSample, slack: float = 0.0) -> None:
        """The motion's end sample (``slack``: the backend's step, within which a
        grid sample is the end's)."""
        p = self._pending
        if p is not None and p.t < sample.t - slack:
            self.sampler(p)
        self._pending = None
        self.sampler(replace(sample, end=True))


class MotionRejected(LamaError):
    """The backend refuses a command before moving anything (a target beyond an
    axis's reach, a combination it cannot model); ``axis`` names the axis at fault.

    A target beyond an axis's range also carries the numbers, in SI:
    ``limits`` (least, greatest) and ``target``, so that the interpreter can
    say them in the program's own unit (LANGUAGE.md 2)."""

    def __init__(self, message: str, axis: str | None = None, limits: tuple[float, float] | None = None,
                 target: float | None = None):
        super().__init__(message)
        self.message = message
        self.axis = axis
        self.limits = limits
        self.target = target


@runtime_checkable
class ManipulatorBackend(Protocol):
    """What LLAMA needs of a manipulator (thesis appendix 1)."""

    @property
    def name(self) -> str:
        """The manipulator's name (LITTLE-ROBOT)."""

    @property
    def axes(self) -> tuple[str, ...]:
        """The axes it has (canonical names, :data:`lama.llama.names.AXES`)."""

    @property
    def rotations(self) -> tuple[str, ...]:
        """The rotation axes among them (the Little Robot: R and VRY)."""

    @property
    def accuracy(self) -> float:
        """Positioning error, metres (thesis I.1: 0.005 in at best)."""

    @property
    def resolution(self) -> float:
        """Smallest step, metres (thesis I.1: about 0.001 in)."""

    def limits(self, axis: str) -> tuple[float, float]:
        """The least and greatest position of ``axis``."""

    def position(self, axis: str) -> float:
        """The present position of ``axis``."""

    def positions(self) -> Mapping[str, float]:
        """Every axis's position."""

    def forces(self) -> Forces:
        """The present force reading."""

    def hand_pose(self) -> Frame:
        """The hand's frame in the table's (the thesis's ARM-REFF)."""

    def execute(self, command: MotionCommand) -> MotionResult:
        """Make one motion; raise :class:`MotionRejected` before moving if it cannot."""

    @property
    def start(self) -> object:
        """The :class:`lama.sim.start.StartState` the backend was built from
        (every backend's constructor is ``Backend(start, options=None)``)."""

    @property
    def world(self) -> World:
        """The world now: every part where the run has put it (true poses)."""

    @property
    def penetration(self) -> PenetrationReport:
        """The deepest interpenetration of every pair of solids so far."""

    @property
    def peak_forces(self) -> Forces:
        """The largest magnitude of every reading since the start."""

    def set_sampler(self, sampler: Sampler | None, period: float = 1.0 / SAMPLE_RATE) -> None:
        """Call ``sampler`` with a :class:`PoseSample` every ``period`` seconds of
        simulated time of each motion and once at its end (None: record nothing,
        at no cost); the module notes."""


#: The hand's start when nothing is given and the default reach of z above the
#: table: defined once, in lama.spatial.world, for the planner and every backend.
DEFAULT_START_HEIGHT = _world.DEFAULT_START_HEIGHT
DEFAULT_REACH_Z = _world.DEFAULT_REACH_HEIGHT
#: The rotation axes among the canonical ones.
ROTATION_AXES = ("RX", "RY", "R", "VRX", "VRY", "VRZ")


def axis_limits(world: World) -> dict[str, tuple[float, float]]:
    """Each axis's range (the same for every backend: X Y Z the hand's one reach,
    :meth:`lama.spatial.world.World.reach_box`; R a full turn; G and VG from
    closed to fully open)."""
    m = world.manipulator
    (x0, y0, z0), (x1, y1, z1) = world.reach_box()
    vise_max = world.vise.max_opening if world.vise is not None else 0.0
    return {"X": (x0, x1), "Y": (y0, y1), "Z": (z0, z1), "R": (-math.pi, math.pi), "G": (0.0, m.max_opening),
            "VRY": (-math.pi / 2.0, math.pi / 2.0), "VG": (0.0, vise_max)}


def default_start(world: World) -> dict[str, float]:
    """The axes' start when none is given (see :data:`DEFAULT_START_HEIGHT`)."""
    return {**world.default_hand_start(), "VRY": 0.0, "VG": world.vise.gap if world.vise is not None else 0.0}


class ManipulatorViews:
    """The protocol's plain views, shared by every backend: they read
    ``self._manipulator`` (a :class:`lama.spatial.world.Manipulator`) and
    ``self._axes`` (its canonical axes)."""

    @property
    def name(self) -> str:
        return self._manipulator.name

    @property
    def axes(self) -> tuple[str, ...]:
        return self._axes

    @property
    def rotations(self) -> tuple[str, ...]:
        return tuple(a for a in self._axes if a in ROTATION_AXES)

    @property
    def accuracy(self) -> float:
        return self._manipulator.accuracy

    @property
    def resolution(self) -> float:
        return self._manipulator.resolution


def little_robot_axes(manipulator) -> tuple[str, ...]:
    """The canonical axes of a :class:`lama.spatial.world.Manipulator` (``RZ`` read as ``R``)."""
    return tuple("R" if a == "RZ" else a for a in manipulator.axes)


__all__ = [
    "AXIS_FIELD",
    "AllOf",
    "AnyOf",
    "AxisMotion",
    "Condition",
    "FORCE_EQ_TOL",
    "FORCE_FIELDS",
    "ForceTest",
    "Forces",
    "ManipulatorBackend",
    "MotionCommand",
    "MotionRejected",
    "MotionResult",
    "NoneOf",
    "PenetrationReport",
    "PoseSample",
    "SAMPLE_RATE",
    "SampleStream",
    "Sampler",
    "quaternion",
    "sample_period",
    "Termination",
    "DEFAULT_REACH_Z",
    "DEFAULT_START_HEIGHT",
    "ManipulatorViews",
    "axis_limits",
    "default_start",
    "ROTATION_AXES",
    "little_robot_axes",
    "thresholds",
]
