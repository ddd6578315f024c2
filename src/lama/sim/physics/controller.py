"""The physical backend's controller: the control tick, drives, speeds, compliance,
stall detection and the readings (thesis V.3.2, appendix 1).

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
  axis then holds where it is.  The emergency stop bounds the wrist's forces
  and those of the axes the motion moves (a grip's steady squeeze does not stop
  a hand motion, nor the grip or the vise opening from it), and the wrist's torques (and VRY's, when it moves) by the
  command's own torque bound (:attr:`lama.sim.protocol.MotionCommand.torque_bound`).
- *The reading after a motion* is the one it ended with (GETHF reads what the
  trace records, docs/semantics.md 7).  The contact a stop (FORCE, TIME) left
  relaxes at the start of the next motion (or of a :meth:`Controller.wait`):
  every axis holds for :data:`STOP_SETTLE_TIME`, counted in that motion's
  duration, so that its tests start from the reading at rest.
- *Reach* (docs/semantics.md 8): a guarded, pushing or force-driven axis
  motion (:attr:`lama.sim.protocol.AxisMotion.distance_is_maximum`) whose
  target lies past the axis's limit goes to the limit and ends there by
  POSITION if nothing stops it first; a plain one is refused; G and VG are
  clamped to their range.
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
  deadband of :data:`COMPLY_DEADBAND` (:data:`COMPLY_DEADBAND_TORQUE`).  An
  axis told to stay within a range of forces (``comply_range``: WITH (YFORCE
  < f), (YFORCE > f)) moves the same way by its force's excess over the range,
  and holds still inside it.  X, Y, Z and R may comply, with hand motions and
  with vise motions alike.
- *SIMULT*: the axes move together, each at its own speed (the Little Robot's
  axes are servoed independently, thesis V.1.3); the motion ends when every axis
  has reached its target (POSITION) or on the first test that ends it.
- *TIME*: a motion during which no driven or complying axis has moved more than
  :data:`STALL_DISTANCE` (a rotation: :data:`STALL_ANGLE`) in the last
  :data:`STALL_TIME` seconds has stalled (a jam: the servos saturate against it
  and no test trips) and is aborted (thesis V.3.2).  The clock runs while no
  driven servo can push harder (each has arrived at its target or is
  saturated): a grip's squeeze on what it already holds rises at its stiffness
  times its speed (the grip 100 N/s, the vise 200 N/s at the guarded speed),
  slower than STALL_TIME takes, and a tightening stalls at the servo's limit,
  as docs/semantics.md 10 says, not part way.  :data:`MAX_MOTION_TIME`
  bounds any motion.

Readings (the protocol's conventions: the force the manipulator exerts, table
axes, torques about the hand's origin between the fingertips):

- the wrist sensor's force and torque (the force the arm exerts on the hand
  body, so the hand's contacts and what it holds, its inertia included) less
  the weight of the hand and of what it holds (a tared, payload-compensated
  sensor: see "What the reading subtracts" below), plus a bias
  drawn with the start (:mod:`lama.sim.start`) uniformly within :data:`~lama.sim.start.SENSOR_BIAS_FORCE` /
  :data:`~lama.sim.start.SENSOR_BIAS_TORQUE` and Gaussian noise of :data:`SENSOR_NOISE_FORCE` /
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

:class:`Controller` is the part of :class:`lama.sim.physics.PhysicsBackend`
that runs a motion on its MuJoCo state.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping

import mujoco
import numpy as np

from lama.sim import mjcf
from lama.sim.physics.constants import (
    ACCELERATION,
    ADMITTANCE_ROTATION,
    ADMITTANCE_TRANSLATION,
    AXES,
    COMPLY_DEADBAND,
    COMPLY_DEADBAND_TORQUE,
    COMPLY_MAX_SPEED,
    CONTROL_PERIOD,
    GRIP_SPEED_FREE,
    GRIP_SPEED_GUARDED,
    GRIPS,
    MAX_MOTION_TIME,
    POSITION_FRACTION,
    ROTATION_RADIUS,
    ROTATION_SPEED_FREE,
    ROTATION_SPEED_GUARDED,
    ROTATIONS,
    SENSOR_NOISE_FORCE,
    SENSOR_NOISE_GRIP,
    SENSOR_NOISE_TORQUE,
    STALL_ANGLE,
    STALL_DISTANCE,
    STOP_SETTLE_TIME,
    TRANSLATIONS,
)
from lama.sim.physics.penetration import PenetrationMeter
from lama.sim.protocol import AXIS_FIELD, AllOf, Forces, MotionCommand, MotionRejected, MotionResult, Termination
from lama.tolerances import LENGTH_EPS

if TYPE_CHECKING:  # the backend's options and its start, for the annotations
    from lama.sim.physics.backend import PhysicsOptions
    from lama.sim.start import StartState


@dataclass(frozen=True)
class TickSample:
    """One control tick of a motion: the simulated time, every axis's true
    position, the reading the controller saw, and what the hand (and what it
    holds) touched."""

    time: float
    positions: Mapping[str, float]
    forces: Forces
    touching: tuple[str, ...]


def _over(forces: Forces, fields: tuple[str, ...], limit: float) -> bool:
    return any(abs(getattr(forces, k)) >= limit for k in fields)


@dataclass
class _Drive:
    """A driven axis during a motion: its true target, its speed, the force it
    pushes to (None: a plain motion), and its set point's profile (velocity,
    whether it has arrived, whether its servo is saturated: the set point held
    at :meth:`Controller._follow_limit` from the axis)."""

    axis: str
    target: float  # the true set point to reach
    speed: float
    push: float | None
    v: float = 0.0
    arrived: bool = False
    saturated: bool = False

    @property
    def building(self) -> bool:
        """Whether its servo's force may still rise: the set point still travels
        and is not held at the servo's saturation."""
        return not self.arrived and not self.saturated


