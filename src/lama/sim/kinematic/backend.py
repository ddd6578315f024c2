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
from lama.sim.kinematic.compliance import JAM_RESIDUAL, compliant_velocity, jam_wrench, stop_force
from lama.sim.physics.constants import CLAMP_FORCE, GRIP_FORCE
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
    PenetrationReport,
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
    OVERLAP_EPS,
    PRESS_SEGMENT_FLOOR,
    PROBE_FRACTION,
    ROUNDING_FRACTION,
    SLOPE_EPS,
)
from lama.units import INCH

#: Seconds without perceptible motion after which a stalled motion is aborted
#: (the thesis's TIME termination, V.3.2).
STALL_TIME = 1.0
#: Speeds: metres a second for X Y Z, radians a second for R and VRY, metres a
#: second for G and VG.
SPEED_TRANSLATION = 1.0 * INCH
SPEED_ROTATION = 0.5
SPEED_GRIP = 1.0 * INCH
#: A pressing axis (WITH (YFORCE = f), f not 0) seeks contact again after this
#: many resolutions of the moving axes' travel.
PRESS_SEGMENT_RESOLUTIONS = 10
#: Contact events a compliant motion may meet before it is taken as jammed.
MAX_EVENTS = 200

_HAND_AXES = ("X", "Y", "Z", "R", "G")
_VISE_AXES = ("VRY", "VG")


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
        self._forces = Forces(g=self._squeeze, vg=self._vise_squeeze)
        self._peak = dict.fromkeys(Forces.__slots__, 0.0)
        self._penetration: dict[tuple[str, str], float] = {}
        self._solids: dict[str, Solid] = {}
        self._fixture_items: dict[str, list[Item]] = {}
        self._hand_models = self._hand_solids()
        if vise is not None and "VISE" in world.fixtures:
            self._world = self._with_vise(world)
        clash = self._clash()
        if clash is not None:
            raise LamaModelError(f"expected the hand to start clear of the cell, found it {-clash[1]:.3g} m into {clash[0]}")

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
        """The jaws' displacement by VRY: a rotation about the table's y axis
        through the vise's grip frame (the base stays on the table)."""
        vise = self._world.vise
        c = vise.grip_frame().translation
        return Frame.translation_only(c) @ Frame(rot_y(self._q["VRY"]), None, check=False) @ Frame.translation_only(-c)

    def _with_vise(self, world: World) -> World:
        """``world`` with the VISE fixture at the present VG and VRY."""
        vise = replace(world.vise, opening=self._q["VG"])
        part = vise.part()
        turn = self._vise_pose()
        objects = tuple(o if o.name == "BASE" else replace(o, frame=turn @ o.frame) for o in part.objects)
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
        targets, pushes, guards = self._plan(command)
        hand = [a for a in targets if a in _HAND_AXES]
        vise = [a for a in targets if a in _VISE_AXES]
        if hand and vise:
            raise MotionRejected("the kinematic backend does not move the hand and the vise at once", vise[0])
        if "R" in targets and "G" in targets:
            raise MotionRejected("the kinematic backend does not rotate and grip at once", "G")
        if len(vise) > 1:
            raise MotionRejected("the kinematic backend does not rotate the vise and move its jaw at once", "VG")
        comply = dict(command.comply)
        for axis in comply:
            if axis not in ("X", "Y", "Z"):
                raise MotionRejected(f"the kinematic backend complies only along X, Y and Z, found {axis}", axis)
        if comply and any(a not in ("X", "Y", "Z") for a in targets):
            raise MotionRejected("the kinematic backend complies only while the hand translates", next(iter(comply)))
        guard = AllOf(tuple(guards)) if guards else None
        base = Forces(g=self._squeeze if self.held() else 0.0, vg=self._vise_squeeze)
        if guard is not None and not guard.holds(base):
            self._forces = base
            return self._ended(MotionResult(Termination.FORCE, {}, base, 0.0, ()))
        if vise:
            return self._ended(self._vise_motion(vise[0], targets[vise[0]], pushes, guard, command.emergency_stop, base))
        if self._clamped_held and any(targets.get(a, 0.0) for a in ("X", "Y", "Z", "R")) and not targets.get("G", 0.0) > 0:
            return self._ended(self._held_fast(targets, pushes, guard, command.emergency_stop, base))
        return self._ended(self._hand_motion(targets, pushes, guard, command.emergency_stop, base, comply))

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
                    if m.axis in ("G", "VG"):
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
        return targets, pushes, guards

    # --- the hand ---------------------------------------------------------------------------
    def _hand_motion(self, targets, pushes, guard, emergency, base, comply) -> MotionResult:
        q0 = dict(self._q)
        dg = targets.get("G", 0.0)
        if dg > 0.0:  # opening the grip lets go of everything the hand holds
            world = self._world
            for name in self.held():  # what the vise clamps stays clamped
                world = world.attach(name, "VISE" if name in self._clamped_held else None)
            self._clamped_held.clear()
            self._world = world
            self._squeeze = 0.0
            base = replace(base, g=0.0)
        world = self._world
        gripping = dg != 0.0
        H, F1, F2 = 0, 1, 2
        groups = {"HAND:WRIST": H, "HAND:FINGER-1": F1 if gripping else H, "HAND:FINGER-2": F2 if gripping else H}
        for name in world.carried_by("HAND"):
            groups[name] = H
        items = self._scene_items(groups)
        origin = np.array([q0["X"], q0["Y"], q0["Z"]])
        u = np.array([targets.get("X", 0.0), targets.get("Y", 0.0), targets.get("Z", 0.0)])
        w = np.array([0.0, 0.0, targets.get("R", 0.0)])
        xh = np.array([math.cos(q0["R"]), math.sin(q0["R"]), 0.0])
        compliant = {"XYZ".index(k): f for k, f in comply.items()}
        pressing = {c: f for c, f in compliant.items() if f != 0.0}
        scene = Scene(items, {}, self._probe(), bool(w.any()))
        moved = np.zeros(3)  # the hand origin's displacement so far
        state = {"a": np.zeros(3)}

        def set_motions() -> None:
            v = u + state["a"]
            centre = origin + moved
            scene.motions[H] = GroupMotion(v, w, centre)
            if gripping:
                scene.motions[F1] = GroupMotion(v - xh * dg / 2.0, np.zeros(3), centre)
                scene.motions[F2] = GroupMotion(v + xh * dg / 2.0, np.zeros(3), centre)

        set_motions()
        travel = float(np.linalg.norm(u))
        scale = max(travel, abs(dg), abs(w[2]) * self._reach_radius(items, H), MOTION_SCALE_FLOOR)
        segment = 1.0
        if pressing and travel > 0:
            segment = max(PRESS_SEGMENT_RESOLUTIONS * self._manipulator.resolution / travel, PRESS_SEGMENT_FLOOR)
        pushed: dict[str, int] = {}
        engaged: dict[int, bool] = {}
        s = 0.0
        blocked = False
        events = 0
        contacts: list[Contact] = []
        while s < 1.0 - ROUNDING_FRACTION:
            if pressing:
                for c, f in pressing.items():
                    step, touching = self._seek(scene, origin + moved, c, f)
                    moved[c] += step
                    engaged[c] = touching
                set_motions()
            chunk = min(segment, 1.0 - s)
            hit, _pairs = first_contact(scene, chunk)
            step = min(hit, chunk)
            limited_step = self._limit_compliance(step, state["a"], compliant, q0, moved)
            limited = limited_step < step
            step = limited_step
            scene.advance(step)
            moved += (u + state["a"]) * step
            s += step
            set_motions()  # rotation centres follow the hand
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
            if gripping and closing and self._push(scene, closing, pushed, groups, (F1, F2)):
                continue
            if compliant and not gripping and not w.any():
                walls = [c.normal for c in contacts if c.mover.group == H]
                walls += self._limit_walls(compliant, q0, moved)
                new = compliant_velocity(u, list(compliant), walls)
                if new is not None:
                    state["a"] = new
                    set_motions()
                    continue
            blocked = True
            break
        contacts = scene.contacts(scene.pairs(0.0))
        # --- the end: readings, termination ------------------------------------------------
        for c, f in pressing.items():
            if engaged.get(c):
                base = replace(base, **{"xyz"[c]: f})
        termination = Termination.POSITION
        forces = base
        squeezed = self._squeezed(scene, pushed, contacts) if gripping and dg < 0 else []
        if blocked:
            free = [c for c in compliant if not self._limit_walls({c: 0.0}, q0, moved)]
            coeffs = self._hand_coefficients(scene, contacts, u, w, dg, origin + moved, H, bool(squeezed), free)
            lam, forces = stop_force(base, coeffs, guard, {self._field(k): p for k, p in pushes.items()}, emergency)
            termination = Termination.FORCE if lam is not None else Termination.TIME
        # --- the new state --------------------------------------------------------------------
        q = self._q
        for i, axis in enumerate("XYZ"):
            q[axis] = q0[axis] + float(moved[i])
        q["R"] = q0["R"] + float(w[2] * s)
        q["G"] = q0["G"] + float(dg * s)
        hand_delta = (
            Frame.translation_only(origin + moved) @ Frame(rot_z(w[2] * s), None, check=False) @ Frame.translation_only(-origin)
        )
        world = self._world
        for name in self.held():
            world = world.moved(name, hand_delta @ world.parts[name].pose)
        for name, pose in self._pushed_poses(pushed, items).items():
            world = world.moved(name, pose)
        if squeezed and termination is not Termination.POSITION:
            for name in squeezed:
                if world.parts[name].holder is None:
                    world = world.attach(name, "HAND")
            self._squeeze = forces.g
        self._world = world
        self._forces = forces
        displacements = {axis: float(q[axis] - q0[axis]) for axis in _HAND_AXES if q[axis] != q0[axis]}
        duration = self._duration(displacements) + (self._options.stall_time if termination is Termination.TIME else 0.0)
        names = tuple(sorted({c.other.owner for c in contacts} - {"HAND"}))
        return MotionResult(termination, displacements, forces, duration, names)

    def _held_fast(self, targets, pushes, guard, emergency, base) -> MotionResult:
        """A hand motion while the vise clamps a part the hand holds: the part, fixed
        to the vise, is a rigid stop from the start; the force rises on the driven
        axes (the grip opening first lets go of it, :meth:`_hand_motion`)."""
        coeffs = {self._field(a): (1.0 if d > 0 else -1.0) for a, d in targets.items() if a in ("X", "Y", "Z", "R") and d}
        lam, forces = stop_force(base, coeffs, guard, {self._field(k): p for k, p in pushes.items()}, emergency)
        termination = Termination.FORCE if lam is not None else Termination.TIME
        self._forces = forces
        duration = self._options.stall_time if termination is Termination.TIME else 0.0
        names = tuple(sorted(self._clamped_held)) + ("VISE",)
        return MotionResult(termination, {}, forces, duration, names)

    @staticmethod
    def _reach_radius(items: list[Item], group: int) -> float:
        pts = [i.verts for i in items if i.group == group]
        return float(np.max(np.linalg.norm(np.vstack(pts)[:, :2] - np.vstack(pts)[:, :2].mean(axis=0), axis=1))) if pts else 0.0

    def _squeezed(self, scene: Scene, pushed: Mapping[str, int], contacts: list[Contact]) -> list[str]:
        """The free parts touching both fingers now."""
        fingers = {
            label: [i for i in scene.items if i.owner == "HAND" and i.label == label] for label in ("FINGER-1", "FINGER-2")
        }
        candidates = set(pushed) | {c.other.owner for c in contacts} | {c.mover.owner for c in contacts}
        out = []
        for name in sorted(candidates):
            placed = self._world.parts.get(name)
            if placed is None or placed.holder not in (None, "HAND"):
                continue
            pieces = [i for i in scene.items if i.owner == name]
            if scene.touching(pieces, fingers["FINGER-1"]) and scene.touching(pieces, fingers["FINGER-2"]):
                out.append(name)
        return out

    def _pushed_poses(self, pushed: Mapping[str, int], items: list[Item]) -> dict[str, Frame]:
        """Where each pushed part ended: pushing translates it, so its first piece's
        displacement is the part's."""
        out = {}
        for name in pushed:
            placed = self._world.parts[name]
            first = self._solid(name, placed).pieces[0]
            now = next(i for i in items if i.owner == name)
            shift = now.t - np.array(first.transform.getTranslation(), dtype=float)
            out[name] = Frame.translation_only(shift) @ placed.pose
        return out

    def _push(self, scene: Scene, closing: list[Contact], pushed: dict, groups: dict, pushers: tuple[int, ...]) -> bool:
        """A finger (or jaw) closing on a free part pushes it: the part (and what it
        carries) joins the pusher's group.  False when any closing contact blocks
        instead: a fixture, a held part, or a part already pushed by the other side."""
        joins: dict[str, int] = {}
        for c in closing:
            pairs = ((c.mover, c.other), (c.other, c.mover))
            found = None
            for pusher, part in pairs:
                if pusher.group in pushers and part.owner in self._world.parts and part.group == FIXED:
                    found = (pusher.group, part.owner)
            if found is None:
                return False
            group, name = found
            if self._world.parts[name].holder is not None or name in pushed or joins.get(name, group) != group:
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

    def _seek(self, scene: Scene, origin: np.ndarray, c: int, f: float) -> tuple[float, bool]:
        """Move the hand along axis ``c`` in the direction of ``f`` until it touches
        (at most to the limit); (the signed distance moved, whether it touches)."""
        axis = "XYZ"[c]
        lo, hi = self._true_limits(axis)
        room = (hi - origin[c]) if f > 0 else (origin[c] - lo)
        if room <= 0.0:
            return 0.0, False
        saved = dict(scene.motions)
        direction = np.zeros(3)
        direction[c] = room if f > 0 else -room
        for g in list(scene.motions):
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

    def _hand_coefficients(self, scene: Scene, contacts, v, w, dg, origin, H, squeezing: bool,
                           comply=()) -> dict[str, float]:
        """How each reading grows per unit of the rising contact force at a stop: the
        grip's squeeze on what it closes on; the hand's jam
        (:func:`~lama.sim.kinematic.compliance.jam_wrench`: ``v``, ``w`` the driven
        axes' velocity, ``comply`` the wrench components of the complying axes)."""
        blocking = [c for c in contacts if scene.approach(c) > 0.0] or list(contacts)
        coeffs: dict[str, float] = {}
        if dg != 0.0:
            on_fingers = [c for c in blocking if is_finger(c.mover) or is_finger(c.other)]
            if squeezing or on_fingers or not v.any():
                coeffs["g"] = 1.0 if dg < 0 else -1.0
                if not v.any():
                    return coeffs
        if not (v.any() or w.any()):
            return coeffs
        touching = [c for c in contacts if c.mover.group == H]
        rows = [-np.concatenate([c.normal, np.cross(c.point - origin, c.normal)]) for c in touching]
        drive = np.array([v[0], v[1], v[2], 0.0, 0.0, w[2]])
        jam = jam_wrench(rows, drive, sorted(comply))
        if jam is not None:
            for k, val in zip(("x", "y", "z", "rx", "ry", "rz"), jam):
                if abs(val) > JAM_RESIDUAL:
                    coeffs[k] = coeffs.get(k, 0.0) + float(val)
            return coeffs
        # No contact forces hold it so (a jam the events bound found, not a
        # contact): the force along the blocking contacts' normals.
        if w.any() and not v.any():
            coeffs["rz"] = 1.0 if w[2] > 0 else -1.0
            return coeffs
        hand = [c for c in blocking if c.mover.group == H]
        if not hand:
            return coeffs
        total = -np.sum([c.normal for c in hand], axis=0)
        norm = float(np.linalg.norm(total))
        direction = snap(total / norm) if norm > 0.0 else (v / float(np.linalg.norm(v)))
        point = np.mean([c.point for c in hand], axis=0)
        torque = np.cross(point - origin, direction)
        for k, val in zip(("x", "y", "z"), direction):
            if val:
                coeffs[k] = coeffs.get(k, 0.0) + float(val)
        for k, val in zip(("rx", "ry", "rz"), torque):
            if abs(val) > LENGTH_EPS:
                coeffs[k] = coeffs.get(k, 0.0) + float(val)
        return coeffs

    @staticmethod
    def _field(axis: str) -> str:
        return AXIS_FIELD[axis]

    # --- the vise ---------------------------------------------------------------------------
    def _vise_motion(self, axis, d, pushes, guard, emergency, base) -> MotionResult:
        if self._world.vise is None:
            raise MotionRejected("expected a vise in the cell", axis)
        if axis == "VG" and d > 0.0:  # opening the jaws lets go of what they clamp
            world = self._world
            for name, p in world.parts.items():
                if p.holder == "VISE":
                    world = world.attach(name, None)
            self._world = world
            self._vise_squeeze = 0.0
            self._clamped_held.clear()  # what the hand holds, it still holds
            base = replace(base, vg=0.0)
        world = self._world
        V, J1, J2 = 0, 1, 2
        # The vise's axes where the start's error put it (its y, through its grip frame).
        err = self._vise_error
        centre = np.array(err.apply(np.array(world.vise.grip_frame().translation, dtype=float)), dtype=float)
        along = np.array(err.rotation, dtype=float) @ np.array([0.0, d, 0.0])
        if axis == "VRY":
            groups = {"VISE:FIXED-JAW": V, "VISE:MOVING-JAW": V}
            for n in world.carried_by("VISE"):
                groups[n] = V
            motions = {V: GroupMotion(np.zeros(3), along, centre)}
        else:  # the jaws close (open) symmetrically about the grip frame, each by half
            groups = {"VISE:FIXED-JAW": J1, "VISE:MOVING-JAW": J2}
            motions = {J1: GroupMotion(-along / 2.0, np.zeros(3), centre), J2: GroupMotion(along / 2.0, np.zeros(3), centre)}
        items = self._scene_items(groups)
        if axis == "VRY":  # what the jaws turn does not meet the base they turn above
            items = [i for i in items if not (i.owner == "VISE" and i.label == "BASE")]
        scene = Scene(items, motions, self._probe(), axis == "VRY")
        scale = abs(d) * (self._reach_radius(items, V) if axis == "VRY" else 1.0) or MOTION_SCALE_FLOOR
        pushed: dict[str, int] = {}
        s = 0.0
        blocked = False
        events = 0
        while s < 1.0 - ROUNDING_FRACTION:
            hit, _pairs = first_contact(scene, 1.0 - s)
            step = min(hit, 1.0 - s)
            scene.advance(step)
            s += step
            if s >= 1.0 - ROUNDING_FRACTION:
                break
            contacts = scene.contacts(scene.pairs(0.0))
            closing = [k for k in contacts if scene.approach(k) > SLOPE_EPS * scale]
            events += 1
            if events > MAX_EVENTS:
                blocked = True
                break
            if not closing:
                continue
            if axis == "VG" and d < 0 and self._push(scene, closing, pushed, groups, (J1, J2)):
                continue
            blocked = True
            break
        contacts = scene.contacts(scene.pairs(0.0))
        termination = Termination.POSITION
        forces = base
        clamped: list[str] = []
        if axis == "VG" and d < 0:
            jaws = {
                label: [i for i in scene.items if i.owner == "VISE" and i.label == label] for label in ("FIXED-JAW", "MOVING-JAW")
            }
            for name in sorted(set(pushed) | {k.other.owner for k in contacts} | {k.mover.owner for k in contacts}):
                placed = world.parts.get(name)
                if placed is None or placed.holder not in (None, "HAND"):
                    continue
                pieces = [i for i in scene.items if i.owner == name]
                if scene.touching(pieces, jaws["FIXED-JAW"]) and scene.touching(pieces, jaws["MOVING-JAW"]):
                    clamped.append(name)
        if blocked:
            fieldname = "vg" if axis == "VG" else "vry"
            sign = (1.0 if d < 0 else -1.0) if axis == "VG" else (1.0 if d > 0 else -1.0)
            lam, forces = stop_force(base, {fieldname: sign}, guard, {self._field(k): p for k, p in pushes.items()}, emergency)
            termination = Termination.FORCE if lam is not None else Termination.TIME
        old_pose = self._vise_pose()
        moved = float(s * d)
        self._q[axis] = self._q[axis] + moved
        world = self._world
        if axis == "VRY":
            delta = err @ self._vise_pose() @ old_pose.inverse() @ err.inverse()
            for name, p in world.parts.items():
                if p.holder == "VISE":
                    world = world.moved(name, delta @ p.pose)
        for name, pose in self._pushed_poses(pushed, items).items():
            world = world.moved(name, pose)
        if clamped and termination is not Termination.POSITION:
            for name in clamped:
                if world.parts[name].holder == "HAND":  # the hand holds it still: fixed to both
                    self._clamped_held.add(name)
                else:
                    world = world.attach(name, "VISE")
            self._vise_squeeze = forces.vg
        self._world = self._with_vise(world)
        self._forces = forces
        displacements = {axis: moved} if moved else {}
        duration = self._duration(displacements) + (self._options.stall_time if termination is Termination.TIME else 0.0)
        names = tuple(sorted({k.other.owner for k in contacts} - {"VISE"}))
        return MotionResult(termination, displacements, forces, duration, names)

    @staticmethod
    def _duration(displacements: Mapping[str, float]) -> float:
        t = 0.0
        for axis, d in displacements.items():
            speed = SPEED_ROTATION if axis in ("R", "VRY") else SPEED_GRIP if axis in ("G", "VG") else SPEED_TRANSLATION
            t = max(t, abs(d) / speed)
        return t
