"""Convex polyhedra: clip, intersect, subtract, volumes, against independent
computations (point sampling, scipy's ConvexHull and HalfspaceIntersection)."""

import itertools
import math

import numpy as np
import pytest

from lama.geometry.convex import EMPTY, ConvexPolyhedron, csg_volume, intersection_all, prism, union_volume
from lama.geometry.frame import Frame
from lama.geometry.primitives import Cuboid, Cylinder

from ._helpers import (
    assert_valid_polyhedron,
    halfspace_volume,
    hull_volume,
    inside,
    near_any,
    plane_distances,
    sample_box,
)

MARGIN = 1e-7  # sampled points this close to a plane are not judged
N_SAMPLES = 4000


def random_frame(rng, spread=0.6):
    return Frame.from_offset_angles(rng.uniform(-spread, spread, 3), rng.uniform(-math.pi, math.pi, 3))


def random_solid(rng):
    """A box, an n-gon prism, or a box clipped by random planes, placed at random."""
    kind = rng.integers(3)
    if kind == 0:
        solid = Cuboid(*rng.uniform(0.3, 1.5, 3)).polyhedron
    elif kind == 1:
        solid = Cylinder(rng.uniform(0.3, 0.9), rng.uniform(0.3, 1.5), int(rng.integers(3, 13))).polyhedron
    else:
        solid = Cuboid(*rng.uniform(0.5, 1.5, 3)).polyhedron
        for _ in range(int(rng.integers(1, 6))):
            n = rng.normal(size=3)
            n /= np.linalg.norm(n)
            cut = solid.clip(n, rng.uniform(0.05, 0.4))
            if not cut.is_empty:
                solid = cut
    return solid.transformed(random_frame(rng))


def sample_around(rng, *solids, n=N_SAMPLES):
    b = np.vstack([s.bounds() for s in solids if not s.is_empty])
    lo, hi = b.min(axis=0) - 0.1, b.max(axis=0) + 0.1
    return sample_box(rng, lo, hi, n)


SEEDS = list(range(40))


# --- clip ------------------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
def test_clip_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    p = random_solid(rng)
    n = rng.normal(size=3)
    n /= np.linalg.norm(n)
    offset = float(n @ p.centroid() + rng.uniform(-0.4, 0.4))
    q = p.clip(n, offset)
    plane = np.append(n, offset)[None, :]
    all_planes = np.vstack([p.planes, plane])
    want_volume = halfspace_volume(all_planes)
    if q.is_empty:
        assert want_volume < 1e-12
        return
    assert_valid_polyhedron(q)
    assert q.volume() == pytest.approx(want_volume, rel=1e-9)
    assert np.all(plane_distances(all_planes, q.vertices) <= 1e-12)
    pts = sample_around(rng, p)
    judged = ~near_any([p.planes, plane], pts, MARGIN)
    want = inside(all_planes, pts)
    np.testing.assert_array_equal(q.contains(pts)[judged], want[judged])
    # What is clipped away is the other side of the plane.
    rest = p.clip(-n, -offset)
    if not rest.is_empty:
        assert q.volume() + rest.volume() == pytest.approx(p.volume(), rel=1e-9)


def test_clip_hand_example_corner_tetrahedron():
    cube = prism(np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float), 0.0, 1.0)
    n = np.ones(3) / math.sqrt(3)
    tet = cube.clip(n, 1 / math.sqrt(3))
    assert_valid_polyhedron(tet)
    assert len(tet.vertices) == 4 and len(tet.faces) == 4
    assert tet.volume() == pytest.approx(1 / 6, rel=1e-14)
    np.testing.assert_allclose(tet.centroid(), [0.25, 0.25, 0.25], atol=1e-14)
    np.testing.assert_allclose(
        sorted(map(tuple, tet.vertices)), [(0, 0, 0), (0, 0, 1), (0, 1, 0), (1, 0, 0)], atol=1e-15
    )
    rest = cube.clip(-n, -1 / math.sqrt(3))
    assert_valid_polyhedron(rest)
    assert rest.volume() == pytest.approx(5 / 6, rel=1e-14)


