"""Grasp sets: the legal grasp positions on a primitive, in its local frame (thesis IV.3).

The thesis describes where a parallel-jaw hand may hold a primitive by a few
*grasp sets* ("gsets"), each "a parameterized range" of hand positions
"relative to coordinate systems located on the object", so that the ranges do
not change when the object moves and can be "unioned, intersected and
differenced" within a type (IV.1.1).  Four types cover cuboids and cylinders
(IV.3.1-IV.3.3):

``LGSET`` (IV.3.1, fig. 4.3)
    Translations of the fingertips over one side of a pair of parallel faces,
    the hand's orientation constant.  Frame: origin at the primitive's centre,
    z the squeeze axis (the faces' normal), y the direction the fingers point
    away from (towards the wrist: the fingers' z is parallel to the LGSET's y),
    x = y cross z.  Parameters (x, y): the fingertips' position.  A cuboid has
    twelve: three face pairs, four sides each.
``PGSET[1]`` (IV.3.2, fig. 4.4)
    A cylinder standing on end, held across its side: rotation about its axis
    and displacement along it.  Frame: origin at the centre, z out of the end
    approached (one PGSET[1] per end).  Parameters (theta, z): the squeeze
    direction's angle from x, in [0, pi] (the hand is symmetric under a half
    turn), and the fingertips' height.
``PGSET[2]`` (IV.3.2, IV.3.3, figs. 4.4, 4.5)
    Held lengthwise, a finger on each end face: radial displacement and
    rotation about the axis between the fingertips.  Frame: origin on that
    axis, z along it.  Parameters (r, theta): the approach comes from angle
    theta (the hand's z is radial), the fingertips at signed distance r from
    the axis.  One on a cylinder (r in [-R, R], theta a full turn) and one at
    each corner of each face pair of a cuboid, its angle range limited to
    pi/2 (the outward quarter) and r in [-min edge, 0] (the tips on the face).
``PGSET[3]`` (IV.3.2)
    Across the side with the fingers perpendicular to the axis: rotation
    about the axis and translation along it.  Frame: origin at the centre, z
    the axis.  Parameters (theta, z): the approach comes from angle theta, the
    hand centred at height z; the fingertips are
    :data:`~lama.grasp.tolerances.PGSET3_TIP_DEPTH_FRACTION` of a radius past
    the axis.

The Little Robot (IV.5) has only the hand's z rotation, so a grasp set is
reachable only when its principal axis (an LGSET's y, a PGSET[1]'s z) is the
hand's z -- vertical; and a cylinder on its side is held by ``LGSET[2]`` and
``LGSET[3]``, the LGSETs that replace its PGSET[2] and PGSET[3] with their y
along the manipulator's z (fig. 4.15).  :func:`tailor` applies that rule.

Every :class:`GraspSet` is a frozen value: the primitive it belongs to, its
frame in the part's frame, the full range of its parameters on the surface
(``surface``) and the range it currently holds (``ranges``, a 2-D
:class:`~lama.spatial.boxes.BoxSet`); :meth:`GraspSet.hand_frame` places the
hand for a parameter value, so any result can be checked by putting the hand
there.  Set operations between two grasp sets of the same type on the same
primitive return a new one (IV.1.1: "union, intersection and set-difference
are defined for grasp sets of the same type").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import Enum

import numpy as np

from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_x, rot_z
from lama.geometry.parts import Part, PartObject
from lama.geometry.primitives import Cuboid, Cylinder
from lama.grasp.tolerances import ALIGN_ANGLE_EPS, DISC_STRIPS, PGSET3_TIP_DEPTH_FRACTION
from lama.spatial.boxes import Box, BoxSet

TWO_PI = 2.0 * math.pi


class GraspKind(Enum):
    """The four types of grasp set (thesis IV.3)."""

    LGSET = "LGSET"
    PGSET1 = "PGSET[1]"
    PGSET2 = "PGSET[2]"
    PGSET3 = "PGSET[3]"


#: Parameter names of each type, in the order of the box set's axes.
PARAMETERS: dict[GraspKind, tuple[str, str]] = {
    GraspKind.LGSET: ("x", "y"),
    GraspKind.PGSET1: ("theta", "z"),
    GraspKind.PGSET2: ("r", "theta"),
    GraspKind.PGSET3: ("theta", "z"),
}

#: Which parameter is an angle (radians), per type; None for an LGSET.
ANGLE_AXIS: dict[GraspKind, int | None] = {
    GraspKind.LGSET: None,
    GraspKind.PGSET1: 0,
    GraspKind.PGSET2: 1,
    GraspKind.PGSET3: 0,
}

#: The a-priori preference of thesis IV.6 (1), LGSET > PGSET[2] > PGSET[1] >
#: PGSET[3], lower first.  The Little Robot's LGSET[2] and LGSET[3] replace a
#: cylinder's PGSET[2] and PGSET[3] (IV.5) and hold as they do: fingers on the
#: flat end faces, or across the curved side (IV.8: "LGSET[2] is chosen because
#: the flat surfaces provide a better grip").
PREFERENCE: dict[str, int] = {"LGSET": 0, "PGSET[2]": 1, "LGSET[2]": 1, "PGSET[1]": 2, "PGSET[3]": 3, "LGSET[3]": 3}

_AXES = "XYZ"

# The hand's axes in an LGSET's frame: hand x = LGSET z (squeeze), hand y =
# LGSET x, hand z = LGSET y (fingertips to wrist).
_LGSET_HAND = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
# PGSET[2] at theta = 0: hand x = z (the axis), hand y = -y, hand z = x (radial).
_PGSET2_HAND = np.array([[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]])
# PGSET[3] at theta = 0: hand x = y (squeeze across), hand y = z (the axis), hand z = x.
_PGSET3_HAND = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def _u(theta: float) -> np.ndarray:
    return np.array([math.cos(theta), math.sin(theta), 0.0])


@dataclass(frozen=True)
class GraspSet:
    """One grasp set on one primitive of a part (thesis IV.3).

    ``name`` is unique among the grasp sets of the part (``BAR LGSET X/+Z``:
    squeeze along the bar's x, fingers from its +z side); ``variant`` is
    ``CUBOID``, ``CORNER``, ``CYLINDER``, ``LGSET[2]`` or ``LGSET[3]``.
    ``frame`` is the grasp set's frame in the part's frame; ``width`` the
    distance between the gripped surfaces (the least opening); ``radius`` the
    length that turns this set's angles into arc lengths (the cylinder's
    radius, a cuboid corner's shorter edge; 0 for a cuboid's LGSET);
    ``half_extents`` and ``centre`` the primitive's box in the grasp set's
    frame; ``tip_depth`` where a PGSET[3]'s fingertips sit along the approach;
    ``surface`` the parameters' full range on the surface and ``ranges`` the
    range this value holds (after pruning, the legal part).
    """

    name: str
    kind: GraspKind
    variant: str
    part: str
    primitive: str
    frame: Frame
    width: float
    radius: float
    half_extents: tuple[float, float, float]
    centre: tuple[float, float, float]
    surface: BoxSet
    ranges: BoxSet
    tip_depth: float = 0.0

    # --- identity -------------------------------------------------------------
    @property
    def label(self) -> str:
        """The thesis's name of the type: LGSET, LGSET[2], LGSET[3], PGSET[1..3]."""
        return self.variant if self.variant in ("LGSET[2]", "LGSET[3]") else self.kind.value

    @property
    def preference(self) -> int:
        """Rank in the thesis's preference order (IV.6 (1)); lower is preferred."""
        return PREFERENCE[self.label]

    @property
    def parameters(self) -> tuple[str, str]:
        return PARAMETERS[self.kind]

    @property
    def angle_axis(self) -> int | None:
        return ANGLE_AXIS[self.kind]

    def same_type(self, other: "GraspSet") -> bool:
        """Whether set operations with ``other`` are defined: the same grasp set
        (type, primitive and frame), whatever ranges each holds."""
        return (
            self.kind is other.kind
            and self.variant == other.variant
            and self.part == other.part
            and self.primitive == other.primitive
            and self.frame.is_close(other.frame)
            and self.surface == other.surface
        )

    # --- ranges ---------------------------------------------------------------
    def with_ranges(self, ranges: BoxSet) -> "GraspSet":
        """The same grasp set holding ``ranges`` (clipped to the surface)."""
        if ranges.dim != 2:
            raise ValueError(f"expected a 2-D box set of ({', '.join(self.parameters)}), got dimension {ranges.dim}")
        return replace(self, ranges=ranges.intersection(self.surface))

    def _check(self, other: "GraspSet", op: str) -> None:
        if not self.same_type(other):
            raise ValueError(f"expected grasp sets of one type to {op}, got {self.name} and {other.name}")

    def union(self, other: "GraspSet") -> "GraspSet":
        self._check(other, "unite")
        return replace(self, ranges=self.ranges.union(other.ranges))

    def intersection(self, other: "GraspSet") -> "GraspSet":
        self._check(other, "intersect")
        return replace(self, ranges=self.ranges.intersection(other.ranges))

    def difference(self, other: "GraspSet") -> "GraspSet":
        """This set's ranges minus the interior of ``other``'s (closed-set convention)."""
        self._check(other, "subtract")
        return replace(self, ranges=self.ranges.difference(other.ranges))

    @property
    def is_empty(self) -> bool:
        return self.ranges.is_empty

    def contains(self, params) -> bool:
        return self.ranges.contains(np.asarray(params, dtype=float))

    def scale(self) -> np.ndarray:
        """Metres per unit of each parameter (angles weighted by ``radius``)."""
        s = np.ones(2)
        if self.angle_axis is not None:
            s[self.angle_axis] = self.radius
        return s

    def area(self, ranges: BoxSet | None = None) -> float:
        """The legal range's area in square metres (an angle counted as arc at ``radius``)."""
        r = self.ranges if ranges is None else ranges
        return r.measure() * float(np.prod(self.scale()))

    # --- the hand ---------------------------------------------------------------
    def local_hand_frame(self, params) -> Frame:
        """The hand's frame (centred between the fingertips, fingers along +z to
        the wrist, opening along x) in the grasp set's frame at ``params``."""
        a, b = (float(v) for v in params)
        k = self.kind
        if k is GraspKind.LGSET:
            return Frame(_LGSET_HAND, (a, b, 0.0), check=False)
        if k is GraspKind.PGSET1:
            return Frame(rot_z(a), (0.0, 0.0, b), check=False)
        if k is GraspKind.PGSET2:
            return Frame(rot_z(b) @ _PGSET2_HAND, a * _u(b), check=False)
        return Frame(rot_z(a) @ _PGSET3_HAND, np.array([0.0, 0.0, b]) + self.tip_depth * _u(a), check=False)

    def hand_frame(self, params) -> Frame:
        """The hand's frame in the part's frame at ``params``."""
        return self.frame @ self.local_hand_frame(params)

    def world_hand_frame(self, params, part_pose: Frame) -> Frame:
        """The hand's frame in the world for the part at ``part_pose``."""
        return part_pose @ self.hand_frame(params)

    def grip_point(self, params, finger_length: float) -> np.ndarray:
        """The centre of the fingers' contact with the primitive, in the grasp set's
        frame: where the grip holds (thesis IV.6 (3), (4))."""
        a, b = (float(v) for v in params)
        hx, hy, hz = self.half_extents
        k = self.kind
        if k is GraspKind.LGSET:
            if self.variant == "LGSET[3]":
                return np.array([a, 0.0, 0.0])
            top = math.sqrt(max(self.radius**2 - a * a, 0.0)) if self.variant == "LGSET[2]" else hy
            return np.array([a, 0.5 * (b + min(top, b + finger_length)), 0.0])
        if k is GraspKind.PGSET1:
            return np.array([0.0, 0.0, 0.5 * (b + min(hz, b + finger_length))])
        if k is GraspKind.PGSET2:
            edge = 0.0 if self.variant == "CORNER" else self.radius
            return 0.5 * (a + min(edge, a + finger_length)) * _u(b)
        return np.array([0.0, 0.0, b])

    def grip_axis(self, params) -> np.ndarray:
        """The squeeze direction (the hand's x) in the grasp set's frame."""
        return self.local_hand_frame(params).axis(0)

    def __repr__(self) -> str:
        return f"GraspSet({self.part} {self.name}, {len(self.ranges)} boxes, area {self.area():.3g} m^2)"


