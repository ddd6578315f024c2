"""Swept volumes (thesis IV.7.1): every cover holds the moving solid at every
sampled instant, the exact ones have their analytic volumes, and the
approximations are no looser than the thesis says."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st
from scipy.spatial import ConvexHull

from lama.geometry.convex import EMPTY, box_polyhedron, union_volume
from lama.geometry.frame import Frame, rot_axis
from lama.spatial.swept import (
    AnnularSection,
    Motion,
    hull_polyhedron,
    min_area_rectangle,
    object_sections,
    pose_at,
    rotation_cover,
    rotation_cover_all,
    rotation_sections,
    rotation_sections_all,
    sweep,
    sweep_all,
    translation_box,
    translation_box_all,
    translation_hull,
    translation_hull_all,
    translation_min_box,
    translation_min_box_all,
)
from lama.tolerances import SWEEP_ARC_MAX

REL = 1e-12
SETTINGS = settings(max_examples=50)


# --- helpers --------------------------------------------------------------------


box = box_polyhedron


def tol_for(*arrays) -> float:
    return REL * max(1.0, max(float(np.abs(a).max()) for a in arrays))


def in_one_piece(pieces, points) -> bool:
    """Whether some single piece holds every point (so the convex pose is inside
    it), within 1e-12 of the scene's size."""
    pieces = [p for p in pieces if not p.is_empty]
    if not pieces:
        return False
    points = np.atleast_2d(points)
    tol = REL * max(1.0, float(np.abs(points).max()), *[float(np.abs(p.vertices).max()) for p in pieces])
    planes = np.vstack([p.planes for p in pieces])
    starts = np.cumsum([0] + [len(p.planes) for p in pieces[:-1]])
    excess = (points @ planes[:, :3].T - planes[:, 3]).max(axis=0)
    return bool(np.any(np.maximum.reduceat(excess, starts) <= tol))


def rotate_about(points, c, k, phi):
    c = np.asarray(c, float)
    return (np.asarray(points, float) - c) @ rot_axis(k, phi).T + c


def samples(lo, hi, rng, n=40):
    """Fine grid (hits every arc's middle and ends) plus random angles."""
    grid = np.linspace(lo, hi, 8 * max(1, math.ceil(abs(hi - lo) / SWEEP_ARC_MAX)) + 1)
    return np.concatenate([grid, rng.uniform(min(lo, hi), max(lo, hi), n)])


def face_area_normal(poly, face):
    v = poly.vertices[list(face)]
    s = np.zeros(3)
    for i in range(len(v)):
        s += np.cross(v[i], v[(i + 1) % len(v)])
    return 0.5 * s  # Newell: area times unit normal, CCW seen from the normal


def interior_points(poly, rng, n=60):
    """Random points of the solid: convex combinations of its vertices."""
    w = rng.dirichlet(np.ones(len(poly.vertices)) * 0.3, size=n)
    return w @ poly.vertices


coords = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def convex_solids(draw):
    pts = np.array(draw(st.lists(st.tuples(coords, coords, coords), min_size=5, max_size=12)))
    scale = draw(st.floats(0.01, 3.0))
    shift = np.array(draw(st.tuples(coords, coords, coords))) * 2.0
    poly = hull_polyhedron(pts * scale + shift)
    assume(not poly.is_empty and poly.volume() > 1e-3 * scale**3)
    return poly


unit_vectors = st.tuples(coords, coords, coords).map(np.array).filter(lambda v: np.linalg.norm(v) > 0.1).map(
    lambda v: v / np.linalg.norm(v)
)


@st.composite
def frames(draw):
    axis = draw(unit_vectors)
    angle = draw(st.floats(-math.pi, math.pi))
    offset = np.array(draw(st.tuples(coords, coords, coords))) * 3.0
    return Frame(rot_axis(axis, angle), offset)


# --- hull_polyhedron ------------------------------------------------------------


