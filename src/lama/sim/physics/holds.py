"""The grip and clamp models of the physical backend: who holds what, welds, slips.

Grasping (thesis IV.4, IV.6).  The fingers close symmetrically (a centring
grasp); a part touching both fingers while the grip squeezes is held.  Three
grasp models (:attr:`lama.sim.physics.PhysicsOptions.grasp`):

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

The vise (:attr:`lama.sim.physics.PhysicsOptions.clamp`) holds the same two ways.  Its default is
``"weld"``: a clamped part is welded to the vise and its contacts with the vise
are switched off (MuJoCo's cost is in those contacts: a block of nine convex
pieces between two jaws makes some fifty, and welding it makes the simulation
about three times faster), and it slips as the weld grasp does (``2 mu
squeeze`` across the jaws' axis and that times :data:`CLAMP_TORSION_FRACTION`
of the jaws' smaller side about it, the squeeze being the jaws' servo's now),
after which the jaws' friction contacts, squeezing, hold it for the rest of the
clamp.  ``"friction"`` keeps the jaws' contacts all along.

The jaws stay on what the weld clamps (docs/semantics.md 5: the jaws clamp it
at its width).  With its contacts off nothing of the part would stop them, so
while the vise holds a part by a weld the jaws' slide (VG1; the coupling holds
VG2 to it) gets a stop where they clamped it: the lower end of its joint range
is moved to there, with the model's contact impedance (:data:`lama.sim.mjcf.CONTACT_SOLREF`,
:data:`lama.sim.mjcf.CONTACT_SOLIMP`: the welded part is rigid, and the pads'
compliant skin is for contacts, which the weld switched off; HOLD_CELL's jaws
sink 0.3 um into it at 20 N, and read 19.99 N, where the pads' skin would let
them sink 3.7 um and read 19.85 N, as the friction clamp does), and put back
when the last weld lets go (the jaws open, or the part slips).  The jaws' servo goes on squeezing against it as it squeezed the part:
VGFORCE reads the servo's squeeze in both clamp models, so a closing VG motion
on a clamped part (a tightening) raises the squeeze with the servo's push
until a WHILE test, a WITH push or the emergency stop ends it (FORCE) or the
servo saturates and the motion stalls (TIME), the jaws standing on the part;
the clamp then holds with the squeeze it reached (a user trial found the jaws
closing through a 0.6 in block they clamped, VG to 0 by POSITION, VGFORCE the
stale squeeze of the clamp).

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
:attr:`lama.sim.physics.PhysicsOptions.grip_force`: the fingers are placed on it and the weld
holds it for :data:`SETTLE_TIME` while the squeeze ramps up (in the friction
model the weld is then released).  A part clamped at the start (holder VISE)
is squeezed by the jaws with :attr:`lama.sim.physics.PhysicsOptions.clamp_force`,
ramped up the same way (in the weld model against the jaws' stop).  The welds'
slip checks wait for the end of the settling: the squeezes they compare the
load with are still ramping up.

:class:`Holds` is the part of :class:`lama.sim.physics.PhysicsBackend` that
runs these models on its MuJoCo state; :func:`held_width` places the fingers on
the parts held at the start.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Mapping

import mujoco
import numpy as np

from lama.constraints.start_state import extent_across
from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_z
from lama.sim import mjcf
from lama.sim.physics.constants import (
    AXES,
    CLAMP_TORSION_FRACTION,
    GRASP_CENTRE_TOL,
    GRIP_TORSION_RADIUS,
    HOLD_MIN_SQUEEZE,
    REGRIP_FRACTION,
    REGRIP_TICKS,
)
from lama.spatial.world import Manipulator, World

if TYPE_CHECKING:  # the backend's options, for the annotations
    from lama.sim.physics.backend import PhysicsOptions


def held_width(world: World, start: Mapping[str, float], manipulator: Manipulator) -> float | None:
    """The opening that places the fingers on the parts held at the start (holder
    HAND in ``world``, the hand at ``start``'s X Y Z R): their extent across the
    fingers where the pads face them (:func:`lama.constraints.start_state.extent_across`,
    the measure ``lama check`` holds the START's G to, on the pieces MuJoCo
    collides); None when the hand holds nothing.  A part off the fingers' centre
    (``lama check`` allows the ACCURACY) gets the opening that puts the nearer
    finger on it and the other clear of it, never inside it."""
    held = [n for n, p in world.parts.items() if p.holder == "HAND"]
    if not held:
        return None
    hand = Frame(rot_z(start["R"]), (start["X"], start["Y"], start["Z"]), check=False)
    m = manipulator
    _fx, fy, fz = m.finger
    extent = extent_across(world, held, hand, (-fy / 2.0, fy / 2.0), (0.0, fz))
    if extent is None:
        raise LamaModelError(f"expected {', '.join(held)}, held at the start, between the fingers' pads")
    lo, hi = extent
    off = (lo + hi) / 2.0
    if abs(off) > m.accuracy + GRASP_CENTRE_TOL:
        raise LamaModelError(
            f"expected the parts held at the start centred between the fingers within the ACCURACY "
            f"({m.accuracy:.3g} m), found them {off:.3g} m off centre along the hand's x")
    width = 2.0 * max(-lo, hi)
    if width > m.max_opening:
        raise LamaModelError(f"expected a held part narrower than the hand's opening, found {width:.4g} m")
    return width


class Holds:
    """The grip and clamp models over the backend's MuJoCo state: a part of
    :class:`lama.sim.physics.PhysicsBackend`, which sets the attributes below;
    these methods also use its controller's ``_squeeze`` and ``_write_ctrl``
    (:class:`lama.sim.physics.controller.Controller`) and its ``true_position``."""

    _model: mujoco.MjModel
    _data: mujoco.MjData
    _options: PhysicsOptions
    _has_vise: bool
    _setpoint: dict[str, float]
    _body: dict[str, int]
    _hand_body: int
    _site: int
    _geom_owner: list[str]
    _finger_geoms: set[int]
    _jaw_geoms: set[int]
    _grasp_eq: dict[str, int]
    _clamp_eq: dict[str, int]
    _part_geoms: dict[str, list[int]]
    _part_mass: dict[str, float]
    _world0: World
    _qadr: dict[str, int]
    #: The parts the hand holds, the vise clamps, that slip in the weld grasp
    #: (with their calm ticks since), and that the weld clamp holds (with the
    #: opening the jaws clamped them at).
    _held: set[str]
    _clamped: set[str]
    _slipping: set[str]
    _calm: dict[str, int]
    _clamp_welded: dict[str, float]
    #: The jaws' slide's joint (VG1), its own lower limit and limit impedance
    #: (put back when the stop of the weld clamp goes), and whether the stop is on.
    _jaw_joint: int
    _jaw_range0: float
    _jaw_solref0: np.ndarray
    _jaw_solimp0: np.ndarray
    _jaw_stopped: bool
    #: The squeezes the start's settling ramps up to, per grip axis.
    _squeeze_goal: dict[str, float]

    def _start_grasps(self, world: World, start: dict[str, float]) -> None:
        """The start's holds: each part held by the HAND welded where the fingers
        are placed on it, its squeeze to ramp up to the grip force; each part held
        by the VISE clamped (welded, or squeezed in the friction clamp model)."""
        d, md = self._data, self._model
        mujoco.mj_forward(md, d)
        for a in AXES:
            if a in ("VRY", "VG") and not self._has_vise:
                continue
            self._setpoint[a] = start[a]
        self._squeeze_goal = {}
        gripped = [n for n, p in world.parts.items() if p.holder == "HAND"]
        if gripped:
            self._squeeze_goal["G"] = start["G"] - self._options.grip_force / mjcf.GRIP_KP
            for name in gripped:
                self._weld(name, True)
                self._held.add(name)
        clamped = [n for n, p in world.parts.items() if p.holder == "VISE"]
        if clamped and self._has_vise:
            if self._options.clamp == "weld":
                for name in clamped:
                    self._clamp(name, True)
            self._squeeze_goal["VG"] = start["VG"] - self._options.clamp_force / mjcf.VG_KP
            self._clamped.update(clamped)
        self._write_ctrl()
        mujoco.mj_forward(md, d)

    def _clamp(self, name: str, on: bool) -> None:
        """The weld clamp: weld ``name`` to the vise where it is, switch off its
        contacts with the vise and stop the jaws where they are (or undo all
        three; the stop goes with the last weld)."""
        md = self._model
        if on:
            self._weld(name, True, self._clamp_eq, self._body[mjcf.BODY_VISE])
            self._clamp_welded[name] = self.true_position("VG")
            for g in self._part_geoms[name]:
                md.geom_contype[g] = mjcf.CLAMPED_CONTYPE
                md.geom_conaffinity[g] = mjcf.CLAMPED_CONAFFINITY
            self._stop_jaws(True)
        else:
            self._weld(name, False, self._clamp_eq)
            self._clamp_welded.pop(name, None)
            for g in self._part_geoms[name]:
                md.geom_contype[g] = mjcf.CONTYPE
                md.geom_conaffinity[g] = mjcf.CONAFFINITY
            if not self._clamp_welded:
                self._stop_jaws(False)

    def _index_jaws(self) -> None:
        """Find the jaws' slide and keep its own limit (for :meth:`_stop_jaws`)."""
        md = self._model
        self._jaw_stopped = False
        if not self._has_vise:
            return
        j = md.joint("VG1").id
        self._jaw_joint = j
        self._jaw_range0 = float(md.jnt_range[j, 0])
        self._jaw_solref0 = md.jnt_solref[j].copy()
        self._jaw_solimp0 = md.jnt_solimp[j].copy()

    def _stop_jaws(self, on: bool) -> None:
        """The weld clamp's stop: the jaws' slide closes no further than where it
        is now (the clamped part's place), as stiff as the model's contacts; or
        its own limit back.  Opening is free either way."""
        md, j = self._model, self._jaw_joint
        if on:
            if self._jaw_stopped:
                return
            md.jnt_range[j, 0] = float(self._data.qpos[self._qadr["VG1"]])
            md.jnt_solref[j, :2] = mjcf.CONTACT_SOLREF
            md.jnt_solimp[j, :3] = mjcf.CONTACT_SOLIMP
            self._jaw_stopped = True
        else:
            md.jnt_range[j, 0] = self._jaw_range0
            md.jnt_solref[j] = self._jaw_solref0
            md.jnt_solimp[j] = self._jaw_solimp0
            self._jaw_stopped = False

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

    # --- who holds what, slips ----------------------------------------------------------------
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
                            # The jaws stop where they are and go on squeezing.
                            self._clamp(name, True)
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
        mu = mjcf.GRIP_FRICTION[0] * self._options.grip_friction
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
        """The weld clamp model: beyond the jaws' friction at the servo's squeeze
        the part slips; the jaws' contacts then hold it by friction, the servo
        squeezing on."""
        d = self._data
        mu = mjcf.GRIP_FRICTION[0]
        v = self._world0.vise
        axis = d.xmat[self._body[mjcf.BODY_VISE]].reshape(3, 3)[:, 1]
        squeeze = max(self._squeeze("VG"), 0.0)
        limit_f = 2.0 * mu * squeeze
        limit_t = limit_f * CLAMP_TORSION_FRACTION * min(v.jaw_length, v.jaw_height)
        for name in list(self._clamp_welded):
            load, torque = self._load(name, set())
            across = load - (load @ axis) * axis
            twist = abs(float(torque @ axis))
            if float(np.linalg.norm(across)) > limit_f or twist > limit_t:
                self._clamp(name, False)