def test_clip_touching_plane_keeps_the_solid_and_beyond_is_empty():
    cube = Cuboid(1, 1, 1).polyhedron
    assert cube.clip([0, 0, 1], 0.5) is cube  # the plane holds the top face
    assert cube.clip([0, 0, 1], 0.5 + 1e-13) is cube  # within CLIP_EPS
    assert cube.clip([0, 0, -1], -0.5).is_empty  # keeps only the top face: no volume
    assert cube.clip([0, 0, 1], -0.5).is_empty
    n = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    assert cube.clip(-n, -math.sqrt(2) / 2).is_empty  # keeps only an edge
    assert cube.clip(n, math.sqrt(2) / 2 - 1e-15) is cube
    half = cube.clip([1, 0, 0], 0.0)
    assert half.volume() == pytest.approx(0.5, rel=1e-14)
    np.testing.assert_allclose(half.bounds(), [[-0.5, -0.5, -0.5], [0, 0.5, 0.5]], atol=1e-15)


def test_clip_through_vertices_and_edges():
    # A plane through two opposite edges of a cube cuts it in two prisms.
    cube = Cuboid(1, 1, 1).polyhedron
    n = np.array([1.0, -1.0, 0.0]) / math.sqrt(2)
    a, b = cube.clip(n, 0.0), cube.clip(-n, 0.0)
    for piece in (a, b):
        assert_valid_polyhedron(piece)
        assert piece.volume() == pytest.approx(0.5, rel=1e-14)
        assert len(piece.vertices) == 6
    # Through one vertex only, cutting the three edges at their far ends: a corner.
    n = np.ones(3) / math.sqrt(3)
    corner = cube.clip(-n, -(0.5 * math.sqrt(3)) + 1 / math.sqrt(3))
    assert_valid_polyhedron(corner)
    assert corner.volume() == pytest.approx(1 / 6, rel=1e-12)


# --- intersect --------------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
def test_intersect_matches_brute_force(seed):
    rng = np.random.default_rng(1000 + seed)
    a, b = random_solid(rng), random_solid(rng)
    c = a.intersect(b)
    all_planes = np.vstack([a.planes, b.planes])
    want_volume = halfspace_volume(all_planes)
    if c.is_empty:
        assert want_volume < 1e-12
    else:
        assert_valid_polyhedron(c)
        assert c.volume() == pytest.approx(want_volume, rel=1e-9)
        assert b.intersect(a).volume() == pytest.approx(c.volume(), rel=1e-9)
    pts = sample_around(rng, a, b)
    judged = ~near_any([a.planes, b.planes], pts, MARGIN)
    want = inside(a.planes, pts) & inside(b.planes, pts)
    np.testing.assert_array_equal(c.contains(pts)[judged], want[judged])


@pytest.mark.parametrize("seed", SEEDS[:20])
def test_intersect_of_overlapping_solids_is_never_empty(seed):
    rng = np.random.default_rng(2000 + seed)
    a = random_solid(rng)
    b = random_solid(rng).transformed(Frame.translation_only(a.centroid()))
    # b is moved to be centred around a's centroid: they surely overlap.
    b = b.transformed(Frame.translation_only(a.centroid() - b.centroid()))
    c = a.intersect(b)
    assert not c.is_empty
    assert c.contains(a.centroid()).all()
    assert c.volume() == pytest.approx(halfspace_volume(np.vstack([a.planes, b.planes])), rel=1e-9)


@pytest.mark.parametrize(
    "offset, what",
    [((1, 0, 0), "face"), ((1, 1, 0), "edge"), ((1, 1, 1), "point"), ((0.5, 1, 0), "part of a face"),
     ((1 + 1e-13, 0.3, 0.2), "face within CLIP_EPS"), ((3, 0, 0), "far apart")],
)
def test_touching_solids_intersect_to_empty(offset, what):
    a = Cuboid(1, 1, 1).polyhedron
    b = a.transformed(Frame.translation_only(offset))
    assert a.intersect(b).is_empty, what
    assert a.intersect(b) is EMPTY
    assert b.intersect(a).is_empty
    assert a.subtract(b) == [a]
    assert union_volume([a, b]) == pytest.approx(2.0, rel=1e-14)


def test_touching_rotated_solids_intersect_to_empty():
    # Two prisms sharing a slanted face: a cube cut along its diagonal plane.
    cube = Cuboid(1, 1, 1).polyhedron.transformed(random_frame(np.random.default_rng(7)))
    n = np.array([0.3, -0.5, 0.8])
    n /= np.linalg.norm(n)
    d = float(n @ cube.centroid())
    a, b = cube.clip(n, d), cube.clip(-n, -d)
    assert a.intersect(b).is_empty
    assert a.volume() + b.volume() == pytest.approx(1.0, rel=1e-12)


