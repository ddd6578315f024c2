"""FINDSPACE with orientations (lama.spatial.findspace_rotated) against a brute force.

The reference here takes every candidate the module docstring names -- the
point, its projection on every edge, every vertex, every crossing of every two
edges -- with obstacles grown by the hull of every pairwise sum (scipy's hull,
not LAMA's), so the pruned search must find the same distance.
"""

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from lama.constraints.placement import SUPPORT_WITHIN, PlacementOptions, build_world
from lama.cli import example_path
from lama.errors import LamaUserError
from lama.read import load, loads
from lama.spatial.boxes import Box, Interval
from lama.spatial.findspace_rotated import convex_hull_2d, minkowski_sum, nearest_free_point
from lama.tolerances import CYLINDER_SAGITTA, OVERLAP_EPS, REGION_EDGE_EPS
from lama.units import INCH


def _hull(points):
    points = np.asarray(points, dtype=float)
    return points[ConvexHull(points).vertices]


def _polygon(rng, sides, radius, center):
    """A convex polygon: a regular one turned at random, or the hull of random points."""
    if sides is None:
        return _hull(center + rng.uniform(-radius, radius, size=(12, 2)))
    turn = rng.uniform(0, 2 * math.pi)
    a = turn + 2 * math.pi * np.arange(sides) / sides
    return center + radius * np.column_stack([np.cos(a), np.sin(a)])


