"""The small kernels every check of the path layer shares: coal's distance
request, the broad phase over piece bounds, convex hulls handed to coal and
the reusable shapes of swept pieces.

Coal's GJK and EPA run to :data:`lama.tolerances.LENGTH_EPS` (as in
:mod:`lama.spatial.intersection`); two pieces collide when their penetration
depth exceeds :data:`lama.tolerances.OVERLAP_EPS`.
"""

from __future__ import annotations

import coal
import numpy as np
from scipy.spatial import ConvexHull, QhullError

from lama.errors import LamaInternalError
from lama.geometry.convex import ConvexPolyhedron
from lama.tolerances import LENGTH_EPS, OVERLAP_EPS


#: Facets of at most this many triangles keep Qhull's triangulation: a
#: structural bound on a vertex's neighbours per facet, far below coal's limit.
_FAN_MAX = 16


def distance_request() -> coal.DistanceRequest:
    """Coal's signed distance, GJK and EPA to ``LENGTH_EPS``."""
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    req.gjk_tolerance = LENGTH_EPS
    req.epa_tolerance = LENGTH_EPS
    return req


def overlapping_pairs(lo: np.ndarray, hi: np.ndarray, olo: np.ndarray, ohi: np.ndarray) -> np.ndarray:
    """Pairs (mover piece, obstacle piece) whose bounds overlap by more than
    ``OVERLAP_EPS`` on every axis, ordered by mover piece then obstacle piece."""
    if len(olo) == 0:
        return np.zeros((0, 2), dtype=np.intp)
    ov = np.minimum(hi[:, None, :], ohi[None, :, :]) - np.maximum(lo[:, None, :], olo[None, :, :])
    return np.argwhere(np.all(ov > OVERLAP_EPS, axis=2))


def coal_hull(points: np.ndarray):
    """The convex hull of ``points`` as a ``coal.Convex`` (its vertices are input points).

    Qhull (through scipy, which reports a degenerate input instead of crashing)
    finds the facets; each facet of more than three vertices (Qhull
    triangulates a merged facet into triangles that share its hyperplane bit
    for bit) of more than ``_FAN_MAX`` triangles is given to coal as a zig-zag
    strip round its boundary, not Qhull's fan: coal refuses a vertex with too many neighbours, and a fan over
    a fine polygon's end face has hundreds.  The strip keeps every boundary
    edge, so the neighbour graph coal climbs for support points holds the
    polytope's edges.
    """
    try:
        hull = ConvexHull(points)
    except QhullError:
        try:  # nearly flat: joggle to find the facets; the vertices stay input points
            hull = ConvexHull(points, qhull_options="QJ")
        except QhullError as e:  # no volume at all: a broken invariant (pieces have volume)
            raise LamaInternalError(f"a swept piece has no volume: {e}") from None
    idx = hull.vertices
    remap = np.full(len(points), -1, dtype=np.intp)
    remap[idx] = np.arange(len(idx))
    eq = hull.equations
    order = np.lexsort(eq.T[::-1])
    step = np.any(eq[order][1:] != eq[order][:-1], axis=1)
    group = np.concatenate([[0], np.cumsum(step)])
    bounds = np.concatenate([[0], np.flatnonzero(step) + 1, [len(order)]])
    sizes = np.diff(bounds)
    facet = np.empty(len(order), dtype=np.intp)
    facet[order] = group
    simplices = hull.simplices
    small = sizes[facet] <= _FAN_MAX
    triangles = [tuple(t) for t in remap[simplices[small]].tolist()]
    for f in np.flatnonzero(sizes > _FAN_MAX):
        members = order[bounds[f]:bounds[f + 1]]
        ids = np.unique(simplices[members])
        p = points[ids]
        n = eq[members[0], :3]
        u = _perpendicular(n)
        w = np.cross(n, u)
        rel = p - p.mean(axis=0)
        loop = remap[ids[np.argsort(np.arctan2(rel @ w, rel @ u))]].tolist()
        left, right = 0, len(loop) - 1
        while right - left >= 2:
            triangles.append((loop[left], loop[left + 1], loop[right]))
            left += 1
            if right - left >= 2:
                triangles.append((loop[left], loop[right - 1], loop[right]))
                right -= 1
    pts = coal.StdVec_Vec3s()
    pts.extend(list(np.ascontiguousarray(points[idx])))
    tris = coal.StdVec_Triangle()
    tris.extend([coal.Triangle(int(a), int(b), int(c)) for a, b, c in triangles])
    return coal.Convex(pts, tris)


def _perpendicular(n: np.ndarray) -> np.ndarray:
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, a)
    return u / np.linalg.norm(u)


def prism_template(poly: ConvexPolyhedron):
    """A ``coal.Convex`` for the volume ``poly`` sweeps under any translation.

    Its points are two copies of ``poly``'s vertices (written later by
    :func:`prism_at`: the piece at the start and at the end of the translation);
    its triangles are each copy's faces (zig-zag strips) and, for every edge, the
    quad joining the edge's two copies.  Coal uses the triangles only for the
    neighbour graph it climbs to find support points, and the climb is exact
    here: with the end copy a translate ``d`` of the start copy, a vertex no
    neighbour improves on is the best of its copy (each copy keeps the polytope's
    edges) and no better than its own copy in the other (they are joined), so it
    is the best of all: the support of ``hull(V, V + d)``, the exact swept volume
    (:func:`lama.spatial.swept.translation_hull`).  Built once per piece; the
    clones :func:`prism_at` makes share nothing with it.
    """
    v = poly.vertices
    n = len(v)
    tris: list[tuple[int, int, int]] = []
    edges: set[tuple[int, int]] = set()
    for f in poly.faces:
        for a, b in zip(f, f[1:] + f[:1]):
            edges.add((min(a, b), max(a, b)))
        left, right = 0, len(f) - 1
        while right - left >= 2:
            tris.append((f[left], f[left + 1], f[right]))
            left += 1
            if right - left >= 2:
                tris.append((f[left], f[right - 1], f[right]))
                right -= 1
    tris += [(a + n, b + n, c + n) for a, b, c in tris]
    for a, b in sorted(edges):
        tris += [(a, b, b + n), (a, b + n, a + n)]
    # Two distinct copies at build time, so that no triangle is degenerate.
    span = float(np.ptp(v, axis=0).max()) or 1.0
    pts = coal.StdVec_Vec3s()
    pts.extend(list(np.ascontiguousarray(np.vstack([v, v + span * np.array([0.31, 0.37, 0.41])]))))
    tv = coal.StdVec_Triangle()
    tv.extend([coal.Triangle(int(a), int(b), int(c)) for a, b, c in tris])
    return coal.Convex(pts, tv)


def prism_at(template, start: np.ndarray, end: np.ndarray, radius: float = 0.0):
    """A clone of a :func:`prism_template` whose copies are at ``start`` and
    ``end`` (the piece's vertices, world, same order), swept by a sphere of
    ``radius`` (coal's swept-sphere radius: every point within it of the prism)."""
    shape = template.clone()
    pts = shape.points()  # a writable view of the clone's own points
    n = len(start)
    pts[:n] = start
    pts[n:] = end
    shape.computeLocalAABB()
    if radius > 0.0:
        shape.setSweptSphereRadius(float(radius))
    return shape


__all__ = ["coal_hull", "distance_request", "overlapping_pairs", "prism_at", "prism_template"]
