"""Building the world from the cell: poses given, poses found (thesis III.3.2, III.4, III.5).

:func:`build_world` places the fixtures, then every part placed by pose, then
solves each ``(PLACE part SUCH-THAT relation... (NEAR x y))`` in the order
written, against everything placed before it, and finally rejects any initial
state in which two solids overlap (naming both and the overlap).

Solving a placement: FINDSPACE (III.3.2) over the ranges of legal poses that
every relation compiles to (III.4, III.5; :mod:`lama.constraints.ranges`), with
orientations as appendix 2 proposes.  ``docs/placement.md`` is the user's page.

1. The *support* relation is the AGAINST that puts a face or the curved side of
   the part on an upward face of something already placed (the table, an
   obstacle's top).  It fixes the part's orientation up to a rotation theta
   about the vertical, and its height.  A top-level AND is read as its terms.
2. Every relation (the support included) becomes a *term*: a range of legal
   poses from :func:`lama.constraints.ranges.compile_relation` (AND, OR, NOT,
   ALIGNED, FACING, FITS-IN, BETWEEN, a second AGAINST, ALMOST ...); an order
   relation between two whole solids is bounded exactly at each theta by the
   part's own extents there (the ranges' bound holds for any orientation, so
   is looser); a CONTACT with a solid beside the part makes the part touch it
   (the search takes only points on that solid's grown boundary); a
   FREE-TO-MOVE or FREE-TO-ROTATE of the part is *swept*: the part's cover over
   the motion (:func:`_swept_cover`) replaces its footprint, against every
   solid the motion's heights span, so touching a solid the motion slides
   along or leaves is legal (III.4: "move over the range ... without causing a
   collision"); a relation that does not compile is checked on each candidate
   pose instead.
3. At each theta (:data:`ORIENTATION_STEPS` samples of a turn, and the turns at
   which a range's orientation holds exactly -- ALIGNED+ with a wall turned
   17 degrees holds at one theta only), each range is cut by the part's
   orientation there into convex polygons of the part origin's legal positions
   on the table's plane; the terms' polygons are intersected; FINDSPACE
   (:func:`lama.spatial.findspace_rotated.nearest_free_point`) gives the free
   position nearest NEAR within each (exact: configuration-space obstacles from
   the footprints).  The support rule (:data:`SUPPORT_RULES`) adds one polygon.
4. The answer is the legal pose nearest to NEAR (the support face's centre when
   NEAR is absent); :func:`build_world` then checks every relation on it
   exactly, and the cell free of collision with the exact intersection test.

One model of a cylinder.  Footprints (the part's and every obstacle's) are the
projections of the pieces :class:`lama.spatial.intersection.Solid` gives the
overlap check: a positive cylinder kept whole is the polygon *circumscribing*
its circle (``Piece.outer``), so a part placed touching a cylinder is at most a
sagitta (1 um) from the true cylinder the overlap check uses, and never in it;
heights come from the true solids' bounds, so a cylinder on its side still
rests on the table.

Failure carries its evidence: :class:`NoPlacement` names the support, the
region, the obstacles that filled it and, where the ranges themselves met
nothing, the relations whose ranges did, with their boxes.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from lama.constraints.evaluate import evaluate, motion_of, relation_text
from lama.constraints.ranges import RangeSet, compile_relation
from lama.constraints.relations import MOTION_RELATIONS, ORDER_RELATIONS, WEAK_RELATIONS, Ref, Relation
from lama.errors import LamaModelError, LamaPlanningError
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame, rot_z, rotation_between
from lama.geometry.parts import Part, resolve
from lama.geometry.primitives import CurvedSide, Face
from lama.constraints.cellspec import CellSpec, PlaceSpec
from lama.constraints.start_state import check_start_state
from lama.spatial.boxes import Box, Interval
from lama.spatial.findspace_rotated import convex_hull_2d, nearest_free_point
from lama.spatial.intersection import IntersectionIndex, Solid
from lama.spatial.world import Placed, World
from lama.tolerances import (DIRECTION_EPS, LENGTH_EPS, OVERLAP_EPS, RELATION_ANGLE_EPS, RELATION_LENGTH_EPS,
                             ROUNDING_LENGTH)
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION

#: Orientations about the vertical tried for a part placed by SUCH-THAT (besides
#: the turns at which a range's orientation holds exactly).
ORIENTATION_STEPS = 72

#: The support rules (``PlacementOptions.support``): what PLACE asks of the
#: support besides the AGAINST itself, whose faces need only overlap (III.4 (1)).
SUPPORT_OVERLAP = "overlap"
SUPPORT_CENTRE = "centre"
SUPPORT_WITHIN = "within"
SUPPORT_RULES = {
    SUPPORT_OVERLAP: "the AGAINST alone: the faces coplanar, opposed and overlapping (thesis III.4 (1))",
    SUPPORT_CENTRE: "the AGAINST, and the part's centre of mass over the support face, so it is carried",
    SUPPORT_WITHIN: "the AGAINST, and the part's footprint within the support face's aligned bounds",
}
#: The rule PLACE uses unless told otherwise.
DEFAULT_SUPPORT = SUPPORT_CENTRE

#: Sides of the polygon inscribed in a round support face for the centre rule.
_DISC_SIDES = 64
#: Most combinations of the terms' polygons (one per term) searched at one theta.
_MAX_COMBINATIONS = 256

#: Relation kinds whose compiled range is an inner approximation (DESIGN 10),
#: where the range does not say so itself.
_INNER_KINDS = frozenset(("AGAINST", "FITS-IN", "PARTLY", "OVERLAPS", "NOT") + tuple(ORDER_RELATIONS)
                         + tuple(WEAK_RELATIONS))


@dataclass(frozen=True)
class PlacementOptions:
    """How PLACE ... SUCH-THAT is solved: ``support`` names a rule of
    :data:`SUPPORT_RULES` (``docs/placement.md``)."""

    support: str = DEFAULT_SUPPORT

    def __post_init__(self):
        if self.support not in SUPPORT_RULES:
            raise LamaModelError(f"expected a support rule of {', '.join(SUPPORT_RULES)}, found {self.support!r}")


class NoPlacement(LamaPlanningError):
    """No legal pose: ``evidence`` says which support, region and obstacles.

    ``relations`` lists ``(relation text, box)`` for the relations whose ranges
    met nothing together (``box``: the part origin's legal positions under that
    relation alone, ``((xlo, ylo), (xhi, yhi))`` in metres, over every theta
    tried; None where the range allows no orientation of the support)."""

    def __init__(self, message: str, part: str, support: str, region, obstacles: tuple[str, ...], span=None,
                 relations: tuple = ()):
        super().__init__(message)
        self.part = part
        self.support = support
        self.region = region
        self.obstacles = obstacles
        self.span = span
        self.relations = tuple(relations)


class InitialCollision(LamaModelError):
    """Two solids of the initial cell overlap: ``pairs`` lists (a, b, depth, box)."""

    def __init__(self, message: str, span=None, pairs=()):
        super().__init__(message, span)
        self.pairs = tuple(pairs)


@dataclass(frozen=True)
class Support:
    """How a part rests: its orientation before theta, height of its origin, the face under it."""

    base_rotation: np.ndarray
    height: float
    face: Face
    owner: str
    relation: Relation


def _flatten(relations) -> list[Relation]:
    """The SUCH-THAT relations with every top-level AND read as its terms."""
    out: list[Relation] = []
    for rel in relations:
        if rel.kind == "AND":
            out.extend(_flatten(a for a in rel.args if isinstance(a, Relation)))
        else:
            out.append(rel)
    return out


def _support(world: World, spec: PlaceSpec, terms=None) -> Support:
    for rel in (terms if terms is not None else _flatten(spec.such_that)):
        if rel.kind != "AGAINST":
            continue
        a, b = rel.args
        if not (isinstance(a, Ref) and isinstance(b, Ref)):
            continue
        mine, theirs = (a, b) if a.path[0] == spec.part else (b, a) if b.path[0] == spec.part else (None, None)
        if mine is None:
            continue
        try:
            face = world.world_feature(theirs.path)
        except LamaModelError as e:
            raise e.located(theirs.span) from None
        if not isinstance(face, Face) or face.normal[2] < 1.0 - DIRECTION_EPS:
            continue
        part = world.parts[spec.part].part
        try:
            local = resolve(part, mine.path[1:])
        except LamaModelError as e:
            raise e.located(mine.span) from None
        feat = local.feature
        top = float(face.center[2])
        if isinstance(feat, Face):
            rot = rotation_between(feat.normal, (0.0, 0.0, -1.0))
            height = top - float((rot @ feat.center)[2])
        elif isinstance(feat, CurvedSide):
            rot = rotation_between(feat.axis, (1.0, 0.0, 0.0))
            height = top + feat.radius - float((rot @ feat.frame.translation)[2])
        else:
            raise LamaModelError(f"expected a face or SIDE of {spec.part} to rest on {theirs}, found {mine}", mine.span)
        return Support(rot, height, face, theirs.path[0], rel)
    raise LamaModelError(
        f"expected an AGAINST relation that puts a face or the SIDE of {spec.part} on an upward face "
        "(such as [TABLE TOP]) among its SUCH-THAT relations",
        spec.span,
    )


def _region(support: Support) -> Box:
    f = support.face
    if f.radius > 0:
        hu = hv = f.radius / math.sqrt(2.0)
    else:
        # The face's extent along the world axes (the face frame's z is up).
        r = f.frame.rotation
        hu = abs(r[0, 0]) * f.half_extent[0] + abs(r[0, 1]) * f.half_extent[1]
        hv = abs(r[1, 0]) * f.half_extent[0] + abs(r[1, 1]) * f.half_extent[1]
    c = f.center
    return Box((Interval(c[0] - hu, c[0] + hu), Interval(c[1] - hv, c[1] + hv)))


def _face_polygon(face: Face) -> np.ndarray:
    """The support face's outline in the table's plane (a disc's inscribed polygon)."""
    if face.radius > 0:
        t = 2.0 * math.pi * np.arange(_DISC_SIDES) / _DISC_SIDES
        local = np.column_stack([face.radius * np.cos(t), face.radius * np.sin(t), np.zeros_like(t)])
    else:
        hu, hv = face.half_extent
        local = np.array([[-hu, -hv, 0.0], [hu, -hv, 0.0], [hu, hv, 0.0], [-hu, hv, 0.0]])
    return convex_hull_2d(face.frame.apply(local)[:, :2])


# --- convex polygons of legal origins ---------------------------------------------------


def _clip(ring: list, a: float, b: float, c: float) -> list:
    """The part of a convex CCW ring with ``a x + b y <= c`` (Sutherland-Hodgman)."""
    out = []
    n = len(ring)
    for i in range(n):
        p, q = ring[i], ring[(i + 1) % n]
        fp = a * p[0] + b * p[1] - c
        fq = a * q[0] + b * q[1] - c
        if fp <= 0.0:
            out.append(p)
        if (fp < 0.0 < fq) or (fq < 0.0 < fp):
            t = fp / (fp - fq)
            out.append((p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])))
    # Drop repeated points (a clip through a vertex gives it twice).
    clean = []
    for p in out:
        if not clean or abs(p[0] - clean[-1][0]) > ROUNDING_LENGTH * 1e-2 or abs(p[1] - clean[-1][1]) > ROUNDING_LENGTH * 1e-2:
            clean.append(p)
    if len(clean) > 1 and abs(clean[0][0] - clean[-1][0]) <= ROUNDING_LENGTH * 1e-2 \
            and abs(clean[0][1] - clean[-1][1]) <= ROUNDING_LENGTH * 1e-2:
        clean.pop()
    return clean


