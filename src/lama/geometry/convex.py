"""Convex polyhedra: the exact representation under every primitive and piece.

A :class:`ConvexPolyhedron` holds its vertices, its faces (vertex loops,
counter-clockwise seen from outside) and its outward face planes.  Clipping by a
half-space, intersection, volume and centroid are exact up to floating-point
rounding; this is what the convex decomposition and the analytic CSG volume are
built on (thesis appendix 2's INTERSECTION, on exact convex geometry instead of a
space-filling list of boxes, as DESIGN.md explains).

Touching is not intersecting: a clip whose plane only touches the solid (every
vertex within :data:`lama.tolerances.CLIP_EPS` of it or inside) leaves it whole,
and a result with no volume is :data:`EMPTY`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from itertools import chain
from typing import NamedTuple, Sequence

import numpy as np

from lama.geometry.frame import Frame
from lama.tolerances import CLIP_EPS, PIECE_VOLUME_EPS


@dataclass(frozen=True, eq=False)
class ConvexPolyhedron:
    """A bounded convex solid.  ``planes[i] = (nx, ny, nz, d)``: inside is ``n.x <= d``."""

    vertices: np.ndarray  # (n, 3)
    faces: tuple[tuple[int, ...], ...]
    planes: np.ndarray  # (m, 4), one per face, same order

    @property
    def is_empty(self) -> bool:
        return len(self.faces) == 0

    @cached_property
    def _topology(self) -> "_Topology":
        """The faces as flat arrays, built once per solid (a clip or a move
        hands its result the arrays it already has)."""
        lengths = np.fromiter(map(len, self.faces), dtype=np.intp, count=len(self.faces))
        corner = np.fromiter(chain.from_iterable(self.faces), dtype=np.intp, count=int(lengths.sum()))
        return _topology_of(corner, lengths, len(self.vertices), None)

    # --- measures -----------------------------------------------------------
    def _fans(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every face as a fan of triangles (outward), face by face: the vertex
        indices of the triangles' first, second and third corners."""
        t = self._topology
        lengths = t.lengths
        ends = lengths.cumsum()
        starts = ends - lengths
        middle = np.ones(len(t.corner), dtype=bool)  # neither a face's first corner nor its last
        face = lengths > 0
        middle[starts[face]] = False
        middle[ends[face] - 1] = False
        mid = middle.nonzero()[0]
        return t.corner[np.repeat(starts, lengths)[mid]], t.corner[mid], t.succ[mid]

    def _fan_vertices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The vertices' mean, and the fans' corners relative to it."""
        i0, i1, i2 = self._fans()
        ref = self.vertices.sum(axis=0) / len(self.vertices)  # self.vertices.mean(axis=0)
        v = self.vertices - ref
        return ref, v.take(i0, axis=0), v.take(i1, axis=0), v.take(i2, axis=0)

    def volume(self) -> float:
        """Exact volume by the divergence theorem over the faces' triangle fans."""
        if self.is_empty:
            return 0.0
        _, a, b, c = self._fan_vertices()
        return float(np.einsum("ij,ij->", a, _cross_rows(b, c))) / 6.0

    def centroid(self) -> np.ndarray:
        if self.is_empty:
            raise ValueError("the empty polyhedron has no centroid")
        ref, a, b, c = self._fan_vertices()
        vols = np.einsum("ij,ij->i", a, _cross_rows(b, c)) / 6.0
        return ref + (vols[:, None] * (a + b + c) / 4.0).sum(axis=0) / vols.sum()

    def bounds(self) -> np.ndarray:
        """Axis-aligned bounds ``[[xmin, ymin, zmin], [xmax, ymax, zmax]]``."""
        if self.is_empty:
            raise ValueError("the empty polyhedron has no bounds")
        return np.vstack([self.vertices.min(axis=0), self.vertices.max(axis=0)])

    def contains(self, points, tol: float = 0.0) -> np.ndarray:
        """For each point, whether it lies inside or within ``tol`` of the solid."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        if self.is_empty:
            return np.zeros(len(p), dtype=bool)
        return np.all(p @ self.planes[:, :3].T - self.planes[:, 3] <= tol, axis=1)

    # --- operations ---------------------------------------------------------
    def transformed(self, frame: Frame) -> "ConvexPolyhedron":
        if self.is_empty:
            return self
        v = frame.apply(self.vertices)
        n = frame.apply_direction(self.planes[:, :3])
        d = self.planes[:, 3] + n @ frame.translation
        out = ConvexPolyhedron(v, self.faces, np.column_stack([n, d]))
        if "_topology" in self.__dict__:  # same faces, same topology
            out.__dict__["_topology"] = self.__dict__["_topology"]
        return out

    def clip(self, normal, offset: float, check_sliver: bool = True) -> "ConvexPolyhedron":
        """The part of this solid where ``normal . x <= offset`` (``normal`` unit).

        A result with no more volume than PIECE_VOLUME_EPS is EMPTY; callers
        that clip many times may skip that test (``check_sliver=False``) and
        make it once at the end, since every later result lies in this one.
        The cut itself is :func:`_cut`.
        """
        if self.is_empty:
            return self
        cut = _cut(self.vertices, self.planes, self, np.asarray(normal, dtype=float), offset)
        if cut is None:
            return self
        if cut is _NOTHING:
            return EMPTY
        result = _polyhedron(*cut)
        if check_sliver and result.volume() <= PIECE_VOLUME_EPS:
            return EMPTY
        return result

    def intersect(self, other: "ConvexPolyhedron") -> "ConvexPolyhedron":
        """The common part of two convex solids (EMPTY when they only touch).

        The solid with fewer vertices is clipped by the other's planes,
        greedily: the plane with a vertex furthest beyond it cuts next.  A
        plane no vertex lies beyond cannot cut any later result (each lies in
        the current one), so the loop ends when none is violated; the sliver
        test is made once, on the result.  The solids in between stay arrays
        (:func:`_cut`'s); only the result is made a ConvexPolyhedron.
        """
        if self.is_empty or other.is_empty or not _bounds_overlap(self, other):
            return EMPTY
        p, q = (self, other) if len(self.vertices) <= len(other.vertices) else (other, self)
        normals, offsets = q.planes[:, :3], q.planes[:, 3]
        vertices, planes, topology = p.vertices, p.planes, p
        while True:
            s = vertices @ normals.T - offsets
            if (s.min(axis=0) >= -CLIP_EPS).any():
                return EMPTY  # some plane has the whole solid on or beyond it
            worst = s.max(axis=0)
            k = int(worst.argmax())
            if worst[k] <= CLIP_EPS:
                break
            cut = _cut(vertices, planes, topology, normals[k], float(offsets[k]))
            if cut is _NOTHING:
                return EMPTY
            if cut is not None:
                vertices, planes, topology = cut
        result = p if topology is p else _polyhedron(vertices, planes, topology)
        return EMPTY if result.volume() <= PIECE_VOLUME_EPS else result

    def subtract(self, other: "ConvexPolyhedron") -> list["ConvexPolyhedron"]:
        """``self - other`` as disjoint convex pieces.

        Piece k lies outside ``other``'s k-th face plane and inside its earlier
        ones, so the pieces are disjoint and their union is exactly the
        difference.  Pieces with no volume are dropped.
        """
        if self.intersect(other).is_empty:
            return [self]
        pieces: list[ConvexPolyhedron] = []
        rest = self
        for plane in other.planes:
            outside = rest.clip(-plane[:3], -plane[3])
            if not outside.is_empty:
                pieces.append(outside)
            rest = rest.clip(plane[:3], plane[3])
            if rest.is_empty:
                break
        return pieces


# --- the cut, on flat arrays ------------------------------------------------------


class _Topology(NamedTuple):
    """A solid's faces as flat arrays: one entry per corner, faces in order and
    each face's loop in order (the order of ``ConvexPolyhedron.faces``)."""

    corner: np.ndarray  # (c,) the corner's vertex
    succ: np.ndarray  # (c,) the vertex of the next corner of the same face
    lengths: np.ndarray  # (f,) corners per face
    step_face: np.ndarray  # (2c,) the face of each step of _cut's walk (two a corner)
    first2: np.ndarray  # (c,) twice the first corner of the corner's vertex
    is_first: np.ndarray  # (c,) whether the corner is its vertex's first
    simple: bool  # every face has at least three corners and repeats no vertex


def _topology_of(corner: np.ndarray, lengths: np.ndarray, n_vertices: int, simple: bool | None) -> _Topology:
    n_corners = len(corner)
    face = np.repeat(np.arange(len(lengths)), lengths)
    first = np.full(n_vertices, n_corners, dtype=np.intp)
    np.minimum.at(first, corner, np.arange(n_corners))
    first_c = first[corner]
    if simple is None:
        pairs = np.sort(face * n_vertices + corner)  # (face, vertex), each once in a simple solid
        simple = bool((lengths >= 3).all() and (pairs[1:] != pairs[:-1]).all())
    return _Topology(
        corner,
        corner[_next_corner(lengths)],
        lengths,
        np.repeat(face, 2),
        2 * first_c,
        first_c == np.arange(n_corners),
        simple,
    )


def _next_corner(lengths: np.ndarray) -> np.ndarray:
    """For each corner, the next corner of its face (the first after the last)."""
    ends = lengths.cumsum()
    nxt = np.arange(1, int(ends[-1]) + 1) if len(ends) else np.zeros(0, dtype=np.intp)
    closed = lengths > 0
    nxt[ends[closed] - 1] = (ends - lengths)[closed]
    return nxt


def _polyhedron(vertices: np.ndarray, planes: np.ndarray, topology: _Topology) -> ConvexPolyhedron:
    flat = topology.corner.tolist()
    ends = topology.lengths.cumsum().tolist()
    faces = tuple(tuple(flat[i:j]) for i, j in zip([0, *ends[:-1]], ends))
    result = ConvexPolyhedron(vertices, faces, planes)
    result.__dict__["_topology"] = topology
    return result


#: What _cut answers when nothing is left.
_NOTHING = ()


def _cut(v: np.ndarray, planes: np.ndarray, topology, n: np.ndarray, offset: float):
    """The part of a solid (vertices, planes, topology: a _Topology, or a
    ConvexPolyhedron to take it from) where ``n . x <= offset``, as
    ``(vertices, planes, topology)``; None when the plane cuts nothing and
    _NOTHING when nothing is left.

    Each face's loop is walked corner by corner, two steps a corner: the
    corner's vertex, kept when it lies inside or within CLIP_EPS of the plane;
    then, when the plane crosses the corner's edge (to the next corner)
    strictly, the crossing point.  The result numbers its vertices in the order
    the walk first meets them (an edge is met from both of its faces), keeps
    each face (in order, with its plane) that still has three corners, and
    closes the cut with a cap face through every new vertex on the plane,
    counter-clockwise seen from ``+n``.  The walk is made on all corners at
    once; its steps are 2c (corner c's vertex) and 2c + 1 (corner c's edge).
    """
    s = v @ n - offset
    keep = s <= CLIP_EPS
    if keep.all():
        return None
    on = s >= -CLIP_EPS
    if on.all():
        return _NOTHING
    t = topology if type(topology) is _Topology else topology._topology
    corner, succ = t.corner, t.succ
    n_steps = 2 * len(corner)
    side = on.view(np.int8) - keep.view(np.int8)  # 1 beyond, -1 inside, 0 on the plane
    on &= keep
    # The crossed edges: corners whose edge has its ends strictly on either
    # side, grouped by the edge (its ends lo < hi); each edge's first corner
    # makes its point.
    xc = (side[corner] * side[succ] < 0).nonzero()[0]
    a, b = corner[xc], succ[xc]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = lo * len(v) + hi
    by_key = key.argsort(kind="stable")
    sorted_key = key[by_key]
    opens = np.empty(len(xc), dtype=bool)
    opens[:1] = True
    np.not_equal(sorted_key[1:], sorted_key[:-1], out=opens[1:])
    edge_x = by_key[opens]
    edge_of_x = sorted_key[opens].searchsorted(key)
    lo, hi = lo[edge_x], hi[edge_x]
    s_lo, v_lo = s[lo], v.take(lo, axis=0)
    points = v_lo + (s_lo / (s_lo - s[hi]))[:, None] * (v.take(hi, axis=0) - v_lo)
    # Steps that make a new vertex: a kept vertex's first corner, an edge's
    # first corner; the new vertices are numbered in step order.
    x_step = 2 * xc + 1
    edge_step = x_step[edge_x]
    makes = np.zeros(n_steps, dtype=bool)
    keep_c = keep[corner]
    np.logical_and(keep_c, t.is_first, out=makes[0::2])
    makes[edge_step] = True
    ids = makes.cumsum()
    ids -= 1
    vertex_step = makes[0::2].nonzero()[0]
    edge_ids = ids[edge_step]
    # Each new vertex's row in [v; points].
    source = np.empty(len(vertex_step) + len(edge_x), dtype=np.intp)
    source[ids[2 * vertex_step]] = corner[vertex_step]
    source[edge_ids] = np.arange(len(v), len(v) + len(edge_x))
    coords = np.concatenate((v, points)).take(source, axis=0)
    # The walk: every step that meets a vertex, with that vertex's number.
    walk = np.empty(n_steps, dtype=np.intp)
    walk[0::2] = ids[t.first2]
    walk[x_step] = edge_ids[edge_of_x]
    met = np.zeros(n_steps, dtype=bool)
    met[0::2] = keep_c
    met[x_step] = True
    loops, loop_face = walk[met], t.step_face[met]
    if not t.simple:
        loops, loop_face = _dedupe_loops(loops, loop_face)
    lengths = np.bincount(loop_face, minlength=len(t.lengths))
    kept_faces = lengths >= 3
    # Whole: no kept vertex is lost with a face (the faces dropped, if any,
    # lie wholly beyond the plane), so each is first met where it was made.
    whole = True
    if not kept_faces.all():
        whole = bool((lengths[~kept_faces] == 0).all())
        if whole:
            loop_face = (kept_faces.cumsum() - 1)[loop_face]
        else:
            loops = loops[kept_faces[loop_face]]
        lengths, planes = lengths[kept_faces], planes[kept_faces]
    made = makes[met]  # which loop entries are their vertex's first
    # The cap: every new vertex on the plane, by angle about their centre.
    makes[0::2] &= on[corner]
    cap = ids[makes]
    n_loop, n_cap, n_faces = len(loops), len(cap), len(lengths)
    if n_cap >= 3:
        pts = coords.take(cap, axis=0)
        d = pts - pts.sum(axis=0) / n_cap  # pts.mean(axis=0)
        n0, n1, n2 = n.tolist()
        u, w = _cap_axes(n0, n1, n2)
        # Counter-clockwise seen from outside (from +n): increasing angle in (u, w).
        cap = cap[np.arctan2(d @ w, d @ u).argsort()]
        new_corner = np.empty(n_loop + n_cap, dtype=np.intp)
        new_corner[:n_loop] = loops
        new_corner[n_loop:] = cap
        new_lengths = np.empty(n_faces + 1, dtype=np.intp)
        new_lengths[:n_faces] = lengths
        new_lengths[n_faces] = n_cap
        new_planes = np.empty((n_faces + 1, 4))
        new_planes[:n_faces] = planes
        new_planes[n_faces] = (n0, n1, n2, offset)
        n_faces += 1
    else:
        n_cap = 0
        new_corner, new_lengths = loops, lengths
        new_planes = planes if len(planes) < len(t.lengths) else planes.copy()
    if n_faces < 4:
        return _NOTHING
    if whole and t.simple:
        # Every new vertex is in a kept face, first met at the step that made it.
        is_first = np.zeros(n_loop + n_cap, dtype=bool)
        is_first[:n_loop] = made
        first2 = is_first.nonzero()[0][new_corner]
        first2 *= 2
        step_face = np.empty(2 * (n_loop + n_cap), dtype=np.intp)
        step_face[0 : 2 * n_loop : 2] = loop_face
        step_face[1 : 2 * n_loop : 2] = loop_face
        step_face[2 * n_loop :] = n_faces - 1
        return coords, new_planes, _Topology(
            new_corner, new_corner[_next_corner(new_lengths)], new_lengths, step_face, first2, is_first, True
        )
    used = np.zeros(len(coords), dtype=bool)
    used[new_corner] = True
    if not used.all():
        new_corner = (used.cumsum() - 1)[new_corner]
        coords = coords[used]
    # Faces that repeat no vertex keep that property (see _dedupe_loops).
    return coords, new_planes, _topology_of(new_corner, new_lengths, len(coords), True if t.simple else None)


def _dedupe_loops(loops: np.ndarray, face: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop, in each face's loop, a vertex equal to the one before it, then a
    last vertex equal to the first.  Needed only where a face repeats a vertex:
    otherwise a loop's new vertices are distinct (the face's vertices and its
    edges are)."""
    if len(loops) > 1:
        again = np.zeros(len(loops), dtype=bool)
        again[1:] = (loops[1:] == loops[:-1]) & (face[1:] == face[:-1])
        loops, face = loops[~again], face[~again]
    if len(loops) > 1:
        last = np.flatnonzero(np.append(face[1:] != face[:-1], True))
        first = np.append(0, last[:-1] + 1)
        wrap = last[(last > first) & (loops[last] == loops[first])]
        if len(wrap):
            keep = np.ones(len(loops), dtype=bool)
            keep[wrap] = False
            loops, face = loops[keep], face[keep]
    return loops, face


def _cross_rows(b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``np.cross(b, c)`` of two (n, 3) arrays, by the same products, without its overhead."""
    out = np.empty(b.shape)
    b0, b1, b2, c0, c1, c2 = b[:, 0], b[:, 1], b[:, 2], c[:, 0], c[:, 1], c[:, 2]
    np.multiply(b1, c2, out=out[:, 0])
    out[:, 0] -= b2 * c1
    np.multiply(b2, c0, out=out[:, 1])
    out[:, 1] -= b0 * c2
    np.multiply(b0, c1, out=out[:, 2])
    out[:, 2] -= b1 * c0
    return out


def _cap_axes(n0: float, n1: float, n2: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit ``u`` perpendicular to ``n`` and ``w = n x u``: the cap's axes,
    computed as ``np.cross`` and ``np.linalg.norm`` would, without their cost."""
    a0, a1, a2 = (1.0, 0.0, 0.0) if abs(n0) < 0.9 else (0.0, 1.0, 0.0)
    u = np.array([n1 * a2 - n2 * a1, n2 * a0 - n0 * a2, n0 * a1 - n1 * a0])
    u /= math.sqrt(u.dot(u))
    u0, u1, u2 = u.tolist()
    return u, np.array([n1 * u2 - n2 * u1, n2 * u0 - n0 * u2, n0 * u1 - n1 * u0])


def _bounds_overlap(a: ConvexPolyhedron, b: ConvexPolyhedron) -> bool:
    a_lo, a_hi = a.vertices.min(axis=0), a.vertices.max(axis=0)
    b_lo, b_hi = b.vertices.min(axis=0), b.vertices.max(axis=0)
    return bool((a_lo < b_hi - CLIP_EPS).all() and (b_lo < a_hi - CLIP_EPS).all())


EMPTY = ConvexPolyhedron(np.zeros((0, 3)), (), np.zeros((0, 4)))


def prism(polygon: np.ndarray, z0: float, z1: float) -> ConvexPolyhedron:
    """The right prism over a convex counter-clockwise polygon (k, 2), z0 < z1."""
    poly = np.asarray(polygon, dtype=float)
    k = len(poly)
    bottom = np.column_stack([poly, np.full(k, z0)])
    top = np.column_stack([poly, np.full(k, z1)])
    verts = np.vstack([bottom, top])
    faces = [tuple(range(k - 1, -1, -1)), tuple(range(k, 2 * k))]
    planes = [np.array([0.0, 0.0, -1.0, -z0]), np.array([0.0, 0.0, 1.0, z1])]
    for i in range(k):
        j = (i + 1) % k
        faces.append((i, j, k + j, k + i))
        edge = poly[j] - poly[i]
        normal = np.array([edge[1], -edge[0], 0.0])
        normal /= np.linalg.norm(normal)
        planes.append(np.append(normal, float(normal[:2] @ poly[i])))
    return ConvexPolyhedron(verts, tuple(faces), np.array(planes))


def box_polyhedron(lo, hi) -> ConvexPolyhedron:
    """The axis-aligned box from corner ``lo`` to corner ``hi`` (each of x, y, z)."""
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    rect = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    return prism(rect, lo[2], hi[2])


def intersection_all(solids: Sequence[ConvexPolyhedron]) -> ConvexPolyhedron:
    """The common part of every solid in ``solids`` (EMPTY for none in common)."""
    if not solids:
        raise ValueError("intersection_all needs at least one solid")
    result = solids[0]
    for s in solids[1:]:
        result = result.intersect(s)
        if result.is_empty:
            break
    return result


def union_volume(solids: Sequence[ConvexPolyhedron]) -> float:
    """Volume of the union of convex solids, by inclusion-exclusion.

    Subsets are grown one member at a time and abandoned as soon as their common
    part is empty, so the cost follows the overlaps, not 2**n.
    """
    total = 0.0

    def grow(start: int, common: ConvexPolyhedron, size: int) -> None:
        nonlocal total
        for i in range(start, len(solids)):
            nxt = solids[i] if common is None else common.intersect(solids[i])
            if nxt.is_empty:
                continue
            sign = 1.0 if (size + 1) % 2 == 1 else -1.0
            total += sign * nxt.volume()
            grow(i + 1, nxt, size + 1)

    grow(0, None, 0)  # type: ignore[arg-type]
    return total


def csg_volume(positives: Sequence[ConvexPolyhedron], negatives: Sequence[ConvexPolyhedron]) -> float:
    """Volume of ``union(positives) - union(negatives)``, analytically."""
    pairs = [p.intersect(n) for p in positives for n in negatives]
    pairs = [c for c in pairs if not c.is_empty]
    return union_volume(list(positives)) - union_volume(pairs)


__all__ = [
    "EMPTY",
    "ConvexPolyhedron",
    "box_polyhedron",
    "csg_volume",
    "intersection_all",
    "prism",
    "union_volume",
]
