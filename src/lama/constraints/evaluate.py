"""Checking a relation on a concrete world state (thesis III.4, III.5).

:func:`evaluate` answers whether a relation holds and by how much it misses:
``residual`` (metres) and ``angle`` (radians) are 0 when it holds exactly and
grow with the violation, so a verifier can report "missed by 12 um"; its
``findings`` say how it misses with their lengths as numbers, and
:meth:`Verdict.render` writes them in the unit of the file the relation is about
(LANGUAGE.md 2: "printing converts back to the file's unit").  A relation
holds when its residuals are within :data:`lama.tolerances.RELATION_LENGTH_EPS`
and :data:`lama.tolerances.RELATION_ANGLE_EPS` (or ALMOST's own tolerance).

The definitions are the thesis's (III.4), made precise where it is brief:

- AGAINST: faces coplanar, normals opposed, and the faces OVERLAP; a cylinder's
  side against a face: axis perpendicular to the normal, centre a radius in
  front of the face, the contact line over the face.
- ALIGNED+ / ALIGNED-: faces coplanar with normals the same way / opposed;
  cylinders: axes the same way / opposed and collinear.
- ALIGNED&CENTERED: ALIGNED- (coplanar, normals opposed: III.4 (3)) and the
  centres on one normal line, so the two centres coincide.
- FACING+ / FACING-: orientation vectors parallel / opposed (no position).
- OVERLAPS: the first face projected along the second's normal meets it.
- CONTACT: the two solids touch: the gap between them is within the tolerance
  and neither penetrates the other (beyond OVERLAP_EPS).
- FITS-IN peg hole: the peg's axis, at both ends of their common length,
  within the clearance of every flat of the hole's bore (its circumscribed
  n-gon, LANGUAGE.md 3) -- which also bounds the tilt the bore allows -- the
  peg's radius below the hole's, and the peg fully in (to within the
  manipulator's RESOLUTION): its axial overlap with the hole equals the full
  insertion depth, the smaller of the two lengths.  (PARTLY (FITS-IN ...) f): the
  overlap is f times the full depth; without f, strictly between none and full.
- LEFT-OF etc.: one solid's extreme along the table axis beyond the other's
  opposite extreme; WEAK-LEFT-OF etc. compare the same-side extremes.
- BETWEEN p a b: p's centre projects onto the segment from a's centre to b's.
- AND: all hold (residual the largest); OR: one holds (the smallest);
  NOT: the inner relation fails (residual 0 when NOT holds, else the
  tolerance: how far to move to make it fail is not computed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lama.constraints.relations import ORDER_RELATIONS, WEAK_RELATIONS, Direction, Ref, Relation
from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_axis
from lama.geometry.links import faces_overlap
from lama.geometry.parts import Part, Resolved
from lama.geometry.primitives import Center, Cuboid, CurvedSide, Cylinder, Face
from lama.spatial.intersection import IntersectionIndex, Solid, distance
from lama.spatial.world import World
from lama.tolerances import (
    DEGENERATE_EPS, DIRECTION_EPS, DIVISION_FLOOR, FREE_MOTION_STEP, FREE_MOVE_PROBE, FREE_ROTATE_PROBE, OVERLAP_EPS,
    RELATION_ANGLE_EPS, RELATION_LENGTH_EPS,
)
from lama.units import UNIT_ABBREVIATION, length_from_si


#: Relations whose ``value`` (ALMOST's tolerance, FREE-TO-MOVE's distance) is an
#: angle in radians rather than a length.
_ANGLE_VALUED = ("ALIGNED+", "ALIGNED-", "FACING+", "FACING-")


def relation_text(relation: Relation, unit: str = "M") -> str:
    """``relation`` written back as a file in ``unit`` writes it (LANGUAGE.md 2):
    ALMOST's length tolerance and FREE-TO-MOVE's distance in ``unit``; angles
    (ALMOST of an ALIGNED or a FACING, FREE-TO-ROTATE) in radians, as a plain
    number reads; PARTLY's fraction as it is."""
    inner = " ".join(relation_text(a, unit) if isinstance(a, Relation) else str(a) for a in relation.args)
    extra = "" if relation.axis is None else f" {relation.axis}"
    value = relation.value
    if value is not None:
        inner_kind = relation.args[0].kind if relation.args and isinstance(relation.args[0], Relation) else None
        is_length = (relation.kind == "ALMOST" and inner_kind not in _ANGLE_VALUED) or relation.kind == "FREE-TO-MOVE"
        if is_length:
            value = length_from_si(value, unit)
    val = "" if value is None else f" {value:g}"
    return f"({relation.kind} {inner}{extra}{val})"