def _square(lo, hi) -> list:
    return [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])]


def _slab(ring: list, p0: np.ndarray, m: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list | None:
    """``ring`` cut to the origins ``(x, y)`` with ``lo <= p0 + m (x, y) <= hi``;
    a pinned coordinate keeps a band ``ROUNDING_LENGTH`` wide about its line."""
    for k in range(len(p0)):
        row = m[k]
        norm = math.hypot(row[0], row[1])
        if norm < DIRECTION_EPS:
            if not (lo[k] - LENGTH_EPS <= p0[k] <= hi[k] + LENGTH_EPS):
                return None
            continue
        a, b = row[0] / norm, row[1] / norm
        ring = _clip(ring, a, b, (hi[k] - p0[k]) / norm + ROUNDING_LENGTH)
        if len(ring) < 3:
            return None
        ring = _clip(ring, -a, -b, -(lo[k] - p0[k]) / norm + ROUNDING_LENGTH)
        if len(ring) < 3:
            return None
    return ring


def _meet(a: list, b: list) -> list | None:
    """Two convex CCW rings' common part."""
    out = a
    n = len(b)
    for i in range(n):
        p, q = b[i], b[(i + 1) % n]
        ex, ey = q[0] - p[0], q[1] - p[1]
        norm = math.hypot(ex, ey)
        if norm == 0.0:
            continue
        nx, ny = ey / norm, -ex / norm  # outward for CCW
        out = _clip(out, nx, ny, nx * p[0] + ny * p[1] + ROUNDING_LENGTH * 1e-2)
        if len(out) < 3:
            return None
    return out


def _ring_box(rings) -> tuple | None:
    pts = [p for r in rings for p in r]
    if not pts:
        return None
    a = np.array(pts)
    return (tuple(a.min(axis=0)), tuple(a.max(axis=0)))


def _angle_ok(angles, theta: float) -> bool:
    for iv in angles:
        for t in (theta, theta + 2.0 * math.pi, theta - 2.0 * math.pi):
            if iv.lo - RELATION_ANGLE_EPS <= t <= iv.hi + RELATION_ANGLE_EPS:
                return True
    return False


# --- terms -----------------------------------------------------------------------------


@dataclass
class _Term:
    """One SUCH-THAT relation as the search uses it (module docstring, step 2)."""

    relation: Relation
    role: str  # "range", "order", "contact", "swept" or "checked"
    ranges: RangeSet | None = None
    other: str | None = None  # order / contact: the other solid
    note: str = ""
    support: bool = False
    boxes: list = field(default_factory=list)  # legal-origin boxes met, over every theta
    cache: list | None = None  # the ranges' inverse frames (_range_rings)

    @property
    def inner(self) -> bool:
        if self.role != "range":
            return False
        flags = [getattr(r, "inner", None) for r in self.ranges.ranges]
        if flags and all(f is not None for f in flags):
            return any(flags)
        return _has_inner_kind(self.relation)

    @property
    def reasons(self) -> tuple[str, ...]:
        if self.role != "range":
            return ()
        return tuple(dict.fromkeys(getattr(r, "reason", "") for r in self.ranges.ranges
                                   if getattr(r, "inner", False) and getattr(r, "reason", "")))


def _has_inner_kind(rel: Relation) -> bool:
    if rel.kind in _INNER_KINDS:
        return True
    return any(_has_inner_kind(a) for a in rel.args if isinstance(a, Relation))


def _whole(ref) -> bool:
    return isinstance(ref, Ref) and len(ref.path) == 1


def _term(rel: Relation, world: World, part: str) -> _Term:
    kind = rel.kind
    if (kind in ORDER_RELATIONS or kind in WEAK_RELATIONS) and all(_whole(a) for a in rel.args):
        a, b = rel.args
        if (a.path[0] == part) != (b.path[0] == part):
            return _Term(rel, "order", other=b.path[0] if a.path[0] == part else a.path[0])
    if kind == "CONTACT":
        names = [a.path[0] for a in rel.args if isinstance(a, Ref)]
        if len(names) == 2 and (names[0] == part) != (names[1] == part):
            return _Term(rel, "contact", other=names[1] if names[0] == part else names[0])
    if kind in MOTION_RELATIONS and isinstance(rel.args[0], Ref) and rel.args[0].path[0] == part:
        about = rel.args[1] if len(rel.args) > 1 else None
        if kind == "FREE-TO-ROTATE" and isinstance(about, Ref) and about.path[0] != part:
            return _Term(rel, "checked", note=f"a turn about {about.path[0]}'s axis is not swept (its axis does not "
                                              "move with the part); checked on each candidate pose")
        return _Term(rel, "swept")
    try:
        ranges = compile_relation(rel, world, part)
    except LamaModelError as e:
        return _Term(rel, "checked", note=e.message if hasattr(e, "message") else str(e))
    return _Term(rel, "range", ranges=ranges)


def _critical_thetas(term: _Term, base_rotation: np.ndarray) -> list[float]:
    """The turns theta at which the term's ranges hold their orientation exactly
    (a horizontal constraint normal pins theta; a vertical one, the ends of the
    range's angle set)."""
    out = []
    if term.role != "range":
        return out
    for r in term.ranges.ranges:
        if r.free or r.spin or r.is_empty:
            continue
        v = base_rotation @ r.local.rotation.T @ np.array([0.0, 0.0, 1.0])
        w = r.base.rotation @ np.array([0.0, 0.0, 1.0])
        if math.hypot(v[0], v[1]) < DIRECTION_EPS:
            _, t0, _ = r.parameters(Frame(base_rotation, None, check=False))
            for iv in r.angles:
                out.extend([iv.lo - t0, iv.hi - t0, 0.5 * (iv.lo + iv.hi) - t0])
        elif math.hypot(w[0], w[1]) > DIRECTION_EPS:
            out.append(math.atan2(w[1], w[0]) - math.atan2(v[1], v[0]))
    return [t % (2.0 * math.pi) for t in out]


def _range_rings(term: _Term, rotation: np.ndarray, height: float, frame_box: list) -> list:
    """The convex polygons of the part origin's legal (x, y) under a range term
    at one orientation (empty: none)."""
    out = []
    if term.cache is None:
        # Each range's inverse frames, once (PoseRange.parameters, unrolled).
        term.cache = [(r, r.base.rotation.T, r.base.rotation.T @ r.base.translation, r.local.rotation.T,
                       -(r.local.rotation.T @ r.local.translation)) for r in term.ranges.ranges if not r.is_empty]
    t0 = np.array([0.0, 0.0, height])
    for r, bt, bo, lt, lo in term.cache:
        # m = base^-1 @ pose0 @ local^-1
        rot = bt @ rotation @ lt
        p0 = bt @ (rotation @ lo + t0) - bo
        if not r.free:
            if r.spin:
                tilt = abs(math.asin(max(-1.0, min(1.0, float(rot[2, 0])))))
                theta = math.atan2(rot[1, 0], rot[0, 0]) % (2.0 * math.pi)
            else:
                tilt = math.acos(max(-1.0, min(1.0, float(rot[2, 2]))))
                theta = math.atan2(rot[1, 0] - rot[0, 1], rot[0, 0] + rot[1, 1]) % (2.0 * math.pi)
            if tilt > r.tilt + RELATION_ANGLE_EPS or not _angle_ok(r.angles, theta):
                continue
        m = bt[:, :2]
        for box in r.positions.boxes:
            ring = _slab(frame_box, p0, m, np.asarray(box.lo), np.asarray(box.hi))
            if ring is not None:
                out.append(ring)
    return out


def _order_ring(term: _Term, world: World, lo: np.ndarray, hi: np.ndarray, frame_box: list) -> list:
    """An order relation between whole solids at one orientation (III.4 (10)-(11)):
    the part's extents about its origin there, ``lo``/``hi`` (z absolute), bound
    the origin exactly."""
    rel = term.relation
    a, b = rel.args
    axis, sense = ORDER_RELATIONS.get(rel.kind) or WEAK_RELATIONS[rel.kind]
    strong = rel.kind in ORDER_RELATIONS
    other = world.placed(term.other)
    ob = other.part.bounds(other.pose)
    mine_first = a.path[0] != term.other
    lo_b = [-math.inf, -math.inf, -math.inf]
    hi_b = [math.inf, math.inf, math.inf]
    if mine_first:
        if sense < 0:  # my max (strong) or my min (weak) <= their min
            hi_b[axis] = ob[0][axis] - (hi[axis] if strong else lo[axis])
        else:
            lo_b[axis] = ob[1][axis] - (lo[axis] if strong else hi[axis])
    else:
        if sense < 0:  # their max (strong) / min (weak) <= my min
            lo_b[axis] = (ob[1][axis] if strong else ob[0][axis]) - lo[axis]
        else:
            hi_b[axis] = (ob[0][axis] if strong else ob[1][axis]) - hi[axis]
    if axis == 2:
        # The height is fixed by the support: the relation holds at this theta or not.
        return [frame_box] if lo_b[2] <= RELATION_LENGTH_EPS and hi_b[2] >= -RELATION_LENGTH_EPS else []
    ring = _slab(frame_box, np.zeros(2), np.eye(2), np.array(lo_b[:2]), np.array(hi_b[:2]))
    return [ring] if ring is not None else []


#: How far (metres) the search's square reaches beyond every solid and NEAR: a
#: bound on where a part may go, far beyond any cell's parts.
_FRAME_MARGIN = 1.0


@dataclass(frozen=True)
class _Candidate:
    distance: float
    theta: float
    point: np.ndarray
    rotation: np.ndarray


def _centre_of_mass(part: Part) -> np.ndarray:
    pieces = decompose(part).pieces
    vols = np.array([p.volume() for p in pieces])
    cents = np.array([p.polyhedron.centroid() for p in pieces])
    return (cents * vols[:, None]).sum(axis=0) / vols.sum()


#: Most turns at which a FREE-TO-ROTATE's motion is sampled to cover it
#: (:func:`_swept_cover`); fewer where the cover's excess stays within
#: RELATION_LENGTH_EPS.
SWEEP_TURNS = 64
#: Fewest sides of the polygon circumscribing the disc a full turn about a
#: vertical axis sweeps (more where it would stand over RELATION_LENGTH_EPS
#: outside the circle).
_SWEEP_DISC_SIDES = 64


def _hull_points(pts: np.ndarray) -> np.ndarray:
    """The vertices of the 3-D convex hull of ``pts`` (all of them when flat)."""
    try:
        return pts[ConvexHull(pts).vertices]
    except (QhullError, ValueError):
        return pts


def _on_axis(cyl, point: np.ndarray, direction: np.ndarray) -> bool:
    """Whether a true cylinder's axis is the line through ``point`` along
    ``direction`` (so a turn about it leaves the cylinder where it is)."""
    axis = cyl.frame.axis(2)
    if np.linalg.norm(np.cross(axis, direction)) > DIRECTION_EPS:
        return False
    off = cyl.frame.translation - point
    return float(np.linalg.norm(off - (off @ direction) * direction)) <= LENGTH_EPS


def _swept_cover(pieces, zlo: float, zhi: float, world: World, part: str, frame: Frame,
                 terms: list) -> tuple[np.ndarray, float, float]:
    """The footprint (a convex polygon, CCW) that holds the part (its convex
    ``pieces`` at ``frame``, their z from ``zlo`` to ``zhi``) over every motion
    of the swept terms (FREE-TO-MOVE, FREE-TO-ROTATE), and the z range the
    motions span.

    The motion is the one :func:`lama.constraints.evaluate.motion_of` gives
    the part at ``frame``; its axis moves with the part (a table axis through
    the part's origin, UP/DOWN, or a feature of the part; a direction of
    another part's is fixed, and for a translation only the direction
    matters), so the cover at origin (x, y) is this one shifted by (x, y).  A
    translation from ``lo`` to ``hi`` along d: the vertices at both ends (the
    part's hull swept is exactly their hull).  A turn: each piece's vertices
    at turns no more than 45 degrees and at most :data:`SWEEP_TURNS` steps
    ``delta`` apart, and the same pushed out from the axis by
    ``1 / cos(delta / 2)``, which bound every vertex's arc (a full turn about
    a vertical axis: the polygon circumscribing the circle of the farthest
    vertex); a true cylinder turned about its own axis stays where it is."""
    moved = world.moved(part, frame)
    own = [(_hull_points(pc.outer.vertices), pc) for pc in pieces]
    cover = [np.vstack([v for v, _ in own])]
    zs = [zlo, zhi]
    for t in terms:
        m = motion_of(t.relation, moved)
        d = m.direction
        if not m.rotation:
            for end in (m.lo, m.hi):
                cover.append(cover[0] + end * d)
                zs.extend([zlo + end * d[2], zhi + end * d[2]])
            continue
        span = m.hi - m.lo
        vertical = abs(abs(float(d[2])) - 1.0) < DIRECTION_EPS
        for pts, pc in own:
            if pc.cylinder is not None and _on_axis(pc.cylinder, m.point, d):
                continue  # invariant: its own vertices and heights are already in
            rel = pts - m.point
            radial = rel - np.outer(rel @ d, d)
            r_max = float(np.linalg.norm(radial, axis=1).max())
            if vertical and span >= 2.0 * math.pi - RELATION_ANGLE_EPS:
                # Enough sides that the polygon stands within RELATION_LENGTH_EPS of the circle.
                k = max(_SWEEP_DISC_SIDES, math.ceil(math.pi / math.sqrt(2.0 * RELATION_LENGTH_EPS / max(r_max, LENGTH_EPS))))
                a = 2.0 * math.pi * np.arange(k) / k
                rr = r_max / math.cos(math.pi / k)
                cover.append(np.column_stack([m.point[0] + rr * np.cos(a), m.point[1] + rr * np.sin(a),
                                              np.full(k, m.point[2])]))
                continue
            want = math.sqrt(8.0 * RELATION_LENGTH_EPS / r_max) if r_max > LENGTH_EPS else span
            n = max(math.ceil(span / (math.pi / 4.0)), min(SWEEP_TURNS, math.ceil(span / max(want, DIRECTION_EPS))), 1)
            scale = 1.0 / math.cos(span / n / 2.0)
            mine = []
            for i in range(n + 1):
                turned = m.displacement(m.lo + span * i / n).apply(pts)
                rel_t = turned - m.point
                along_t = np.outer(rel_t @ d, d)
                mine.extend([turned, m.point + along_t + (rel_t - along_t) * scale])
            mine = np.vstack(mine)
            cover.append(mine)
            if not vertical:
                zs.extend([float(mine[:, 2].min()), float(mine[:, 2].max())])
    xy = np.vstack(cover)[:, :2]
    try:
        xy = xy[ConvexHull(xy).vertices]
    except (QhullError, ValueError):
        pass
    return convex_hull_2d(xy), min(zs), max(zs)


def _frame_box(world: World, part: str, near: np.ndarray, reach: float) -> list:
    lo = np.array(near, dtype=float)
    hi = np.array(near, dtype=float)
    for name, placed in world.placed_all().items():
        if name == part:
            continue
        b = placed.part.bounds(placed.pose)
        lo = np.minimum(lo, b[0][:2])
        hi = np.maximum(hi, b[1][:2])
    pad = reach + _FRAME_MARGIN
    return _square(lo - pad, hi + pad)


def _feasible(per_theta: list, chosen) -> bool:
    """Whether the terms ``chosen`` (indices) have a common legal origin at some theta."""
    for rings in per_theta:
        lists = [rings[i] for i in chosen if i in rings]
        if any(not r for r in lists):
            continue
        for combo in itertools.islice(itertools.product(*lists), _MAX_COMBINATIONS):
            ring = combo[0] if combo else [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]
            for r in combo[1:]:
                ring = _meet(ring, r)
                if ring is None:
                    break
            if ring is not None:
                return True
    return False


def _box_text(box, unit: str, frame: list, owner: str = "the support") -> str:
    if box is None:
        return f"no pose resting on {owner} at any turn"
    k = 1.0 / LENGTH_UNITS[unit]
    u = UNIT_ABBREVIATION[unit]
    flo, fhi = np.min(frame, axis=0), np.max(frame, axis=0)
    parts = []
    for axis, name in enumerate("xy"):
        lo, hi = box[0][axis], box[1][axis]
        if lo <= flo[axis] + ROUNDING_LENGTH and hi >= fhi[axis] - ROUNDING_LENGTH:
            parts.append(f"any {name}")
        else:
            parts.append(f"{name} {lo * k:.4g} to {hi * k:.4g} {u}")
    return "origin at " + ", ".join(parts)


def solve_placement(world: World, spec: PlaceSpec, options: PlacementOptions | None = None,
                    unit: str = "M") -> tuple[Frame, dict]:
    """The legal pose of ``spec.part`` nearest to NEAR, and a report of the search
    (module docstring); ``unit`` is the cell's, for messages and the report."""
    options = options or PlacementOptions()
    rels = _flatten(spec.such_that)
    support = _support(world, spec, rels)
    part = world.parts[spec.part].part
    near = np.array(spec.near if spec.near is not None else support.face.center[:2], dtype=float)
    terms = [_term(rel, world, spec.part) for rel in rels]
    for t in terms:
        t.support = t.relation is support.relation
    others = []
    for name, placed in world.placed_all().items():
        if name == spec.part:
            continue
        for piece in Solid.from_part(placed.part, placed.pose, name=name).pieces:
            others.append((name, float(piece.lo[2]), float(piece.hi[2]), convex_hull_2d(piece.outer.vertices[:, :2])))
    me = Solid.from_part(part)
    b = part.bounds()
    reach = float(np.linalg.norm(np.maximum(np.abs(b[0]), np.abs(b[1]))))
    frame_box = _frame_box(world, spec.part, near, reach)
    within_rule = options.support == SUPPORT_WITHIN
    region = _region(support) if within_rule else Box.from_bounds(frame_box[0], frame_box[2])
    com = _centre_of_mass(part) if options.support == SUPPORT_CENTRE else None
    face_poly = [tuple(p) for p in _face_polygon(support.face)] if com is not None else None
    if any(t.role == "contact" for t in terms):
        # Touching is decided on the part's own footprint: a motion's swept
        # cover would touch in its stead, so the motion is checked instead.
        for t in terms:
            if t.role == "swept":
                t.role, t.note = "checked", "with a CONTACT to make, the motion is checked on each candidate pose"
    swept = [t for t in terms if t.role == "swept"]
    checks = [t for t in terms if t.role in ("checked", "contact")]
    step = 2.0 * math.pi / ORIENTATION_STEPS
    thetas = [k * step for k in range(ORIENTATION_STEPS)]
    for t in terms:
        for c in _critical_thetas(t, support.base_rotation):
            if all(abs((c - x + math.pi) % (2.0 * math.pi) - math.pi) > RELATION_ANGLE_EPS for x in thetas):
                thetas.append(c)
    candidates: list[_Candidate] = []
    best = math.inf
    blocking: set[str] = set()
    per_theta: list[dict] = []
    tried = 0
    rule_index = len(terms)
    for theta in thetas:
        rot = rot_z(theta) @ support.base_rotation
        frame = Frame(rot, (0.0, 0.0, support.height), check=False)
        pieces = me.at(frame).pieces
        pts = np.vstack([pc.outer.vertices for pc in pieces])
        footprint = convex_hull_2d(pts[:, :2])
        zlo = min(float(pc.lo[2]) for pc in pieces)
        zhi = max(float(pc.hi[2]) for pc in pieces)
        lo = np.array([*footprint.min(axis=0), zlo])
        hi = np.array([*footprint.max(axis=0), zhi])
        rings: dict[int, list] = {}
        for i, t in enumerate(terms):
            if t.role == "range":
                rings[i] = _range_rings(t, rot, support.height, frame_box)
            elif t.role == "order":
                rings[i] = _order_ring(t, world, lo, hi, frame_box)
            else:
                continue
            t.boxes.extend(rings[i])
        if face_poly is not None:
            c = (rot @ com)[:2]
            rings[rule_index] = [[(x - c[0], y - c[1]) for x, y in face_poly]]
        per_theta.append(rings)
        if any(not r for r in rings.values()):
            continue
        target, bounds, area = footprint, None, region
        if swept:
            # The part over its motions: its cover must be free of every
            # solid its sweep spans (so the part itself is), its origin where
            # the part alone may stand.
            target, zlo, zhi = _swept_cover(pieces, zlo, zhi, world, spec.part, frame, swept)
            if within_rule:
                bounds = Box.from_bounds(region.lo[:2] - footprint.min(axis=0), region.hi[:2] - footprint.max(axis=0))
            area = Box.from_bounds(np.min(frame_box, axis=0) + target.min(axis=0) - _FRAME_MARGIN,
                                   np.max(frame_box, axis=0) + target.max(axis=0) + _FRAME_MARGIN)
        band = [(n, fp) for n, bl, bh, fp in others if bh > zlo + OVERLAP_EPS and bl < zhi - OVERLAP_EPS]
        touch: list[int] = []
        for t in terms:
            if t.role == "contact":
                touch = [k for k, (n, _) in enumerate(band) if n == t.other]
                if touch:
                    break
        tried += 1
        lists = list(rings.values())
        for combo in itertools.islice(itertools.product(*lists), _MAX_COMBINATIONS):
            ring = frame_box
            for r in combo:
                ring = _meet(ring, r)
                if ring is None:
                    break
            if ring is None:
                continue
            fit = nearest_free_point(area, [fp for _, fp in band], target, near, limit=best if not checks else np.inf,
                                     bounds=bounds, within=np.array(ring), touch=touch)
            if fit is None:
                blocking.update(n for n, _ in band)
                continue
            candidates.append(_Candidate(fit.distance, theta, fit.point, rot))
            best = min(best, fit.distance)
        if best == 0.0 and not checks:
            break  # NEAR itself is legal: nothing can be nearer
    chosen = _choose(candidates, checks, world, spec, support)
    if chosen is None:
        raise _no_placement(spec, support, terms, per_theta, candidates, blocking, region, frame_box, unit,
                            rule_index if face_poly is not None else None, checks, world)
    pose = Frame(chosen.rotation, (chosen.point[0], chosen.point[1], support.height))
    report = {"theta_rad": chosen.theta, "distance_to_near_m": chosen.distance, "orientations_tried": tried,
              "support": support.owner, "support_rule": options.support,
              "relations": [_term_report(t, unit) for t in terms]}
    return pose, report


def _term_report(t: _Term, unit: str) -> dict:
    used = {"range": "range", "order": "exact order bounds", "contact": "touching", "swept": "swept",
            "checked": "checked on the pose"}[t.role]
    out = {"relation": relation_text(t.relation, unit), "used_as": "support and range" if t.support else used,
           "inner_approximation": t.inner}
    if t.reasons:
        out["inner_because"] = list(t.reasons)
    if t.note:
        out["note"] = t.note
    return out


def _choose(candidates: list, checks: list, world: World, spec: PlaceSpec, support: Support):
    """The nearest candidate (the first of equals, in the order tried) on which
    every relation that is only checked holds."""
    order = sorted(range(len(candidates)), key=lambda i: (candidates[i].distance, i))
    if not checks:
        if not order:
            return None
        first = candidates[order[0]]
        # Ties within rounding go to the earliest orientation tried.
        for i in range(len(candidates)):
            if candidates[i].distance <= first.distance + ROUNDING_LENGTH:
                return candidates[i]
        return first
    for i in order:
        c = candidates[i]
        pose = Frame(c.rotation, (c.point[0], c.point[1], support.height))
        moved = world.moved(spec.part, pose)
        if all(evaluate(t.relation, moved).holds for t in checks):
            return c
    return None


def _no_placement(spec, support, terms, per_theta, candidates, blocking, region, frame_box, unit, rule_index,
                  checks, world) -> NoPlacement:
    names = {i: relation_text(t.relation, unit) for i, t in enumerate(terms)}
    if rule_index is not None:
        names[rule_index] = f"(the support rule '{SUPPORT_CENTRE}': the centre of mass over {support.owner}'s face)"
    boxes = {i: _ring_box(t.boxes) for i, t in enumerate(terms)}
    if rule_index is not None:
        boxes[rule_index] = _ring_box([r for rings in per_theta for r in rings.get(rule_index, [])])
    spans = {i: t.relation.span for i, t in enumerate(terms)}
    if candidates and checks:
        c = min(candidates, key=lambda c: c.distance)
        moved = world.moved(spec.part, Frame(c.rotation, (c.point[0], c.point[1], support.height)))
        failing = [t for t in checks if not evaluate(t.relation, moved).holds]
        t = failing[0] if failing else checks[0]
        verdict = evaluate(t.relation, moved)
        return NoPlacement(
            f"no pose found for {spec.part} satisfies {relation_text(t.relation, unit)}, checked on the nearest "
            f"free pose of every orientation tried (it has no range to search); at the nearest: {verdict.render(unit)}",
            spec.part, support.owner, region, tuple(sorted(blocking)), t.relation.span or spec.span,
            relations=((relation_text(t.relation, unit), None),),
        )
    indices = sorted(set().union(*[set(r) for r in per_theta])) if per_theta else []
    if not _feasible(per_theta, indices):
        # A smallest set of relations whose ranges meet nothing (a deletion filter).
        conflict = list(indices)
        for i in list(indices):
            rest = [j for j in conflict if j != i]
            if rest and not _feasible(per_theta, rest):
                conflict = rest
        listed = "; ".join(f"{names[i]} allows {_box_text(boxes[i], unit, frame_box, support.owner)}" for i in conflict)
        if len(conflict) > 1 and all(boxes[i] is not None for i in conflict):
            lo = np.max([boxes[i][0] for i in conflict], axis=0)
            hi = np.min([boxes[i][1] for i in conflict], axis=0)
            if np.all(lo <= hi):
                # The boxes cannot say why: name what each range leaves out.
                why = [f"{names[i]} keeps only {'; '.join(terms[i].reasons)}" for i in conflict
                       if i < len(terms) and terms[i].reasons]
                listed += ("; those boxes overlap, but each bounds a union of smaller regions, which meet at no turn"
                           + (": " + "; ".join(why) if why else ""))
        which, verb = ("the range of", "meets") if len(conflict) == 1 else ("the ranges of", "meet")
        span = next((spans.get(i) for i in conflict if spans.get(i) is not None), None) or spec.span
        return NoPlacement(
            f"no pose of {spec.part} on {support.owner} satisfies its relations: {which} "
            + " and ".join(names[i] for i in conflict) + f" {verb} nothing at any orientation ({listed})",
            spec.part, support.owner, region, (), span,
            relations=tuple((names[i], boxes[i]) for i in conflict),
        )
    swept = [t for t in terms if t.role == "swept"]
    motions = ""
    if swept:
        motions = (f"; the part swept over {' and '.join(names[terms.index(t)] for t in swept)} must clear "
                   "every solid the motion passes")
        if support.owner in blocking:
            motions += f", and the motion takes it into {support.owner} below it"
    return NoPlacement(
        f"no room for {spec.part} on {support.owner}: every orientation tried is blocked"
        + (f" by {', '.join(sorted(blocking))}" if blocking else "") + motions,
        spec.part, support.owner, region, tuple(sorted(blocking)), spec.span,
        relations=tuple((names[i], boxes[i]) for i in indices if i in names),
    )

def build_world(cell: CellSpec, parts: dict[str, Part], options: PlacementOptions | None = None) -> tuple[World, dict]:
    """The world of the cell, placements solved; raises on collisions or no room.

    ``options`` chooses the support rule (:data:`SUPPORT_RULES`, default
    :data:`DEFAULT_SUPPORT`).  The reports (one per part placed by SUCH-THAT)
    say how each relation was used and whether its range is an inner
    approximation."""
    options = options or PlacementOptions()
    fixtures = {"TABLE": Placed(cell.table.part(), Frame.identity())}
    if cell.vise is not None:
        fixtures["VISE"] = Placed(cell.vise.part(), Frame.identity())
    for ob in cell.obstacles:
        fixtures[ob.name] = Placed(ob.part, ob.pose)
    placed: dict[str, Placed] = {}
    pending = []
    for spec in cell.places:
        if spec.pose is not None:
            placed[spec.part] = Placed(parts[spec.part], spec.pose, spec.uncertainty, spec.holder)
        else:
            pending.append(spec)
    world = World(cell.manipulator, cell.table, cell.vise, fixtures, placed)
    reports = {}
    for spec in pending:
        # The part is present (at a provisional pose) so its features resolve.
        world = replace(world, parts={**world.parts, spec.part: Placed(parts[spec.part], Frame.identity(), spec.uncertainty)})
        pose, report = solve_placement(world, spec, options, cell.unit)
        world = world.moved(spec.part, pose)
        # The safety net: every relation checked exactly on the pose chosen.
        for rel in spec.such_that:
            verdict = evaluate(rel, world)
            if not verdict.holds:
                raise NoPlacement(
                    f"the pose found for {spec.part} does not satisfy {relation_text(rel, cell.unit)}: "
                    f"{verdict.render(cell.unit)}",
                    spec.part, report["support"], None, (), rel.span or spec.span,
                    relations=((relation_text(rel, cell.unit), None),),
                )
        reports[spec.part] = report
    # The start state first: a holder's numbers (the vise's OPENING, START's
    # G) name the mistake better than the overlap they cause.
    check_start_state(world, cell)
    _check_collisions(world, cell)
    return world, reports


def _check_collisions(world: World, cell: CellSpec) -> None:
    solids = [Solid.from_part(p.part, p.pose, name=n) for n, p in world.placed_all().items()]
    index = IntersectionIndex(solids)
    hits = index.collisions()
    if not hits:
        return
    spans = {s.part: s.span for s in cell.places}
    spans.update({o.name: o.span for o in cell.obstacles})
    first = hits[0]
    a, b = first.solid_a, first.solid_b
    k = 1.0 / LENGTH_UNITS[cell.unit]
    u = UNIT_ABBREVIATION[cell.unit]
    lo, hi = np.asarray(first.box.lo) * k, np.asarray(first.box.hi) * k
    size = hi - lo
    raise InitialCollision(
        f"expected the cell's solids not to overlap, found {a} ({first.label_a}) and {b} ({first.label_b}) "
        f"overlapping by {first.depth * k:.4g} {u}, in a box of {size[0]:.4g} x {size[1]:.4g} x {size[2]:.4g} {u} "
        f"at ({' '.join(f'{x:.4g}' for x in (lo + hi) / 2)}) {u}",
        spans.get(b) or spans.get(a),
        pairs=tuple((h.solid_a, h.solid_b, h.depth, (tuple(h.box.lo), tuple(h.box.hi))) for h in hits),
    )
