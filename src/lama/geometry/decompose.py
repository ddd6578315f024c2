"""Exact convex decomposition of parts with holes (for collision and physics).

Collision libraries and MuJoCo take convex solids; MuJoCo replaces a mesh by its
convex hull, so a part with a hole must be given as convex pieces
(../shared/PHYSICS.md).  Every positive primitive is split around the holes that
cross it -- through holes, blind holes, holes that only cut a corner -- by
:meth:`ConvexPolyhedron.subtract`: piece k lies outside the hole's k-th face plane
and inside its earlier ones.  The pieces are convex, pairwise disjoint and sum to
the part's volume; at every hole they are exact (a bore keeps its circumscribed
n-gon, LANGUAGE.md 3).

Positive cylinders: with ``fine=True`` (the default, for collision and physics)
a positive cylinder's outer surface becomes an inscribed polygon within
``sagitta`` of the true circle; the decomposition reports the largest such
error.  With ``fine=False`` the pieces are exactly the part's polyhedral model.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

from lama.geometry.convex import ConvexPolyhedron
from lama.geometry.parts import Part
from lama.geometry.primitives import Cylinder
from lama.tolerances import CYLINDER_SAGITTA


@dataclass(frozen=True)
class ConvexPiece:
    """One convex piece, in the part's frame, cut from the positive ``source``."""

    polyhedron: ConvexPolyhedron
    source: str

    def volume(self) -> float:
        return self.polyhedron.volume()


@dataclass(frozen=True)
class Decomposition:
    """A part as disjoint convex pieces.

    ``surface_error``: the largest distance (metres) by which the pieces' outer
    surface lies inside the true solid (0 for the polyhedral model).
    """

    part: str
    pieces: tuple[ConvexPiece, ...]
    surface_error: float

    def volume(self) -> float:
        return sum(p.volume() for p in self.pieces)


# id(part) -> (a weak reference to the part, {(fine, sagitta): Decomposition}).
_CACHE: dict[int, tuple[weakref.ref, dict]] = {}


def decompose(part: Part, fine: bool = True, sagitta: float = CYLINDER_SAGITTA) -> Decomposition:
    """The part's solid as disjoint convex pieces (see the module docstring).

    Parts are immutable, so the result is remembered for as long as the part
    lives (the pieces are immutable values too).
    """
    entry = _CACHE.get(id(part))
    if entry is None or entry[0]() is not part:
        key_id = id(part)
        entry = (weakref.ref(part, lambda _ref: _CACHE.pop(key_id, None)), {})
        _CACHE[key_id] = entry
    per_part = entry[1]
    key = (fine, sagitta)
    if key not in per_part:
        per_part[key] = _decompose(part, fine, sagitta)
    return per_part[key]


def _decompose(part: Part, fine: bool, sagitta: float) -> Decomposition:
    error = 0.0
    positives: list[tuple[str, ConvexPolyhedron]] = []
    for o in part.objects:
        if o.negative:
            continue
        prim = o.primitive
        if fine:
            solid = prim.fine_polyhedron(sagitta)
            if isinstance(prim, Cylinder):
                error = max(error, prim.fine_sagitta(sagitta))
        else:
            solid = prim.polyhedron
        positives.append((o.name, solid.transformed(o.frame)))
    negatives = [o.polyhedron() for o in part.objects if o.negative]
    pieces: list[ConvexPiece] = []
    earlier: list[ConvexPolyhedron] = []
    for name, solid in positives:
        current = [solid]
        for cutter in earlier + negatives:
            current = [q for piece in current for q in piece.subtract(cutter)]
        pieces.extend(ConvexPiece(q, name) for q in current)
        earlier.append(solid)
    return Decomposition(part.name, tuple(pieces), error)
