"""Grasp sets in their local frames (thesis IV.3) and the Little Robot's tailoring (IV.5)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lama.geometry.frame import Frame
from lama.grasp.gsets import GraspKind, disc_boxes, grasp_sets, primitive_grasp_sets, side_lgsets, tailor
from lama.spatial.boxes import Box, BoxSet
from lama.spatial.intersection import Solid, distance, intersect

from tests.grasp._helpers import example_world, world_from

BLOCK = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.6) (Y 0.4) (Z 0.8) (NAME BODY))
(OBJECT (TYPE CYL) (RADIUS 0.3) (LENGTH 0.5) (NAME DRUM))
(LINK DRUM BODY (OFFSET 3 0 0))
(PART THING BODY DRUM)
(TABLE (X 24) (Y 24))
(PLACE THING (AT 0 0 0.4))
"""


def test_a_cuboid_has_twelve_lgsets_and_twelve_corner_pgsets():
    w = world_from(BLOCK)
    sets = primitive_grasp_sets(w.parts["THING"].part, "BODY")
    lg = [g for g in sets if g.kind is GraspKind.LGSET]
    corners = [g for g in sets if g.kind is GraspKind.PGSET2]
    assert len(lg) == 12 and len(corners) == 12 and len({g.name for g in sets}) == 24
    for g in corners:
        theta = g.surface.bounds().intervals[1]
        assert theta.width == pytest.approx(math.pi / 2)  # IV.3.3: restricted to pi/2


def test_a_cylinder_has_two_pgset1_one_pgset2_one_pgset3():
    w = world_from(BLOCK)
    kinds = sorted(g.kind.value for g in primitive_grasp_sets(w.parts["THING"].part, "DRUM"))
    assert kinds == ["PGSET[1]", "PGSET[1]", "PGSET[2]", "PGSET[3]"]


def test_every_frame_is_right_handed_and_the_lgset_y_is_the_fingers_z():
    w = world_from(BLOCK)
    part = w.parts["THING"].part
    for g in grasp_sets(part) + side_lgsets(part, "DRUM", np.array([0.0, 0.0, 1.0])):
        r = g.frame.rotation
        assert np.linalg.det(r) == pytest.approx(1.0)
        h = g.local_hand_frame(g.surface.bounds().centre)
        assert np.linalg.det(h.rotation) == pytest.approx(1.0)
        if g.kind is GraspKind.LGSET:
            assert np.allclose(h.axis(2), [0.0, 1.0, 0.0])  # IV.3.1: fingers' z along the LGSET's y
            assert np.allclose(h.axis(0), [0.0, 0.0, 1.0])  # the opening along its z


def _fingers_touch(world, g, params, pose):
    """Place the hand at ``params`` with the opening the width: (the fingers'
    distance to the primitive, their intersections with it)."""
    from lama.geometry.decompose import decompose
    from lama.geometry.parts import Part

    m = world.manipulator
    hand = m.hand(min(g.width, m.max_opening))
    frame = pose @ g.hand_frame(params)
    fingers = Solid.from_polyhedra("FINGERS", [(p.source, p.polyhedron.transformed(frame))
                                               for p in decompose(hand).pieces if p.source.startswith("FINGER")])
    obj = world.parts[g.part].part.object(g.primitive)
    target = Solid.from_part(Part("P", (obj,), obj.name, (obj.name,)), pose, name="P")
    return distance(fingers, target), intersect(fingers, target)


