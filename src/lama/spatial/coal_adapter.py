"""The one place LAMA speaks to coal, the collision library (thesis IV.1's narrow phase).

The thesis's INTERSECTION decides, for each pair of convex primitives, whether
and how far they overlap (IV.1, appendix 2).  LAMA hands that test to coal's
GJK and EPA; everything that builds a coal value is here, so the spatial model,
the path checks and both backends ask the same question the same way:

- :func:`distance_request`: a signed-distance request whose GJK and EPA run to
  :data:`lama.tolerances.LENGTH_EPS` (coal's default of 1e-6 reports gaps below
  a micrometre as contact).
- Shapes: :func:`box`, :func:`cylinder` (a true cylinder), :func:`convex` (a
  convex polyhedron from its own vertices and faces) and :func:`convex_hull`
  (the hull of a point cloud), and the reusable translation prism of a piece
  (:func:`prism_template`, :func:`prism_at`).
- Placements: :func:`placement` (a rotation and a translation) and
  :func:`placement_parts` (back to arrays).
- :class:`SignedDistance`: the signed distance of two placed shapes (the gap,
  or minus the penetration depth), with the normal and the nearest points of
  the last query.

Coal refuses a convex shape one of whose vertices has more than 255 neighbours
in its triangles, and a fan over a fine cylinder's end face (hundreds of
sides) gives its first vertex one for every side.  Every polygon is therefore
given to coal as a zig-zag strip round its boundary (:func:`_strip`): each
vertex gets at most four neighbours from a face, and every boundary edge is
kept, so the neighbour graph coal climbs for support points holds the
polytope's edges and the climb is exact.
"""

from __future__ import annotations

from typing import Sequence

import coal
import numpy as np
from scipy.spatial import ConvexHull, QhullError

from lama.errors import LamaInternalError
from lama.geometry.convex import ConvexPolyhedron
from lama.tolerances import LENGTH_EPS

#: Hull facets of at most this many triangles keep Qhull's triangulation: a
#: structural bound on a vertex's neighbours per facet, far below coal's limit.
_FAN_MAX = 16


# --- requests -------------------------------------------------------------------------


def distance_request(tolerance: float = LENGTH_EPS) -> coal.DistanceRequest:
    """Coal's signed distance, GJK and EPA run to ``tolerance`` (metres)."""
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    req.gjk_tolerance = tolerance
    req.epa_tolerance = tolerance
    return req


class SignedDistance:
    """The signed distance between two placed shapes, one request and result reused.

    Calling it gives coal's signed distance of shape ``a`` at placement ``pa``
    and shape ``b`` at ``pb``: the gap when apart, minus the penetration depth
    (the shortest translation that separates them) when they overlap.
    :meth:`normal` and :meth:`nearest_points` describe the last call.
    Not shared between threads.
    """

    __slots__ = ("_request", "_result")

    def __init__(self, tolerance: float = LENGTH_EPS):
        self._request = distance_request(tolerance)
        self._result = coal.DistanceResult()

    def __call__(self, a, pa: coal.Transform3s, b, pb: coal.Transform3s) -> float:
        self._result.clear()
        return float(coal.distance(a, pa, b, pb, self._request, self._result))

    def normal(self) -> np.ndarray:
        """The last call's unit normal, from ``a`` towards ``b`` (coal's convention)."""
        return np.array(self._result.normal, dtype=float)

    def nearest_points(self) -> tuple[np.ndarray, np.ndarray]:
        """The last call's nearest points on ``a`` and on ``b`` (world; the
        deepest points when they overlap)."""
        r = self._result
        return np.array(r.getNearestPoint1(), dtype=float), np.array(r.getNearestPoint2(), dtype=float)


# --- placements -----------------------------------------------------------------------


def placement(rotation=None, translation=None) -> coal.Transform3s:
    """A shape's placement: ``rotation`` (3x3, default none) then ``translation``
    (3, default none)."""
    if rotation is None and translation is None:
        return coal.Transform3s()
    r = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    t = np.zeros(3) if translation is None else np.asarray(translation, dtype=float)
    return coal.Transform3s(r, t)


def placement_parts(p: coal.Transform3s) -> tuple[np.ndarray, np.ndarray]:
    """(rotation, translation) of a placement, as new arrays."""
    return np.array(p.getRotation(), dtype=float), np.array(p.getTranslation(), dtype=float)