def assert_valid_polyhedron(poly, points):
    v = poly.vertices
    edges = {}
    for f, plane in zip(poly.faces, poly.planes):
        assert len(f) >= 3
        an = face_area_normal(poly, f)
        assert np.linalg.norm(an) > 0
        # Counter-clockwise seen from outside (a sliver's Newell normal is only
        # good to rounding over its width, hence the loose bound).
        assert an @ plane[:3] / np.linalg.norm(an) > 0.999
        np.testing.assert_allclose(np.linalg.norm(plane[:3]), 1.0, atol=1e-12)
        np.testing.assert_allclose(v[list(f)] @ plane[:3], plane[3], atol=1e-9)
        for i in range(len(f)):
            e = (f[i], f[(i + 1) % len(f)])
            assert e not in edges, "a directed edge used twice: faces not consistently oriented"
            edges[e] = True
    for a, b in edges:
        assert (b, a) in edges, "an edge without its twin: the surface is not closed"
    n_edges = len(edges) // 2
    assert len(v) - n_edges + len(poly.faces) == 2
    assert np.all(poly.contains(points, tol_for(points))), "an input point outside its own hull"
    np.testing.assert_allclose(poly.volume(), ConvexHull(points).volume, rtol=1e-10)


@SETTINGS
@given(st.lists(st.tuples(coords, coords, coords), min_size=4, max_size=30))
def test_hull_polyhedron_is_a_closed_oriented_solid_holding_its_points(pts):
    pts = np.array(pts)
    poly = hull_polyhedron(pts)
    try:
        vol = ConvexHull(pts).volume
    except Exception:
        vol = 0.0
    assume(vol > 1e-6)
    assert_valid_polyhedron(poly, pts)


@SETTINGS
@given(
    st.lists(st.tuples(st.integers(0, 7), st.integers(0, 2), st.integers(7, 12), st.booleans()), max_size=6),
    st.tuples(coords, coords, coords),
)
def test_hull_polyhedron_of_nearly_coplanar_points_is_still_exact(bumps, d):
    # Cube corners nudged off their faces by 1e-7 .. 1e-12, then swept: Qhull
    # keeps some nearly coplanar facets apart; the faces must stay convex.
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    for i, axis, e, outward in bumps:
        corners[i, axis] += (1 if outward else -1) * 10.0**-e * (1 if corners[i, axis] else -1)
    cloud = np.vstack([corners, corners + np.array(d)])
    assert_valid_polyhedron(hull_polyhedron(cloud), cloud)


def test_hull_polyhedron_merges_coplanar_triangles_into_faces():
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 2) for z in (0, 3)], float)
    extra = np.array([[0.5, 0.0, 1.0], [0.5, 1.0, 0.0], [1.0, 1.0, 1.0], [0.5, 1, 1.5], [0.5, 0, 0]])
    poly = hull_polyhedron(np.vstack([corners, extra]))
    assert len(poly.faces) == 6 and len(poly.vertices) == 8
    assert all(len(f) == 4 for f in poly.faces)
    assert poly.volume() == pytest.approx(6.0, rel=1e-14)
    assert_valid_polyhedron(poly, np.vstack([corners, extra]))


def test_hull_polyhedron_of_flat_or_too_few_points_is_empty():
    assert hull_polyhedron(np.zeros((3, 3))) is EMPTY
    flat = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.3, 0.2, 0]], float)
    assert hull_polyhedron(flat) is EMPTY
    with pytest.raises(ValueError, match="finite"):
        hull_polyhedron([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, np.nan]])


# --- translations ---------------------------------------------------------------


@pytest.mark.parametrize("a,b,c,length", [(1.0, 2.0, 3.0, 5.0), (0.01, 0.02, 0.005, 0.3), (2.0, 1.0, 1.0, 0.0)])
def test_box_swept_along_x_has_volume_a_plus_l_times_bc(a, b, c, length):
    solid = box([0, 0, 0], [a, b, c])
    hull = translation_hull(solid, [length, 0, 0])
    assert hull.volume() == pytest.approx((a + length) * b * c, rel=1e-12)
    assert len(hull.faces) == 6


