"""``path_report`` (for ``lama path``) on the piston cell and on the cluttered cell."""

import json
import math

import pytest

from _paths_helpers import INCH, RawChecker, as_tuples, world_of
from lama.cli import example_path
from lama.constraints.placement import build_world
from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_x, rot_z
from lama.paths import HAND, PathScene, clearance_height, path_report, plan_path, simple_top_grip
from lama.read import load

#: The cluttered cell nobody tuned LAMA to, with a puck put down in a free corner.
CLUTTER_WITH_PUCK = """
(UNITS INCH)
(INCLUDE "cell.lama")
(OBJECT (TYPE CYL) (RADIUS 0.25) (LENGTH 0.3) (NAME PUCK-BODY))
(PART PUCK PUCK-BODY)
(PLACE PUCK (AT 5.3 5.3 0.15))
"""


@pytest.fixture(scope="module")
def piston():
    model = load(example_path("piston", "cell.lama"))
    return build_world(model.cell, dict(model.parts))[0]


def test_the_rod_is_carried_over_the_vise_in_the_piston_cell(piston):
    rod = piston.parts["ROD"].pose
    goal = Frame(rod.rotation, rod.translation + [-8 * INCH, -3 * INCH, 0.0])
    doc, text = path_report(piston, "ROD", goal, "INCH")
    assert json.loads(json.dumps(doc)) == doc
    assert doc["ok"] is True and doc["grip"]["given"] is False
    # The grasp is the one chosen for the move (IV.1.3 (1)-(4)), and the hand came down onto it.
    assert doc["grasp"]["type"] == "LGSET" and doc["grasp"]["grasp_set"].startswith("BAR LGSET")
    assert doc["approach"]["waypoints"][-1] == pytest.approx(doc["path"]["waypoints"][0])
    assert doc["approach"]["waypoints"][0] == pytest.approx({"x": 0.0, "y": 0.0, "z": 6.0, "r": 0.0})
    # the fingers stand open by the accuracy: coming down, they need not touch the rod
    assert doc["approach"]["unavoidable_contacts"]["accuracy"] == pytest.approx(0.005)
    assert "ROD" not in doc["approach"]["unavoidable_contacts"]["solids"]
    path = doc["path"]
    assert path["method"] == "rise-above"
    assert set(path["straight"]["blocking"]) == {"VISE"}
    ws = path["waypoints"]
    # Lifted off the table, over the vise's 2 in jaws, set down on the table.
    assert [leg["method"] for leg in path["legs"]] == ["lift", "rise-above", "rise-above", "rise-above", "set-down"]
    assert len(ws) == 6 and ws[2]["z"] == ws[3]["z"] > 2.0
    lift = 0.1 + 0.005 + 0.02  # the margin, the accuracy, the rod's declared POSITION uncertainty
    assert ws[1]["z"] - ws[0]["z"] == pytest.approx(lift) and ws[4]["z"] - ws[5]["z"] == pytest.approx(lift)
    assert path["lift"]["solids"] == ["TABLE"] and path["set_down"]["solids"] == ["TABLE"]
    assert path["lift"]["direction"] == pytest.approx([0.0, 0.0, 1.0]) and path["lift"]["height"] == pytest.approx(lift)
    assert path["length"] == pytest.approx(sum(
        math.dist((a["x"], a["y"], a["z"]), (b["x"], b["y"], b["z"])) for a, b in zip(ws, ws[1:])))
    # Set down on the table: the rod's bar meets the table under the accuracy,
    # the contact wanted (the part on its support), not an unavoidable one.
    desired = doc["desired_contacts"]
    assert desired["solids"] == ["TABLE"] and desired["accuracy"] == pytest.approx(0.005)
    z = [r for r in desired["ranges"] if r["axis"] == "Z"]
    assert z and all(r["range"][0] == pytest.approx(-0.005) and r["range"][1] < 0 for r in z)
    assert doc["unavoidable_contacts"]["solids"] == []
    assert "rise-above" in text and "VISE" in text and "lift: 0.125 in straight up off TABLE" in text
    assert "set-down: 0.125 in straight down onto TABLE" in text
    # The waypoints re-checked with raw coal, the rod in the hand.
    start = tuple(ws[0][a] * (1.0 if a == "r" else INCH) for a in "xyzr")
    held = piston.attach("ROD", HAND)
    raw = RawChecker(held, start, ("ROD",), doc["grip"]["opening"] * INCH)
    pts = [(w["x"] * INCH, w["y"] * INCH, w["z"] * INCH, w["r"]) for w in ws]
    assert raw.overlaps_along(pts, step=0.02 * INCH) == []
    # ... and the approach, the rod on the table, the fingers open.
    approach = [(w["x"] * INCH, w["y"] * INCH, w["z"] * INCH, w["r"]) for w in doc["approach"]["waypoints"]]
    raw = RawChecker(piston, approach[0], (), doc["grasp"]["opening"] * INCH)
    assert raw.overlaps_along(approach, step=0.02 * INCH) == []


