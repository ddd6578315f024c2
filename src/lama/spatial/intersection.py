"""INTERSECTION: where a solid overlaps the world, as aligned boxes (thesis A2.3, IV.1).

The thesis's spatial model answers one question for every planner above it:
"given a complex object (composed of polyhedra) at a given position in the
environment", return "an approximation to the intersection of the object with
any solid objects impinging on its volume" (IV.1).  The answer is "a list of
object numbers and rectangular intersection volumes" (appendix 2, A2.3): "a list
of the min-max xyz values (each a box aligned with the axes) of the intersection
volume", one per pair of primitives, since "each primitive object, being convex,
can only generate one intersection volume when intersected with another
primitive object" (IV.1).

LAMA keeps that interface and replaces the space-filling list of boxes, which the
thesis names its bottleneck (VII.2, DESIGN.md), by exact convex geometry:

- A :class:`Solid` is a named rigid body made of convex :class:`Piece` s, each a
  :class:`~lama.geometry.convex.ConvexPolyhedron` in world coordinates labelled
  with the primitive it came from.  A part becomes pieces through
  :func:`~lama.geometry.decompose.decompose`, which holds material only: a hole
  is absence of pieces, so a peg inside a bore meets nothing of the part around
  it (negative volumes, thesis II.2.1).
- :func:`intersect` reports every pair of pieces that overlap, each as an
  :class:`Intersection`: the two solids and labels, the aligned box of the exact
  intersection polyhedron in a frame the caller names (the thesis re-expressed
  the world's boxes "relative to the coordinate system of the gset and then
  approximated again", IV.4; here the exact polyhedron is mapped, so nothing is
  approximated twice), the penetration depth and the exact volume.  A primitive
  cut by holes is several convex pieces, so one pair of primitives can give
  several intersections (one per pair of pieces), each labelled with the
  primitive's name and numbered by piece.
- :class:`IntersectionIndex` holds many solids behind a broad phase so that a
  query costs what the solids near it cost, not what all of them do.

Touching is not intersecting.  Two pieces intersect only when their penetration
depth (the length of the shortest translation that separates them, from coal's
signed distance) exceeds :data:`lama.tolerances.OVERLAP_EPS`.  Solids sharing a
face, an edge or a point, a part resting on the table and a peg in a hole with
clearance all touch and report nothing.  The broad phase uses the same rule on
aligned bounds: boxes overlapping by no more than ``OVERLAP_EPS`` along some axis
can be separated by a translation that short, so their contents touch at most.

Cylinders (LANGUAGE.md 3: "wherever a fit or a collision is decided, a CYL is a
true cylinder and a CYL-HOLE its circumscribed n-gon"):

- A positive cylinder that no hole (and no earlier positive member) cuts is one
  piece, and the narrow phase decides on the *true* cylinder
  (``coal.Cylinder``).  Its :attr:`Piece.polyhedron` is the decomposition's fine
  inscribed polygon (within :data:`lama.tolerances.CYLINDER_SAGITTA` of the
  circle), from which the intersection's volume is computed; the box comes from
  the circumscribed polygon of the same sides (:attr:`Piece.outer`), so it
  always contains the true intersection and exceeds it by at most about one
  sagitta where the cylinder's curved side bounds it.  When the true cylinder
  penetrates by less than the sagitta the inscribed polygon may miss the other
  piece altogether: the intersection is then reported with its box and a
  volume of 0.
- The pieces of a cylinder cut by holes (the piston's BODY, the rod's ends) are
  convex polyhedra whose curved outer surface is the fine inscribed polygon:
  their flat faces and every hole wall are exact, and their outer surface lies
  at most ``CYLINDER_SAGITTA`` (1 um) inside the true cylinder.  A collision
  through that curved surface shallower than that can go unreported; nothing is
  ever reported that the true solids do not have.
- A hole is never approximated: a bore is its circumscribed n-gon exactly, so
  the clearance of a true-cylinder peg in a bore is exactly the difference of
  the radii.

Cuboid pieces go to coal as ``coal.Box``, true cylinders as ``coal.Cylinder``,
every other piece as a ``coal.Convex`` built from its own faces (no hull is
recomputed), all through :mod:`lama.spatial.coal_adapter`, whose requests run
coal's GJK and EPA to :data:`lama.tolerances.LENGTH_EPS` (their default of 1e-6
reports gaps below a micrometre as contact).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np

from lama.geometry.convex import ConvexPolyhedron
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame
from lama.geometry.parts import Part
from lama.geometry.primitives import Cylinder
from lama.spatial import coal_adapter
from lama.tolerances import CYLINDER_SAGITTA, DIRECTION_EPS, LENGTH_EPS, OVERLAP_EPS

# --- values -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class AlignedBox:
    """An axis-aligned box ``lo <= x <= hi`` in some frame (the thesis's min-max xyz).

    :data:`EMPTY_BOX` (``lo`` all +inf, ``hi`` all -inf) is the box of nothing.
    """

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]

    @classmethod
    def of_points(cls, points) -> "AlignedBox":
        """The smallest box holding ``points`` (n, 3); the empty box for none."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        if len(p) == 0:
            return EMPTY_BOX
        lo, hi = p.min(axis=0), p.max(axis=0)
        return cls(tuple(float(v) for v in lo), tuple(float(v) for v in hi))

    @property
    def is_empty(self) -> bool:
        return any(a > b for a, b in zip(self.lo, self.hi))

    def size(self) -> np.ndarray:
        if self.is_empty:
            return np.zeros(3)
        return np.asarray(self.hi) - np.asarray(self.lo)

    def center(self) -> np.ndarray:
        if self.is_empty:
            raise ValueError("the empty box has no centre")
        return (np.asarray(self.hi) + np.asarray(self.lo)) / 2.0

    def volume(self) -> float:
        return float(np.prod(self.size()))

    def corners(self) -> np.ndarray:
        """The 8 corners (8, 3); none for the empty box."""
        if self.is_empty:
            return np.zeros((0, 3))
        lo, hi = self.lo, self.hi
        return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])

    def contains(self, points, tol: float = 0.0) -> np.ndarray:
        """For each point, whether it lies in the box or within ``tol`` of it."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        if self.is_empty:
            return np.zeros(len(p), dtype=bool)
        return np.all((p >= np.asarray(self.lo) - tol) & (p <= np.asarray(self.hi) + tol), axis=1)


EMPTY_BOX = AlignedBox((math.inf,) * 3, (-math.inf,) * 3)


@dataclass(frozen=True, slots=True)
class TrueCylinder:
    """A true cylinder of ``radius`` and ``length`` along ``frame``'s z, centred on it."""

    radius: float
    length: float
    frame: Frame

    def transformed(self, frame: Frame) -> "TrueCylinder":
        return TrueCylinder(self.radius, self.length, frame @ self.frame)

    def bounds(self) -> np.ndarray:
        """Exact aligned bounds ``[[lo], [hi]]`` in the frame's parent."""
        axis = self.frame.axis(2)
        ext = self.radius * np.sqrt(np.clip(1.0 - axis**2, 0.0, 1.0))
        ends = self.frame.apply(np.array([[0.0, 0.0, -self.length / 2], [0.0, 0.0, self.length / 2]]))
        return np.vstack([ends.min(axis=0) - ext, ends.max(axis=0) + ext])