# --- shapes ---------------------------------------------------------------------------


def box(size: Sequence[float]) -> coal.Box:
    """An aligned box of full sizes ``(x, y, z)`` centred on its frame's origin."""
    x, y, z = (float(v) for v in size)
    return coal.Box(x, y, z)


def cylinder(radius: float, length: float) -> coal.Cylinder:
    """A true cylinder along its frame's z axis, centred on its origin."""
    return coal.Cylinder(float(radius), float(length))


def _strip(loop: Sequence[int]) -> list[tuple[int, int, int]]:
    """A polygon's triangles as a zig-zag strip round its boundary (see the module notes)."""
    out = []
    left, right = 0, len(loop) - 1
    while right - left >= 2:
        out.append((loop[left], loop[left + 1], loop[right]))
        left += 1
        if right - left >= 2:
            out.append((loop[left], loop[right - 1], loop[right]))
            right -= 1
    return out


def _convex(points: np.ndarray, triangles: Sequence[tuple[int, int, int]]) -> coal.Convex:
    pts = coal.StdVec_Vec3s()
    pts.extend(list(np.ascontiguousarray(points, dtype=float)))
    tris = coal.StdVec_Triangle()
    tris.extend([coal.Triangle(int(a), int(b), int(c)) for a, b, c in triangles])
    return coal.Convex(pts, tris)


def convex(vertices: np.ndarray, faces: Sequence[Sequence[int]]) -> coal.Convex:
    """The convex polyhedron of ``vertices`` (n, 3) and ``faces`` (each a loop of
    vertex indices round a face, as a
    :class:`~lama.geometry.convex.ConvexPolyhedron` has them), as given: no
    hull is recomputed."""
    return _convex(vertices, [t for f in faces for t in _strip(list(f))])


def convex_hull(points: np.ndarray) -> coal.Convex:
    """The convex hull of ``points`` (n, 3); its vertices are input points.

    Qhull (through scipy, which reports a degenerate input instead of crashing)
    finds the facets.  Qhull triangulates a merged facet into triangles that
    share its hyperplane bit for bit; a facet of more than ``_FAN_MAX`` of them
    is given to coal as a strip round its boundary instead (see the module
    notes).  Raises :class:`~lama.errors.LamaInternalError` for points with no
    volume at all.
    """
    points = np.asarray(points, dtype=float)
    try:
        hull = ConvexHull(points)
    except QhullError:
        try:  # nearly flat: joggle to find the facets; the vertices stay input points
            hull = ConvexHull(points, qhull_options="QJ")
        except QhullError as e:  # no volume at all: a broken invariant (pieces have volume)
            raise LamaInternalError(f"a convex hull for coal has no volume: {e}") from None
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
        triangles.extend(_strip(remap[ids[np.argsort(np.arctan2(rel @ w, rel @ u))]].tolist()))
    return _convex(points[idx], triangles)


def _perpendicular(n: np.ndarray) -> np.ndarray:
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, a)
    return u / np.linalg.norm(u)


# --- the translation prism of a piece (thesis IV.7.1.1) --------------------------------


def prism_template(poly: ConvexPolyhedron) -> coal.Convex:
    """A coal shape for the volume ``poly`` sweeps under any translation (IV.7.1.1).

    Its points are two copies of ``poly``'s vertices (written later by
    :func:`prism_at`: the piece at the start and at the end of the translation);
    its triangles are each copy's faces (strips) and, for every edge, the quad
    joining the edge's two copies.  Coal uses the triangles only for the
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
        tris.extend(_strip(f))
    tris += [(a + n, b + n, c + n) for a, b, c in tris]
    for a, b in sorted(edges):
        tris += [(a, b, b + n), (a, b + n, a + n)]
    # Two distinct copies at build time, so that no triangle is degenerate.
    span = float(np.ptp(v, axis=0).max()) or 1.0
    return _convex(np.vstack([v, v + span * np.array([0.31, 0.37, 0.41])]), tris)


def prism_at(template: coal.Convex, start: np.ndarray, end: np.ndarray, radius: float = 0.0) -> coal.Convex:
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


__all__ = [
    "SignedDistance",
    "box",
    "convex",
    "convex_hull",
    "cylinder",
    "distance_request",
    "placement",
    "placement_parts",
    "prism_at",
    "prism_template",
]
