"""Frames (AT arrays): algebra, Euler angles, AT-array views, immutability."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from lama.geometry.frame import Frame, rot_axis, rot_x, rot_y, rot_z, rotation_between
from lama.read.model import loads

SETTINGS = settings(max_examples=80)

angle = st.floats(-math.pi, math.pi, allow_nan=False, allow_infinity=False)
half_angle = st.floats(-math.pi / 2, math.pi / 2, allow_nan=False, allow_infinity=False)
coord = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)
offsets = st.tuples(coord, coord, coord)
angle_triples = st.tuples(angle, st.one_of(half_angle, st.sampled_from([math.pi / 2, -math.pi / 2])), angle)


@st.composite
def frames(draw):
    return Frame.from_offset_angles(draw(offsets), draw(angle_triples))


points = st.lists(st.tuples(coord, coord, coord), min_size=1, max_size=6).map(np.array)


def assert_frame_close(a: Frame, b: Frame, tol: float = 1e-12):
    np.testing.assert_allclose(a.rotation, b.rotation, atol=tol, rtol=0)
    np.testing.assert_allclose(a.translation, b.translation, atol=tol, rtol=0)


# --- algebra -------------------------------------------------------------------


@SETTINGS
@given(frames())
def test_inverse_composes_to_identity(f):
    assert_frame_close(f @ f.inverse(), Frame.identity())
    assert_frame_close(f.inverse() @ f, Frame.identity())
    assert_frame_close(f.inverse().inverse(), f)


@SETTINGS
@given(frames(), frames(), frames())
def test_compose_is_associative(a, b, c):
    assert_frame_close((a @ b) @ c, a @ (b @ c))


@SETTINGS
@given(frames(), frames(), points)
def test_compose_applies_right_then_left(a, b, pts):
    np.testing.assert_allclose((a @ b).apply(pts), a.apply(b.apply(pts)), atol=1e-12)
    np.testing.assert_allclose(a.compose(b).apply(pts), a.apply(b.apply(pts)), atol=1e-12)


@SETTINGS
@given(st.lists(frames(), min_size=1, max_size=8))
def test_composed_rotations_are_orthonormal_with_det_one(chain):
    f = Frame.identity()
    for g in chain:
        f = f @ g
    r = f.rotation
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert abs(np.linalg.det(r) - 1.0) < 1e-12
    # Re-checking the composed rotation is accepted by the checked constructor.
    Frame(r, f.translation)


# --- Euler angles ----------------------------------------------------------------


@SETTINGS
@given(offsets, angle_triples)
def test_angles_round_trip_reproduces_the_rotation(o, a):
    f = Frame.from_offset_angles(o, a)
    ax, ay, az = f.angles()
    assert -math.pi / 2 <= ay <= math.pi / 2
    g = Frame.from_offset_angles(o, (ax, ay, az))
    np.testing.assert_allclose(g.rotation, f.rotation, atol=1e-9, rtol=0)


@SETTINGS
@given(
    st.floats(-math.pi + 1e-3, math.pi - 1e-3),
    st.floats(-math.pi / 2 + 1e-3, math.pi / 2 - 1e-3),
    st.floats(-math.pi + 1e-3, math.pi - 1e-3),
)
def test_angles_are_exact_away_from_gimbal_lock(ax, ay, az):
    got = Frame.from_offset_angles((0, 0, 0), (ax, ay, az)).angles()
    np.testing.assert_allclose(got, (ax, ay, az), atol=1e-9, rtol=0)


@pytest.mark.parametrize("sign", [1.0, -1.0])
@pytest.mark.parametrize("eps", [0.0, 1e-12, 1e-9, 1e-7, 1e-6, 2e-6, 1e-5])
def test_angles_reproduce_the_rotation_near_gimbal_lock(sign, eps):
    # ay within a hair of +-pi/2: the rotation must still come back to rounding.
    ay = sign * (math.pi / 2 - eps)
    f = Frame.from_offset_angles((0, 0, 0), (1.0, ay, 0.3))
    g = Frame.from_offset_angles((0, 0, 0), f.angles())
    np.testing.assert_allclose(g.rotation, f.rotation, atol=1e-9, rtol=0)


def test_angles_at_gimbal_lock_put_the_spin_into_az():
    # R = Rz(az) Ry(pi/2) Rx(ax) depends on az - ax only: ax comes back 0.
    f = Frame.from_offset_angles((0, 0, 0), (0.4, math.pi / 2, 1.0))
    ax, ay, az = f.angles()
    assert ax == 0.0
    assert ay == pytest.approx(math.pi / 2, abs=1e-12)
    assert az == pytest.approx(0.6, abs=1e-12)
    f = Frame.from_offset_angles((0, 0, 0), (0.4, -math.pi / 2, 1.0))
    ax, ay, az = f.angles()
    assert (ax, az) == (0.0, pytest.approx(1.4, abs=1e-12))
    assert ay == pytest.approx(-math.pi / 2, abs=1e-12)


def test_convention_ry_half_pi_maps_local_z_to_plus_x():
    f = Frame.from_offset_angles((0, 0, 0), (0.0, math.pi / 2, 0.0))
    np.testing.assert_allclose(f.apply_direction([0, 0, 1]), [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(f.apply_direction([1, 0, 0]), [0, 0, -1], atol=1e-15)
    np.testing.assert_allclose(f.apply_direction([0, 1, 0]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(f.rotation, [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], atol=1e-15)


def test_convention_order_is_rz_ry_rx():
    # x first: local z -> -y (Rx 90), then Rz 90 takes -y to +x.
    f = Frame.from_offset_angles((0, 0, 0), (math.pi / 2, 0.0, math.pi / 2))
    np.testing.assert_allclose(f.apply_direction([0, 0, 1]), [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(f.apply_direction([1, 0, 0]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(f.apply_direction([0, 1, 0]), [0, 0, 1], atol=1e-15)
    a = (0.3, -0.7, 1.9)
    np.testing.assert_allclose(
        Frame.from_offset_angles((0, 0, 0), a).rotation, rot_z(a[2]) @ rot_y(a[1]) @ rot_x(a[0]), atol=1e-15
    )


def test_link_angles_in_a_file_use_the_same_convention():
    m = loads(
        """(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME A))
        (OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME B))
        (LINK B A (OFFSET 1 2 3) (ANGLES 0 PI/2 0))
        (PART P A B)"""
    )
    f = m.part("P").object("B").frame
    np.testing.assert_allclose(f.apply_direction([0, 0, 1]), [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(f.translation, [0.0254, 0.0508, 0.0762], atol=1e-15)


def test_elementary_rotations_are_right_handed():
    np.testing.assert_allclose(rot_x(math.pi / 2) @ [0, 1, 0], [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(rot_y(math.pi / 2) @ [0, 0, 1], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(rot_z(math.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(rot_axis([0, 0, 2], 0.7), rot_z(0.7), atol=1e-15)
    np.testing.assert_allclose(rot_axis([1, 1, 1], 2 * math.pi / 3) @ [1, 0, 0], [0, 1, 0], atol=1e-15)


@SETTINGS
@given(
    st.tuples(coord, coord, coord).filter(lambda v: np.linalg.norm(v) > 1e-3),
    st.tuples(coord, coord, coord).filter(lambda v: np.linalg.norm(v) > 1e-3),
)
def test_rotation_between_takes_a_to_b(a, b):
    r = rotation_between(a, b)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(r @ (np.array(a) / np.linalg.norm(a)), np.array(b) / np.linalg.norm(b), atol=1e-9)


@pytest.mark.parametrize("a", [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 2, 3)])
def test_rotation_between_opposite_vectors_is_a_half_turn(a):
    a = np.array(a, dtype=float)
    r = rotation_between(a, -a)
    np.testing.assert_allclose(r @ a, -a, atol=1e-12)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    np.testing.assert_allclose(rotation_between(a, a), np.eye(3), atol=1e-15)


# --- AT arrays and matrices --------------------------------------------------------


def test_at_array_hand_example():
    f = Frame.from_offset_angles((1, 2, 3), (0, 0, math.pi / 2))
    at = f.at_array()
    assert at.shape == (4, 3)
    np.testing.assert_allclose(at, [[0, 1, 0], [-1, 0, 0], [0, 0, 1], [1, 2, 3]], atol=1e-15)


@SETTINGS
@given(frames())
def test_at_array_rows_are_the_child_axes_then_the_translation(f):
    at = f.at_array()
    assert at.shape == (4, 3)
    for i in range(3):
        np.testing.assert_array_equal(at[i], f.axis(i))
        np.testing.assert_allclose(at[i], f.apply_direction(np.eye(3)[i]), atol=1e-15)
    np.testing.assert_array_equal(at[3], f.translation)
    g = Frame.from_at_array(at)
    assert g == f
    assert_frame_close(Frame.from_matrix(f.matrix()), f, tol=0.0)
    m34 = f.matrix3x4()
    np.testing.assert_array_equal(m34[:, :3], f.rotation)
    np.testing.assert_array_equal(m34[:, 3], f.translation)


@SETTINGS
@given(frames(), points)
def test_apply_maps_child_points_to_the_parent(f, pts):
    want = np.array([f.rotation @ p + f.translation for p in pts])
    np.testing.assert_allclose(f.apply(pts), want, atol=1e-14)
    homog = np.column_stack([pts, np.ones(len(pts))]) @ f.matrix().T
    np.testing.assert_allclose(homog[:, :3], want, atol=1e-14)
    np.testing.assert_allclose(f.apply(pts[0]), want[0], atol=1e-14)
    assert f.apply(pts[0]).shape == (3,)
    np.testing.assert_allclose(f.inverse().apply(f.apply(pts)), pts, atol=1e-12)
    # Directions rotate but do not translate.
    np.testing.assert_allclose(f.apply_direction(pts), pts @ f.rotation.T, atol=1e-14)
    np.testing.assert_allclose(f.apply(pts) - f.apply(np.zeros(3)), f.apply_direction(pts), atol=1e-12)


def test_apply_hand_example():
    f = Frame.from_offset_angles((1, 0, 0), (0, 0, math.pi / 2))
    np.testing.assert_allclose(f.apply([1, 0, 0]), [1, 1, 0], atol=1e-15)
    np.testing.assert_allclose(f.apply([[0, 1, 0], [0, 0, 5]]), [[0, 0, 0], [1, 0, 5]], atol=1e-15)
    np.testing.assert_allclose(f.apply_direction([1, 0, 0]), [0, 1, 0], atol=1e-15)


def test_from_at_array_rejects_bad_input():
    with pytest.raises(ValueError):
        Frame.from_at_array(np.zeros((3, 3)))
    with pytest.raises(ValueError):  # not orthonormal
        Frame.from_at_array([[1, 0, 0], [0, 2, 0], [0, 0, 1], [0, 0, 0]])
    with pytest.raises(ValueError):  # a reflection
        Frame.from_at_array([[1, 0, 0], [0, 1, 0], [0, 0, -1], [0, 0, 0]])
    with pytest.raises(ValueError):
        Frame(np.eye(3), [0, 0])


# --- immutability ------------------------------------------------------------------


def test_frame_is_immutable():
    f = Frame.from_offset_angles((1, 2, 3), (0.1, 0.2, 0.3))
    with pytest.raises(AttributeError):
        f.x = 1
    with pytest.raises(AttributeError):
        f._r = np.eye(3)
    with pytest.raises(ValueError):
        f.rotation[0, 0] = 5.0
    with pytest.raises(ValueError):
        f.translation[0] = 5.0
    at = f.at_array()
    at[3, 0] = 99.0  # a view returned is a copy, not the frame's storage
    assert f.translation[0] == 1.0


def test_frame_copies_its_inputs():
    r, t = np.eye(3), np.array([1.0, 2.0, 3.0])
    f = Frame(r, t)
    r[0, 0] = 7.0
    t[0] = 7.0
    np.testing.assert_array_equal(f.rotation, np.eye(3))
    np.testing.assert_array_equal(f.translation, [1, 2, 3])


def test_equality_and_hash():
    a = Frame.from_offset_angles((1, 2, 3), (0.1, 0.2, 0.3))
    b = Frame.from_offset_angles((1, 2, 3), (0.1, 0.2, 0.3))
    assert a == b and hash(a) == hash(b)
    assert a != Frame.identity()
    assert a.is_close(Frame.from_offset_angles((1, 2, 3 + 1e-12), (0.1, 0.2, 0.3)))
    assert not a.is_close(Frame.from_offset_angles((1, 2, 3 + 1e-6), (0.1, 0.2, 0.3)))