def test_a_goal_in_collision_is_a_failed_report_with_evidence(piston):
    goal = Frame(piston.parts["ROD"].pose.rotation, (0.0, 0.0, 0.5 * INCH))  # in the vise's base
    doc, text = path_report(piston, "ROD", goal, "INCH")
    json.dumps(doc)
    assert doc["ok"] is False
    assert doc["error"]["kind"] == "PartPoseInCollision" and doc["error"]["stage"] == "DESTINATION"
    assert "VISE" in doc["error"]["blocking"]
    assert {i["solid"] for i in doc["error"]["intersections"]} == {"VISE"}
    assert all(i["depth"] > 0 for i in doc["error"]["intersections"])
    assert text.splitlines()[-1].startswith("blocked by: ") and "VISE" in text


def test_a_goal_that_tilts_the_part_leaves_no_grasp(piston):
    """Tilted, no grasp set's principal axis stays vertical at the goal (IV.5)."""
    rod = piston.parts["ROD"].pose
    goal = Frame(rot_x(0.3) @ rod.rotation, rod.translation + [0.0, -2 * INCH, 0.5 * INCH])
    doc, text = path_report(piston, "ROD", goal, "INCH")
    assert doc["ok"] is False and doc["error"]["kind"] == "NoPickAndPlace"
    assert "expected a legal grasp of ROD" in text


def test_an_unknown_part_is_a_user_error(piston):
    with pytest.raises(LamaModelError, match="expected a movable part of the cell, found PISTONS; parts: "):
        path_report(piston, "PISTONS", Frame.identity(), "INCH")


def test_lengths_come_back_in_the_unit_asked_for(piston):
    rod = piston.parts["ROD"].pose
    goal = Frame(rod.rotation, rod.translation + [0.0, -2 * INCH, 0.0])
    inch, _ = path_report(piston, "ROD", goal, "INCH")
    mm, text = path_report(piston, "ROD", goal, "MM")
    assert mm["path"]["length"] == pytest.approx(inch["path"]["length"] * 25.4)
    assert "lengths in mm" in text


def test_rising_over_the_cluttered_cell():
    world = world_of(CLUTTER_WITH_PUCK, "clutter")
    grip = simple_top_grip(world, "PUCK")
    start = grip.hand_pose(world.parts["PUCK"].pose)
    goal = start.moved(x=-3.75 * INCH, y=-4.0 * INCH)
    held = world.attach("PUCK", HAND)
    scene = PathScene.of(held, start, grip.opening)
    planned = plan_path(scene, start, goal)
    assert planned.method == "rise-above"
    blocking = planned.straight.blocking
    assert len(blocking) >= 3 and all(b.startswith(("BLOCK", "POST", "BRACKET")) for b in blocking)
    height = max(w.z for w in planned.path.waypoints)
    assert height >= clearance_height(scene, blocking) - 1e-12
    raw = RawChecker(held, start.as_tuple(), ("PUCK",), grip.opening)
    assert raw.overlaps_along(as_tuples(planned.path), step=0.02 * INCH) == []
    doc, _ = path_report(world, "PUCK", Frame(rot_z(0.0), (-3.75 * INCH, -4.0 * INCH, 0.15 * INCH)), "INCH")
    assert doc["ok"] and doc["path"]["waypoints"][-1]["x"] == pytest.approx(-3.75)


def test_a_part_too_wide_for_the_hand_is_a_failed_report():
    world = world_of("""
(UNITS INCH)
(OBJECT (TYPE RECT) (X 2) (Y 2) (Z 0.5) (NAME SLAB-BODY))
(PART SLAB SLAB-BODY)
(MANIPULATOR LITTLE-ROBOT)
(TABLE (X 12) (Y 12))
(PLACE SLAB (AT 0 0 0.25))
""")
    doc, text = path_report(world, "SLAB", Frame.translation_only((3 * INCH, 0.0, 0.25 * INCH)), "INCH")
    assert doc["ok"] is False and doc["error"]["kind"] == "NoPickAndPlace"
    assert "expected a legal grasp of SLAB" in text