@dataclass(frozen=True)
class Finding:
    """One way a relation misses, its lengths kept in metres until it is printed.

    ``pieces`` are text, lengths (floats, metres) and relations, in order; an
    angle is already text ("off by 3 deg").  :meth:`render` writes the lengths in
    a file's unit with its abbreviation and the relations as that file writes
    them, so a verdict on an INCH cell speaks inches (LANGUAGE.md 2)."""

    pieces: tuple[str | float | Relation, ...]

    def render(self, unit: str = "M") -> str:
        u = UNIT_ABBREVIATION[unit]
        out = []
        for p in self.pieces:
            if isinstance(p, Relation):
                out.append(relation_text(p, unit))
            elif isinstance(p, str):
                out.append(p)
            else:
                out.append(f"{length_from_si(float(p), unit):.4g} {u}")
        return "".join(out)


def _finding(*pieces: str | float | Relation) -> Finding:
    return Finding(tuple(pieces))


@dataclass(frozen=True)
class Verdict:
    """Whether a relation holds, and by how much it misses (metres, radians).

    ``findings`` say how it misses, as numbers: :meth:`render` writes them in
    the unit of the file the relation is about."""

    holds: bool
    residual: float
    angle: float = 0.0
    findings: tuple[Finding, ...] = ()

    def render(self, unit: str = "M") -> str:
        """How the relation misses, in ``unit`` (a key of
        :data:`lama.units.UNIT_ABBREVIATION`); "" when nothing to say."""
        return "; ".join(f.render(unit) for f in self.findings)

    @property
    def detail(self) -> str:
        """:meth:`render` in metres, for logs and tests; a message to a user
        renders in the file's unit instead."""
        return self.render("M")

    def to_dict(self, unit: str = "M") -> dict:
        """JSON-ready: ``residual_m`` and ``angle_rad`` in SI, ``residual`` and
        ``detail`` in ``unit`` (named by ``unit``)."""
        return {"holds": self.holds, "residual_m": self.residual, "angle_rad": self.angle,
                "unit": unit, "residual": length_from_si(self.residual, unit), "detail": self.render(unit)}


@dataclass(frozen=True)
class _Geom:
    ref: Ref
    resolved: Resolved
    pose: Frame

    @property
    def feature(self):
        return self.resolved.world_feature(self.pose)

    @property
    def frame(self) -> Frame:
        return self.resolved.in_world(self.pose)

    @property
    def part(self) -> Part:
        return self.resolved.part


def geom_of(world: World, ref: Ref) -> _Geom:
    """What ``ref`` names in ``world``, with its part's pose."""
    return _geom(world, ref)


def _geom(world: World, ref: Ref) -> _Geom:
    try:
        resolved, pose = world.resolve(ref.path)
    except LamaModelError as e:
        raise e.located(ref.span) from None
    return _Geom(ref, resolved, pose)


def _angle(u, v) -> float:
    c = float(np.clip(np.dot(u, v) / (np.linalg.norm(u) * np.linalg.norm(v)), -1.0, 1.0))
    return math.acos(c)


def _verdict(residual: float, angle: float, findings: tuple[Finding, ...] | list[Finding], length_tol: float,
             angle_tol: float) -> Verdict:
    return Verdict(residual <= length_tol and angle <= angle_tol, residual, angle, tuple(findings))


def _orientation(g: _Geom | Direction) -> np.ndarray:
    if isinstance(g, Direction):
        return np.array(g.vector)
    f = g.feature
    if isinstance(f, Face):
        return f.normal
    if isinstance(f, CurvedSide):
        return f.axis
    prim = g.resolved.primitive if g.resolved.obj is not None else g.part.root_object.primitive
    if isinstance(prim, Cylinder):
        return g.frame.axis(2)
    raise LamaModelError(f"expected a face, a SIDE or a cylinder, found {g.ref}, which has no orientation vector", g.ref.span)


def _cylinder(g: _Geom) -> tuple[Cylinder, Frame]:
    """The cylinder a path names (an object, its SIDE, or a part whose root is one)."""
    obj = g.resolved.obj if g.resolved.obj is not None else g.part.object(
        (g.resolved.subpart or g.part).root
    )
    if not isinstance(obj.primitive, Cylinder):
        raise LamaModelError(f"expected a cylinder or cylindrical hole, found {g.ref}, a {obj.primitive.type_name}", g.ref.span)
    return obj.primitive, g.pose @ obj.frame


def _face(g: _Geom, relation: str) -> Face:
    f = g.feature
    if not isinstance(f, Face):
        raise LamaModelError(f"expected a face in {relation}, found {g.ref}", g.ref.span)
    return f


# --- faces in a plane (AGAINST, OVERLAPS: thesis III.4 (6), (7)) ---------------------------

