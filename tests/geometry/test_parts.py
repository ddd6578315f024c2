"""Part trees and feature paths: frames of linked objects, nested parts,
aliases, error messages, bounds and volumes."""

import math

import numpy as np
import pytest

from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_y, rot_z
from lama.geometry.primitives import Center, CurvedSide, Face
from lama.read.model import loads

from ._helpers import IN, hand_part, piston_model


def rod():
    return piston_model().part("ROD")


def assert_frame(frame, rotation, translation, tol=1e-15):
    np.testing.assert_allclose(frame.rotation, rotation, atol=tol)
    np.testing.assert_allclose(frame.translation, translation, atol=tol)


# --- frames of linked objects -------------------------------------------------------


def test_rod_object_frames():
    part = rod()
    assert part.root == "BAR" and part.root_object.name == "BAR"
    assert part.object("BAR").frame == Frame.identity()
    assert part.object("BAR").parent is None
    assert_frame(part.object("SHAFT-END-CYL").frame, rot_y(math.pi / 2), [0, 0, 0.466 * IN])
    assert_frame(part.object("SHAFT-END-HOLE").frame, rot_y(math.pi / 2), [0, 0, 0.466 * IN])
    assert_frame(part.object("PIN-END-CYL").frame, rot_y(math.pi / 2), [0, 0, -0.444 * IN])
    hole = part.object("PIN-END-HOLE")
    assert hole.parent == "PIN-END-CYL" and hole.link == Frame.identity()
    assert part.object("PIN-END-CYL").parent == "BAR"
    assert_frame(part.object("PIN-END-CYL").link, rot_y(math.pi / 2), [0, 0, -0.444 * IN])
    assert part.members == ("BAR", "SHAFT-END-CYL", "SHAFT-END-HOLE", "PIN-END-CYL", "PIN-END-HOLE")
    assert part.material == "STEEL" and part.density == 7850.0
    assert piston_model().part("PISTON").density == 2700.0
    with pytest.raises(KeyError):
        part.object("NOPE")


def test_chained_links_compose():
    m = loads(
        """(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME A))
        (OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME B))
        (OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME C))
        (LINK B A (OFFSET 1 0 0) (ANGLES 0 0 PI/2))
        (LINK C B (OFFSET 1 0 0))
        (PART P A B C)"""
    )
    # C is one inch along B's x, which is A's y.
    assert_frame(m.part("P").object("C").frame, rot_z(math.pi / 2), [IN, IN, 0])
    assert m.resolve("[P C]").frame == m.part("P").object("C").frame


# --- feature paths ------------------------------------------------------------------