def test_intersection_all():
    a = Cuboid(2, 2, 2).polyhedron
    b = a.transformed(Frame.translation_only((1, 0, 0)))
    c = a.transformed(Frame.translation_only((0, 1, 0)))
    assert intersection_all([a, b, c]).volume() == pytest.approx(2.0, rel=1e-14)
    assert intersection_all([a]) is a
    d = a.transformed(Frame.translation_only((5, 0, 0)))
    assert intersection_all([a, b, d]).is_empty
    with pytest.raises(ValueError):
        intersection_all([])


# --- subtract ------------------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
def test_subtract_matches_brute_force(seed):
    rng = np.random.default_rng(3000 + seed)
    a = random_solid(rng)
    b = random_solid(rng)
    if seed % 2:  # make half of them overlap for sure
        b = b.transformed(Frame.translation_only(a.centroid() - b.centroid() + rng.uniform(-0.3, 0.3, 3)))
    pieces = a.subtract(b)
    common = a.intersect(b)
    total = sum(p.volume() for p in pieces)
    assert total == pytest.approx(a.volume() - common.volume(), rel=1e-9, abs=1e-12)
    for p in pieces:
        assert_valid_polyhedron(p)
        assert np.all(plane_distances(a.planes, p.vertices) <= 1e-12)
    for p, q in itertools.combinations(pieces, 2):
        assert p.intersect(q).is_empty
    pts = sample_around(rng, a, b)
    judged = ~near_any([a.planes, b.planes], pts, MARGIN)
    want = inside(a.planes, pts) & ~inside(b.planes, pts)
    counts = sum(p.contains(pts).astype(int) for p in pieces) if pieces else np.zeros(len(pts), int)
    np.testing.assert_array_equal(counts[judged], want[judged].astype(int))


def test_subtract_hand_example_box_minus_through_slot():
    a = Cuboid(2, 2, 2).polyhedron
    slot = Cuboid(1, 1, 4).polyhedron
    pieces = a.subtract(slot)
    assert sum(p.volume() for p in pieces) == pytest.approx(6.0, rel=1e-14)
    assert len(pieces) == 4
    assert a.subtract(a) == []
    assert Cuboid(1, 1, 1).polyhedron.subtract(Cuboid(3, 3, 3).polyhedron) == []


# --- volumes -----------------------------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS[:20])
def test_volume_and_transform_against_convex_hull(seed):
    rng = np.random.default_rng(4000 + seed)
    s = random_solid(rng)
    assert s.volume() == pytest.approx(hull_volume(s.vertices), rel=1e-10)
    f = random_frame(rng, spread=5.0)
    t = s.transformed(f)
    assert t.volume() == pytest.approx(s.volume(), rel=1e-12)
    assert_valid_polyhedron(t)
    pts = sample_around(rng, s, n=500)
    np.testing.assert_array_equal(t.contains(f.apply(pts)), s.contains(pts))
    np.testing.assert_allclose(t.centroid(), f.apply(s.centroid()), atol=1e-12)


