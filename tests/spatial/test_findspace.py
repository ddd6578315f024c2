"""FINDSPACE (thesis III.3.2): known answers, three algorithms that agree, and grid search.

The reference is a grid search written from the definition: a centre is free
when the target placed there stays in the region and overlaps no obstacle by
more than touching (``OVERLAP_EPS`` on every axis at once).  Random scenes on a
lattice of spacing 1/2 put grid points exactly on touching positions; random
float scenes are compared away from decision boundaries.
"""

from __future__ import annotations

import numpy as np
import pytest

from lama.errors import LamaPlanningError
from lama.spatial.boxes import Box, BoxSet
from lama.spatial.findspace import (
    NoSpace,
    findspace_3d,
    free_positions,
    nearest_free,
    strip_findspace_2d,
)
from lama.tolerances import OVERLAP_EPS

E = OVERLAP_EPS
B = Box.from_bounds

# --- the reference: grid search from the definition ---------------------------


def grid_free(points, region, obstacles, sizes, slack=0.0):
    """Whether the target centred at each point is legal.

    ``slack > 0`` asks "surely free" (inside by slack, every overlap at most
    OVERLAP_EPS - slack); ``slack < 0`` asks "not surely blocked".
    """
    p = np.asarray(points, dtype=float)
    half = np.asarray(sizes, dtype=float) / 2
    ok = np.all((p - half >= region.lo - 1e-12 + slack) & (p + half <= region.hi + 1e-12 - slack), axis=1)
    for o in obstacles:
        overlap = np.minimum(p + half, o.hi) - np.maximum(p - half, o.lo)
        ok &= ~np.all(overlap > E - slack, axis=1)
    return ok


def grid(region, step, pad=0.5):
    axes = [np.arange(a - pad, b + pad + 1e-9, step) for a, b in zip(region.lo, region.hi)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, region.dim)


def all_three_2d(region, obstacles, target):
    fp = free_positions(region, obstacles, np.asarray(target) / 2)
    st = strip_findspace_2d(region, obstacles, target)
    return fp, st


# --- scenes -------------------------------------------------------------------


def lattice_scene(seed, dim):
    """A region and obstacles on the half lattice, some outside, some flat."""
    rng = np.random.default_rng(seed)
    top = 8.0 if dim == 2 else 4.0
    lo = rng.integers(0, 3, dim) * 0.5
    hi = top - rng.integers(0, 3, dim) * 0.5
    region = B(lo, hi)
    obstacles = []
    for _ in range(rng.integers(0, 9 if dim == 2 else 6)):
        a = rng.integers(-2, int(2 * top) + 2, dim) * 0.5
        size = rng.integers(0, 7 if dim == 2 else 4, dim) * 0.5
        obstacles.append(B(a, a + size))
    target = rng.integers(1, 7 if dim == 2 else 4, dim) * 0.5
    return region, obstacles, target


def float_scene(seed, n=12):
    rng = np.random.default_rng(1000 + seed)
    region = B([0.0, 0.0], rng.uniform(0.6, 1.0, 2))
    c = rng.uniform(-0.05, 1.05, (n, 2))
    r = rng.uniform(0.01, 0.12, (n, 2))
    obstacles = [B(a - b, a + b) for a, b in zip(c, r)]
    target = rng.uniform(0.05, 0.3, 2)
    return region, obstacles, target


# --- known answers ------------------------------------------------------------

REGION = B([0, 0], [10, 10])


