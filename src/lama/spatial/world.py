"""The world model: the work cell and the parts in it (thesis I.1, IV.5, fig. 1.3).

A :class:`World` is an immutable value: the manipulator, the table, the vise,
the fixed obstacles, and every part at a pose with its declared uncertainty.
Parts may be *attached* to a holder (the hand, the vise or another part): an
attached part moves with its holder.  Moves return a new World and cost no
copying of geometry (parts are shared, only poses change).

Every solid of the cell is a :class:`lama.geometry.parts.Part`, fixtures
included, so feature paths (``[TABLE TOP]``, ``[POST LEFT]``, ``[VISE FIXED-JAW
BACK]``) resolve the same way for all of them.  The table's frame is the world
frame; its top surface is z = 0.

Defaults are the Little Robot's (thesis I.1, IV.5; LANGUAGE.md 4), in inches
as the thesis gives them and converted to SI here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Mapping

import numpy as np

from lama.errors import LamaModelError, SourceSpan
from lama.geometry.frame import Frame, rot_z
from lama.geometry.parts import Part, PartObject, Resolved, resolve
from lama.geometry.primitives import Cuboid, Feature, Primitive
from lama.tolerances import ROUNDING_LENGTH
from lama.units import INCH

#: The Little Robot's axes (thesis appendix 1): hand X Y Z, rotation R about z,
#: grip G; the vise's rotation about the table's y axis VRY and its grip VG.
LITTLE_ROBOT_AXES = ("X", "Y", "Z", "R", "G", "VRY", "VG")

#: How high the hand's origin can go above the table when the manipulator names
#: no REACH (metres; LANGUAGE.md 4) -- for the path planner and every backend.
DEFAULT_REACH_HEIGHT = 12.0 * INCH
#: The hand's start when the cell gives none: above the table's centre (x = y =
#: 0, R = 0), this high (metres), fully open -- for the backends and the
#: planner's approach alike.
DEFAULT_START_HEIGHT = 6.0 * INCH


@dataclass(frozen=True)
class Manipulator:
    """The manipulator and its disembodied hand (thesis IV.4, IV.5).

    The hand is a cuboid wrist with two cuboid fingers below it that move
    apart along the wrist's x axis; the hand's frame is centred between the
    fingertips.  All lengths in metres.  Defaults (inches): wrist 1.0 x 1.0 x
    0.8, fingers 0.25 x 0.1 x 0.75, maximum opening 1.5, accuracy 0.005,
    resolution 0.001 (thesis I.1), reach: x and y over the table, z from 0 to
    12 in above it; axes X Y Z R G VRY VG.
    """

    name: str = "LITTLE-ROBOT"
    wrist: tuple[float, float, float] = (1.0 * INCH, 1.0 * INCH, 0.8 * INCH)
    finger: tuple[float, float, float] = (0.25 * INCH, 0.1 * INCH, 0.75 * INCH)
    max_opening: float = 1.5 * INCH
    accuracy: float = 0.005 * INCH
    resolution: float = 0.001 * INCH
    reach: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
    axes: tuple[str, ...] = LITTLE_ROBOT_AXES
    #: Where the axes start, ((axis, position), ...) in SI; empty: each backend's default.
    start: tuple[tuple[str, float], ...] = ()
    #: Where the cell writes the MANIPULATOR (its START, when given), for messages.
    span: SourceSpan | None = field(default=None, compare=False)

    def hand(self, opening: float | None = None) -> Part:
        """The hand as a part: WRIST and FINGER-1 (-x), FINGER-2 (+x), open by
        ``opening`` between the fingers' inner faces (default: fully open)."""
        g = self.max_opening if opening is None else opening
        if not (0.0 <= g <= self.max_opening + ROUNDING_LENGTH):
            raise LamaModelError(f"expected an opening between 0 and {self.max_opening} m, found {g}")
        fx, fy, fz = self.finger
        wx, wy, wz = self.wrist
        finger = Cuboid(fx, fy, fz)
        wrist = Cuboid(wx, wy, wz)
        tip_to_centre = fz / 2.0
        objects = (
            PartObject("WRIST", wrist, Frame.translation_only((0.0, 0.0, fz + wz / 2.0)), None, Frame.identity()),
            PartObject("FINGER-1", finger, Frame.translation_only((-(g + fx) / 2.0, 0.0, tip_to_centre)), "WRIST", Frame.identity()),
            PartObject("FINGER-2", finger, Frame.translation_only(((g + fx) / 2.0, 0.0, tip_to_centre)), "WRIST", Frame.identity()),
        )
        return Part("HAND", objects, "WRIST", ("WRIST", "FINGER-1", "FINGER-2"))