# --- generation ---------------------------------------------------------------------


def _box(lo, hi) -> BoxSet:
    return BoxSet.from_box(Box.from_bounds(lo, hi))


def _frame_from(x: np.ndarray, y: np.ndarray, z: np.ndarray, origin: np.ndarray) -> Frame:
    return Frame(np.column_stack([x, y, z]), origin)


def _cuboid_sets(part: str, obj: PartObject) -> list[GraspSet]:
    prim: Cuboid = obj.primitive  # type: ignore[assignment]
    half = prim.half
    eye = np.eye(3)
    out: list[GraspSet] = []
    for k in range(3):  # squeeze axis: the face pair's normal
        others = [i for i in range(3) if i != k]
        for j in others:  # the side the fingers come from
            m = next(i for i in others if i != j)
            for s in (1.0, -1.0):
                y = s * eye[j]
                z = eye[k]
                x = np.cross(y, z)
                local = _frame_from(x, y, z, np.zeros(3))
                hx, hy = half[m], half[j]
                out.append(GraspSet(
                    name=f"{obj.name} LGSET {_AXES[k]}/{'+' if s > 0 else '-'}{_AXES[j]}",
                    kind=GraspKind.LGSET, variant="CUBOID", part=part, primitive=obj.name,
                    frame=obj.frame @ local, width=2.0 * half[k], radius=0.0,
                    half_extents=(float(hx), float(hy), float(half[k])), centre=(0.0, 0.0, 0.0),
                    surface=_box((-hx, -hy), (hx, hy)), ranges=_box((-hx, -hy), (hx, hy)),
                ))
        # A PGSET[2] at each corner of the pair, its angle limited to the outward quarter.
        i, j = others
        shorter = 2.0 * min(half[i], half[j])
        for si in (1.0, -1.0):
            for sj in (1.0, -1.0):
                z = eye[k]
                x = eye[i]
                y = np.cross(z, x)
                corner = si * half[i] * eye[i] + sj * half[j] * eye[j]
                local = _frame_from(x, y, z, corner)
                sigma = float(y @ eye[j])
                mid = math.atan2(sigma * sj, si) % TWO_PI
                t0, t1 = mid - math.pi / 4.0, mid + math.pi / 4.0
                centre = local.inverse().apply(np.zeros(3))
                ext = np.abs(local.rotation.T) @ half
                surf = _box((-shorter, t0), (0.0, t1))
                out.append(GraspSet(
                    name=f"{obj.name} PGSET[2] {_AXES[k]}/{'+' if si > 0 else '-'}{_AXES[i]}{'+' if sj > 0 else '-'}{_AXES[j]}",
                    kind=GraspKind.PGSET2, variant="CORNER", part=part, primitive=obj.name,
                    frame=obj.frame @ local, width=2.0 * half[k], radius=shorter,
                    half_extents=tuple(float(v) for v in ext), centre=tuple(float(v) for v in centre),
                    surface=surf, ranges=surf,
                ))
    return out