#: Sides of the polygon a tilted disc's projection is drawn with (its vertices
#: lie on the ellipse, so the polygon is inside the true projection).
_ELLIPSE_SIDES = 64


def face_shape_2d(face: Face, plane: Frame):
    """``face`` projected along ``plane``'s z into its xy plane: ``("disc", c, r)``
    or ``("poly", (k, 2) points)`` (convex, either winding)."""
    inv = plane.inverse()
    if face.radius > 0:
        n = inv.apply_direction(face.normal)
        if abs(abs(float(n[2])) - 1.0) < DIRECTION_EPS:
            return ("disc", inv.apply(face.center)[:2], face.radius)
        ang = np.linspace(0.0, 2.0 * math.pi, _ELLIPSE_SIDES, endpoint=False)
        local = np.column_stack([face.radius * np.cos(ang), face.radius * np.sin(ang), np.zeros(len(ang))])
    else:
        hu, hv = face.half_extent
        local = np.array([[-hu, -hv, 0.0], [hu, -hv, 0.0], [hu, hv, 0.0], [-hu, hv, 0.0]])
    return ("poly", inv.apply(face.frame.apply(local))[:, :2])


def hull_2d(pts: np.ndarray) -> np.ndarray:
    """Convex hull, counter-clockwise (monotone chain)."""
    p = np.unique(np.round(np.asarray(pts, dtype=float), 15), axis=0)
    if len(p) < 3:
        return p
    p = p[np.lexsort((p[:, 1], p[:, 0]))]

    def half(points):
        out: list = []
        for q in points:
            while len(out) >= 2 and (out[-1][0] - out[-2][0]) * (q[1] - out[-2][1]) - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0]) <= 0:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(p), half(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def point_polygon_signed_distance(q: np.ndarray, hull: np.ndarray) -> float:
    """Signed distance of ``q`` to a convex polygon (CCW hull): negative inside,
    minus the distance to the nearest edge."""
    if len(hull) < 3:
        if len(hull) == 0:
            return math.inf
        if len(hull) == 1:
            return float(np.linalg.norm(q - hull[0]))
        a, b = hull
        t = float(np.clip(np.dot(q - a, b - a) / max(float(np.dot(b - a, b - a)), DIVISION_FLOOR), 0.0, 1.0))
        return float(np.linalg.norm(q - (a + t * (b - a))))
    inside = True
    best_out = math.inf
    best_in = math.inf
    m = len(hull)
    for i in range(m):
        a, b = hull[i], hull[(i + 1) % m]
        e = b - a
        length = float(np.linalg.norm(e))
        if length < DIVISION_FLOOR:
            continue
        nrm = np.array([e[1], -e[0]]) / length  # outward for CCW
        h = float(np.dot(q - a, nrm))
        if h > 0:
            inside = False
        best_in = min(best_in, -h)
        t = float(np.clip(np.dot(q - a, e) / (length * length), 0.0, 1.0))
        best_out = min(best_out, float(np.linalg.norm(q - (a + t * e))))
    return -best_in if inside else best_out


def shapes_signed_distance(a, b) -> float:
    """Signed distance between two convex plane shapes of :func:`face_shape_2d`:
    their gap, or minus the shortest slide that separates them (the depth of
    their overlap)."""
    if a[0] == "disc" and b[0] == "disc":
        return float(np.linalg.norm(a[1] - b[1])) - a[2] - b[2]
    if a[0] == "disc" or b[0] == "disc":
        disc, poly = (a, b) if a[0] == "disc" else (b, a)
        return point_polygon_signed_distance(disc[1], hull_2d(poly[1])) - disc[2]
    diff = (a[1][:, None, :] - b[1][None, :, :]).reshape(-1, 2)
    return point_polygon_signed_distance(np.zeros(2), hull_2d(diff))


def face_overlap_distance(mine: Face, theirs: Face) -> float:
    """``mine`` projected along ``theirs``' normal against ``theirs``: the gap
    between them in its plane, or minus the depth of their overlap."""
    return shapes_signed_distance(face_shape_2d(mine, theirs.frame), face_shape_2d(theirs, theirs.frame))


def _overlap_miss(mine: Face, theirs: Face) -> tuple[float, float]:
    """(residual, gap) of the OVERLAPS part of AGAINST: the faces must overlap
    by at least :data:`RELATION_LENGTH_EPS` (a positive area, not an edge or a
    corner shared).  The residual is the overlap's depth short of twice that
    (0 from 2 um deep on), so it is within the 1 um tolerance exactly when the
    faces overlap at least 1 um deep: faces apart by a gap d give d + 2 um,
    faces touching at an edge 2 um (docs/language.md)."""
    sd = face_overlap_distance(mine, theirs)
    return max(0.0, sd + 2.0 * RELATION_LENGTH_EPS), max(0.0, sd)


def _overlap_finding(mine: Face, theirs: Face, gap: float) -> Finding:
    if gap > 0:
        return _finding("faces do not overlap (apart by ", gap, ")")
    depth = -face_overlap_distance(mine, theirs)
    return _finding("faces only touch (overlapping ", max(depth, 0.0), " deep, at an edge or a corner)")


def evaluate(relation: Relation, world: World, length_tol: float = RELATION_LENGTH_EPS,
             angle_tol: float = RELATION_ANGLE_EPS) -> Verdict:
    """Whether ``relation`` holds in ``world``, with its residuals."""
    kind = relation.kind
    if kind == "AND":
        vs = [evaluate(a, world, length_tol, angle_tol) for a in relation.args]
        return Verdict(all(v.holds for v in vs), max(v.residual for v in vs), max(v.angle for v in vs),
                       tuple(f for v in vs if not v.holds for f in v.findings))
    if kind == "OR":
        vs = [evaluate(a, world, length_tol, angle_tol) for a in relation.args]
        best = min(vs, key=lambda v: (not v.holds, v.residual, v.angle))
        return Verdict(any(v.holds for v in vs), best.residual, best.angle, best.findings)
    if kind == "NOT":
        inner = evaluate(relation.args[0], world, length_tol, angle_tol)
        if inner.holds:
            return Verdict(False, length_tol, 0.0, (_finding(relation.args[0], " holds"),))
        return Verdict(True, 0.0, 0.0)
    if kind == "ALMOST":
        inner_rel = relation.args[0]
        tol = float(relation.value)
        if inner_rel.kind in ("ALIGNED+", "ALIGNED-", "FACING+", "FACING-"):
            return evaluate(inner_rel, world, length_tol, max(angle_tol, tol))
        return evaluate(inner_rel, world, max(length_tol, tol), angle_tol)
    if kind == "PARTLY":
        return _fits_in(relation.args[0], world, length_tol, angle_tol, partly=True, fraction=relation.value)
    if kind == "FITS-IN":
        return _fits_in(relation, world, length_tol, angle_tol, partly=False, fraction=None)
    if kind in ("FREE-TO-MOVE", "FREE-TO-ROTATE"):
        return _free(relation, world)
    args = [a if isinstance(a, Direction) else _geom(world, a) for a in relation.args]
    if kind in ("FACING+", "FACING-"):
        u, v = _orientation(args[0]), _orientation(args[1])
        ang = _angle(u, v if kind == "FACING+" else -v)
        return _verdict(0.0, ang, [_finding(f"orientation off by {math.degrees(ang):.4g} deg")], length_tol, angle_tol)
    if kind in ("AGAINST", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED"):
        return _planar(kind, args[0], args[1], length_tol, angle_tol)
    if kind == "OVERLAPS":
        a, b = _face(args[0], kind), _face(args[1], kind)
        miss, gap = _overlap_miss(a, b)
        findings = [_finding("faces apart by ", gap) if gap > 0 else _overlap_finding(a, b, gap)] if miss > length_tol else []
        return _verdict(miss, 0.0, findings, length_tol, angle_tol)
    if kind == "CONTACT":
        return _contact(args[0], args[1], world, length_tol)
    if kind in ORDER_RELATIONS or kind in WEAK_RELATIONS:
        axis, sense = ORDER_RELATIONS.get(kind) or WEAK_RELATIONS[kind]
        a, b = extent(args[0]), extent(args[1])
        if kind in ORDER_RELATIONS:
            # A LEFT-OF B: A's rightmost part left of B's leftmost part.
            miss = (a[1][axis] - b[0][axis]) if sense < 0 else (b[1][axis] - a[0][axis])
        else:
            # WEAK-LEFT-OF: A's leftmost part left of B's leftmost part.
            miss = (a[0][axis] - b[0][axis]) if sense < 0 else (b[1][axis] - a[1][axis])
        miss = max(0.0, float(miss))
        return _verdict(miss, 0.0, [_finding("misses by ", miss)] if miss else [], length_tol, angle_tol)
    if kind == "BETWEEN":
        p, a, b = (g.frame.translation for g in args)
        ab = b - a
        t = float(np.dot(p - a, ab) / max(np.dot(ab, ab), DIVISION_FLOOR))
        miss = max(0.0, -t, t - 1.0) * float(np.linalg.norm(ab))
        return _verdict(miss, 0.0, [_finding("projects ", miss, " outside the segment")] if miss else [],
                        length_tol, angle_tol)
    raise LamaModelError(f"{kind} cannot be checked on a state by this release", relation.span)


def _planar(kind: str, a: _Geom, b: _Geom, length_tol: float, angle_tol: float) -> Verdict:
    fa, fb = a.feature, b.feature
    if isinstance(fa, Face) and isinstance(fb, Face):
        n = fb.normal
        target = n if kind == "ALIGNED+" else -n
        ang = _angle(fa.normal, target)
        dist = abs(float(np.dot(n, fa.center - fb.center)))
        res = dist
        findings = [_finding("off the plane by ", dist)] if dist > length_tol else []
        if kind == "AGAINST":
            miss, gap = _overlap_miss(fa, fb)
            res = max(res, miss)
            if miss > length_tol:
                findings.append(_overlap_finding(fa, fb, gap))
        if kind == "ALIGNED&CENTERED":
            d = fa.center - fb.center
            lateral = float(np.linalg.norm(d - np.dot(d, n) * n))
            res = max(res, lateral)
            if lateral > length_tol:
                findings.append(_finding("centres ", lateral, " off the normal line"))
        if ang > angle_tol:
            findings.append(_finding(f"normals off by {math.degrees(ang):.4g} deg"))
        return _verdict(res, ang, findings, length_tol, angle_tol)
    side, face = (fa, fb) if isinstance(fa, CurvedSide) else (fb, fa)
    if isinstance(side, CurvedSide) and isinstance(face, Face):
        if kind != "AGAINST":
            raise LamaModelError(f"expected {kind} between two faces or two cylinders, found a SIDE and a face", a.ref.span)
        ang = abs(math.pi / 2 - _angle(side.axis, face.normal))
        dist = abs(float(np.dot(face.normal, side.frame.translation - face.center)) - side.radius)
        findings = []
        if dist > length_tol:
            findings.append(_finding("axis ", dist, " from a radius off the face"))
        if ang > angle_tol:
            findings.append(_finding(f"axis off parallel by {math.degrees(ang):.4g} deg"))
        if not faces_overlap(CurvedSide(side.name, Frame.identity(), side.radius, side.half_length), face, side.frame):
            findings.append(_finding("the contact line is off the face"))
            dist = max(dist, 2 * length_tol)
        return _verdict(dist, ang, findings, length_tol, angle_tol)
    if kind in ("ALIGNED+", "ALIGNED-"):
        ca, fra = _cylinder(a)
        cb, frb = _cylinder(b)
        axis = frb.axis(2)
        ang = _angle(fra.axis(2), axis if kind == "ALIGNED+" else -axis)
        d = fra.translation - frb.translation
        lateral = float(np.linalg.norm(d - np.dot(d, axis) * axis))
        return _verdict(lateral, ang, [_finding("axes ", lateral, " apart")] if lateral > length_tol else [],
                        length_tol, angle_tol)
    raise LamaModelError(f"expected faces or cylinders in {kind}, found {a.ref} and {b.ref}", a.ref.span)


def prism_of(resolved: Resolved, ref: Ref):
    """The object a FITS-IN argument names (an object, its feature, or a part
    whose root is one): its primitive (CYL, RECT, CYL-HOLE or RECT-HOLE) and its
    frame in its part's frame.  Its axis is its local z (a RECT's Z edge)."""
    obj = resolved.obj if resolved.obj is not None else resolved.part.object((resolved.subpart or resolved.part).root)
    if not isinstance(obj.primitive, (Cylinder, Cuboid)):
        raise LamaModelError(f"expected a CYL, RECT, CYL-HOLE or RECT-HOLE, found {ref}", ref.span)
    return obj.primitive, obj.frame


def prism_length(prim) -> float:
    return prim.length if isinstance(prim, Cylinder) else prim.z


def hole_walls(hole) -> tuple[np.ndarray, np.ndarray]:
    """The bore's walls in its cross-section: outward unit normals (k, 2) and
    their distances from the axis (k,): a CYL-HOLE's circumscribed n-gon
    (LANGUAGE.md 3: a fit is decided on it), a RECT-HOLE's four sides."""
    if isinstance(hole, Cylinder):
        n = hole.sides
        ang = 2.0 * np.pi * np.arange(n) / n
        return np.column_stack([np.cos(ang), np.sin(ang)]), np.full(n, hole.radius)
    return (np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]]),
            np.array([hole.x, hole.x, hole.y, hole.y]) / 2.0)


