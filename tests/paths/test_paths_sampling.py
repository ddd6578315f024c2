"""Where rising fails: a part inside another (thesis IV.7.2), and failures with evidence.

"If part of the object is inserted into another object ... we cannot rely on
moving up to avoid the collision which happens when we try to move it" (IV.7.2).
The peg sits in a blind bore of the housing; lifting it is blocked by the
bore's roof, so rise-above fails and RRT-Connect takes the peg out along the
bore first.
"""

import math

import pytest

from _paths_helpers import BLOCK_CELL, HOLE_CELL, INCH, RawChecker, as_tuples, world_of
from lama.errors import LamaPlanningError
from lama.paths import (
    HAND,
    EndpointInCollision,
    HandPose,
    NoPathFound,
    OutOfReach,
    PathOptions,
    PathScene,
    RiseAboveFailed,
    plan_path,
    rise_above,
    rrt_connect,
)

#: The hand on the peg's protruding end, fingers closing across it (along y).
START = HandPose(0.85 * INCH, 0.0, 0.5 * INCH, math.pi / 2)
#: The peg put down on the table 3 in away.
GOAL = HandPose(0.85 * INCH, 3.0 * INCH, 0.125 * INCH, math.pi / 2)
OPENING = 0.25 * INCH


def hole_scene(extra: str = ""):
    world = world_of(HOLE_CELL % extra).attach("PEG", HAND)
    return world, PathScene.of(world, START, OPENING)


@pytest.fixture(scope="module")
def hole():
    world, scene = hole_scene()
    planned = plan_path(scene, START, GOAL, PathOptions(seed=1))
    return world, scene, planned


def test_rising_cannot_take_a_peg_out_of_a_bore():
    world, scene = hole_scene()
    with pytest.raises(RiseAboveFailed) as info:
        rise_above(scene, START, GOAL)
    err = info.value
    assert err.reason == "vertical"
    assert err.blocking == ("HOUSING",)
    assert err.segment.start == START and err.segment.end.z > START.z
    assert {c.mover for c in err.segment.collisions} == {"PEG"}
    assert isinstance(err, LamaPlanningError)
    ev = err.evidence()
    assert ev["kind"] == "RiseAboveFailed" and ev["blocking"] == ["HOUSING"] and ev["segment"]["collisions"]


def test_rrt_connect_takes_it_out_and_rising_does_the_rest(hole):
    world, scene, planned = hole
    assert planned.method == "rise-above+rrt-connect"
    (query,) = planned.queries
    assert query.solved and query.status == "Exact solution"
    assert query.motions_checked > 0 and "HOUSING" in query.blocking
    assert planned.failures[0].reason == "vertical"
    assert planned.path.start == START and planned.path.goal == GOAL
    assert planned.check.clear
    # The peg first leaves the bore along +x (no rise until it is out: its far
    # end must pass the housing's face at x = 0.5 in, 0.95 in behind the hand).
    w = planned.path.waypoints
    out = next(i for i, p in enumerate(w) if p.z > START.z + 0.06 * INCH)
    assert w[out - 1].x - 0.95 * INCH > 0.5 * INCH - 0.06 * INCH


def test_the_sampled_path_is_clear_to_raw_coal(hole):
    world, scene, planned = hole
    raw = RawChecker(world, START.as_tuple(), ("PEG",), OPENING)
    assert raw.overlaps_along(as_tuples(planned.path), step=0.01 * INCH, turn_step=0.005) == []


def test_sampling_is_deterministic_for_a_seed(hole):
    world, scene, planned = hole
    again = plan_path(scene, START, GOAL, PathOptions(seed=1))
    assert again.path == planned.path
    assert again.queries[0].motions_checked == planned.queries[0].motions_checked


def test_sampling_alone_goes_round_the_block():
    world = world_of(BLOCK_CELL).attach("CUBE", HAND)
    start = HandPose(-2 * INCH, 0.0, 0.25 * INCH, 0.0)
    goal = HandPose(2 * INCH, 0.0, 0.25 * INCH, 0.0)
    scene = PathScene.of(world, start, 0.5 * INCH)
    planned = plan_path(scene, start, goal, PathOptions(rise=False, seed=2))
    assert planned.method == "rrt-connect"
    assert planned.straight.blocking == ("BLOCK",)
    raw = RawChecker(world, start.as_tuple(), ("CUBE",), 0.5 * INCH)
    assert raw.overlaps_along(as_tuples(planned.path), step=0.02 * INCH, turn_step=0.01) == []


def test_a_peg_in_a_capped_bore_fails_with_its_evidence():
    # A wall 0.1 in beyond the peg's end, below the wrist: the peg cannot come
    # out of the bore at all.
    world, scene = hole_scene("(OBSTACLE CAP (TYPE RECT) (X 0.1) (Y 2) (Z 1.2) (AT 1.25 0 0.6))")
    with pytest.raises(NoPathFound) as info:
        plan_path(scene, START, GOAL, PathOptions(rrt_max_motion_checks=150))
    err = info.value
    assert err.rise is not None and err.rise.reason == "vertical" and err.rise.blocking == ("HOUSING",)
    assert [q.solved for q in err.queries] == [False, False]
    local, whole = err.queries
    assert local.box_hi[0] - local.box_lo[0] < whole.box_hi[0] - whole.box_lo[0]
    for q in err.queries:
        assert 150 <= q.motions_checked < 160 and "budget" in q.status  # the last iteration may finish
        assert set(q.blocking) <= {"HOUSING", "CAP", "TABLE"} and q.blocking
    assert {"HOUSING", "CAP"} <= set(err.blocking)
    ev = err.evidence()
    assert ev["kind"] == "NoPathFound" and len(ev["queries"]) == 2 and ev["rise"]["reason"] == "vertical"


def test_an_end_in_collision_is_refused_naming_what_it_hits():
    world, scene = hole_scene()
    inside = HandPose(0.0, 0.0, 1.0 * INCH, 0.0)  # in the housing
    with pytest.raises(EndpointInCollision) as info:
        plan_path(scene, START, inside)
    assert info.value.which == "goal" and info.value.blocking == ("HOUSING",)
    assert all(c.solid == "HOUSING" for c in info.value.collisions)


def test_an_end_out_of_reach_is_refused_naming_the_axis():
    world, scene = hole_scene()
    with pytest.raises(OutOfReach) as info:
        plan_path(scene, START, HandPose(0.0, 0.0, 7.0 * INCH, 0.0))
    assert info.value.violations == ("Z above 0.1524 m",)


def test_rrt_connect_refuses_ends_outside_its_box():
    world, scene = hole_scene()
    box = ((0.0, 0.0, 0.0), (0.01, 0.01, 0.01))
    waypoints, query = rrt_connect(scene, START, GOAL, box=box)
    assert waypoints == () and not query.solved and query.status == "start outside the query box"