@SETTINGS
@given(convex_solids(), st.tuples(coords, coords, coords).map(lambda d: np.array(d) * 4.0))
def test_translation_hull_is_exact_and_holds_every_pose(solid, d):
    hull = translation_hull(solid, d)
    # Cauchy: vol(P + [0, d]) = vol(P) + |d| * area of P's shadow perpendicular to d.
    length = float(np.linalg.norm(d))
    shadow = 0.0
    if length > 0:
        u = d / length
        shadow = 0.5 * sum(abs(face_area_normal(solid, f) @ u) for f in solid.faces)
    assert hull.volume() == pytest.approx(solid.volume() + length * shadow, rel=1e-9)
    for t in np.linspace(0.0, 1.0, 17):
        assert in_one_piece((hull,), solid.vertices + t * d)


@SETTINGS
@given(convex_solids(), st.tuples(coords, coords, coords).map(lambda d: np.array(d) * 4.0))
def test_translation_boxes_hold_every_pose_and_the_min_box_is_no_larger(solid, d):
    assume(np.linalg.norm(d) > 1e-3)
    aligned = translation_box(solid, d)
    tight = translation_min_box(solid, d)
    for fb in (aligned, tight):
        np.testing.assert_allclose(fb.frame.axis(0), d / np.linalg.norm(d), atol=1e-12)
        assert fb.volume() >= translation_hull(solid, d).volume() * (1 - 1e-9)
        for t in np.linspace(0.0, 1.0, 9):
            pose = solid.vertices + t * d
            assert np.all(fb.contains(pose, tol_for(pose)))
            assert in_one_piece((fb.solid,), pose)
    # Same length along the path, a cross-section no larger.
    assert tight.size()[0] == pytest.approx(aligned.size()[0], rel=1e-12)
    assert tight.size()[1] * tight.size()[2] <= aligned.size()[1] * aligned.size()[2] * (1 + 1e-12)


def test_min_box_of_a_tilted_square_prism_is_the_prism():
    # A 1 x 2 cross-section turned 30 degrees about the path: the aligned box is larger.
    r = rot_axis([1, 0, 0], math.radians(30))
    solid = box([0, -0.5, -1.0], [0.5, 0.5, 1.0]).transformed(Frame(r, [0, 0, 0]))
    aligned = translation_box(solid, [2, 0, 0])
    tight = translation_min_box(solid, [2, 0, 0])
    assert tight.size()[1] * tight.size()[2] == pytest.approx(2.0, rel=1e-12)
    assert aligned.size()[1] * aligned.size()[2] > 2.0 * 1.2
    assert tight.volume() == pytest.approx(2.5 * 2.0, rel=1e-12)


@SETTINGS
@given(st.lists(st.tuples(coords, coords), min_size=3, max_size=20))
def test_min_area_rectangle_beats_every_direction_and_holds_the_points(pts):
    q = np.array(pts)
    try:
        area2d = ConvexHull(q).volume
    except Exception:
        area2d = 0.0
    assume(area2d > 1e-4)
    e, lo, hi = min_area_rectangle(q)
    n = np.array([-e[1], e[0]])
    local = np.column_stack([q @ e, q @ n])
    assert np.all(local >= lo - 1e-12) and np.all(local <= hi + 1e-12)
    area = float(np.prod(hi - lo))
    angles = np.linspace(0.0, math.pi / 2, 2001)
    u = np.column_stack([np.cos(angles), np.sin(angles)])
    w = np.column_stack([-u[:, 1], u[:, 0]])
    brute = np.ptp(q @ u.T, axis=0) * np.ptp(q @ w.T, axis=0)
    assert area <= brute.min() * (1 + 1e-12)
    assert area >= area2d * (1 - 1e-12)