def _cylinder_sets(part: str, obj: PartObject) -> list[GraspSet]:
    prim: Cylinder = obj.primitive  # type: ignore[assignment]
    r, h = prim.radius, prim.length / 2.0
    ext = (r, r, h)
    out: list[GraspSet] = []
    for end, rot in (("TOP", np.eye(3)), ("BOTTOM", rot_x(math.pi))):
        surf = _box((0.0, -h), (math.pi, h))
        out.append(GraspSet(
            name=f"{obj.name} PGSET[1] {end}", kind=GraspKind.PGSET1, variant="CYLINDER", part=part,
            primitive=obj.name, frame=obj.frame @ Frame(rot, None, check=False), width=2.0 * r, radius=r,
            half_extents=ext, centre=(0.0, 0.0, 0.0), surface=surf, ranges=surf,
        ))
    surf = _box((-r, 0.0), (r, TWO_PI))
    out.append(GraspSet(
        name=f"{obj.name} PGSET[2]", kind=GraspKind.PGSET2, variant="CYLINDER", part=part, primitive=obj.name,
        frame=obj.frame, width=2.0 * h, radius=r, half_extents=ext, centre=(0.0, 0.0, 0.0), surface=surf, ranges=surf,
    ))
    surf = _box((0.0, -h), (TWO_PI, h))
    out.append(GraspSet(
        name=f"{obj.name} PGSET[3]", kind=GraspKind.PGSET3, variant="CYLINDER", part=part, primitive=obj.name,
        frame=obj.frame, width=2.0 * r, radius=r, half_extents=ext, centre=(0.0, 0.0, 0.0), surface=surf, ranges=surf,
        tip_depth=-PGSET3_TIP_DEPTH_FRACTION * r,
    ))
    return out