def test_one_obstacle_in_the_middle():
    obstacle = B([4, 4], [6, 6])
    expected = BoxSet.of(
        [B([1, 1], [3 + E, 9]), B([7 - E, 1], [9, 9]), B([3, 1], [7, 3 + E]), B([3, 7 - E], [7, 9])]
    )
    for got in all_three_2d(REGION, [obstacle], (2, 2)):
        assert got.same_set_as(expected)
        assert got.measure() == pytest.approx(64 - (4 - 2 * E) ** 2, rel=1e-12)
        assert got.contains([3, 5])  # touching the obstacle's face: legal
        assert got.contains([3 + 0.5 * E, 5])  # overlapping by half OVERLAP_EPS: touching
        assert not got.contains([3 + 2 * E, 5])  # overlapping by more: colliding
        assert not got.contains([5, 5])
        assert got.contains([1, 1]) and not got.contains([0.99, 1])  # stays in the region


def test_corridor_exactly_as_wide_as_the_target_between_walls():
    region = B([0, 0], [2, 10])
    expected = BoxSet.from_box(B([1, 1], [1, 9]))
    for got in all_three_2d(region, [], (2, 2)):
        assert got == expected
        assert got.measure() == 0.0 and not got.is_empty
    point = nearest_free(got, [0.3, 0.2], region=region, obstacles=[], target=(2, 2))
    assert np.allclose(point, [1, 1])


def test_corridor_exactly_as_wide_as_the_target_between_obstacles():
    walls = [B([0, 0], [4, 10]), B([6, 0], [10, 10])]
    expected = BoxSet.from_box(B([5 - E, 1], [5 + E, 9]))  # touching allowance on both sides
    for got in all_three_2d(REGION, walls, (2, 2)):
        assert got.same_set_as(expected)
        assert got.contains([5, 5]) and not got.contains([5 + 2 * E, 5])
    point = nearest_free(got, [3, 2], region=REGION, obstacles=walls, target=(2, 2))
    assert np.allclose(point, [5 - E, 2], atol=1e-12)


def test_corridor_whose_grown_walls_touch_leaves_a_zero_width_range():
    # Each wall reaches OVERLAP_EPS into the corridor: a target in the middle
    # overlaps both by exactly OVERLAP_EPS (touching), and nowhere else fits.
    # The grown walls touch at x = 5, so the answer needs each wall's interior
    # removed on its own, not the interior of their union.
    # (A knife edge: in floating point 4 + E - 4 is E within rounding, which
    # the coordinate snap of INTERVAL_EPS settles as touching.)
    walls = [B([0, 0], [4 + E, 10]), B([6 - E, 0], [10, 10])]
    assert (4 + E) - 4 == pytest.approx(E, rel=1e-6)
    assert not grid_free(np.array([[5.0 + 1e-6, 5.0]]), REGION, walls, (2, 2))[0]
    for got in all_three_2d(REGION, walls, (2, 2)):
        assert got.same_set_as(BoxSet.from_box(B([5, 1], [5, 9])))
        assert got.measure() == 0.0 and got.contains([5, 5])


def test_pocket_that_fits_the_target_exactly_between_touching_obstacles():
    # Three obstacles that touch one another leave a 2 x 2 pocket at the bottom.
    obstacles = [B([0, 0], [4, 10]), B([6, 0], [10, 10]), B([4, 2], [6, 10])]
    for got in all_three_2d(REGION, obstacles, (2, 2)):
        assert got.contains([5, 1])
        assert got.bounds().covers(B([5, 1], [5, 1]))
        assert np.all(got.bounds().widths <= 2 * E + 1e-12)


def test_target_exactly_the_size_of_the_region_has_one_position():
    region = B([0, 0], [2, 3])
    for got in all_three_2d(region, [], (2, 3)):
        assert got == BoxSet.from_box(B([1, 1.5], [1, 1.5]))
    assert findspace_3d(B([0, 0, 0], [1, 2, 3]), [], (1, 2, 3)) == BoxSet.from_box(B([0.5, 1, 1.5], [0.5, 1, 1.5]))


