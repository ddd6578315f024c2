"""Contacts the manipulator's accuracy makes unavoidable near the target (IV.7.2)."""

import math

import pytest

from _paths_helpers import BLOCK_CELL, INCH, RawChecker, world_of
from lama.paths import HAND, HandPose, Path, PathScene, approach_contacts
from lama.tolerances import OVERLAP_EPS

TOL = 1.5 * OVERLAP_EPS + 1e-9


@pytest.fixture(scope="module")
def block():
    world = world_of(BLOCK_CELL).attach("CUBE", HAND)
    start = HandPose(-2 * INCH, 0.0, 0.25 * INCH, 0.0)
    scene = PathScene.of(world, start, opening=0.5 * INCH)
    return world, start, scene


def test_in_free_air_nothing_is_unavoidable(block):
    world, start, scene = block
    c = approach_contacts(scene, HandPose(-2 * INCH, 2 * INCH, 1.5 * INCH, 0.3))
    assert c.potential == () and c.ranges == () and not c.unavoidable and c.approach is None


def test_putting_the_cube_down_meets_the_table_along_z_and_on_the_way_down(block):
    world, start, scene = block
    above = start.moved(z=1.0 * INCH)
    c = approach_contacts(scene, Path((above, start)))
    acc = world.manipulator.accuracy
    assert c.solids == ("TABLE",) and c.approach == above
    (z,) = c.ranges_of("TABLE", "Z")
    assert z.lo == pytest.approx(-acc, abs=1e-12) and z.hi == pytest.approx(-OVERLAP_EPS, abs=TOL)
    assert c.ranges_of("TABLE", "X") == () and c.ranges_of("TABLE", "Y") == ()
    (down,) = c.ranges_of("TABLE", "APPROACH")
    assert down.direction == pytest.approx((0.0, 0.0, -1.0))
    assert down.lo == pytest.approx(-acc, abs=TOL) and down.hi == 0.0


def test_a_gap_smaller_than_the_accuracy_gives_a_range_that_starts_at_the_gap(block):
    world, start, scene = block
    acc = world.manipulator.accuracy
    gap = 0.002 * INCH
    # The cube's +x face 0.002 in from the post's -x face (at x = -1.84 in), the
    # fingers and wrist above the post's top (0.9 in), the cube's lower half beside it.
    goal = HandPose(-1.84 * INCH - gap - 0.25 * INCH, -1.7056 * INCH, 1.0 * INCH, 0.0)
    c = approach_contacts(scene, goal)
    assert c.solids == ("POST",)
    (x,) = c.ranges
    assert (x.mover, x.mover_label, x.solid, x.axis) == ("CUBE", "CUBE-BODY", "POST", "X")
    assert x.lo == pytest.approx(gap + OVERLAP_EPS, abs=TOL) and x.hi == pytest.approx(acc, abs=1e-12)
    # Raw coal agrees: just inside the range the cube overlaps the post, just outside not.
    raw = RawChecker(world, start.as_tuple(), ("CUBE",), 0.5 * INCH)
    assert raw.overlaps_at(goal.as_tuple()) == []
    assert {o for _, o, _ in raw.overlaps_at((goal.x + x.lo + 1e-8, goal.y, goal.z, goal.r))} == {"POST"}
    assert raw.overlaps_at((goal.x + x.lo - 1e-8, goal.y, goal.z, goal.r)) == []


def test_a_last_segment_that_turns_has_no_approach_ranges(block):
    world, start, scene = block
    above = start.moved(z=1.0 * INCH, r=math.pi / 4)
    c = approach_contacts(scene, Path((above, start)))
    assert c.approach is None and not c.ranges_of("TABLE", "APPROACH")
    assert c.ranges_of("TABLE", "Z")