def test_translation_all_covers_each_piece():
    pieces = (box([0, 0, 0], [1, 1, 1]), box([1, 0, 0], [3, 0.5, 0.5]))
    d = np.array([0.5, -2.0, 1.0])
    hulls = translation_hull_all(pieces, d)
    assert len(hulls) == 2
    for t in np.linspace(0, 1, 11):
        for p in pieces:
            assert in_one_piece(hulls, p.vertices + t * d)
            assert np.all(translation_box_all(pieces, d).contains(p.vertices + t * d, 1e-12))
            assert np.all(translation_min_box_all(pieces, d).contains(p.vertices + t * d, 1e-12))


# --- rotations: convex covers ---------------------------------------------------


def assert_rotation_covered(solid, c, k, a0, a1, rng, pieces=None):
    pieces = rotation_cover(solid, c, k, a0, a1) if pieces is None else pieces
    arcs = min(abs(a1 - a0), 2 * math.pi) / SWEEP_ARC_MAX  # pieces: arcs no longer than the maximum
    assert len(pieces) in {max(1, math.ceil(arcs - 1e-9)), max(1, math.ceil(arcs + 1e-9))}
    for phi in samples(a0, a1, rng):
        pose = rotate_about(solid.vertices, c, k, phi)
        assert in_one_piece(pieces, pose), f"the pose at angle {phi} escapes the cover"


CUBE = box([0, 0, 0], [1, 1, 1])


@pytest.mark.parametrize(
    "c,k,a0,a1",
    [
        ([3.0, 0.5, 0.0], [0, 0, 1], 0.0, math.pi / 2),  # axis beside the object
        ([0.5, 0.5, 0.5], [0, 0, 1], -0.3, 1.0),  # through its centre
        ([0.5, 0.2, 0.5], [1, 1, 0], 0.0, 2 * math.pi),  # through it, a full turn
        ([0.0, 0.0, 0.0], [0, 0, 1], 0.0, 1.3),  # along an edge, on a vertex
        ([1.0, 1.0, 1.0], [1, -2, 0.5], -2.0, 0.5),  # through a vertex, skew
        ([-40.0, 0.5, 0.5], [0, 0, 1], 0.0, 0.1),  # far away: the object moves far
        ([0.3, 0.4, 0.5], [0, 1, 0], 0.7, 0.2),  # reversed range
    ],
)
def test_rotation_cover_holds_every_pose(c, k, a0, a1):
    assert_rotation_covered(CUBE, c, np.asarray(k, float) / np.linalg.norm(k), a0, a1, np.random.default_rng(1))


@SETTINGS
@given(
    convex_solids(),
    st.tuples(coords, coords, coords).map(lambda v: np.array(v) * 3.0),
    unit_vectors,
    st.floats(-4.0, 4.0),
    st.floats(0.0, 7.0),
)
def test_rotation_cover_holds_every_pose_of_any_solid(solid, c, k, a0, span):
    assert_rotation_covered(solid, c, k, a0, a0 + span, np.random.default_rng(2))


def test_chord_hull_alone_would_miss_the_middle_of_the_arc():
    # The tests are sharp enough to see the bulge of the arc past its chord.
    small = box([-0.01, -0.01, 0], [0.01, 0.01, 0.02]).transformed(Frame(None, [10.0, 0, 0]))
    alpha = SWEEP_ARC_MAX
    ends = np.vstack([rotate_about(small.vertices, [0, 0, 0], [0, 0, 1], a) for a in (0.0, alpha)])
    chord_only = hull_polyhedron(ends)
    mid = rotate_about(small.vertices, [0, 0, 0], [0, 0, 1], alpha / 2)
    assert not in_one_piece((chord_only,), mid)
    scaled_only = hull_polyhedron(ends * np.array([1 / math.cos(alpha / 2)] * 2 + [1.0]))
    assert not in_one_piece((scaled_only,), small.vertices)
    assert in_one_piece(rotation_cover(small, [0, 0, 0], [0, 0, 1], 0.0, alpha), mid)