def _depth(poly, pts):
    a, b = poly, np.roll(poly, -1, axis=0)
    e = b - a
    n = np.column_stack([e[:, 1], -e[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None]
    return -np.einsum("pkj,kj->pk", pts[:, None, :] - a[None], n).max(axis=1)


def _brute_force(region, obstacles, target, p):
    """The nearest legal reference point by every candidate, or None."""
    rlo = region.lo[:2] - target.min(axis=0)
    rhi = region.hi[:2] - target.max(axis=0)
    if np.any(rlo > rhi):
        return None
    grown = [_hull((o[:, None, :] - target[None, :, :]).reshape(-1, 2)) for o in obstacles]
    rect = np.array([[rlo[0], rlo[1]], [rhi[0], rlo[1]], [rhi[0], rhi[1]], [rlo[0], rhi[1]]])
    segs = [(s, e) for poly in [rect] + grown for s, e in zip(poly, np.roll(poly, -1, axis=0))]
    cands = [p] + [s for s, _ in segs]
    for s, e in segs:
        d = e - s
        t = np.clip(np.dot(p - s, d) / np.dot(d, d), 0, 1)
        cands.append(s + t * d)
    for k, (s0, e0) in enumerate(segs):
        for s1, e1 in segs[k + 1:]:
            d0, d1 = e0 - s0, e1 - s1
            den = d0[0] * d1[1] - d0[1] * d1[0]
            if abs(den) < 1e-30:
                continue
            diff = s1 - s0
            u = (diff[0] * d1[1] - diff[1] * d1[0]) / den
            v = (diff[0] * d0[1] - diff[1] * d0[0]) / den
            if 0 <= u <= 1 and 0 <= v <= 1:
                cands.append(s0 + u * d0)
    pts = np.array(cands)
    ok = np.all((pts >= rlo - REGION_EDGE_EPS) & (pts <= rhi + REGION_EDGE_EPS), axis=1)
    for g in grown:
        ok &= _depth(g, pts) <= OVERLAP_EPS
    if not ok.any():
        return None
    return float(np.linalg.norm(pts[ok] - p, axis=1).min())


@pytest.mark.parametrize("seed", range(12))
def test_minkowski_sum_is_the_hull_of_every_sum(seed):
    rng = np.random.default_rng(seed)
    for sides_a, sides_b in [(None, None), (4, 4), (64, 3), (200, 96), (None, 128), (6, 12)]:
        a = convex_hull_2d(_polygon(rng, sides_a, rng.uniform(0.01, 0.2), rng.uniform(-1, 1, 2)))
        b = convex_hull_2d(_polygon(rng, sides_b, rng.uniform(0.01, 0.2), rng.uniform(-1, 1, 2)))
        every = convex_hull_2d((a[:, None, :] + b[None, :, :]).reshape(-1, 2))
        assert np.array_equal(minkowski_sum(a, b), every)
        assert np.array_equal(minkowski_sum(a, -b), convex_hull_2d((a[:, None, :] - b[None, :, :]).reshape(-1, 2)))


@pytest.mark.parametrize("turn", [0.0, 1e-16, 1e-14, 1e-13, -1e-13, 1e-11, 1e-9])
def test_minkowski_sum_of_nearly_parallel_polygons_is_the_hull_of_every_sum(turn):
    """Edges parallel to within rounding: the merge may not trust their angles.
    Which of two sums a hair's breadth (1e-16 m) off a straight edge is a vertex
    is rounding's choice, so the two polygons are compared as shapes: each one's
    vertices lie on the other's boundary within 1e-14 m."""
    rng = np.random.default_rng(7)
    for sides in (4, 6, 64, 300):
        a = convex_hull_2d(_polygon(rng, sides, 0.05, np.zeros(2)))
        c, s = math.cos(turn), math.sin(turn)
        b = convex_hull_2d(0.7 * a @ np.array([[c, s], [-s, c]]) + rng.uniform(-1, 1, 2))
        for x, y in ((a, b), (a, -b), (b, a)):
            every = convex_hull_2d((x[:, None, :] + y[None, :, :]).reshape(-1, 2))
            got = minkowski_sum(x, y)
            assert np.all(np.abs(_depth(every, got)) <= 1e-14)
            assert np.all(np.abs(_depth(got, every)) <= 1e-14)
            assert abs(len(got) - len(every)) <= 2


def test_minkowski_sum_of_parallel_edged_polygons_keeps_only_corners():
    square = convex_hull_2d(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float))
    bar = convex_hull_2d(np.array([[0, 0], [3, 0], [3, 0.5], [0, 0.5]], dtype=float))
    assert sorted(map(tuple, minkowski_sum(square, bar))) == [(0, 0), (0, 1.5), (4, 0), (4, 1.5)]


@pytest.mark.parametrize("seed", range(40))
def test_nearest_free_point_is_the_brute_force_nearest(seed):
    """Crowded small regions, the wanted point inside or outside them."""
    rng = np.random.default_rng(1000 + seed)
    half = rng.uniform(0.05, 0.3, 2)
    region = Box((Interval(-half[0], half[0]), Interval(-half[1], half[1])))
    target = convex_hull_2d(_polygon(rng, rng.choice([None, 4, 24]), rng.uniform(0.01, 0.06), np.zeros(2)))
    obstacles = [convex_hull_2d(_polygon(rng, rng.choice([None, 4, 5, 16]), rng.uniform(0.01, 0.08),
                                         rng.uniform(-0.35, 0.35, 2)))
                 for _ in range(rng.integers(3, 12))]
    p = rng.uniform(-0.5, 0.5, 2)
    want = _brute_force(region, obstacles, target, p)
    fit = nearest_free_point(region, obstacles, target, p)
    if want is None:
        assert fit is None
        return
    assert fit is not None
    assert fit.distance == pytest.approx(want, abs=1e-12)
    assert np.linalg.norm(fit.point - p) == pytest.approx(fit.distance, abs=1e-12)
    # Whatever limit is passed, only an answer within it comes back.
    tight = nearest_free_point(region, obstacles, target, p, limit=want * 0.5)
    assert tight is None or tight.distance <= want * 0.5


#: The piston cell on a table 4.59 in wide (fuzz input 499 of seed 1): NEAR
#: (8, 4) in lies off the table and the grown obstacles have thousands of edges.
SMALL_TABLE = """(UNITS INCH)
(INCLUDE "{parts}")
(MANIPULATOR LITTLE-ROBOT (WRIST 1.0 1.0 0.8) (FINGER 0.25 0.1 0.75)
             (MAX-OPENING 1.5) (ACCURACY 0.005) (RESOLUTION 0.001)
             (REACH (-12 -12 0) (12 12 12)))
(TABLE (X 4.59) (Y 24))
(VISE (AT 0 0) (JAW-LENGTH 1.5) (MAX-OPENING 2.0))
(PLACE ROD (AT 6.0 4.0 0.1) (ANGLES 0 PI/2 0)
       (UNCERTAINTY (POSITION 0.02) (ANGLE (DEGREES 5))))
(PLACE PISTON-PIN SUCH-THAT (AGAINST [PISTON-PIN SIDE] [TABLE TOP]) (NEAR 8 4)
       (UNCERTAINTY (POSITION 0.02) (ANGLE (DEGREES 5))))
(PLACE PISTON SUCH-THAT (AGAINST [PISTON BOTTOM] [TABLE TOP]) (NEAR 8 7)
       (UNCERTAINTY (POSITION 0.02)))
"""


def test_a_crowded_small_table_placement_completes_on_the_table():
    model = loads(SMALL_TABLE.format(parts=example_path("piston", "parts.lama")), "small.lama")
    # The footprint within the table's top (the old rule, this test's subject), not
    # only the centre of mass over it (placement's default, docs/placement.md).
    world, reports = build_world(model.cell, dict(model.parts), PlacementOptions(support=SUPPORT_WITHIN))
    edge = 4.59 / 2 * INCH
    for name, near in (("PISTON-PIN", (8, 4)), ("PISTON", (8, 7))):
        placed = world.parts[name]
        lo, hi = placed.part.bounds(placed.pose)
        # On the table, against its edge nearest NEAR (x = +2.295 in), within
        # the sagitta of the cylinders' polygons.
        assert lo[0] >= -edge - CYLINDER_SAGITTA and hi[0] <= edge + CYLINDER_SAGITTA
        assert hi[0] == pytest.approx(edge, abs=CYLINDER_SAGITTA)
        # No nearer than the table's edge lets it be.
        off = np.linalg.norm(np.array(near) * INCH - placed.pose.translation[:2])
        assert reports[name]["distance_to_near_m"] == pytest.approx(off, abs=1e-12)
        assert off >= (8 - 4.59 / 2) * INCH


def test_a_rod_end_of_many_pieces_is_placed_around_or_refused_at_its_place(tmp_path):
    """Fuzz input 19897 of seed 2: the rod's pin end 3.5 in in radius cut by its
    hole into some ninety convex pieces, each an obstacle footprint for the pin
    and the piston; the search ends, at the pin's PLACE if it refuses."""
    parts = example_path("piston", "parts.lama").read_text()
    parts = parts.replace("(RADIUS 0.134) (LENGTH 0.16) (NAME PIN-END-CYL)", "(RADIUS 3.5) (LENGTH 0.16) (NAME PIN-END-CYL)")
    (tmp_path / "parts.lama").write_text(parts)
    cell = example_path("piston", "cell.lama").read_text()
    (tmp_path / "cell.lama").write_text(cell)
    model = load(tmp_path / "cell.lama")
    line = next(n for n, text in enumerate(cell.splitlines(), 1) if text.startswith("(PLACE PISTON-PIN"))
    try:
        world, _ = build_world(model.cell, dict(model.parts))
    except LamaUserError as e:
        assert (e.span.file, e.span.line, e.span.column) == (str(tmp_path / "cell.lama"), line, 1)
        assert "ROD" in e.message and "PISTON-PIN" in e.message
    else:
        lo, hi = world.parts["PISTON-PIN"].part.bounds(world.parts["PISTON-PIN"].pose)
        assert np.all(np.abs(lo[:2]) <= 12 * INCH) and np.all(np.abs(hi[:2]) <= 12 * INCH)


@pytest.mark.parametrize("seed", range(10))
def test_obstacles_inside_others_change_nothing(seed):
    """Footprints inside another (a convex part's pieces, stacked) are dropped:
    the same answer as the brute force over all of them, and as without them."""
    rng = np.random.default_rng(2000 + seed)
    region = Box((Interval(-0.2, 0.2), Interval(-0.15, 0.15)))
    target = convex_hull_2d(_polygon(rng, 4, 0.03, np.zeros(2)))
    outer = [convex_hull_2d(_polygon(rng, rng.choice([None, 6, 40]), rng.uniform(0.03, 0.08), rng.uniform(-0.2, 0.2, 2)))
             for _ in range(5)]
    nested = []
    for o in outer[:3]:
        c = o.mean(axis=0)
        nested += [convex_hull_2d(c + f * (o - c)) for f in (0.3, 0.7, 1.0)]  # 1.0: an equal copy
    p = rng.uniform(-0.2, 0.2, 2)
    mixed = [nested[0], outer[0], nested[1], outer[1], outer[2], nested[2]] + nested[3:] + outer[3:]
    fit = nearest_free_point(region, mixed, target, p)
    alone = nearest_free_point(region, outer, target, p)
    want = _brute_force(region, mixed, target, p)
    assert (fit is None) == (want is None) == (alone is None)
    if want is not None:
        assert fit.distance == pytest.approx(want, abs=1e-12)
        assert alone.distance == pytest.approx(want, abs=1e-12)


def test_a_wide_piston_is_placed_around_or_refused_at_its_place(tmp_path):
    """Fuzz input 3789 of seed 3: the piston's body 3.5 in in radius, a 670-gon
    grown by each obstacle at each of 72 orientations; the search ends, at the
    PLACE of a part it cannot put down if it refuses."""
    parts = example_path("piston", "parts.lama").read_text()
    parts = parts.replace("(RADIUS 0.295) (LENGTH 0.6) (NAME BODY)", "(RADIUS 3.5) (LENGTH 0.6) (NAME BODY)")
    (tmp_path / "parts.lama").write_text(parts)
    cell = example_path("piston", "cell.lama").read_text()
    (tmp_path / "cell.lama").write_text(cell)
    model = load(tmp_path / "cell.lama")
    places = {text.split()[1]: n for n, text in enumerate(cell.splitlines(), 1) if text.startswith("(PLACE ")}
    try:
        world, _ = build_world(model.cell, dict(model.parts))
    except LamaUserError as e:
        assert e.span.file == str(tmp_path / "cell.lama") and e.span.column == 1
        assert e.span.line in places.values()
        assert "PISTON" in e.message
    else:
        lo, hi = world.parts["PISTON"].part.bounds(world.parts["PISTON"].pose)
        assert np.all(np.abs(lo[:2]) <= 12 * INCH + CYLINDER_SAGITTA) and np.all(np.abs(hi[:2]) <= 12 * INCH + CYLINDER_SAGITTA)