@dataclass(frozen=True, eq=False)
class Piece:
    """One convex piece of a solid, in world coordinates.

    ``polyhedron`` is the exact convex piece (for a cylinder, the decomposition's
    fine inscribed polygon).  ``cylinder`` is set when the narrow phase uses the
    true cylinder; then ``outer`` is its circumscribed polygon (it contains the
    true piece), otherwise ``outer`` is ``polyhedron``.  ``lo``/``hi`` bound the
    true piece.  ``geometry`` and ``transform`` are what coal is given.
    """

    label: str
    polyhedron: ConvexPolyhedron
    cylinder: TrueCylinder | None
    outer: ConvexPolyhedron
    lo: np.ndarray
    hi: np.ndarray
    geometry: object
    transform: object


@dataclass(frozen=True, slots=True)
class Intersection:
    """Two pieces that overlap (thesis A2.3: an object and its intersection volume).

    ``box`` is the aligned box of the exact intersection polyhedron in the frame
    the caller named (world by default); ``depth`` the penetration depth (> 0,
    from coal's signed distance); ``volume`` the exact volume of the pieces'
    polyhedra's common part.  ``piece_a`` / ``piece_b`` index
    :attr:`Solid.pieces`: a primitive cut by holes has several pieces.
    """

    solid_a: str
    label_a: str
    solid_b: str
    label_b: str
    box: AlignedBox
    depth: float
    volume: float
    piece_a: int
    piece_b: int