def test_rotation_cover_is_tight_for_a_radial_plate():
    plate = box([1.0, -0.005, 0.0], [2.0, 0.005, 1.0])
    pieces = rotation_cover(plate, [0, 0, 0], [0, 0, 1], 0.0, math.pi / 2)
    sector = 0.5 * (math.pi / 2) * (4.0 - 1.0)
    vol = union_volume(list(pieces))
    assert sector <= vol <= sector * 1.04


def test_rotation_cover_of_zero_angle_is_the_solid():
    (piece,) = rotation_cover(CUBE, [5, 0, 0], [0, 0, 1], 0.4, 0.4)
    assert piece.volume() == pytest.approx(1.0, rel=1e-12)


def test_rotation_cover_all_covers_a_hand_with_its_load():
    hand = box([-0.5, -0.5, 1.0], [0.5, 0.5, 1.5])
    fingers = (box([-0.5, -0.1, 0.0], [-0.4, 0.1, 1.0]), box([0.4, -0.1, 0.0], [0.5, 0.1, 1.0]))
    load = box([-0.4, -0.05, 0.2], [0.4, 0.05, 0.4])
    pieces = (hand, *fingers, load)
    cover = rotation_cover_all(pieces, [0.1, 0.0, 0.0], [0, 0, 1], 0.0, 1.0)
    rng = np.random.default_rng(3)
    for phi in samples(0.0, 1.0, rng):
        for p in pieces:
            assert in_one_piece(cover, rotate_about(p.vertices, [0.1, 0, 0], [0, 0, 1], phi))


# --- rotations: the thesis's annular sections -----------------------------------


def assert_sections_hold(solid, c, k, a0, a1, rng):
    sections = rotation_sections(solid, c, k, a0, a1)
    pts = np.vstack([solid.vertices, interior_points(solid, rng)])
    tol = tol_for(pts, c)
    for phi in samples(a0, a1, rng, n=20):
        pose = rotate_about(pts, c, k, phi)
        inside = np.zeros(len(pose), bool)
        for s in sections:
            inside |= s.contains(pose, tol)
        assert np.all(inside), f"points escape the sections at angle {phi}"
    return sections


def test_section_beside_the_axis_uses_the_true_least_radius():
    solid = box([2.0, -1.0, 0.0], [3.0, 1.0, 1.0])  # nearest point (2, 0, z) is inside a face
    (s,) = assert_sections_hold(solid, [0, 0, 0], [0, 0, 1], 0.0, 0.5, np.random.default_rng(4))
    assert s.radii[0] == pytest.approx(2.0, rel=1e-12)
    assert s.radii[1] == pytest.approx(math.hypot(3, 1), rel=1e-12)
    assert s.heights == (0.0, 1.0)
    assert s.theta[1] - s.theta[0] == pytest.approx(2 * math.atan(0.5) + 0.5, rel=1e-12)
    assert not s.contains([[1.9, 0.0, 0.5]])[0]  # inside rmin
    assert not s.contains([[0.0, -2.5, 0.5]])[0]  # outside the angles
    assert not s.contains([[2.5, 0.0, 1.1]])[0]  # above
    assert s.contains([[2.0, 0.0, 0.5]])[0]


def test_axis_through_the_object_splits_it_in_two_sections():
    bar = box([-2.0, -0.5, 0.0], [2.0, 0.5, 1.0])
    sections = object_sections(bar, [0, 0, 0], [0, 0, 1])
    assert len(sections) == 2
    assert all(s.radii[0] == 0.0 for s in sections)
    # Material next to the axis, across the bar, stays inside (the thesis's
    # vertex-only split would lose it).
    swept = assert_sections_hold(bar, [0, 0, 0], [0, 0, 1], 0.0, 0.1, np.random.default_rng(5))
    near_axis = np.array([[0.0, 0.45, 0.5], [0.0, -0.45, 0.5]])
    assert np.all(np.any([s.contains(near_axis) for s in swept], axis=0))