def peg_reach(peg, normals: np.ndarray, turn_x: np.ndarray) -> np.ndarray:
    """How far the peg's cross-section reaches from its axis along each of
    ``normals`` (k, 2), its local x along ``turn_x`` (a unit 2-vector): its
    radius for a CYL, its half-extents projected for a RECT."""
    if isinstance(peg, Cylinder):
        return np.full(len(normals), peg.radius)
    ty = np.array([-turn_x[1], turn_x[0]])
    return np.abs(normals @ turn_x) * peg.x / 2.0 + np.abs(normals @ ty) * peg.y / 2.0


def can_fit(peg, hole) -> bool:
    """Whether the peg's cross-section fits the hole's at some turn, with
    clearance (III.4 (9): "the object's maximum radius is less than that of the
    hole"; for cuboids, turned to match)."""
    normals, dist = hole_walls(hole)
    if isinstance(peg, Cylinder):
        return bool(np.all(peg.radius < dist))
    for k in range(360):
        a = math.pi * k / 180.0
        if np.all(peg_reach(peg, normals, np.array([math.cos(a), math.sin(a)])) < dist):
            return True
    return False


def _fits_in(rel: Relation, world: World, length_tol: float, angle_tol: float, partly: bool,
             fraction: float | None) -> Verdict:
    """FITS-IN (thesis III.4 (9)) for a CYL or a RECT in a CYL-HOLE or a RECT-HOLE."""
    if rel.kind != "FITS-IN":
        raise LamaModelError(f"expected PARTLY to modify FITS-IN, found {rel.kind}", rel.span)
    peg_g, hole_g = _geom(world, rel.args[0]), _geom(world, rel.args[1])
    peg, pf_local = prism_of(peg_g.resolved, peg_g.ref)
    hole, hf_local = prism_of(hole_g.resolved, hole_g.ref)
    if peg.negative:
        raise LamaModelError(f"expected a solid (CYL or RECT) as the first argument of FITS-IN, found {peg_g.ref}, a {peg.type_name}",
                             peg_g.ref.span)
    if not hole.negative:
        raise LamaModelError(f"expected a hole (CYL-HOLE or RECT-HOLE) as the second argument of FITS-IN, found {hole_g.ref}, a {hole.type_name}",
                             hole_g.ref.span)
    pf, hf = peg_g.pose @ pf_local, hole_g.pose @ hf_local
    ha = hf.axis(2)
    ang = min(_angle(pf.axis(2), ha), _angle(pf.axis(2), -ha))
    # The peg's extent along the hole's axis, from the hole's centre.
    s = float(np.dot(pf.translation - hf.translation, ha))
    plen, hlen = prism_length(peg), prism_length(hole)
    half = plen / 2.0 * abs(float(np.dot(pf.axis(2), ha)))
    lo, hi = max(s - half, -hlen / 2.0), min(s + half, hlen / 2.0)
    overlap = max(0.0, hi - lo)
    full = min(plen, hlen)
    normals, dist = hole_walls(hole)
    both_round = isinstance(peg, Cylinder) and isinstance(hole, Cylinder)
    clearance = float(dist.min() - peg.radius) if both_round else 0.0
    # The peg's cross-section, at both ends of the common length, within the
    # bore's walls (which also bounds the tilt the bore allows): the peg's axis
    # point there, its section turned as the peg's x is in the hole's plane.
    inv = hf.inverse()
    px = inv.apply_direction(pf.axis(0))[:2]
    turn_x = px / np.linalg.norm(px) if np.linalg.norm(px) > DEGENERATE_EPS else np.array([1.0, 0.0])
    reach = peg_reach(peg, normals, turn_x)
    beyond = -math.inf
    lateral = 0.0
    if overlap > 0:
        cos_axis = float(np.dot(pf.axis(2), ha))
        for z in (lo, hi):
            t = (z - s) / cos_axis if abs(cos_axis) > DEGENERATE_EPS else 0.0
            d = inv.apply(pf.translation + t * pf.axis(2))[:2]
            beyond = max(beyond, float((normals @ d + reach - dist).max()))
            lateral = max(lateral, float((normals @ d).max()))
    findings = []
    res = max(0.0, beyond)
    if not can_fit(peg, hole):
        res = max(res, length_tol * 2)
        if both_round:
            findings.append(_finding("the peg's radius is not below the hole's (by ", -clearance, ")"))
        else:
            findings.append(_finding("the peg's cross-section (", *_section_pieces(peg), ") does not fit the hole's (",
                                     *_section_pieces(hole), ") at any turn"))
    elif beyond > length_tol:
        if both_round:
            findings.append(_finding("the peg's axis is ", lateral, " towards the bore's wall, beyond the clearance ", clearance))
        else:
            findings.append(_finding("the peg's cross-section reaches ", beyond, " beyond the hole's wall"))
    if partly and fraction is None:
        if overlap <= length_tol:
            res = max(res, length_tol * 2 - overlap)
            findings.append(_finding("the peg is not in the hole"))
        elif overlap >= full - length_tol:
            res = max(res, overlap - full + 2 * length_tol)
            findings.append(_finding("the peg is all the way in, not partly"))
    else:
        # Depth is judged to the manipulator's resolution: it cannot place the
        # peg more finely, and a pushed peg rests that close to the bottom.
        want = full * (fraction if partly else 1.0)
        miss = max(0.0, abs(overlap - want) - max(0.0, world.manipulator.resolution - length_tol))
        res = max(res, miss)
        if miss > length_tol:
            of = f" ({fraction:g} of the full " if partly else " (the full depth"
            findings.append(_finding("inserted ", overlap, ", expected ", want, of, full, ")") if partly
                            else _finding("inserted ", overlap, ", expected ", want, of, ")"))
    # The tilt the bore allows is already bounded by the lateral check above.
    return _verdict(res, ang, findings, length_tol, math.inf)