# --- solids -------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Model:
    """A piece in its solid's own frame, with its coal shape (shared by every pose)."""

    label: str
    polyhedron: ConvexPolyhedron
    outer: ConvexPolyhedron
    cylinder: TrueCylinder | None
    geometry: object
    geometry_frame: Frame  # the coal shape's frame in the solid's frame


class Solid:
    """A named rigid body in the world made of convex pieces (thesis IV.1, A2.3).

    Immutable.  Build one with :meth:`from_part` or :meth:`from_polyhedra`; move
    it with :meth:`at` (its own frame at a pose) or :meth:`moved` (displaced),
    which share the pieces' coal shapes and cost no decomposition.
    """

    __slots__ = ("_name", "_pose", "_models", "_pieces", "_lo", "_hi", "_piece_lo", "_piece_hi")

    def __init__(self, name: str, models: Sequence[_Model], pose: Frame):
        """Internal: use :meth:`from_part`, :meth:`from_polyhedra` or :meth:`at`."""
        object.__setattr__(self, "_name", str(name))
        object.__setattr__(self, "_pose", pose)
        object.__setattr__(self, "_models", tuple(models))
        object.__setattr__(self, "_pieces", None)

    def __setattr__(self, name, value):
        raise AttributeError("Solid is immutable")

    # --- constructors -------------------------------------------------------
    @classmethod
    def from_part(cls, part: Part, pose: Frame | None = None, name: str | None = None) -> "Solid":
        """The material of ``part`` (positives minus holes) with its frame at ``pose``.

        Pieces come from :func:`~lama.geometry.decompose.decompose` and are
        labelled with the positive primitive each was cut from.  A positive
        cylinder left whole is kept as a true cylinder (see the module notes).
        """
        dec = decompose(part, fine=True, sagitta=CYLINDER_SAGITTA)
        per_source = Counter(pc.source for pc in dec.pieces)
        models = []
        for pc in dec.pieces:
            obj = part.object(pc.source)
            prim = obj.primitive
            cylinder = None
            outer = pc.polyhedron
            if isinstance(prim, Cylinder) and per_source[pc.source] == 1:
                whole = prim.fine_polyhedron(CYLINDER_SAGITTA).transformed(obj.frame)
                if _same_vertices(whole, pc.polyhedron):
                    cylinder = TrueCylinder(prim.radius, prim.length, obj.frame)
                    sides = prim.sides_for_sagitta(CYLINDER_SAGITTA)
                    circumscribed = Cylinder(prim.radius, prim.length, sides=sides, negative=True)
                    outer = circumscribed.polyhedron.transformed(obj.frame)
            models.append(_model(pc.source, pc.polyhedron, outer, cylinder))
        return cls(part.name if name is None else name, models, Frame.identity() if pose is None else pose)

    @classmethod
    def from_polyhedra(cls, name: str, pieces: Iterable[tuple[str, ConvexPolyhedron]]) -> "Solid":
        """A solid of labelled convex polyhedra given in world coordinates.

        For obstacles, swept volumes and interaction volumes.  Empty polyhedra
        are dropped; a solid with no pieces is legal and intersects nothing.
        Its own frame is the world's (``pose`` is the identity).
        """
        models = [_model(str(label), poly, poly, None) for label, poly in pieces if not poly.is_empty]
        return cls(name, models, Frame.identity())

    def at(self, pose: Frame) -> "Solid":
        """The same solid with its own frame at ``pose`` (the part frame, for a part)."""
        return Solid(self._name, self._models, pose)

    def moved(self, displacement: Frame) -> "Solid":
        """The same solid displaced by ``displacement`` (world to world)."""
        return Solid(self._name, self._models, displacement @ self._pose)

    def named(self, name: str) -> "Solid":
        return Solid(name, self._models, self._pose)

    # --- views ----------------------------------------------------------------
    @property
    def name(self) -> str:
        return self._name

    @property
    def pose(self) -> Frame:
        """The solid's own frame in the world."""
        return self._pose

    @property
    def pieces(self) -> tuple[Piece, ...]:
        if self._pieces is None:
            pieces = tuple(_place(m, self._pose) for m in self._models)
            object.__setattr__(self, "_pieces", pieces)
            if pieces:
                plo = np.array([p.lo for p in pieces])
                phi = np.array([p.hi for p in pieces])
            else:
                plo = np.zeros((0, 3))
                phi = np.zeros((0, 3))
            object.__setattr__(self, "_piece_lo", plo)
            object.__setattr__(self, "_piece_hi", phi)
            lo = plo.min(axis=0) if pieces else np.full(3, math.inf)
            hi = phi.max(axis=0) if pieces else np.full(3, -math.inf)
            object.__setattr__(self, "_lo", tuple(float(v) for v in lo))
            object.__setattr__(self, "_hi", tuple(float(v) for v in hi))
        return self._pieces

    @property
    def is_empty(self) -> bool:
        return not self._models

    def bounds(self) -> AlignedBox:
        """World aligned bounds of the true solid (the empty box for no pieces)."""
        self.pieces  # places the pieces and caches their bounds
        if self.is_empty:
            return EMPTY_BOX
        return AlignedBox(self._lo, self._hi)

    def __repr__(self) -> str:
        return f"Solid({self._name!r}, {len(self._models)} pieces, pose={self._pose!r})"