@dataclass(frozen=True)
class Uncertainty:
    """Bounds of the real pose around the nominal one (LANGUAGE.md 4).

    ``position``: the largest displacement along each table axis (metres);
    ``angle``: the largest rotation about the vertical (radians) -- and about
    the horizontal axes when ``tilt`` is set.
    """

    position: float = 0.0
    angle: float = 0.0
    tilt: float = 0.0


@dataclass(frozen=True)
class Placed:
    """A part at ``pose`` in the world; ``holder`` names what it is attached to."""

    part: Part
    pose: Frame
    uncertainty: Uncertainty = Uncertainty()
    holder: str | None = None

    @property
    def name(self) -> str:
        return self.part.name


@dataclass(frozen=True)
class Table:
    """The table: x by y, ``thickness`` below its top; top surface z = 0."""

    x: float = 24.0 * INCH
    y: float = 24.0 * INCH
    thickness: float = 1.0 * INCH

    def part(self) -> Part:
        slab = Cuboid(self.x, self.y, self.thickness)
        # The TABLE part's frame is the world frame; the slab's top is at z = 0.
        obj = PartObject("TABLE-SLAB", slab, Frame.translation_only((0.0, 0.0, -self.thickness / 2.0)), None, Frame.identity())
        return _rerooted("TABLE", (obj,))


@dataclass(frozen=True)
class Vise:
    """The vise (thesis fig. 1.2): a base with a fixed and a moving jaw.

    It stands at ``at`` (x, y) on the table; the jaws close along the table's
    y axis, each ``jaw_length`` long (along x), ``jaw_height`` tall and
    ``jaw_thickness`` thick; ``opening`` is the gap between them.  The grip
    frame (where a clamped part's centre goes) is midway between the jaws at
    half the jaw height above the base.  It rotates about the table's y axis
    (VRY) through the grip frame.
    """

    at: tuple[float, float] = (0.0, 0.0)
    jaw_length: float = 1.5 * INCH
    max_opening: float = 2.0 * INCH
    opening: float | None = None
    jaw_height: float = 1.0 * INCH
    jaw_thickness: float = 0.5 * INCH
    base_height: float = 1.0 * INCH

    @property
    def gap(self) -> float:
        return self.max_opening if self.opening is None else self.opening

    def grip_frame(self) -> Frame:
        return Frame.translation_only((self.at[0], self.at[1], self.base_height + self.jaw_height / 2.0))

    def part(self) -> Part:
        g = self.gap
        base_y = self.max_opening + 2.0 * self.jaw_thickness
        base = Cuboid(self.jaw_length, base_y, self.base_height)
        jaw = Cuboid(self.jaw_length, self.jaw_thickness, self.jaw_height)
        zj = self.base_height + self.jaw_height / 2.0
        x, y = self.at
        objects = (
            PartObject("BASE", base, Frame.translation_only((x, y, self.base_height / 2.0)), None, Frame.identity()),
            PartObject("FIXED-JAW", jaw, Frame.translation_only((x, y - (g + self.jaw_thickness) / 2.0, zj)), "BASE", Frame.identity()),
            PartObject("MOVING-JAW", jaw, Frame.translation_only((x, y + (g + self.jaw_thickness) / 2.0, zj)), "BASE", Frame.identity()),
        )
        return _rerooted("VISE", objects)


def _rerooted(name: str, objects: tuple[PartObject, ...]) -> Part:
    """A fixture part whose frame is the world frame (objects keep world frames)."""
    return Part(name, objects, objects[0].name, tuple(o.name for o in objects))


def obstacle_part(name: str, primitive: Primitive) -> Part:
    """A fixed obstacle as a one-primitive part (its frame is the primitive's)."""
    return Part(name, (PartObject(name + "-BODY", primitive, Frame.identity(), None, Frame.identity()),), name + "-BODY", (name + "-BODY",))


