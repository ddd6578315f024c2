"""Intervals, boxes and box sets: the ranges of thesis III.2.4-III.2.5.

The thesis represents the legal values of a position parameter as min-max
ranges, and the legal positions on a constraint plane as "sets of rectangular
areas aligned with the axes of the base coordinate system" (III.2.5, Fig. 3.5);
combining constraints intersects them, and FINDSPACE (III.3.2) answers with such
areas.  This module gives those ranges as values:

* :class:`Interval` -- a closed range ``[lo, hi]`` (zero width allowed and kept);
* :class:`IntervalSet` -- a finite union of closed intervals;
* :class:`Box` -- an n-dimensional product of intervals (x, y, theta, ...);
* :class:`BoxSet` -- a finite union of closed boxes.

Every value is immutable and every operation returns a new value.  The empty
result is a real value (``Interval.EMPTY``, ``IntervalSet()``,
``Box.empty(n)``, ``BoxSet.empty(n)``), never ``None``.

Closed-set conventions
----------------------
Every set here is *closed*: it contains its boundary.  A zero-width member (a
point, a segment, a face) is a legal, if tight, range and is kept, never
dropped (:data:`lama.tolerances.INTERVAL_EPS`: coordinates closer than this are
the same point).  Union and intersection are the ordinary ones, so the
intersection of two boxes that only touch is their common face.

The complement of a closed set is open, so the two operations that remove
points return a closure, chosen so that touching is not colliding (DESIGN.md
principle 5):

* ``A.difference(B)`` is ``A`` minus the *interior* of ``B``.  What only touches
  ``B`` stays: ``[0, 2] - [1, 3]`` is ``[0, 1]`` and ``[0, 2] - [0, 2]`` is the
  two end points.  ``A - A`` is therefore ``A``'s boundary, a set of measure
  zero.  :func:`difference_all` subtracts the interior of each set in turn, so a
  face that two subtrahends share survives (FINDSPACE relies on this: a target
  may fill a gap exactly).
* ``A.complement(U)`` is the closure of ``U - A``; equivalently ``U`` minus the
  interior of ``A`` *relative to* ``U`` (so ``U.complement(U)`` is empty and
  ``A``'s faces lying on ``U``'s boundary are not kept).

With these conventions De Morgan's laws hold exactly for
``complement(A & B) == complement(A) | complement(B)`` and, for
``complement(A | B)`` versus ``complement(A) & complement(B)``, up to a set of
measure zero on shared boundaries; ``complement(complement(A))`` is ``A`` less
its lower-dimensional parts.  So every law of set algebra holds for measure and
for the membership of points away from boundaries, which is what the property
tests check.  Two box sets are the same set when the measure of their symmetric
difference is zero and each is :meth:`BoxSet.within` the other.

Representation
--------------
A box set keeps its boxes closed and *interior-disjoint* (closed boxes that
tile a region must share faces), in a canonical slab form: along the first axis,
maximal runs of open slabs whose cross-sections are equal become one box per
box of that cross-section (recursively canonical), and what a breakpoint adds
beyond the closures of the slabs on either side becomes a zero-width piece.
The form depends only on the point set, so equal sets have equal boxes (after
snapping coordinates within ``INTERVAL_EPS``); the measure is the sum of the
boxes' volumes.  Every operation is exact: it decomposes space along the
operands' breakpoints (points and the open strata between them), decides each
stratum, and coalesces.

The module is laid out as shapely lays out its functions: values and
constructors, then predicates, measurement and set operations in separate
sections of each class, the ``*_all`` reductions, and last the private
decomposition engine on plain arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Iterable, Iterator, Sequence, Union

import numpy as np

from lama.tolerances import INTERVAL_EPS

# --- intervals ----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Interval:
    """The closed range ``[lo, hi]`` of one parameter (thesis III.2.4's min-max).

    ``lo <= hi``; a zero-width interval is a point and is kept.  An ``hi`` below
    ``lo`` by no more than :data:`INTERVAL_EPS` is the same point (``hi`` is set
    to ``lo``); further below is an error.  ``Interval.EMPTY`` is the empty
    range (stored as ``lo = +inf, hi = -inf``).
    """

    lo: float
    hi: float

    EMPTY: ClassVar["Interval"]

    def __post_init__(self) -> None:
        lo, hi = float(self.lo), float(self.hi)
        if math.isnan(lo) or math.isnan(hi):
            raise ValueError(f"expected numbers for an interval, got [{self.lo}, {self.hi}]")
        if lo == math.inf and hi == -math.inf:
            object.__setattr__(self, "lo", lo)
            object.__setattr__(self, "hi", hi)
            return
        if math.isinf(lo) or math.isinf(hi):
            raise ValueError(f"expected a bounded interval, got [{lo}, {hi}]")
        if hi < lo:
            if lo - hi > INTERVAL_EPS:
                raise ValueError(f"expected lo <= hi, got [{lo}, {hi}]; use Interval.EMPTY for no range")
            hi = lo
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)

    # constructors
    @classmethod
    def point(cls, x: float) -> "Interval":
        """The zero-width interval ``[x, x]``."""
        return cls(x, x)

    @classmethod
    def spanning(cls, a: float, b: float) -> "Interval":
        """``[a, b]``, or ``Interval.EMPTY`` when ``b < a`` beyond ``INTERVAL_EPS``."""
        if b < a - INTERVAL_EPS:
            return cls.EMPTY
        return cls(a, max(a, b))

    # predicates
    @property
    def is_empty(self) -> bool:
        return self.lo > self.hi

    @property
    def is_point(self) -> bool:
        return not self.is_empty and self.hi - self.lo <= INTERVAL_EPS

    def contains(self, x: float) -> bool:
        """Whether ``x`` lies in the interval, boundary included (within ``INTERVAL_EPS``)."""
        return (not self.is_empty) and self.lo - INTERVAL_EPS <= x <= self.hi + INTERVAL_EPS

    def covers(self, other: "Interval") -> bool:
        """Whether every point of ``other`` is in this interval."""
        if other.is_empty:
            return True
        return self.contains(other.lo) and self.contains(other.hi)

    # measurement
    @property
    def width(self) -> float:
        return 0.0 if self.is_empty else self.hi - self.lo

    @property
    def centre(self) -> float:
        if self.is_empty:
            raise ValueError("the empty interval has no centre")
        return 0.5 * (self.lo + self.hi)

    def nearest(self, x: float) -> float:
        """The point of the interval nearest ``x``."""
        if self.is_empty:
            raise ValueError("the empty interval has no nearest point")
        return min(max(float(x), self.lo), self.hi)

    def distance(self, x: float) -> float:
        return abs(float(x) - self.nearest(x))

    # operations
    def intersection(self, other: "Interval") -> "Interval":
        """The common part: touching intervals meet in a point, disjoint ones in EMPTY."""
        if self.is_empty or other.is_empty:
            return Interval.EMPTY
        return Interval.spanning(max(self.lo, other.lo), min(self.hi, other.hi))

    def hull(self, other: "Interval") -> "Interval":
        """The smallest interval holding both (EMPTY is the identity)."""
        if self.is_empty:
            return other
        if other.is_empty:
            return self
        return Interval(min(self.lo, other.lo), max(self.hi, other.hi))

    def expand(self, margin: float) -> "Interval":
        """``[lo - margin, hi + margin]``; a negative margin shrinks, to EMPTY if it inverts."""
        if self.is_empty:
            return self
        return Interval.spanning(self.lo - margin, self.hi + margin)

    def __repr__(self) -> str:
        return "Interval.EMPTY" if self.is_empty else f"Interval({self.lo!r}, {self.hi!r})"


Interval.EMPTY = Interval(math.inf, -math.inf)


@dataclass(frozen=True, slots=True)
class IntervalSet:
    """A union of disjoint, sorted, non-adjacent closed intervals.

    The constructor normalises whatever it is given: intervals that overlap,
    touch or lie within ``INTERVAL_EPS`` of each other are merged; empty ones
    are dropped; zero-width ones are kept.  ``IntervalSet()`` is the empty set.
    Set operations follow the module's closed-set conventions.
    """

    intervals: tuple[Interval, ...] = ()

    def __post_init__(self) -> None:
        ivs = tuple(self.intervals)
        for iv in ivs:
            if not isinstance(iv, Interval):
                raise TypeError(f"expected Interval members, got {type(iv).__name__}")
        lo, hi = _intervals_to_arrays(ivs)
        (lo, hi), = _snap([(lo, hi)])
        lo, hi = _union(lo, hi)
        object.__setattr__(self, "intervals", _arrays_to_intervals(lo, hi))

    @classmethod
    def of(cls, *intervals: Interval) -> "IntervalSet":
        return cls(tuple(intervals))

    @classmethod
    def _wrap(cls, lo: np.ndarray, hi: np.ndarray) -> "IntervalSet":
        obj = object.__new__(cls)
        object.__setattr__(obj, "intervals", _arrays_to_intervals(lo, hi))
        return obj

    def _arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return _intervals_to_arrays(self.intervals)

    def __iter__(self) -> Iterator[Interval]:
        return iter(self.intervals)

    def __len__(self) -> int:
        return len(self.intervals)

    # --- predicates ---------------------------------------------------------
    @property
    def is_empty(self) -> bool:
        return not self.intervals

    def contains(self, x: float) -> bool:
        """Whether ``x`` is in the set, boundary included (within ``INTERVAL_EPS``)."""
        return any(iv.contains(x) for iv in self.intervals)

    def within(self, other: "IntervalSet") -> bool:
        """Whether every point of this set is in ``other`` (exact)."""
        (a, b) = _snap([self._arrays(), other._arrays()])
        return len(_cdiff(a, b)[0]) == 0

    # --- measurement --------------------------------------------------------
    def measure(self) -> float:
        """Total length."""
        return float(sum(iv.width for iv in self.intervals))

    def hull(self) -> Interval:
        if self.is_empty:
            return Interval.EMPTY
        return Interval(self.intervals[0].lo, self.intervals[-1].hi)

    def nearest(self, x: float) -> float:
        """The point of the set nearest ``x`` (the lower one on a tie)."""
        if self.is_empty:
            raise ValueError("the empty interval set has no nearest point")
        best = min(self.intervals, key=lambda iv: iv.distance(x))
        return best.nearest(x)

    def distance(self, x: float) -> float:
        return abs(float(x) - self.nearest(x))

    # --- set operations -----------------------------------------------------
    def union(self, other: "IntervalSet") -> "IntervalSet":
        return union_all((self, other))

    def intersection(self, other: "IntervalSet") -> "IntervalSet":
        return intersection_all((self, other))

    def difference(self, other: "IntervalSet") -> "IntervalSet":
        """This set minus the interior of ``other`` (touching points stay)."""
        return difference_all(self, (other,))

    def complement(self, universe: Interval) -> "IntervalSet":
        """The closure of ``universe`` minus this set."""
        u = _intervals_to_arrays((universe,))
        a, b = _snap([u, self._arrays()])
        return IntervalSet._wrap(*_cdiff(a, b))

    def symmetric_difference(self, other: "IntervalSet") -> "IntervalSet":
        return self.difference(other).union(other.difference(self))

    def __repr__(self) -> str:
        inner = ", ".join(f"[{iv.lo!r}, {iv.hi!r}]" for iv in self.intervals)
        return f"IntervalSet({inner})"


# --- boxes --------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Box:
    """A closed box: the product of one :class:`Interval` per axis.

    A box with any empty interval is empty, stored with every interval EMPTY so
    that all empty boxes of one dimension are equal.  Zero-width sides are kept.
    """

    intervals: tuple[Interval, ...]

    def __post_init__(self) -> None:
        ivs = tuple(self.intervals)
        if not ivs:
            raise ValueError("expected a box of at least one dimension, got none")
        for iv in ivs:
            if not isinstance(iv, Interval):
                raise TypeError(f"expected Interval sides, got {type(iv).__name__}")
        if any(iv.is_empty for iv in ivs):
            ivs = (Interval.EMPTY,) * len(ivs)
        object.__setattr__(self, "intervals", ivs)

    # constructors
    @classmethod
    def from_bounds(cls, lo: Sequence[float], hi: Sequence[float]) -> "Box":
        """The box ``[lo[0], hi[0]] x [lo[1], hi[1]] x ...``."""
        lo_, hi_ = np.asarray(lo, dtype=float).ravel(), np.asarray(hi, dtype=float).ravel()
        if lo_.shape != hi_.shape:
            raise ValueError(f"expected bounds of one length, got {lo_.size} and {hi_.size}")
        return cls(tuple(Interval(a, b) for a, b in zip(lo_, hi_)))

    @classmethod
    def around(cls, centre: Sequence[float], half_sizes: Sequence[float] | float) -> "Box":
        """The box centred at ``centre`` with the given half sizes."""
        c = np.asarray(centre, dtype=float).ravel()
        h = np.broadcast_to(np.asarray(half_sizes, dtype=float), c.shape)
        return cls.from_bounds(c - h, c + h)

    @classmethod
    def empty(cls, dim: int) -> "Box":
        return cls((Interval.EMPTY,) * dim)

    @property
    def dim(self) -> int:
        return len(self.intervals)

    @property
    def lo(self) -> np.ndarray:
        return np.array([iv.lo for iv in self.intervals])

    @property
    def hi(self) -> np.ndarray:
        return np.array([iv.hi for iv in self.intervals])

    # predicates
    @property
    def is_empty(self) -> bool:
        return self.intervals[0].is_empty

    def contains(self, point: Sequence[float]) -> bool:
        """Whether ``point`` is in the box, boundary included (within ``INTERVAL_EPS``)."""
        p = _point(point, self.dim)
        return all(iv.contains(x) for iv, x in zip(self.intervals, p))

    def covers(self, other: "Box") -> bool:
        """Whether every point of ``other`` is in this box."""
        _same_dim(self.dim, other.dim)
        if other.is_empty:
            return True
        return all(a.covers(b) for a, b in zip(self.intervals, other.intervals))

    # measurement
    @property
    def widths(self) -> np.ndarray:
        return np.array([iv.width for iv in self.intervals])

    @property
    def centre(self) -> np.ndarray:
        return np.array([iv.centre for iv in self.intervals])

    def volume(self) -> float:
        """The product of the widths (0 for empty and for zero-width boxes)."""
        return 0.0 if self.is_empty else float(np.prod(self.widths))

    def nearest(self, point: Sequence[float]) -> np.ndarray:
        """The point of the box nearest ``point`` (the clamp)."""
        if self.is_empty:
            raise ValueError("the empty box has no nearest point")
        p = _point(point, self.dim)
        return np.clip(p, self.lo, self.hi)

    def distance(self, point: Sequence[float]) -> float:
        p = _point(point, self.dim)
        return float(np.linalg.norm(p - self.nearest(p)))

    # operations
    def intersection(self, other: "Box") -> "Box":
        """The common part (touching boxes meet in a zero-width box)."""
        _same_dim(self.dim, other.dim)
        return Box(tuple(a.intersection(b) for a, b in zip(self.intervals, other.intervals)))

    def hull(self, other: "Box") -> "Box":
        _same_dim(self.dim, other.dim)
        if self.is_empty:
            return other
        if other.is_empty:
            return self
        return Box(tuple(a.hull(b) for a, b in zip(self.intervals, other.intervals)))

    def expand(self, margins: Sequence[float] | float) -> "Box":
        """Each side moved out by its margin (per axis, or one for all).

        A negative margin shrinks; a side that inverts by more than
        ``INTERVAL_EPS`` makes the box empty, one that closes exactly leaves a
        zero-width side.
        """
        m = np.broadcast_to(np.asarray(margins, dtype=float), (self.dim,))
        return Box(tuple(iv.expand(float(x)) for iv, x in zip(self.intervals, m)))

    def project(self, axes: Sequence[int]) -> "Box":
        """The box of the given axes only (e.g. ``(0, 1)`` for the xy footprint)."""
        return Box(tuple(self.intervals[a] for a in axes))

    def product(self, other: "Box") -> "Box":
        """This box times ``other``: the axes of both, this box's first."""
        return Box(self.intervals + other.intervals)

    def __repr__(self) -> str:
        if self.is_empty:
            return f"Box.empty({self.dim})"
        sides = " x ".join(f"[{iv.lo!r}, {iv.hi!r}]" for iv in self.intervals)
        return f"Box({sides})"


# --- box sets -----------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class BoxSet:
    """A finite union of closed boxes of one dimension, kept canonical.

    ``lo`` and ``hi`` are read-only ``(r, dim)`` arrays of the canonical,
    interior-disjoint boxes (see the module docstring).  ``BoxSet(dim, lo, hi)``
    accepts any boxes (overlapping, touching, zero-width) and normalises them;
    :meth:`of`, :meth:`from_box` and :meth:`empty` are the usual doors.  Equality
    (``==``) is equality of the canonical boxes; for sets computed along
    different routes compare with :meth:`same_set_as`.
    """

    dim: int
    lo: np.ndarray
    hi: np.ndarray

    def __post_init__(self) -> None:
        dim = int(self.dim)
        if dim < 1:
            raise ValueError(f"expected a dimension of at least 1, got {dim}")
        lo = np.array(self.lo, dtype=float).reshape(-1, dim)
        hi = np.array(self.hi, dtype=float).reshape(-1, dim)
        if lo.shape != hi.shape:
            raise ValueError(f"expected lo and hi of one shape, got {lo.shape} and {hi.shape}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError("expected finite box bounds")
        bad = np.any(hi < lo - INTERVAL_EPS, axis=1)
        if np.any(bad):
            raise ValueError(f"expected lo <= hi in every box, got lo={lo[bad][0]} hi={hi[bad][0]}")
        hi = np.maximum(hi, lo)
        (lo, hi), = _snap([(lo, hi)])
        lo, hi = _union(lo, hi)
        _freeze(self, dim, lo, hi)

    # --- constructors -------------------------------------------------------
    @classmethod
    def empty(cls, dim: int) -> "BoxSet":
        return cls._wrap(dim, np.zeros((0, dim)), np.zeros((0, dim)))

    @classmethod
    def of(cls, boxes: Iterable[Box], dim: int | None = None) -> "BoxSet":
        """The union of ``boxes`` (empty boxes are dropped); ``dim`` is needed for none."""
        boxes = tuple(boxes)
        if dim is None:
            if not boxes:
                raise ValueError("BoxSet.of needs dim when given no boxes")
            dim = boxes[0].dim
        kept = []
        for b in boxes:
            _same_dim(dim, b.dim)
            if not b.is_empty:
                kept.append(b)
        if not kept:
            return cls.empty(dim)
        return cls(dim, np.array([b.lo for b in kept]), np.array([b.hi for b in kept]))

    @classmethod
    def from_box(cls, box: Box) -> "BoxSet":
        return cls.of((box,), dim=box.dim)

    @classmethod
    def _wrap(cls, dim: int, lo: np.ndarray, hi: np.ndarray) -> "BoxSet":
        """Wrap arrays already canonical (the engine's output)."""
        obj = object.__new__(cls)
        _freeze(obj, dim, lo, hi)
        return obj

    # --- views --------------------------------------------------------------
    @property
    def boxes(self) -> tuple[Box, ...]:
        return tuple(Box.from_bounds(a, b) for a, b in zip(self.lo, self.hi))

    def __len__(self) -> int:
        return len(self.lo)

    def __iter__(self) -> Iterator[Box]:
        return iter(self.boxes)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, BoxSet):
            return NotImplemented
        return (
            self.dim == other.dim
            and self.lo.shape == other.lo.shape
            and bool(np.array_equal(self.lo, other.lo) and np.array_equal(self.hi, other.hi))
        )

    def __hash__(self) -> int:
        return hash((self.dim, self.lo.tobytes(), self.hi.tobytes()))

    def __repr__(self) -> str:
        if self.is_empty:
            return f"BoxSet.empty({self.dim})"
        shown = ", ".join(repr(b) for b in self.boxes[:4])
        more = f", ... {len(self) - 4} more" if len(self) > 4 else ""
        return f"BoxSet(dim={self.dim}, {len(self)} boxes: {shown}{more})"

    # --- predicates ---------------------------------------------------------
    @property
    def is_empty(self) -> bool:
        return len(self.lo) == 0

    def contains(self, point: Sequence[float]) -> bool:
        """Whether ``point`` is in the set, boundary included (within ``INTERVAL_EPS``)."""
        return bool(self.contains_points(np.asarray(point, dtype=float).reshape(1, self.dim))[0])

    def contains_points(self, points: np.ndarray) -> np.ndarray:
        """For each row of ``points`` ``(N, dim)``, whether it is in the set."""
        p = np.asarray(points, dtype=float).reshape(-1, self.dim)
        out = np.zeros(len(p), dtype=bool)
        if self.is_empty:
            return out
        lo, hi = self.lo - INTERVAL_EPS, self.hi + INTERVAL_EPS
        step = max(1, 4_000_000 // max(1, len(lo) * self.dim))
        for s in range(0, len(p), step):
            q = p[s : s + step, None, :]
            out[s : s + step] = np.any(np.all((q >= lo) & (q <= hi), axis=2), axis=1)
        return out

    def within(self, other: "BoxSet") -> bool:
        """Whether every point of this set is in ``other`` (exact, boundaries included)."""
        _same_dim(self.dim, other.dim)
        a, b = _snap([self._arrays(), other._arrays()])
        return len(_cdiff(a, b)[0]) == 0

    def same_set_as(self, other: "BoxSet") -> bool:
        """Whether the two are the same point set (each within the other)."""
        return self.within(other) and other.within(self)

    # --- measurement --------------------------------------------------------
    def measure(self) -> float:
        """Total volume (area in 2D, length in 1D): the boxes are interior-disjoint."""
        if self.is_empty:
            return 0.0
        return float(np.sum(np.prod(self.hi - self.lo, axis=1)))

    def bounds(self) -> Box:
        """The smallest box holding the set (empty box for the empty set)."""
        if self.is_empty:
            return Box.empty(self.dim)
        return Box.from_bounds(self.lo.min(axis=0), self.hi.max(axis=0))

    def nearest(self, point: Sequence[float]) -> np.ndarray:
        """The point of the set nearest ``point``: exact, the minimum over the boxes.

        Ties go to the canonically first box.  The empty set has no nearest
        point (``ValueError``); FINDSPACE turns that into evidence
        (:class:`lama.spatial.findspace.NoSpace`).
        """
        if self.is_empty:
            raise ValueError("the empty box set has no nearest point")
        p = _point(point, self.dim)
        q = np.clip(p, self.lo, self.hi)
        d = np.sum((q - p) ** 2, axis=1)
        return q[int(np.argmin(d))]

    def distance(self, point: Sequence[float]) -> float:
        p = _point(point, self.dim)
        return float(np.linalg.norm(self.nearest(p) - p))

    # --- set operations -----------------------------------------------------
    def union(self, other: "BoxSet") -> "BoxSet":
        return union_all((self, other))

    def intersection(self, other: "BoxSet") -> "BoxSet":
        return intersection_all((self, other))

    def difference(self, other: "BoxSet") -> "BoxSet":
        """This set minus the interior of ``other``: what only touches ``other`` stays."""
        return difference_all(self, (other,))

    def complement(self, universe: Box) -> "BoxSet":
        """The closure of ``universe`` minus this set."""
        _same_dim(self.dim, universe.dim)
        if universe.is_empty:
            return BoxSet.empty(self.dim)
        u = (universe.lo[None, :], universe.hi[None, :])
        a, b = _snap([u, self._arrays()])
        return BoxSet._wrap(self.dim, *_cdiff(a, b))

    def symmetric_difference(self, other: "BoxSet") -> "BoxSet":
        """``(A - B) | (B - A)``: of measure zero exactly when the sets agree a.e."""
        return self.difference(other).union(other.difference(self))

    def _arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lo, self.hi


# --- reductions ---------------------------------------------------------------

SetLike = Union[IntervalSet, BoxSet]


def union_all(sets: Sequence[SetLike]) -> SetLike:
    """The union of every set in ``sets`` (all BoxSets of one dimension, or all IntervalSets)."""
    kind, dim, pairs = _operands(sets, "union_all")
    (lo, hi), = _snap([_concat(pairs, dim)])
    return _rebuild(kind, dim, *_union(lo, hi))


def intersection_all(sets: Sequence[SetLike]) -> SetLike:
    """The common part of every set in ``sets``."""
    kind, dim, pairs = _operands(sets, "intersection_all")
    return _rebuild(kind, dim, *_intersect(_snap(pairs)))


def difference_all(base: SetLike, subtrahends: Sequence[SetLike]) -> SetLike:
    """``base`` minus the interior of each subtrahend in turn.

    Equal to ``base.difference(s1).difference(s2)...``: a face that two
    subtrahends share is in neither's interior and survives.  Computed in one
    pass as ``base`` intersected with each subtrahend's closed complement in a
    universe strictly larger than all of them.
    """
    kind, dim, pairs = _operands((base, *subtrahends), "difference_all")
    if len(pairs[0][0]) == 0 or len(pairs) == 1:
        return _rebuild(kind, dim, *pairs[0])
    every = _concat(pairs, dim)
    margin = 1.0 + float(np.max(every[1]) - np.min(every[0])) if len(every[0]) else 1.0
    ulo = every[0].min(axis=0) - margin
    uhi = every[1].max(axis=0) + margin
    snapped = _snap([(ulo[None, :], uhi[None, :]), *pairs])
    universe, base_arr, subs = snapped[0], snapped[1], snapped[2:]
    parts = [base_arr] + [_cdiff(universe, s) for s in subs if len(s[0])]
    return _rebuild(kind, dim, *_intersect(parts))


def difference_boxes(base: BoxSet, boxes: Sequence[Box]) -> BoxSet:
    """``base`` minus the interior of each box: ``difference_all`` for single boxes.

    The configuration-space FINDSPACE subtracts one grown obstacle at a time;
    this does all of them in one sweep (a box with a zero-width side has no
    interior and removes nothing).
    """
    dim = base.dim
    kept = []
    for b in boxes:
        _same_dim(dim, b.dim)
        if not b.is_empty:
            kept.append(b)
    if base.is_empty or not kept:
        return base
    flo = np.array([b.lo for b in kept])
    fhi = np.array([b.hi for b in kept])
    (alo, ahi), (flo, fhi) = _snap([base._arrays(), (flo, fhi)])
    solid = np.all(fhi > flo, axis=1)
    return BoxSet._wrap(dim, *_subint((alo, ahi), (flo[solid], fhi[solid])))


# --- small helpers ------------------------------------------------------------


def _freeze(obj: BoxSet, dim: int, lo: np.ndarray, hi: np.ndarray) -> None:
    lo = np.array(lo, dtype=float).reshape(-1, dim)
    hi = np.array(hi, dtype=float).reshape(-1, dim)
    lo.flags.writeable = False
    hi.flags.writeable = False
    object.__setattr__(obj, "dim", dim)
    object.__setattr__(obj, "lo", lo)
    object.__setattr__(obj, "hi", hi)


def _point(point: Sequence[float], dim: int) -> np.ndarray:
    p = np.asarray(point, dtype=float).ravel()
    if p.shape != (dim,):
        raise ValueError(f"expected a point of {dim} coordinates, got {p.size}")
    return p


def _same_dim(a: int, b: int) -> None:
    if a != b:
        raise ValueError(f"expected dimension {a}, got {b}")


def _intervals_to_arrays(ivs: Sequence[Interval]) -> tuple[np.ndarray, np.ndarray]:
    kept = [iv for iv in ivs if not iv.is_empty]
    lo = np.array([[iv.lo] for iv in kept], dtype=float).reshape(-1, 1)
    hi = np.array([[iv.hi] for iv in kept], dtype=float).reshape(-1, 1)
    return lo, hi


def _arrays_to_intervals(lo: np.ndarray, hi: np.ndarray) -> tuple[Interval, ...]:
    return tuple(Interval(float(a), float(b)) for a, b in zip(lo[:, 0], hi[:, 0]))


def _operands(sets: Sequence[SetLike], name: str) -> tuple[type, int, list]:
    sets = tuple(sets)
    if not sets:
        raise ValueError(f"{name} needs at least one set")
    kind = type(sets[0])
    if kind not in (IntervalSet, BoxSet):
        raise TypeError(f"expected IntervalSet or BoxSet, got {kind.__name__}")
    for s in sets:
        if type(s) is not kind:
            raise TypeError(f"expected every set to be a {kind.__name__}, got {type(s).__name__}")
    if kind is IntervalSet:
        return kind, 1, [s._arrays() for s in sets]
    dim = sets[0].dim
    for s in sets:
        _same_dim(dim, s.dim)
    return kind, dim, [s._arrays() for s in sets]


def _rebuild(kind: type, dim: int, lo: np.ndarray, hi: np.ndarray) -> SetLike:
    if kind is IntervalSet:
        return IntervalSet._wrap(lo, hi)
    return BoxSet._wrap(dim, lo, hi)


def _concat(pairs: Sequence[tuple[np.ndarray, np.ndarray]], dim: int) -> tuple[np.ndarray, np.ndarray]:
    if not pairs:
        return np.zeros((0, dim)), np.zeros((0, dim))
    return np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs])