def _section_pieces(prim) -> tuple:
    """A cross-section's size as finding pieces (lengths in the cell's unit)."""
    if isinstance(prim, Cylinder):
        return ("diameter ", 2.0 * prim.radius)
    return (prim.x, " x ", prim.y)


def feature_extent(feature) -> np.ndarray | None:
    """``[[min xyz], [max xyz]]`` of a feature placed in the world: a point
    (CENTER) is itself, a face its outline's extremes, a SIDE its cylinder's;
    None for no feature (the whole object or part: use its solid)."""
    if isinstance(feature, Center):
        p = feature.frame.translation
        return np.vstack([p, p])
    if isinstance(feature, Face):
        c = feature.center
        if feature.radius > 0:
            n = feature.normal
            ext = feature.radius * np.sqrt(np.clip(1.0 - n**2, 0.0, 1.0))
        else:
            r = feature.frame.rotation
            ext = np.abs(r[:, 0]) * feature.half_extent[0] + np.abs(r[:, 1]) * feature.half_extent[1]
        return np.vstack([c - ext, c + ext])
    if isinstance(feature, CurvedSide):
        a = feature.axis
        ext = np.abs(a) * feature.half_length + feature.radius * np.sqrt(np.clip(1.0 - a**2, 0.0, 1.0))
        c = feature.frame.translation
        return np.vstack([c - ext, c + ext])
    return None