def _same_vertices(a: ConvexPolyhedron, b: ConvexPolyhedron) -> bool:
    if a.vertices.shape != b.vertices.shape or len(a.faces) != len(b.faces):
        return False
    return bool(np.allclose(a.vertices, b.vertices, rtol=0.0, atol=LENGTH_EPS))


def _model(label: str, poly: ConvexPolyhedron, outer: ConvexPolyhedron, cylinder: TrueCylinder | None) -> _Model:
    if cylinder is not None:
        geometry = coal_adapter.cylinder(cylinder.radius, cylinder.length)
        return _Model(label, poly, outer, cylinder, geometry, cylinder.frame)
    box = _as_box(poly)
    if box is not None:
        size, frame = box
        return _Model(label, poly, outer, None, coal_adapter.box(size), frame)
    return _Model(label, poly, outer, None, coal_adapter.convex(poly.vertices, poly.faces), Frame.identity())


def _as_box(poly: ConvexPolyhedron) -> tuple[tuple[float, float, float], Frame] | None:
    """(full sizes, centre frame) when ``poly`` is a rectangular box, else None."""
    if len(poly.faces) != 6 or len(poly.vertices) != 8:
        return None
    normals = poly.planes[:, :3]
    offsets = poly.planes[:, 3]
    used: set[int] = set()
    axes, halves, centres = [], [], []
    for i in range(6):
        if i in used:
            continue
        partner = [j for j in range(6) if j != i and j not in used and normals[i] @ normals[j] < -1.0 + DIRECTION_EPS]
        if len(partner) != 1:
            return None
        j = partner[0]
        used.update((i, j))
        # Inside: normals[i] . x <= offsets[i] and -normals[i] . x <= offsets[j].
        axes.append(normals[i])
        halves.append((offsets[i] + offsets[j]) / 2.0)
        centres.append((offsets[i] - offsets[j]) / 2.0)
    if len(axes) != 3:
        return None
    r = np.column_stack(axes)
    if np.abs(r.T @ r - np.eye(3)).max() > DIRECTION_EPS:
        return None
    u, _, vt = np.linalg.svd(r)
    r = u @ vt
    if np.linalg.det(r) < 0:
        r[:, 2] = -r[:, 2]
        centres[2] = -centres[2]
    if min(halves) <= 0:
        return None
    centre = r @ np.array(centres)
    return (tuple(2.0 * h for h in halves), Frame(r, centre))


def _place(model: _Model, pose: Frame) -> Piece:
    poly = model.polyhedron.transformed(pose)
    outer = poly if model.outer is model.polyhedron else model.outer.transformed(pose)
    cylinder = None
    if model.cylinder is not None:
        cylinder = model.cylinder.transformed(pose)
        b = cylinder.bounds()
        lo, hi = b[0], b[1]
    else:
        lo, hi = poly.vertices.min(axis=0), poly.vertices.max(axis=0)
    g = pose @ model.geometry_frame
    transform = coal_adapter.placement(g.rotation, g.translation)
    return Piece(model.label, poly, cylinder, outer, lo, hi, model.geometry, transform)


# --- narrow phase -------------------------------------------------------------------


def _common(p: ConvexPolyhedron, q: ConvexPolyhedron) -> tuple[ConvexPolyhedron, float]:
    """The exact common part of two pieces and its volume."""
    common = p.intersect(q)
    return common, common.volume()


