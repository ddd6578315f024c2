"""Volumes swept out by moving solids (thesis IV.7.1).

To check that a path is clear, the thesis intersects the volume swept out by the
hand and its load along the path with the rest of the model (IV.7).  It
approximates that volume on purpose: "we do not need to know the shape of the
volume swept out along a path to an accuracy greater than of the manipulator".
This module gives the thesis's approximations and tighter, still conservative,
convex covers built on exact convex geometry (DESIGN.md's departure from the
space-filling boxes of appendix 2).

Every result here is *conservative*: it contains every point the moving solid
occupies at every instant of the motion.  Each cover is a tuple of convex pieces
(an empty tuple for an empty solid); their union is the swept volume's cover.
The stronger property the covers have, and the tests check, is that the whole
solid at each instant lies inside *one* of the pieces.

Translations (IV.7.1.1)
    :func:`translation_hull` -- exact: the hull of the solid at both ends.
    :func:`translation_box` -- the thesis's cuboid aligned with the path frame.
    :func:`translation_min_box` -- the thesis's "better approximation": the
    cross-section bounded by its minimum-area rectangle [Freeman & Shapira].

Rotations (IV.7.1.2)
    :class:`AnnularSection`, :func:`object_sections`, :func:`rotation_sections`
    -- the thesis's sections of annuli in cylindrical coordinates.
    :func:`rotation_cover` -- convex pieces, one per arc of at most
    :data:`lama.tolerances.SWEEP_ARC_MAX`.

Motions that rotate and translate
    :class:`Motion`, :func:`pose_at`, :func:`sweep`.

Whole solids (a part's decomposition, the hand with its load)
    :func:`translation_hull_all`, :func:`rotation_cover_all`,
    :func:`sweep_all`, :func:`rotation_sections_all`,
    :func:`translation_box_all`, :func:`translation_min_box_all`.

Conventions: a rotation about an axis (a point ``c`` and a unit direction ``k``)
by ``phi`` maps ``x`` to ``c + rot_axis(k, phi) (x - c)`` (right-handed about
``k``); the poses of ``rotation_*(..., a0, a1)`` are every ``phi`` between ``a0``
and ``a1`` (either order; a range longer than a full turn is a full turn).

The convex hulls are built with :class:`scipy.spatial.ConvexHull` (Qhull).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Iterable, Sequence

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, QhullError
from scipy.spatial.transform import Rotation

from lama.geometry.convex import EMPTY, ConvexPolyhedron, box_polyhedron
from lama.geometry.frame import Frame, rot_axis
from lama.tolerances import DIRECTION_EPS, LENGTH_EPS, PIECE_VOLUME_EPS, SWEEP_ARC_MAX

TWO_PI = 2.0 * math.pi

#: A cover: convex pieces whose union contains a swept or interaction volume.
Pieces = tuple[ConvexPolyhedron, ...]


# --- convex hulls ---------------------------------------------------------------


def hull_polyhedron(points) -> ConvexPolyhedron:
    """The convex hull of ``points`` (n, 3) as a :class:`ConvexPolyhedron`.

    Each face is one of Qhull's facets (Qhull merges coplanar facets; its
    triangles of one facet share the facet's hyperplane exactly): a vertex loop
    counter-clockwise seen from outside -- the boundary of the facet's
    triangles, so neighbouring faces share every edge and the surface is
    closed -- with the unit outward plane.  Nearly coplanar facets that Qhull
    kept apart stay apart: merging them by a tolerance could join triangles
    into a face that is not convex.  Each plane's offset is the largest
    ``n . p`` over the facet's vertices and the input points Qhull reports as
    coplanar with it (over all the input points for a facet of more than three
    vertices), so no input point lies outside the solid by more than Qhull's
    precision (a few units in the last place of the coordinates).  The
    vertices are input points, so they are exact.

    Points that span no volume (fewer than four, coplanar, or a hull of volume
    at most :data:`lama.tolerances.PIECE_VOLUME_EPS`) give :data:`EMPTY`, as a
    clip with no volume does.
    """
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    if not np.all(np.isfinite(p)):
        raise ValueError("expected finite points for a convex hull, got NaN or infinity")
    if len(p) < 4:
        return EMPTY
    try:
        hull = ConvexHull(p)
    except QhullError:
        return EMPTY
    if hull.volume <= PIECE_VOLUME_EPS:
        return EMPTY
    simplices = hull.simplices
    equations = hull.equations
    m = len(simplices)
    # Qhull triangulates each facet it merged; its triangles keep the facet's
    # hyperplane bit for bit, and adjacent triangles sharing one form the face.
    rows = np.repeat(np.arange(m), 3)
    cols = hull.neighbors.ravel()
    same = np.all(equations[rows] == equations[cols], axis=1)
    graph = coo_matrix((np.ones(int(same.sum())), (rows[same], cols[same])), shape=(m, m))
    count, label = connected_components(graph, directed=False)
    first = np.zeros(count, dtype=int)
    first[label[::-1]] = np.arange(m)[::-1]
    n = equations[first, :3] / np.linalg.norm(equations[first, :3], axis=1)[:, None]
    u = _unit_perpendiculars(n)
    w = np.cross(n, u)
    # Each face's vertices: the (face, vertex) incidences of its triangles.
    pairs = np.unique(np.column_stack([np.repeat(label, 3), simplices.ravel()]), axis=0)
    g, ids = pairs[:, 0], pairs[:, 1]
    sizes = np.bincount(g, minlength=count)
    centre = np.zeros((count, 3))
    np.add.at(centre, g, p[ids])
    centre /= sizes[:, None]
    rel = p[ids] - centre[g]
    # Counter-clockwise seen from +n: increasing angle in the (u, w) basis.
    x2, y2 = np.einsum("ij,ij->i", rel, u[g]), np.einsum("ij,ij->i", rel, w[g])
    order = np.lexsort((np.arctan2(y2, x2), g))
    bounds = np.concatenate([[0], np.cumsum(sizes)]).tolist()
    ordered = ids[order].tolist()
    faces: list[list[int]] = []
    members_of = np.argsort(label, kind="stable")
    tri_bounds = np.concatenate([[0], np.cumsum(np.bincount(label, minlength=count))]).tolist()
    for f in range(count):
        lo, hi = bounds[f], bounds[f + 1]
        if hi - lo == 3:
            faces.append(ordered[lo:hi])
            continue
        # A merged facet: the boundary of the union of its triangles, which
        # shares every edge, collinear vertices included, with its neighbours
        # (a vertex inside the facet is on no boundary edge and is left out).
        tris = simplices[members_of[tri_bounds[f] : tri_bounds[f + 1]]]
        loop = _boundary_loop(tris)
        if loop is None:  # not a disc (degenerate): the hull of its vertices
            k = order[lo:hi]
            loop = [ordered[lo + i] for i in _hull2d_indices(np.column_stack([x2[k], y2[k]]))]
        rel = p[loop] - centre[f]
        a, b = rel @ u[f], rel @ w[f]
        if float(np.sum(a * np.roll(b, -1) - np.roll(a, -1) * b)) < 0.0:
            loop = loop[::-1]  # counter-clockwise seen from outside
        faces.append(loop)
    # Offsets over each face's vertices and the points Qhull found coplanar with
    # it (the only input points rounding can put beyond it).
    d = np.full(count, -np.inf)
    np.maximum.at(d, g, np.einsum("ij,ij->i", p[ids], n[g]))
    if len(hull.coplanar):
        q, f = hull.coplanar[:, 0], label[hull.coplanar[:, 1]]
        np.maximum.at(d, f, np.einsum("ij,ij->i", p[q], n[f]))
    merged = np.flatnonzero(sizes > 3)
    if len(merged):
        # A merged facet's plane is Qhull's fit: take its support over every point.
        d[merged] = np.maximum(d[merged], (p @ n[merged].T).max(axis=0))
    used = np.unique(np.concatenate([np.asarray(fc) for fc in faces]))
    remap = np.full(len(p), -1)
    remap[used] = np.arange(len(used))
    loops = tuple(tuple(remap[fc].tolist()) for fc in faces)
    return ConvexPolyhedron(p[used], loops, np.column_stack([n, d]))


def _boundary_loop(tris: np.ndarray) -> list[int] | None:
    """The vertex loop around a triangulated disc, or None if it is not one."""
    edges = np.sort(np.vstack([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    uniq, counts = np.unique(edges, axis=0, return_counts=True)
    nxt: dict[int, list[int]] = {}
    for a, b in uniq[counts == 1].tolist():
        nxt.setdefault(a, []).append(b)
        nxt.setdefault(b, []).append(a)
    if len(nxt) < 3 or any(len(v) != 2 for v in nxt.values()):
        return None
    start = next(iter(nxt))
    loop, prev, cur = [start], None, start
    while True:
        a, b = nxt[cur]
        step = b if a == prev else a
        if step == start:
            break
        loop.append(step)
        prev, cur = cur, step
    return loop if len(loop) == len(nxt) else None


def _hull2d_indices(q: np.ndarray) -> list[int]:
    """Indices of the convex hull of distinct 2D points, CCW, no collinear points."""
    idx = sorted(range(len(q)), key=lambda i: (q[i, 0], q[i, 1]))

    def left(o: int, a: int, b: int) -> bool:
        return (q[a, 0] - q[o, 0]) * (q[b, 1] - q[o, 1]) - (q[a, 1] - q[o, 1]) * (q[b, 0] - q[o, 0]) > 0.0

    chain: list[int] = []
    for sweep_order in (idx, idx[::-1]):
        part: list[int] = []
        for i in sweep_order:
            while len(part) >= 2 and not left(part[-2], part[-1], i):
                part.pop()
            part.append(i)
        chain.extend(part[:-1])
    return chain


def _unit_perpendiculars(n: np.ndarray) -> np.ndarray:
    a = np.where((np.abs(n[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    u = np.cross(n, a)
    return u / np.linalg.norm(u, axis=1)[:, None]


def _unit_perpendicular(n: np.ndarray) -> np.ndarray:
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, a)
    return u / np.linalg.norm(u)


def _hull2d(q: np.ndarray) -> np.ndarray:
    """Convex hull of 2D points (Andrew's monotone chain): CCW, no collinear points."""
    pts = np.unique(np.asarray(q, dtype=float), axis=0)
    return pts if len(pts) < 3 else pts[_hull2d_indices(pts)]


# --- framed boxes ---------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class FramedBox:
    """A cuboid aligned with ``frame``: the points whose coordinates in ``frame``
    lie between ``low`` and ``high``.  ``solid`` is the same cuboid in the parent
    (world) coordinates.  Build one with :meth:`of`."""

    frame: Frame
    low: tuple[float, float, float]
    high: tuple[float, float, float]
    solid: ConvexPolyhedron

    @classmethod
    def of(cls, frame: Frame, low, high) -> "FramedBox":
        lo = np.asarray(low, dtype=float)
        hi = np.asarray(high, dtype=float)
        if lo.shape != (3,) or hi.shape != (3,) or not np.all(hi > lo):
            raise ValueError(f"expected low < high on every axis, got low {lo} and high {hi}")
        solid = box_polyhedron(lo, hi).transformed(frame)
        return cls(frame, tuple(float(v) for v in lo), tuple(float(v) for v in hi), solid)

    def size(self) -> np.ndarray:
        return np.asarray(self.high) - np.asarray(self.low)

    def volume(self) -> float:
        return float(np.prod(self.size()))

    def contains(self, points, tol: float = 0.0) -> np.ndarray:
        """For each point (parent coordinates), whether it lies within ``tol`` of the box."""
        local = self.frame.inverse().apply(np.atleast_2d(np.asarray(points, dtype=float)))
        return np.all((local >= np.asarray(self.low) - tol) & (local <= np.asarray(self.high) + tol), axis=1)


def _frame_from_axes(x: np.ndarray, y: np.ndarray, origin: np.ndarray) -> Frame:
    z = np.cross(x, y)
    return Frame(np.column_stack([x, y, z]), origin, check=False)


# --- translations (IV.7.1.1) ---------------------------------------------------


def translation_hull(solid: ConvexPolyhedron, displacement) -> ConvexPolyhedron:
    """The exact volume swept by ``solid`` translated along ``displacement`` (IV.7.1.1).

    Every intermediate pose ``solid + t d`` (t in [0, 1]) is the hull of the
    vertices ``v + t d``, each a convex combination of ``v`` and ``v + d``; so the
    union of the poses is convex and equals ``hull(V, V + d)``.
    """
    if solid.is_empty:
        return EMPTY
    d = _vector(displacement, "displacement")
    v = solid.vertices
    return hull_polyhedron(np.vstack([v, v + d]) if np.any(d != 0.0) else v)


def translation_box(solid: ConvexPolyhedron, displacement) -> FramedBox:
    """The thesis's cuboid approximation of a translation (IV.7.1.1, fig. 4.17).

    The path frame has its origin at the mean of the solid's vertices (the
    thesis's "object's original position") and its x axis along
    the displacement (the thesis names this axis z; here x, with y and z
    perpendicular to it).  The box is the min-max range of the vertices in that
    frame, its x range lengthened by the length of the path.  It contains the
    exact swept volume, since every pose lies in the prism over the vertices'
    cross-section and between the two ends.
    """
    return translation_box_all((solid,), displacement)


def translation_min_box(solid: ConvexPolyhedron, displacement) -> FramedBox:
    """The thesis's tighter translation box: the cross-section perpendicular to the
    path bounded by its minimum-area enclosing rectangle [Freeman & Shapira].

    The vertices are projected on the plane perpendicular to the displacement;
    by Freeman and Shapira's theorem a minimum-area rectangle enclosing a convex
    polygon has a side collinear with one of its edges, so every edge of the
    projection's hull is tried (what rotating calipers enumerates) and the least
    area kept.  The box's frame: x along the path, y along that edge.  Its
    cross-section is no larger than :func:`translation_box`'s.
    """
    return translation_min_box_all((solid,), displacement)


def translation_box_all(pieces: Sequence[ConvexPolyhedron], displacement) -> FramedBox:
    """:func:`translation_box` of a whole solid (the union of ``pieces``)."""
    v, d = _all_vertices(pieces), _vector(displacement, "displacement")
    frame = _path_frame(v, d)
    return _path_box(frame, v, d)


def translation_min_box_all(pieces: Sequence[ConvexPolyhedron], displacement) -> FramedBox:
    """:func:`translation_min_box` of a whole solid (the union of ``pieces``)."""
    v, d = _all_vertices(pieces), _vector(displacement, "displacement")
    path = _path_frame(v, d)
    local = path.inverse().apply(v)[:, 1:]
    edge = _min_area_rectangle_direction(local)
    y = edge[0] * path.axis(1) + edge[1] * path.axis(2)
    frame = _frame_from_axes(path.axis(0), y / np.linalg.norm(y), path.translation)
    return _path_box(frame, v, d)


def min_area_rectangle(points2d) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The minimum-area rectangle enclosing 2D points [Freeman & Shapira].

    Returns ``(direction, low, high)``: the unit direction of the rectangle's
    first side, and the ranges of ``(p . direction, p . perp(direction))`` with
    ``perp(u) = (-u[1], u[0])``.
    """
    q = np.asarray(points2d, dtype=float).reshape(-1, 2)
    e = _min_area_rectangle_direction(q)
    n = np.array([-e[1], e[0]])
    coords = np.column_stack([q @ e, q @ n])
    return e, coords.min(axis=0), coords.max(axis=0)


def _min_area_rectangle_direction(q: np.ndarray) -> np.ndarray:
    h = _hull2d(q)
    if len(h) < 3:
        raise ValueError("expected a cross-section with area, got collinear points")
    edges = np.roll(h, -1, axis=0) - h
    e = edges / np.hypot(edges[:, 0], edges[:, 1])[:, None]  # hypot: no underflow
    n = np.column_stack([-e[:, 1], e[:, 0]])
    pu, pv = h @ e.T, h @ n.T
    area = (pu.max(axis=0) - pu.min(axis=0)) * (pv.max(axis=0) - pv.min(axis=0))
    return e[int(np.argmin(area))]


def _path_frame(vertices: np.ndarray, d: np.ndarray) -> Frame:
    length = float(np.linalg.norm(d))
    x = d / length if length > 0.0 else np.array([1.0, 0.0, 0.0])
    return _frame_from_axes(x, _unit_perpendicular(x), vertices.mean(axis=0))


def _path_box(frame: Frame, vertices: np.ndarray, d: np.ndarray) -> FramedBox:
    local = frame.inverse().apply(vertices)
    low, high = local.min(axis=0), local.max(axis=0)
    high[0] += float(np.linalg.norm(d))
    return FramedBox.of(frame, low, high)


# --- rotations: the thesis's sections of annuli (IV.7.1.2) ---------------------


def axis_frame(point, axis) -> Frame:
    """The cylindrical coordinate frame of a rotation axis: origin ``point``, z along
    ``axis``; its x axis is the direction of angle 0 (a fixed choice)."""
    c = _vector(point, "axis point")
    k = _unit(axis, "axis")
    return _frame_from_axes(_unit_perpendicular(k), np.cross(k, _unit_perpendicular(k)), c)


@dataclass(frozen=True, eq=False)
class AnnularSection:
    """A section of an annulus about an axis (thesis IV.7.1.2, fig. 4.18).

    In the cylindrical coordinates of ``frame`` (z along the axis, angle 0 along
    its x axis): ``radii[0] <= r <= radii[1]``, ``theta[0] <= angle <= theta[1]``
    (mod 2 pi) and ``heights[0] <= z <= heights[1]``.  ``theta[1] - theta[0]`` is
    at most 2 pi; a section with 2 pi is a whole annulus.
    """

    frame: Frame
    radii: tuple[float, float]
    theta: tuple[float, float]
    heights: tuple[float, float]

    @property
    def full(self) -> bool:
        return self.theta[1] - self.theta[0] >= TWO_PI

    def swept(self, a0: float, a1: float) -> "AnnularSection":
        """The section swept by rotating this one about its axis over [a0, a1]:
        the thesis adds the rotation to the angle range."""
        lo, hi = _angle_range(a0, a1)
        t0, t1 = self.theta[0] + lo, self.theta[1] + hi
        if t1 - t0 >= TWO_PI:
            t1 = t0 + TWO_PI
        return AnnularSection(self.frame, self.radii, (t0, t1), self.heights)

    def volume(self) -> float:
        r0, r1 = self.radii
        return 0.5 * (self.theta[1] - self.theta[0]) * (r1 * r1 - r0 * r0) * (self.heights[1] - self.heights[0])

    def contains(self, points, tol: float = 0.0) -> np.ndarray:
        """For each point (parent coordinates), whether it lies within ``tol`` of
        the section (``tol`` a length: radial, axial and along the arc)."""
        local = self.frame.inverse().apply(np.atleast_2d(np.asarray(points, dtype=float)))
        r = np.hypot(local[:, 0], local[:, 1])
        z = local[:, 2]
        ok = (r >= self.radii[0] - tol) & (r <= self.radii[1] + tol)
        ok &= (z >= self.heights[0] - tol) & (z <= self.heights[1] + tol)
        if self.full:
            return ok
        width = self.theta[1] - self.theta[0]
        delta = np.mod(np.arctan2(local[:, 1], local[:, 0]) - self.theta[0], TWO_PI)
        with np.errstate(divide="ignore"):
            slack = np.where(r > 0.0, tol / np.where(r > 0.0, r, 1.0), np.inf)
        in_arc = (delta <= width + slack) | (delta >= TWO_PI - slack) | (r <= tol)
        return ok & in_arc


def object_sections(solid: ConvexPolyhedron, point, axis) -> tuple[AnnularSection, ...]:
    """The solid as sections of annuli about the axis, before it moves (IV.7.1.2).

    When the axis misses the solid: one section.  Its radial range is not the
    vertices' (the thesis's reading): the point nearest the axis may lie inside
    a face, so the least radius is the exact distance from the axis to the
    solid's projection on the plane perpendicular to it; the greatest radius
    and the heights are the vertices' (a convex function and a linear one take
    their maxima at vertices).  The angle range is the smallest arc holding the
    vertices' angles: the projection is the hull of the projected vertices, so
    when it does not contain the axis in its interior each of its points is a
    non-negative combination of vertex directions lying in an arc of at most
    pi, and so has its angle in that arc.

    When the axis passes through the solid's interior (no such arc exists) the
    thesis splits the object in two by a plane through the axis and treats the
    halves as separate objects, each a section with least radius 0.  Here the
    split is exact (:meth:`ConvexPolyhedron.clip` by the plane at angles 0 and
    pi): the cut's own vertices are then vertices of each half, which the
    argument above needs -- with the original vertices alone (the thesis's
    split) the angle range misses the material next to the axis.  Because the
    halves are exact, each half's heights and greatest radius are its own
    vertices'; the thesis's shortcut of giving each half the whole object's z
    range (fig. 4.19) is conservative too but is not needed.  Vertices within
    :data:`lama.tolerances.LENGTH_EPS` of the axis have no angle and are left
    out of the angle ranges.
    """
    if solid.is_empty:
        return ()
    frame = axis_frame(point, axis)
    section = _section(frame, frame.inverse().apply(solid.vertices), split=False)
    if section is not None:
        return (section,)
    w = frame.axis(1)
    offset = float(w @ frame.translation)
    halves = (solid.clip(-w, -offset), solid.clip(w, offset))
    return tuple(
        _section(frame, frame.inverse().apply(h.vertices), split=True) for h in halves if not h.is_empty
    )


def rotation_sections(solid: ConvexPolyhedron, point, axis, a0: float, a1: float) -> tuple[AnnularSection, ...]:
    """The thesis's approximation of the volume swept by rotating ``solid`` about
    the axis over [a0, a1]: :func:`object_sections`, each swept (IV.7.1.2)."""
    return tuple(s.swept(a0, a1) for s in object_sections(solid, point, axis))


def rotation_sections_all(pieces: Sequence[ConvexPolyhedron], point, axis, a0: float, a1: float) -> tuple[AnnularSection, ...]:
    """:func:`rotation_sections` of a whole solid (the union of ``pieces``)."""
    return tuple(s for p in pieces for s in rotation_sections(p, point, axis, a0, a1))


def _section(frame: Frame, local: np.ndarray, split: bool) -> AnnularSection | None:
    r = np.hypot(local[:, 0], local[:, 1])
    heights = (float(local[:, 2].min()), float(local[:, 2].max()))
    rmax = float(r.max())
    away = r > LENGTH_EPS
    if not np.any(away):
        return AnnularSection(frame, (0.0, rmax), (0.0, TWO_PI), heights)
    ang = np.sort(np.arctan2(local[away, 1], local[away, 0]))
    gaps = np.diff(np.append(ang, ang[0] + TWO_PI))
    i = int(np.argmax(gaps))
    if not split and gaps[i] < math.pi:
        return None  # the axis passes through the interior: split
    t0 = float(ang[(i + 1) % len(ang)])
    width = TWO_PI - float(gaps[i])
    rmin = 0.0 if split else _distance_to_polygon(local[:, :2])
    return AnnularSection(frame, (rmin, rmax), (t0, t0 + width), heights)


def _distance_to_polygon(q: np.ndarray) -> float:
    """Distance from the origin to the convex hull of 2D points (0 inside)."""
    h = _hull2d(q)
    a, b = h, np.roll(h, -1, axis=0)
    e = b - a
    if np.all(e[:, 0] * (-a[:, 1]) - e[:, 1] * (-a[:, 0]) >= 0.0):
        return 0.0
    ee = np.einsum("ij,ij->i", e, e)
    t = np.clip(np.einsum("ij,ij->i", -a, e) / np.where(ee > 0.0, ee, 1.0), 0.0, 1.0)
    nearest = a + t[:, None] * e
    return float(np.min(np.linalg.norm(nearest, axis=1)))


# --- rotations and motions: convex covers ---------------------------------------


def rotation_cover(solid: ConvexPolyhedron, point, axis, a0: float, a1: float) -> Pieces:
    """Convex pieces covering the volume swept by rotating ``solid`` about the axis
    (``point``, unit ``axis``) through every angle in [a0, a1] (IV.7.1.2).

    The range is split into ``m`` equal arcs, each of ``alpha`` at most
    :data:`lama.tolerances.SWEEP_ARC_MAX`.  For the arc from angle ``f0`` to
    ``f1`` (midway ``fm``) the piece is the hull of, for every vertex ``v``,

    - ``A = rot(f0) v`` and ``B = rot(f1) v``, the vertex at the arc's ends, and
    - ``T = S rot(fm) v``, the vertex at mid-arc pushed away from the axis by
      ``S``, the scaling by ``1 / cos(alpha / 2)`` perpendicular to the axis.

    Proof that it contains the solid at every angle ``f`` of the arc.  ``v``
    moves on a circle about the axis of some radius ``r``, in a plane
    perpendicular to it.  If ``r = 0`` it does not move (``A = v``).  Otherwise
    ``T`` is where the tangents to that circle at ``A`` and ``B`` meet (it lies on
    the bisector at distance ``r / cos(alpha / 2)``); as ``alpha < pi`` the arc
    from ``A`` to ``B`` lies beyond the chord ``AB`` and, the disc being on the
    inner side of every tangent, inside both tangents: in the triangle ``ABT``.
    So ``rot(f) v`` lies in the hull, for every vertex; the solid at ``f`` is
    the hull of those points (rotation is affine and the solid convex), so it
    lies inside the piece.  The argument is per vertex and holds whatever side
    of the axis, distance from it or height the vertex has.  The chord ends
    alone are *not* enough (the arc bulges past the chord), and neither are
    the ends pushed out by ``S`` alone: for a vertex far from the axis,
    ``S A`` and ``S B`` lie outside the arc and their chord misses ``A`` and ``B``;
    the triangle needs both ends unscaled and the tangents' meeting point.
    """
    if solid.is_empty:
        return ()
    c = _vector(point, "axis point")
    k = _unit(axis, "axis")
    lo, hi = _angle_range(a0, a1)
    v = solid.vertices
    v0 = v + (v - c) @ _rot_minus_identity(k, lo).T
    return _uniform_cover(v0, c, k, hi - lo, np.zeros(3))


def rotation_cover_all(pieces: Sequence[ConvexPolyhedron], point, axis, a0: float, a1: float) -> Pieces:
    """:func:`rotation_cover` of a whole solid (the union of ``pieces``)."""
    return tuple(q for p in pieces for q in rotation_cover(p, point, axis, a0, a1))


def translation_hull_all(pieces: Sequence[ConvexPolyhedron], displacement) -> Pieces:
    """:func:`translation_hull` of a whole solid: one exact hull per piece."""
    out = (translation_hull(p, displacement) for p in pieces)
    return tuple(q for q in out if not q.is_empty)


class Motion(Enum):
    """How a motion from one frame to another passes between them.

    The rotation part is always the one rotation ``R = R_end R_start^T`` about a
    fixed direction ``k`` by ``phi`` in [0, pi], at a uniform rate.

    - ``LINEAR``: the moving frame's origin runs straight from start to end while
      the frame turns about ``k`` (through its origin) -- a manipulator's
      straight-line move with its orientation interpolated.
    - ``SCREW``: the screw about the fixed axis of the relative motion (Chasles):
      a rotation about it by ``phi`` with the translation along it.  A screw
      whose angle is at most :data:`lama.tolerances.DIRECTION_EPS` is passed as
      ``LINEAR`` (the two differ by less than ``phi / 8`` of the path length).
    - ``ROTATE_THEN_TRANSLATE``: the first half turns the frame about ``k``
      through its start origin, the second translates it to the end, as the
      thesis's hand motions separate a wrist rotation from a move.
    """

    LINEAR = "linear"
    SCREW = "screw"
    ROTATE_THEN_TRANSLATE = "rotate-then-translate"


def pose_at(start: Frame, end: Frame, s: float, motion: Motion = Motion.LINEAR) -> Frame:
    """The moving frame at fraction ``s`` in [0, 1] of the motion (see :class:`Motion`)."""
    k, phi = _relative_rotation(start, end)
    p0, p1 = start.translation, end.translation
    if motion is Motion.ROTATE_THEN_TRANSLATE:
        if s <= 0.5:
            return Frame(rot_axis(k, 2.0 * s * phi) @ start.rotation, p0, check=False)
        return Frame(rot_axis(k, phi) @ start.rotation, p0 + (2.0 * s - 1.0) * (p1 - p0), check=False)
    c, delta = _motion_axis(start, end, k, phi, motion)
    t = p0 + s * delta + _rot_minus_identity(k, s * phi) @ (p0 - c)
    return Frame(rot_axis(k, s * phi) @ start.rotation, t, check=False)


def sweep(solid: ConvexPolyhedron, start: Frame, end: Frame, motion: Motion = Motion.LINEAR) -> Pieces:
    """Convex pieces covering the volume ``solid`` (in its own frame) sweeps as its
    frame moves from ``start`` to ``end`` (world frames) by ``motion``.

    Each motion is one or two *uniform* phases: every point moves as
    ``x(s) = v + s D + (rot(k, s phi) - I)(v - c)`` for ``s`` in [0, 1] -- a
    uniform rotation about the axis through ``c`` along ``k`` while everything
    translates uniformly by ``D`` (LINEAR: ``c`` the start origin, ``D`` the
    origins' difference; SCREW: ``c`` on the screw axis, ``D`` along ``k``; the
    two phases of ROTATE_THEN_TRANSLATE have ``D = 0`` then ``phi = 0``).  The
    phase is split into arcs of at most :data:`lama.tolerances.SWEEP_ARC_MAX`;
    over an arc from ``s0`` to ``s1`` the rotating part of ``x(s)`` lies in the
    triangle ``ABT`` of :func:`rotation_cover` and ``s D`` on the segment from
    ``s0 D`` to ``s1 D``, so ``x(s)`` lies in their Minkowski sum, the hull of
    the six sums of their corners.  The piece is the hull of those six points
    for every vertex, and contains the whole solid at every ``s`` of the arc
    (the solid at ``s`` is the hull of its vertices ``x(s)``).
    """
    if solid.is_empty:
        return ()
    k, phi = _relative_rotation(start, end)
    v = start.apply(solid.vertices)
    p0, p1 = start.translation, end.translation
    if motion is Motion.ROTATE_THEN_TRANSLATE:
        turned = v + (v - p0) @ _rot_minus_identity(k, phi).T
        return _uniform_cover(v, p0, k, phi, np.zeros(3)) + _uniform_cover(turned, p0, k, 0.0, p1 - p0)
    c, delta = _motion_axis(start, end, k, phi, motion)
    return _uniform_cover(v, c, k, phi, delta)


def sweep_all(pieces: Sequence[ConvexPolyhedron], start: Frame, end: Frame, motion: Motion = Motion.LINEAR) -> Pieces:
    """:func:`sweep` of a whole solid (the union of ``pieces``, each in the moving frame)."""
    return tuple(q for p in pieces for q in sweep(p, start, end, motion))


def _relative_rotation(start: Frame, end: Frame) -> tuple[np.ndarray, float]:
    """Axis ``k`` and angle ``phi`` in [0, pi] of ``R_end R_start^T``."""
    rv = Rotation.from_matrix(end.rotation @ start.rotation.T).as_rotvec()
    phi = float(np.linalg.norm(rv))
    if phi == 0.0:
        return np.array([0.0, 0.0, 1.0]), 0.0
    return rv / phi, phi


def _motion_axis(start: Frame, end: Frame, k: np.ndarray, phi: float, motion: Motion) -> tuple[np.ndarray, np.ndarray]:
    """Centre ``c`` of the rotation and uniform translation ``D`` of a one-phase motion."""
    p0, p1 = start.translation, end.translation
    if motion is Motion.LINEAR or (motion is Motion.SCREW and phi <= DIRECTION_EPS):
        return p0, p1 - p0
    if motion is not Motion.SCREW:
        raise ValueError(f"expected a Motion, got {motion!r}")
    # The relative motion x -> R x + t; its screw axis passes through c (c . k = 0)
    # with (I - R) c = t_perp, which gives c = (t_perp + cot(phi/2) k x t_perp) / 2.
    t = p1 - rot_axis(k, phi) @ p0
    h = float(k @ t)
    t_perp = t - h * k
    c = 0.5 * (t_perp + np.cross(k, t_perp) / math.tan(0.5 * phi))
    return c, h * k


def _rot_minus_identity(k: np.ndarray, phi: float) -> np.ndarray:
    """``rot_axis(k, phi) - I``, computed without cancellation for small angles."""
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return math.sin(phi) * kx + 2.0 * math.sin(0.5 * phi) ** 2 * (kx @ kx)


def _uniform_cover(v: np.ndarray, c: np.ndarray, k: np.ndarray, phi: float, delta: np.ndarray) -> Pieces:
    """Cover of ``x(s) = v + s delta + (rot(k, s phi) - I)(v - c)``, s in [0, 1] (see :func:`sweep`)."""
    rel = v - c
    steps = 1 if phi == 0.0 else max(1, math.ceil(abs(phi) / SWEEP_ARC_MAX))
    moves = bool(np.any(delta != 0.0))
    out: list[ConvexPolyhedron] = []
    for j in range(steps):
        s0, s1 = j / steps, (j + 1) / steps
        if phi == 0.0:
            cloud = v
        else:
            alpha = abs(phi) / steps
            ends = [v + rel @ _rot_minus_identity(k, s * phi).T for s in (s0, s1)]
            turned = rel @ _rot_minus_identity(k, 0.5 * (s0 + s1) * phi).T
            radial = rel + turned
            radial = radial - np.outer(radial @ k, k)
            # 1/cos(alpha/2) - 1, without cancellation.
            excess = 2.0 * math.sin(0.25 * alpha) ** 2 / math.cos(0.5 * alpha)
            cloud = np.vstack(ends + [v + turned + excess * radial])
        if moves:
            cloud = np.vstack([cloud + s0 * delta, cloud + s1 * delta])
        piece = hull_polyhedron(cloud)
        if not piece.is_empty:
            out.append(piece)
    return tuple(out)


# --- small helpers --------------------------------------------------------------


def _angle_range(a0: float, a1: float) -> tuple[float, float]:
    lo, hi = (float(a0), float(a1)) if a0 <= a1 else (float(a1), float(a0))
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"expected finite angles, got {a0} and {a1}")
    return lo, min(hi, lo + TWO_PI)


def _vector(value, what: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise ValueError(f"expected a finite 3-vector for the {what}, got {value!r}")
    return v


def _unit(value, what: str) -> np.ndarray:
    v = _vector(value, what)
    n = float(np.linalg.norm(v))
    if n <= DIRECTION_EPS:
        raise ValueError(f"expected a non-zero {what} direction, got {value!r}")
    return v / n


def _all_vertices(pieces: Iterable[ConvexPolyhedron]) -> np.ndarray:
    vs = [p.vertices for p in pieces if not p.is_empty]
    if not vs:
        raise ValueError("expected at least one non-empty piece")
    return np.vstack(vs)


__all__ = [
    "AnnularSection",
    "FramedBox",
    "Motion",
    "Pieces",
    "axis_frame",
    "hull_polyhedron",
    "min_area_rectangle",
    "object_sections",
    "pose_at",
    "rotation_cover",
    "rotation_cover_all",
    "rotation_sections",
    "rotation_sections_all",
    "sweep",
    "sweep_all",
    "translation_box",
    "translation_box_all",
    "translation_hull",
    "translation_hull_all",
    "translation_min_box",
    "translation_min_box_all",
]