def test_target_bigger_than_the_region_has_no_space():
    region = B([0, 0], [3, 1.5])
    obstacle = B([0, 0], [1, 1])
    for got in all_three_2d(region, [obstacle], (2, 2)):
        assert got.is_empty
    with pytest.raises(NoSpace) as err:
        nearest_free(got, [1, 1], region=region, obstacles=[obstacle], target=(2, 2))
    assert isinstance(err.value, LamaPlanningError)
    assert err.value.region == region and err.value.target == (2.0, 2.0)
    assert "axis 1" in str(err.value) and "got 1.5" in str(err.value)
    assert findspace_3d(B([0, 0, 0], [5, 5, 1]), [], (1, 1, 2)).is_empty


def test_no_space_carries_the_obstacles_that_filled_the_region():
    filler = B([-1, -1], [11, 6])
    top = B([0, 5.5], [10, 10])
    elsewhere = B([20, 20], [21, 21])
    obstacles = [filler, top, elsewhere]
    for got in all_three_2d(REGION, obstacles, (1, 1)):
        assert got.is_empty
    with pytest.raises(NoSpace) as err:
        nearest_free(got, [5, 5], region=REGION, obstacles=obstacles, target=(1, 1))
    assert err.value.obstacles == (filler, top)
    assert "2 obstacle(s) fill it" in err.value.message


def test_free_space_under_an_overhang_is_found_in_3d():
    region = B([0, 0, 0], [10, 10, 10])
    roof = B([0, 0, 5], [10, 10, 10])
    got = findspace_3d(region, [roof], (2, 2, 2))
    assert got.same_set_as(BoxSet.from_box(B([1, 1, 1], [9, 9, 4 + E])))
    assert got.same_set_as(free_positions(region, [roof], (1, 1, 1)))
    # projecting the roof onto the floor (the naive 2D reduction) would leave nothing
    assert strip_findspace_2d(region.project((0, 1)), [roof.project((0, 1))], (2, 2)).is_empty


def test_one_obstacle_in_the_middle_3d():
    region = B([0, 0, 0], [10, 10, 10])
    got = findspace_3d(region, [B([4, 4, 4], [6, 6, 6])], (2, 2, 2))
    assert got.measure() == pytest.approx(8**3 - (4 - 2 * E) ** 3, rel=1e-12)
    assert got.contains([3, 5, 5]) and not got.contains([5, 5, 5])


def test_literal_reading_misses_targets_that_straddle_a_group():
    # Strips [0,1], [1,2], [2,3]; the narrowest groups for a 1.5-wide target
    # are [0,2] and [1,3], whose centre ranges leave out x in (1.25, 1.75).
    region = B([0, 0], [3, 1])
    obstacle = B([1, 0.9], [2, 1])
    target = (1.5, 0.5)
    complete = strip_findspace_2d(region, [obstacle], target)
    literal = strip_findspace_2d(region, [obstacle], target, literal=True)
    assert complete.same_set_as(free_positions(region, [obstacle], np.array(target) / 2))
    assert complete.contains([1.5, 0.4])
    assert not literal.contains([1.5, 0.4])
    assert literal.within(complete)


def test_large_strip_completes_the_pending_groups():
    # a strip wider than the target (x in [3, 7]) between narrow ones
    region = B([0, 0], [10, 4])
    obstacles = [B([1, 3], [2, 4]), B([2, 0], [3, 1]), B([7, 3], [8, 4]), B([8, 0], [9, 1])]
    target = (1.5, 1.0)
    ref = free_positions(region, obstacles, np.array(target) / 2)
    assert strip_findspace_2d(region, obstacles, target).same_set_as(ref)
    assert strip_findspace_2d(region, obstacles, target, literal=True).within(ref)


def test_obstacles_outside_the_region_and_thin_films_do_not_matter():
    outside = B([10, 0], [12, 10])  # touches the region's side from outside
    film = B([2, 0], [2 + E, 10])  # thinner than 2 * OVERLAP_EPS
    flat = B([5, 0], [5, 10])  # zero width
    for got in all_three_2d(REGION, [outside, film, flat], (2, 2)):
        assert got == BoxSet.from_box(B([1, 1], [9, 9]))