def _describe(a: Solid, i: int, b: Solid, j: int, depth: float, to_frame: Frame | None) -> Intersection:
    p, q = a.pieces[i], b.pieces[j]
    common, volume = _common(p.polyhedron, q.polyhedron)
    if p.cylinder is None and q.cylinder is None:
        outer = common
    else:
        outer = _common(p.outer, q.outer)[0]
    if outer.is_empty:
        # Coal saw an overlap the polyhedra do not (within rounding of the
        # touching band): answer the pieces' common bounds, which hold it.
        lo = np.maximum(p.lo, q.lo)
        hi = np.minimum(p.hi, q.hi)
        points = AlignedBox(tuple(lo), tuple(hi)).corners()
    else:
        points = outer.vertices
    if to_frame is not None:
        points = to_frame.apply(points)
    return Intersection(a.name, p.label, b.name, q.label, AlignedBox.of_points(points), depth, volume, i, j)


def _overlap_ok(lo_a, hi_a, lo_b, hi_b) -> bool:
    """Whether two aligned boxes (tuples) overlap by more than ``OVERLAP_EPS`` on every axis."""
    e = OVERLAP_EPS
    for k in range(3):
        if min(hi_a[k], hi_b[k]) - max(lo_a[k], lo_b[k]) <= e:
            return False
    return True


def _pairs(a: Solid, b: Solid, to_frame: Frame | None, signed: coal_adapter.SignedDistance) -> list[Intersection]:
    pa, pb = a.pieces, b.pieces
    if not pa or not pb or not _overlap_ok(a._lo, a._hi, b._lo, b._hi):
        return []
    if len(pa) == 1 and len(pb) == 1:
        candidates = [(0, 0)]
    else:
        ov = np.minimum(a._piece_hi[:, None, :], b._piece_hi[None, :, :]) - np.maximum(
            a._piece_lo[:, None, :], b._piece_lo[None, :, :]
        )
        candidates = [(int(i), int(j)) for i, j in np.argwhere(np.all(ov > OVERLAP_EPS, axis=2))]
    out = []
    for i, j in candidates:
        p, q = pa[i], pb[j]
        depth = -signed(p.geometry, p.transform, q.geometry, q.transform)
        if depth > OVERLAP_EPS:
            out.append(_describe(a, i, b, j, depth, to_frame))
    return out


def _inverse(frame: Frame | None) -> Frame | None:
    return None if frame is None else frame.inverse()


def intersect(a: Solid, b: Solid, frame: Frame | None = None) -> tuple[Intersection, ...]:
    """Every pair of pieces of ``a`` and ``b`` that overlap (thesis A2.3, IV.1).

    Boxes are in ``frame`` (a frame given in world coordinates; default the
    world).  Pieces that only touch (depth <= ``OVERLAP_EPS``) are not reported;
    an empty tuple means the solids are apart or touch.  Ordered by piece of
    ``a``, then piece of ``b``.
    """
    return tuple(_pairs(a, b, _inverse(frame), coal_adapter.SignedDistance()))


def distance(a: Solid, b: Solid) -> float:
    """Signed distance between two solids: the gap, or minus the deepest penetration.

    The minimum over pairs of pieces of coal's signed distance, so a negative
    value is the largest penetration depth among the pairs.  Pairs are visited
    in order of a lower bound from their aligned bounds (the gap between them,
    or minus their smallest overlap) and the search stops when the bound passes
    the best value.  ``inf`` when either solid has no pieces.
    """
    pa, pb = a.pieces, b.pieces
    if not pa or not pb:
        return math.inf
    gap = np.maximum(a._piece_lo[:, None, :] - b._piece_hi[None, :, :], b._piece_lo[None, :, :] - a._piece_hi[:, None, :])
    apart = np.linalg.norm(np.clip(gap, 0.0, None), axis=2)
    overlapping = np.all(gap < 0.0, axis=2)
    bound = np.where(overlapping, gap.max(axis=2), apart)  # -(smallest overlap) when overlapping
    signed = coal_adapter.SignedDistance()
    best = math.inf
    flat = bound.ravel()
    for k in np.argsort(flat, kind="stable"):
        if flat[k] >= best:
            break
        i, j = divmod(int(k), len(pb))
        p, q = pa[i], pb[j]
        best = min(best, signed(p.geometry, p.transform, q.geometry, q.transform))
    return float(best)


