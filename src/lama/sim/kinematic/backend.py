"""The kinematic backend: :class:`KinematicBackend`, LLAMA's motions on exact
geometry without dynamics (:mod:`lama.sim.kinematic` describes the model).

It builds each motion's scene (:mod:`lama.sim.kinematic.contact`) from the
World, the hand's and the vise's pieces, advances it from contact event to
contact event (pushing free parts with the fingers or the jaws, sliding along
surfaces by :func:`lama.sim.kinematic.compliance.compliant_velocity`), and
ends a blocked motion at the force
:func:`lama.sim.kinematic.compliance.stop_force` finds.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Mapping

import numpy as np

from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_y, rot_z
from lama.geometry.primitives import Cuboid
from lama.sim.kinematic.compliance import (
    JAM_RESIDUAL,
    MAX_FORCE,
    compliant_velocity,
    jam_wrench,
    least_correction,
    stop_force,
)
from lama.sim.physics.constants import (
    ADMITTANCE_ROTATION,
    ADMITTANCE_TRANSLATION,
    CLAMP_FORCE,
    COMPLY_DEADBAND,
    COMPLY_DEADBAND_TORQUE,
    COMPLY_MAX_SPEED,
    GRIP_FORCE,
    GRIP_SPEED_FREE,
    GRIP_SPEED_GUARDED,
    ROTATION_RADIUS,
    ROTATION_SPEED_FREE,
    ROTATION_SPEED_GUARDED,
    SPEED_FREE,
    SPEED_GUARDED,
)
from lama.sim.kinematic.contact import (
    CONTACT_GAP,
    FIXED,
    Contact,
    GroupMotion,
    Item,
    Scene,
    first_contact,
    is_finger,
    near,
    snap,
)
from lama.sim.protocol import (
    AXIS_FIELD,
    SAMPLE_RATE,
    PenetrationReport,
    PoseSample,
    Sampler,
    SampleStream,
    quaternion,
    little_robot_axes,
    AllOf,
    Forces,
    ManipulatorViews,
    MotionCommand,
    MotionRejected,
    MotionResult,
    Termination,
    axis_limits,
)
from lama.sim.start import HAND_TRANSLATIONS, StartState
from lama.spatial.intersection import Solid
from lama.spatial.world import Placed, World
from lama.tolerances import (
    LENGTH_EPS,
    MOTION_SCALE_FLOOR,
    NORMAL_SNAP,
    OVERLAP_EPS,
    PRESS_SEGMENT_FLOOR,
    PROBE_FRACTION,
    ROUNDING_FRACTION,
    SLOPE_EPS,
)

#: Seconds without perceptible motion after which a stalled motion is aborted
#: (the thesis's TIME termination, V.3.2).
STALL_TIME = 1.0
# Speeds (the physical backend's, lama.sim.physics.constants, so that the axes
# of a SIMULT, each at its own speed, arrive in the same order on both): X Y Z
# in metres a second, R and VRY in radians a second, G and VG in metres a
# second; a motion with a force test (WHILE, WITH) at the guarded ones.
#: A pressing axis (WITH (YFORCE = f), f not 0) seeks contact again after this
#: many resolutions of the moving axes' travel.
PRESS_SEGMENT_RESOLUTIONS = 10
#: Contact events a compliant motion may meet before it is taken as jammed.
MAX_EVENTS = 200
#: Turning while complying (:meth:`KinematicBackend._turn_complying`): a step
#: moves no point of the hand more than this many resolutions; its contacts are
#: corrected at most TURN_CORRECTIONS times; a step halved below TURN_MIN_STEP
#: resolutions is blocked.
TURN_STEP_RESOLUTIONS = 1.0
TURN_CORRECTIONS = 8
TURN_MIN_STEP = 1e-3
#: The radius (metres) that weighs a complying rotation against a complying
#: translation in the least correction: the physical backend's admittances,
#: sqrt(ADMITTANCE_TRANSLATION / ADMITTANCE_ROTATION) (a complying axis moves
#: in proportion to its admittance times its force).
TURN_ROTATION_RADIUS = math.sqrt(ADMITTANCE_TRANSLATION / ADMITTANCE_ROTATION)

_HAND_AXES = ("X", "Y", "Z", "R", "G")
_VISE_AXES = ("VRY", "VG")
#: A motion's groups of pieces: the hand (the wrist, what it holds, and the
#: fingers unless the grip moves), each finger while it does, the vise's jaws and
#: what they clamp while VRY turns them, each jaw while VG moves it.
H, F1, F2, V, J1, J2 = range(6)
#: The group of a part let go, while it settles (:meth:`KinematicBackend._drop`).
DROPPING = 6
_HAND_GROUPS = (H, F1, F2)
_VISE_GROUPS = (V, J1, J2)


#: Seconds within which a grid time and a keyframe's coincide (float rounding of sums).
_SAMPLE_SLACK = 1e-9
#: Quaternions closer than this (1 - their dot product) interpolate as one rotation.
_SLERP_SAME = 1e-12


@dataclass
class _MotionSampling:
    """What the sampler keeps over one motion: the axes and the parts' poses at its
    start, what moves with the hand and with the vise, the vise's grip centre,
    and the last keyframe ``(t, axes, pushed parts' poses)``."""

    q0: dict
    poses: dict
    hand: frozenset
    vise: frozenset
    centre: object
    last: tuple = (0.0, {}, {})


def _interpolate(a: Frame, b: Frame, w: float) -> Frame:
    """The pose ``w`` of the way from ``a`` to ``b``: position linearly, rotation by slerp."""
    if w <= 0.0:
        return a
    if w >= 1.0:
        return b
    p = (1.0 - w) * np.asarray(a.translation, dtype=float) + w * np.asarray(b.translation, dtype=float)
    qa, qb = np.array(quaternion(a.rotation)), np.array(quaternion(b.rotation))
    dot = float(qa @ qb)
    if dot < 0.0:
        qb, dot = -qb, -dot
    if dot > 1.0 - _SLERP_SAME:
        return Frame(a.rotation, p, check=False)
    theta = math.acos(min(dot, 1.0))
    q = (math.sin((1.0 - w) * theta) * qa + math.sin(w * theta) * qb) / math.sin(theta)
    x, y, z, r = q / np.linalg.norm(q)
    rot = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * r), 2 * (x * z + y * r)],
                    [2 * (x * y + z * r), 1 - 2 * (x * x + z * z), 2 * (y * z - x * r)],
                    [2 * (x * z - y * r), 2 * (y * z + x * r), 1 - 2 * (x * x + y * y)]])
    return Frame(rot, p, check=False)


@dataclass(frozen=True)
class KinematicOptions:
    """The kinematic backend's knobs (defaults: the module's constants):
    ``stall_time``, the seconds a stalled motion waits before it ends by TIME;
    ``grip_force`` and ``clamp_force``, the squeezes (N) of the grip and the vise
    on the parts they hold at the start (the physical backend's,
    :data:`lama.sim.physics.constants.GRIP_FORCE` and ``CLAMP_FORCE``)."""

    stall_time: float = STALL_TIME
    grip_force: float = GRIP_FORCE
    clamp_force: float = CLAMP_FORCE

    def __post_init__(self):
        if not self.stall_time >= 0.0:
            raise ValueError(f"expected a stall time >= 0, found {self.stall_time}")
        if not (self.grip_force > 0.0 and self.clamp_force > 0.0):
            raise ValueError(f"expected squeezes > 0, found {self.grip_force} and {self.clamp_force}")


