"""The rod onto the pin (thesis IV.8, figs. 4.20 and 4.23), as pick and place
plans it on the example cell (examples/piston/rod-onto-pin.lama).

The pin is clamped in the vise reaching through one wall of the piston (upside
down, its cavity open upward); the rod stands on the table.  The grasp is the
one the grasp sets choose for the insertion (the shaft end's LGSET[2],
tests/grasp/test_iv8.py); the hand comes down onto it (IV.1.3 (5)) and carries
the rod to the insertion start, the small end in the cavity, its hole on the
pin's axis just beside the pin's end (IV.1.3 (6)).  "The simplest path causes a
collision with the piston, a path rising above the highest point on the piston
is used instead" (fig. 4.23); "the last part of the path brings the interaction
volume of the rod in contact with that of the pin and that of the piston"
(IV.8).
"""

import json

import pytest

from _paths_helpers import INCH, RawChecker, as_tuples
from lama.paths import (
    approach_contacts,
    check_path_in,
    check_segment,
    clearance_height,
    path_report,
)
from lama.paths.pick import hand_start, plan_pick_and_place
from lama.paths.tolerances import LIFT_MARGIN, RISE_CLEARANCE
from lama.tolerances import OVERLAP_EPS
from tests.grasp._helpers import ROD_DESTINATION, ROD_INSERTION, example_world

ROD_AT_INSERTION = ROD_DESTINATION


@pytest.fixture(scope="module")
def pick():
    return plan_pick_and_place(example_world("piston/rod-onto-pin.lama"), ROD_INSERTION)


@pytest.fixture(scope="module")
def iv8(pick):
    world = example_world("piston/rod-onto-pin.lama")
    scene = pick.transfer_scene
    planned = pick.transfer
    return world, scene.world, scene, planned.path.start, planned.path.goal, planned


@pytest.fixture(scope="module")
def GRIP(pick):
    return pick.grip


def test_the_grip_is_the_chosen_grasp_on_the_shaft_end(pick):
    assert pick.choice.chosen.name == "SHAFT-END-CYL LGSET[2]" and pick.rejected == ()
    assert pick.grip.part == "ROD"
    assert pick.grip.opening == pytest.approx(0.114 * INCH)  # closed on the shaft end's faces
    assert pick.approach.path.goal.same(pick.transfer.path.start)
    assert pick.grip.hand_pose(example_world("piston/rod-onto-pin.lama").parts["ROD"].pose).same(pick.grasp_pose)
    assert pick.grip.hand_pose(ROD_AT_INSERTION).same(pick.transfer.path.goal)


def test_the_hand_comes_down_onto_the_grasp_open(pick):
    """IV.1.3 (5): from the hand's start, the straight way down would cut the rod;
    the path rises above it and comes down vertically, fingers open."""
    world = example_world("piston/rod-onto-pin.lama")
    a = pick.approach
    assert a.path.start.same(hand_start(world))
    assert "ROD" in a.straight.blocking
    w = a.path.waypoints
    assert (w[-2].x, w[-2].y) == (w[-1].x, w[-1].y) and w[-2].z > w[-1].z  # the last leg is a descent
    assert a.path.opening == pytest.approx(pick.choice.opening)
    raw = RawChecker(world, a.path.start.as_tuple(), (), a.path.opening)
    assert raw.overlaps_along(as_tuples(a.path), step=0.01 * INCH) == []


def test_the_simplest_path_hits_the_piston(iv8):
    world, held, scene, start, goal, planned = iv8
    chk = check_segment(scene, start, goal)
    assert "PISTON" in chk.blocking
    assert "ROD" in chk.movers
    assert planned.straight.blocking == chk.blocking
    piston = [c for c in chk.collisions if c.solid == "PISTON"]
    assert {c.label for c in piston} == {"BODY"}
    # The evidence boxes lie inside the piston's bounds.
    pb = scene.obstacle("PISTON").bounds()
    for c in piston:
        assert all(lo >= plo - 1e-9 for lo, plo in zip(c.box.lo, pb.lo))
        assert all(hi <= phi + 1e-9 for hi, phi in zip(c.box.hi, pb.hi))
    raw = RawChecker(held, start.as_tuple(), ("ROD",), planned.path.opening)
    assert "PISTON" in {o for _, o, _ in raw.overlaps_along([start.as_tuple(), goal.as_tuple()], step=0.02 * INCH)}


