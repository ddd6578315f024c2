"""Collision detection along straight segments (thesis IV.7.1).

Every verdict is compared with an independent raw-coal check at many
intermediate poses (``_paths_helpers.RawChecker``).
"""

import math

import numpy as np
import pytest

from _paths_helpers import BLOCK_CELL, INCH, RawChecker, world_of
from lama.paths import HAND, HandPose, Path, PathScene, check_path, check_path_in, check_pose, check_segment, segment_is_clear


@pytest.fixture(scope="module")
def block():
    world = world_of(BLOCK_CELL).attach("CUBE", HAND)
    start = HandPose(-2 * INCH, 0.0, 0.25 * INCH, 0.0)
    scene = PathScene.of(world, start, opening=0.5 * INCH)
    return world, start, scene, RawChecker(world, start.as_tuple(), ("CUBE",), 0.5 * INCH)


def test_the_scene_holds_the_hand_and_its_load_apart_from_the_cell(block):
    world, start, scene, _ = block
    assert scene.carried == ("CUBE",)
    assert [m.name for m in scene.movers] == [HAND, "CUBE"]
    assert {s.name for s in scene.obstacles} == {"TABLE", "BLOCK", "WALL", "POST"}
    # The cube hangs 0.25 in below the hand's origin, whatever R is.
    assert scene.lowest == pytest.approx(-0.25 * INCH)


def test_a_clear_straight_path_passes(block):
    world, start, scene, raw = block
    goal = HandPose(-2 * INCH, 3 * INCH, 1.0 * INCH, 0.0)
    chk = check_segment(scene, start, goal)
    assert chk.clear and chk.exact and chk.blocking == ()
    assert raw.overlaps_along([start.as_tuple(), goal.as_tuple()]) == []
    # Touching is not colliding: the cube slides along the table top.
    slide = HandPose(-3 * INCH, 2 * INCH, 0.25 * INCH, 0.0)
    assert check_segment(scene, start, slide).clear


def test_a_path_through_the_block_is_rejected_naming_the_block(block):
    world, start, scene, raw = block
    goal = HandPose(2 * INCH, 0.0, 0.25 * INCH, 0.0)
    chk = check_segment(scene, start, goal)
    assert not chk.clear
    assert chk.blocking == ("BLOCK",)
    assert set(chk.movers) == {HAND, "CUBE"}
    block_box = scene.obstacle("BLOCK").bounds()
    for c in chk.collisions:
        assert c.solid == "BLOCK" and c.label == "BLOCK-BODY" and c.depth > 0
        # The box of the exact overlap lies in the block and on the path's way.
        assert np.all(np.array(c.box.lo) >= np.array(block_box.lo) - 1e-12)
        assert np.all(np.array(c.box.hi) <= np.array(block_box.hi) + 1e-12)
        assert c.box.lo[2] >= -1e-12 and c.box.hi[2] <= (0.25 + 1.55) * INCH + 1e-9
    hits = raw.overlaps_along([start.as_tuple(), goal.as_tuple()])
    assert {o for _, o, _ in hits} == {"BLOCK"}
    # The cube's overlap is as deep as the raw check sees at its deepest pose.
    deepest = max(d for m, o, d in hits if m == "CUBE")
    cube = max(c.depth for c in chk.collisions if c.mover == "CUBE")
    assert cube == pytest.approx(deepest, rel=0.05)


def test_a_thin_wall_between_two_clear_poses_is_found(block):
    world, start, scene, raw = block
    a = HandPose(2.4 * INCH, 0.0, 1.0 * INCH, 0.0)
    b = HandPose(3.6 * INCH, 0.0, 1.0 * INCH, 0.0)
    assert check_pose(scene, a) == () and check_pose(scene, b) == ()
    chk = check_segment(scene, a, b)
    assert chk.blocking == ("WALL",)
    assert not segment_is_clear(scene, a, b)
    assert {o for _, o, _ in raw.overlaps_along([a.as_tuple(), b.as_tuple()], step=0.005 * INCH)} == {"WALL"}


