"""Pruning grasp sets: the part of each range the hand can really reach (thesis IV.4).

"The pruning operation consists of determining, for each gset, what portion of
the gset is reachable given the other parts of the object, the current
environment and reach limitations on the manipulator" (IV.4).  For each grasp
set the hand's three volumes -- FINGER-1, FINGER-2 and the WRIST of the
disembodied hand (IV.4, fig. 4.7; :meth:`lama.spatial.world.Manipulator.hand`)
-- are swept over the grasp set's range (exact boxes for an LGSET, the
rotation covers of :func:`lama.spatial.swept.rotation_cover` for a PGSET) and
intersected, exactly, with every solid of the cell (the part itself included)
by :mod:`lama.spatial.intersection`; each intersection box comes back in the
grasp set's frame ("expressed relative to the coordinate system of the gset",
IV.4) and is turned by the grasp set's own rule into the range of parameters it
rules out:

LGSET (IV.4.1, fig. 4.9)
    An obstacle box rules out the fingertip positions within a finger's width
    of its x range and below its top -- exactly: the tips ``y`` from the box's
    bottom less a finger's length up to its top.  The wrist's rule is the same
    with the wrist's width and its height above the tips.
PGSET[1] (IV.4.2, figs. 4.10-4.12)
    About the axis.  Fingers: at each angle at which a finger's band reaches
    the obstacle (taken for FINGER-2 along the angle and FINGER-1 opposite),
    the heights below its top are ruled out.  Wrist: an obstacle reaching into
    the circle of diameter min(WX, WY) meets it at every angle and is avoided
    only by rising; one outside it only at the angles at which the wrist's
    outer edges reach it (fig. 4.12: "the range of legal orientations lies
    between the orientations that cause contacts"), and is avoided by turning
    the wrist or by rising.
PGSET[2] (IV.4.3, fig. 4.13)
    The axis of rotation lies between the fingertips, outside the hand: at
    each angle at which the obstacle lies within a finger's (the wrist's)
    half-width of the approach, it rules out the radii at which the finger
    (wrist) would reach it -- below its outermost radius, as the thesis has it.
PGSET[3] (IV.4.4, fig. 4.14)
    The wrist as in PGSET[2].  Fingers both ways: an obstacle is avoided by
    turning the fingers off its angles *or* by keeping it in the gap between
    them -- so it rules out only the angles at which it reaches one of the two
    fingers' bands, not those at which it lies between them.

The thesis characterizes an obstacle for the polar grasp sets by the ranges of
radius and angle of its vertices (figs. 4.8, 4.13).  That loses the link
between a radius and an angle: a flat obstacle tangent to the cylinder (the
table under a lying one) seems to wrap round it.  Here each box's footprint
is tested as it is at each of :data:`~lama.grasp.tolerances.POLAR_CELLS` cells
of a turn, the hand's band dilated by the arc a cell sweeps: the angles ruled
out contain the exact ones and exceed them by at most a cell.

"The ranges are computed separately for the wrist and fingers and then
intersected" (IV.4): :class:`Pruned` keeps both.

Beyond the thesis:

- Holes (VII.2 (3): "the grasping computation totally ignores holes ...
  treating holes as constraining objects might be an adequate solution"): the
  part of every hole that lies within :data:`~lama.grasp.tolerances.MOUTH_DEPTH`
  under a gripped surface is a *mouth*, and each mouth rules out every grasp
  that puts a finger over it: a finger thickened towards the part by the
  clearance and MOUTH_DEPTH would meet it.
- Reach: the hand's origin must lie in the manipulator's reach box
  (:meth:`lama.spatial.world.World.reach_box`: the REACH, else the table's
  extent up to the default reach height, as the path planner has it); the
  opening must not exceed its MAX-OPENING.
- Motions (IV.2): for a straight translation of the part in the hand, the
  hand's volumes are also swept along the path
  (:func:`lama.spatial.swept.translation_hull_all`) and each box is grown back
  along the path before the rule is applied, so a grasp is ruled out when the
  hand meets the obstacle anywhere on the way.

Soundness: every grasp left in a range is collision-free at the nominal poses
-- and, in a scene built for the grasped part, with every other part anywhere
its declared uncertainty allows (the interaction volumes contain it there) --
(intersection boxes contain the true intersections; each rule removes at least
every parameter whose hand meets its box) -- up to CYLINDER_SAGITTA (1 um) on
the part's own cylinders other than the gripped one, which are taken as their
fine inscribed polygons.  For an LGSET among solids aligned with its frame
the rule is also exact: what it removes does collide (with an obstacle
uncertain in POSITION alone its interaction volume is exact too).

Failures carry their evidence: every :class:`Ruling` names the hand volume,
the solid and primitive (or the hole, the reach box, the opening) and the
range of parameters it ruled out.

Uncertainty (IV.2).  "The volumes used for detecting contacts are not simply
the volume of the parts involved but the interaction volume ... the union of
the volume of the part at all the positions and orientations it might have.
Thus, an intersection between two interaction volumes means that a contact
might occur."  A :class:`GraspScene` built for the part in the hand
(``grasped``) holds every *other* part whose pose the cell declares uncertain
as its interaction volume (:func:`interaction_solid`): the part over every
pose :meth:`lama.spatial.world.World.sampled` can draw -- displaced by up to
+-POSITION along the table's x and y (not z), turned by up to +-ANGLE about
the vertical and +-TILT about x and y, about its origin (a part attached to
another follows it: it takes the uncertainty of the part at the root of its
holders, about that part's origin).  The pieces keep the primitives' names,
so a ruling still names the obstacle's primitive.  Fixtures are certain.  The
part being grasped, and what it carries, stay nominal (they move with the
grip; the thesis takes the grasped object's own uncertainty as negligible).

Beyond the thesis, the grasped part's own uncertainty (:func:`grip_error`):
the hand is sent to the nominal grasp, so relative to the real part the grasp
is off by up to the part's displacement.  The fingers therefore open by that
displacement along the squeeze on each side, over the clearance, so that the
open fingers miss the part wherever it really is (V.1: "We have to open the
fingers wide enough to insure that their volume does not intersect the
interaction volume"), up to MAX-OPENING; the choice erodes the legal range by
it (:mod:`lama.grasp.choose`).  :attr:`GraspOptions.uncertainty` turns both
off, for comparison.

The fingers stand open by ``clearance`` beyond each gripped face (default the
manipulator's accuracy, so a positioning error within it does not put a finger
on the part as the hand comes down).  A finger can then never meet the
primitive it grips, so the fingers are not tested against it (their swept
cover's chords would meet it); the wrist is, against a coarse solid that
contains it (:data:`~lama.grasp.tolerances.OWN_CYLINDER_SIDES`).  The part's
other primitives are its convex pieces as the decomposition gives them (a
positive cylinder's fine polygon, within CYLINDER_SAGITTA of the true one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Iterable, Sequence

import numpy as np
from scipy.spatial.transform import Rotation

from lama.geometry.convex import ConvexPolyhedron, box_polyhedron
from lama.geometry.frame import Frame
from lama.grasp.gsets import GraspKind, GraspSet, rotates_about_z_only
from lama.geometry.decompose import decompose
from lama.geometry.primitives import Cylinder
from lama.grasp.tolerances import DISC_STRIPS, MOUTH_DEPTH, MOUTH_SECTORS, OWN_CYLINDER_SIDES, PGSET2_RUN_CELLS, POLAR_CELLS, REACH_ANGLE_CELLS, RECTANGLE_AREA_REL_EPS
from lama.spatial.boxes import Box, BoxSet, Interval
from lama.spatial.intersection import AlignedBox, IntersectionIndex, Solid, intersect
from lama.spatial.swept import Motion, hull_polyhedron, rotation_cover, sweep_all, translation_hull, translation_hull_all
from lama.spatial.uncertain import PoseUncertainty, interaction_solid, pose_uncertainty
from lama.spatial.world import Manipulator, World
from lama.tolerances import DIRECTION_EPS, LENGTH_EPS

TWO_PI = 2.0 * math.pi

#: Names of the hand's volumes (thesis IV.4: "three volumes are computed for each gset").
FINGER_1, FINGER_2, WRIST = "FINGER-1", "FINGER-2", "WRIST"
FINGERS = (FINGER_1, FINGER_2)

#: Reasons a range is ruled out.
COLLISION = "COLLISION"
HOLE_MOUTH = "HOLE-MOUTH"
REACH = "REACH"
MAX_OPENING = "MAX-OPENING"
NOT_ACCESSIBLE = "NOT-ACCESSIBLE"


# --- values ---------------------------------------------------------------------------


@dataclass(frozen=True)
class GraspOptions:
    """Every knob of the grasp computation (defaults from :mod:`lama.grasp.tolerances`).

    ``clearance``: how far each finger stands open beyond its face (metres;
    None: the manipulator's accuracy).  ``holes``: rule out fingers over hole
    mouths (VII.2).  ``reach``: apply the manipulator's reach box
    (:meth:`lama.spatial.world.World.reach_box`).
    ``z_rotation_only``: tailor the grasp sets to a hand that turns about the
    vertical only (IV.5); None decides from the manipulator's axes.
    ``uncertainty``: account for the poses the cell declares uncertain (IV.2):
    the other parts as their interaction volumes, the grasped part's own
    uncertainty in the opening and the choice's robust range
    (:func:`grip_error`); False prunes and chooses at the nominal poses.
    """

    clearance: float | None = None
    holes: bool = True
    reach: bool = True
    z_rotation_only: bool | None = None
    uncertainty: bool = True

    def clearance_for(self, manipulator: Manipulator) -> float:
        c = manipulator.accuracy if self.clearance is None else self.clearance
        if not (c >= 0.0 and math.isfinite(c)):
            raise ValueError(f"expected a clearance of at least 0 m, got {c}")
        return float(c)

    def tailored(self, manipulator: Manipulator) -> bool:
        return rotates_about_z_only(manipulator.axes) if self.z_rotation_only is None else bool(self.z_rotation_only)


@dataclass(frozen=True)
class HandGeometry:
    """The disembodied hand's sizes (thesis fig. 4.7) and the opening used.

    Fingers ``fx`` thick (along the opening), ``fy`` wide, ``fz`` long; the
    wrist ``wx`` x ``wy`` x ``wz``; ``opening`` between the fingers' inner faces,
    ``clearance`` of which stands beyond each gripped face.
    """

    fx: float
    fy: float
    fz: float
    wx: float
    wy: float
    wz: float
    opening: float
    clearance: float = 0.0

    @classmethod
    def of(cls, manipulator: Manipulator, opening: float, clearance: float = 0.0) -> "HandGeometry":
        fx, fy, fz = manipulator.finger
        wx, wy, wz = manipulator.wrist
        return cls(fx, fy, fz, wx, wy, wz, float(opening), float(clearance))


@dataclass(frozen=True)
class Ruling:
    """One piece of evidence: what ruled out which grasps (thesis IV.4).

    ``stage`` names the state (``INITIAL``, ``DESTINATION``, ``MOTION 1``, ...);
    ``reason`` is COLLISION, HOLE-MOUTH, REACH, MAX-OPENING or NOT-ACCESSIBLE;
    ``volume`` the hand's volume (FINGER-1, FINGER-2, WRIST; FINGERS for a
    mouth; HAND for reach and opening); ``obstacle`` and ``primitive`` the
    solid and its primitive (the hole, for a mouth); ``box`` the intersection
    box in the grasp set's frame (None when there is none); ``ruled_out`` the
    parameters it rules out within the range being pruned.
    """

    stage: str
    reason: str
    volume: str
    obstacle: str
    primitive: str
    box: AlignedBox | None
    ruled_out: BoxSet


@dataclass(frozen=True)
class Pruned:
    """A grasp set pruned at one stage: ``gset.ranges`` is what stays legal.

    ``finger_legal`` and ``wrist_legal`` are the two ranges the thesis
    intersects (IV.4; mouths count with the fingers, reach and opening with
    both).  ``queries`` counts the hand volumes intersected with the cell and
    ``tests`` the volume-solid pairs the narrow phase examined (thesis IV.1.1:
    the cost "is proportional to the number of intersections that are
    performed").
    """

    gset: GraspSet
    stage: str
    before: BoxSet
    finger_legal: BoxSet
    wrist_legal: BoxSet
    rulings: tuple[Ruling, ...]
    queries: int = 0
    tests: int = 0

    @property
    def legal(self) -> BoxSet:
        return self.gset.ranges

    def obstacles(self) -> tuple[str, ...]:
        """The solids (or REACH / MAX-OPENING) named by the rulings, sorted."""
        return tuple(sorted({r.obstacle for r in self.rulings}))


class GraspScene:
    """One state of the cell as the pruning sees it: every solid behind one
    :class:`~lama.spatial.intersection.IntersectionIndex`.

    ``exclude`` leaves solids out (the part in the hand, during a motion).
    ``grasped`` names the part the hand is to hold: when it is given and
    ``uncertainty`` is on, every other solid whose pose is uncertain
    (:func:`pose_uncertainty`) is its interaction volume (IV.2,
    :func:`interaction_solid`); the grasped part and the parts it carries stay
    nominal -- they move with it, and its own uncertainty is the grasp's
    (:func:`grip_error`).  Without ``grasped`` every solid is nominal (a scene
    that does not know what is in the hand cannot know what to keep nominal;
    the generate-and-test baseline uses such scenes).  ``uncertain`` lists the
    solids taken as interaction volumes.  Immutable once built.
    """

    __slots__ = ("world", "index", "excluded", "grasped", "uncertain")

    def __init__(self, world: World, exclude: Iterable[str] = (), grasped: str | None = None, uncertainty: bool = True):
        skip = set(exclude)
        nominal = set() if grasped is None else {grasped, *world.carried_by(grasped)}
        solids = []
        uncertain = []
        for n, p in world.placed_all().items():
            if n in skip:
                continue
            if grasped is not None and uncertainty and n not in nominal and pose_uncertainty(world, n) is not None:
                solids.append(interaction_solid(world, n))
                uncertain.append(n)
            else:
                solids.append(Solid.from_part(p.part, p.pose, name=n))
        object.__setattr__(self, "world", world)
        object.__setattr__(self, "index", IntersectionIndex(solids))
        object.__setattr__(self, "excluded", tuple(sorted(skip)))
        object.__setattr__(self, "grasped", grasped)
        object.__setattr__(self, "uncertain", tuple(sorted(uncertain)))

    def __setattr__(self, name, value):
        raise AttributeError("GraspScene is immutable")


# --- the grasped part's own uncertainty -----------------------------------------------


@dataclass(frozen=True)
class GripError:
    """How far the real grasp may lie from the nominal one because the grasped
    part's own pose is uncertain (beyond thesis IV.2, which takes it as
    negligible; :func:`grip_error`).

    ``params``: metres, per parameter of the grasp set, along the direction that
    parameter moves the hand (an angle's as arc, as the manipulator's accuracy
    is counted); ``squeeze``: metres along the squeeze, on each side.
    """

    params: tuple[float, float] = (0.0, 0.0)
    squeeze: float = 0.0

    @property
    def is_zero(self) -> bool:
        return self.squeeze == 0.0 and not any(self.params)


def _spread(directions: Sequence[np.ndarray]) -> tuple[float, float]:
    """Over the unit vectors ``t`` spanned by ``directions`` (one world direction,
    or two orthonormal ones: the circle of them), the largest ``|t_x| + |t_y|``
    and the largest horizontal length ``|(t_x, t_y)|``."""
    m = np.array([np.asarray(d, dtype=float)[:2] for d in directions]).T  # rows x, y; t = m c, |c| = 1
    s = max(float(np.linalg.norm(m[0] + m[1])), float(np.linalg.norm(m[0] - m[1])))
    return s, float(np.linalg.norm(m, 2))


def grip_error(gset: GraspSet, world: World, part_pose: Frame | None = None) -> GripError:
    """The bound on how far the real grasp lies from the nominal one, the part at
    ``part_pose`` (default its pose in ``world``) being as uncertain as the cell
    declares (:func:`pose_uncertainty`); zero when its pose is certain.

    The real part is ``M P``, ``M(x) = R (x - c) + c + d`` with ``c`` the centre,
    ``|d_x|, |d_y| <= p`` (POSITION; ``d_z = 0``) and ``R = Rz Ry Rx`` turns of at
    most ANGLE ``a`` about z and TILT ``t`` about x and y.  The hand goes to the
    nominal grasp ``h``, so relative to the part it stands at
    ``M^-1(h) - h = (R^T - I)(h - c) - R^T d``.  Along a unit direction ``u``
    (world, at the nominal pose), with ``S`` the largest ``|u_x| + |u_y|`` and
    ``H`` the largest horizontal length ``|(u_x, u_y)|`` over the directions the
    parameter moves the hand (one for a translation, a circle for an angle or
    a radius):

        |(M^-1(h) - h) . u| <= p S + (r + sqrt(2) p) (a H + 2 t)

    where ``r`` is the largest distance from ``c`` to the gripped primitive's
    box (the hand's origin stays in it): ``R^T - I`` splits into the turn about
    the vertical, which moves a point horizontally by at most ``a`` times its
    distance, and the tilts, which move it by at most ``t`` times it each;
    ``R^T d`` is ``d`` (projecting to at most ``p S``) plus the same turns of a
    vector of length at most ``sqrt(2) p``.  Conservative: chords are bounded by
    arcs and the worst direction is taken over a whole circle.  The turn of the
    hand relative to the part is not a parameter of the grasp set; it is
    bounded only through the displacement of the hand's origin.
    """
    pu = pose_uncertainty(world, gset.part)
    if pu is None:
        return GripError()
    at = world.placed(gset.part).pose
    pose = at if part_pose is None else part_pose
    centre = pose.apply(at.inverse().apply(np.asarray(pu.centre, dtype=float)))
    g = pose @ gset.frame
    half = np.asarray(gset.half_extents, dtype=float)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    corners = g.apply(np.asarray(gset.centre, dtype=float) + signs * half)
    r = float(np.max(np.linalg.norm(corners - centre, axis=1)))
    u = pu.uncertainty
    p, a, t = float(u.position), float(u.angle), float(u.tilt)
    # a part clamped in the vise is displaced along z too (pu.vertical): |d| <=
    # sqrt(3) p and |d . u| <= sqrt(3) p for any unit u
    arm = r + math.sqrt(3.0 if pu.vertical else 2.0) * p

    def bound(*directions: np.ndarray) -> float:
        s, h = _spread(directions)
        if pu.vertical:
            s = math.sqrt(3.0)
        return p * s + arm * (a * h + 2.0 * t)

    x, y, z = g.axis(0), g.axis(1), g.axis(2)
    k = gset.kind
    if k is GraspKind.LGSET:
        return GripError((bound(x), bound(y)), bound(z))
    if k is GraspKind.PGSET2:  # (r, theta): both in the plane across the axis; squeeze along it
        return GripError((bound(x, y), bound(x, y)), bound(z))
    # PGSET[1], PGSET[3] (theta, z): the angle turns the hand in the plane across
    # the axis, the height runs along it; the squeeze turns with the angle
    return GripError((bound(x, y), bound(z)), bound(x, y))


# --- the hand's volumes swept over a grasp set's range ---------------------------------


def _turned(piece: ConvexPolyhedron, a0: float, a1: float) -> tuple[ConvexPolyhedron, ...]:
    return rotation_cover(piece, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), a0, a1)


def swept_volumes(gset: GraspSet, hand: HandGeometry, region: Box) -> dict[str, tuple[ConvexPolyhedron, ...]]:
    """The hand's three volumes swept over ``region`` of ``gset``'s parameters, as
    convex pieces in the grasp set's frame (thesis IV.4: "the projection of the
    hand's volume over the grasp surface")."""
    (p0, p1), (q0, q1) = ((iv.lo, iv.hi) for iv in region.intervals)
    g2 = hand.opening / 2.0
    fx, fy, fz, wx, wy, wz = hand.fx, hand.fy, hand.fz, hand.wx, hand.wy, hand.wz
    k = gset.kind
    if k is GraspKind.LGSET:
        return {
            FINGER_1: (box_polyhedron((p0 - fy / 2, q0, -g2 - fx), (p1 + fy / 2, q1 + fz, -g2)),),
            FINGER_2: (box_polyhedron((p0 - fy / 2, q0, g2), (p1 + fy / 2, q1 + fz, g2 + fx)),),
            WRIST: (box_polyhedron((p0 - wy / 2, q0 + fz, -wx / 2), (p1 + wy / 2, q1 + fz + wz, wx / 2)),),
        }
    if k is GraspKind.PGSET1:  # (theta, z)
        return {
            FINGER_1: _turned(box_polyhedron((-g2 - fx, -fy / 2, q0), (-g2, fy / 2, q1 + fz)), p0, p1),
            FINGER_2: _turned(box_polyhedron((g2, -fy / 2, q0), (g2 + fx, fy / 2, q1 + fz)), p0, p1),
            WRIST: _turned(box_polyhedron((-wx / 2, -wy / 2, q0 + fz), (wx / 2, wy / 2, q1 + fz + wz)), p0, p1),
        }
    if k is GraspKind.PGSET2:  # (r, theta): radial along x at theta 0, the axis z
        return {
            FINGER_1: _turned(box_polyhedron((p0, -fy / 2, -g2 - fx), (p1 + fz, fy / 2, -g2)), q0, q1),
            FINGER_2: _turned(box_polyhedron((p0, -fy / 2, g2), (p1 + fz, fy / 2, g2 + fx)), q0, q1),
            WRIST: _turned(box_polyhedron((p0 + fz, -wy / 2, -wx / 2), (p1 + fz + wz, wy / 2, wx / 2)), q0, q1),
        }
    d0 = gset.tip_depth  # PGSET[3], (theta, z): approach along x at theta 0, squeeze along y
    return {
        FINGER_1: _turned(box_polyhedron((d0, -g2 - fx, q0 - fy / 2), (d0 + fz, -g2, q1 + fy / 2)), p0, p1),
        FINGER_2: _turned(box_polyhedron((d0, g2, q0 - fy / 2), (d0 + fz, g2 + fx, q1 + fy / 2)), p0, p1),
        WRIST: _turned(box_polyhedron((d0 + fz, -wx / 2, q0 - wy / 2), (d0 + fz + wz, wx / 2, q1 + wy / 2)), p0, p1),
    }


# --- angles ---------------------------------------------------------------------------


# --- the rules: an obstacle box to the parameters it rules out ------------------------


def _boxes(gset: GraspSet, angle_ranges: Sequence[tuple[float, float]], other: tuple[float, float], bounds: Box) -> list[Box]:
    """Boxes of (angle range) x (other range), in the order of ``gset``'s parameters."""
    out = []
    lo, hi = other
    k = gset.angle_axis
    o = bounds.intervals[1 - k]
    lo, hi = max(lo, o.lo), min(hi, o.hi)
    if lo > hi:
        return out
    for a0, a1 in angle_ranges:
        ivs = [None, None]
        ivs[k] = Interval(a0, a1)
        ivs[1 - k] = Interval(lo, hi)
        out.append(Box(tuple(ivs)))
    return out


def rule(gset: GraspSet, volume: str, box: AlignedBox, hand: HandGeometry, bounds: Box, mouth: bool = False) -> list[Box]:
    """The parameters (within ``bounds``) at which ``volume`` of the hand meets
    anything in ``box`` (the grasp set's frame): the grasp set's pruning rule
    (IV.4.1-IV.4.4).  ``mouth``: the box holds a hole's mouth under a gripped
    surface, and the rule is whether a finger, thickened towards the surface by
    the clearance and MOUTH_DEPTH, lies over it.  The boxes are closed; the
    caller removes their interiors, so a grasp that only touches stays legal."""
    if box.is_empty:
        return []
    f = hand
    lo, hi = box.lo, box.hi
    if gset.kind is GraspKind.LGSET:
        if volume == WRIST:
            b = Box.from_bounds((lo[0] - f.wy / 2, lo[1] - f.fz - f.wz), (hi[0] + f.wy / 2, hi[1] - f.fz))
        else:
            b = Box.from_bounds((lo[0] - f.fy / 2, lo[1] - f.fz), (hi[0] + f.fy / 2, hi[1]))
        return [b] if not b.intersection(bounds).is_empty else []
    return _polar_rule(gset, volume, box, hand, bounds, mouth)


def _angle_cells(a_lo: float, a_hi: float) -> np.ndarray:
    n = max(1, int(math.ceil((a_hi - a_lo) / TWO_PI * POLAR_CELLS)))
    return np.linspace(a_lo, a_hi, n + 1)


def _slab_extent(box: AlignedBox, thetas: np.ndarray, vlo: float, vhi: float, eps: np.ndarray):
    """For the box's footprint (its x-y rectangle) seen from a hand at each angle
    of ``thetas`` -- u along the approach cos, sin; v across it -- whether the
    footprint reaches the slab ``vlo - eps <= v <= vhi + eps``, and the range of
    u over the part of it in the slab.  Exact for the rectangle."""
    x0, y0 = box.lo[0], box.lo[1]
    x1, y1 = box.hi[0], box.hi[1]
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    c, s = np.cos(thetas), np.sin(thetas)
    cu = corners[:, 0][None, :] * c[:, None] + corners[:, 1][None, :] * s[:, None]
    cv = -corners[:, 0][None, :] * s[:, None] + corners[:, 1][None, :] * c[:, None]
    lo_v = (vlo - eps)[:, None]
    hi_v = (vhi + eps)[:, None]
    inside = (cv >= lo_v) & (cv <= hi_v)
    big = np.inf
    umin = np.where(inside, cu, big).min(axis=1)
    umax = np.where(inside, cu, -big).max(axis=1)
    nu, nv = np.roll(cu, -1, axis=1), np.roll(cv, -1, axis=1)
    dv = nv - cv
    safe = np.where(np.abs(dv) > 0.0, dv, 1.0)
    for line in (lo_v, hi_v):
        t = (line - cv) / safe
        ok = (np.abs(dv) > 0.0) & (t >= 0.0) & (t <= 1.0)
        u = cu + t * (nu - cu)
        umin = np.minimum(umin, np.where(ok, u, big).min(axis=1))
        umax = np.maximum(umax, np.where(ok, u, -big).max(axis=1))
    return umin <= umax, umin, umax


def _angles_where(edges: np.ndarray, hit: np.ndarray) -> list[tuple[float, float]]:
    return [(float(edges[i]), float(edges[j])) for i, j in _runs(hit)]


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [i, j) of the runs of True."""
    out = []
    i, n = 0, len(flags)
    while i < n:
        if flags[i]:
            j = i
            while j < n and flags[j]:
                j += 1
            out.append((i, j))
            i = j
        else:
            i += 1
    return out


def _polar_rule(gset: GraspSet, volume: str, box: AlignedBox, hand: HandGeometry, bounds: Box, mouth: bool) -> list[Box]:
    """The polar grasp sets' rules, tested at every cell of POLAR_CELLS a turn.

    The thesis characterizes an obstacle by the ranges of radius and angle of
    its vertices about the axis (figs. 4.8, 4.13) and removes, over its angle
    range widened by the hand's width, what lies inside its largest radius.
    That loses the link between radius and angle: a flat obstacle tangent to
    the cylinder (the table under a lying one) then seems to wrap round it.
    Here the box's footprint in the plane across the axis is taken as it is,
    seen from the hand at each cell of angles, the hand's band dilated by the
    arc the footprint's farthest point sweeps over a cell; so the angles
    ruled out contain the exact ones and exceed them by at most a cell.
    """
    f = hand
    g2 = f.opening / 2.0
    k = gset.kind
    ai = gset.angle_axis
    a_lo, a_hi = bounds.intervals[ai].lo, bounds.intervals[ai].hi
    edges = _angle_cells(a_lo, a_hi)
    mid = 0.5 * (edges[:-1] + edges[1:])
    half = 0.5 * (edges[1:] - edges[:-1])
    rho = float(np.max(np.hypot(box.corners()[:, 0], box.corners()[:, 1])))
    eps = rho * half
    h0, h1 = box.lo[2], box.hi[2]
    thick = g2 - f.clearance - MOUTH_DEPTH  # a finger thickened towards the surface

    def band(u_lo: float, u_hi: float, v_lo: float, v_hi: float, turn: float = 0.0) -> np.ndarray:
        reach, umin, umax = _slab_extent(box, mid + turn, v_lo, v_hi, eps)
        return reach & (umax >= u_lo - eps) & (umin <= u_hi + eps)

    if k is GraspKind.PGSET1:  # (theta, z): FINGER-2 along the angle, FINGER-1 opposite
        if volume == WRIST:
            # The wrist's rectangle turning about the axis (figs. 4.10-4.12):
            # what reaches into its inscribed circle meets it at every angle
            # (rise over it); what lies beyond, only at the angles at which the
            # wrist's outer edges reach it (turn, or rise).
            hit = band(-f.wx / 2, f.wx / 2, -f.wy / 2, f.wy / 2)
            return _boxes(gset, _angles_where(edges, hit), (h0 - f.fz - f.wz, h1 - f.fz), bounds)
        inner = thick if mouth else g2
        hit = band(inner, g2 + f.fx, -f.fy / 2, f.fy / 2) | band(-g2 - f.fx, -inner, -f.fy / 2, f.fy / 2)
        return _boxes(gset, _angles_where(edges, hit), (h0 - f.fz, h1), bounds)

    if k is GraspKind.PGSET2:  # (r, theta): radial approach; the tips at r
        lateral = f.wy / 2 if volume == WRIST else f.fy / 2
        below = f.fz + f.wz if volume == WRIST else f.fz
        lift = f.fz if volume == WRIST else 0.0
        reach, umin, umax = _slab_extent(box, mid, -lateral, lateral, eps)
        out: list[Box] = []
        for i, j in _runs(reach):
            for a in range(i, j, PGSET2_RUN_CELLS):
                b = min(a + PGSET2_RUN_CELLS, j)
                r_lo = float((umin[a:b] - eps[a:b]).min()) - below
                r_hi = float((umax[a:b] + eps[a:b]).max()) - lift
                out += _boxes(gset, [(float(edges[a]), float(edges[b]))], (r_lo, r_hi), bounds)
        return out

    # PGSET[3], (theta, z): radial approach, the squeeze across it
    d0 = gset.tip_depth
    if mouth:
        hit = band(d0, d0 + f.fz, thick, g2 + f.fx) | band(d0, d0 + f.fz, -g2 - f.fx, -thick)
        return _boxes(gset, _angles_where(edges, hit), (h0 - f.fy / 2, h1 + f.fy / 2), bounds)
    if volume == WRIST:
        hit = band(d0 + f.fz, d0 + f.fz + f.wz, -f.wx / 2, f.wx / 2)
        return _boxes(gset, _angles_where(edges, hit), (h0 - f.wy / 2, h1 + f.wy / 2), bounds)
    # Both ways (fig. 4.14): the fingers meet the obstacle if it reaches one of
    # their bands -- so it is avoided by turning them, as one solid, off it, or
    # by keeping it in the gap between them.
    hit = band(d0, d0 + f.fz, g2, g2 + f.fx) | band(d0, d0 + f.fz, -g2 - f.fx, -g2)
    return _boxes(gset, _angles_where(edges, hit), (h0 - f.fy / 2, h1 + f.fy / 2), bounds)


def mouth_rule(gset: GraspSet, piece: ConvexPolyhedron, hand: HandGeometry, bounds: Box) -> list[Box]:
    """The grasps that put a finger over a hole's mouth ``piece`` (gset frame)."""
    return rule(gset, FINGER_1, AlignedBox.of_points(piece.vertices), hand, bounds, mouth=True)


# --- mouths, reach, opening --------------------------------------------------------------


def mouths(gset: GraspSet, part) -> list[tuple[str, ConvexPolyhedron]]:
    """The mouths of ``part``'s holes on the surfaces ``gset``'s fingers grip, as
    convex pieces in the grasp set's frame (VII.2 (3)).

    A hole's part inside the gripped primitive (its true solid within
    CYLINDER_SAGITTA) is clipped to the slab of MOUTH_DEPTH under each gripped
    flat face, or, for a curved side, to each of MOUTH_SECTORS slabs under it.
    """
    obj = part.object(gset.primitive)
    solid = obj.primitive.fine_polyhedron().transformed(obj.frame)
    to_local = gset.frame.inverse()
    out: list[tuple[str, ConvexPolyhedron]] = []
    for hole in part.objects:
        if not hole.negative:
            continue
        inside = solid.intersect(hole.polyhedron())
        if inside.is_empty:
            continue
        local = inside.transformed(to_local)
        for piece in _near_contact(gset, local):
            if not piece.is_empty:
                out.append((hole.name, piece))
    return out


def _near_contact(gset: GraspSet, local: ConvexPolyhedron) -> list[ConvexPolyhedron]:
    flat = gset.kind in (GraspKind.LGSET, GraspKind.PGSET2)
    if flat:
        w = gset.width / 2.0 - MOUTH_DEPTH
        return [local.clip((0.0, 0.0, -1.0), -w), local.clip((0.0, 0.0, 1.0), -w)]
    r = gset.radius
    level = r * math.cos(math.pi / MOUTH_SECTORS) - MOUTH_DEPTH
    out = []
    for j in range(MOUTH_SECTORS):
        a = TWO_PI * j / MOUTH_SECTORS
        out.append(local.clip((-math.cos(a), -math.sin(a), 0.0), -level))
    return out


def reach_set(gset: GraspSet, gframe: Frame, reach, bounds: Box) -> BoxSet:
    """The parameters (within ``bounds``) whose hand origin lies in the ``reach``
    box ``((xmin, ymin, zmin), (xmax, ymax, zmax))``; ``gframe`` is the grasp
    set's frame in the world.  Sound: an inner approximation where the exact
    set is not a box (a tilted grasp set; the circle a polar set's origin runs
    on, cut into REACH_ANGLE_CELLS cells)."""
    lo = np.asarray(reach[0], dtype=float)
    hi = np.asarray(reach[1], dtype=float)
    t = gframe.translation
    ex, ey, ez = gframe.axis(0), gframe.axis(1), gframe.axis(2)
    k = gset.kind
    (p0, p1), (q0, q1) = ((iv.lo, iv.hi) for iv in bounds.intervals)
    if k is GraspKind.LGSET:
        return _polygon_boxes(_clip_polygon(np.array([[p0, q0], [p1, q0], [p1, q1], [p0, q1]]), ex, ey, lo - t, hi - t))
    if k is GraspKind.PGSET1:
        z = _linear_interval(ez, lo - t, hi - t, (q0, q1))
        return BoxSet.empty(2) if z is None else BoxSet.from_box(Box((Interval(p0, p1), Interval(*z))))
    boxes = []
    if k is GraspKind.PGSET2:
        a0, a1 = q0, q1
    else:
        a0, a1 = p0, p1
    edges = np.linspace(a0, a1, REACH_ANGLE_CELLS + 1)
    for c0, c1 in zip(edges[:-1], edges[1:]):
        ulo, uhi = _direction_range(ex, ey, c0, c1)
        if k is GraspKind.PGSET2:
            r = _radial_interval(ulo, uhi, lo - t, hi - t, (p0, p1))
            if r is not None:
                boxes.append(Box((Interval(*r), Interval(c0, c1))))
        else:
            d = gset.tip_depth
            off_lo = np.minimum(d * ulo, d * uhi)
            off_hi = np.maximum(d * ulo, d * uhi)
            z = _linear_interval(ez, lo - t - off_lo, hi - t - off_hi, (q0, q1))
            if z is not None:
                boxes.append(Box((Interval(c0, c1), Interval(*z))))
    return BoxSet.of(boxes, dim=2)


def _linear_interval(direction, lo, hi, within) -> tuple[float, float] | None:
    """{s in within : lo <= s * direction <= hi} per axis."""
    a, b = within
    for d, l, h in zip(direction, lo, hi):
        if abs(d) <= LENGTH_EPS:
            if l > LENGTH_EPS or h < -LENGTH_EPS:
                return None
            continue
        s0, s1 = sorted((l / d, h / d))
        a, b = max(a, s0), min(b, s1)
    return (a, b) if a <= b else None


def _direction_range(ex, ey, c0: float, c1: float) -> tuple[np.ndarray, np.ndarray]:
    """Per world axis, the range of cos(t) ex + sin(t) ey over t in [c0, c1]."""
    lo, hi = np.empty(3), np.empty(3)
    for i in range(3):
        amp = math.hypot(ex[i], ey[i])
        if amp == 0.0:
            lo[i] = hi[i] = 0.0
            continue
        phase = math.atan2(ey[i], ex[i])
        vals = [amp * math.cos(c - phase) for c in (c0, c1)]
        for extreme, val in ((phase, amp), (phase + math.pi, -amp)):
            if math.floor((c1 - extreme) / TWO_PI) * TWO_PI + extreme >= c0:
                vals.append(val)
        lo[i], hi[i] = min(vals), max(vals)
    return lo, hi


def _radial_interval(ulo, uhi, lo, hi, within) -> tuple[float, float] | None:
    """{r in within : lo <= r u <= hi for every u between ulo and uhi} per axis."""
    best = None
    for sign_range in ((max(within[0], 0.0), within[1]), (within[0], min(within[1], 0.0))):
        a, b = sign_range
        if a > b:
            continue
        for ul, uh, l, h in zip(ulo, uhi, lo, hi):
            for u in (ul, uh):
                if abs(u) <= LENGTH_EPS:
                    if l > LENGTH_EPS or h < -LENGTH_EPS:
                        a, b = 1.0, 0.0
                    continue
                s0, s1 = sorted((l / u, h / u))
                a, b = max(a, s0), min(b, s1)
        if a <= b:
            best = (a, b) if best is None else (min(best[0], a), max(best[1], b))
    return best


def _clip_polygon(poly: np.ndarray, ex, ey, lo, hi) -> np.ndarray:
    """The convex polygon ``poly`` in (p, q) clipped to lo <= p ex + q ey <= hi."""
    for d, l, h in zip(zip(ex, ey), lo, hi):
        n = np.array(d)
        for normal, offset in ((n, h), (-n, -l)):
            if len(poly) == 0:
                return poly
            s = poly @ normal - offset
            out = []
            m = len(poly)
            for i in range(m):
                a, b = poly[i], poly[(i + 1) % m]
                sa, sb = s[i], s[(i + 1) % m]
                if sa <= LENGTH_EPS:
                    out.append(a)
                if (sa < -LENGTH_EPS and sb > LENGTH_EPS) or (sa > LENGTH_EPS and sb < -LENGTH_EPS):
                    out.append(a + (sa / (sa - sb)) * (b - a))
            poly = np.array(out).reshape(-1, 2)
    return poly


def _polygon_boxes(poly: np.ndarray, strips: int = DISC_STRIPS) -> BoxSet:
    """Boxes inside a convex polygon: the polygon itself when it is an aligned
    rectangle, else a stair-step of ``strips`` strips (inner, so sound)."""
    if len(poly) < 3:
        return BoxSet.empty(2)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    x, y = poly[:, 0], poly[:, 1]
    area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
    box_area = float(np.prod(hi - lo))
    if box_area <= 0.0:
        return BoxSet.empty(2)
    if abs(box_area - area) <= RECTANGLE_AREA_REL_EPS * box_area:
        return BoxSet.from_box(Box.from_bounds(lo, hi))
    out = []
    edges = np.linspace(lo[1], hi[1], strips + 1)
    for y0, y1 in zip(edges[:-1], edges[1:]):
        spans = [_x_span(poly, yy) for yy in (y0, y1)]
        if any(s is None for s in spans):
            continue
        a = max(s[0] for s in spans)
        b = min(s[1] for s in spans)
        if a < b:
            out.append(Box.from_bounds((a, y0), (b, y1)))
    return BoxSet.of(out, dim=2)


def _x_span(poly: np.ndarray, y: float) -> tuple[float, float] | None:
    xs = []
    m = len(poly)
    for i in range(m):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % m]
        if min(y0, y1) - LENGTH_EPS <= y <= max(y0, y1) + LENGTH_EPS:
            if abs(y1 - y0) <= LENGTH_EPS:
                xs.extend([x0, x1])
            else:
                xs.append(x0 + (y - y0) / (y1 - y0) * (x1 - x0))
    return (min(xs), max(xs)) if xs else None