# --- broad phase ---------------------------------------------------------------------

_LEAF_SIZE = 4  # solids per leaf of the bounding-volume tree: a structural choice, not a tolerance


class IntersectionIndex:
    """Many solids behind a bounding-volume tree of their world bounds (thesis IV.1).

    The broad phase is a binary tree of axis-aligned boxes built top down (split
    at the median centre along the widest axis, up to four solids a leaf), so a
    query visits the branches whose boxes it overlaps: its cost grows with the
    solids near the query volume and the tree's depth (log n), not with n.  A
    tree copes with solids of very different sizes (a table and a pin) better
    than a uniform grid, and unlike sweep-and-prune on one axis it prunes along
    all three.  :meth:`collisions` queries the tree with every solid's bounds.

    Immutable: :meth:`with_solid` and :meth:`without` return a new index and
    rebuild the tree (O(n log n); about 15 ms for a thousand solids, see
    ``benchmarks/bench_intersection.py``).
    Solid names are identities: they are unique in an index, and a query skips
    the indexed solid of its own name (the query volume's old position).
    """

    __slots__ = ("_solids", "_by_name", "_lo", "_hi", "_nodes")

    def __init__(self, solids: Iterable[Solid] = ()):
        solids = tuple(solids)
        by_name: dict[str, int] = {}
        for k, s in enumerate(solids):
            if s.name in by_name:
                raise ValueError(f"expected unique solid names in an intersection index, found {s.name!r} twice")
            by_name[s.name] = k
        object.__setattr__(self, "_solids", solids)
        object.__setattr__(self, "_by_name", by_name)
        bounds = [s.bounds() for s in solids]
        lo = [b.lo for b in bounds]
        hi = [b.hi for b in bounds]
        object.__setattr__(self, "_lo", lo)
        object.__setattr__(self, "_hi", hi)
        live = [k for k, s in enumerate(solids) if not s.is_empty]
        object.__setattr__(self, "_nodes", _build_tree(np.array(lo).reshape(-1, 3), np.array(hi).reshape(-1, 3), live))

    def __setattr__(self, name, value):
        raise AttributeError("IntersectionIndex is immutable")

    # --- views ----------------------------------------------------------------
    @property
    def solids(self) -> tuple[Solid, ...]:
        return self._solids

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self._solids)

    def __len__(self) -> int:
        return len(self._solids)

    def __contains__(self, name: str) -> bool:
        return name in self._by_name

    def solid(self, name: str) -> Solid:
        if name not in self._by_name:
            raise KeyError(f"expected the name of an indexed solid, found {name!r}; available: {', '.join(self.names) or 'none'}")
        return self._solids[self._by_name[name]]

    # --- new indexes ------------------------------------------------------------
    def with_solid(self, solid: Solid) -> "IntersectionIndex":
        """A new index with ``solid`` added, or replacing the solid of its name."""
        if solid.name in self._by_name:
            k = self._by_name[solid.name]
            return IntersectionIndex(self._solids[:k] + (solid,) + self._solids[k + 1 :])
        return IntersectionIndex(self._solids + (solid,))

    def without(self, name: str) -> "IntersectionIndex":
        """A new index without the solid called ``name``."""
        self.solid(name)
        return IntersectionIndex(s for s in self._solids if s.name != name)

    # --- queries ------------------------------------------------------------------
    def candidates(self, volume: Solid, ignore: Iterable[str] = ()) -> tuple[str, ...]:
        """The broad phase alone: names of the solids whose bounds overlap the volume's."""
        return tuple(self._solids[k].name for k in self._near(volume, ignore))

    def query(self, volume: Solid, frame: Frame | None = None, ignore: Iterable[str] = ()) -> tuple[Intersection, ...]:
        """Every intersection of ``volume`` with the indexed solids (thesis A2.3).

        ``volume`` is ``solid_a`` of each answer.  Solids named in ``ignore``
        (and the one named like the volume) are skipped.  Ordered by the
        solids' order in the index, then by piece.
        """
        to_frame = _inverse(frame)
        signed = coal_adapter.SignedDistance()
        out: list[Intersection] = []
        for k in self._near(volume, ignore):
            out.extend(_pairs(volume, self._solids[k], to_frame, signed))
        return tuple(out)

    def collisions(self, frame: Frame | None = None) -> tuple[Intersection, ...]:
        """Every intersection between two indexed solids, earlier solid first."""
        to_frame = _inverse(frame)
        signed = coal_adapter.SignedDistance()
        out: list[Intersection] = []
        for i, s in enumerate(self._solids):
            if s.is_empty:
                continue
            for k in _search(self._nodes, self._lo[i], self._hi[i], self._lo, self._hi):
                if k > i:
                    out.extend(_pairs(s, self._solids[k], to_frame, signed))
        return tuple(out)

    def _near(self, volume: Solid, ignore: Iterable[str]) -> list[int]:
        if volume.is_empty:
            return []
        skip = set(ignore) | {volume.name}
        b = volume.bounds()
        found = _search(self._nodes, b.lo, b.hi, self._lo, self._hi)
        return [k for k in found if self._solids[k].name not in skip]

    def __repr__(self) -> str:
        return f"IntersectionIndex({len(self._solids)} solids)"


