"""FINDSPACE with orientations, exact in the plane (beyond thesis III.3.2).

The thesis's FINDSPACE (III.3.2, :mod:`lama.spatial.findspace`) works on
axis-aligned boxes and "would not find the position shown in Fig. 3.6": a
long object that fits only turned, between obstacles.  Appendix 2 (A2.4)
proposes finding where a cube fits and then the legal orientations there.  LAMA
does better: for each orientation theta of the target it computes the exact
configuration-space obstacles -- each obstacle's convex footprint grown by the
target's footprint turned by theta (a Minkowski sum of convex polygons) -- and
the free point nearest the wanted one, exactly:

    the nearest point of the closed free set to p is p itself when p is free,
    else a point of the free set's boundary; the boundary is made of pieces of
    the grown obstacles' edges and of the region's sides, and the point of such
    a piece nearest p is p's projection on its line or an end of the piece --
    an edge's end or a crossing of two edges.  So the candidates are p, the
    projections of p on every edge, every polygon vertex and every crossing of
    two edges; the nearest free candidate is the answer.

Touching is legal (:data:`lama.tolerances.OVERLAP_EPS`): a candidate is blocked
only when it lies inside a grown obstacle by more than that.  Footprints are
convex: a target or obstacle footprint is the convex hull of the projection of
its convex pieces, which is exact for upright prisms and conservative otherwise
(a target's notches and holes are not used to fit around obstacles).

The search is pruned without changing its answer, so that a crowded cell, a
part of many pieces or a cylinder of hundreds of sides stays quick: Minkowski
sums by the edge merge (O(n + m)); obstacles inside another, or not reaching
the region, never grown; candidates checked nearest first, each only against
the grown obstacles whose bounding boxes hold it; crossings only of edges of
different polygons with overlapping boxes (a sweep along x).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lama.spatial.boxes import Box
from lama.tolerances import (DIVISION_FLOOR, OVERLAP_EPS, REGION_EDGE_EPS, RELATION_LENGTH_EPS, ROUNDING_ANGLE,
                             ROUNDING_AREA, ROUNDING_LENGTH)


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """The convex hull of 2-D points, counter-clockwise, no repeated or collinear points."""
    pts = np.unique(np.round(np.asarray(points, dtype=float), 15), axis=0)
    if len(pts) <= 2:
        return pts
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    xy = pts.tolist()  # Python floats: the same arithmetic, without numpy's per-element cost

    def chain(ordered: list[list[float]]) -> list[list[float]]:
        out: list[list[float]] = []
        for p in ordered:
            px, py = p
            while len(out) >= 2:
                (ox, oy), (ax, ay) = out[-2], out[-1]
                if (ax - ox) * (py - oy) - (ay - oy) * (px - ox) > ROUNDING_AREA:
                    break
                out.pop()
            out.append(p)
        return out

    lower = chain(xy)
    upper = chain(xy[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def minkowski_sum(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a (+) b`` of two convex polygons, as a convex polygon.

    The classic merge: walking both polygons' edges in the order of their
    directions visits the vertices of the sum in order, each a sum
    ``a_i + b_j``; two edges (one of each) parallel to within
    :data:`lama.tolerances.ROUNDING_ANGLE` are put in the order their cross
    product says, not their rounded angles.  The walk is then made what
    :func:`convex_hull_2d` returns: rounded, its repeated and collinear points
    dropped, starting at its lowest x (then y).  O(n + m).  Polygons of fewer
    than three vertices, or not counter-clockwise, take the hull of every sum.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    n, m = len(a), len(b)
    turn_a = _turning(a) if n >= 3 else None
    turn_b = _turning(b) if m >= 3 else None
    if turn_a is None or turn_b is None:
        return convex_hull_2d((a[:, None, :] + b[None, :, :]).reshape(-1, 2))
    (sa, angle_a), (sb, angle_b) = turn_a, turn_b
    edges = np.vstack([np.roll(a, -1, axis=0) - a, np.roll(b, -1, axis=0) - b])
    edges = np.vstack([np.roll(edges[:n], -sa, axis=0), np.roll(edges[n:], -sb, axis=0)])
    angles = np.concatenate([angle_a, angle_b])
    order = np.argsort(angles, kind="stable")
    # Neighbours in the merge, of different polygons, nearly parallel: the
    # cross product orders them (a left turn from the first to the second).
    ordered = angles[order]
    close = np.nonzero((np.diff(ordered) < ROUNDING_ANGLE) & ((order[:-1] < n) != (order[1:] < n)))[0]
    for t in close:
        e, f = edges[order[t]], edges[order[t + 1]]
        if e[0] * f[1] - e[1] * f[0] < 0.0:
            order[t], order[t + 1] = order[t + 1], order[t]
    of_a = order < n
    step_a = np.concatenate([[0], np.cumsum(of_a)])[:-1]
    step_b = np.concatenate([[0], np.cumsum(~of_a)])[:-1]
    walk = a[(sa + step_a) % n] + b[(sb + step_b) % m]
    ring = _convex_ring(walk)
    return ring if ring is not None else convex_hull_2d(walk)


def _convex_ring(ring: np.ndarray) -> np.ndarray | None:
    """A counter-clockwise ring of points in convex position (up to repeated,
    collinear and rounding-reflex points) as :func:`convex_hull_2d` gives its
    hull; None if it is not such a ring."""
    pts = np.round(ring, 15)
    while True:
        if len(pts) < 3:
            return None
        o, p = np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0)
        turn = (pts[:, 0] - o[:, 0]) * (p[:, 1] - o[:, 1]) - (pts[:, 1] - o[:, 1]) * (p[:, 0] - o[:, 0])
        drop = turn <= ROUNDING_AREA
        if not drop.any():
            break
        if drop.all():
            return None
        pts = pts[~(drop & ~np.roll(drop, 1))]  # the first of each run, then look again
    start = int(np.lexsort((pts[:, 1], pts[:, 0]))[0])
    return np.roll(pts, -start, axis=0)


def _turning(poly: np.ndarray) -> tuple[int, np.ndarray] | None:
    """The lowest vertex of a convex CCW polygon and its edges' directions from
    there (radians, increasing in [0, 2 pi)); None when they do not increase."""
    start = int(np.lexsort((poly[:, 0], poly[:, 1]))[0])
    ring = np.roll(poly, -start, axis=0)
    edge = np.roll(ring, -1, axis=0) - ring
    angle = np.arctan2(edge[:, 1], edge[:, 0])
    angle = np.where(angle < 0.0, angle + 2.0 * np.pi, angle)
    if np.any(np.diff(angle) < 0.0):
        return None
    return start, angle


def _inside_depth(poly: np.ndarray, points: np.ndarray) -> np.ndarray:
    """For each point, how far inside the convex CCW polygon it is (< 0 outside)."""
    return _depth(*_edge_lines(poly), points)


def _edge_lines(poly: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A convex CCW polygon's edges as lines: a point of each and its outward unit normal."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    edge = b - a
    normal = np.column_stack([edge[:, 1], -edge[:, 0]])  # outward for CCW
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    return a, normal


def _depth(a: np.ndarray, normal: np.ndarray, points: np.ndarray) -> np.ndarray:
    """How far inside the polygon of edge lines ``a``, ``normal`` each point is."""
    # Signed distance to each edge's line, positive outside; depth = -(the largest).
    dist = np.einsum("pkj,kj->pk", points[:, None, :] - a[None, :, :], normal)
    return -dist.max(axis=1)


@dataclass(frozen=True)
class RotatedFit:
    """The nearest legal position found at one orientation."""

    point: np.ndarray
    distance: float
    candidates: int


def nearest_free_point(region: Box, obstacles: Sequence[np.ndarray], target: np.ndarray,
                       point: Sequence[float], limit: float = np.inf,
                       bounds: Box | None = None, within: np.ndarray | None = None,
                       touch: Sequence[int] = ()) -> RotatedFit | None:
    """The legal reference point nearest ``point`` at one orientation, or None.

    ``target`` is the target's footprint (convex, CCW) relative to its reference
    point; ``obstacles`` the obstacles' convex footprints; the target must lie in
    ``region`` (a 2-D box).  Only obstacles whose grown footprint comes within
    ``limit`` of ``point`` are considered (the caller's best distance so far).
    ``bounds``, if given, further bounds the reference point itself (a 2-D box);
    ``within``, a convex CCW polygon (of at least three points), too: the
    reference point must lie in it (to :data:`lama.tolerances.ROUNDING_LENGTH`),
    so a constraint's range of positions, which need not be aligned with the
    axes, narrows the search exactly -- its edges are boundary pieces like the
    region's sides, and so are among the candidates.  ``touch`` names obstacles
    (indices into ``obstacles``) of which the target must touch one: the
    reference point lies on that obstacle's grown boundary (inside it by at most
    ``OVERLAP_EPS``, outside by at most :data:`lama.tolerances.RELATION_LENGTH_EPS`).
    Every point of such a boundary nearest ``point`` is a candidate already, so
    the answer is still the exact nearest.
    """
    p = np.asarray(point, dtype=float)
    tlo, thi = target.min(axis=0), target.max(axis=0)
    rlo = region.lo[:2] - tlo
    rhi = region.hi[:2] - thi
    if bounds is not None:
        rlo = np.maximum(rlo, bounds.lo[:2])
        rhi = np.minimum(rhi, bounds.hi[:2])
    if within is not None:
        within = np.asarray(within, dtype=float)
        if len(within) < 3:
            return None
        rlo = np.maximum(rlo, within.min(axis=0))
        rhi = np.minimum(rhi, within.max(axis=0))
    if np.any(rlo > rhi):
        return None
    touch = tuple(int(i) for i in touch)
    if touch and not obstacles:
        return None
    # Every legal point lies in the rectangle [rlo, rhi]: none is nearer p than
    # the rectangle is (up to the rounding REGION_EDGE_EPS admits).
    to_region = float(np.linalg.norm(p - np.clip(p, rlo, rhi))) - ROUNDING_LENGTH
    if to_region > limit:
        return None
    # Widen the search radius until the answer lies within it: only obstacles
    # whose grown bounds come within the radius can block or shape it.
    if not obstacles:
        return _nearest(p, rlo, rhi, [], limit, within)
    lows = np.array([ob.min(axis=0) for ob in obstacles]) - thi
    highs = np.array([ob.max(axis=0) for ob in obstacles]) - tlo
    gaps = np.linalg.norm(np.maximum(np.maximum(lows - p, p - highs), 0.0), axis=1)
    # A grown obstacle that does not reach the rectangle neither blocks nor
    # shapes a legal point (its edges lie outside): it is never grown.
    apart = np.any((highs < rlo - ROUNDING_LENGTH) | (lows > rhi + ROUNDING_LENGTH), axis=1)
    gaps[apart] = np.inf
    # An obstacle inside another changes no point's legality: never grown.
    gaps[_covered(obstacles)] = np.inf
    if touch:
        # An obstacle to touch is grown first: only its boundary is legal.
        t = np.array(touch)
        gaps[t] = np.where(apart[t], np.inf, 0.0)
        if np.all(np.isinf(gaps[t])):
            return None
    reach = float(np.linalg.norm(thi - tlo))
    radius = min(limit, 2.0 * reach)
    # Once the radius takes in the whole rectangle, every obstacle that can
    # block or shape a legal point is grown.
    far = float(np.linalg.norm(np.maximum(np.abs(p - rlo), np.abs(p - rhi))))
    grown: dict[int, np.ndarray] = {}
    while True:
        for i in np.nonzero(gaps <= radius)[0]:
            if i not in grown:
                grown[i] = minkowski_sum(obstacles[i], -target)
        last = radius >= limit or radius >= far
        if to_region > radius and not last:
            # No legal point lies within this radius: widen it at once.
            radius = min(limit, 2.0 * radius)
            continue
        wider = min(limit, 2.0 * radius)
        if not last and not np.any((gaps > radius) & (gaps <= wider)):
            # The wider radius grows no other obstacle: its search finds what
            # this one would, and more.
            radius = wider
            continue
        live = [i for i, g in grown.items() if len(g) >= 3]
        touching = [k for k, i in enumerate(live) if i in touch] if touch else None
        if touch and not touching:
            return None
        fit = _nearest(p, rlo, rhi, [grown[i] for i in live], radius, within, touching)
        if fit is not None and fit.distance <= radius:
            return fit
        if last:
            return fit if (fit is not None and fit.distance <= limit) else None
        radius = wider


#: The last few obstacle lists :func:`_covered` was asked about (FINDSPACE asks
#: about the same list at every orientation), with the answer: the lists are
#: kept, so their arrays' ids name them while they are here.
_COVERED_CACHE: list[tuple[tuple[int, ...], list[np.ndarray], np.ndarray]] = []
_COVERED_CACHE_SIZE = 4


def _covered(obstacles: Sequence[np.ndarray]) -> np.ndarray:
    """Which obstacle footprints lie inside another (within ROUNDING_LENGTH);
    of two equal ones, the later.

    A point inside a convex polygon A inside B is at least as deep in B, so
    with A dropped every point keeps its legality: A only adds candidates,
    none legal unless B's own are there too.
    """
    key = tuple(map(id, obstacles))
    for k, _, answer in _COVERED_CACHE:
        if k == key:
            return answer
    polys = [np.asarray(o, dtype=float) for o in obstacles]
    n = len(polys)
    covered = np.zeros(n, dtype=bool)
    real = np.array([len(q) >= 3 for q in polys])
    if real.sum() > 1:
        lo = np.array([q.min(axis=0) if len(q) else np.full(2, np.inf) for q in polys])
        hi = np.array([q.max(axis=0) if len(q) else np.full(2, -np.inf) for q in polys])
        # boxed[i, j]: i's box lies in j's.
        boxed = np.all((lo[:, None, :] >= lo[None, :, :] - ROUNDING_LENGTH)
                       & (hi[:, None, :] <= hi[None, :, :] + ROUNDING_LENGTH), axis=2)
        boxed &= real[:, None] & real[None, :]
        np.fill_diagonal(boxed, False)
        inside = np.zeros_like(boxed)
        for j in np.nonzero(boxed.any(axis=0))[0]:
            a, normal = _edge_lines(polys[j])
            c = np.einsum("kj,kj->k", a, normal)
            cands = np.nonzero(boxed[:, j])[0]
            verts = np.vstack([polys[i] for i in cands])
            out = (verts @ normal.T - c).max(axis=1)  # each vertex's largest distance outside j
            starts = np.concatenate([[0], np.cumsum([len(polys[i]) for i in cands])[:-1]])
            inside[cands, j] = np.maximum.reduceat(out, starts) <= ROUNDING_LENGTH
        # Covered: inside another that is not inside it, or inside an equal earlier one.
        order = np.arange(n)
        covered = np.any(inside & (~inside.T | (order[None, :] < order[:, None])), axis=1)
    _COVERED_CACHE.insert(0, (key, list(obstacles), covered))
    del _COVERED_CACHE[_COVERED_CACHE_SIZE:]
    return covered


#: Grown obstacles of at least this many edges are tested coarsely first (see
#: ``deep_enough`` in :func:`_nearest`).
_COARSE_EDGES = 48

#: Candidates checked for legality at a time, nearest first (the batch doubles
#: each time none of a batch is legal): most searches end in the first batch.
_FIRST_BATCH = 64


def _nearest(p: np.ndarray, rlo: np.ndarray, rhi: np.ndarray, grown: list[np.ndarray],
             limit: float, within: np.ndarray | None = None,
             touching: list[int] | None = None) -> RotatedFit | None:
    """The nearest legal candidate among ``grown`` obstacles (see the module docstring).

    The same answer as checking every candidate, found with less work: the
    candidates are checked nearest first and the first legal one ends the
    search; a point is checked against a grown obstacle only when it lies in
    the region and in the obstacle's bounding box (elsewhere it cannot be
    inside it); two edges are crossed only when they belong to different
    polygons (a convex polygon's own edges meet only at its vertices, which are
    candidates already), come nearer p than the best so far, reach the region
    and have overlapping bounding boxes.
    """
    glo = np.array([g.min(axis=0) for g in grown]).reshape(-1, 2)
    ghi = np.array([g.max(axis=0) for g in grown]).reshape(-1, 2)
    # Each grown obstacle's disks about its vertices' mean: a point nearer the
    # centre than the inner radius (less OVERLAP_EPS and rounding) is inside it
    # by more than OVERLAP_EPS; one beyond the outer radius is outside it.
    lines = [_edge_lines(g) for g in grown]
    centre = np.array([g.mean(axis=0) for g in grown]).reshape(-1, 2)
    inner = np.array([_depth(*ln, c[None, :])[0] for ln, c in zip(lines, centre)]) - OVERLAP_EPS - ROUNDING_LENGTH
    outer = np.array([np.linalg.norm(g - c, axis=1).max() for g, c in zip(grown, centre)]) + ROUNDING_LENGTH

    within_lines = _edge_lines(within) if within is not None else None

    def legal(pts: np.ndarray) -> np.ndarray:
        ok = np.all((pts >= rlo - REGION_EDGE_EPS) & (pts <= rhi + REGION_EDGE_EPS), axis=1)
        if within_lines is not None:
            ok &= _depth(*within_lines, pts) >= -ROUNDING_LENGTH
        if touching is not None:
            on = np.zeros(len(pts), dtype=bool)
            for k in touching:
                d = _depth(*lines[k], pts)
                on |= d >= -RELATION_LENGTH_EPS
            ok &= on
        inside = np.all((pts[:, None, :] >= glo[None, :, :]) & (pts[:, None, :] <= ghi[None, :, :]), axis=2)
        for k in np.nonzero((inside & ok[:, None]).any(axis=0))[0]:
            near = np.nonzero(ok & inside[:, k])[0]
            if not len(near):
                continue
            r = np.linalg.norm(pts[near] - centre[k], axis=1)
            ok[near[r < inner[k]]] = False
            test = near[(r >= inner[k]) & (r <= outer[k])]
            if len(test):
                ok[test] = deep_enough(k, pts[test])
        return ok

    coarse: dict[int, tuple] = {}

    def deep_enough(k: int, pts: np.ndarray) -> np.ndarray:
        """Whether each point is legal for grown obstacle k (depth <= OVERLAP_EPS).

        A polygon of many edges is first tested against every s-th of its
        edges' lines (a point outside one of them by more than -OVERLAP_EPS
        is outside all by as much: legal) and against the polygon of every
        s-th vertex, inscribed in it (a point deeper in that is deeper in
        the polygon: blocked); only the points between take every edge.
        """
        a, normal = lines[k]
        if len(a) < _COARSE_EDGES:
            return _depth(a, normal, pts) <= OVERLAP_EPS
        if k not in coarse:
            step = int(math.isqrt(len(a)))
            coarse[k] = ((a[::step], normal[::step]), _edge_lines(grown[k][::step]))
        some, inscribed = coarse[k]
        ok = _depth(*some, pts) <= OVERLAP_EPS
        rest = np.nonzero(~ok)[0]
        if len(rest):
            blocked = _depth(*inscribed, pts[rest]) > OVERLAP_EPS + ROUNDING_LENGTH
            rest = rest[~blocked]
            ok[rest] = _depth(a, normal, pts[rest]) <= OVERLAP_EPS
        return ok

    def first_legal(pts: np.ndarray, dist: np.ndarray, order: np.ndarray) -> tuple[float, np.ndarray | None]:
        """The first legal point in ``order`` (nearest first, ties in the given order)."""
        at, size = 0, _FIRST_BATCH
        while at < len(order):
            batch = order[at : at + size]
            ok = legal(pts[batch])
            if ok.any():
                k = batch[int(np.argmax(ok))]
                return float(dist[k]), pts[k]
            at += size
            size *= 2
        return np.inf, None

    count = 1
    if legal(p[None, :])[0]:
        return RotatedFit(p, 0.0, count)
    rect = np.array([[rlo[0], rlo[1]], [rhi[0], rlo[1]], [rhi[0], rhi[1]], [rlo[0], rhi[1]]])
    segments = [rect] + grown + ([within] if within is not None else [])
    owner = np.concatenate([np.full(len(s), k) for k, s in enumerate(segments)])
    starts = np.vstack(segments)
    ends = np.vstack([np.roll(s, -1, axis=0) for s in segments])
    d = ends - starts
    length2 = np.maximum(np.einsum("ij,ij->i", d, d), DIVISION_FLOOR)
    t = np.clip(np.einsum("ij,ij->i", p - starts, d) / length2, 0.0, 1.0)
    feet = starts + t[:, None] * d
    first = np.vstack([feet, starts, np.clip(p, rlo, rhi)[None, :]])
    count += len(first)
    first_dist = np.linalg.norm(first - p, axis=1)
    best_d, best_p = first_legal(first, first_dist, np.argsort(first_dist, kind="stable"))
    # Crossings of two edges, only of edges that come nearer p than the best so
    # far and whose bounding boxes reach the region.
    elo = np.minimum(starts, ends) - ROUNDING_LENGTH
    ehi = np.maximum(starts, ends) + ROUNDING_LENGTH
    near_edge = (np.linalg.norm(feet - p, axis=1) < min(best_d, limit)) \
        & np.all((ehi >= rlo) & (elo <= rhi), axis=1)
    idx = np.nonzero(near_edge)[0]
    rows: list[np.ndarray] = []
    cols: list[np.ndarray] = []
    points: list[np.ndarray] = []
    for bi, bj in _overlapping_pairs(idx, owner, elo, ehi):
        s0, d0, s1, d1 = starts[bi], d[bi], starts[bj], d[bj]
        denom = d0[:, 0] * d1[:, 1] - d0[:, 1] * d1[:, 0]
        diff = s1 - s0
        with np.errstate(divide="ignore", invalid="ignore"):
            u = (diff[:, 0] * d1[:, 1] - diff[:, 1] * d1[:, 0]) / denom
            v = (diff[:, 0] * d0[:, 1] - diff[:, 1] * d0[:, 0]) / denom
        ok = (np.abs(denom) > ROUNDING_AREA) & (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1)
        if ok.any():
            rows.append(bi[ok])
            cols.append(bj[ok])
            points.append(s0[ok] + u[ok][:, None] * d0[ok])
    if points:
        crossings = np.vstack(points)
        i, j = np.concatenate(rows), np.concatenate(cols)
        count += len(crossings)
        cross_dist = np.linalg.norm(crossings - p, axis=1)
        # Only a crossing nearer than the best so far can replace it; ties
        # are taken in the order of the edges' indices.
        order = np.lexsort((j, i, cross_dist))
        order = order[cross_dist[order] < best_d]
        cd, cp = first_legal(crossings, cross_dist, order)
        if cd < best_d:
            best_d, best_p = cd, cp
    if best_p is None:
        return None
    return RotatedFit(best_p, best_d, count)


#: Edge pairs crossed at a time (bounds the temporaries' memory).
_PAIR_BLOCK = 1 << 18


def _overlapping_pairs(idx: np.ndarray, owner: np.ndarray, elo: np.ndarray, ehi: np.ndarray):
    """The pairs ``(i, j)``, ``i < j``, of the edges ``idx`` of different
    polygons (``owner``) whose bounding boxes (``elo``..``ehi``) overlap, as
    blocks of two index arrays (at most :data:`_PAIR_BLOCK` pairs looked at a
    block).

    A sweep along x: sorted by their boxes' left sides, an edge's box overlaps
    in x those of the edges after it that start before its right side.
    """
    if len(idx) < 2:
        return
    order = idx[np.argsort(elo[idx, 0], kind="stable")]
    left = elo[order, 0]
    ends = np.searchsorted(left, ehi[order, 0], side="right")
    counts = np.maximum(ends - np.arange(len(order)) - 1, 0)
    total = np.concatenate([[0], np.cumsum(counts)])
    at = 0
    while at < len(order):
        # The edges from ``at`` whose partners make up about one block.
        stop = max(at + 1, int(np.searchsorted(total, total[at] + _PAIR_BLOCK, side="right")) - 1)
        stop = min(stop, len(order))
        n = counts[at:stop]
        if n.sum():
            first = np.repeat(np.arange(at, stop), n)
            second = first + 1 + np.arange(len(first)) - np.repeat(np.cumsum(n) - n, n)
            a, b = order[first], order[second]
            keep = (owner[a] != owner[b]) & (elo[a, 1] <= ehi[b, 1]) & (ehi[a, 1] >= elo[b, 1])
            a, b = a[keep], b[keep]
            if len(a):
                yield np.minimum(a, b), np.maximum(a, b)
        at = stop