def primitive_grasp_sets(part: Part, object_name: str) -> tuple[GraspSet, ...]:
    """The grasp sets of one positive primitive (thesis IV.3.3): on a cuboid twelve
    LGSETs and twelve corner PGSET[2]s; on a cylinder a PGSET[1] at each end, a
    PGSET[2] and a PGSET[3]."""
    obj = part.object(object_name)
    if obj.negative:
        raise LamaModelError(f"expected a positive primitive of {part.name} to grasp, found the hole {object_name}")
    if isinstance(obj.primitive, Cuboid):
        return tuple(_cuboid_sets(part.name, obj))
    return tuple(_cylinder_sets(part.name, obj))


def grasp_sets(part: Part) -> tuple[GraspSet, ...]:
    """Every grasp set of every positive primitive of ``part`` (thesis IV.1.1: each
    primitive is a potential "handle"; grasps touching two primitives are ignored)."""
    return tuple(g for o in part.objects if not o.negative for g in primitive_grasp_sets(part, o.name))


def disc_boxes(radius: float, strips: int = DISC_STRIPS) -> BoxSet:
    """The stair-step inner approximation of the disc of ``radius`` about the origin:
    ``strips`` strips along y, each as wide as the disc at its narrower edge."""
    edges = np.linspace(-radius, radius, strips + 1)
    boxes = []
    for y0, y1 in zip(edges[:-1], edges[1:]):
        w = math.sqrt(max(radius * radius - max(y0 * y0, y1 * y1), 0.0))
        if w > 0.0:
            boxes.append(Box.from_bounds((-w, y0), (w, y1)))
    return BoxSet.of(boxes, dim=2)