def extent(g: _Geom) -> np.ndarray:
    """The extremes an order relation compares (thesis III.4 (10)-(11),
    LANGUAGE.md 5): a point feature's are the point itself, a face's its
    outline's, a solid's its outermost points."""
    ext = feature_extent(g.feature)
    return _bounds(g) if ext is None else ext


def _bounds(g: _Geom) -> np.ndarray:
    if g.resolved.obj is not None:
        sub = Part("_", (g.resolved.obj,), g.resolved.obj.name, (g.resolved.obj.name,))
        return sub.bounds(g.pose)
    if g.resolved.subpart is not None:
        return g.resolved.subpart.bounds(g.pose @ g.resolved.frame)
    return g.part.bounds(g.pose)


def _contact(a: _Geom, b: _Geom, world: World, length_tol: float) -> Verdict:
    def solid(g: _Geom) -> Solid:
        return Solid.from_part(g.part, g.pose, name=g.part.name)

    d = distance(solid(a), solid(b))
    if d < -OVERLAP_EPS:
        return Verdict(False, -d, 0.0, (_finding(f"{a.ref} and {b.ref} interpenetrate by ", -d),))
    gap = max(0.0, d)
    return _verdict(gap, 0.0, [_finding(gap, " apart")] if gap > length_tol else [], length_tol, math.inf)




