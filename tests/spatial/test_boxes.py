"""Intervals, boxes and box sets: unit cases and Hypothesis properties.

Random sets live on a lattice of spacing 1/2 so that touching boxes, coincident
faces and zero-width members are common.  Membership is checked against brute
force on lattice points (on boundaries) and on quarter points (strictly inside
lattice cells, away from every boundary), where the exact answer is known:

* ``p`` is in a closed union of boxes when some box holds it;
* ``p`` is in the interior of such a union when every corner ``p + d*s``
  (``s`` in ``{-1, 1}^n``, ``d`` smaller than a quarter) is in it;
* ``p`` is in the closure of ``U - A`` when some such corner lies in ``U`` and
  outside ``A``.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lama.spatial.boxes import (
    Box,
    BoxSet,
    Interval,
    IntervalSet,
    difference_all,
    difference_boxes,
    intersection_all,
    union_all,
)
from lama.tolerances import INTERVAL_EPS

PROPS = settings(max_examples=100)
FEW = settings(max_examples=40)

STEP = 0.5
TOP = 4.0
DELTA = 0.1  # below a quarter of STEP: corners stay inside the cells around p
U2 = Box.from_bounds([-1.0, -1.0], [5.0, 5.0])
U3 = Box.from_bounds([-1.0, -1.0, -1.0], [5.0, 5.0, 5.0])

# --- strategies ---------------------------------------------------------------

coord = st.integers(0, int(TOP / STEP)).map(lambda v: v * STEP)


@st.composite
def intervals(draw):
    a, b = draw(coord), draw(coord)
    if draw(st.integers(0, 4)) == 0:
        b = a  # a zero-width member, often
    return Interval(min(a, b), max(a, b))


def boxes(dim):
    return st.tuples(*[intervals()] * dim).map(Box)


def box_sets(dim, max_boxes=4):
    return st.lists(boxes(dim), min_size=0, max_size=max_boxes).map(lambda bs: BoxSet.of(bs, dim=dim))


interval_sets = st.lists(intervals(), min_size=0, max_size=5).map(lambda ivs: IntervalSet(tuple(ivs)))
sets2 = box_sets(2)
sets3 = box_sets(3, max_boxes=3)

# --- brute force --------------------------------------------------------------


def lattice_points(dim, extra=True):
    ticks = np.arange(-1.0, TOP + 1.0 + 1e-9, STEP / 2)  # lattice and quarter points
    if not extra:
        ticks = ticks[(ticks >= -0.5) & (ticks <= TOP + 0.5)]
    return np.array(list(itertools.product(ticks, repeat=dim)))


PTS2 = lattice_points(2)
PTS3 = lattice_points(3, extra=False)[::3]
PTS1 = lattice_points(1)


def quarter(points):
    """The points strictly inside lattice cells: away from every boundary."""
    frac = np.mod(points, STEP)
    return points[np.all(np.isclose(frac, STEP / 2), axis=1)]


def in_boxes(points, bs):
    out = np.zeros(len(points), dtype=bool)
    for b in bs:
        if not b.is_empty:
            out |= np.all((points >= b.lo) & (points <= b.hi), axis=1)
    return out


def corners(dim):
    return np.array(list(itertools.product((-DELTA, DELTA), repeat=dim)))


def in_interior(points, bs):
    out = np.ones(len(points), dtype=bool)
    for c in corners(points.shape[1]):
        out &= in_boxes(points + c, bs)
    return out


def in_closed_complement(points, universe, bs):
    out = np.zeros(len(points), dtype=bool)
    for c in corners(points.shape[1]):
        q = points + c
        out |= in_boxes(q, [universe]) & ~in_boxes(q, bs)
    return out & in_boxes(points, [universe])


def cell_measure(s: BoxSet):
    """Area (volume) by counting the lattice cells whose centres are in ``s``."""
    ticks = np.arange(-1.0, TOP + 1.0, STEP) + STEP / 2
    centres = np.array(list(itertools.product(ticks, repeat=s.dim)))
    return float(np.count_nonzero(s.contains_points(centres))) * STEP**s.dim


def ae_equal(a: BoxSet, b: BoxSet) -> bool:
    """Equal up to a set of measure zero."""
    return a.symmetric_difference(b).measure() <= 1e-12


# --- Interval -----------------------------------------------------------------


def test_interval_keeps_zero_width_and_snaps_within_eps():
    p = Interval(2.0, 2.0)
    assert p.width == 0.0 and not p.is_empty and p.is_point
    q = Interval(2.0, 2.0 - INTERVAL_EPS / 2)
    assert q == Interval(2.0, 2.0)
    with pytest.raises(ValueError):
        Interval(2.0, 1.0)
    with pytest.raises(ValueError):
        Interval(float("nan"), 1.0)


def test_interval_empty_is_a_value():
    e = Interval.EMPTY
    assert e.is_empty and e.width == 0.0
    assert not e.contains(0.0)
    assert Interval(0, 1).intersection(Interval(2, 3)) == e
    assert e.hull(Interval(0, 1)) == Interval(0, 1)
    assert Interval(0, 1).expand(-0.6) == e
    with pytest.raises(ValueError):
        e.nearest(0.0)


def test_interval_touching_intersection_is_a_point():
    assert Interval(0, 1).intersection(Interval(1, 2)) == Interval(1, 1)
    assert Interval(0, 1).hull(Interval(3, 4)) == Interval(0, 4)
    assert Interval(0, 1).expand(-0.5) == Interval(0.5, 0.5)


def test_interval_nearest_and_contains():
    iv = Interval(1.0, 3.0)
    assert iv.nearest(-5) == 1.0 and iv.nearest(2.5) == 2.5 and iv.nearest(9) == 3.0
    assert iv.contains(1.0) and iv.contains(3.0 + INTERVAL_EPS / 2) and not iv.contains(3.1)
    assert iv.covers(Interval(1, 2)) and not iv.covers(Interval(0, 2))


def test_interval_is_immutable():
    with pytest.raises(dataclasses.FrozenInstanceError):
        Interval(0, 1).lo = 5.0  # type: ignore[misc]


# --- IntervalSet --------------------------------------------------------------


def test_interval_set_normalises_and_keeps_points():
    s = IntervalSet.of(Interval(5, 6), Interval(0, 1), Interval(1, 2), Interval(3, 3), Interval(1e-13 + 6, 7))
    assert s.intervals == (Interval(0, 2), Interval(3, 3), Interval(5, 7))
    assert s.measure() == pytest.approx(4.0)
    assert IntervalSet().is_empty and IntervalSet.of(Interval.EMPTY).is_empty


def test_interval_set_difference_keeps_touching_points():
    a = IntervalSet.of(Interval(0, 2))
    assert a.difference(IntervalSet.of(Interval(1, 3))).intervals == (Interval(0, 1),)
    assert a.difference(a).intervals == (Interval(0, 0), Interval(2, 2))
    assert a.difference(IntervalSet.of(Interval(1, 1))) == a  # a point has no interior


def test_interval_set_complement_is_the_closure():
    a = IntervalSet.of(Interval(0, 1), Interval(3, 3))
    u = Interval(0, 6)
    assert a.complement(u).intervals == (Interval(1, 6),)  # the point 3 leaves no gap
    assert a.complement(u).complement(u).intervals == (Interval(0, 1),)


@PROPS
@given(interval_sets, interval_sets)
def test_interval_set_membership_matches_brute_force(a, b):
    p = PTS1
    ia, ib = in_boxes(p, [Box((iv,)) for iv in a]), in_boxes(p, [Box((iv,)) for iv in b])
    bb = [Box((iv,)) for iv in b]

    def got(s):
        return np.array([s.contains(x) for x in p[:, 0]])

    assert np.array_equal(got(a.union(b)), ia | ib)
    assert np.array_equal(got(a.intersection(b)), ia & ib)
    assert np.array_equal(got(a.difference(b)), ia & ~in_interior(p, bb))
    u = Interval(-1, 5)
    assert np.array_equal(got(b.complement(u)), in_closed_complement(p, Box((u,)), bb))


@PROPS
@given(interval_sets, interval_sets, interval_sets)
def test_interval_set_algebra(a, b, c):
    assert a.union(b) == b.union(a)
    assert a.intersection(b) == b.intersection(a)
    assert a.union(b).union(c) == a.union(b.union(c))
    assert a.intersection(b).intersection(c) == a.intersection(b.intersection(c))
    assert a.union(a) == a and a.intersection(a) == a
    assert a.union(a.intersection(b)) == a and a.intersection(a.union(b)) == a
    assert a.union(b).measure() == pytest.approx(a.measure() + b.measure() - a.intersection(b).measure())
    assert a.intersection(b).within(a) and a.within(a.union(b))
    u = Interval(-1, 5)
    assert a.intersection(b).complement(u) == a.complement(u).union(b.complement(u))
    lhs, rhs = a.union(b).complement(u), a.complement(u).intersection(b.complement(u))
    assert lhs.within(rhs) and lhs.symmetric_difference(rhs).measure() == 0.0
    twice = a.complement(u).complement(u)
    assert twice.within(a) and twice.symmetric_difference(a).measure() == 0.0


@PROPS
@given(interval_sets, st.floats(-3, 8, allow_nan=False))
def test_interval_set_nearest(a, x):
    if a.is_empty:
        with pytest.raises(ValueError):
            a.nearest(x)
        return
    n = a.nearest(x)
    assert a.contains(n)
    members = [t for t in np.linspace(-1, 5, 241) if a.contains(t)]
    assert all(abs(t - x) >= abs(n - x) - 1e-12 for t in members)


# --- Box ----------------------------------------------------------------------


def test_box_empty_is_canonical_and_zero_width_kept():
    assert Box((Interval(0, 1), Interval.EMPTY)) == Box.empty(2)
    flat = Box.from_bounds([0, 1], [2, 1])
    assert not flat.is_empty and flat.volume() == 0.0
    assert flat.contains([1.0, 1.0]) and not flat.contains([1.0, 1.1])


def test_box_operations():
    a = Box.from_bounds([0, 0], [2, 2])
    b = Box.from_bounds([2, 1], [3, 3])
    assert a.intersection(b) == Box.from_bounds([2, 1], [2, 2])
    assert a.hull(b) == Box.from_bounds([0, 0], [3, 3])
    assert a.expand([1, -0.5]) == Box.from_bounds([-1, 0.5], [3, 1.5])
    assert a.expand(-1) == Box.from_bounds([1, 1], [1, 1])
    assert a.expand(-1.5).is_empty
    assert np.allclose(a.nearest([5, -1]), [2, 0]) and a.distance([5, 2]) == pytest.approx(3.0)
    assert a.volume() == 4.0 and a.covers(Box.from_bounds([0, 0], [1, 2]))
    assert Box.around([1, 1], 1) == a
    with pytest.raises(ValueError):
        a.intersection(Box.from_bounds([0], [1]))


def test_box_in_three_and_more_dimensions():
    b = Box.from_bounds([0, 0, -np.pi], [1, 2, np.pi])  # x, y, theta
    assert b.dim == 3 and b.volume() == pytest.approx(4 * np.pi)
    four = Box.from_bounds([0, 0, 0, 0], [1, 1, 1, 2])
    s = BoxSet.of([four, four.expand([0, 0, 0, -0.5])])
    assert s.measure() == pytest.approx(2.0) and len(s) == 1


# --- BoxSet: unit cases -------------------------------------------------------

B = Box.from_bounds


def test_boxset_empty_is_a_value():
    e = BoxSet.empty(2)
    assert e.is_empty and e.measure() == 0.0 and not e.contains([0, 0])
    assert BoxSet.of([], dim=2) == e and BoxSet.of([Box.empty(2)]) == e
    assert e.complement(U2) == BoxSet.from_box(U2)
    assert BoxSet.from_box(U2).complement(U2) == e
    with pytest.raises(ValueError):
        e.nearest([0, 0])


def test_boxset_canonical_form_is_independent_of_input_order():
    bs = [B([0, 0], [2, 1]), B([1, 0], [3, 2]), B([0, 1], [1, 1]), B([5, 5], [5, 6])]
    ref = BoxSet.of(bs)
    for perm in itertools.permutations(bs):
        assert BoxSet.of(perm) == ref
    assert BoxSet.of(ref.boxes) == ref  # normalising twice changes nothing


def test_boxset_merges_touching_boxes_and_eps_gaps():
    s = BoxSet.of([B([0, 0], [1, 1]), B([1 + INTERVAL_EPS / 3, 0], [2, 1])])
    assert len(s) == 1 and s.measure() == pytest.approx(2.0)
    assert s.boxes[0] == B([0, 0], [2, 1])


def test_boxset_touching_intersection_is_a_face():
    a, b = BoxSet.from_box(B([0, 0], [1, 1])), BoxSet.from_box(B([1, 0], [2, 1]))
    f = a.intersection(b)
    assert f == BoxSet.from_box(B([1, 0], [1, 1])) and f.measure() == 0.0 and not f.is_empty


def test_boxset_difference_keeps_what_only_touches():
    a = BoxSet.from_box(B([0, 0], [2, 2]))
    d = a.difference(BoxSet.from_box(B([1, -1], [3, 3])))
    assert d == BoxSet.from_box(B([0, 0], [1, 2]))
    # the boundary of a is what remains of a minus itself
    rim = a.difference(a)
    assert rim.measure() == 0.0 and not rim.is_empty and rim.within(a)
    assert rim.contains([0, 1]) and rim.contains([2, 2]) and not rim.contains([1, 1])


def test_difference_all_keeps_the_face_two_subtrahends_share():
    inner = BoxSet.from_box(B([1, 1], [9, 9]))
    left, right = B([-1, -1], [5, 11]), B([5, -1], [11, 11])
    gap = BoxSet.from_box(B([5, 1], [5, 9]))
    assert difference_all(inner, [BoxSet.from_box(left), BoxSet.from_box(right)]) == gap
    assert difference_boxes(inner, [left, right]) == gap
    # subtracting their union removes the face too: it is interior to the union
    assert inner.difference(BoxSet.of([left, right])).is_empty


def test_complement_of_lower_dimensional_set_is_the_universe():
    seg = BoxSet.from_box(B([1, 1], [3, 1]))
    assert seg.complement(U2) == BoxSet.from_box(U2)


def test_boxset_is_immutable():
    s = BoxSet.from_box(B([0, 0], [1, 1]))
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.dim = 3  # type: ignore[misc]
    with pytest.raises(ValueError):
        s.lo[0, 0] = 5.0


def test_reductions_need_one_kind():
    with pytest.raises(ValueError):
        union_all([])
    with pytest.raises(TypeError):
        union_all([BoxSet.empty(1), IntervalSet()])
    with pytest.raises(ValueError):
        union_all([BoxSet.empty(1), BoxSet.empty(2)])


# --- BoxSet: properties in 2D -------------------------------------------------


def _bs(s: BoxSet):
    return list(s.boxes)


@PROPS
@given(sets2, sets2)
def test_membership_matches_brute_force(a, b):
    p = PTS2
    ia, ib = in_boxes(p, _bs(a)), in_boxes(p, _bs(b))
    assert np.array_equal(a.contains_points(p), ia)
    assert np.array_equal(a.union(b).contains_points(p), ia | ib)
    assert np.array_equal(a.intersection(b).contains_points(p), ia & ib)
    assert np.array_equal(a.difference(b).contains_points(p), ia & ~in_interior(p, _bs(b)))
    assert np.array_equal(a.complement(U2).contains_points(p), in_closed_complement(p, U2, _bs(a)))


@PROPS
@given(sets2, sets2)
def test_commutativity(a, b):
    assert a.union(b) == b.union(a)
    assert a.intersection(b) == b.intersection(a)


@PROPS
@given(sets2, sets2, sets2)
def test_associativity(a, b, c):
    assert a.union(b).union(c) == a.union(b.union(c))
    assert a.intersection(b).intersection(c) == a.intersection(b.intersection(c))
    assert union_all([a, b, c]) == a.union(b).union(c)
    assert intersection_all([a, b, c]) == a.intersection(b).intersection(c)


@PROPS
@given(sets2, sets2)
def test_idempotence_and_absorption(a, b):
    assert a.union(a) == a and a.intersection(a) == a
    assert a.union(a.intersection(b)) == a
    assert a.intersection(a.union(b)) == a


@PROPS
@given(sets2, sets2)
def test_de_morgan(a, b):
    ca, cb = a.complement(U2), b.complement(U2)
    # exact: the closure of a union is the union of the closures
    assert a.intersection(b).complement(U2) == ca.union(cb)
    # up to shared boundaries: measure and membership away from boundaries
    lhs, rhs = a.union(b).complement(U2), ca.intersection(cb)
    assert lhs.within(rhs)
    assert ae_equal(lhs, rhs)
    q = quarter(PTS2)
    assert np.array_equal(lhs.contains_points(q), rhs.contains_points(q))


@PROPS
@given(sets2, sets2)
def test_containment(a, b):
    assert a.intersection(b).within(a)
    assert a.within(a.union(b))
    assert a.difference(b).within(a)
    assert b.within(a) == (in_boxes(PTS2, _bs(b)) <= in_boxes(PTS2, _bs(a))).all()


@PROPS
@given(sets2)
def test_complement_involution(a):
    twice = a.complement(U2).complement(U2)
    assert twice.within(a)
    assert ae_equal(twice, a)
    q = quarter(PTS2)
    assert np.array_equal(twice.contains_points(q), a.contains_points(q))
    assert a.complement(U2).measure() == pytest.approx(U2.volume() - a.measure())


@PROPS
@given(sets2, sets2)
def test_measure_additivity_and_cell_count(a, b):
    u, i = a.union(b), a.intersection(b)
    assert u.measure() == pytest.approx(a.measure() + b.measure() - i.measure())
    for s in (a, u, i, a.difference(b), a.complement(U2)):
        assert s.measure() == pytest.approx(cell_measure(s))


@PROPS
@given(sets2, sets2)
def test_canonical_boxes_are_interior_disjoint(a, b):
    for s in (a.union(b), a.difference(b), a.complement(U2), a.intersection(b)):
        bs = s.boxes
        for x, y in itertools.combinations(bs, 2):
            assert x.intersection(y).volume() == 0.0
        assert BoxSet.of(bs, dim=2) == s


@PROPS
@given(sets2, sets2)
def test_difference_is_intersection_with_complement_inside_the_universe(a, b):
    assert a.difference(b).same_set_as(a.intersection(b.complement(Box.from_bounds([-3, -3], [7, 7]))))
    assert ae_equal(a.difference(b), a.intersection(b.complement(U2)))
    assert a.symmetric_difference(b).measure() == pytest.approx(
        a.union(b).measure() - a.intersection(b).measure()
    )


@PROPS
@given(sets2, st.lists(boxes(2), max_size=4))
def test_difference_boxes_equals_difference_all_and_the_fold(a, subs):
    singles = [BoxSet.from_box(s) for s in subs if not s.is_empty]
    by_boxes = difference_boxes(a, subs)
    assert by_boxes == difference_all(a, singles)
    fold = a
    for s in singles:
        fold = fold.difference(s)
    assert fold == by_boxes


@PROPS
@given(sets2, st.tuples(st.floats(-2, 6), st.floats(-2, 6)))
def test_nearest_point(a, xy):
    x = np.array(xy)
    if a.is_empty:
        with pytest.raises(ValueError):
            a.nearest(x)
        return
    n = a.nearest(x)
    assert a.contains(n)
    d = np.linalg.norm(n - x)
    members = PTS2[a.contains_points(PTS2)]
    assert np.all(np.linalg.norm(members - x, axis=1) >= d - 1e-12)
    assert d == pytest.approx(min(b.distance(x) for b in a.boxes))


# --- BoxSet: properties in 3D -------------------------------------------------


@FEW
@given(sets3, sets3)
def test_membership_matches_brute_force_3d(a, b):
    p = PTS3
    ia, ib = in_boxes(p, _bs(a)), in_boxes(p, _bs(b))
    assert np.array_equal(a.union(b).contains_points(p), ia | ib)
    assert np.array_equal(a.intersection(b).contains_points(p), ia & ib)
    assert np.array_equal(a.difference(b).contains_points(p), ia & ~in_interior(p, _bs(b)))
    assert np.array_equal(a.complement(U3).contains_points(p), in_closed_complement(p, U3, _bs(a)))


@FEW
@given(sets3, sets3)
def test_algebra_3d(a, b):
    assert a.union(b) == b.union(a) and a.intersection(b) == b.intersection(a)
    assert a.union(b).measure() == pytest.approx(a.measure() + b.measure() - a.intersection(b).measure())
    lhs, rhs = a.union(b).complement(U3), a.complement(U3).intersection(b.complement(U3))
    assert lhs.within(rhs) and ae_equal(lhs, rhs)
    twice = a.complement(U3).complement(U3)
    assert twice.within(a) and ae_equal(twice, a)
    for s in (a.union(b), a.difference(b)):
        assert s.measure() == pytest.approx(cell_measure(s))