def side_lgsets(part: Part, object_name: str, up: np.ndarray) -> tuple[GraspSet, ...]:
    """LGSET[2] and LGSET[3] of a cylinder lying on its side (thesis IV.5, fig. 4.15).

    ``up`` is the direction the fingers point away from (the manipulator's z) in
    the part's frame; it must be perpendicular to the cylinder's axis within
    :data:`~lama.grasp.tolerances.ALIGN_ANGLE_EPS`, else there are none.
    LGSET[2]: fingers on the end faces (z the axis), the fingertips anywhere on
    the end disc (its stair-step inner boxes, :func:`disc_boxes`).  LGSET[3]:
    fingers across the side (x the axis), the tips from the bottom of the
    cylinder up to its axis (above it the fingers would not reach the
    contact lines at the axis's level).
    """
    obj = part.object(object_name)
    prim = obj.primitive
    if not isinstance(prim, Cylinder) or obj.negative:
        return ()
    axis = obj.frame.axis(2)
    u = np.asarray(up, dtype=float)
    u = u - (u @ axis) * axis
    if np.linalg.norm(u) < math.cos(ALIGN_ANGLE_EPS) * np.linalg.norm(up):
        return ()
    u = u / np.linalg.norm(u)
    c = obj.frame.translation
    r, h = prim.radius, prim.length / 2.0
    f2 = _frame_from(np.cross(u, axis), u, axis, c)
    surf2 = disc_boxes(r)
    f3 = _frame_from(axis, u, np.cross(axis, u), c)
    surf3 = _box((-h, -r), (h, 0.0))
    return (
        GraspSet(name=f"{object_name} LGSET[2]", kind=GraspKind.LGSET, variant="LGSET[2]", part=part.name,
                 primitive=object_name, frame=f2, width=2.0 * h, radius=r, half_extents=(r, r, h),
                 centre=(0.0, 0.0, 0.0), surface=surf2, ranges=surf2),
        GraspSet(name=f"{object_name} LGSET[3]", kind=GraspKind.LGSET, variant="LGSET[3]", part=part.name,
                 primitive=object_name, frame=f3, width=2.0 * r, radius=r, half_extents=(h, r, r),
                 centre=(0.0, 0.0, 0.0), surface=surf3, ranges=surf3),
    )