# --- motion relations (thesis III.4: FREE-TO-MOVE, FREE-TO-ROTATE) --------------------


@dataclass(frozen=True)
class Motion:
    """A motion relation made concrete: the parts that move (the object's part
    and what it carries), the axis (a point and a unit direction, world), the
    motion's parameters (metres along the axis, or radians about it, right
    handed) from ``lo`` to ``hi`` (0 is where the part is)."""

    moving: tuple[str, ...]
    point: np.ndarray
    direction: np.ndarray
    rotation: bool
    lo: float
    hi: float

    def displacement(self, t: float) -> Frame:
        if not self.rotation:
            return Frame.translation_only(t * self.direction)
        r = rot_axis(self.direction, t)
        return Frame(r, self.point - r @ self.point, check=False)


def motion_of(relation: Relation, world: World) -> Motion:
    """The axis and the range of a FREE-TO-MOVE or FREE-TO-ROTATE (docs/language.md):
    ``X``/``Y``/``Z`` are the table's axes and ``UP``/``DOWN`` its vertical,
    through the origin of what the first argument names; a feature names its
    own axis: a face's normal through its centre, a cylinder's, a hole's or a
    SIDE's axis, an object's local z, through its centre.  With an amount the
    motion runs from 0 to it (either sign); without, it runs
    :data:`FREE_MOVE_PROBE` or :data:`FREE_ROTATE_PROBE` both ways."""
    ref = relation.args[0]
    g = _geom(world, ref)
    name = ref.path[0]
    if name not in world.parts:
        raise LamaModelError(f"expected a movable part as the first argument of {relation.kind}, found {ref}", ref.span)
    point = g.frame.translation
    if relation.axis is not None:
        direction = np.eye(3)[("X", "Y", "Z").index(relation.axis)]
    else:
        about = relation.args[1]
        if isinstance(about, Direction):
            direction = np.array(about.vector)
        else:
            ga = _geom(world, about)
            f = ga.feature
            if isinstance(f, Face):
                direction, point = f.normal, f.center
            elif isinstance(f, CurvedSide):
                direction, point = f.axis, f.frame.translation
            elif f is None:
                obj = ga.resolved.obj if ga.resolved.obj is not None else ga.part.object((ga.resolved.subpart or ga.part).root)
                frame = ga.pose @ obj.frame
                direction, point = frame.axis(2), frame.translation
            else:
                raise LamaModelError(f"expected an axis (X, Y, Z, UP, DOWN, a face, a cylinder, a hole or a SIDE) in "
                                     f"{relation.kind}, found {about}, a point", about.span)
    rotation = relation.kind == "FREE-TO-ROTATE"
    if relation.value is None:
        probe = FREE_ROTATE_PROBE if rotation else FREE_MOVE_PROBE
        lo, hi = -probe, probe
    else:
        lo, hi = sorted((0.0, float(relation.value)))
    moving = (name,) + tuple(n for n in world.carried_by(name) if n != name)
    return Motion(moving, np.asarray(point, dtype=float), np.asarray(direction, dtype=float) / np.linalg.norm(direction),
                  rotation, lo, hi)