def test_a_path_checks_every_segment_against_a_world(block):
    world, start, scene, _ = block
    up = HandPose(start.x, start.y, 2.5 * INCH, 0.0)
    over = HandPose(2 * INCH, 0.0, 2.5 * INCH, math.pi / 2)
    down = HandPose(2 * INCH, 0.0, 0.25 * INCH, math.pi / 2)
    result = check_path_in(world, Path((start, up, over, down), 0.5 * INCH))
    assert result.clear and len(result.segments) == 3
    assert not result.segments[1].exact  # R turns: a conservative cover
    low = check_path_in(world, Path((start, HandPose(2 * INCH, 0.0, 1.0 * INCH, 0.0)), 0.5 * INCH))
    assert low.blocking == ("BLOCK",) and low.blocked_segments == (0,)


def test_a_pose_check_names_what_it_overlaps(block):
    world, start, scene, _ = block
    inside = HandPose(0.0, 0.0, 1.0 * INCH, 0.3)
    hits = check_pose(scene, inside)
    assert {c.solid for c in hits} == {"BLOCK"} and {c.mover for c in hits} == {HAND, "CUBE"}
    assert check_path(scene, Path((inside,))).blocking == ("BLOCK",)


def test_the_swept_check_never_misses_what_sampled_poses_hit(block):
    """Property: on seeded random segments (turning R too) near the block, every
    collision raw coal finds at some intermediate pose is reported; and a pure
    translation reported colliding really collides somewhere (the hull is exact)."""
    world, start, scene, raw = block
    rng = np.random.default_rng(7)
    missed, phantom = [], []
    for _ in range(40):
        a = HandPose(*rng.uniform([-1.6, -1.6, 0.3], [1.6, 1.6, 2.6]) * INCH, rng.uniform(-1.5, 1.5))
        b = HandPose(*rng.uniform([-1.6, -1.6, 0.3], [1.6, 1.6, 2.6]) * INCH, a.r if rng.random() < 0.5 else rng.uniform(-1.5, 1.5))
        chk = check_segment(scene, a, b, exact_boxes=False)
        hits = raw.overlaps_along([a.as_tuple(), b.as_tuple()], step=0.02 * INCH)
        if hits and chk.clear:
            missed.append((a, b, hits[:2]))
        deep = [c for c in chk.collisions if c.depth > 0.02 * INCH]
        if chk.exact and deep and not hits:
            phantom.append((a, b, deep[:2]))
    assert missed == []
    assert phantom == []


def test_a_turn_is_checked_over_the_whole_turn_not_at_its_ends(block):
    """Turning the held cube (0.5 in square) by a quarter turn from R = 0 swings
    a corner (0.354 in from the hand's axis) through 60 degrees at R = 15
    degrees; a thin post there, 0.34 in out and below the fingertips, misses the
    cube at both ends and at mid-turn (R = 45 degrees), and is hit on the way."""
    world, start, scene, raw = block
    a = HandPose(-2 * INCH, -2 * INCH, 1.0 * INCH, 0.0)
    b = HandPose(-2 * INCH, -2 * INCH, 1.0 * INCH, math.pi / 2)
    assert check_pose(scene, a) == () and check_pose(scene, b) == ()
    chk = check_segment(scene, a, b)
    assert not chk.exact and chk.blocking == ("POST",) and chk.movers == ("CUBE",)
    hits = raw.overlaps_along([a.as_tuple(), b.as_tuple()], turn_step=0.005)
    assert {(m, o) for m, o, _ in hits} == {("CUBE", "POST")}
    # Turning back hits it too; a turn that stops short of it (0.1 rad) is clear,
    # and so is the cube at mid-turn.
    assert check_segment(scene, b, a).blocking == ("POST",)
    assert check_segment(scene, a, HandPose(a.x, a.y, a.z, 0.1)).clear
    assert check_pose(scene, HandPose(a.x, a.y, a.z, math.pi / 4)) == ()
