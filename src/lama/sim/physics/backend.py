"""The physical backend: :class:`PhysicsBackend`, its options and what its seed draws.

:class:`PhysicsBackend` is a :class:`lama.sim.protocol.ManipulatorBackend` over
the model of :mod:`lama.sim.mjcf`, run by the controller of
:mod:`lama.sim.physics.controller`, holding parts by the models of
:mod:`lama.sim.physics.holds` and measuring penetration by
:mod:`lama.sim.physics.penetration`.  This module builds it (the sampled
errors, the true start, the model, the start's grasps, the settling) and
gives the protocol's views.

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

The start: the parts held by the HAND are gripped and those held by the VISE
clamped as :mod:`lama.sim.physics.holds` says, and the cell is simulated for
:data:`~lama.sim.physics.constants.SETTLE_TIME` before the first motion.

The final state: :attr:`PhysicsBackend.world` is the cell now (parts at their
simulated poses, what the hand and the vise hold attached), for
:func:`lama.constraints.evaluate.evaluate`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Mapping

import mujoco

from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_y, rot_z
from lama.sim import mjcf
from lama.sim.physics.constants import (
    AXES,
    CLAMP_FORCE,
    CONTROL_PERIOD,
    GRIP_FORCE,
    ROTATION_RADIUS,
    ROTATIONS,
    SETTLE_RAMP,
    SETTLE_TIME,
    SPEED_FREE,
    SPEED_GUARDED,
    STALL_TIME,
    TRANSLATIONS,
)
from lama.sim.physics.controller import Controller, TickSample
from lama.sim.physics.holds import Holds, held_width
from lama.sim.physics.penetration import PenetrationMeter, PenetrationReport
from lama.sim.protocol import (
    SAMPLE_RATE,
    Forces,
    ManipulatorViews,
    MotionCommand,
    MotionRejected,
    MotionResult,
    PoseSample,
    Sampler,
    SampleStream,
    little_robot_axes,
)
from lama.sim.start import StartState
from lama.spatial.world import Placed, World
from lama.tolerances import OVERLAP_EPS


@dataclass(frozen=True)
class PhysicsOptions:
    """Every knob of a physical run (defaults: :mod:`lama.sim.physics.constants`).

    ``grasp`` (the hand): ``"friction"``, ``"weld"`` or ``"rigid"``; ``clamp``
    (the vise): ``"friction"`` or ``"weld"`` (:mod:`lama.sim.physics.holds`).  ``sensor_noise``:
    switch the per-tick sensor noise off (the start's errors, the sensor's bias
    among them, are the :class:`lama.sim.start.StartState`'s: see
    :class:`lama.sim.start.Sampling`).  ``penetration_every``: control ticks between
    penetration measurements (1: every tick; 0: never).  ``record``: keep a
    :class:`TickSample` per control tick of the last motion
    (:attr:`PhysicsBackend.trace`).  ``grip_friction``: a factor on the
    fingers' pads' friction (:data:`lama.sim.mjcf.GRIP_FRICTION`) and on the mu
    of the weld grasp's slip check (:mod:`lama.sim.physics.holds`); 1: as
    modelled; ``lama verify --fault slip`` halves it
    (:func:`lama.sim.start.fault_options`).
    """

    grasp: str = "friction"
    clamp: str = "weld"
    grip_force: float = GRIP_FORCE
    clamp_force: float = CLAMP_FORCE
    sensor_noise: bool = True
    stall_time: float = STALL_TIME
    penetration_every: int = 1
    speed_free: float = SPEED_FREE
    speed_guarded: float = SPEED_GUARDED
    record: bool = False
    grip_friction: float = 1.0

    def __post_init__(self):
        if self.grasp not in ("friction", "weld", "rigid"):
            raise ValueError(f"expected a grasp model of friction, weld or rigid, found {self.grasp}")
        if self.clamp not in ("friction", "weld"):
            raise ValueError(f"expected a clamp model of friction or weld, found {self.clamp}")
        if self.penetration_every < 0:
            raise ValueError("expected penetration_every >= 0")
        if not self.grip_friction > 0.0:
            raise ValueError(f"expected grip_friction above 0, found {self.grip_friction}")


class PhysicsBackend(Controller, Holds, ManipulatorViews):
    """The Little Robot simulated in MuJoCo (see :mod:`lama.sim.physics`).

    ``start`` is the trial's :class:`lama.sim.start.StartState`: the cell as the
    program believes it (``start.nominal``; parts held by the HAND start
    gripped, by the VISE clamped), the cell as it really is (``start.world``),
    the axes commanded and true, the sensor's bias, and the stream of the
    per-tick sensor noise (:meth:`lama.sim.start.StartState.noise_generator`).
    ``options``: :class:`PhysicsOptions` (None: the defaults).  Build it by name
    with :func:`lama.sim.registry.build_backend`.
    """

    def __init__(self, start: StartState, options: PhysicsOptions | None = None):
        options = PhysicsOptions() if options is None else options
        self._start = start
        self._options = options
        self._rng = start.noise_generator()
        self._seed = start.seed
        world = start.nominal
        m = world.manipulator
        self._manipulator = m
        self._axes = little_robot_axes(m)
        self._limits = mjcf.axis_limits(world)
        true_world, true_start = start.world, dict(start.axes)
        self._world0 = true_world
        width = held_width(true_world, true_start, m)
        if width is not None:
            true_start["G"] = width
        xml = mjcf.model_xml(true_world, true_start, grip_friction=options.grip_friction)
        self._xml = xml
        self._model = mujoco.MjModel.from_xml_string(xml)
        self._data = mujoco.MjData(self._model)
        self._nstep = max(1, int(round(CONTROL_PERIOD / self._model.opt.timestep)))
        self._index()
        self._time = 0.0
        self._tick_count = 0
        self._held: set[str] = set()
        self._clamped: set[str] = set()
        self._slipping: set[str] = set()
        self._calm: dict[str, int] = {}
        self._clamp_welded: dict[str, float] = {}  # part -> the opening the jaws clamped it at
        self._trace: list[TickSample] = []
        #: The pose sampler (:meth:`set_sampler`); while a sampled motion runs, the
        #: simulated time it started at (None: no motion is sampled).
        self._samples: SampleStream | None = None
        self._sample_t0: float | None = None
        self._setpoint = {a: true_start[a] for a in AXES}
        self._forces = Forces()
        self._settle_pending = False
        self._peak = dict.fromkeys(Forces.__slots__, 0.0)
        self._settling = True
        self._start_grasps(true_world, true_start)
        self._check_clear()
        self._settle()

    # --- setup ------------------------------------------------------------------------------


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
        self._finger_geoms = {md.geom(n).id for n in mjcf.FINGERS}
        self._jaw_geoms = {md.geom(n).id for n in mjcf.JAWS} if self._has_vise else set()
        self._grasp_eq = {n: md.equality(mjcf.grasp_weld(n)).id for n in self._world0.parts}
        self._clamp_eq = {n: md.equality(mjcf.clamp_weld(n)).id for n in self._world0.parts} if self._has_vise else {}
        self._part_geoms = {n: [i for i in range(md.ngeom) if self._geom_owner[i] == n] for n in self._world0.parts}
        self._part_mass = {n: float(md.body_mass[self._body[n]]) for n in self._world0.parts}
        self._meter = PenetrationMeter(md, self._world0, self._geom_owner)
        self._index_jaws()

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
                raise LamaModelError(f"expected the hand to start clear of the cell, found it {-c.dist:.3g} m into {other} "
                                     f"(seed {self._start.seed})", self._world.manipulator.span)

    def _settle(self) -> None:
        """Simulate the start for SETTLE_TIME, every axis holding and the start's
        squeezes ramping up over SETTLE_RAMP, the start's welds holding (no slip
        check while the squeezes ramp); then the friction grasp lets go of its
        welds and the penetration measured so far is forgotten."""
        first = {a: self._setpoint[a] for a in self._squeeze_goal}
        ramp = max(1, int(round(SETTLE_RAMP / CONTROL_PERIOD)))
        for k in range(max(ramp, int(round(SETTLE_TIME / CONTROL_PERIOD)))):
            u = min(1.0, (k + 1) / ramp)
            for a, goal in self._squeeze_goal.items():
                self._setpoint[a] = first[a] + u * (goal - first[a])
            self._tick()
        self._settling = False
        if self._options.grasp == "friction":
            for name in self._held:
                self._weld(name, False)
        self._forces = self._read()
        self._meter.reset()
        self._peak = dict.fromkeys(Forces.__slots__, 0.0)  # the program's peaks, not the settling's

    # --- pose samples (docs/views.md) ------------------------------------------------------------
    def set_sampler(self, sampler: Sampler | None, period: float = 1.0 / SAMPLE_RATE) -> None:
        """Record a :class:`~lama.sim.protocol.PoseSample` every ``period`` seconds of
        each motion and once at its end (None: none; a motion then pays one test
        a control tick).  The samples are the simulation's state after the
        control tick at (or first past, by less than a tick) each grid time,
        the relaxation at a motion's start (``STOP_SETTLE_TIME``) included as
        the motion's duration includes it; every solid at its simulated pose."""
        self._samples = None if sampler is None else SampleStream(sampler, period)

    def execute(self, command: MotionCommand) -> MotionResult:
        """One motion (:meth:`lama.sim.physics.controller.Controller.execute`),
        sampled when a sampler is set."""
        if self._samples is None:
            return super().execute(command)
        self._plan(command)  # a refusal comes before anything is sampled
        self._samples.begin()
        self._sample_t0 = self._time
        self._sample_tick()
        try:
            result = super().execute(command)
        finally:
            self._sample_t0 = None
        self._samples.end(self._pose_sample(result.duration), self._nstep * self._model.opt.timestep / 2.0)
        return result

    def _sample_tick(self) -> None:
        """After a control tick of a sampled motion: the grid's sample if one is due."""
        t = self._time - self._sample_t0
        stream = self._samples
        if stream.next_time <= t + self._nstep * self._model.opt.timestep / 2.0:
            stream.grid(self._pose_sample(t))

    def _pose_sample(self, t: float) -> PoseSample:
        """Every solid where the simulation has it now, ``t`` seconds into the motion."""
        poses = {"HAND": self.true_hand_pose()}
        for name in self._world0.parts:
            poses[name] = self.part_pose(name)
        vry = self.true_position("VRY")
        if self._has_vise:
            c = self._world0.vise.grip_frame().translation
            poses["VISE"] = self._start.vise_error @ (Frame.translation_only(c) @ Frame(rot_y(vry), None, check=False)
                                                      @ Frame.translation_only(-c))
        return PoseSample(t, poses, self.true_position("G"), self.true_position("VG"), vry)

    # --- the protocol's views ---------------------------------------------------------------------
    @property
    def seed(self) -> int:
        return self._seed

    @property
    def start(self) -> StartState:
        """The start this run was built from (its drawn errors among it)."""
        return self._start

    @property
    def peak_forces(self) -> Forces:
        """The largest magnitude of every reading the controller saw since the
        start (every control tick; the settling before the first motion excluded)."""
        return Forces(**self._peak)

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
        return res / ROTATION_RADIUS if axis in ROTATIONS else res

    def _offset(self, axis: str) -> float:
        return self._start.hand_error[TRANSLATIONS.index(axis)] if axis in TRANSLATIONS else 0.0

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
        """The deepest geometric penetration of each pair since the start."""
        return self._meter.report()

    @property
    def trace(self) -> tuple[TickSample, ...]:
        """The last motion tick by tick (empty unless :attr:`PhysicsOptions.record`)."""
        return tuple(self._trace)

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
            fixtures["VISE"] = Placed(vise.part(), self._start.vise_error @ turn)
        return replace(w, vise=vise, fixtures=fixtures, parts=parts)