def motion_samples(motion: Motion, reach: float) -> np.ndarray:
    """The motion's parameters at which it is checked, from 0 outwards both
    ways, no point of a part within ``reach`` of the axis travelling more than
    :data:`FREE_MOTION_STEP` between two (translations: ``reach`` unused)."""
    per = reach if motion.rotation else 1.0
    out = [0.0]
    for end in (motion.hi, motion.lo):
        if end == 0.0:
            continue
        n = max(1, math.ceil(abs(end) * per / FREE_MOTION_STEP))
        out.extend(end * k / n for k in range(1, n + 1))
    return np.array(out)


def _free(relation: Relation, world: World) -> Verdict:
    """FREE-TO-MOVE / FREE-TO-ROTATE on the state: the part (and what it carries)
    moved over the motion's range meets nothing else of the cell beyond touching
    (OVERLAP_EPS), checked at poses :data:`FREE_MOTION_STEP` apart on exact
    geometry (true cylinders, bores as their n-gons)."""
    motion = motion_of(relation, world)
    placed = world.placed_all()
    index = IntersectionIndex([Solid.from_part(p.part, p.pose, name=n) for n, p in placed.items() if n not in motion.moving])
    movers = [Solid.from_part(placed[n].part, placed[n].pose, name=n) for n in motion.moving]
    reach = 0.0
    for m in movers:
        b = m.bounds()
        corners = np.array([[x, y, z] for x in (b.lo[0], b.hi[0]) for y in (b.lo[1], b.hi[1]) for z in (b.lo[2], b.hi[2])])
        rel = corners - motion.point
        reach = max(reach, float(np.linalg.norm(rel - np.outer(rel @ motion.direction, motion.direction), axis=1).max()))
    worst = 0.0
    first = None
    samples = motion_samples(motion, reach)
    # Each sense is followed outwards from 0 to its first meeting.
    for sense in (samples[samples >= 0.0], samples[samples <= 0.0][::-1] if motion.lo < 0 else samples[:0]):
        for t in sorted(sense, key=abs):
            d = motion.displacement(float(t))
            hits = [h for m in movers for h in index.query(m.moved(d), ignore=motion.moving)]
            if hits:
                deepest = max(hits, key=lambda h: h.depth)
                worst = max(worst, deepest.depth)
                if first is None or abs(t) < abs(first[0]):
                    first = (float(t), deepest)
                break
    if first is None:
        return Verdict(True, 0.0, 0.0)
    t, hit = first
    if motion.rotation:
        what = _finding(f"{hit.solid_a} meets {hit.solid_b} ({hit.label_b}) turned {math.degrees(t):.4g} deg "
                        f"(the turn spans {math.degrees(motion.lo):.4g} to {math.degrees(motion.hi):.4g} deg), ",
                        hit.depth, " deep")
    else:
        what = _finding(f"{hit.solid_a} meets {hit.solid_b} ({hit.label_b}) moved ", t, " (the motion spans ",
                        motion.lo, " to ", motion.hi, "), ", hit.depth, " deep")
    return Verdict(False, max(worst, 2 * RELATION_LENGTH_EPS), 0.0, (what,))
