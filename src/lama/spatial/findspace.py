"""FINDSPACE: where a box-shaped target fits among box obstacles (thesis III.3.2).

Thesis III.3.2 asks where "a cuboidal approximation to the rotation volume of an
object can be placed without causing collisions", given cuboidal obstacles
(the rectangular intersection volumes of III.3.1 and appendix 2, A2.3), with no
rotation of the target (A2.4 proposes how rotation could be added; it is not
done here either).  Three computations of the same answer are given:

* :func:`strip_findspace_2d` -- the thesis's strip algorithm in the plane;
* :func:`findspace_3d` -- its three-dimensional generalisation by slices;
* :func:`free_positions` -- the answer in any dimension by configuration space:
  the region shrunk by the target's half sizes, minus each obstacle grown by
  them.

Each returns the legal positions of the target's *centre* as a
:class:`~lama.spatial.boxes.BoxSet` (the thesis's last step, "converting these
areas into position ranges for the part").  :func:`nearest_free` picks the legal
centre nearest a wanted one, or raises :class:`NoSpace` with the evidence.

Touching is legal
-----------------
Touching is not colliding in LAMA (DESIGN.md principle 5,
:data:`lama.tolerances.OVERLAP_EPS`): the target may rest against an obstacle,
fill a gap exactly, or overlap an obstacle by up to ``OVERLAP_EPS``.  All three
algorithms apply this one rule: each obstacle is first shrunk by
``OVERLAP_EPS`` on every side, and the target collides with it only when their
interiors overlap.  That is exactly "overlap deeper than ``OVERLAP_EPS`` along
every axis" (for boxes, a penetration depth above ``OVERLAP_EPS``: the rule of
:mod:`lama.spatial.intersection`) for obstacles thicker
than ``2 * OVERLAP_EPS`` (0.2 micrometres) and targets thicker than
``OVERLAP_EPS``; a thinner film cannot collide.  So a corridor exactly as wide as the target leaves a
zero-width range of legal centres (kept, not dropped), and two obstacles that
touch leave their common face free.  The target must lie inside the region
(its faces may lie on the region's).  Target sizes must be positive.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from lama.errors import LamaPlanningError
from lama.spatial.boxes import Box, BoxSet, Interval, difference_boxes
from lama.tolerances import INTERVAL_EPS, OVERLAP_EPS


class NoSpace(LamaPlanningError):
    """No legal place for the target: the evidence a planner backtracks on.

    ``region`` is the box searched, ``obstacles`` the obstacles that filled it
    (those that reach into it; none when the target is larger than the region)
    and ``target`` the target's full sizes, one per axis.
    """

    def __init__(self, region: Box, obstacles: Sequence[Box], target: Sequence[float], message: str = ""):
        self.region = region
        self.obstacles = tuple(obstacles)
        self.target = tuple(float(t) for t in target)
        self.message = message or _no_space_message(self.region, self.obstacles, self.target)
        super().__init__(self.message)


# --- the thesis's strip algorithm (III.3.2) -----------------------------------


def strip_findspace_2d(
    region: Box,
    obstacles: Sequence[Box],
    target: Sequence[float],
    *,
    literal: bool = False,
) -> BoxSet:
    """Legal centres of a ``target = (w, h)`` rectangle in ``region`` (thesis III.3.2).

    The algorithm as the thesis writes it (Figs. 3.7-3.11):

    1. Split the region into vertical strips at the obstacles' vertical sides
       (Fig. 3.8).
    2. Starting at the left, collect adjacent strips into a group whose width is
       at least the target's (``w``).
    3. Merge the group: divide its strips into horizontal strips along the
       obstacles' horizontal sides, mark each occupied horizontal strip 1 and
       each empty one 0, and OR the strips of the group (Figs. 3.9, 3.10).  Every
       run of empty horizontal strips at least as tall as the target (``h``) is
       an area of the solution.
    4. Slide the group: drop its leftmost strip and add strips on the right
       until it is again as wide as the target; merge again; repeat.
    5. The exception: a strip at least as wide as the target completes every
       group pending before it, and the scan starts anew from it.
    6. Convert each area to a range of the centre by moving its sides in by
       half the target's size (always non-empty: the area is at least as large
       as the target).  Areas may overlap (Fig. 3.11); the union is returned.

    Read literally, step 4 keeps one group per starting strip, the narrowest,
    and so misses a target that starts inside the group's first strip and ends
    beyond its last (it needs one more strip on the right).  By default every
    group such a target can straddle is merged -- for each starting strip, the
    narrowest group and each longer one whose inner strips (all but the first
    and last) are narrower than the target; a large strip (step 5) is never an
    inner strip, so groups stop at it and the scan goes on from it.  This makes
    the answer exact: it equals :func:`free_positions`.  ``literal=True`` runs
    the reading above instead: one group per start, and on meeting a large
    strip the pending group ends there and the scan starts anew from the large
    strip ("the next strip" read as the large one; read as the strip after it,
    the large strip's own area would be lost as well).  Every position it
    returns is legal, but some legal ones are missed.

    ``obstacles`` are boxes in the plane (anything outside the region is
    ignored); touching them is legal (module docstring).
    """
    _check_dim(region, 2, "region")
    sizes = _sizes(target, 2)
    obs = _effective(obstacles, 2)
    return _strip_2d(region, obs, float(sizes[0]), float(sizes[1]), literal)


def findspace_3d(region: Box, obstacles: Sequence[Box], target_sizes: Sequence[float]) -> BoxSet:
    """Legal centres of a ``(w, d, h)`` box in a 3D ``region`` (thesis III.3.2, last paragraph).

    Projecting every obstacle onto the bottom plane and running the 2D
    algorithm "requires all the space 'above' an area to be free", so the thesis
    segments the third axis into slices at the obstacles' horizontal faces,
    collects adjacent slices into groups at least as tall as the target (the
    same scan as the strips, with the same completion: every group a target can
    straddle), merges each group's obstacles into one two-dimensional slice and
    runs the 2D algorithm on it.  Each 2D answer is lifted by the group's range
    of centre heights.  Equals :func:`free_positions`.
    """
    _check_dim(region, 3, "region")
    sizes = _sizes(target_sizes, 3)
    w, d, h = (float(s) for s in sizes)
    obs = _clip(_effective(obstacles, 3), region)
    zr = region.intervals[2]
    if region.is_empty or zr.width < h - INTERVAL_EPS:
        return BoxSet.empty(3)
    zs = _cuts([zr.lo, zr.hi] + [v for o in obs for v in (o.intervals[2].lo, o.intervals[2].hi)])
    footprint = region.project((0, 1))
    olo = np.array([_index(zs, o.intervals[2].lo) for o in obs], dtype=int)
    ohi = np.array([_index(zs, o.intervals[2].hi) for o in obs], dtype=int)
    pieces: list[Box] = []
    for i, j in _groups(zs, h, literal=False):
        # "merge the slices into one two dimensional slice": every obstacle
        # reaching into the group's open height range.
        inside = (olo <= j) & (ohi > i)
        flat = [obs[n].project((0, 1)) for n in np.flatnonzero(inside)]
        plane = _strip_2d(footprint, flat, w, d, literal=False)
        heights = _centre_range(zs[i], zs[j + 1], h)
        pieces.extend(Box(b.intervals + (heights,)) for b in plane.boxes)
    return BoxSet.of(pieces, dim=3)


# --- configuration space ------------------------------------------------------


def free_positions(region: Box, obstacles: Sequence[Box], target_half_sizes: Sequence[float]) -> BoxSet:
    """Legal centres of a box target, in any dimension, by configuration space.

    A target of half sizes ``r`` centred at ``c`` lies in ``region`` exactly
    when ``c`` is in the region shrunk by ``r``, and collides with an obstacle
    exactly when ``c`` is in the *interior* of the obstacle grown by ``r``
    (after the ``OVERLAP_EPS`` shrink of the module docstring).  The answer is
    the shrunk region minus the interior of each grown obstacle: touching
    (a target face on an obstacle face) is legal, and since each obstacle's
    interior is removed on its own -- not the interior of their union -- the
    face two touching obstacles share stays free for a target that fits the gap
    exactly.  This is the thesis's answer (III.3.2) computed without strips;
    the box sets are exact, so the three algorithms agree.
    """
    dim = region.dim
    half = _sizes(target_half_sizes, dim)
    inner = region.expand(-half)
    if inner.is_empty:
        return BoxSet.empty(dim)
    grown = [o.expand(half) for o in _effective(obstacles, dim)]
    return difference_boxes(BoxSet.from_box(inner), grown)


def nearest_free(
    free: BoxSet,
    point: Sequence[float],
    *,
    region: Box,
    obstacles: Sequence[Box],
    target: Sequence[float],
) -> np.ndarray:
    """The legal centre in ``free`` nearest ``point`` (exact: the minimum over its boxes).

    ``region``, ``obstacles`` and ``target`` (full sizes) are the problem that
    produced ``free``; they are the evidence carried by :class:`NoSpace`,
    raised when ``free`` is empty -- never ``None``.
    """
    if free.is_empty:
        dim = region.dim
        sizes = _sizes(target, dim)
        relevant = [o for o in obstacles if _reaches_into(o, region)]
        raise NoSpace(region, relevant, sizes)
    return free.nearest(point)


# --- the strip machinery ------------------------------------------------------


def _strip_2d(region: Box, obs: Sequence[Box], w: float, h: float, literal: bool) -> BoxSet:
    """III.3.2 on obstacles already shrunk by OVERLAP_EPS."""
    if region.is_empty:
        return BoxSet.empty(2)
    xr, yr = region.intervals
    if xr.width < w - INTERVAL_EPS or yr.width < h - INTERVAL_EPS:
        return BoxSet.empty(2)
    obs = _clip(obs, region)
    # Step 1: vertical strips at the obstacles' vertical sides (Fig. 3.8), and
    # the horizontal strips that divide them (Fig. 3.10).
    xs = _cuts([xr.lo, xr.hi] + [v for o in obs for v in (o.intervals[0].lo, o.intervals[0].hi)])
    ys = _cuts([yr.lo, yr.hi] + [v for o in obs for v in (o.intervals[1].lo, o.intervals[1].hi)])
    occupied = np.zeros((len(xs) - 1, len(ys) - 1), dtype=bool)  # 1 = occupied (Fig. 3.10)
    for o in obs:
        i0, i1 = _index(xs, o.intervals[0].lo), _index(xs, o.intervals[0].hi)
        k0, k1 = _index(ys, o.intervals[1].lo), _index(ys, o.intervals[1].hi)
        occupied[i0:i1, k0:k1] = True
    pieces: list[Box] = []
    merged = None
    last = None
    for i, j in _groups(xs, w, literal):
        # Step 3: merge the group by an inclusive OR of its strips (Fig. 3.9),
        # reusing the previous group's OR when this one extends it.
        if last is not None and last[0] == i and last[1] == j - 1:
            merged = merged | occupied[j]
        else:
            merged = np.any(occupied[i : j + 1], axis=0)
        last = (i, j)
        across = _centre_range(xs[i], xs[j + 1], w)
        for a, b in _empty_runs(merged):
            if ys[b + 1] - ys[a] >= h - INTERVAL_EPS:
                pieces.append(Box((across, _centre_range(ys[a], ys[b + 1], h))))
    return BoxSet.of(pieces, dim=2)


def _groups(edges: np.ndarray, size: float, literal: bool) -> list[tuple[int, int]]:
    """The groups ``(first, last)`` of adjacent strips the scan merges (III.3.2 steps 2, 4, 5).

    ``edges`` are the strips' sides, left to right.  A group is at least
    ``size`` wide.  See :func:`strip_findspace_2d` for the literal reading and
    the complete one.
    """
    n = len(edges) - 1
    widths = np.diff(edges)
    groups: list[tuple[int, int]] = []
    if literal:
        i = 0
        while i < n:
            j = i
            large = widths[i] >= size - INTERVAL_EPS
            while not large and edges[j + 1] - edges[i] < size - INTERVAL_EPS:
                j += 1
                if j >= n:
                    return groups
                large = widths[j] >= size - INTERVAL_EPS
            groups.append((i, j))
            # A large strip completes the pending group; the scan starts anew
            # from it (or, when it began the group, from the strip after it).
            i = j if large and j > i else i + 1
        return groups
    j = 0
    for i in range(n):
        # The narrowest group from strip i (slides right as i does).
        j = max(j, i)
        while j < n and edges[j + 1] - edges[i] < size - INTERVAL_EPS:
            j += 1
        if j >= n:
            break
        groups.append((i, j))
        # Longer groups a target starting inside strip i can straddle: their
        # inner strips i+1..last-1 are narrower than the target (so none of
        # them is a large strip).
        last = j + 1
        while last < n and edges[last] - edges[i + 1] < size - INTERVAL_EPS:
            groups.append((i, last))
            last += 1
    return groups


def _empty_runs(merged: np.ndarray) -> list[tuple[int, int]]:
    """Runs ``(first, last)`` of empty (0) horizontal strips."""
    free = np.concatenate([[0], (~merged).astype(np.int8), [0]])
    d = np.diff(free)
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


def _cuts(values: Sequence[float]) -> np.ndarray:
    """Sorted distinct coordinates, those within INTERVAL_EPS counted once."""
    u = np.unique(np.asarray(values, dtype=float))
    keep = np.concatenate([[True], np.diff(u) > INTERVAL_EPS])
    return u[keep]


def _index(cuts: np.ndarray, v: float) -> int:
    """The index of the cut ``v`` was merged into."""
    return int(np.searchsorted(cuts, v + INTERVAL_EPS, side="right") - 1)


def _centre_range(a: float, b: float, size: float) -> Interval:
    """The centres of a ``size``-long target inside ``[a, b]`` (``b - a >= size - eps``)."""
    lo, hi = a + 0.5 * size, b - 0.5 * size
    return Interval(lo, max(lo, hi))


# --- shared preparation -------------------------------------------------------


def _effective(obstacles: Sequence[Box], dim: int) -> list[Box]:
    """The obstacles as the touching rule sees them: shrunk by OVERLAP_EPS.

    One too thin to keep any width (so that no target could overlap it by more
    than OVERLAP_EPS) cannot collide and is dropped.
    """
    out = []
    for o in obstacles:
        _check_dim(o, dim, "obstacle")
        if o.is_empty:
            continue
        e = o.expand(-OVERLAP_EPS)
        if e.is_empty or np.any(e.widths <= INTERVAL_EPS):
            continue
        out.append(e)
    return out


def _clip(obs: Sequence[Box], region: Box) -> list[Box]:
    """The parts of the obstacles inside the region that have interior."""
    out = []
    for o in obs:
        c = o.intersection(region)
        if not c.is_empty and np.all(c.widths > INTERVAL_EPS):
            out.append(c)
    return out


def _reaches_into(obstacle: Box, region: Box) -> bool:
    if obstacle.dim != region.dim or obstacle.is_empty or region.is_empty:
        return False
    return bool(np.all(obstacle.lo < region.hi) and np.all(obstacle.hi > region.lo))


def _sizes(sizes: Sequence[float], dim: int) -> np.ndarray:
    s = np.asarray(sizes, dtype=float).ravel()
    if s.shape != (dim,):
        raise ValueError(f"expected {dim} target sizes, got {s.size}")
    if not np.all(np.isfinite(s)) or np.any(s <= 0.0):
        raise ValueError(f"expected positive target sizes, got {tuple(s.tolist())}")
    return s


def _check_dim(box: Box, dim: int, what: str) -> None:
    if not isinstance(box, Box):
        raise TypeError(f"expected a Box for the {what}, got {type(box).__name__}")
    if box.dim != dim:
        raise ValueError(f"expected a {dim}-dimensional {what}, got {box.dim} dimensions")


def _no_space_message(region: Box, obstacles: tuple[Box, ...], target: tuple[float, ...]) -> str:
    size = " x ".join(f"{t:g}" for t in target)
    if region.is_empty:
        return f"no room for a {size} target: the region is empty"
    widths = region.widths
    for axis, (t, w) in enumerate(zip(target, widths)):
        if t > w + INTERVAL_EPS:
            return (
                f"no room for a {size} target in {region!r}: expected the region at least "
                f"{t:g} wide along axis {axis}, got {w:g}"
            )
    return f"no room for a {size} target in {region!r}: {len(obstacles)} obstacle(s) fill it"


__all__ = [
    "NoSpace",
    "findspace_3d",
    "free_positions",
    "nearest_free",
    "strip_findspace_2d",
]