@dataclass(frozen=True)
class _Tree:
    """Flat bounding-volume tree: node k has bounds lo[k], hi[k]; an inner node has
    children left[k], right[k]; a leaf (left[k] == -1) holds members[k]."""

    lo: tuple[tuple[float, float, float], ...]
    hi: tuple[tuple[float, float, float], ...]
    left: tuple[int, ...]
    right: tuple[int, ...]
    members: tuple[tuple[int, ...], ...]


def _build_tree(lo: np.ndarray, hi: np.ndarray, live: list[int]) -> _Tree:
    nlo: list = []
    nhi: list = []
    left: list[int] = []
    right: list[int] = []
    members: list[tuple[int, ...]] = []
    if not live:
        return _Tree((), (), (), (), ())
    centre = np.zeros_like(lo)
    centre[live] = (lo[live] + hi[live]) / 2.0

    def node(ids: np.ndarray) -> int:
        k = len(nlo)
        nlo.append(tuple(float(v) for v in lo[ids].min(axis=0)))
        nhi.append(tuple(float(v) for v in hi[ids].max(axis=0)))
        left.append(-1)
        right.append(-1)
        members.append(())
        if len(ids) <= _LEAF_SIZE:
            members[k] = tuple(sorted(int(i) for i in ids))
            return k
        c = centre[ids]
        axis = int(np.argmax(c.max(axis=0) - c.min(axis=0)))
        order = ids[np.argsort(c[:, axis], kind="stable")]
        half = len(order) // 2
        left[k] = node(order[:half])
        right[k] = node(order[half:])
        return k

    node(np.array(live, dtype=int))
    return _Tree(tuple(nlo), tuple(nhi), tuple(left), tuple(right), tuple(members))


def _search(tree: _Tree, qlo, qhi, lo, hi) -> list[int]:
    """Indices of the solids whose bounds overlap ``[qlo, qhi]`` by more than
    ``OVERLAP_EPS`` on every axis, ascending."""
    if not tree.lo:
        return []
    e = OVERLAP_EPS
    x0, y0, z0 = (float(v) + e for v in qlo)
    x1, y1, z1 = (float(v) - e for v in qhi)
    if x1 - x0 <= -e or y1 - y0 <= -e or z1 - z0 <= -e:  # the query itself is thinner than e
        return []
    found: list[int] = []
    stack = [0]
    tlo, thi, tleft, tright, tmembers = tree.lo, tree.hi, tree.left, tree.right, tree.members
    while stack:
        k = stack.pop()
        a, b = tlo[k], thi[k]
        if b[0] <= x0 or b[1] <= y0 or b[2] <= z0 or a[0] >= x1 or a[1] >= y1 or a[2] >= z1:
            continue
        if tleft[k] < 0:
            for m in tmembers[k]:
                a, b = lo[m], hi[m]
                if (
                    b[0] > x0 and b[1] > y0 and b[2] > z0 and a[0] < x1 and a[1] < y1 and a[2] < z1
                    and b[0] - a[0] > e and b[1] - a[1] > e and b[2] - a[2] > e
                ):
                    found.append(m)
        else:
            stack.append(tright[k])
            stack.append(tleft[k])
    found.sort()
    return found


__all__ = [
    "EMPTY_BOX",
    "AlignedBox",
    "Intersection",
    "IntersectionIndex",
    "Piece",
    "Solid",
    "TrueCylinder",
    "distance",
    "intersect",
]