# --- the Little Robot's tailoring (IV.5) ---------------------------------------------


@dataclass(frozen=True)
class Tailoring:
    """Which grasp sets a z-rotating hand can reach with the part at a pose (IV.5).

    ``accessible``: the grasp sets to prune (LGSETs whose y is vertical,
    PGSET[1]s whose z is, and the LGSET[2]/LGSET[3] of cylinders on their
    side); ``inaccessible``: every other grasp set with the reason.
    """

    accessible: tuple[GraspSet, ...]
    inaccessible: tuple[tuple[GraspSet, str], ...]


def principal_axis(gset: GraspSet) -> np.ndarray | None:
    """The axis that must be the hand's z (IV.5): an LGSET's y, a PGSET[1]'s z; None
    for a PGSET[2] or PGSET[3], whose hand z turns with the angle."""
    if gset.kind is GraspKind.LGSET:
        return gset.frame.axis(1)
    if gset.kind is GraspKind.PGSET1:
        return gset.frame.axis(2)
    return None


def aligned(direction: np.ndarray, target: np.ndarray) -> bool:
    """Whether two unit directions are within ALIGN_ANGLE_EPS of each other."""
    c = float(np.clip(np.dot(direction, target), -1.0, 1.0))
    return math.acos(c) <= ALIGN_ANGLE_EPS


def tailor(part: Part, pose: Frame, z_rotation_only: bool = True) -> Tailoring:
    """The grasp sets a hand that can only turn about the vertical reaches (IV.5).

    With ``z_rotation_only`` False (a fully orientable hand) every general
    grasp set is accessible and no LGSET[2]/LGSET[3] is added.
    """
    general = grasp_sets(part)
    if not z_rotation_only:
        return Tailoring(general, ())
    up = pose.rotation.T @ np.array([0.0, 0.0, 1.0])
    ok: list[GraspSet] = []
    bad: list[tuple[GraspSet, str]] = []
    for g in general:
        axis = principal_axis(g)
        if axis is None:
            if g.variant == "CORNER":
                bad.append((g, "a corner PGSET[2] turns the hand's z about a face normal; the hand turns about the vertical only (IV.5)"))
            else:
                bad.append((g, f"the Little Robot reaches a {g.kind.value} at one angle only and holds a cylinder on its side by LGSET[2] and LGSET[3] instead (IV.5)"))
        elif aligned(axis, up):
            ok.append(g)
        else:
            what = "LGSET's y" if g.kind is GraspKind.LGSET else "PGSET[1]'s z (the cylinder's axis)"
            bad.append((g, f"the {what} is not vertical, so the hand's z cannot be along it (IV.5)"))
    for o in part.objects:
        if not o.negative and isinstance(o.primitive, Cylinder):
            ok.extend(side_lgsets(part, o.name, up))
    return Tailoring(tuple(ok), tuple(bad))


def rotates_about_z_only(axes: tuple[str, ...]) -> bool:
    """Whether a manipulator with these axes turns its hand about the vertical only
    (the Little Robot's X Y Z R G, with the vise's VRY VG; thesis IV.5)."""
    rotations = {a for a in axes if a.startswith("R") or a in ("ROLL", "PITCH", "YAW")}
    return rotations <= {"R"}


__all__ = [
    "ANGLE_AXIS",
    "GraspKind",
    "GraspSet",
    "PARAMETERS",
    "PREFERENCE",
    "Tailoring",
    "aligned",
    "disc_boxes",
    "grasp_sets",
    "primitive_grasp_sets",
    "principal_axis",
    "rotates_about_z_only",
    "side_lgsets",
    "tailor",
]
