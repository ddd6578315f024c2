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
- ALIGNED&CENTERED: ALIGNED- and the centres on one normal line.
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
from lama.geometry.frame import Frame
from lama.geometry.links import faces_overlap
from lama.geometry.parts import Part, Resolved
from lama.geometry.primitives import CurvedSide, Cylinder, Face
from lama.spatial.intersection import Solid, distance
from lama.spatial.world import World
from lama.tolerances import DEGENERATE_EPS, DIVISION_FLOOR, OVERLAP_EPS, RELATION_ANGLE_EPS, RELATION_LENGTH_EPS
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


def _polygon_gap(mine: Face, theirs: Face) -> float:
    """How far ``mine``, projected on ``theirs``' plane, is from overlapping it."""
    if faces_overlap(mine, theirs, Frame.identity()):
        return 0.0
    inv = theirs.frame.inverse()
    c = inv.apply(mine.center)[:2]
    hu, hv = theirs.half_extent if theirs.radius == 0 else (theirs.radius, theirs.radius)
    gap_out = np.maximum(np.abs(c) - np.array([hu, hv]), 0.0)
    size = max(mine.half_extent) if mine.radius == 0 else mine.radius
    return max(float(np.linalg.norm(gap_out)) - size, RELATION_LENGTH_EPS * 2)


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
    args = [a if isinstance(a, Direction) else _geom(world, a) for a in relation.args]
    if kind in ("FACING+", "FACING-"):
        u, v = _orientation(args[0]), _orientation(args[1])
        ang = _angle(u, v if kind == "FACING+" else -v)
        return _verdict(0.0, ang, [_finding(f"orientation off by {math.degrees(ang):.4g} deg")], length_tol, angle_tol)
    if kind in ("AGAINST", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED"):
        return _planar(kind, args[0], args[1], length_tol, angle_tol)
    if kind == "OVERLAPS":
        a, b = _face(args[0], kind), _face(args[1], kind)
        gap = _polygon_gap(a, b)
        return _verdict(gap, 0.0, [_finding("faces apart by ", gap)] if gap else [], length_tol, angle_tol)
    if kind == "CONTACT":
        return _contact(args[0], args[1], world, length_tol)
    if kind in ORDER_RELATIONS or kind in WEAK_RELATIONS:
        axis, sense = ORDER_RELATIONS.get(kind) or WEAK_RELATIONS[kind]
        a, b = _bounds(args[0]), _bounds(args[1])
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
            gap = _polygon_gap(fa, fb)
            res = max(res, gap)
            if gap > 0:
                findings.append(_finding("faces do not overlap (apart by ", gap, ")"))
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


def _fits_in(rel: Relation, world: World, length_tol: float, angle_tol: float, partly: bool,
             fraction: float | None) -> Verdict:
    if rel.kind != "FITS-IN":
        raise LamaModelError(f"expected PARTLY to modify FITS-IN, found {rel.kind}", rel.span)
    peg_g, hole_g = _geom(world, rel.args[0]), _geom(world, rel.args[1])
    peg, pf = _cylinder(peg_g)
    hole, hf = _cylinder(hole_g)
    if not hole.negative:
        raise LamaModelError(f"expected a hole (CYL-HOLE) as the second argument of FITS-IN, found {hole_g.ref}", hole_g.ref.span)
    ha = hf.axis(2)
    ang = min(_angle(pf.axis(2), ha), _angle(pf.axis(2), -ha))
    # The peg's extent along the hole's axis, from the hole's centre.
    s = float(np.dot(pf.translation - hf.translation, ha))
    half = peg.length / 2.0 * abs(float(np.dot(pf.axis(2), ha)))
    lo, hi = max(s - half, -hole.length / 2.0), min(s + half, hole.length / 2.0)
    overlap = max(0.0, hi - lo)
    full = min(peg.length, hole.length)
    clearance = hole.radius - peg.radius
    # The bore is the hole's circumscribed n-gon (LANGUAGE.md 3): the peg's axis
    # may stray from the hole's by the clearance towards each flat, further
    # towards its corners.  Checked at both ends of the common length, which
    # also bounds the tilt the bore allows.
    n = hole.sides
    normals = np.column_stack([np.cos(2 * np.pi * np.arange(n) / n), np.sin(2 * np.pi * np.arange(n) / n)])
    inv = hf.inverse()
    lateral = 0.0
    if overlap > 0:
        cos_axis = float(np.dot(pf.axis(2), ha))
        for z in (lo, hi):
            t = (z - s) / cos_axis if abs(cos_axis) > DEGENERATE_EPS else 0.0
            d = inv.apply(pf.translation + t * pf.axis(2))[:2]
            lateral = max(lateral, float((normals @ d).max()))
    findings = []
    res = max(0.0, lateral - clearance)
    if clearance <= 0:
        res = max(res, -clearance + length_tol * 2)
        findings.append(_finding("the peg's radius is not below the hole's (by ", -clearance, ")"))
    elif lateral > clearance + length_tol:
        findings.append(_finding("the peg's axis is ", lateral, " towards the bore's wall, beyond the clearance ", clearance))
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


