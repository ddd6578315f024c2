"""Pick and place (thesis IV.1.3) on a cell nobody tuned it to: a block hemmed in
on three sides, carried out of its corner to the open table.

Everything LAMA plans is re-checked independently: the hand at the chosen grasp
and along both legs with raw coal on the convex pieces (``RawChecker``, sharing
no code with ``lama.paths``), at 0.01 in steps.
"""

import json

import numpy as np
import pytest

from _paths_helpers import INCH, RawChecker, as_tuples, world_of
from lama.geometry.frame import Frame
from lama.grasp import Operation
from lama.paths import HAND, HandPose, NoPickAndPlace, PartPoseInCollision, hand_start, plan_pick_and_place
from tests.grasp.test_prune import HEMMED

#: Out of the corner, onto the open table 3 in away (turned a quarter turn).
GOAL = Frame.from_offset_angles((3.0 * INCH, -1.0 * INCH, 0.4 * INCH), (0.0, 0.0, 1.5707963267948966))


@pytest.fixture(scope="module")
def hemmed():
    return world_of(HEMMED)


@pytest.fixture(scope="module")
def pick(hemmed):
    return plan_pick_and_place(hemmed, Operation("BLOCK", (GOAL,), name="MOVE BLOCK"))


def test_the_grasp_is_the_reachable_one(pick):
    # only the x faces from above between the side walls remain (tests/grasp/test_prune.py)
    assert pick.choice.chosen.name == "BLOCK-BODY LGSET X/+Z"
    assert pick.rejected == ()


def test_the_hand_reaches_the_grasp_without_touching_anything(pick, hemmed):
    a = pick.approach
    assert a.path.start.same(hand_start(hemmed))
    assert a.path.goal.same(HandPose.of(pick.choice.initial_hand_frame))
    # It comes down between the side walls from above (the hand starts over the
    # table's centre, where the block is: straight down is clear).
    w = a.path.waypoints
    drift = ((w[-2].x - w[-1].x) ** 2 + (w[-2].y - w[-1].y) ** 2) ** 0.5
    assert w[-2].z - w[-1].z > 1.2 * INCH and drift < 0.01 * INCH
    raw = RawChecker(hemmed, w[0].as_tuple(), (), a.path.opening)
    assert raw.overlaps_along(as_tuples(a.path), step=0.01 * INCH) == []
    # The fingers stand open around the block at the grasp.
    assert a.path.opening == pytest.approx(pick.choice.opening)
    assert a.path.opening > 0.8 * INCH


def test_the_block_is_carried_out_without_touching_anything(pick, hemmed):
    t = pick.transfer
    assert t.path.start.same(pick.grasp_pose)
    assert t.path.goal.same(pick.grip.hand_pose(GOAL))
    held = hemmed.attach("BLOCK", HAND)
    raw = RawChecker(held, t.path.start.as_tuple(), ("BLOCK",), t.path.opening)
    assert raw.overlaps_along(as_tuples(t.path), step=0.01 * INCH) == []
    # Straight out would drag it through a wall; it rises above them.
    assert t.method == "rise-above" and set(t.straight.blocking) & {"LEFT-WALL", "RIGHT-WALL", "BACK-WALL"}
    assert max(p.z for p in t.path.waypoints) > 1.2 * INCH


def test_a_hand_that_cannot_start_gives_up_every_grasp_with_its_evidence(hemmed):
    inside = HandPose(-0.85 * INCH, 0.05 * INCH, 0.2 * INCH, 0.0)  # the wrist in the left wall
    with pytest.raises(NoPickAndPlace) as e:
        plan_pick_and_place(hemmed, Operation("BLOCK", (GOAL,)), start=inside)
    err = e.value
    assert [r.grasp_set for r in err.rejected] == ["BLOCK-BODY LGSET X/+Z"]  # the one legal set, tried
    assert {r.leg for r in err.rejected} == {"APPROACH"}
    assert err.rejected[0].error.which == "start"
    assert "LEFT-WALL" in err.blocking
    json.dumps(err.evidence())