def test_axis_on_a_vertex_needs_no_split():
    (s,) = object_sections(CUBE, [0, 0, 0], [0, 0, 1])
    assert s.radii[0] == 0.0
    assert s.theta[1] - s.theta[0] == pytest.approx(math.pi / 2, rel=1e-12)
    (swept,) = assert_sections_hold(CUBE, [0, 0, 0], [0, 0, 1], -0.2, 0.3, np.random.default_rng(6))
    assert swept.theta[1] - swept.theta[0] == pytest.approx(math.pi / 2 + 0.5, rel=1e-12)
    assert swept.volume() == pytest.approx(0.5 * (math.pi / 2 + 0.5) * 2.0, rel=1e-12)


def test_a_long_rotation_gives_the_whole_annulus():
    (s,) = rotation_sections(CUBE, [3, 0, 0], [0, 0, 1], 0.0, 7.0)
    assert s.full and s.theta[1] - s.theta[0] == pytest.approx(2 * math.pi)
    assert s.contains([[3.0 - 2.5, 0.0, 0.5], [3 + 2.5, 0.0, 0.5]]).all()


@SETTINGS
@given(
    convex_solids(),
    st.tuples(coords, coords, coords).map(lambda v: np.array(v) * 3.0),
    unit_vectors,
    st.floats(-4.0, 4.0),
    st.floats(0.0, 4.0),
)
def test_sections_hold_every_point_of_every_pose(solid, c, k, a0, span):
    sections = assert_sections_hold(solid, c, k, a0, a0 + span, np.random.default_rng(7))
    assert 1 <= len(sections) <= 2
    assert all(isinstance(s, AnnularSection) for s in sections)


def test_sections_all_concatenates_the_pieces():
    pieces = (CUBE, box([3, 0, 0], [4, 1, 1]))
    assert len(rotation_sections_all(pieces, [10, 0, 0], [0, 0, 1], 0, 1)) == 2


# --- motions that rotate and translate ------------------------------------------


def relative_angle(r0, r1) -> float:
    return math.acos(np.clip((np.trace(r1 @ r0.T) - 1.0) / 2.0, -1.0, 1.0))


@SETTINGS
@given(frames(), frames(), st.sampled_from(list(Motion)))
def test_pose_at_starts_and_ends_at_the_given_frames(start, end, motion):
    assert pose_at(start, end, 0.0, motion).is_close(start, 1e-12)
    assert pose_at(start, end, 1.0, motion).is_close(end, 1e-9)


@SETTINGS
@given(frames(), frames())
def test_linear_motion_moves_the_origin_straight_and_turns_uniformly(start, end):
    phi = relative_angle(start.rotation, end.rotation)
    for s in (0.25, 0.5, 0.8):
        f = pose_at(start, end, s, Motion.LINEAR)
        np.testing.assert_allclose(f.translation, (1 - s) * start.translation + s * end.translation, atol=1e-12)
        assert relative_angle(start.rotation, f.rotation) == pytest.approx(s * phi, abs=1e-6)


@SETTINGS
@given(frames(), frames())
def test_screw_motion_is_a_one_parameter_group(start, end):
    # A screw is uniform: the motion over [0, a] followed by the one over [0, b]
    # is the motion over [0, a + b].
    def step(s):
        return pose_at(start, end, s, Motion.SCREW) @ start.inverse()

    assume(relative_angle(start.rotation, end.rotation) < math.pi - 1e-3)
    assert (step(0.3) @ step(0.2)).is_close(step(0.5), 1e-9)
    assert (step(0.5) @ step(0.5)).is_close(step(1.0), 1e-9)