# --- the decomposition engine (private; plain arrays) -------------------------
#
# A set is a pair ``(lo, hi)`` of ``(r, k)`` float arrays: a bag of closed
# boxes.  The engine's outputs are canonical; its inputs may be any bags whose
# coordinates were snapped together (``_snap``), so that equal coordinates are
# equal floats and every comparison below is exact.
#
# Along the first axis the breakpoints ``P`` cut space into strata: the points
# ``P[j]`` and the open slabs ``(P[j], P[j+1])``.  A box ``[a, b]`` with
# ``a = P[li]`` and ``b = P[ri]`` covers the open slabs ``li <= j < ri`` and the
# points ``li <= j <= ri``.  An operation decides the cross-section of its result
# on every stratum (one dimension down, recursively; 1D by membership vectors),
# then ``_assemble`` merges runs of equal open cross-sections and adds, at each
# point, what the point's cross-section has beyond the closures of its two
# neighbouring slabs (the "residual").

_Arr = tuple[np.ndarray, np.ndarray]


def _snap(pairs: Sequence[_Arr]) -> list[_Arr]:
    """Replace coordinates within INTERVAL_EPS of each other (per axis) by one value."""
    pairs = [(np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)) for lo, hi in pairs]
    if not pairs:
        return []
    k = pairs[0][0].shape[1]
    out = [(lo.copy(), hi.copy()) for lo, hi in pairs]
    for d in range(k):
        vals = np.concatenate([np.concatenate([lo[:, d], hi[:, d]]) for lo, hi in pairs])
        if vals.size < 2:
            continue
        u = np.unique(vals)
        gaps = np.diff(u) > INTERVAL_EPS
        if np.all(gaps):
            continue
        start = np.concatenate([[True], gaps])
        rep = u[start][np.cumsum(start) - 1]
        for lo, hi in out:
            lo[:, d] = rep[np.searchsorted(u, lo[:, d])]
            hi[:, d] = rep[np.searchsorted(u, hi[:, d])]
    return out