def test_bad_input_is_refused():
    with pytest.raises(ValueError):
        strip_findspace_2d(B([0, 0, 0], [1, 1, 1]), [], (1, 1))
    with pytest.raises(ValueError):
        free_positions(REGION, [], (0.0, 1.0))
    with pytest.raises(ValueError):
        findspace_3d(B([0, 0, 0], [1, 1, 1]), [B([0, 0], [1, 1])], (1, 1, 1))
    with pytest.raises(TypeError):
        strip_findspace_2d((0, 0, 1, 1), [], (1, 1))  # type: ignore[arg-type]


# --- agreement on random scenes -----------------------------------------------


@pytest.mark.parametrize("seed", range(40))
def test_three_ways_agree_with_grid_search_2d(seed):
    region, obstacles, target = lattice_scene(seed, 2)
    fp, st = all_three_2d(region, obstacles, target)
    assert fp.same_set_as(st)
    assert strip_findspace_2d(region, obstacles, target, literal=True).within(st)
    # the same scene as a 3D one of unit height: the answer is lifted to z = 1/2
    slab = B([0], [1])
    lifted = findspace_3d(region.product(slab), [o.product(slab) for o in obstacles], (*target, 1))
    assert lifted.same_set_as(BoxSet.of([b.product(B([0.5], [0.5])) for b in fp.boxes], dim=3))
    pts = grid(region, 0.125)
    expected = grid_free(pts, region, obstacles, target)
    assert np.array_equal(fp.contains_points(pts), expected)
    assert np.array_equal(st.contains_points(pts), expected)


@pytest.mark.parametrize("seed", range(15))
def test_three_ways_agree_with_grid_search_3d(seed):
    region, obstacles, target = lattice_scene(seed, 3)
    fp = free_positions(region, obstacles, target / 2)
    f3 = findspace_3d(region, obstacles, target)
    assert fp.same_set_as(f3)
    pts = grid(region, 0.25)
    expected = grid_free(pts, region, obstacles, target)
    assert np.array_equal(fp.contains_points(pts), expected)
    assert np.array_equal(f3.contains_points(pts), expected)


@pytest.mark.parametrize("seed", range(20))
def test_three_ways_agree_on_float_scenes(seed):
    region, obstacles, target = float_scene(seed)
    fp, st = all_three_2d(region, obstacles, target)
    assert fp.same_set_as(st)
    assert fp.symmetric_difference(st).measure() < 1e-12
    pts = grid(region, 0.01, pad=0.05)
    surely_free = grid_free(pts, region, obstacles, target, slack=1e-6)
    maybe_free = grid_free(pts, region, obstacles, target, slack=-1e-6)
    for got in (fp, st):
        inside = got.contains_points(pts)
        assert np.all(inside[surely_free]) and not np.any(inside[~maybe_free])
    assert surely_free.any()


@pytest.mark.parametrize("seed", range(12))
def test_nearest_free_is_free_and_nothing_on_the_grid_is_nearer(seed):
    region, obstacles, target = float_scene(seed, n=8)
    free = free_positions(region, obstacles, target / 2)
    pts = grid(region, 0.01, pad=0.0)
    ok = grid_free(pts, region, obstacles, target, slack=1e-9)
    rng = np.random.default_rng(seed)
    for q in rng.uniform(-0.2, 1.2, (5, 2)):
        if free.is_empty:
            with pytest.raises(NoSpace):
                nearest_free(free, q, region=region, obstacles=obstacles, target=target)
            continue
        p = nearest_free(free, q, region=region, obstacles=obstacles, target=target)
        assert free.contains(p)
        assert grid_free(p[None, :], region, obstacles, target, slack=-1e-9)[0]
        d = np.linalg.norm(p - q)
        assert np.all(np.linalg.norm(pts[ok] - q, axis=1) >= d - 1e-9)
