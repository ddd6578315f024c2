"""Interaction volumes (thesis III.3.1, V.2.1): the solid at every sampled pose
of its ranges lies inside, cascaded ranges included, and no ranges give back the
solid itself."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st

from lama.geometry.convex import box_polyhedron
from lama.geometry.frame import Frame, rot_axis
from lama.spatial.interaction import (
    UncertainLink,
    Uncertainty,
    bounding_box,
    cascaded_interaction_box,
    cascaded_interaction_volume,
    interaction_box,
    interaction_volume,
    position_volume,
    rotation_volume,
)
from lama.spatial.swept import hull_polyhedron

REL = 1e-12
SETTINGS = settings(max_examples=50)


box = box_polyhedron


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


def displacements(u: Uncertainty, rng, n=30):
    """Every corner of the ranges, their centre, and seeded random samples."""
    pos, ang = np.asarray(u.position), np.asarray(u.angles)
    out = []
    for signs in itertools.product((-1.0, 1.0), repeat=6):
        s = np.asarray(signs)
        out.append(Frame.from_offset_angles(s[:3] * pos, s[3:] * ang))
    out.append(Frame.identity())
    for _ in range(n):
        out.append(Frame.from_offset_angles(rng.uniform(-1, 1, 3) * pos, rng.uniform(-1, 1, 3) * ang))
    return out


def actual(frame: Frame, d: Frame, points):
    """The nominal points (parent coordinates) moved by ``D`` about ``frame``."""
    return (frame @ d @ frame.inverse()).apply(points)


coords = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


@st.composite
def convex_solids(draw):
    pts = np.array(draw(st.lists(st.tuples(coords, coords, coords), min_size=5, max_size=10)))
    scale = draw(st.floats(0.05, 2.0))
    shift = np.array(draw(st.tuples(coords, coords, coords))) * 2.0
    poly = hull_polyhedron(pts * scale + shift)
    assume(not poly.is_empty and poly.volume() > 1e-3 * scale**3)
    return poly


@st.composite
def frames(draw):
    axis = np.array(draw(st.tuples(coords, coords, coords)))
    assume(np.linalg.norm(axis) > 0.1)
    return Frame(rot_axis(axis, draw(st.floats(-math.pi, math.pi))), np.array(draw(st.tuples(coords, coords, coords))))


@st.composite
def uncertainties(draw, max_angle=0.4):
    pos = draw(st.tuples(*[st.floats(0.0, 0.3)] * 3))
    ang = draw(st.tuples(*[st.one_of(st.just(0.0), st.floats(0.0, max_angle))] * 3))
    return Uncertainty(pos, ang)


# --- the value ------------------------------------------------------------------


def test_uncertainty_rejects_negative_or_non_finite_ranges():
    with pytest.raises(ValueError, match="non-negative position"):
        Uncertainty(position=(-0.1, 0, 0))
    with pytest.raises(ValueError, match="non-negative angles"):
        Uncertainty(angles=(0, math.nan, 0))
    with pytest.raises(ValueError, match="three"):
        Uncertainty(position=(0.1, 0.1))
    u = Uncertainty([1, 2, 3], [0, 0, 0.5])
    assert u.position == (1.0, 2.0, 3.0) and not u.is_zero
    assert Uncertainty.none().is_zero


# --- single solids --------------------------------------------------------------


def test_no_uncertainty_gives_the_solid_itself():
    solid = (box([0, 0, 0], [1, 2, 3]), box([1, 0, 0], [2, 1, 1]))
    frame = Frame.from_offset_angles((0.3, 0.1, 0), (0.2, 0.5, 1.0))
    out = interaction_volume(solid, Uncertainty.none(), frame)
    assert [p.volume() for p in out] == pytest.approx([p.volume() for p in solid], rel=1e-14)
    b = interaction_box(solid, Uncertainty.none(), frame)
    expected = bounding_box(solid, frame)
    assert b.low == pytest.approx(expected.low) and b.high == pytest.approx(expected.high)


def test_positions_alone_are_the_exact_minkowski_sum_with_the_box():
    frame = Frame.from_offset_angles((1.0, -2.0, 0.5), (0.3, -0.2, 0.9))
    solid = box([0, 0, 0], [1, 2, 3]).transformed(frame)  # aligned with the frame
    (out,) = interaction_volume((solid,), Uncertainty((0.1, 0.2, 0.05)), frame)
    assert out.volume() == pytest.approx(1.2 * 2.4 * 3.1, rel=1e-12)
    (flat,) = position_volume((solid,), (0.0, 0.5, 0.0), frame)
    assert flat.volume() == pytest.approx(1 * 3 * 3, rel=1e-12)


@SETTINGS
@given(convex_solids(), frames(), uncertainties())
def test_interaction_volume_holds_the_solid_at_every_sampled_pose(solid, frame, u):
    pieces = interaction_volume((solid,), u, frame)
    box_ = interaction_box((solid,), u, frame)
    for d in displacements(u, np.random.default_rng(11)):
        pose = actual(frame, d, solid.vertices)
        assert in_one_piece(pieces, pose)
        assert np.all(box_.contains(pose, 1e-12 * max(1.0, np.abs(pose).max())))


def test_large_angles_wide_and_full_turns():
    solid = box([0.5, -0.1, -0.1], [1.5, 0.1, 0.1])
    frame = Frame.from_offset_angles((0.2, 0.0, 0.0), (0.0, 0.0, 0.3))
    u = Uncertainty((0.01, 0.02, 0.0), (0.3, 0.6, math.pi / 4))  # fig. 5.4: +-45 degrees about z
    pieces = interaction_volume((solid,), u, frame)
    rng = np.random.default_rng(12)
    for d in displacements(u, rng):
        assert in_one_piece(pieces, actual(frame, d, solid.vertices))
    full = rotation_volume((solid,), (0.0, 0.0, 4.0))  # more than a half turn each way: all of it
    for a in np.linspace(-math.pi, math.pi, 73):
        assert in_one_piece(full, solid.vertices @ rot_axis([0, 0, 1], a).T)


def test_rotation_volume_follows_the_frame_euler_order():
    # Rotating over x, then y, then z covers Rz(c) Ry(b) Rx(a): the poses
    # Frame.from_offset_angles gives, with the ranges' extreme corners.
    solid = box([1.0, 0.0, 0.0], [2.0, 0.2, 0.2])
    pieces = rotation_volume((solid,), (0.5, 0.5, 0.5))
    for a, b, c in itertools.product((-0.5, 0.5), repeat=3):
        r = Frame.from_offset_angles((0, 0, 0), (a, b, c)).rotation
        np.testing.assert_allclose(r, rot_axis([0, 0, 1], c) @ rot_axis([0, 1, 0], b) @ rot_axis([1, 0, 0], a))
        assert in_one_piece(pieces, solid.vertices @ r.T)


def test_interaction_volume_is_not_much_larger_than_the_poses_need():
    # A unit cube at the origin, +-0.1 rad about z (one arc of 0.2): the cover
    # lies within 1/cos(0.1) of the corners' circle, and the box is within a
    # hair of the true extent.
    cube = box([-0.5, -0.5, -0.5], [0.5, 0.5, 0.5])
    u = Uncertainty((0.0, 0.0, 0.0), (0.0, 0.0, 0.1))
    pieces = interaction_volume((cube,), u)
    radius = math.sqrt(0.5)
    for p in pieces:
        assert np.all(np.hypot(p.vertices[:, 0], p.vertices[:, 1]) <= radius / math.cos(0.1) + 1e-12)
    b = interaction_box((cube,), u)
    true_extent = radius * math.cos(math.pi / 4 - 0.1)
    assert true_extent <= b.high[0] <= true_extent * 1.01


# --- cascaded uncertainty (V.2.1) ---------------------------------------------------


def cascade_example():
    # Fig. 5.5 / 5.6: A (a small block) at the end of B (a long arm); A is
    # uncertain relative to B, B's axis relative to C.
    arm = (box([0.0, -0.05, -0.05], [2.0, 0.05, 0.05]),)
    block = (box([-0.1, -0.1, -0.1], [0.1, 0.1, 0.1]),)
    a_in_b = Frame.from_offset_angles((2.0, 0.0, 0.0), (0.0, 0.0, 0.2))
    b_in_c = Frame.from_offset_angles((0.5, 0.5, 0.0), (0.0, 0.1, 0.4))
    ua = Uncertainty((0.02, 0.01, 0.0), (0.0, 0.0, 0.15))
    ub = Uncertainty((0.01, 0.0, 0.01), (0.0, 0.05, 0.2))
    return UncertainLink(block, a_in_b, ua), UncertainLink(arm, b_in_c, ub)


def assert_cascade_holds(a: UncertainLink, b: UncertainLink, rng, n=12):
    pieces = cascaded_interaction_volume([a, b])
    for db in displacements(b.uncertainty, rng, n):
        for p in b.pieces:
            assert in_one_piece(pieces, (b.frame @ db).apply(p.vertices))
        for da in displacements(a.uncertainty, rng, n)[::7]:
            pose = b.frame @ db @ a.frame @ da
            for p in a.pieces:
                assert in_one_piece(pieces, pose.apply(p.vertices)), "A escapes at a cascaded pose"
    return pieces


def test_cascaded_volume_holds_a_at_every_pose_of_both_ranges():
    a, b = cascade_example()
    pieces = assert_cascade_holds(a, b, np.random.default_rng(13))
    box_ = cascaded_interaction_box([a, b])
    for p in pieces:
        assert np.all(box_.contains(p.vertices, 1e-12))


def test_cascading_magnifies_the_error_beyond_either_range_alone():
    # B's angular error swings A by about |arm| * angle: neither A's own
    # interaction volume (B held still) nor B's range applied to A's nominal
    # solid contains A at the swung, displaced pose.
    a, b = cascade_example()
    da = Frame.from_offset_angles((0.02, 0.01, 0.0), (0.0, 0.0, 0.15))
    db = Frame.from_offset_angles((0.01, 0.0, 0.01), (0.0, 0.05, 0.2))
    swung = (b.frame @ db @ a.frame @ da).apply(a.pieces[0].vertices)
    a_alone = interaction_volume(tuple(p.transformed(b.frame @ a.frame) for p in a.pieces), a.uncertainty, b.frame @ a.frame)
    b_only = interaction_volume(tuple(p.transformed(b.frame @ a.frame) for p in a.pieces), b.uncertainty, b.frame)
    assert not in_one_piece(a_alone, swung)
    assert not in_one_piece(b_only, swung)
    assert in_one_piece(cascaded_interaction_volume([a, b]), swung)
    # A alone in C's frame: B contributes its uncertainty but no solid.
    a_in_c = cascaded_interaction_volume([a, UncertainLink((), b.frame, b.uncertainty)])
    assert in_one_piece(a_in_c, swung)
    assert not any(in_one_piece(a_in_c, (b.frame).apply(p.vertices)) for p in b.pieces)


def test_cascade_without_uncertainty_is_the_two_solids_in_place():
    a, b = cascade_example()
    a0 = UncertainLink(a.pieces, a.frame, Uncertainty.none())
    b0 = UncertainLink(b.pieces, b.frame, Uncertainty.none())
    pieces = cascaded_interaction_volume([a0, b0])
    assert len(pieces) == 2
    assert sum(p.volume() for p in pieces) == pytest.approx(0.2**3 + 2.0 * 0.1 * 0.1, rel=1e-12)


@settings(max_examples=25)
@given(convex_solids(), frames(), uncertainties(0.25), convex_solids(), frames(), uncertainties(0.25))
def test_cascaded_volume_holds_every_sampled_pose_of_any_chain(sa, fa, ua, sb, fb, ub):
    assert_cascade_holds(UncertainLink((sa,), fa, ua), UncertainLink((sb,), fb, ub), np.random.default_rng(14), n=4)


def test_a_cascade_needs_links():
    with pytest.raises(ValueError, match="at least one link"):
        cascaded_interaction_volume([])