def test_rising_above_the_piston_clears_it(iv8):
    world, held, scene, start, goal, planned = iv8
    assert planned.method == "rise-above"
    w = planned.path.waypoints
    assert len(w) == 5
    # The rod stands on the table: first it is lifted straight off it (IV.1),
    # by the lift height (the margin and the accuracy: this cell declares no
    # uncertainty).
    lift = planned.legs[0]
    assert lift.method == "lift" and (w[1].x, w[1].y) == (start.x, start.y)
    assert w[1].z - start.z == pytest.approx(LIFT_MARGIN + held.manipulator.accuracy, abs=1e-12)
    up, across, down = w[1:3], w[2:4], w[3:5]
    # Rise at the start's xy, across at one height, descend at the goal's xy.
    assert (up[1].x, up[1].y) == (start.x, start.y) and up[1].z > w[1].z
    assert across[0].z == across[1].z
    assert (down[0].x, down[0].y) == (goal.x, goal.y) and w[-1] == goal
    # The height clears the top of the piston (the highest thing the straight
    # path hit) by the documented margin: the rod's lowest point is that far above.
    piston_top = scene.obstacle("PISTON").bounds().hi[2]
    margin = RISE_CLEARANCE + held.manipulator.accuracy
    assert across[0].z + scene.lowest == pytest.approx(piston_top + margin, abs=1e-12)
    assert across[0].z == pytest.approx(clearance_height(scene, ("PISTON",)), abs=1e-12)
    assert planned.check.clear
    assert [leg.method for leg in planned.legs] == ["lift"] + ["rise-above"] * 3


def test_the_rod_is_lifted_off_the_table_and_not_set_down_into_the_cavity(pick):
    """The destination pinches the bar between the cavity's walls (it is as wide
    as the cavity): no direction leaves both, so there is no set-down; the rod
    goes down into it, and the contacts there are the insertion's (IV.8)."""
    t = pick.transfer_leg
    assert t.lift is not None and t.lift.solids == ("TABLE",)
    assert t.lift.direction == pytest.approx((0.0, 0.0, 1.0))
    assert t.set_down is None and t.pinched is not None and t.pinched.reason == "trapped"
    normals = sorted(tuple(round(v, 9) + 0.0 for v in s.normal) for s in t.pinched.supports)
    assert {s.solid for s in t.pinched.supports} == {"PISTON"}
    assert normals == [(-1.0, 0.0, 0.0), (1.0, 0.0, 0.0)]


def test_the_rise_above_path_is_clear_to_raw_coal(iv8):
    world, held, scene, start, goal, planned = iv8
    raw = RawChecker(held, start.as_tuple(), ("ROD",), planned.path.opening)
    assert raw.overlaps_along(as_tuples(planned.path), step=0.01 * INCH) == []


def test_the_path_checks_clear_against_the_world(iv8):
    world, held, scene, start, goal, planned = iv8
    assert check_path_in(held, planned.path).clear
    # A rod not in the hand is an obstacle like any other: the fingers touch its
    # shaft-end's faces (touching is not colliding), and closed further they cut it.
    assert check_path_in(world, planned.path).clear
    from lama.paths import Path
    closed = Path(planned.path.waypoints, 0.1 * INCH)
    assert check_path_in(world, closed).blocking == ("ROD",)
    # (on the lift and on the rise above it: the fingers leave the rod's shaft
    # end only once the hand has risen past it)
    assert check_path_in(world, closed).blocked_segments == (0, 1)