class Controller:
    """The 1 kHz controller over the backend's MuJoCo state: a part of
    :class:`lama.sim.physics.PhysicsBackend`, which sets the attributes below;
    these methods also use its grip and clamp models
    (:class:`lama.sim.physics.holds.Holds`) and its views (``position``,
    ``true_position``, ``_resolution``, ``_offset``, ``name``)."""

    _model: mujoco.MjModel
    _data: mujoco.MjData
    _options: PhysicsOptions
    _start: StartState
    _rng: np.random.Generator
    _peak: dict[str, float]
    _axes: tuple[str, ...]
    _limits: dict[str, tuple[float, float]]
    _has_vise: bool
    _nstep: int
    _act: dict[str, int]
    _body: dict[str, int]
    _hand_body: int
    _site: int
    _sensor_f: int
    _sensor_t: int
    _geom_owner: list[str]
    _part_mass: dict[str, float]
    _meter: PenetrationMeter
    #: Simulated seconds, control ticks since the start; each axis's set point
    #: (true, with the hand's offset); the reading after the last motion; the
    #: last motion tick by tick (PhysicsOptions.record).
    _time: float
    _tick_count: int
    _setpoint: dict[str, float]
    _forces: Forces
    _trace: list[TickSample]
    #: Whether the last motion stopped on a contact that relaxes at the next
    #: motion's start (:meth:`_relax`); whether the start is settling (its
    #: welds hold without slip checks).
    _settle_pending: bool
    _settling: bool
    #: The simulated time a sampled motion started at (None: none is sampled);
    #: :meth:`lama.sim.physics.PhysicsBackend._sample_tick` takes its samples.
    _sample_t0: float | None

    # --- a motion -------------------------------------------------------------------------------------
    def execute(self, command: MotionCommand) -> MotionResult:
        self._plan(command)  # a refusal comes before anything happens
        for axis in command.complying:
            if axis not in ("X", "Y", "Z", "R") or axis not in self._axes:
                raise MotionRejected(f"the physical backend complies along X, Y, Z and R, found {axis}", axis)
        t0 = self._time
        self._relax()
        drives, guard = self._plan(command)
        # Each complying axis's range of signed forces: (f, f) to hold f.
        comply = {a: (f, f) for a, f in command.comply.items()}
        comply.update(command.comply_range)
        # The emergency stop bounds the wrist's forces and torques and the moving
        # axes' own readings (a grip's steady squeeze does not stop a hand motion);
        # the torques (and the vise's VRY) by the command's torque bound.
        # A grip that opens lets go of what it squeezes: its squeeze does not stop it.
        forces_watched = ("x", "y", "z") + tuple(
            AXIS_FIELD[a] for a, dv in drives.items() if a in GRIPS and not dv.target > self.true_position(a))
        torques_watched = ("rx", "ry", "rz") + (("vry",) if "VRY" in drives else ())
        emergency, torque_bound = command.emergency_stop, command.torque_bound

        def over(reading: Forces) -> bool:
            return _over(reading, forces_watched, emergency) or _over(reading, torques_watched, torque_bound)

        now = self._read()
        if over(now) or (guard is not None and not guard.holds(now)):
            self._forces = now
            return MotionResult(Termination.FORCE, {}, now, self._time - t0, self._contact_names())
        if "G" in drives and drives["G"].target > self.true_position("G"):
            self._release()
        if "VG" in drives and drives["VG"].target > self.true_position("VG"):
            for name in list(self._clamp_welded):
                self._clamp(name, False)
            self._clamped = set()
        before = {a: self.position(a) for a in self._axes if a in self._limits}
        guarded = guard is not None or bool(comply) or any(dv.push is not None for dv in drives.values())
        for dv in drives.values():
            dv.speed = self._speed(dv.axis, guarded)
            if dv.axis in GRIPS:
                # An opening grip's set point starts from where the fingers are
                # (not from a squeezing set point inside the part: it lets go); a
                # closing one from where its servo already presses, so that the
                # squeeze on what it holds rises from the squeeze it had (a
                # tightening), not from nothing.
                q = self.true_position(dv.axis)
                self._setpoint[dv.axis] = min(self._setpoint[dv.axis], q) if dv.target < q else q
        moving = list(drives) + list(comply)
        stall_ticks = max(1, int(round(self._options.stall_time / CONTROL_PERIOD)))
        history: deque = deque(maxlen=stall_ticks + 1)
        history.append(np.array([self.true_position(a) for a in moving]))
        scale = np.array([STALL_ANGLE if a in ROTATIONS else STALL_DISTANCE for a in moving])
        termination = Termination.POSITION
        pushed = False
        reading = now
        max_ticks = int(round(MAX_MOTION_TIME / CONTROL_PERIOD))
        record = self._options.record
        self._trace = []
        for _tick in range(max_ticks):
            for dv in drives.values():
                self._advance(dv)
            for axis, band in comply.items():
                self._comply(axis, band, reading)
            self._tick()
            reading = self._read()
            if record:
                self._trace.append(TickSample(self._time, {a: self.true_position(a) for a in AXES}, reading,
                                              self._contact_names()))
            if over(reading):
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
            if any(dv.building for dv in drives.values()):
                # A servo still pushing harder is not stalled, however still its
                # axis stands (a grip tightening on what it holds): the stall's
                # clock runs from its saturation (docs/semantics.md 7, 10).
                history.clear()
            history.append(np.array([self.true_position(a) for a in moving]))
            if len(history) > stall_ticks:
                span = np.max(np.abs(history[-1] - history[0]) / scale)
                if span < 1.0:
                    termination = Termination.TIME
                    break
        else:
            termination = Termination.TIME
        self._finish(drives, comply, termination, pushed)
        self._update_holds()
        # The reading the motion ended with is the reading after it (the
        # protocol's convention): the contact relaxes at the next motion's start.
        self._forces = reading
        self._settle_pending = termination is not Termination.POSITION
        after = {a: self.position(a) for a in self._axes if a in self._limits}
        displacements = {a: after[a] - before[a] for a in after if (a in drives or a in comply) and after[a] != before[a]}
        return MotionResult(termination, displacements, reading, self._time - t0, self._contact_names())

    def _relax(self) -> None:
        """After a motion that stopped on a contact (FORCE, TIME), hold every axis
        for :data:`STOP_SETTLE_TIME` while the contact relaxes, so that the next
        motion's tests start from the reading at rest, not from the one that
        stopped the last (a push that reached its force goes on pushing
        meanwhile): done at the next motion's start (or a wait), so that the
        reading after a motion is the one it ended with."""
        if not self._settle_pending:
            return
        self._settle_pending = False
        for _ in range(int(round(STOP_SETTLE_TIME / CONTROL_PERIOD))):
            self._tick()
        self._update_holds()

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
                    if axis in GRIPS or mo.distance_is_maximum:
                        # A grip closes (opens) fully; a guarded or force-driven
                        # motion's distance is a maximum: it stops at the limit.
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
        if axis in ROTATIONS:
            return ROTATION_SPEED_GUARDED if guarded else ROTATION_SPEED_FREE
        if axis in GRIPS:
            return GRIP_SPEED_GUARDED if guarded else GRIP_SPEED_FREE
        return o.speed_guarded if guarded else o.speed_free

    def _follow_limit(self, axis: str) -> float:
        """How far a set point may run ahead of its axis: the servo's saturation."""
        if axis in TRANSLATIONS:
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
        accel = ACCELERATION / ROTATION_RADIUS if dv.axis in ROTATIONS else ACCELERATION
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
        held = min(max(s, actual - lim), actual + lim)
        dv.saturated = held != s
        self._setpoint[dv.axis] = held

    def _comply(self, axis: str, band: tuple[float, float], reading: Forces) -> None:
        """One tick of admittance: move the set point to bring the axis's signed
        force into ``band`` (low, high): to f for (f, f); a force inside the band
        does not move the axis, one outside it moves it by its excess."""
        lo, hi = band
        if axis == "R":
            e = reading.rz - min(max(reading.rz, lo), hi)
            e = math.copysign(max(abs(e) - COMPLY_DEADBAND_TORQUE, 0.0), e)
            v = -ADMITTANCE_ROTATION * e
            vmax = COMPLY_MAX_SPEED / ROTATION_RADIUS
        else:
            f = reading.of_axis(axis)
            e = f - min(max(f, lo), hi)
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

    def _finish(self, drives: Mapping[str, _Drive], comply: Mapping[str, tuple[float, float]], termination: Termination,
                pushed: bool = False) -> None:
        """After a motion every hand axis holds where it is; a grip (or the vise's
        jaws) stopped on something keeps squeezing; when a push ended the motion
        by reaching its force (``pushed``), each pushing axis holds its set point
        and goes on pushing (the protocol's convention)."""
        for axis in list(drives) + list(comply):
            if axis in GRIPS and termination is not Termination.POSITION:
                continue
            if axis in GRIPS:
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
        self._relax()
        for _ in range(max(0, int(round(seconds / CONTROL_PERIOD)))):
            self._tick()
        self._update_holds()
        self._forces = self._read()
        return self._forces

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
        if not self._settling:  # the start's welds hold while its squeezes ramp up
            if self._options.grasp == "weld" and self._held:
                self._slip_check()
            if self._clamp_welded:
                self._clamp_slip_check()
        every = self._options.penetration_every
        if every and self._tick_count % every == 0:
            self._meter.measure(self._data)
        if self._sample_t0 is not None:  # a sampled motion (PhysicsBackend.set_sampler)
            self._sample_tick()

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
        vry = float(self._data.actuator_force[self._act["VRY"]]) if self._has_vise else 0.0
        w = w + np.array(self._start.sensor_bias)
        if self._options.sensor_noise:
            rng = self._rng
            w = w + np.concatenate([rng.normal(0.0, SENSOR_NOISE_FORCE, 3), rng.normal(0.0, SENSOR_NOISE_TORQUE, 3)])
            g += float(rng.normal(0.0, SENSOR_NOISE_GRIP))
            vg += float(rng.normal(0.0, SENSOR_NOISE_GRIP))
        reading = Forces(x=float(w[0]), y=float(w[1]), z=float(w[2]), rx=float(w[3]), ry=float(w[4]), rz=float(w[5]),
                         g=g, vry=vry, vg=vg)
        peak = self._peak
        for k in peak:
            v = abs(getattr(reading, k))
            if v > peak[k]:
                peak[k] = v
        return reading