def _empty(k: int) -> _Arr:
    return np.zeros((0, k)), np.zeros((0, k))


def _cat(a: _Arr, b: _Arr) -> _Arr:
    if len(a[0]) == 0:
        return b
    if len(b[0]) == 0:
        return a
    return np.concatenate([a[0], b[0]]), np.concatenate([a[1], b[1]])


def _same(a: _Arr, b: _Arr) -> bool:
    return a[0].shape == b[0].shape and bool(np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]))


def _breaks(*sets: _Arr) -> np.ndarray:
    return np.unique(np.concatenate([c for lo, hi in sets for c in (lo[:, 0], hi[:, 0])]))


# 1D: membership of the points P[j] and of the open strata (P[j], P[j+1]).


def _membership(P: np.ndarray, s: _Arr) -> tuple[np.ndarray, np.ndarray]:
    m = len(P)
    if len(s[0]) == 0:
        return np.zeros(m, dtype=bool), np.zeros(max(m - 1, 0), dtype=bool)
    li = np.searchsorted(P, s[0][:, 0])
    ri = np.searchsorted(P, s[1][:, 0])
    pt = np.cumsum(np.bincount(li, minlength=m + 1) - np.bincount(ri + 1, minlength=m + 1))[:m] > 0
    op = np.cumsum(np.bincount(li, minlength=m) - np.bincount(ri, minlength=m))[: m - 1] > 0
    return pt, op