def test_the_last_part_of_the_path_meets_the_pin_and_the_piston(iv8):
    world, held, scene, start, goal, planned = iv8
    contacts = approach_contacts(scene, planned.path)
    assert set(contacts.solids) == {"PISTON", "PISTON-PIN"}
    acc = held.manipulator.accuracy
    assert contacts.accuracy == acc
    # The bar is as wide as the cavity (0.2 in): it touches both walls, so any
    # displacement along the pin's axis (X) up to the accuracy meets the piston.
    x = sorted((r.lo, r.hi) for r in contacts.ranges_of("PISTON", "X"))
    assert len(x) == 2
    # (Contact starts once the overlap is deeper than touching, OVERLAP_EPS.)
    tol = 1.5 * OVERLAP_EPS
    assert x[0] == pytest.approx((-acc, 0.0), abs=tol)
    assert x[1] == pytest.approx((0.0, acc), abs=tol)
    assert all(r.mover_label == "BAR" and r.label == "BODY" for r in contacts.ranges_of("PISTON"))
    # Along the descent the interaction volume meets the piston from where the
    # bar enters the cavity (0.166 in above the goal, plus the accuracy).
    (enter,) = contacts.ranges_of("PISTON", "APPROACH")
    assert enter.direction == pytest.approx((0.0, 0.0, -1.0))
    assert enter.lo == pytest.approx(-(0.166 * INCH + acc), abs=tol) and enter.hi == pytest.approx(0.0, abs=1e-12)
    # The pin: the small end's face stops 0.003 in from the pin's end, coaxial
    # with it, so no single-axis displacement meets it (the pin enters the hole)
    # but the interaction volume does, and so does the descent past its end.
    assert contacts.ranges_of("PISTON-PIN", "X") == ()
    pin = [c for c in contacts.potential if c.solid == "PISTON-PIN"]
    assert pin and all(c.mover_label == "PIN-END-CYL" for c in pin)
    assert all(0.0 < c.depth <= acc + 1e-9 for c in contacts.potential)
    assert contacts.ranges_of("PISTON-PIN", "APPROACH")


def test_the_contact_ranges_are_what_raw_coal_sees(iv8):
    """Just inside a reported range the nominal rod overlaps the piston; just
    outside it, it does not (raw coal, the rod moved along X at the goal)."""
    world, held, scene, start, goal, planned = iv8
    contacts = approach_contacts(scene, planned.path)
    raw = RawChecker(held, start.as_tuple(), ("ROD",), planned.path.opening)
    for r in contacts.ranges_of("PISTON", "X"):
        inside = 0.5 * (r.lo + r.hi)
        assert "PISTON" in {o for _, o, _ in raw.overlaps_at((goal.x + inside, goal.y, goal.z, goal.r))}
    assert raw.overlaps_at(goal.as_tuple()) == []


def test_the_report_of_the_iv8_path(iv8, GRIP):
    world, held, scene, start, goal, planned = iv8
    doc, text = path_report(world, "ROD", ROD_AT_INSERTION, "INCH", grip=GRIP)
    json.dumps(doc)
    assert doc["ok"] is True and doc["unit"] == "INCH"
    assert doc["path"]["method"] == "rise-above"
    assert [round(w["z"], 3) for w in doc["path"]["waypoints"]] == [1.01, 1.115, 2.915, 2.915, 2.376]
    assert doc["path"]["lift"]["solids"] == ["TABLE"] and doc["path"]["set_down"] is None
    assert set(s["solid"] for s in doc["path"]["pinched_at_destination"]["supports"]) == {"PISTON"}
    assert "lift: 0.105 in straight up off TABLE" in text and "no set-down: the destination pinches ROD" in text
    assert doc["path"]["straight"]["clear"] is False and "PISTON" in doc["path"]["straight"]["blocking"]
    assert set(doc["unavoidable_contacts"]["solids"]) == {"PISTON", "PISTON-PIN"}
    assert "PISTON" in text and "rise-above" in text and "contacts unavoidable" in text
    # Same input, same report (the planner is deterministic).
    assert path_report(world, "ROD", ROD_AT_INSERTION, "INCH", grip=GRIP)[0]["path"]["waypoints"] == doc["path"]["waypoints"]