class KinematicBackend(ManipulatorViews):
    """The Little Robot on exact geometry (see :mod:`lama.sim.kinematic`).

    ``start`` is the trial's :class:`lama.sim.start.StartState`: the cell as it
    really is (``start.world``: parts with holder "HAND" start held, with
    "VISE" clamped; the VISE where its drawn error puts it) and the axes,
    commanded and true.  The hand really is at its commanded position plus the
    drawn positioning error (``start.hand_error``); X, Y and Z read the
    commanded position (the encoders do not see the error), as on the physical
    backend.  Readings are exact: the drawn sensor bias is the physical
    sensor's, and this backend has no sensor noise either.  ``options``:
    :class:`KinematicOptions` (None: the defaults).  The hand must start clear
    of everything.  Build it by name with :func:`lama.sim.registry.build_backend`.
    """

    def __init__(self, start: StartState, options: KinematicOptions | None = None):
        self._start = start
        self._options = KinematicOptions() if options is None else options
        world = start.world
        self._world = world
        m = world.manipulator
        self._manipulator = m
        self._axes = little_robot_axes(m)
        vise = world.vise
        self._limits = axis_limits(world)
        self._q = dict(start.axes)
        self._offset = dict(zip(HAND_TRANSLATIONS, start.hand_error))
        self._vise_error = world.fixtures["VISE"].pose if "VISE" in world.fixtures else Frame.identity()
        # The squeezes on what the start holds (thesis IV.4, IV.6): the physical
        # backend's, so that GFORCE and VGFORCE read the same from the start.
        held = any(p.holder == "HAND" for p in world.parts.values())
        clamped = any(p.holder == "VISE" for p in world.parts.values())
        self._squeeze = self._options.grip_force if held else 0.0
        self._vise_squeeze = self._options.clamp_force if clamped else 0.0
        #: Parts the vise clamped while the hand held them: held by the HAND in
        #: the world, fixed to the vise as well; the hand letting go leaves them
        #: clamped (VISE), the vise letting go leaves them held.
        self._clamped_held: set[str] = set()
        #: A push that reached its force (a WITH's `=`, `>` or `>=` on the driven
        #: axis) goes on pushing where it stopped (docs/semantics.md 2, 7): axis ->
        #: its reading, until the axis moves or complies or the contact is lost.
        self._pushing: dict[str, float] = {}
        #: Parts let go by the motion under way, to settle when it ends.
        self._let_go: set[str] = set()
        self._forces = Forces(g=self._squeeze, vg=self._vise_squeeze)
        self._peak = dict.fromkeys(Forces.__slots__, 0.0)
        self._penetration: dict[tuple[str, str], float] = {}
        self._solids: dict[str, Solid] = {}
        self._fixture_items: dict[str, list[Item]] = {}
        self._hand_models = self._hand_solids()
        #: The pose sampler (:meth:`set_sampler`) and the motion it samples.
        self._samples: SampleStream | None = None
        self._sampling: _MotionSampling | None = None
        if vise is not None and "VISE" in world.fixtures:
            self._world = self._with_vise(world)
        clash = self._clash()
        if clash is not None:
            raise LamaModelError(f"expected the hand to start clear of the cell, found it {-clash[1]:.3g} m into {clash[0]} "
                                 f"(seed {start.seed})", world.manipulator.span)

    # --- the protocol's views -------------------------------------------------------
    @property
    def world(self) -> World:
        """The cell now: parts where the motions left them, held ones attached."""
        return self._world

    def limits(self, axis: str) -> tuple[float, float]:
        if axis not in self._limits or axis not in self._axes:
            raise MotionRejected(f"expected an axis of {self.name} ({' '.join(self._axes)}), found {axis}", axis)
        return self._limits[axis]

    @property
    def start(self) -> StartState:
        """The start this backend was built from."""
        return self._start

    @property
    def options(self) -> KinematicOptions:
        return self._options

    def position(self, axis: str) -> float:
        """Where the manipulator believes the axis is: X, Y and Z less the hand's
        drawn positioning error, the rest exactly."""
        if axis not in self._q or axis not in self._axes:
            raise MotionRejected(f"expected an axis of {self.name} ({' '.join(self._axes)}), found {axis}", axis)
        return self._q[axis] - self._offset.get(axis, 0.0)

    def true_position(self, axis: str) -> float:
        """Where the axis really is."""
        return self._q[axis]

    def _true_limits(self, axis: str) -> tuple[float, float]:
        """The range of ``axis`` where the axis really is: the limits bound what the
        encoders read (:meth:`limits`), so the true ones carry the hand's offset."""
        lo, hi = self._limits[axis]
        off = self._offset.get(axis, 0.0)
        return lo + off, hi + off

    def positions(self) -> Mapping[str, float]:
        return {a: self.position(a) for a in self._axes if a in self._q}

    def forces(self) -> Forces:
        return self._forces

    @property
    def peak_forces(self) -> Forces:
        """The largest magnitude of every reading since the start (each motion's
        reading at its end: quasi-static forces only rise until a motion stops)."""
        return Forces(**self._peak)

    @property
    def penetration(self) -> PenetrationReport:
        """The deepest overlap of each pair of solids at the end of any motion, beyond
        the touching band (:data:`lama.tolerances.OVERLAP_EPS`).  Rigid stops keep
        the motions themselves out of each other; what is found is what the start
        already had, or what a motion the model does not stop (a part released
        into another) left."""
        return PenetrationReport(self._penetration)

    def hand_pose(self) -> Frame:
        """The hand's frame as the manipulator believes it (its encoders)."""
        return Frame(rot_z(self.position("R")), (self.position("X"), self.position("Y"), self.position("Z")),
                     check=False)

    def true_hand_pose(self) -> Frame:
        """The hand's frame where it really is."""
        q = self._q
        return Frame(rot_z(q["R"]), (q["X"], q["Y"], q["Z"]), check=False)

    def held(self) -> tuple[str, ...]:
        """The parts the hand holds (directly)."""
        return tuple(n for n, p in self._world.parts.items() if p.holder == "HAND")

    # --- pose samples (docs/views.md) -------------------------------------------------
    def set_sampler(self, sampler: Sampler | None, period: float = 1.0 / SAMPLE_RATE) -> None:
        """Record a :class:`~lama.sim.protocol.PoseSample` every ``period`` seconds of
        each motion and once at its end (None: none, at no cost).

        The motion is quasi-static and computed from contact event to contact
        event: between two events every axis moves at a constant velocity, so
        the axes are interpolated linearly between the events' states (the
        *keyframes*, one after every step of the motion's computation) and the
        solids follow them exactly: the hand's frame from X Y Z R, what the
        hand carries with the hand, what the vise carries with VRY, a part the
        fingers or the jaws push between its poses at the two events
        (position linearly, rotation by slerp).  A stall holds the last state
        for :attr:`KinematicOptions.stall_time`; the end sample is the state
        after the motion (a part let go settled where it falls)."""
        self._samples = None if sampler is None else SampleStream(sampler, period)

    def _sample_begin(self) -> None:
        """A motion starts (its releases made): what moves with what, and its first keyframe."""
        if self._samples is None:
            return
        self._samples.begin()
        w = self._world
        c = w.vise.grip_frame().translation if w.vise is not None else None
        self._sampling = _MotionSampling(dict(self._q), {n: p.pose for n, p in w.parts.items()},
                                         frozenset(w.carried_by("HAND")),
                                         frozenset(w.carried_by("VISE")) if w.vise is not None else frozenset(), c)
        self._keyframe(0.0, dict(self._q), {})

    def _vise_turn(self, vry: float, centre) -> Frame:
        """The vise's frame turned by ``vry`` about its grip frame (with its drawn error)."""
        return self._vise_error @ (Frame.translation_only(centre) @ Frame(rot_y(vry), None, check=False)
                                   @ Frame.translation_only(-np.asarray(centre, dtype=float)))

    def _pose_sample(self, t: float, q: Mapping[str, float], pushed: Mapping[str, Frame]) -> PoseSample:
        """The sample at ``t`` of the motion under way, its axes at ``q`` (true)."""
        m = self._sampling
        q0 = m.q0
        hand = Frame(rot_z(q["R"]), (q["X"], q["Y"], q["Z"]), check=False)
        poses = {"HAND": hand}
        hand_delta = (Frame.translation_only((q["X"], q["Y"], q["Z"])) @ Frame(rot_z(q["R"] - q0["R"]), None, check=False)
                      @ Frame.translation_only((-q0["X"], -q0["Y"], -q0["Z"])))
        vise_delta = None
        if m.centre is not None:
            turned = self._vise_turn(q.get("VRY", 0.0), m.centre)
            poses["VISE"] = turned
            if q.get("VRY", 0.0) != q0.get("VRY", 0.0):
                vise_delta = turned @ self._vise_turn(q0.get("VRY", 0.0), m.centre).inverse()
        for name, pose in m.poses.items():
            if name in pushed:
                poses[name] = pushed[name]
            elif name in m.hand:
                poses[name] = hand_delta @ pose
            elif vise_delta is not None and name in m.vise:
                poses[name] = vise_delta @ pose
            else:
                poses[name] = pose
        return PoseSample(t, poses, q["G"], q.get("VG", 0.0), q.get("VRY", 0.0))

    def _keyframe(self, t: float, q: Mapping[str, float], pushed: Mapping[str, Frame]) -> None:
        """The motion's state at ``t``: the grid's samples since the last keyframe,
        interpolated between it and this one."""
        m, stream = self._sampling, self._samples
        t0, qa, pa = m.last
        while stream.next_time <= t + _SAMPLE_SLACK:
            tau = stream.next_time
            w = 1.0 if t <= t0 else min(max((tau - t0) / (t - t0), 0.0), 1.0)
            qi = {a: qa.get(a, v) + w * (v - qa.get(a, v)) for a, v in q.items()}
            pi = {n: _interpolate(pa.get(n, m.poses[n]), f, w) for n, f in pushed.items()}
            stream.grid(self._pose_sample(tau, qi, pi))
        m.last = (t, dict(q), dict(pushed))

    def _sample_end(self, duration: float) -> None:
        """The motion has ended after ``duration`` seconds: the grid to its end (a
        stall holds still), then the end sample, the state after it."""
        if self._sampling is None:
            return
        _t, q, pushed = self._sampling.last
        self._keyframe(duration, q, pushed)
        m = self._sampling
        m.poses = {n: p.pose for n, p in self._world.parts.items()}
        m.hand = m.vise = frozenset()
        self._samples.end(self._pose_sample(duration, dict(self._q), {}), _SAMPLE_SLACK)
        self._sampling = None

    # --- setup -----------------------------------------------------------------------
    def _hand_solids(self) -> dict[str, Solid]:
        m = self._manipulator
        return {
            "WRIST": Solid.from_polyhedra("HAND", [("WRIST", Cuboid(*m.wrist).polyhedron)]),
            "FINGER-1": Solid.from_polyhedra("HAND", [("FINGER-1", Cuboid(*m.finger).polyhedron)]),
            "FINGER-2": Solid.from_polyhedra("HAND", [("FINGER-2", Cuboid(*m.finger).polyhedron)]),
        }

    def _hand_frames(self) -> dict[str, Frame]:
        m = self._manipulator
        fx, _fy, fz = m.finger
        wz = m.wrist[2]
        g = self._q["G"]
        pose = self.true_hand_pose()
        return {
            "WRIST": pose @ Frame.translation_only((0.0, 0.0, fz + wz / 2.0)),
            "FINGER-1": pose @ Frame.translation_only((-(g + fx) / 2.0, 0.0, fz / 2.0)),
            "FINGER-2": pose @ Frame.translation_only(((g + fx) / 2.0, 0.0, fz / 2.0)),
        }

    def _vise_pose(self) -> Frame:
        """The vise's displacement by VRY: a rotation about the table's y axis
        through the vise's grip frame, of the base and the jaws together (as the
        physical model's VRY body carries them, lama.sim.mjcf)."""
        vise = self._world.vise
        c = vise.grip_frame().translation
        return Frame.translation_only(c) @ Frame(rot_y(self._q["VRY"]), None, check=False) @ Frame.translation_only(-c)

    def _with_vise(self, world: World) -> World:
        """``world`` with the VISE fixture at the present VG and VRY."""
        vise = replace(world.vise, opening=self._q["VG"])
        part = vise.part()
        turn = self._vise_pose()
        objects = tuple(replace(o, frame=turn @ o.frame) for o in part.objects)
        fixtures = dict(world.fixtures)
        fixtures["VISE"] = Placed(replace(part, objects=objects), self._vise_error)
        return replace(world, vise=vise, fixtures=fixtures)

    def _solid(self, name: str, placed: Placed) -> Solid:
        if name not in self._solids:
            self._solids[name] = Solid.from_part(placed.part, Frame.identity(), name=name)
        return self._solids[name].at(placed.pose)

    def _items(self, solid: Solid, group: int, label_prefix: str = "") -> list[Item]:
        out = []
        for piece in solid.pieces:
            tf = piece.transform
            out.append(
                Item(solid.name, label_prefix + piece.label, piece.geometry, np.array(tf.getRotation(), dtype=float),
                      np.array(tf.getTranslation(), dtype=float), np.array(piece.outer.vertices, dtype=float), group)
            )
        return out

    # --- groups ---------------------------------------------------------------------------
    def _scene_items(self, groups: Mapping[str, int]) -> list[Item]:
        """Every piece of the cell and the hand, each in the group its body is assigned
        (``groups``: body name -> group; the rest fixed).  Hand bodies are named
        HAND:WRIST, HAND:FINGER-1, HAND:FINGER-2."""
        items: list[Item] = []
        frames = self._hand_frames()
        for part_name, solid in self._hand_models.items():
            items += self._items(solid.at(frames[part_name]), groups.get("HAND:" + part_name, FIXED))
        for name, placed in self._world.fixtures.items():
            if name == "VISE" and self._world.vise is not None:
                items += self._vise_items(groups)
            elif name in groups:
                items += self._items(self._solid(name, placed), groups[name])
            else:  # fixtures never move: their pieces are made once and shared
                if name not in self._fixture_items:
                    self._fixture_items[name] = self._items(self._solid(name, placed), FIXED)
                items += self._fixture_items[name]
        for name, placed in self._world.parts.items():
            items += self._items(self._solid(name, placed), groups.get(name, FIXED))
        return items

    def _vise_items(self, groups: Mapping[str, int]) -> list[Item]:
        placed = self._world.fixtures["VISE"]
        part = placed.part
        out = []
        for obj in part.objects:
            name = "VISE:" + obj.name
            poly = obj.primitive.polyhedron.transformed(placed.pose @ obj.frame)
            solid = Solid.from_polyhedra("VISE", [(obj.name, poly)])
            out += self._items(solid, groups.get(name, groups.get("VISE", FIXED)))
        return out

    def _clash(self) -> tuple[str, float] | None:
        groups = {"HAND:WRIST": 0, "HAND:FINGER-1": 0, "HAND:FINGER-2": 0}
        for n in self._world.carried_by("HAND"):
            groups[n] = 0
        items = self._scene_items(groups)
        scene = Scene(items, {}, self._probe(), False)
        hand = [i for i in items if i.group == 0]
        for h in hand:
            for o in items:
                if o.group == 0 or not near(h, o, 0.0):
                    continue
                d = scene.distance(h, o, 0.0)[0]
                if d < -OVERLAP_EPS:
                    return o.owner, d
        return None

    def _probe(self) -> float:
        return max(self._manipulator.resolution * PROBE_FRACTION, 10.0 * CONTACT_GAP)

    # --- executing ------------------------------------------------------------------------
    def execute(self, command: MotionCommand) -> MotionResult:
        targets, pushes, guard, guarded = self._plan(command)
        comply = dict(command.comply)
        for axis in tuple(comply) + tuple(command.comply_range):
            if axis not in ("X", "Y", "Z", "R"):
                raise MotionRejected(f"the kinematic backend complies along X, Y, Z and R, found {axis}", axis)
        if ("VRY" in targets or "VG" in targets) and self._world.vise is None:
            raise MotionRejected("expected a vise in the cell", "VRY" if "VRY" in targets else "VG")
        bounds = (command.emergency_stop, command.torque_bound)
        base = self._base()
        if guard is not None and not guard.holds(base):
            self._forces = base
            self._sample_begin()
            self._sample_end(0.0)
            return self._ended(MotionResult(Termination.FORCE, {}, base, 0.0, ()))
        for axis in list(self._pushing):  # a push lets go once its axis moves or complies
            if targets.get(axis) or axis in comply or axis in command.comply_range:
                del self._pushing[axis]
        result = self._execute(command, targets, pushes, guard, guarded, comply, bounds)
        if result.termination is Termination.FORCE:
            for axis, p in pushes.items():
                v = getattr(result.forces, self._field(axis))
                if abs(v) >= abs(p) * (1.0 - ROUNDING_FRACTION):
                    self._pushing[axis] = v
        elif not result.contacts:
            self._pushing.clear()  # the hand moved off what it pushed on
        self._drop(self._let_go)
        self._let_go = set()
        self._sample_end(result.duration)
        return result

    def _execute(self, command: MotionCommand, targets, pushes, guard, guarded, comply, bounds) -> MotionResult:
        """:meth:`execute` past its start: the releases, then the motion."""
        if targets.get("G", 0.0) > 0.0:
            self._release_hand()
        if targets.get("VG", 0.0) > 0.0:
            self._release_vise()
        self._sample_begin()
        base = self._base()
        if self._clamped_held and any(targets.get(a, 0.0) for a in ("X", "Y", "Z", "R")):
            return self._ended(self._held_fast(targets, pushes, guard, bounds, base))
        ranges = dict(command.comply_range)
        if "R" in comply or "R" in ranges or ((comply or ranges) and targets.get("R", 0.0)):
            return self._ended(self._turn_complying(targets, pushes, guard, bounds, base, comply, guarded, ranges))
        return self._ended(self._run(targets, pushes, guard, bounds, base, comply, guarded, ranges))

    def _base(self) -> Forces:
        """The reading at rest: the squeezes of what the grip and the vise hold, and
        any push that goes on pushing."""
        return Forces(g=self._squeeze if self.held() else 0.0, vg=self._vise_squeeze,
                      **{self._field(a): v for a, v in self._pushing.items()})

    def _release_hand(self) -> None:
        """Opening the grip lets go of everything the hand holds; what the vise
        clamps stays clamped."""
        world = self._world
        for name in self.held():
            world = world.attach(name, "VISE" if name in self._clamped_held else None)
            if name not in self._clamped_held:
                self._let_go.add(name)
        self._clamped_held.clear()
        self._world = world
        self._squeeze = 0.0

    def _release_vise(self) -> None:
        """Opening the jaws lets go of what they clamp; what the hand holds, it holds."""
        world = self._world
        for name, p in world.parts.items():
            if p.holder == "VISE":
                world = world.attach(name, None)
                if name not in self._clamped_held:
                    self._let_go.add(name)
        self._world = world
        self._vise_squeeze = 0.0
        self._clamped_held.clear()

    def _drop(self, names) -> None:
        """Each part let go that nothing holds now falls straight down until it
        rests on what lies under it (quasi-static: it does not tip or bounce;
        docs/semantics.md 5), at most to the table's plane."""
        for name in sorted(names):
            placed = self._world.parts.get(name)
            if placed is None or placed.holder is not None:
                continue
            items = self._scene_items({name: DROPPING})
            fall = min(float(i.verts[:, 2].min()) for i in items if i.group == DROPPING)
            if fall <= CONTACT_GAP:
                continue
            scene = Scene(items, {DROPPING: GroupMotion(np.array([0.0, 0.0, -fall]), np.zeros(3), np.zeros(3))},
                          self._probe(), False)
            hit, _pairs = first_contact(scene, 1.0)
            drop = fall * min(hit, 1.0)
            if drop > CONTACT_GAP:
                self._world = self._world.moved(name, Frame.translation_only((0.0, 0.0, -drop)) @ placed.pose)

    def _ended(self, result: MotionResult) -> MotionResult:
        """Keep a motion's peaks and the overlaps it left (:attr:`peak_forces`,
        :attr:`penetration`)."""
        peak = self._peak
        for k in peak:
            peak[k] = max(peak[k], abs(getattr(result.forces, k)))
        self._measure_penetration()
        return result

    def _measure_penetration(self) -> None:
        """The deepest overlap of every pair of solids now (parts, the hand, the
        fixtures; a mechanism's own pieces and two fixtures never count)."""
        items = self._scene_items({})
        scene = Scene(items, {}, self._probe(), False)
        fixtures = set(self._world.fixtures)
        pen = self._penetration
        for i, a in enumerate(items):
            for b in items[i + 1:]:
                if a.owner == b.owner or (a.owner in fixtures and b.owner in fixtures) or not near(a, b, 0.0):
                    continue
                d = scene.distance(a, b, 0.0)[0]
                if d < -OVERLAP_EPS:
                    key = tuple(sorted((a.owner, b.owner)))
                    pen[key] = max(pen.get(key, 0.0), -d)

    def _plan(self, command: MotionCommand):
        """(each axis's displacement, the pushes, the guard, whether the motion is
        guarded): a target past a limit is cut to it where the distance is a
        maximum (:attr:`lama.sim.protocol.AxisMotion.distance_is_maximum`; G and
        VG always), else refused."""
        targets: dict[str, float] = {}
        pushes: dict[str, float] = {}
        guards = []
        for m in command.motions:
            if m.axis not in self._axes or m.axis not in self._limits:
                raise MotionRejected(f"expected an axis of {self.name} ({' '.join(self._axes)}), found {m.axis}", m.axis)
            lo, hi = self._true_limits(m.axis)  # the limits are the encoders': the true ones carry the offset
            q = self._q[m.axis]
            if m.displacement is None:
                d = (hi if m.direction > 0 else lo) - q
            else:
                d = m.displacement
                if not lo - LENGTH_EPS <= q + d <= hi + LENGTH_EPS:
                    if m.axis in ("G", "VG") or m.distance_is_maximum:
                        d = min(max(q + d, lo), hi) - q
                    else:
                        off = self._offset.get(m.axis, 0.0)
                        lo, hi, target = lo - off, hi - off, q + d - off
                        raise MotionRejected(
                            f"expected {m.axis} to stay within {lo:.6g}..{hi:.6g}, found a target of {target:.6g}", m.axis,
                            limits=(lo, hi), target=target)
            targets[m.axis] = d
            if m.guard is not None:
                guards.append(m.guard)
            if m.push is not None:
                pushes[m.axis] = m.push
        guarded = bool(guards or pushes or command.comply or command.comply_range
                       or any(getattr(m, "force_driven", False) for m in command.motions))
        guard = AllOf(tuple(guards)) if guards else None
        return targets, pushes, guard, guarded

    @staticmethod
    def _speed(axis: str, guarded: bool) -> float:
        """The axis's speed (the physical backend's, guarded or free)."""
        if axis in ("R", "VRY"):
            return ROTATION_SPEED_GUARDED if guarded else ROTATION_SPEED_FREE
        if axis in ("G", "VG"):
            return GRIP_SPEED_GUARDED if guarded else GRIP_SPEED_FREE
        return SPEED_GUARDED if guarded else SPEED_FREE

    # --- the motion -------------------------------------------------------------------------
    def _run(self, targets, pushes, guard, bounds, base, comply, guarded, ranges=None) -> MotionResult:
        """One motion statement, its axes each at its own speed (thesis V.1.3: "all
        the axes are independently servoed"): phases of constant velocities, each
        ending where an axis arrives; contact events inside a phase; compliance
        of X Y Z; the stop force at a block; a stall holds the axes it blocks while
        the others go on."""
        q0 = dict(self._q)
        world = self._world
        rem = {a: d for a, d in targets.items() if d != 0.0}
        speed = {a: self._speed(a, guarded) for a in rem}
        gripping, turning, jawing = "G" in rem, "VRY" in rem, "VG" in rem
        groups = {"HAND:WRIST": H, "HAND:FINGER-1": F1 if gripping else H, "HAND:FINGER-2": F2 if gripping else H}
        for name in world.carried_by("HAND"):
            groups[name] = H
        if turning or jawing:
            groups["VISE:FIXED-JAW"] = J1 if jawing else V
            groups["VISE:MOVING-JAW"] = J2 if jawing else V
            if turning:
                for name in world.carried_by("VISE"):
                    groups[name] = V
        items = self._scene_items(groups)
        if turning:  # the base turns with the jaws (and what they clamp) and, a fixture, meets no fixture
            items = [i for i in items if not (i.owner == "VISE" and i.label == "BASE")]
        scene = Scene(items, {}, self._probe(), "R" in rem or turning)
        old_vise = self._vise_pose() if world.vise is not None else None
        if world.vise is not None:
            err = self._vise_error
            centre_v = np.array(err.apply(np.array(world.vise.grip_frame().translation, dtype=float)), dtype=float)
            yv = np.array(err.rotation, dtype=float) @ np.array([0.0, 1.0, 0.0])
        origin = np.array([q0["X"], q0["Y"], q0["Z"]])
        compliant = {"XYZ".index(k): f for k, f in comply.items()}
        pressing = {c: f for c, f in compliant.items() if f != 0.0}
        # Complying within a range (docs/semantics.md 3): one that holds 0 is a force
        # limit (the axis holds until its reading would pass the range, then yields
        # carrying that bound); one that does not presses with its bound nearest 0,
        # never yields back, and holds at a jam.
        limit_axes: dict[int, tuple[float, float]] = {}
        press_axes: dict[int, float] = {}
        for k, (lo, hi) in (ranges or {}).items():
            c = "XYZ".index(k)
            if lo <= 0.0 <= hi:
                limit_axes[c] = (lo, hi)
            else:
                press_axes[c] = lo if lo > 0.0 else hi
                compliant[c] = press_axes[c]
                pressing[c] = press_axes[c]
        yielded: dict[int, float] = {}
        pushers = ((F1, F2) if gripping and rem["G"] < 0 else ()) + ((J1, J2) if jawing and rem["VG"] < 0 else ())
        # The jaws closing on a part the hand holds, the hand standing still, slide
        # it along the fingers' pads to the vise's centre (the grip's friction
        # yields to the vise, as on the physical backend).
        slips = jawing and not any(a in rem for a in _HAND_AXES)
        moved = np.zeros(3)  # the hand origin's displacement so far
        turned = dict.fromkeys(("R", "G", "VRY", "VG"), 0.0)
        st = {"a": np.zeros(3), "vel": {}}

        def set_motions() -> None:
            vel = st["vel"]
            v = np.array([vel.get("X", 0.0), vel.get("Y", 0.0), vel.get("Z", 0.0)]) + st["a"]
            w = np.array([0.0, 0.0, vel.get("R", 0.0)])
            centre = origin + moved
            scene.motions.clear()
            scene.motions[H] = GroupMotion(v, w, centre)
            if gripping:
                r = q0["R"] + turned["R"]
                xh = np.array([math.cos(r), math.sin(r), 0.0]) * vel.get("G", 0.0) / 2.0
                scene.motions[F1] = GroupMotion(v, w, centre, -xh)
                scene.motions[F2] = GroupMotion(v, w, centre, xh)
            if turning or jawing:
                wv = yv * vel.get("VRY", 0.0)
                if jawing:
                    slide = yv * vel.get("VG", 0.0) / 2.0
                    scene.motions[J1] = GroupMotion(np.zeros(3), wv, centre_v, -slide)
                    scene.motions[J2] = GroupMotion(np.zeros(3), wv, centre_v, slide)
                else:
                    scene.motions[V] = GroupMotion(np.zeros(3), wv, centre_v)

        pushed: dict[str, int] = {}
        engaged: dict[int, bool] = {}
        stalled: set[str] = set()
        forces = base
        termination = Termination.POSITION
        elapsed = 0.0
        events = 0
        contacts: list[Contact] = []
        reach_h = self._reach_radius(items, H)
        reach_v = self._reach_radius(items, V) if turning else 0.0
        while True:
            moving = [a for a in rem if rem[a] != 0.0 and a not in stalled]
            if not moving:
                break
            T = min(abs(rem[a]) / speed[a] for a in moving)
            vel = {a: math.copysign(speed[a] * T, rem[a]) for a in moving}
            arriving = [a for a in moving if abs(rem[a]) / speed[a] <= T * (1.0 + ROUNDING_FRACTION)]
            st["vel"], st["a"] = vel, np.zeros(3)
            set_motions()
            u = np.array([vel.get("X", 0.0), vel.get("Y", 0.0), vel.get("Z", 0.0)])
            travel = float(np.linalg.norm(u))
            scale = max(travel, abs(vel.get("G", 0.0)), abs(vel.get("VG", 0.0)), abs(vel.get("R", 0.0)) * reach_h,
                        abs(vel.get("VRY", 0.0)) * reach_v, MOTION_SCALE_FLOOR)
            segment = 1.0
            if pressing and travel > 0:
                segment = max(PRESS_SEGMENT_RESOLUTIONS * self._manipulator.resolution / travel, PRESS_SEGMENT_FLOOR)
            s = 0.0
            blocked = False
            while s < 1.0 - ROUNDING_FRACTION:
                chunk = min(segment, 1.0 - s)
                if pressing:  # each pressing axis seeks at its speed over the segment to come
                    for c, f in pressing.items():
                        step, touching = self._seek(scene, origin + moved, c, f, self._press_speed(f) * chunk * T)
                        moved[c] += step
                        engaged[c] = touching
                    set_motions()
                hit, _pairs = first_contact(scene, chunk)
                step = min(hit, chunk)
                limited_step = self._limit_compliance(step, st["a"], compliant, q0, moved)
                limited = limited_step < step
                step = limited_step
                scene.advance(step)
                moved += (u + st["a"]) * step
                for a in turned:
                    turned[a] += vel.get(a, 0.0) * step
                s += step
                set_motions()  # rotation centres and slides follow
                if self._sampling is not None:
                    self._keyframe(elapsed + s * T, {**q0, **{a: q0[a] + float(moved[i]) for i, a in enumerate("XYZ")},
                                                     **{a: q0[a] + d for a, d in turned.items()}},
                                   self._pushed_poses(pushed, items))
                if s >= 1.0 - ROUNDING_FRACTION:
                    break
                if hit > chunk and not limited:
                    continue  # a pressing segment ended; seek again
                contacts = scene.contacts(scene.pairs(0.0))
                closing = [c for c in contacts if scene.approach(c) > SLOPE_EPS * scale]
                events += 1
                if events > MAX_EVENTS:
                    blocked = True
                    break
                if not closing and not limited:
                    continue
                if closing and pushers and self._push(scene, closing, pushed, groups, pushers, slips):
                    continue
                if compliant and not vel.get("R"):
                    new = self._comply(scene, contacts, u, compliant, q0, moved, press_axes)
                    if new is not None:
                        st["a"] = new
                        set_motions()
                        continue
                blocked = True
                break
            elapsed += s * T
            for a in moving:
                rem[a] = 0.0 if (a in arriving and not blocked) else rem[a] - vel[a] * s
            if not blocked:
                continue
            # --- a block: the force rises until a test ends the motion, or the servos stall
            contacts = scene.contacts(scene.pairs(0.0))
            now = base
            for c, f in pressing.items():
                if engaged.get(c):
                    now = replace(now, **{"xyz"[c]: f})
            for c, f in yielded.items():
                now = replace(now, **{"xyz"[c]: f})
            squeezing = gripping and rem.get("G", 0.0) < 0 and bool(self._squeezed(scene, pushed, contacts))
            free = [c for c in compliant if c not in press_axes and not self._limit_walls({c: 0.0}, q0, moved)]
            coeffs = self._coefficients(scene, contacts, vel, origin + moved, squeezing, free)
            lam, forces = stop_force(now, coeffs, guard, {self._field(k): p for k, p in pushes.items()}, *bounds)
            passed = self._passed_limit(limit_axes, yielded, now, coeffs, lam)
            if passed is not None:  # a force limit yields before anything trips: it complies from here on
                c, bound = passed
                yielded[c] = bound
                compliant[c] = 0.0
                continue
            if lam is not None:
                termination = Termination.FORCE
                break
            termination = Termination.TIME
            base = forces  # the stalled axes hold at their servo's limit
            held = {a for a in moving if abs(coeffs.get(self._field(a), 0.0)) > JAM_RESIDUAL}
            stalled |= held or set(moving)
        contacts = scene.contacts(scene.pairs(0.0))
        if termination is Termination.POSITION:
            forces = base
            for c, f in pressing.items():
                if engaged.get(c):
                    forces = replace(forces, **{"xyz"[c]: f})
            for c, f in yielded.items():  # a yielded limit carries its bound while it is pushed
                if any(abs(self._hand_normal(k)[c]) > NORMAL_SNAP for k in contacts if self._hand_normal(k) is not None):
                    forces = replace(forces, **{"xyz"[c]: f})
        # --- the new state ------------------------------------------------------------------
        q = self._q
        for i, axis in enumerate("XYZ"):
            q[axis] = q0[axis] + float(moved[i])
        for axis, d in turned.items():
            q[axis] = q0[axis] + float(d)
        hand_delta = (Frame.translation_only(origin + moved) @ Frame(rot_z(turned["R"]), None, check=False)
                      @ Frame.translation_only(-origin))
        for name in self.held():
            world = world.moved(name, hand_delta @ world.parts[name].pose)
        if turning:
            err = self._vise_error
            delta = err @ self._vise_pose() @ old_vise.inverse() @ err.inverse()
            for name, p in world.parts.items():
                if p.holder == "VISE":
                    world = world.moved(name, delta @ p.pose)
        self._world = world
        for name, pose in self._pushed_poses(pushed, items).items():
            world = world.moved(name, pose)
        if gripping and targets["G"] < 0 and rem.get("G", 0.0) != 0.0:
            squeezed = self._squeezed(scene, pushed, contacts)
            for name in squeezed:
                if world.parts[name].holder is None:
                    world = world.attach(name, "HAND")
            if squeezed:
                self._squeeze = forces.g
        if jawing and targets["VG"] < 0 and rem.get("VG", 0.0) != 0.0:
            clamped = self._clamped(scene, pushed, contacts)
            for name in clamped:
                if world.parts[name].holder == "HAND":  # the hand holds it still: fixed to both
                    self._clamped_held.add(name)
                else:
                    world = world.attach(name, "VISE")
            if clamped:
                self._vise_squeeze = forces.vg
        self._world = self._with_vise(world) if world.vise is not None and "VISE" in world.fixtures else world
        self._forces = forces
        displacements = {a: float(q[a] - q0[a]) for a in self._axes if a in q and q[a] != q0[a]}
        duration = elapsed + (self._options.stall_time if termination is Termination.TIME else 0.0)
        moving_names = ({"HAND"} if any(a in rem for a in _HAND_AXES) or comply else set()) | (
            {"VISE"} if turning or jawing else set())
        names = tuple(sorted({c.other.owner for c in contacts} - moving_names))
        return MotionResult(termination, displacements, forces, duration, names)

    @staticmethod
    def _hand_normal(c: Contact) -> np.ndarray | None:
        """A contact's normal toward the hand's side, or None when it is not the hand's."""
        hand_mover = c.mover.group in _HAND_GROUPS
        if hand_mover == (c.other.group in _HAND_GROUPS):
            return None
        return c.normal if hand_mover else -c.normal

    def _passed_limit(self, limit_axes, yielded, now: Forces, coeffs, lam,
                      field=("x", "y", "z")) -> tuple[int, float] | None:
        """The force-limited axis whose reading first passes its range as the force of
        a block rises, before the force ``lam`` at which the motion ends (None: it
        stalls at MAX_FORCE), and the bound it passes; None if none does."""
        best = None
        end = MAX_FORCE if lam is None else lam
        for c, (lo, hi) in limit_axes.items():
            if c in yielded:
                continue
            k = field[c]
            rate = coeffs.get(k, 0.0)
            if rate == 0.0:
                continue
            bound = hi if rate > 0 else lo
            at = (bound - getattr(now, k)) / rate
            if 0.0 <= at <= end and (best is None or at < best[0]):
                best = (at, c, bound)
        return None if best is None else (best[1], best[2])

    def _comply(self, scene: Scene, contacts, u, compliant, q0, moved, one_way=None) -> np.ndarray | None:
        """The least velocity of the complying axes that keeps every touching contact
        of the hand from closing (the contacts' walls, moving ones with their own
        velocity; a complying axis at its limit a wall; one that presses within a
        range, ``one_way``, never yields back), or None."""
        walls, floors = [], []
        for c, f in (one_way or {}).items():
            n = np.zeros(3)
            n[c] = 1.0 if f > 0 else -1.0
            walls.append(n)
            floors.append(0.0)
        for c in contacts:
            hand_mover = c.mover.group in _HAND_GROUPS
            if hand_mover == (c.other.group in _HAND_GROUPS):
                continue
            hand, other = (c.mover, c.other) if hand_mover else (c.other, c.mover)
            n = c.normal if hand_mover else -c.normal
            own = scene.motion(hand.group).point_velocity(c.point) - scene.motion(H).point_velocity(c.point)
            walls.append(n)
            floors.append(float(n @ (scene.motion(other.group).point_velocity(c.point) - own)))
        for n in self._limit_walls(compliant, q0, moved):
            walls.append(n)
            floors.append(0.0)
        return compliant_velocity(u, list(compliant), walls, floors)

    def _coefficients(self, scene: Scene, contacts, vel, origin, squeezing: bool, comply) -> dict[str, float]:
        """How each reading grows per unit of the rising force at a block: the grip's
        squeeze on what its fingers meet, the vise's on what its jaws meet, the
        hand's jam (:func:`~lama.sim.kinematic.compliance.jam_wrench`: the force on
        the driven axes, the complying ones, ``comply``, at their commanded force)."""
        blocking = [c for c in contacts if scene.approach(c) > 0.0] or list(contacts)
        coeffs: dict[str, float] = {}
        v = np.array([vel.get("X", 0.0), vel.get("Y", 0.0), vel.get("Z", 0.0)])
        w = np.array([0.0, 0.0, vel.get("R", 0.0)])
        hand_moves = bool(v.any() or w.any())
        on_fingers = any(is_finger(c.mover) or is_finger(c.other) for c in blocking)
        on_vise = any(c.mover.group in _VISE_GROUPS or c.other.group in _VISE_GROUPS for c in blocking)
        if "G" in vel and (squeezing or on_fingers or not hand_moves):
            coeffs["g"] = 1.0 if vel["G"] < 0 else -1.0
        for axis, fieldname in (("VG", "vg"), ("VRY", "vry")):
            if axis in vel and (on_vise or not hand_moves):
                coeffs[fieldname] = (1.0 if vel[axis] < 0 else -1.0) if axis == "VG" else (1.0 if vel[axis] > 0 else -1.0)
        if not hand_moves:
            return coeffs
        rows = []
        for c in contacts:
            hand_mover = c.mover.group in _HAND_GROUPS
            if hand_mover == (c.other.group in _HAND_GROUPS):
                continue
            n = c.normal if hand_mover else -c.normal
            rows.append(-np.concatenate([n, np.cross(c.point - origin, n)]))
        hand_blocked = any((c.mover.group in _HAND_GROUPS) != (c.other.group in _HAND_GROUPS) for c in blocking)
        if coeffs and not hand_blocked:  # the grip's or the vise's block alone: the hand carries none of it
            return coeffs
        drive = np.array([v[0], v[1], v[2], 0.0, 0.0, w[2]])
        jam = jam_wrench(rows, drive, sorted(comply))
        if jam is not None:
            for k, val in zip(("x", "y", "z", "rx", "ry", "rz"), jam):
                if abs(val) > JAM_RESIDUAL:
                    coeffs[k] = coeffs.get(k, 0.0) + float(val)
            return coeffs
        # No contact forces hold it so (the event bound, not a contact, stopped it):
        # the force along the driven axes.
        for k, val in zip(("x", "y", "z"), v):
            if val:
                coeffs[k] = coeffs.get(k, 0.0) + (1.0 if val > 0 else -1.0)
        if w[2]:
            coeffs["rz"] = coeffs.get("rz", 0.0) + (1.0 if w[2] > 0 else -1.0)
        return coeffs

    def _held_fast(self, targets, pushes, guard, bounds, base) -> MotionResult:
        """A hand motion while the vise clamps a part the hand holds: the part, fixed
        to the vise, is a rigid stop from the start; the force rises on the driven
        axes (the grip opening first lets go of it)."""
        coeffs = {self._field(a): (1.0 if d > 0 else -1.0) for a, d in targets.items() if a in ("X", "Y", "Z", "R") and d}
        lam, forces = stop_force(base, coeffs, guard, {self._field(k): p for k, p in pushes.items()}, *bounds)
        termination = Termination.FORCE if lam is not None else Termination.TIME
        self._forces = forces
        duration = self._options.stall_time if termination is Termination.TIME else 0.0
        names = tuple(sorted(self._clamped_held)) + ("VISE",)
        return MotionResult(termination, {}, forces, duration, names)

    @staticmethod
    def _reach_radius(items: list[Item], group: int) -> float:
        pts = [i.verts for i in items if i.group == group]
        return float(np.max(np.linalg.norm(np.vstack(pts)[:, :2] - np.vstack(pts)[:, :2].mean(axis=0), axis=1))) if pts else 0.0

    def _between(self, scene: Scene, pushed: Mapping[str, int], contacts: list[Contact], owner: str,
                 labels: tuple[str, str], holders: tuple) -> list[str]:
        """The parts (held by one of ``holders``) touching both of ``owner``'s pieces
        ``labels`` now."""
        sides = [[i for i in scene.items if i.owner == owner and i.label == label] for label in labels]
        candidates = set(pushed) | {c.other.owner for c in contacts} | {c.mover.owner for c in contacts}
        out = []
        for name in sorted(candidates):
            placed = self._world.parts.get(name)
            if placed is None or placed.holder not in holders:
                continue
            pieces = [i for i in scene.items if i.owner == name]
            if scene.touching(pieces, sides[0]) and scene.touching(pieces, sides[1]):
                out.append(name)
        return out

    def _squeezed(self, scene: Scene, pushed: Mapping[str, int], contacts: list[Contact]) -> list[str]:
        """The free (or held) parts touching both fingers now."""
        return self._between(scene, pushed, contacts, "HAND", ("FINGER-1", "FINGER-2"), (None, "HAND"))

    def _clamped(self, scene: Scene, pushed: Mapping[str, int], contacts: list[Contact]) -> list[str]:
        """The free, held or already clamped parts touching both jaws now (a
        tightening re-clamps what the vise holds, with the new squeeze)."""
        return self._between(scene, pushed, contacts, "VISE", ("FIXED-JAW", "MOVING-JAW"), (None, "HAND", "VISE"))

    def _pushed_poses(self, pushed: Mapping[str, int], items: list[Item]) -> dict[str, Frame]:
        """Where each pushed part ended: its first piece's displacement (a turn and a
        shift) is the part's."""
        out = {}
        for name in pushed:
            placed = self._world.parts[name]
            first = self._solid(name, placed).pieces[0]
            now = next(i for i in items if i.owner == name)
            R0 = np.array(first.transform.getRotation(), dtype=float)
            t0 = np.array(first.transform.getTranslation(), dtype=float)
            Rd = now.R @ R0.T
            out[name] = Frame(Rd, now.t - Rd @ t0, check=False) @ placed.pose
        return out

    def _push(self, scene: Scene, closing: list[Contact], pushed: dict, groups: dict, pushers: tuple[int, ...],
              slips: bool = False) -> bool:
        """A finger (or jaw) closing on a free part pushes it: the part (and what it
        carries) joins the pusher's group.  With ``slips`` (the hand standing still
        while the jaws close), a jaw pushes a part the hand holds too, which slips
        along the fingers' pads.  False when any closing contact blocks instead: a
        fixture, a held part, or a part already pushed by the other side."""
        joins: dict[str, int] = {}
        for c in closing:
            pairs = ((c.mover, c.other), (c.other, c.mover))
            found = None
            for pusher, part in pairs:
                if pusher.group not in pushers or part.owner not in self._world.parts:
                    continue
                holder = self._world.parts[part.owner].holder
                if part.group == FIXED and holder is None:
                    found = (pusher.group, part.owner)
                elif slips and pusher.group in (J1, J2) and part.group == H and holder == "HAND":
                    found = (pusher.group, part.owner)
            if found is None:
                return False
            group, name = found
            if name in pushed or joins.get(name, group) != group:
                return False
            joins[name] = group
        for name, group in joins.items():
            pushed[name] = group
            for n in (name,) + self._world.carried_by(name):
                groups[n] = group
                for item in scene.items:
                    if item.owner == n:
                        item.group = group
        return bool(joins)

    @staticmethod
    def _press_speed(f: float) -> float:
        """How fast an axis pressing with ``f`` newtons seeks what it presses on: the
        physical backend's admittance on nothing to press, ADMITTANCE_TRANSLATION
        times ``|f|`` less its COMPLY_DEADBAND, at most COMPLY_MAX_SPEED (metres a
        second)."""
        return min(COMPLY_MAX_SPEED, ADMITTANCE_TRANSLATION * max(abs(f) - COMPLY_DEADBAND, 0.0))

    @staticmethod
    def _press_rate(t: float) -> float:
        """How fast R pressing with ``t`` N m turns toward what it presses on: the
        physical backend's rotational admittance on nothing to press, less its
        COMPLY_DEADBAND_TORQUE, at most COMPLY_MAX_SPEED over ROTATION_RADIUS
        (radians a second)."""
        return min(COMPLY_MAX_SPEED / ROTATION_RADIUS, ADMITTANCE_ROTATION * max(abs(t) - COMPLY_DEADBAND_TORQUE, 0.0))

    def _seek(self, scene: Scene, origin: np.ndarray, c: int, f: float, most: float = math.inf) -> tuple[float, bool]:
        """Move the hand along axis ``c`` in the direction of ``f`` until it touches,
        at most ``most`` metres and to the limit; (the signed distance moved,
        whether it touches)."""
        axis = "XYZ"[c]
        lo, hi = self._true_limits(axis)
        room = min(most, (hi - origin[c]) if f > 0 else (origin[c] - lo))
        if room <= 0.0:
            return 0.0, False
        saved = dict(scene.motions)
        direction = np.zeros(3)
        direction[c] = room if f > 0 else -room
        scene.motions.clear()  # the hand alone moves: what else moves waits
        for g in _HAND_GROUPS:
            if g in saved:
                scene.motions[g] = GroupMotion(direction.copy(), np.zeros(3), saved[g].c)
        hit, _pairs = first_contact(scene, 1.0)
        step = min(hit, 1.0)
        scene.advance(step)
        scene.motions.clear()
        scene.motions.update(saved)
        return float(direction[c] * step), hit <= 1.0

    def _limit_compliance(self, step: float, a: np.ndarray, compliant: Mapping[int, float], q0, moved) -> float:
        """``step`` shortened so that no complying axis passes its limit."""
        for c in compliant:
            if a[c] == 0.0:
                continue
            axis = "XYZ"[c]
            lo, hi = self._true_limits(axis)
            pos = q0[axis] + moved[c]
            room = (hi - pos) / a[c] if a[c] > 0 else (lo - pos) / a[c]
            step = min(step, max(room, 0.0))
        return step

    def _limit_walls(self, compliant: Mapping[int, float], q0, moved) -> list[np.ndarray]:
        """A complying axis at its limit meets it as a wall (normals toward the hand)."""
        walls = []
        for c in compliant:
            axis = "XYZ"[c]
            lo, hi = self._true_limits(axis)
            pos = q0[axis] + moved[c]
            n = np.zeros(3)
            if pos >= hi - LENGTH_EPS:
                n[c] = -1.0
                walls.append(n)
            elif pos <= lo + LENGTH_EPS:
                n[c] = 1.0
                walls.append(n)
        return walls

    @staticmethod
    def _field(axis: str) -> str:
        return AXIS_FIELD[axis]

    # --- turning while complying (thesis V.1.1: MATE and PUSH-INTO) --------------------------------
    def _turn_complying(self, targets, pushes, guard, bounds, base, comply, guarded, ranges=None) -> MotionResult:
        """A hand motion that turns R while other axes comply, or moves while R
        complies (MATE's ``(CHANGE R BY (RADIAN -0.1) WITH (AND (XFORCE = ...) ...))``,
        PUSH-INTO's ``(CHANGE X BY ... WITH (AND ... (RFORCE = 0)))``, fig. 5.2).

        Quasi-static, in steps that move no point of the hand more than
        :data:`TURN_STEP_RESOLUTIONS` resolutions: each driven axis takes its
        step (its own speed); the complying axes take the least correction (the
        physical backend's admittances as the metric,
        :data:`TURN_ROTATION_RADIUS`) that keeps every contact of the hand, its
        signed distance linearised in X Y Z R, from closing
        (:func:`~lama.sim.kinematic.compliance.least_correction`); the state
        reached is checked on the true distances and corrected again, the step
        halved where that fails.  A pressing axis seeks contact before every
        step, as in translation.  Where no correction lets any of the driven step
        through, the motion is blocked and the force rises as at any jam.

        R presses like a translation (``(RFORCE = t)``, t not 0: it turns toward
        t's sign at the physical admittance's speed while nothing resists, and
        reads t while something does).  A range (docs/semantics.md 3) presses
        with its bound nearest 0 when it excludes 0; one that holds 0 is a force
        limit: the axis holds until a jam's rising reading would pass the range,
        then complies from there on, reading that bound while it is pushed."""
        if any(a in targets for a in ("G", "VG", "VRY")):
            axis = next(a for a in ("G", "VG", "VRY") if a in targets)
            raise MotionRejected("the kinematic backend complies in rotation only while the hand alone moves", axis)
        comply = dict(comply)
        limit_axes: dict[int, tuple[float, float]] = {}
        for a, (lo, hi) in (ranges or {}).items():
            if lo <= 0.0 <= hi:
                limit_axes[("X", "Y", "Z", "R").index(a)] = (lo, hi)
            else:
                comply[a] = lo if lo > 0.0 else hi
        yielded: dict[int, float] = {}
        q0 = dict(self._q)
        world = self._world
        axes = ("X", "Y", "Z", "R")
        rem = {a: d for a, d in targets.items() if d != 0.0}
        speed = {a: self._speed(a, guarded) for a in rem}
        groups = {"HAND:WRIST": H, "HAND:FINGER-1": H, "HAND:FINGER-2": H}
        for name in world.carried_by("HAND"):
            groups[name] = H
        items = self._scene_items(groups)
        scene = Scene(items, {}, self._probe(), False)
        hand = [i for i in items if i.group == H]
        others = [i for i in items if i.group != H and not (i.owner == "HAND")]
        free = [axes.index(a) for a in comply]  # the complying components of (x, y, z, r)
        pressing = {axes.index(a): f for a, f in comply.items() if f != 0.0}
        field = ("x", "y", "z", "rz")
        res = self._manipulator.resolution
        ell = TURN_STEP_RESOLUTIONS * res
        origin = np.array([q0["X"], q0["Y"], q0["Z"]])
        moved = np.zeros(4)  # x, y, z of the origin, and r
        weights = np.array([1.0, 1.0, 1.0, TURN_ROTATION_RADIUS ** 2])
        engaged: dict[int, bool] = {}
        forces = base
        termination = Termination.POSITION
        elapsed = 0.0
        stalled: set[str] = set()

        def reach() -> float:
            o = origin + moved[:3]
            return max(float(np.max(np.linalg.norm((i.verts - o)[:, :2], axis=1))) for i in hand)

        def motion(delta: np.ndarray) -> GroupMotion:
            return GroupMotion(delta[:3].copy(), np.array([0.0, 0.0, delta[3]]), origin + moved[:3])

        def pairs(margin: float) -> list[tuple[Item, Item]]:
            lo = np.min([i.lo for i in hand], axis=0) - margin
            hi = np.max([i.hi for i in hand], axis=0) + margin
            close = [o for o in others if np.all(o.lo <= hi) and np.all(lo <= o.hi)]
            return [(h, o) for h in hand for o in close if near(h, o, margin)]

        def linear(near_pairs, delta: np.ndarray):
            """Each pair's signed distance at ``delta`` and its gradient in (x, y, z, r)."""
            scene.motions[H] = motion(delta)
            o = origin + moved[:3] + delta[:3]
            out = []
            for h, other in near_pairs:
                d, n, p = scene.distance(h, other, 1.0)
                n = snap(n)
                out.append((d, np.array([n[0], n[1], n[2], float(np.cross(p - o, n)[2])]), n, p))
            scene.motions.clear()
            return out

        def correction(lin, step: np.ndarray, trust: float, target: np.ndarray | None = None) -> np.ndarray | None:
            """The complying correction nearest ``target`` (the pressing axes' press,
            default none) with every contact open after ``step``."""
            n = len(free)
            t = np.zeros(4) if target is None else target
            rows, rhs = [], []
            for d, J, _n, _p in lin:  # the correction is t + y: the least y
                rows.append(J[free])
                rhs.append(-d - float(J @ (step + t)))
            for k, c in enumerate(free):  # the trust region, and the complying axes' limits
                unit = np.zeros(n)
                unit[k] = 1.0
                span = trust / (TURN_ROTATION_RADIUS if c == 3 else 1.0)
                lo, hi = -span, span
                if c < 3:
                    tlo, thi = self._true_limits(axes[c])
                    pos = q0[axes[c]] + moved[c] + step[c]
                    lo, hi = max(lo, tlo - pos), min(hi, thi - pos)
                rows += [unit, -unit]
                rhs += [lo - t[c], t[c] - hi]
            y = least_correction(np.array(rows).reshape(len(rows), n), np.array(rhs), weights[free])
            if y is None:
                return None
            out = t.copy()
            out[free] += y
            return out

        def settle(near_pairs, delta: np.ndarray) -> np.ndarray | None:
            """``delta`` corrected until no pair penetrates (or None)."""
            for _ in range(TURN_CORRECTIONS):
                lin = linear(near_pairs, delta)
                if min((d for d, *_ in lin), default=1.0) >= -OVERLAP_EPS:
                    return delta
                fix = correction(lin, np.zeros(4), ell)
                if fix is None:
                    return None
                delta = delta + fix
            lin = linear(near_pairs, delta)
            return delta if min((d for d, *_ in lin), default=1.0) >= -OVERLAP_EPS else None

        def apply(delta: np.ndarray) -> None:
            scene.motions[H] = motion(delta)
            scene.advance(1.0)
            scene.motions.clear()
            moved[:] += delta

        while True:
            moving = [a for a in rem if rem[a] != 0.0 and a not in stalled]
            if not moving:
                break
            T = min(abs(rem[a]) / speed[a] for a in moving)
            vel = np.array([math.copysign(speed[a] * T, rem[a]) if a in moving else 0.0 for a in axes])
            arriving = [a for a in moving if abs(rem[a]) / speed[a] <= T * (1.0 + ROUNDING_FRACTION)]
            # Each pressing axis moves toward what it presses at its admittance speed,
            # as far as the contacts let it (the target of the correction).
            press = np.zeros(4)
            for c, f in pressing.items():
                press[c] = math.copysign((self._press_rate(f) if c == 3 else self._press_speed(f)) * T, f)
            press_size = max(float(np.max(np.abs(press[:3]))), abs(press[3]) * reach()) if pressing else 0.0
            s = 0.0
            blocked = False
            h = 1.0
            while s < 1.0 - ROUNDING_FRACTION:
                size = max(float(np.linalg.norm(vel[:3])), abs(vel[3]) * reach(), press_size, MOTION_SCALE_FLOOR)
                h = min(h * 2.0, ell / size, 1.0 - s)
                near_pairs = pairs(3.0 * ell + CONTACT_GAP)
                lin0 = linear(near_pairs, np.zeros(4))
                while True:
                    step = vel * h
                    fix = correction(lin0, step, 2.0 * ell, press * h)
                    delta = None if fix is None else settle(near_pairs, step + fix)
                    if delta is not None:
                        break
                    h /= 2.0
                    if h * size < TURN_MIN_STEP * res:
                        break
                if delta is None:
                    blocked = True
                    break
                apply(delta)
                s += h
                if self._sampling is not None:
                    self._keyframe(elapsed + s * T, {**q0, **{a: q0[a] + float(moved[k]) for k, a in enumerate(axes)}}, {})
                if pressing:  # a pressing axis presses while a contact resists its press
                    after = linear(pairs(10.0 * CONTACT_GAP), np.zeros(4))
                    for c, f in pressing.items():
                        engaged[c] = any(d <= 10.0 * CONTACT_GAP and J[c] * math.copysign(1.0, f) < -NORMAL_SNAP
                                         for d, J, _n, _p in after)
            elapsed += s * T
            for k, a in enumerate(axes):
                if a in moving:
                    rem[a] = 0.0 if (a in arriving and not blocked) else rem[a] - vel[k] * s
            if not blocked:
                continue
            # --- a jam: the force rises on the driven axes, the complying ones hold theirs
            now = base
            for c, f in pressing.items():
                if engaged.get(c):
                    now = replace(now, **{field[c]: f})
            for c, f in yielded.items():
                now = replace(now, **{field[c]: f})
            o = origin + moved[:3]
            rows = []
            for d, _J, n, p in linear(pairs(CONTACT_GAP * 10.0), np.zeros(4)):
                if d <= CONTACT_GAP * 10.0:
                    rows.append(-np.concatenate([n, np.cross(p - o, n)]))
            drive = np.array([vel[0], vel[1], vel[2], 0.0, 0.0, vel[3]])
            comps = [(0, 1, 2, 5)[c] for c in free if c == 3 or not self._limit_walls({c: 0.0}, q0, moved)]
            jam = jam_wrench(rows, drive, comps)
            if jam is None:
                jam = np.sign(drive)
            coeffs = {k: float(v) for k, v in zip(("x", "y", "z", "rx", "ry", "rz"), jam) if abs(v) > JAM_RESIDUAL}
            lam, forces = stop_force(now, coeffs, guard, {self._field(k): p for k, p in pushes.items()}, *bounds)
            passed = self._passed_limit(limit_axes, yielded, now, coeffs, lam, field)
            if passed is not None:  # a force limit yields before anything trips: it complies from here on
                c, bound = passed
                yielded[c] = bound
                free.append(c)
                continue
            if lam is not None:
                termination = Termination.FORCE
                break
            termination = Termination.TIME
            base = forces
            held = {a for a in moving if abs(coeffs.get(self._field(a), 0.0)) > JAM_RESIDUAL}
            stalled |= held or set(moving)
        if termination is Termination.POSITION:
            forces = base
            for c, f in pressing.items():
                if engaged.get(c):
                    forces = replace(forces, **{field[c]: f})
            if yielded:  # a yielded limit carries its bound while a contact pushes along it
                after = linear(pairs(10.0 * CONTACT_GAP), np.zeros(4))
                for c, f in yielded.items():
                    scale = TURN_ROTATION_RADIUS if c == 3 else 1.0
                    if any(d <= 10.0 * CONTACT_GAP and abs(J[c]) / scale > NORMAL_SNAP for d, J, _n, _p in after):
                        forces = replace(forces, **{field[c]: f})
        # --- the new state ------------------------------------------------------------------
        q = self._q
        for k, a in enumerate(axes):
            q[a] = q0[a] + float(moved[k])
        hand_delta = (Frame.translation_only(origin + moved[:3]) @ Frame(rot_z(moved[3]), None, check=False)
                      @ Frame.translation_only(-origin))
        for name in self.held():
            world = world.moved(name, hand_delta @ world.parts[name].pose)
        self._world = world
        self._forces = forces
        contacts = [(h_, o_) for (h_, o_), (d, *_r) in zip(pairs(CONTACT_GAP * 10.0), linear(pairs(CONTACT_GAP * 10.0), np.zeros(4)))
                    if d <= CONTACT_GAP]
        displacements = {a: float(q[a] - q0[a]) for a in axes if q[a] != q0[a]}
        duration = elapsed + (self._options.stall_time if termination is Termination.TIME else 0.0)
        names = tuple(sorted({o_.owner for _h, o_ in contacts} - {"HAND"}))
        return MotionResult(termination, displacements, forces, duration, names)