def opening_for(gset: GraspSet, manipulator: Manipulator, clearance: float, slack: float = 0.0) -> float | None:
    """The opening the hand approaches with: the width plus, on each side, the
    clearance and ``slack`` -- the grasped part's own displacement along the
    squeeze (:attr:`GripError.squeeze`), so that the open fingers miss the part
    wherever it really is (thesis V.1) -- at most MAX-OPENING (where the cap
    bites, the fingers may touch an uncertain part as they come down); None
    when the width itself exceeds it."""
    if gset.width > manipulator.max_opening + LENGTH_EPS:
        return None
    return min(gset.width + 2.0 * (clearance + slack), manipulator.max_opening)


# --- pruning ------------------------------------------------------------------------------


def _everything(bs: BoxSet) -> Box:
    return bs.bounds()


def _own_part(placed, primitive: str, pose: Frame) -> tuple[Solid, Solid]:
    """The gripped part as two solids: every piece but the gripped primitive's (what
    the fingers and wrist may meet), and the gripped primitive alone as a coarse
    outer solid (what only the wrist may meet; holes ignored, a cylinder its
    circumscribed OWN_CYLINDER_SIDES-gon: it contains the true solid)."""
    part = placed.part
    others = [(pc.source, pc.polyhedron.transformed(pose)) for pc in decompose(part).pieces if pc.source != primitive]
    obj = part.object(primitive)
    prim = obj.primitive
    if isinstance(prim, Cylinder):
        prim = Cylinder(prim.radius, prim.length, sides=OWN_CYLINDER_SIDES, negative=True)
    coarse = prim.polyhedron.transformed(pose @ obj.frame)
    return (Solid.from_polyhedra(part.name, others), Solid.from_polyhedra(part.name, [(primitive, coarse)]))