def test_resolve_members_and_features_of_the_rod():
    m = piston_model()
    r = m.resolve("[ROD SHAFT-END-CYL]")
    assert r.obj.name == "SHAFT-END-CYL" and r.feature is None and r.path == ("ROD", "SHAFT-END-CYL")
    assert r.primitive.radius == pytest.approx(0.156 * IN)
    top = m.resolve("[ROD PIN-END-CYL TOP]")
    assert isinstance(top.feature, Face) and top.feature.name == "TOP"
    np.testing.assert_allclose(top.feature.normal, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(top.feature.center, [0.08 * IN, 0, -0.444 * IN], atol=1e-15)
    assert top.frame == top.feature.frame
    assert top.feature.radius == pytest.approx(0.134 * IN)
    side = m.resolve(("rod", "big-end", "side"))
    assert isinstance(side.feature, CurvedSide)
    np.testing.assert_allclose(side.feature.axis, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(side.frame.translation, [0, 0, 0.466 * IN], atol=1e-15)
    assert side.feature.radius == pytest.approx(0.156 * IN)
    assert side.feature.half_length == pytest.approx(0.057 * IN)
    # A part's features are its root's.
    bar_top = m.resolve("[ROD TOP]")
    assert bar_top.obj is None and isinstance(bar_top.feature, Face)
    np.testing.assert_allclose(bar_top.feature.center, [0, 0, 0.31 * IN], atol=1e-15)
    np.testing.assert_allclose(bar_top.feature.half_extent, [0.1 * IN, 0.1 * IN])
    centre = m.resolve("[ROD CENTER]")
    assert isinstance(centre.feature, Center) and centre.frame == Frame.identity()
    whole = m.resolve("[ROD]")
    assert whole.obj is None and whole.feature is None and whole.frame == Frame.identity()


def test_resolve_aliases():
    m = piston_model()
    r = m.resolve("[ROD SMALL-END-HOLE]")
    assert r.obj.name == "PIN-END-HOLE" and r.path == ("ROD", "PIN-END-HOLE")
    assert r.frame == rod().object("PIN-END-HOLE").frame
    assert m.resolve("[ROD BIG-END]").obj.name == "SHAFT-END-CYL"
    assert m.resolve("[PISTON CAVITY]").obj.name == "CAVITY-MIDDLE"
    bottom = m.resolve("[PISTON CAVITY BOTTOM]")
    np.testing.assert_allclose(bottom.feature.center, [0, 0, -0.35 * IN], atol=1e-15)
    np.testing.assert_allclose(bottom.feature.normal, [0, 0, -1], atol=1e-15)


def test_resolved_in_world():
    m = piston_model()
    r = m.resolve("[ROD PIN-END-CYL TOP]")
    pose = Frame.from_offset_angles((1, 2, 3), (0, 0, math.pi / 2))
    w = r.in_world(pose)
    assert w == pose @ r.frame
    f = r.world_feature(pose)
    np.testing.assert_allclose(f.normal, [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(f.center, pose.apply(r.feature.center), atol=1e-15)
    assert m.resolve("[ROD BAR]").world_feature(pose) is None


def test_error_for_an_unknown_member_lists_members_aliases_and_features():
    with pytest.raises(LamaModelError) as e:
        piston_model().resolve("[ROD NOPE]")
    msg = str(e.value)
    assert "NOPE" in msg and "[ROD]" in msg
    assert "members: BAR, PIN-END-CYL, PIN-END-HOLE, SHAFT-END-CYL, SHAFT-END-HOLE" in msg
    assert "aliases: BIG-END, BIG-END-HOLE, SMALL-END, SMALL-END-HOLE" in msg
    assert "features: BACK, BOTTOM, CENTER, FRONT, LEFT, RIGHT, TOP" in msg


def test_error_for_an_unknown_feature_lists_the_objects_features():
    with pytest.raises(LamaModelError) as e:
        piston_model().resolve("[ROD BAR SIDE]")
    msg = str(e.value)
    assert "of BAR after [ROD BAR], found SIDE" in msg
    assert "features: BACK, BOTTOM, CENTER, FRONT, LEFT, RIGHT, TOP" in msg
    assert "members:" not in msg
    with pytest.raises(LamaModelError) as e:
        piston_model().resolve("[ROD SMALL-END LEFT]")
    assert "features: BOTTOM, CENTER, SIDE, TOP" in str(e.value)


def test_error_for_an_unknown_part_and_for_a_path_past_a_feature():
    with pytest.raises(LamaModelError) as e:
        piston_model().resolve("[CRANKSHAFT TOP]")
    assert "found CRANKSHAFT" in str(e.value) and "parts: ROD, PISTON-PIN, PISTON" in str(e.value)
    with pytest.raises(LamaModelError) as e:
        piston_model().resolve("[ROD BAR TOP BOTTOM]")
    assert "end after the feature TOP, found BOTTOM" in str(e.value)
    with pytest.raises(LamaModelError):
        piston_model().resolve("ROD")
    with pytest.raises(LamaModelError):
        piston_model().part("CRANKSHAFT")


# --- nested parts -------------------------------------------------------------------

INNER = """
(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME A))
(OBJECT (TYPE CYL) (RADIUS 0.25) (LENGTH 1) (NAME B))
(LINK B A (OFFSET 0 0 1))
(PART INNER A B)
(ALIAS INNER STEM B)
(ALIAS INNER LID [INNER B TOP])
(ALIAS INNER TIP LID)
(OBJECT (TYPE RECT) (X 2) (Y 2) (Z 2) (NAME BASE))
"""


def test_aliases_to_members_faces_and_aliases():
    m = loads(INNER + "(PART OTHER BASE)")
    assert m.resolve("[INNER STEM]").obj.name == "B"
    lid = m.resolve("[INNER LID]")
    assert isinstance(lid.feature, Face) and lid.feature.name == "TOP"
    np.testing.assert_allclose(lid.feature.center, [0, 0, 1.5 * IN], atol=1e-15)
    tip = m.resolve("[INNER TIP]")
    assert tip.frame == lid.frame
    side = m.resolve("[INNER STEM SIDE]")
    assert isinstance(side.feature, CurvedSide) and side.feature.radius == pytest.approx(0.25 * IN)
    assert dict(m.part("INNER").aliases) == {"STEM": ("B",), "LID": ("B", "TOP"), "TIP": ("LID",)}
    with pytest.raises(TypeError):
        m.part("INNER").aliases["X"] = ("A",)


def test_bad_aliases_raise_with_names():
    with pytest.raises(LamaModelError) as e:
        loads(INNER + "(ALIAS INNER X NOPE) (PART OTHER BASE)")
    assert "members: A, B" in str(e.value)
    with pytest.raises(LamaModelError) as e:
        loads(INNER + "(ALIAS INNER B A) (PART OTHER BASE)")
    assert "already has" in str(e.value)


def check_nested(m, inner_frame):
    """Resolution through OUTER, whose member INNER sits at ``inner_frame``."""
    outer = m.part("OUTER")
    assert set(outer.subparts) == {"INNER"}
    assert outer.subpart_frame("INNER").is_close(inner_frame, 1e-15)
    r = m.resolve("[OUTER INNER]")
    assert r.subpart.name == "INNER" and r.obj is None and r.frame.is_close(inner_frame, 1e-15)
    b = inner_frame @ Frame.translation_only((0, 0, IN))
    assert m.resolve("[OUTER INNER B]").frame.is_close(b, 1e-15)
    assert m.resolve("[OUTER B]").frame.is_close(b, 1e-15)  # object names are unique at any depth
    assert m.resolve("[OUTER INNER STEM]").obj.name == "B"
    lid = m.resolve("[OUTER INNER LID]").feature
    np.testing.assert_allclose(lid.center, b.apply([0, 0, 0.5 * IN]), atol=1e-15)
    np.testing.assert_allclose(lid.normal, b.axis(2), atol=1e-15)
    # The nested part's features are its root's (A's).
    a_top = m.resolve("[OUTER INNER TOP]").feature
    np.testing.assert_allclose(a_top.center, inner_frame.apply([0, 0, 0.5 * IN]), atol=1e-15)
    # The inner part itself is unchanged.
    assert m.part("INNER").object("B").frame.is_close(Frame.translation_only((0, 0, IN)), 1e-15)
    assert m.part("INNER").root == "A"
    with pytest.raises(LamaModelError) as e:
        m.resolve("[OUTER INNER NOPE]")
    assert "aliases: LID, STEM, TIP" in str(e.value) and "members: A, B" in str(e.value)


def test_nested_part_with_an_outer_object_linked_to_the_inner_root():
    m = loads(INNER + "(LINK BASE A (OFFSET 0 0 -1.5) (ANGLES 0 0 PI/2)) (PART OUTER BASE INNER)")
    assert m.part("OUTER").root == "A"
    assert m.top_parts == ("OUTER",)
    check_nested(m, Frame.identity())
    base = m.resolve("[OUTER BASE]").frame
    assert_frame(base, rot_z(math.pi / 2), [0, 0, -1.5 * IN])


def test_nested_part_with_the_inner_root_linked_to_an_outer_object():
    # LANGUAGE.md 3: members are objects or earlier parts; exactly one member
    # has no LINK parent inside the part.  Here INNER's root A hangs from BASE.
    m = loads(INNER + "(LINK A BASE (OFFSET 0 0 1.5) (ANGLES 0 0 PI/2)) (PART OUTER BASE INNER)")
    assert m.part("OUTER").root == "BASE"
    inner_frame = Frame.from_offset_angles((0, 0, 1.5 * IN), (0, 0, math.pi / 2))
    check_nested(m, inner_frame)
    np.testing.assert_allclose(m.resolve("[OUTER TOP]").feature.center, [0, 0, IN], atol=1e-15)


def test_part_with_two_nested_parts():
    m = loads(
        """(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME A)) (PART PA A)
        (OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME B)) (PART PB B)
        (OBJECT (TYPE RECT) (X 2) (Y 2) (Z 2) (NAME BASE))
        (LINK A BASE (OFFSET 0 0 1.5))
        (LINK B BASE (OFFSET 0 0 -1.5))
        (PART OUTER BASE PA PB)"""
    )
    outer = m.part("OUTER")
    assert outer.root == "BASE" and set(outer.subparts) == {"PA", "PB"}
    np.testing.assert_allclose(m.resolve("[OUTER PA]").frame.translation, [0, 0, 1.5 * IN])
    np.testing.assert_allclose(m.resolve("[OUTER PB TOP]").feature.center, [0, 0, -IN])


def test_doubly_nested_parts():
    m = loads(
        INNER
        + """(LINK BASE A (OFFSET 0 0 -1.5)) (PART MIDDLE BASE INNER)
        (OBJECT (TYPE RECT) (X 3) (Y 3) (Z 1) (NAME PLATE))
        (LINK PLATE BASE (OFFSET 0 0 -1.5))
        (PART OUTER PLATE MIDDLE)"""
    )
    outer = m.part("OUTER")
    assert set(outer.all_subparts()) == {"MIDDLE", "INNER"}
    assert set(outer.subparts) == {"MIDDLE"}
    np.testing.assert_allclose(m.resolve("[OUTER MIDDLE INNER LID]").feature.center, [0, 0, 1.5 * IN], atol=1e-15)
    np.testing.assert_allclose(m.resolve("[OUTER PLATE]").frame.translation, [0, 0, -3 * IN], atol=1e-15)
    assert m.top_parts == ("OUTER",)


# --- bounds and volumes -------------------------------------------------------------


def test_rod_bounds_in_inches():
    b = rod().bounds() / IN
    np.testing.assert_allclose(b, [[-0.1, -0.156, -0.578], [0.1, 0.156, 0.622]], atol=1e-12)


def test_piston_bounds_and_holes_do_not_extend_bounds():
    b = piston_model().part("PISTON").bounds() / IN
    np.testing.assert_allclose(b, [[-0.295, -0.295, -0.3], [0.295, 0.295, 0.3]], atol=1e-12)
    b = hand_part("THROUGH-LONG").bounds() / 1e-3  # its hole is longer than the block
    np.testing.assert_allclose(b, [[-10, -10, -5], [10, 10, 5]], atol=1e-9)


def test_bounds_of_a_tilted_true_cylinder():
    m = loads(
        """(UNITS M)
        (OBJECT (TYPE CYL) (RADIUS 0.3) (LENGTH 2) (NAME C))
        (OBJECT (TYPE RECT) (X 0.01) (Y 0.01) (Z 0.01) (NAME DOT))
        (LINK C DOT (OFFSET 1 2 3) (ANGLES 0.3 0.5 0.7))
        (PART P DOT C)"""
    )
    part = m.part("P")
    f = part.object("C").frame
    ang = np.linspace(0, 2 * math.pi, 20000, endpoint=False)
    rim = np.column_stack([0.3 * np.cos(ang), 0.3 * np.sin(ang), np.zeros_like(ang)])
    pts = np.vstack([f.apply(rim + [0, 0, z]) for z in (-1.0, 1.0)] + [np.full((1, 3), -0.005), np.full((1, 3), 0.005)])
    want = np.vstack([pts.min(axis=0), pts.max(axis=0)])
    np.testing.assert_allclose(part.bounds(), want, atol=1e-8)


def octagon(r):
    return 0.5 * 8 * r * r * math.sin(2 * math.pi / 8)


def octagon_hole(r):
    return 8 * r * r * math.tan(math.pi / 8)


def test_rod_volumes_by_hand():
    part = rod()
    poly = 0.2 * 0.2 * 0.62 + (octagon(0.156) - octagon_hole(0.089)) * 0.114 + (
        octagon(0.134) - octagon_hole(0.081)) * 0.16
    assert part.polyhedral_volume() == pytest.approx(poly * IN**3, rel=1e-12)
    true = 0.2 * 0.2 * 0.62 + math.pi * (0.156**2 - 0.089**2) * 0.114 + math.pi * (0.134**2 - 0.081**2) * 0.16
    assert part.true_volume_exact() == pytest.approx(true * IN**3, rel=1e-12)


def test_pin_and_piston_volumes():
    pin = piston_model().part("PISTON-PIN")
    assert pin.true_volume_exact() == pytest.approx(math.pi * 0.0805**2 * 0.55 * IN**3, rel=1e-12)
    assert pin.polyhedral_volume() == pytest.approx(octagon(0.0805) * 0.55 * IN**3, rel=1e-12)
    piston = piston_model().part("PISTON")
    assert piston.true_volume_exact() is None  # its cavity's holes overlap


def test_true_volume_exact_is_not_fooled_by_inscribed_polygons():
    # The CYL's true circle dips 0.006 in into the bar, while its inscribed
    # octagon (a flat facing the bar) stays clear of it: the exact sum would
    # count the overlap twice.
    m = loads(
        """(OBJECT (TYPE RECT) (X 0.2) (Y 0.2) (Z 0.62) (NAME BAR))
        (OBJECT (TYPE CYL) (RADIUS 0.156) (LENGTH 0.114) (NAME C))
        (LINK C BAR (OFFSET 0 0 0.46) (ANGLES 0 PI/2 0))
        (PART P BAR C)"""
    )
    part = m.part("P")
    # The overlap: a circular segment of the true circle below z = 0.31 in.
    r, h = 0.156, 0.156 - 0.15
    segment = r * r * math.acos((r - h) / r) - (r - h) * math.sqrt(2 * r * h - h * h)
    true = (0.2 * 0.2 * 0.62 + math.pi * r * r * 0.114 - segment * 0.114) * IN**3
    got = part.true_volume_exact()
    assert got is None or got == pytest.approx(true, rel=1e-9)


def test_polyhedral_volume_counts_overlaps_once():
    part = hand_part("TWO-BOXES")
    assert part.polyhedral_volume() == pytest.approx((4000 + 960 - 224) * 1e-9, rel=1e-12)
    assert part.true_volume_exact() is None