def _from_membership(P: np.ndarray, pt: np.ndarray, op: np.ndarray) -> _Arr:
    m = len(P)
    if m == 0:
        return _empty(1)
    seq = np.zeros(2 * m + 1, dtype=np.int8)
    seq[1 : 2 * m : 2] = pt
    seq[2 : 2 * m - 1 : 2] = op
    d = np.diff(seq)
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return P[starts // 2][:, None], P[(ends + 1) // 2][:, None]


def _union1(s: _Arr) -> _Arr:
    if len(s[0]) == 0:
        return _empty(1)
    P = _breaks(s)
    return _from_membership(P, *_membership(P, s))


def _intersect1(sets: Sequence[_Arr]) -> _Arr:
    P = _breaks(*sets)
    pt = np.ones(len(P), dtype=bool)
    op = np.ones(len(P) - 1, dtype=bool)
    for s in sets:
        a, b = _membership(P, s)
        pt &= a
        op &= b
    return _from_membership(P, pt, op)


def _cdiff1(a: _Arr, b: _Arr) -> _Arr:
    P = _breaks(a, b)
    pa, oa = _membership(P, a)
    pb, ob = _membership(P, b)
    op = oa & ~ob
    pt = pa & ~pb
    pt[:-1] |= op
    pt[1:] |= op
    return _from_membership(P, pt, op)


def _subint1(a: _Arr, f: _Arr) -> _Arr:
    P = _breaks(a, f)
    m = len(P)
    pa, oa = _membership(P, a)
    li = np.searchsorted(P, f[0][:, 0])
    ri = np.searchsorted(P, f[1][:, 0])
    of = np.cumsum(np.bincount(li, minlength=m) - np.bincount(ri, minlength=m))[: m - 1] > 0
    pf = np.cumsum(np.bincount(li + 1, minlength=m + 1) - np.bincount(ri, minlength=m + 1))[:m] > 0
    return _from_membership(P, pa & ~pf, oa & ~of)


# n-D: one axis at a time.


class _Slabs:
    """The boxes of one bag indexed by the strata of the first axis they meet.

    ``open(j)``: the boxes covering the open slab ``(P[j], P[j+1])``;
    ``point(j)``: those holding the point ``P[j]``; ``strict(j)``: those with
    ``P[j]`` strictly inside; ``zero(j)``: those of zero width at ``P[j]``.
    Each is the cross-section's bag (the first axis dropped).  The tables are
    built once, in time proportional to the incidences.
    """

    def __init__(self, s: _Arr, P: np.ndarray):
        self.sub = (s[0][:, 1:], s[1][:, 1:])
        self.k = s[0].shape[1] - 1
        self.li = np.searchsorted(P, s[0][:, 0])
        self.ri = np.searchsorted(P, s[1][:, 0])
        self.m = len(P)
        self._tables: dict[str, tuple[np.ndarray, np.ndarray]] = {}

    def _table(self, kind: str) -> tuple[np.ndarray, np.ndarray]:
        if kind not in self._tables:
            first, stop = {
                "open": (self.li, self.ri),
                "point": (self.li, self.ri + 1),
                "strict": (self.li + 1, self.ri),
                "zero": (self.li, np.where(self.li == self.ri, self.ri + 1, self.li)),
            }[kind]
            lengths = np.maximum(stop - first, 0)
            box = np.repeat(np.arange(len(first)), lengths)
            runs = np.cumsum(lengths) - lengths
            stratum = first[box] + (np.arange(len(box)) - np.repeat(runs, lengths))
            order = np.argsort(stratum, kind="stable")
            bounds = np.searchsorted(stratum[order], np.arange(self.m + 1))
            self._tables[kind] = (box[order], bounds)
        return self._tables[kind]

    def _get(self, kind: str, j: int) -> _Arr:
        boxes, bounds = self._table(kind)
        idx = boxes[bounds[j] : bounds[j + 1]]
        return self.sub[0][idx], self.sub[1][idx]

    def open(self, j: int) -> _Arr:
        return self._get("open", j)

    def point(self, j: int) -> _Arr:
        return self._get("point", j)

    def strict(self, j: int) -> _Arr:
        return self._get("strict", j)

    def zero(self, j: int) -> _Arr:
        return self._get("zero", j)

    def zero_points(self) -> np.ndarray:
        return np.unique(self.li[self.li == self.ri])


def _union(lo: np.ndarray, hi: np.ndarray) -> _Arr:
    """The canonical union of a bag of closed boxes."""
    k = lo.shape[1]
    if len(lo) == 0:
        return _empty(k)
    if k == 1:
        return _union1((lo, hi))
    P = _breaks((lo, hi))
    sl = _Slabs((lo, hi), P)
    opens = []
    for j in range(len(P) - 1):
        sub = sl.open(j)
        opens.append(_union(*sub) if len(sub[0]) else _empty(k - 1))
    # A point adds to its neighbours' closures only through zero-width boxes.
    resid: dict[int, _Arr] = {}
    for j in sl.zero_points().tolist():
        r = _cdiff(sl.zero(j), _neighbours(opens, j, k))
        if len(r[0]):
            resid[j] = r
    return _assemble(P, opens, resid, k)


def _intersect(sets: Sequence[_Arr]) -> _Arr:
    """The canonical intersection of bags."""
    k = sets[0][0].shape[1]
    if any(len(s[0]) == 0 for s in sets):
        return _empty(k)
    if len(sets) == 1:
        return _union(*sets[0])
    if k == 1:
        return _intersect1(sets)
    P = _breaks(*sets)
    m = len(P)
    sls = [_Slabs(s, P) for s in sets]
    opens = []
    for j in range(m - 1):
        subs = []
        for sl in sls:
            sub = sl.open(j)
            if len(sub[0]) == 0:
                break
            subs.append(sub)
        opens.append(_intersect(subs) if len(subs) == len(sls) else _empty(k - 1))
    resid: dict[int, _Arr] = {}
    for j in range(m):
        subs = []
        for sl in sls:
            sub = sl.point(j)
            if len(sub[0]) == 0:
                break
            subs.append(sub)
        if len(subs) < len(sls):
            continue
        r = _residual(_intersect(subs), opens, j, k)
        if len(r[0]):
            resid[j] = r
    return _assemble(P, opens, resid, k)


def _cdiff(a: _Arr, b: _Arr) -> _Arr:
    """The closure of ``a`` minus ``b`` (canonical)."""
    k = a[0].shape[1]
    if len(a[0]) == 0:
        return _empty(k)
    if len(b[0]) == 0:
        return _union(*a)
    if k == 1:
        return _cdiff1(a, b)
    P = _breaks(a, b)
    sa, sb = _Slabs(a, P), _Slabs(b, P)
    opens = []
    for j in range(len(P) - 1):
        sub = sa.open(j)
        opens.append(_cdiff(sub, sb.open(j)) if len(sub[0]) else _empty(k - 1))
    # A point adds to its neighbours' closures only through a's zero-width boxes.
    resid: dict[int, _Arr] = {}
    for j in sa.zero_points().tolist():
        here = _cdiff(sa.zero(j), sb.point(j))
        r = _cdiff(here, _neighbours(opens, j, k))
        if len(r[0]):
            resid[j] = r
    return _assemble(P, opens, resid, k)


def _subint(a: _Arr, f: _Arr) -> _Arr:
    """``a`` minus the open interior of each box of ``f`` (all of positive width)."""
    k = a[0].shape[1]
    if len(a[0]) == 0:
        return _empty(k)
    if len(f[0]) == 0:
        return _union(*a)
    if k == 1:
        return _subint1(a, f)
    P = _breaks(a, f)
    m = len(P)
    sa, sf = _Slabs(a, P), _Slabs(f, P)
    opens = []
    for j in range(m - 1):
        sub = sa.open(j)
        opens.append(_subint(sub, sf.open(j)) if len(sub[0]) else _empty(k - 1))
    # A point can differ from its neighbours only where a box of a has zero
    # width there or a box of f starts or ends there.
    edge = np.zeros(m, dtype=bool)
    edge[sa.zero_points()] = True
    edge[sf.li] = True
    edge[sf.ri] = True
    resid: dict[int, _Arr] = {}
    for j in np.flatnonzero(edge).tolist():
        sub = sa.point(j)
        if len(sub[0]) == 0:
            continue
        r = _residual(_subint(sub, sf.strict(j)), opens, j, k)
        if len(r[0]):
            resid[j] = r
    return _assemble(P, opens, resid, k)


def _neighbours(opens: list[_Arr], j: int, k: int) -> _Arr:
    left = opens[j - 1] if j > 0 else _empty(k - 1)
    right = opens[j] if j < len(opens) else _empty(k - 1)
    return _cat(left, right)


def _residual(here: _Arr, opens: list[_Arr], j: int, k: int) -> _Arr:
    """What the cross-section ``here`` at point j adds to its neighbours' closures."""
    if len(here[0]) == 0:
        return here
    left = opens[j - 1] if j > 0 else None
    right = opens[j] if j < len(opens) else None
    if (left is not None and _same(here, left)) or (right is not None and _same(here, right)):
        return _empty(k - 1)
    return _cdiff(here, _neighbours(opens, j, k))


def _assemble(P: np.ndarray, opens: list[_Arr], resid: dict[int, _Arr], k: int) -> _Arr:
    """Canonical boxes from the cross-sections of the open strata and the residuals."""
    los: list[np.ndarray] = []
    his: list[np.ndarray] = []
    n = len(opens)
    j = 0
    while j < n:
        o = opens[j]
        if len(o[0]) == 0:
            j += 1
            continue
        s = j
        while j + 1 < n and _same(opens[j + 1], o):
            j += 1
        r = len(o[0])
        los.append(np.column_stack([np.full(r, P[s]), o[0]]))
        his.append(np.column_stack([np.full(r, P[j + 1]), o[1]]))
        j += 1
    for j, o in resid.items():
        r = len(o[0])
        los.append(np.column_stack([np.full(r, P[j]), o[0]]))
        his.append(np.column_stack([np.full(r, P[j]), o[1]]))
    if not los:
        return _empty(k)
    lo, hi = np.concatenate(los), np.concatenate(his)
    order = np.lexsort((hi[:, 0], lo[:, 0]))
    return lo[order], hi[order]


__all__ = [
    "Box",
    "BoxSet",
    "Interval",
    "IntervalSet",
    "difference_all",
    "difference_boxes",
    "intersection_all",
    "union_all",
]