def _minus(before: BoxSet, forbidden: list[Box]) -> BoxSet:
    """``before`` minus the interior of the *union* of the ``forbidden`` boxes: a
    face two of them share lies inside their union and goes too (subtracting
    them one by one would keep it, :func:`lama.spatial.boxes.difference_all`)."""
    if not forbidden:
        return before
    return before.difference(BoxSet.of(forbidden, dim=2))


def _nothing_removed(forbidden: BoxSet, before: BoxSet) -> bool:
    """Whether ``forbidden`` (within ``before``) removes nothing: it is empty, or
    only touches a range of positive area (closed sets: touching stays legal)."""
    if forbidden.is_empty:
        return True
    return forbidden.measure() <= 0.0 < before.measure()


def motion_box(box: AlignedBox, gset_frame: Frame, start: Frame, end: Frame) -> AlignedBox:
    """Where, in the grasp set's frame, a box of obstacle (given in that frame at
    the motion's start) stands at some moment of the part's motion from
    ``start`` to ``end`` -- origin straight, turning uniformly about the
    vertical by ``phi`` (:class:`lama.spatial.swept.Motion` LINEAR): the grasps
    the obstacle rules out during the motion lie within a finger's reach of it.

    A world point ``q`` seen from the part at fraction ``s`` is
    ``R'(-s phi) (u - s d')``: ``u`` the point in the part's frame at the start,
    ``d'`` the displacement and ``R'`` the turn, both in that frame.  Over
    ``s`` in [0, 1] that lies in the box's translation hull along ``-d'``
    turned through [-phi, 0] about the part's origin
    (:func:`lama.spatial.swept.rotation_cover`, which contains every turn): the
    result is the aligned bounds of that cover, conservative.
    """
    rv = Rotation.from_matrix(end.rotation @ start.rotation.T).as_rotvec()
    phi = float(np.linalg.norm(rv))
    corners = gset_frame.apply(box.corners())
    d = start.rotation.T @ (end.translation - start.translation)
    hull = translation_hull(hull_polyhedron(corners), -d)
    if phi <= DIRECTION_EPS:
        pieces = (hull,)
    else:
        pieces = rotation_cover(hull, np.zeros(3), start.rotation.T @ (rv / phi), -phi, 0.0)
    pts = gset_frame.inverse().apply(np.vstack([q.vertices for q in pieces]))
    return AlignedBox.of_points(pts)