def box(lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return Cuboid(*(hi - lo)).polyhedron.transformed(Frame.translation_only((lo + hi) / 2))


def grid_csg_volume(pos, neg):
    """Exact volume of union(pos) - union(neg) for axis-aligned boxes, by
    coordinate compression (independent of inclusion-exclusion)."""
    boxes = pos + neg
    axes = [np.unique(np.concatenate([[b[0][i], b[1][i]] for b in boxes])) for i in range(3)]
    mids = [0.5 * (a[1:] + a[:-1]) for a in axes]
    widths = [np.diff(a) for a in axes]
    X, Y, Z = np.meshgrid(*mids, indexing="ij")
    W = np.einsum("i,j,k->ijk", *widths)

    def covered(bs):
        m = np.zeros(X.shape, dtype=bool)
        for lo, hi in bs:
            m |= (X > lo[0]) & (X < hi[0]) & (Y > lo[1]) & (Y < hi[1]) & (Z > lo[2]) & (Z < hi[2])
        return m

    return float(W[covered(pos) & ~covered(neg)].sum())


def test_union_volume_hand_examples():
    a = box((0, 0, 0), (1, 1, 1))
    b = box((0.5, 0, 0), (1.5, 1, 1))
    assert union_volume([a, b]) == pytest.approx(1.5, rel=1e-14)
    c = box((0.25, 0.5, 0), (1.25, 1.5, 1))
    # |a|+|b|+|c| - |ab| - |ac| - |bc| + |abc| = 3 - 0.5 - 0.375 - 0.375 + 0.25
    assert union_volume([a, b, c]) == pytest.approx(2.0, rel=1e-14)
    assert union_volume([a, a, a]) == pytest.approx(1.0, rel=1e-14)
    assert union_volume([]) == 0.0
    assert union_volume([a, box((1, 0, 0), (2, 1, 1))]) == pytest.approx(2.0, rel=1e-14)


def test_csg_volume_hand_examples():
    block = box((0, 0, 0), (2, 2, 2))
    through = box((0.5, 0.5, -1), (1.5, 1.5, 3))
    assert csg_volume([block], [through]) == pytest.approx(6.0, rel=1e-14)
    blind = box((0.5, 0.5, 1), (1.5, 1.5, 3))
    assert csg_volume([block], [blind]) == pytest.approx(7.0, rel=1e-14)
    # Two crossing through holes: 8 - 2 - 2 + 1 (their common cube counted once).
    cross = box((-1, 0.5, 0.5), (3, 1.5, 1.5))
    assert csg_volume([block], [through, cross]) == pytest.approx(5.0, rel=1e-14)
    # Two overlapping positives with a hole through both.
    other = box((1, 0, 0), (3, 2, 2))
    hole = box((0.5, 0.5, -1), (2.5, 1.5, 3))
    assert csg_volume([block, other], [hole]) == pytest.approx(12.0 - 4.0, rel=1e-14)
    assert csg_volume([block], []) == pytest.approx(8.0, rel=1e-14)
    assert csg_volume([block], [box((5, 5, 5), (6, 6, 6))]) == pytest.approx(8.0, rel=1e-14)


@pytest.mark.parametrize("seed", range(15))
def test_union_and_csg_volume_random_boxes(seed):
    rng = np.random.default_rng(5000 + seed)

    def rand_box():
        lo = rng.uniform(0, 2, 3)
        return lo, lo + rng.uniform(0.2, 1.5, 3)

    pos = [rand_box() for _ in range(int(rng.integers(1, 5)))]
    neg = [rand_box() for _ in range(int(rng.integers(0, 4)))]
    P = [box(*b) for b in pos]
    N = [box(*b) for b in neg]
    assert union_volume(P) == pytest.approx(grid_csg_volume(pos, []), rel=1e-12)
    assert csg_volume(P, N) == pytest.approx(grid_csg_volume(pos, neg), rel=1e-12, abs=1e-12)


# --- the empty solid ---------------------------------------------------------------------


def test_empty_solid():
    assert EMPTY.is_empty and EMPTY.volume() == 0.0
    assert not EMPTY.contains([[0, 0, 0], [1, 1, 1]]).any()
    assert EMPTY.clip([0, 0, 1], 0.0) is EMPTY
    assert EMPTY.transformed(Frame.translation_only((1, 2, 3))) is EMPTY
    assert EMPTY.intersect(Cuboid(1, 1, 1).polyhedron).is_empty
    assert Cuboid(1, 1, 1).polyhedron.intersect(EMPTY).is_empty
    with pytest.raises(ValueError):
        EMPTY.bounds()
    with pytest.raises(ValueError):
        EMPTY.centroid()


def test_contains_with_tolerance():
    cube = Cuboid(1, 1, 1).polyhedron
    assert cube.contains([0.5, 0, 0]).all()  # on the boundary
    assert not cube.contains([0.5 + 1e-9, 0, 0]).any()
    assert cube.contains([0.5 + 1e-9, 0, 0], tol=1e-8).all()
    assert cube.contains(np.zeros((5, 3))).shape == (5,)


def test_prism_of_a_triangle():
    tri = np.array([[0, 0], [2, 0], [0, 1]], dtype=float)
    p = prism(tri, -1.0, 2.0)
    assert_valid_polyhedron(p)
    assert p.volume() == pytest.approx(3.0, rel=1e-14)
    assert len(p.faces) == 5
    np.testing.assert_allclose(p.centroid(), [2 / 3, 1 / 3, 0.5], atol=1e-14)
