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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lama.spatial.boxes import Box
from lama.tolerances import DIVISION_FLOOR, OVERLAP_EPS, REGION_EDGE_EPS, ROUNDING_AREA


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """The convex hull of 2-D points, counter-clockwise, no repeated or collinear points."""
    pts = np.unique(np.round(np.asarray(points, dtype=float), 15), axis=0)
    if len(pts) <= 2:
        return pts
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[np.ndarray] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= ROUNDING_AREA:
            lower.pop()
        lower.append(p)
    upper: list[np.ndarray] = []
    for p in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= ROUNDING_AREA:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def minkowski_sum(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a (+) b`` of two convex polygons, as a convex polygon."""
    sums = (a[:, None, :] + b[None, :, :]).reshape(-1, 2)
    return convex_hull_2d(sums)


def _inside_depth(poly: np.ndarray, points: np.ndarray) -> np.ndarray:
    """For each point, how far inside the convex CCW polygon it is (< 0 outside)."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    edge = b - a
    normal = np.column_stack([edge[:, 1], -edge[:, 0]])  # outward for CCW
    normal /= np.linalg.norm(normal, axis=1)[:, None]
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
                       bounds: Box | None = None) -> RotatedFit | None:
    """The legal reference point nearest ``point`` at one orientation, or None.

    ``target`` is the target's footprint (convex, CCW) relative to its reference
    point; ``obstacles`` the obstacles' convex footprints; the target must lie in
    ``region`` (a 2-D box).  Only obstacles whose grown footprint comes within
    ``limit`` of ``point`` are considered (the caller's best distance so far).
    ``bounds``, if given, further bounds the reference point itself (a 2-D box).
    """
    p = np.asarray(point, dtype=float)
    tlo, thi = target.min(axis=0), target.max(axis=0)
    rlo = region.lo[:2] - tlo
    rhi = region.hi[:2] - thi
    if bounds is not None:
        rlo = np.maximum(rlo, bounds.lo[:2])
        rhi = np.minimum(rhi, bounds.hi[:2])
    if np.any(rlo > rhi):
        return None
    # Widen the search radius until the answer lies within it: only obstacles
    # whose grown bounds come within the radius can block or shape it.
    if not obstacles:
        return _nearest(p, rlo, rhi, [], limit)
    lows = np.array([ob.min(axis=0) for ob in obstacles]) - thi
    highs = np.array([ob.max(axis=0) for ob in obstacles]) - tlo
    gaps = np.linalg.norm(np.maximum(np.maximum(lows - p, p - highs), 0.0), axis=1)
    reach = float(np.linalg.norm(thi - tlo))
    radius = min(limit, 2.0 * reach)
    span = float(np.linalg.norm(region.hi[:2] - region.lo[:2]))
    grown: dict[int, np.ndarray] = {}
    while True:
        for i in np.nonzero(gaps <= radius)[0]:
            if i not in grown:
                grown[i] = minkowski_sum(obstacles[i], -target)
        fit = _nearest(p, rlo, rhi, [g for g in grown.values() if len(g) >= 3], radius)
        if fit is not None and fit.distance <= radius:
            return fit
        if radius >= limit or radius > span:
            return fit if (fit is not None and fit.distance <= limit) else None
        radius = min(limit, 2.0 * radius)


def _nearest(p: np.ndarray, rlo: np.ndarray, rhi: np.ndarray, grown: list[np.ndarray],
             limit: float) -> RotatedFit | None:
    """The nearest legal candidate among ``grown`` obstacles (see the module docstring)."""
    def legal(pts: np.ndarray) -> np.ndarray:
        ok = np.all((pts >= rlo - REGION_EDGE_EPS) & (pts <= rhi + REGION_EDGE_EPS), axis=1)
        for g in grown:
            ok &= _inside_depth(g, pts) <= OVERLAP_EPS
        return ok

    def best_of(pts: np.ndarray) -> tuple[float, np.ndarray | None]:
        ok = legal(pts)
        if not ok.any():
            return np.inf, None
        dist = np.linalg.norm(pts - p, axis=1)
        dist[~ok] = np.inf
        k = int(np.argmin(dist))
        return float(dist[k]), pts[k]

    count = 1
    if legal(p[None, :])[0]:
        return RotatedFit(p, 0.0, count)
    rect = np.array([[rlo[0], rlo[1]], [rhi[0], rlo[1]], [rhi[0], rhi[1]], [rlo[0], rhi[1]]])
    segments = [rect] + grown
    starts = np.vstack(segments)
    ends = np.vstack([np.roll(s, -1, axis=0) for s in segments])
    d = ends - starts
    length2 = np.maximum(np.einsum("ij,ij->i", d, d), DIVISION_FLOOR)
    t = np.clip(np.einsum("ij,ij->i", p - starts, d) / length2, 0.0, 1.0)
    feet = starts + t[:, None] * d
    first = np.vstack([feet, starts, np.clip(p, rlo, rhi)[None, :]])
    count += len(first)
    best_d, best_p = best_of(first)
    # Crossings of two edges, only of edges that come nearer p than the best so far.
    near_edge = np.linalg.norm(feet - p, axis=1) < min(best_d, limit)
    idx = np.nonzero(near_edge)[0]
    if len(idx) > 1:
        s0, d0 = starts[idx][:, None, :], d[idx][:, None, :]
        s1, d1 = starts[idx][None, :, :], d[idx][None, :, :]
        denom = d0[..., 0] * d1[..., 1] - d0[..., 1] * d1[..., 0]
        diff = s1 - s0
        with np.errstate(divide="ignore", invalid="ignore"):
            u = (diff[..., 0] * d1[..., 1] - diff[..., 1] * d1[..., 0]) / denom
            v = (diff[..., 0] * d0[..., 1] - diff[..., 1] * d0[..., 0]) / denom
        ok = (np.abs(denom) > ROUNDING_AREA) & (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1)
        i, j = np.nonzero(np.triu(ok, 1))
        if len(i):
            crossings = starts[idx][i] + u[i, j][:, None] * d[idx][i]
            count += len(crossings)
            cd, cp = best_of(crossings)
            if cd < best_d:
                best_d, best_p = cd, cp
    if best_p is None:
        return None
    return RotatedFit(best_p, best_d, count)