def test_the_hand_placed_at_any_grasp_grips_the_primitive():
    """Every grasp set's hand_frame puts the fingers on the gripped surfaces: with
    the opening equal to the width they touch the primitive and do not enter it."""
    w = world_from(BLOCK)
    part = w.parts["THING"].part
    pose = w.parts["THING"].pose
    rng = np.random.default_rng(7)
    sets = [g for g in grasp_sets(part) if g.width <= w.manipulator.max_opening]
    sets += list(side_lgsets(part, "DRUM", np.array([1.0, 0.0, 0.0])))
    assert {g.label for g in sets} == {"LGSET", "LGSET[2]", "LGSET[3]", "PGSET[1]", "PGSET[2]", "PGSET[3]"}
    for g in sets:
        b = g.surface.bounds()
        for _ in range(3):
            p = b.lo + rng.random(2) * (b.hi - b.lo)
            if not g.surface.contains(p):
                continue
            d, hits = _fingers_touch(w, g, p, pose)
            assert hits == () and abs(d) < 1e-6, (g.name, p, d, hits)


def test_set_operations_within_a_type_and_not_across():
    w = world_from(BLOCK)
    sets = {g.name: g for g in primitive_grasp_sets(w.parts["THING"].part, "BODY")}
    g = sets["BODY LGSET X/+Z"]
    a = g.with_ranges(BoxSet.from_box(Box.from_bounds((-1.0, -1.0), (0.0, 1.0))))
    b = g.with_ranges(BoxSet.from_box(Box.from_bounds((-0.001, -1.0), (1.0, 0.0))))
    assert a.union(b).ranges.measure() == pytest.approx(a.area() + b.area() - a.intersection(b).area())
    assert a.difference(b).area() == pytest.approx(a.area() - a.intersection(b).area())
    assert a.ranges.within(g.surface)  # with_ranges clips to the surface
    with pytest.raises(ValueError, match="one type"):
        a.union(sets["BODY LGSET Y/+Z"])


@settings(max_examples=30)
@given(st.floats(0.01, 1.0), st.integers(1, 40))
def test_disc_boxes_lie_in_the_disc_and_fill_it_as_strips_grow(radius, strips):
    d = disc_boxes(radius, strips)
    corners = np.concatenate([d.lo, d.hi, np.column_stack([d.lo[:, 0], d.hi[:, 1]]), np.column_stack([d.hi[:, 0], d.lo[:, 1]])])
    assert np.all(np.hypot(corners[:, 0], corners[:, 1]) <= radius * (1 + 1e-12))
    assert d.measure() <= math.pi * radius**2
    assert disc_boxes(radius, 64).measure() > 0.95 * math.pi * radius**2


def test_little_robot_upright_rod_offers_two_bar_lgsets_and_the_side_lgsets():
    """IV.5 / IV.8: a cuboid has two LGSETs accessible, a cylinder on its side only
    LGSET[2] and LGSET[3]; PGSET[1] needs the axis upright."""
    w = example_world("piston/rod-onto-pin.lama")
    rod = w.parts["ROD"]
    t = tailor(rod.part, rod.pose)
    names = sorted(g.name for g in t.accessible)
    assert names == ["BAR LGSET X/+Z", "BAR LGSET Y/+Z", "PIN-END-CYL LGSET[2]", "PIN-END-CYL LGSET[3]",
                     "SHAFT-END-CYL LGSET[2]", "SHAFT-END-CYL LGSET[3]"]
    refused = dict((g.name, why) for g, why in t.inaccessible)
    assert "not vertical" in refused["PIN-END-CYL PGSET[1] TOP"]
    assert len(refused) == 30


def test_upright_cylinder_offers_only_its_top_pgset1():
    w = example_world("piston/cell.lama")
    piston = w.parts["PISTON"]
    assert [g.name for g in tailor(piston.part, piston.pose).accessible] == ["BODY PGSET[1] TOP"]


def test_a_tilted_part_has_no_grasp_the_little_robot_can_reach():
    """Fig. 4.16: no axis parallel or perpendicular to the hand's z, no grasp."""
    w = example_world("piston/rod-onto-pin.lama")
    rod = w.parts["ROD"]
    tilted = Frame.from_offset_angles(rod.pose.translation, (0.3, 0.2, 0.0))
    assert tailor(rod.part, tilted).accessible == ()
    assert len(tailor(rod.part, tilted, z_rotation_only=False).accessible) == len(grasp_sets(rod.part))
