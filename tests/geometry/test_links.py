"""Symbolic links (thesis II.3): AGAINST / ALIGNED solved into LINK frames."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from lama.errors import LamaModelError, UnderdeterminedError
from lama.geometry.frame import Frame, rot_y, rot_z
from lama.geometry.links import LinkRelation, faces_overlap, solve_link
from lama.geometry.primitives import Cuboid, Cylinder
from lama.read.model import loads

from ._helpers import IN

BOXES = """
(OBJECT (TYPE RECT) (X 2) (Y 3) (Z 1) (NAME A))
(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 0.5) (NAME B))
"""


def frame_of(text, part, obj):
    return loads(text).part(part).object(obj).frame


def assert_frame(frame, rotation, translation, tol=1e-12):
    np.testing.assert_allclose(frame.rotation, rotation, atol=tol)
    np.testing.assert_allclose(frame.translation, translation, atol=tol)


# --- solved links -------------------------------------------------------------------


def test_box_on_box():
    f = frame_of(
        BOXES + "(AGAINST (B BOTTOM) (A TOP)) (ALIGNED (B LEFT) (A LEFT)) (ALIGNED (B FRONT) (A FRONT))"
        "(PART P A B)", "P", "B")
    # B's bottom on A's top (z = 0.5), left faces at x = -1, front faces at y = -1.5.
    assert_frame(f, np.eye(3), [-0.5 * IN, -1.0 * IN, 0.75 * IN])


def test_box_on_box_records_a_link_to_its_base():
    m = loads(BOXES + "(AGAINST (B BOTTOM) (A TOP)) (ALIGNED (B LEFT) (A LEFT)) (ALIGNED (B FRONT) (A FRONT))"
              "(PART P A B)")
    link = m.links["B"]
    assert link.parent == "A" and link.symbolic
    assert_frame(link.frame, np.eye(3), [-0.5 * IN, -1.0 * IN, 0.75 * IN])
    assert m.part("P").object("B").parent == "A"


def test_box_on_its_side_on_box():
    # B's LEFT down on A's TOP, fronts aligned, B's BOTTOM in the plane of A's RIGHT:
    # R takes B's x to +z, y to y and z to -x.
    f = frame_of(
        BOXES + "(AGAINST (B LEFT) (A TOP)) (ALIGNED (B FRONT) (A FRONT)) (ALIGNED (B BOTTOM) (A RIGHT))"
        "(PART P A B)", "P", "B")
    assert_frame(f, [[0, 0, -1], [0, 1, 0], [1, 0, 0]], [0.75 * IN, -1.0 * IN, 1.0 * IN])


def test_symbolic_links_relative_to_a_rotated_base():
    # A hangs from ROOT turned a quarter about z; B's relations are to A, so B's
    # frame relative to A is the box-on-box answer.
    text = """
    (OBJECT (TYPE RECT) (X 5) (Y 5) (Z 1) (NAME ROOT))
    (LINK A ROOT (OFFSET 0 0 1) (ANGLES 0 0 PI/2))
    (AGAINST (B BOTTOM) (A TOP)) (ALIGNED (B LEFT) (A LEFT)) (ALIGNED (B FRONT) (A FRONT))
    (PART P ROOT A B)"""
    m = loads(BOXES + text)
    a = m.part("P").object("A").frame
    b = m.part("P").object("B").frame
    rel = a.inverse() @ b
    assert_frame(rel, np.eye(3), [-0.5 * IN, -1.0 * IN, 0.75 * IN])
    assert_frame(b, rot_z(math.pi / 2), [1.0 * IN, -0.5 * IN, 1.75 * IN])
    assert_frame(m.links["B"].frame, np.eye(3), [-0.5 * IN, -1.0 * IN, 0.75 * IN])


def test_cylinder_aligned_and_centred_on_a_face():
    text = BOXES + """(OBJECT (TYPE CYL) (RADIUS 0.2) (LENGTH 0.6) (NAME C))
    (LINK B A (OFFSET 0 0 -2))
    (ALIGNED&CENTERED (C BOTTOM) (A TOP))
    (PART P A B C)"""
    # A cylinder may spin freely about its axis: centred on A's top, standing on it.
    assert_frame(frame_of(text, "P", "C"), np.eye(3), [0, 0, 0.8 * IN])


def test_box_resting_on_a_cylinder_side():
    text = BOXES + """(OBJECT (TYPE CYL) (RADIUS 0.2) (LENGTH 2) (NAME D))
    (LINK D A (OFFSET 0 0 1) (ANGLES 0 PI/2 0))
    (AGAINST (B BOTTOM) (D SIDE)) (ALIGNED (B FRONT) (A FRONT)) (ALIGNED (B LEFT) (A LEFT))
    (PART P A D B)"""
    # D's axis runs along x at z = 1: B's bottom lies on its top line, z = 1.2.
    assert_frame(frame_of(text, "P", "B"), np.eye(3), [-0.5 * IN, -1.0 * IN, 1.45 * IN])


def test_cylinder_sides_aligned_are_coaxial():
    text = """(UNITS MM)
    (OBJECT (TYPE RECT) (X 20) (Y 20) (Z 10) (NAME A))
    (OBJECT (TYPE CYL) (RADIUS 2) (LENGTH 10) (NAME D))
    (LINK D A (OFFSET 3 4 0) (ANGLES 0 PI/2 0))
    (OBJECT (TYPE CYL) (RADIUS 1) (LENGTH 4) (NAME C))
    (ALIGNED (C SIDE) (D SIDE)) (AGAINST (C BOTTOM) (A RIGHT))
    (PART P A D C)"""
    f = frame_of(text, "P", "C")
    # Axis along +x through (y, z) = (4, 0) mm; bottom on A's right face x = 10.
    assert_frame(f, rot_y(math.pi / 2), [0.012, 0.004, 0.0], tol=1e-12)


# --- under-determined -----------------------------------------------------------------

ROD_PAIR = """
(OBJECT (TYPE RECT) (X 0.2) (Y 0.2) (Z 0.62) (NAME BAR))
(OBJECT (TYPE CYL) (RADIUS 0.156) (LENGTH 0.114) (NAME SHAFT-END-CYL))
(AGAINST (SHAFT-END-CYL SIDE) (BAR TOP))
(ALIGNED (SHAFT-END-CYL TOP) (BAR FRONT))
(PART ROD BAR SHAFT-END-CYL)
"""


def test_thesis_pair_is_underdetermined_along_bar_x():
    with pytest.raises(UnderdeterminedError) as e:
        loads(ROD_PAIR)
    assert e.value.free == ("translation along BAR x",)
    assert "translation along BAR x" in str(e.value)
    assert "SHAFT-END-CYL" in str(e.value)
    assert e.value.span is not None and e.value.span.line == 4


def test_underdetermined_names_rotation_and_translations():
    with pytest.raises(UnderdeterminedError) as e:
        loads(BOXES + "(AGAINST (B BOTTOM) (A TOP)) (PART P A B)")
    free = e.value.free
    assert any(f.startswith("rotation about") for f in free)
    assert sum(f.startswith("translation along A") for f in free) == 2
    with pytest.raises(UnderdeterminedError) as e:
        loads(BOXES + "(AGAINST (B BOTTOM) (A TOP)) (ALIGNED (B LEFT) (A LEFT)) (PART P A B)")
    assert e.value.free == ("translation along A y",)
    # A box centred on a face may still spin about the normal.
    with pytest.raises(UnderdeterminedError) as e:
        loads(BOXES + "(ALIGNED&CENTERED (B BOTTOM) (A TOP)) (PART P A B)")
    assert len(e.value.free) == 1 and e.value.free[0].startswith("rotation about")


# --- contradictions -------------------------------------------------------------------


def assert_contradiction(text):
    with pytest.raises(LamaModelError) as e:
        loads(text)
    assert not isinstance(e.value, UnderdeterminedError), str(e.value)
    return e.value


def test_contradictory_orientations_raise():
    err = assert_contradiction(BOXES + "(AGAINST (B BOTTOM) (A TOP)) (ALIGNED (B LEFT) (A TOP)) (PART P A B)")
    assert "no rotation" in str(err)


def test_contradictory_positions_raise():
    err = assert_contradiction(
        BOXES + "(AGAINST (B BOTTOM) (A TOP)) (ALIGNED (B LEFT) (A LEFT)) (ALIGNED (B FRONT) (A FRONT))"
        "(ALIGNED (B RIGHT) (A RIGHT)) (PART P A B)")
    assert "cannot hold together" in str(err)


def test_opposite_orientations_of_one_axis_raise():
    assert_contradiction(
        BOXES + "(AGAINST (B BOTTOM) (A TOP)) (AGAINST (B TOP) (A TOP)) (ALIGNED (B LEFT) (A LEFT))"
        "(ALIGNED (B FRONT) (A FRONT)) (PART P A B)")


def test_aligned_plus_and_minus_of_the_same_sides_raise():
    # C's axis cannot run both along and against D's axis.
    assert_contradiction(
        """(OBJECT (TYPE RECT) (X 2) (Y 2) (Z 1) (NAME A))
        (OBJECT (TYPE CYL) (RADIUS 0.2) (LENGTH 1) (NAME D))
        (LINK D A (OFFSET 0 0 1))
        (OBJECT (TYPE CYL) (RADIUS 0.1) (LENGTH 0.5) (NAME C))
        (ALIGNED (C SIDE) (D SIDE)) (ALIGNED- (C SIDE) (D SIDE)) (AGAINST (C BOTTOM) (A TOP))
        (PART P A D C)""")


def test_against_coplanar_faces_that_do_not_overlap_raises():
    err = assert_contradiction(
        BOXES + """(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME E)) (LINK E A (OFFSET 5 0 0))
        (AGAINST (B BOTTOM) (A TOP)) (ALIGNED (B LEFT) (E LEFT)) (ALIGNED (B FRONT) (E FRONT))
        (PART P A B E)""")
    assert "do not overlap" in str(err)


def test_against_faces_that_touch_only_along_an_edge_raises():
    # B's bottom on A's top plane, but B entirely beyond A's right edge.
    err = assert_contradiction(
        BOXES + "(AGAINST (B BOTTOM) (A TOP)) (ALIGNED- (B LEFT) (A RIGHT)) (ALIGNED (B FRONT) (A FRONT))"
        "(PART P A B)")
    assert "do not overlap" in str(err)


def test_against_two_curved_sides_raises():
    with pytest.raises(LamaModelError):
        loads("""(OBJECT (TYPE CYL) (RADIUS 1) (LENGTH 1) (NAME D))
        (OBJECT (TYPE CYL) (RADIUS 1) (LENGTH 1) (NAME C))
        (AGAINST (C SIDE) (D SIDE)) (PART P D C)""")


# --- beyond the thesis: a cylinder in a wedge --------------------------------------------

WEDGE = """(UNITS M)
(OBJECT (TYPE RECT) (X 4) (Y 1) (Z 1) (NAME BASE))
(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 3) (NAME W))
(LINK W BASE (OFFSET 1 0 1) (ANGLES 0 (DEGREES 30) 0))
(OBJECT (TYPE CYL) (RADIUS 0.2) (LENGTH 0.5) (NAME C))
(AGAINST (C SIDE) (BASE TOP))
(AGAINST (C SIDE) (W LEFT))
(ALIGNED (C TOP) (BASE BACK))
(PART P BASE W C)
"""


def test_cylinder_against_two_faces_that_are_not_perpendicular():
    part = loads(WEDGE).part("P")
    c = part.object("C").frame
    base_top = part.object("BASE").feature("TOP")
    w_left = part.object("W").feature("LEFT")
    assert abs(base_top.normal @ w_left.normal - 0.5) < 1e-12  # 60 degrees apart, not 90
    axis = c.axis(2)
    for face in (base_top, w_left):
        assert abs(axis @ face.normal) < 1e-12
        # A radius away, in front of the face.
        assert face.normal @ (c.translation - face.center) == pytest.approx(0.2, abs=1e-12)
    np.testing.assert_allclose(axis, [0, 1, 0], atol=1e-12)
    # By hand: z = 0.5 + 0.2; W's left plane n.p = n.c + 0.2 with
    # n = (-cos 30, 0, sin 30) and c = (1 - 0.5 cos 30, 0, 1 + 0.5 sin 30).
    n = np.array([-math.cos(math.pi / 6), 0, 0.5])
    cw = np.array([1 - 0.5 * math.cos(math.pi / 6), 0, 1.25])
    x = (n @ cw + 0.2 - 0.5 * 0.7) / n[0]
    np.testing.assert_allclose(c.translation, [x, 0.25, 0.7], atol=1e-12)
    np.testing.assert_allclose(part.object("C").feature("TOP").center[1], 0.5, atol=1e-12)


def test_cylinder_in_a_wedge_without_its_axial_position_is_underdetermined():
    with pytest.raises(UnderdeterminedError) as e:
        loads(WEDGE.replace("(ALIGNED (C TOP) (BASE BACK))", ""))
    assert e.value.free == ("translation along BASE y",)


# --- the solver's own API -------------------------------------------------------------


def test_solve_link_directly():
    a, b = Cuboid(2, 3, 1), Cuboid(1, 1, 0.5)
    rels = [
        LinkRelation("AGAINST", b.feature("BOTTOM"), a.feature("TOP"), "A"),
        LinkRelation("ALIGNED", b.feature("LEFT"), a.feature("LEFT"), "A"),
        LinkRelation("ALIGNED", b.feature("FRONT"), a.feature("FRONT"), "A"),
    ]
    f = solve_link(rels, "B", False, Frame.identity())
    assert_frame(f, np.eye(3), [-0.5, -1.0, 0.75])
    # The same relations with the base moved: the answer moves with it.
    g = Frame.from_offset_angles((1, 2, 3), (0.3, -0.2, 0.9))
    moved = [LinkRelation(r.kind, r.mine, r.theirs.transformed(g), "A") for r in rels]
    h = solve_link(moved, "B", False, g)
    assert h.is_close(g @ f, 1e-12)


@settings(max_examples=50)
@given(st.tuples(*[st.floats(-2, 2)] * 3), st.tuples(*[st.floats(-math.pi, math.pi)] * 3),
       st.floats(0.1, 0.9), st.floats(-0.4, 0.4))
def test_solved_links_move_with_the_base(offset, angles, width, shift):
    """Box-on-box with a varying B: the solution is the hand formula, in any base frame."""
    a, b = Cuboid(2, 3, 1), Cuboid(width, 1, 0.5)
    g = Frame.from_offset_angles(offset, angles)
    base = Frame.translation_only((shift, 0, 0))
    c = Cuboid(1, 1, 1)  # a third object whose LEFT sets B's x
    rels = [
        LinkRelation("AGAINST", b.feature("BOTTOM"), a.feature("TOP").transformed(g), "A"),
        LinkRelation("ALIGNED", b.feature("LEFT"), c.feature("LEFT").transformed(g @ base), "A"),
        LinkRelation("ALIGNED", b.feature("FRONT"), a.feature("FRONT").transformed(g), "A"),
    ]
    f = solve_link(rels, "B", False, g)
    want = g @ Frame.translation_only((shift - 0.5 + width / 2, -1.0, 0.75))
    assert f.is_close(want, 1e-9)


def test_solve_link_rejects_unknown_kinds():
    a, b = Cuboid(1, 1, 1), Cuboid(1, 1, 1)
    with pytest.raises(LamaModelError):
        solve_link([LinkRelation("ON-TOP-OF", b.feature("BOTTOM"), a.feature("TOP"), "A")], "B", False,
                   Frame.identity())


def test_solve_link_cylinder_side_on_face_is_axisymmetric():
    bar, cyl = Cuboid(0.2, 0.2, 0.62), Cylinder(0.156, 0.114)
    rels = [
        LinkRelation("AGAINST", cyl.feature("SIDE"), bar.feature("TOP"), "BAR"),
        LinkRelation("ALIGNED", cyl.feature("TOP"), bar.feature("FRONT"), "BAR"),
    ]
    with pytest.raises(UnderdeterminedError) as e:
        solve_link(rels, "C", True, Frame.identity())
    assert e.value.free == ("translation along BAR x",)
    # Spin of a non-axisymmetric object about its axis is free too.
    with pytest.raises(UnderdeterminedError) as e:
        solve_link(rels[1:], "C", False, Frame.identity())
    assert any(f.startswith("rotation about") for f in e.value.free)


def test_faces_overlap():
    a = Cuboid(2, 2, 2)
    top = a.feature("TOP")
    bottom = Cuboid(1, 1, 1).feature("BOTTOM")
    on = Frame.from_offset_angles((0.5, 0.5, 1.5), (0, 0, 0))
    assert faces_overlap(bottom, top, on)
    assert not faces_overlap(bottom, top, Frame.translation_only((3, 0, 1.5)))
    assert not faces_overlap(bottom, top, Frame.translation_only((1.5, 0, 1.5)))  # edge only
    assert faces_overlap(bottom, top, Frame.translation_only((1.4, 0, 1.5)))
    side = Cylinder(0.5, 1.0).feature("SIDE")
    lying = Frame.from_offset_angles((0, 0, 1.5), (0, math.pi / 2, 0))
    assert faces_overlap(side, top, lying)
    assert not faces_overlap(side, top, Frame.from_offset_angles((0, 5, 1.5), (0, math.pi / 2, 0)))
