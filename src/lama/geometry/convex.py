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

from dataclasses import dataclass
from typing import Sequence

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

    # --- measures -----------------------------------------------------------
    def _fans(self) -> np.ndarray:
        """Every face as a fan of triangles (vertex indices, outward)."""
        return np.array([(f[0], f[i], f[i + 1]) for f in self.faces for i in range(1, len(f) - 1)])

    def volume(self) -> float:
        """Exact volume by the divergence theorem over the faces' triangle fans."""
        if self.is_empty:
            return 0.0
        tri = self._fans()
        v = self.vertices - self.vertices.mean(axis=0)
        a, b, c = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
        return float(np.einsum("ij,ij->", a, np.cross(b, c))) / 6.0

    def centroid(self) -> np.ndarray:
        if self.is_empty:
            raise ValueError("the empty polyhedron has no centroid")
        tri = self._fans()
        ref = self.vertices.mean(axis=0)
        v = self.vertices - ref
        a, b, c = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
        vols = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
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
        return ConvexPolyhedron(v, self.faces, np.column_stack([n, d]))

    def clip(self, normal, offset: float, check_sliver: bool = True) -> "ConvexPolyhedron":
        """The part of this solid where ``normal . x <= offset`` (``normal`` unit).

        A result with no more volume than PIECE_VOLUME_EPS is EMPTY; callers
        that clip many times may skip that test (``check_sliver=False``) and
        make it once at the end, since every later result lies in this one.
        """
        if self.is_empty:
            return self
        n = np.asarray(normal, dtype=float)
        v = self.vertices
        s = v @ n - offset
        if np.all(s <= CLIP_EPS):
            return self
        if np.all(s >= -CLIP_EPS):
            return EMPTY
        keep = s <= CLIP_EPS
        on = np.abs(s) <= CLIP_EPS
        new_vertices: list[np.ndarray] = []
        index: dict[tuple, int] = {}

        def vid(key: tuple, point: np.ndarray) -> int:
            if key not in index:
                index[key] = len(new_vertices)
                new_vertices.append(point)
            return index[key]

        new_faces: list[tuple[int, ...]] = []
        new_planes: list[np.ndarray] = []
        cap: list[int] = []
        for face, plane in zip(self.faces, self.planes):
            loop: list[int] = []
            m = len(face)
            for k in range(m):
                a, b = face[k], face[(k + 1) % m]
                if keep[a]:
                    loop.append(vid(("v", a), v[a]))
                    if on[a]:
                        cap.append(loop[-1])
                if (s[a] < -CLIP_EPS and s[b] > CLIP_EPS) or (s[a] > CLIP_EPS and s[b] < -CLIP_EPS):
                    lo, hi = (a, b) if a < b else (b, a)
                    t = s[lo] / (s[lo] - s[hi])
                    point = v[lo] + t * (v[hi] - v[lo])
                    loop.append(vid(("e", lo, hi), point))
                    cap.append(loop[-1])
            loop = _dedupe_loop(loop)
            if len(loop) >= 3:
                new_faces.append(tuple(loop))
                new_planes.append(plane)
        cap_ids = sorted(set(cap))
        if len(cap_ids) >= 3:
            pts = np.array([new_vertices[i] for i in cap_ids])
            centre = pts.mean(axis=0)
            u = _perpendicular(n)
            w = np.cross(n, u)
            ang = np.arctan2((pts - centre) @ w, (pts - centre) @ u)
            # Counter-clockwise seen from outside (from +n): increasing angle in (u, w).
            order = [cap_ids[i] for i in np.argsort(ang)]
            new_faces.append(tuple(order))
            new_planes.append(np.array([n[0], n[1], n[2], offset]))
        if len(new_faces) < 4:
            return EMPTY
        used = sorted({i for f in new_faces for i in f})
        remap = {old: k for k, old in enumerate(used)}
        verts = np.array([new_vertices[i] for i in used])
        faces = tuple(tuple(remap[i] for i in f) for f in new_faces)
        result = ConvexPolyhedron(verts, faces, np.array(new_planes))
        if check_sliver and result.volume() <= PIECE_VOLUME_EPS:
            return EMPTY
        return result

    def intersect(self, other: "ConvexPolyhedron") -> "ConvexPolyhedron":
        """The common part of two convex solids (EMPTY when they only touch).

        The solid with fewer vertices is clipped by the other's planes,
        greedily: the plane with a vertex furthest beyond it cuts next.  A
        plane no vertex lies beyond cannot cut any later result (each lies in
        the current one), so the loop ends when none is violated; the sliver
        test is made once, on the result.
        """
        if self.is_empty or other.is_empty or not _bounds_overlap(self, other):
            return EMPTY
        p, q = (self, other) if len(self.vertices) <= len(other.vertices) else (other, self)
        normals, offsets = q.planes[:, :3], q.planes[:, 3]
        result = p
        while True:
            s = result.vertices @ normals.T - offsets
            if np.any(s.min(axis=0) >= -CLIP_EPS):
                return EMPTY  # some plane has the whole solid on or beyond it
            worst = s.max(axis=0)
            k = int(np.argmax(worst))
            if worst[k] <= CLIP_EPS:
                return EMPTY if result.volume() <= PIECE_VOLUME_EPS else result
            result = result.clip(normals[k], float(offsets[k]), check_sliver=False)
            if result.is_empty:
                return EMPTY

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


def _dedupe_loop(loop: list[int]) -> list[int]:
    out: list[int] = []
    for i in loop:
        if not out or out[-1] != i:
            out.append(i)
    while len(out) > 1 and out[0] == out[-1]:
        out.pop()
    return out


def _perpendicular(n: np.ndarray) -> np.ndarray:
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, a)
    return u / np.linalg.norm(u)


def _bounds_overlap(a: ConvexPolyhedron, b: ConvexPolyhedron) -> bool:
    ba, bb = a.bounds(), b.bounds()
    return bool(np.all(ba[0] < bb[1] - CLIP_EPS) and np.all(bb[0] < ba[1] - CLIP_EPS))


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
    "csg_volume",
    "intersection_all",
    "prism",
    "union_volume",
]