def test_rotate_then_translate_turns_in_place_first():
    start = Frame(None, [0, 0, 0])
    end = Frame(rot_axis([0, 0, 1], 1.0), [2, 0, 0])
    half = pose_at(start, end, 0.5, Motion.ROTATE_THEN_TRANSLATE)
    np.testing.assert_allclose(half.translation, 0.0)
    np.testing.assert_allclose(half.rotation, end.rotation, atol=1e-12)


def assert_sweep_covers(solid, start, end, motion, n=41):
    pieces = sweep(solid, start, end, motion)
    for s in np.concatenate([np.linspace(0, 1, n), np.random.default_rng(8).uniform(0, 1, 20)]):
        pose = pose_at(start, end, s, motion).apply(solid.vertices)
        assert in_one_piece(pieces, pose), f"{motion} at s={s} escapes the sweep"
    return pieces


@pytest.mark.parametrize("motion", list(Motion))
def test_sweep_of_a_turn_with_a_move_holds_every_pose(motion):
    start = Frame.from_offset_angles((0, 0, 0), (0, 0, 0))
    end = Frame.from_offset_angles((3, 1, 0.5), (0.2, -0.4, 2.5))
    assert_sweep_covers(box([-0.5, -0.2, -0.1], [0.5, 0.2, 0.1]), start, end, motion)


def test_screw_about_a_fixed_axis_matches_the_rotation_cover_poses():
    # A pure rotation about an axis away from the frame's origin, as a screw.
    c, k, phi = np.array([2.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0]), 2.0
    start = Frame.identity()
    end = Frame(rot_axis(k, phi), c - rot_axis(k, phi) @ c)
    for s in np.linspace(0, 1, 9):
        np.testing.assert_allclose(
            pose_at(start, end, s, Motion.SCREW).apply(CUBE.vertices),
            rotate_about(CUBE.vertices, c, k, s * phi),
            atol=1e-12,
        )
    assert_sweep_covers(CUBE, start, end, Motion.SCREW)


def test_pure_translation_sweep_is_the_exact_hull():
    (piece,) = sweep(CUBE, Frame.identity(), Frame(None, [2.0, 0, 0]), Motion.LINEAR)
    assert piece.volume() == pytest.approx(3.0, rel=1e-12)


@SETTINGS
@given(convex_solids(), frames(), frames(), st.sampled_from(list(Motion)))
def test_sweep_holds_every_pose_of_any_motion(solid, start, end, motion):
    assert_sweep_covers(solid, start, end, motion, n=25)


def test_sweep_all_covers_a_decomposed_part():
    pieces = (box([-1, -1, 0], [1, 1, 0.2]), box([-0.2, -0.2, 0.2], [0.2, 0.2, 2.0]))
    start = Frame.from_offset_angles((0, 0, 0), (0, 0, 0))
    end = Frame.from_offset_angles((0.5, 0, 1.0), (0, math.pi / 2, 0))
    for motion in Motion:
        cover = sweep_all(pieces, start, end, motion)
        for s in np.linspace(0, 1, 33):
            f = pose_at(start, end, s, motion)
            for p in pieces:
                assert in_one_piece(cover, f.apply(p.vertices))


def test_bad_arguments_say_what_was_expected():
    with pytest.raises(ValueError, match="non-zero axis"):
        rotation_cover(CUBE, [0, 0, 0], [0, 0, 0], 0, 1)
    with pytest.raises(ValueError, match="3-vector"):
        translation_hull(CUBE, [1, 2])
    with pytest.raises(ValueError, match="finite angles"):
        rotation_cover(CUBE, [0, 0, 0], [0, 0, 1], 0, math.inf)
    assert rotation_cover(EMPTY, [0, 0, 0], [0, 0, 1], 0, 1) == ()
    assert sweep(EMPTY, Frame.identity(), Frame.identity()) == ()