def test_a_destination_inside_a_wall_is_refused_before_any_grasp(hemmed):
    into = Frame.translation_only((-0.6 * INCH, 0.0, 0.4 * INCH))
    with pytest.raises(PartPoseInCollision) as e:
        plan_pick_and_place(hemmed, Operation("BLOCK", (into,)))
    assert e.value.stage == "DESTINATION" and e.value.blocking == ("LEFT-WALL",)
    assert all(i.depth > 0 for i in e.value.intersections)


# --- the cell's declared uncertainty (IV.2) -----------------------------------------------

OPEN = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.8) (Y 0.8) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(OBJECT (TYPE RECT) (X 0.3) (Y 0.3) (Z 1.0) (NAME CRATE-BODY))
(PART CRATE CRATE-BODY)
(MANIPULATOR LITTLE-ROBOT (REACH (-12 -12 0) (12 12 12)))
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT 0 0 0.4))
"""


def _crate(y: float, position: float) -> str:
    u = f" (UNCERTAINTY (POSITION {position}))" if position else ""
    return OPEN + f"(PLACE CRATE (AT 1.5 {y} 0.5){u})\n"


def test_the_transfer_keeps_clear_of_an_uncertain_neighbour():
    """The crate stands 0.045 in beside the straight way: nominally the block goes
    straight, but the crate may be 0.25 in nearer, so it rises over it."""
    along = Operation("BLOCK", (Frame.translation_only((3.0 * INCH, 0.0, 0.4 * INCH)),))
    certain = plan_pick_and_place(world_of(_crate(0.85, 0.0)), along)
    assert certain.transfer.method == "straight"
    world = world_of(_crate(0.85, 0.25))
    pick = plan_pick_and_place(world, along)
    leg = pick.transfer_leg
    assert leg.avoids_uncertainty and leg.possible_contacts == ()
    assert pick.transfer.method == "rise-above" and "CRATE" in pick.transfer.straight.blocking
    # Wherever the crate really is, the path misses it (raw coal, sampled crates).
    held = world.attach("BLOCK", HAND)
    for seed in range(8):
        drawn = held.sampled(np.random.default_rng(seed))
        raw = RawChecker(drawn, pick.transfer.path.start.as_tuple(), ("BLOCK",), pick.transfer.path.opening)
        assert raw.overlaps_along(as_tuples(pick.transfer.path), step=0.02 * INCH) == []


def test_a_goal_within_an_uncertain_neighbour_reports_the_possible_contact():
    """Put down 0.2 in from a crate that may be 0.25 in nearer: the contact cannot
    always be avoided; the path is planned on the nominal cell and says so."""
    world = world_of(_crate(0.75, 0.25))
    pick = plan_pick_and_place(world, Operation("BLOCK", (Frame.translation_only((1.5 * INCH, 0.0, 0.4 * INCH)),)))
    leg = pick.transfer_leg
    assert not leg.avoids_uncertainty
    assert {(c.mover, c.solid) for c in leg.possible_contacts} >= {("BLOCK", "CRATE")}
    assert pick.transfer.check.clear  # nominally clear
    d = leg.to_dict("INCH")
    assert d["avoids_uncertainty"] is False and d["possible_contacts"]
    json.dumps(d)


def test_a_part_already_in_the_hand_is_carried_as_the_cell_holds_it():
    """The Inoue cell starts with the pin in the hand (HELD-BY HAND, MANIPULATOR
    START): no grasp is chosen; the path keeps the grip the cell gives."""
    from lama.paths import path_report
    from lama.paths.pick import held_grip
    from tests.grasp._helpers import example_world

    world = example_world("inoue/cell.lama")
    grip = held_grip(world, "PIN")
    assert grip.opening == pytest.approx(0.161 * INCH)
    assert grip.hand_pose(world.parts["PIN"].pose).same(hand_start(world))
    with pytest.raises(Exception, match="already in the hand"):
        plan_pick_and_place(world, Operation("PIN", (world.parts["PIN"].pose,)))
    goal = Frame.from_offset_angles((-2.0 * INCH, 2.0 * INCH, 0.3 * INCH), (0.0, 1.5707963267948966, 0.0))
    doc, text = path_report(world, "PIN", goal, "INCH")
    assert doc["ok"] and doc["grip"]["held"] is True and "grasp" not in doc
    assert doc["path"]["waypoints"][0] == pytest.approx({"x": -0.85, "y": 0.0, "z": 1.4, "r": 1.5707963267948966})
    assert "in the hand (HELD-BY HAND)" in text
    # lowered onto the table with this grip, the fingertips would go below it
    doc, _ = path_report(world, "PIN", Frame.from_offset_angles((-2.0 * INCH, 2.0 * INCH, 0.0805 * INCH),
                                                                 (0.0, 1.5707963267948966, 0.0)), "INCH")
    assert doc["ok"] is False and doc["error"]["kind"] == "OutOfReach"


# --- cells nobody tuned it to: random clutter ----------------------------------------------


def _random_cell(rng) -> tuple[str, Frame]:
    """A block on the table among random boxes, four of them close around it (none
    on it or on the goal)."""
    lines = [OPEN.replace("(PLACE BLOCK (AT 0 0 0.4))\n", "")]
    goal = np.array([rng.uniform(2.0, 4.0), rng.uniform(-3.0, 3.0)])
    placed, boxes = 0, []
    while placed < 10:
        near = placed < 4
        c = np.round(rng.uniform(-1.3, 1.3, 2) if near else rng.uniform(-4.5, 4.5, 2), 3)
        size = np.round(rng.uniform(0.2, 1.0, 2), 3)
        h = round(float(rng.uniform(0.3, 2.5)), 3)
        if np.all(np.abs(c) < size / 2 + 0.41) or np.all(np.abs(c - goal) < size / 2 + 0.6):
            continue  # it would stand on the block or on the goal
        if any(np.all(np.abs(c - c2) < (size + s2) / 2 + 0.01) for c2, s2 in boxes):
            continue  # or on another box
        boxes.append((c, size))
        lines.append(f"(OBSTACLE BOX-{placed} (TYPE RECT) (X {size[0]}) (Y {size[1]}) (Z {h}) "
                     f"(AT {c[0]} {c[1]} {h / 2}))")
        placed += 1
    lines.append("(PLACE BLOCK (AT 0 0 0.4))")
    return "\n".join(lines) + "\n", Frame.translation_only((goal[0] * INCH, goal[1] * INCH, 0.4 * INCH))


@pytest.mark.parametrize("seed", range(6))
def test_pick_and_place_among_random_boxes_is_clear_on_raw_coal(seed):
    text, goal = _random_cell(np.random.default_rng(seed))
    world = world_of(text)
    # every one of these cells leaves the block a grasp the hand can reach and carry
    pick = plan_pick_and_place(world, Operation("BLOCK", (goal,)))
    a = pick.approach.path
    raw = RawChecker(world, a.start.as_tuple(), (), a.opening)
    assert raw.overlaps_along(as_tuples(a), step=0.02 * INCH) == []
    t = pick.transfer.path
    held = world.attach("BLOCK", HAND)
    raw = RawChecker(held, t.start.as_tuple(), ("BLOCK",), t.opening)
    assert raw.overlaps_along(as_tuples(t), step=0.02 * INCH) == []
    assert t.goal.same(pick.grip.hand_pose(goal))


def test_a_hand_that_must_turn_among_boxes_turns_above_them_then_comes_down():
    """Random cell 3: the grasp needs the hand turned a quarter turn; turning on the
    way down would sweep the wrist into a box beside the part, so rise-above
    turns at the start's height and descends straight (no sampling needed)."""
    text, goal = _random_cell(np.random.default_rng(3))
    world = world_of(text)
    pick = plan_pick_and_place(world, Operation("BLOCK", (goal,)))
    a = pick.approach
    assert a.method == "rise-above" and not a.straight.clear
    w = a.path.waypoints
    assert abs(w[-1].r - w[0].r) > 1.0
    assert w[-2].r == pytest.approx(w[-1].r) and (w[-2].x, w[-2].y) == pytest.approx((w[-1].x, w[-1].y))
    assert w[-2].z > w[-1].z  # the last leg: straight down, already turned
    raw = RawChecker(world, w[0].as_tuple(), (), a.path.opening)
    assert raw.overlaps_along(as_tuples(a.path), step=0.02 * INCH) == []