@dataclass(frozen=True)
class World:
    """The cell: fixtures and parts at poses (all frames in the table's frame)."""

    manipulator: Manipulator
    table: Table
    vise: Vise | None
    fixtures: Mapping[str, Placed]  # TABLE, VISE and the obstacles, by name
    parts: Mapping[str, Placed]  # the movable parts, by name

    def __post_init__(self):
        object.__setattr__(self, "fixtures", MappingProxyType(dict(self.fixtures)))
        object.__setattr__(self, "parts", MappingProxyType(dict(self.parts)))

    # --- lookup -------------------------------------------------------------------
    def placed(self, name: str) -> Placed:
        if name in self.parts:
            return self.parts[name]
        if name in self.fixtures:
            return self.fixtures[name]
        raise LamaModelError(
            f"expected a part or fixture of the cell, found {name}; "
            f"parts: {', '.join(self.parts) or 'none'}; fixtures: {', '.join(self.fixtures)}"
        )

    def names(self) -> tuple[str, ...]:
        return tuple(self.fixtures) + tuple(self.parts)

    def resolve(self, path: tuple[str, ...]) -> tuple[Resolved, Frame]:
        """(what ``[NAME ...]`` names, the pose of its part in the world)."""
        placed = self.placed(path[0])
        return resolve(placed.part, tuple(path[1:])), placed.pose

    def world_feature(self, path: tuple[str, ...]) -> Feature | None:
        r, pose = self.resolve(path)
        return r.world_feature(pose)

    # --- moves (each returns a new World) ---------------------------------------------
    def moved(self, name: str, pose: Frame) -> "World":
        """``name`` at ``pose``, and everything attached to it (transitively) with it."""
        if name not in self.parts:
            raise LamaModelError(f"expected a movable part, found {name}")
        delta = pose @ self.parts[name].pose.inverse()
        parts = dict(self.parts)
        for n in self._carried(name):
            parts[n] = replace(parts[n], pose=delta @ parts[n].pose)
        return replace(self, parts=parts)

    def attach(self, name: str, holder: str | None) -> "World":
        """``name`` now moves with ``holder`` (None: with nothing)."""
        if name not in self.parts:
            raise LamaModelError(f"expected a movable part, found {name}")
        if holder is not None and holder != "HAND" and holder not in self.parts and holder not in self.fixtures:
            raise LamaModelError(f"expected a holder (HAND, VISE or a part), found {holder}")
        if holder is not None and holder in self._carried(name):
            raise LamaModelError(f"expected {holder} not to be carried by {name}")
        parts = dict(self.parts)
        parts[name] = replace(parts[name], holder=holder)
        return replace(self, parts=parts)

    def _carried(self, name: str) -> list[str]:
        out = [name]
        i = 0
        while i < len(out):
            out.extend(n for n, p in self.parts.items() if p.holder == out[i] and n not in out)
            i += 1
        return out

    def carried_by(self, holder: str) -> tuple[str, ...]:
        """Every part attached to ``holder``, directly or through others."""
        return tuple(self._carried(holder)[1:]) if holder in self.parts else tuple(
            n for top in [p for p, v in self.parts.items() if v.holder == holder] for n in self._carried(top)
        )

    def sampled(self, rng: np.random.Generator) -> "World":
        """A world drawn from the declared uncertainties (LANGUAGE.md 4).

        Each part not attached to anything moves by a displacement uniform in
        +-POSITION along the table's x and y, a turn uniform in +-ANGLE about
        the vertical and, with TILT, turns uniform in +-TILT about x and y, all
        about its own origin; attached parts follow their holders.  Seed
        ``rng`` explicitly.
        """
        world = self
        for name, placed in self.parts.items():
            u = placed.uncertainty
            if placed.holder is not None or (u.position == 0 and u.angle == 0 and u.tilt == 0):
                continue
            dx, dy = rng.uniform(-u.position, u.position, 2) if u.position > 0 else (0.0, 0.0)
            az = rng.uniform(-u.angle, u.angle) if u.angle > 0 else 0.0
            ax, ay = rng.uniform(-u.tilt, u.tilt, 2) if u.tilt > 0 else (0.0, 0.0)
            turn = Frame.from_offset_angles((0.0, 0.0, 0.0), (ax, ay, az)).rotation
            pose = placed.pose
            new = Frame(turn @ pose.rotation, pose.translation + np.array([dx, dy, 0.0]), check=False)
            world = world.moved(name, new)
        return world

    def placed_all(self) -> dict[str, Placed]:
        out = dict(self.fixtures)
        out.update(self.parts)
        return out

    def start_grip_region(self) -> tuple[np.ndarray, np.ndarray]:
        """The box ``(lo, hi)`` (metres, table frame, axis-aligned) that bounds
        the space between the fingers at the MANIPULATOR's START: the hand at
        START's X Y Z (default the table's centre, :data:`DEFAULT_START_HEIGHT`
        up or the reach's top) turned by its R, open by its G (default fully
        open), from the fingertips up the fingers' length.  A part the cell
        puts in the hand (HELD-BY HAND) must lie in it (LANGUAGE.md 4: "a held
        part's pose must agree with" START)."""
        frame, g = self.start_hand()
        fx, fy, fz = self.manipulator.finger
        corners = np.array([[sx * g / 2.0, sy * fy / 2.0, sz * fz] for sx in (-1, 1) for sy in (-1, 1) for sz in (0, 1)])
        pts = frame.apply(corners)
        return pts.min(axis=0), pts.max(axis=0)

    def start_hand(self) -> tuple[Frame, float]:
        """The hand's frame and its opening at the MANIPULATOR's START: X Y Z
        (default the table's centre, :data:`DEFAULT_START_HEIGHT` up or the
        reach's top), turned by R; G (default fully open)."""
        q = self.default_hand_start()
        q.update({("R" if k == "RZ" else k): float(v) for k, v in self.manipulator.start})
        return Frame(rot_z(q["R"]), (q["X"], q["Y"], q["Z"])), q["G"]

    def default_hand_start(self) -> dict[str, float]:
        """The hand's axes when the cell gives no START: over the table's centre,
        :data:`DEFAULT_START_HEIGHT` up (or the reach's top), unturned, fully open."""
        top = self.reach_box()[1][2]
        return {"X": 0.0, "Y": 0.0, "Z": min(DEFAULT_START_HEIGHT, top), "R": 0.0, "G": self.manipulator.max_opening}

    def reach_box(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """The box ``((xmin, ymin, zmin), (xmax, ymax, zmax))`` (metres, table frame)
        the hand's origin can reach: the manipulator's REACH when the cell
        declares one, else the table's extent in x and y and 0 to
        :data:`DEFAULT_REACH_HEIGHT` in z (LANGUAGE.md 4) -- the one reach of the
        grasp pruning (thesis IV.4: "reach limitations on the manipulator"), the
        path planner and every backend."""
        if self.manipulator.reach is not None:
            lo, hi = self.manipulator.reach
            return tuple(float(v) for v in lo), tuple(float(v) for v in hi)
        t = self.table
        return (-t.x / 2.0, -t.y / 2.0, 0.0), (t.x / 2.0, t.y / 2.0, DEFAULT_REACH_HEIGHT)


def hand_with_load(world: World, hand_pose: Frame, opening: float | None = None) -> tuple:
    """The hand and everything attached to it, as convex pieces in the hand's frame.

    This is what moves when the hand moves (thesis IV.7.1: "the hand with its
    load"); sweep it with :func:`lama.spatial.swept.sweep_all` from one hand
    pose to the next.
    """
    from lama.geometry.decompose import decompose

    pieces = [p.polyhedron for p in decompose(world.manipulator.hand(opening)).pieces]
    inverse = hand_pose.inverse()
    for name in world.carried_by("HAND"):
        placed = world.parts[name]
        local = inverse @ placed.pose
        pieces.extend(p.polyhedron.transformed(local) for p in decompose(placed.part).pieces)
    return tuple(pieces)


__all__ = [
    "Manipulator",
    "Placed",
    "Table",
    "Uncertainty",
    "Vise",
    "World",
    "hand_with_load",
    "obstacle_part",
]