def prune(
    gset: GraspSet,
    scene: GraspScene,
    part_pose: Frame | None = None,
    *,
    manipulator: Manipulator | None = None,
    options: GraspOptions = GraspOptions(),
    stage: str = "INITIAL",
    displacement=None,
    motion_end: Frame | None = None,
    own_rulings: Sequence[Ruling] | None = None,
    grip: GripError | None = None,
) -> Pruned:
    """``gset`` pruned in ``scene`` with its part at ``part_pose`` (thesis IV.4).

    ``part_pose`` defaults to the part's pose in the scene's world.  With a
    ``displacement`` (a world vector) the stage is the straight translation of
    the part in the hand from ``part_pose`` by it (IV.2); with ``motion_end`` the
    straight motion to that pose, turning the part uniformly about the vertical
    through its origin as its origin runs straight (:func:`motion_box`).  The
    scene should then leave the part out (it moves with the hand), and reach
    and mouths, which the stages at the ends decide, are not repeated.

    ``own_rulings``: the rulings another static stage found against the part itself
    (its other primitives, its holes).  The part is rigid and the grasp set
    moves with it, so their boxes in the grasp set's frame are the same at
    every pose: they are reused instead of intersected again.

    ``grip``: the grasped part's own uncertainty, which widens the opening
    (:func:`opening_for`); default :func:`grip_error` of the part at
    ``part_pose`` in the scene's world when ``options.uncertainty`` is on, else
    none.  An operation's stages share the one found at the initial position
    (the hand opens once, to pick the part up).  A scene built for another
    part in the hand (``scene.grasped``) is refused: it holds this part as an
    interaction volume.
    """
    if scene.grasped is not None and scene.grasped != gset.part:
        raise ValueError(f"expected a scene built for {gset.part} in the hand, got one for {scene.grasped}")
    world = scene.world
    manipulator = world.manipulator if manipulator is None else manipulator
    if part_pose is None:
        part_pose = world.placed(gset.part).pose
    before = gset.ranges
    if before.is_empty:
        return Pruned(gset, stage, before, before, before, ())
    bounds = _everything(before)
    clearance = options.clearance_for(manipulator)
    if grip is None:
        grip = grip_error(gset, world, part_pose) if options.uncertainty else GripError()
    opening = opening_for(gset, manipulator, clearance, grip.squeeze)
    if opening is None:
        ruling = Ruling(stage, MAX_OPENING, "HAND", "MAX-OPENING", "", None, before)
        empty = BoxSet.empty(2)
        return Pruned(gset.with_ranges(empty), stage, before, empty, empty, (ruling,))
    hand = HandGeometry.of(manipulator, opening, (opening - gset.width) / 2.0)
    gframe = part_pose @ gset.frame
    if motion_end is not None:
        displacement = motion_end.translation - part_pose.translation
    moving = displacement is not None
    turning = motion_end is not None and np.abs(motion_end.rotation - part_pose.rotation).max() > DIRECTION_EPS
    d_world = np.zeros(3) if not moving else np.asarray(displacement, dtype=float)
    d_local = gframe.rotation.T @ d_world
    # The rules' boxes reach well past the range, so that subtracting their union
    # removes the range's own boundary where it is forbidden (closed sets).
    margin = bounds.widths + 1.0
    if gset.angle_axis is not None:
        margin[gset.angle_axis] = 2.0 * TWO_PI / POLAR_CELLS
    wide = bounds.expand(margin)
    rulings: list[Ruling] = []
    finger_out: list[Box] = []
    wrist_out: list[Box] = []
    queries = tests = 0
    index = scene.index
    reuse = own_rulings is not None and not moving
    own = None if moving or reuse or gset.part not in index else _own_part(world.placed(gset.part), gset.primitive, part_pose)
    if reuse:
        for r in own_rulings:
            ruled = rule(gset, r.volume if r.reason == COLLISION else FINGER_1, r.box, hand, wide, mouth=r.reason == HOLE_MOUTH)
            forbidden = BoxSet.of(ruled, dim=2).intersection(before)
            if _nothing_removed(forbidden, before):
                continue
            rulings.append(Ruling(stage, r.reason, r.volume, r.obstacle, r.primitive, r.box, forbidden))
            (wrist_out if r.volume == WRIST else finger_out).extend(ruled)
    for name, pieces in swept_volumes(gset, hand, bounds).items():
        world_pieces = tuple(p.transformed(gframe) for p in pieces)
        if turning:
            world_pieces = sweep_all(tuple(p.transformed(gset.frame) for p in pieces), part_pose, motion_end, Motion.LINEAR)
        elif moving:
            world_pieces = translation_hull_all(world_pieces, d_world)
        volume = Solid.from_polyhedra(f"HAND {name}", [(name, p) for p in world_pieces])
        queries += 1
        for other in index.candidates(volume):
            if reuse and other == gset.part:
                continue
            tests += 1
            if own is not None and other == gset.part:
                hits = intersect(volume, own[0], gframe)
                if name == WRIST:
                    hits += intersect(volume, own[1], gframe)
            else:
                hits = intersect(volume, index.solid(other), gframe)
            for hit in hits:
                box = hit.box
                if turning:
                    box = motion_box(box, gset.frame, part_pose, motion_end)
                elif moving:
                    box = AlignedBox.of_points(np.vstack([box.corners(), box.corners() - d_local]))
                ruled = rule(gset, name, box, hand, wide)
                forbidden = BoxSet.of(ruled, dim=2).intersection(before)
                if _nothing_removed(forbidden, before):
                    continue
                rulings.append(Ruling(stage, COLLISION, name, hit.solid_b, hit.label_b, box, forbidden))
                (wrist_out if name == WRIST else finger_out).extend(ruled)
    if not moving and not reuse and options.holes:
        part = world.placed(gset.part).part
        for hole, piece in mouths(gset, part):
            ruled = mouth_rule(gset, piece, hand, wide)
            forbidden = BoxSet.of(ruled, dim=2).intersection(before)
            if not _nothing_removed(forbidden, before):
                rulings.append(Ruling(stage, HOLE_MOUTH, "FINGERS", gset.part, hole, AlignedBox.of_points(piece.vertices), forbidden))
                finger_out.extend(ruled)
    finger_legal = _minus(before, finger_out)
    wrist_legal = _minus(before, wrist_out)
    if not moving and options.reach:
        reach = (world if manipulator is world.manipulator else replace(world, manipulator=manipulator)).reach_box()
        reachable = reach_set(gset, gframe, reach, bounds)
        unreachable = before.difference(reachable)
        if not _nothing_removed(unreachable, before):
            rulings.append(Ruling(stage, REACH, "HAND", "REACH", "", None, unreachable))
            finger_legal = finger_legal.intersection(reachable)
            wrist_legal = wrist_legal.intersection(reachable)
    legal = finger_legal.intersection(wrist_legal)
    return Pruned(gset.with_ranges(legal), stage, before, finger_legal, wrist_legal, tuple(rulings), queries, tests)


def not_accessible(gset: GraspSet, reason: str, stage: str = "INITIAL") -> Pruned:
    """A grasp set the manipulator cannot reach at all (IV.5), as a pruned value
    whose whole range is ruled out with the reason."""
    before = gset.ranges
    empty = BoxSet.empty(2)
    ruling = Ruling(stage, NOT_ACCESSIBLE, "HAND", reason, "", None, before)
    return Pruned(gset.with_ranges(empty), stage, before, empty, empty, (ruling,))


__all__ = [
    "COLLISION",
    "FINGERS",
    "FINGER_1",
    "FINGER_2",
    "GraspOptions",
    "GraspScene",
    "GripError",
    "HOLE_MOUTH",
    "HandGeometry",
    "MAX_OPENING",
    "NOT_ACCESSIBLE",
    "PoseUncertainty",
    "Pruned",
    "REACH",
    "Ruling",
    "WRIST",
    "grip_error",
    "interaction_solid",
    "mouth_rule",
    "mouths",
    "not_accessible",
    "opening_for",
    "pose_uncertainty",
    "prune",
    "reach_set",
    "rule",
    "swept_volumes",
]
