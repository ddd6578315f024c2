"""Pick and place like a robot (thesis IV.1, IV.7; issue 11): the transfer lifts
the part off what it rests on, carries it clear and sets it down; it never
drags it along a face; a part clamped in the vise leaves only once the vise
opens.

Every path is re-checked independently on raw coal (``_paths_helpers``): no
overlap along it, and no slide -- the part within 0.001 in of a solid at two
consecutive poses 0.01 in apart along a leg (``slides``).  The cells are in
tests/data/paths/.
"""

import json
import math
from pathlib import Path as FilePath

import numpy as np
import pytest

from _paths_helpers import INCH, RawChecker, as_tuples, slides
from lama.cli import example_path, main
from lama.constraints.placement import build_world
from lama.geometry.frame import Frame
from lama.grasp import Operation
from lama.paths import HAND, NoPickAndPlace, path_report, plan_pick_and_place
from lama.paths.errors import ClampedInVise, NoDeparture
from lama.paths.depart import departure_direction, lift_height, supports
from lama.paths.pick import opened_vise
from lama.paths.tolerances import LIFT_MARGIN
from lama.read import load

DATA = FilePath(__file__).resolve().parents[1] / "data" / "paths"
ACCURACY = 0.005 * INCH


def cell(name: str):
    model = load(DATA / name)
    return build_world(model.cell, dict(model.parts))[0]


def _checked(world, part, transfer):
    """The transfer re-checked on raw coal: no overlap, no slide."""
    held = world.attach(part, HAND)
    path = transfer.path
    raw = RawChecker(held, path.start.as_tuple(), (part,), path.opening)
    assert raw.overlaps_along(as_tuples(path), step=0.02 * INCH) == []
    assert slides(raw, as_tuples(path)) == {}
    return raw


# --- the box: from (3 0 0.5) to (4.5 3 0.5) on the table -----------------------------

BOX_GOAL = Frame.translation_only((4.5 * INCH, 3.0 * INCH, 0.5 * INCH))


@pytest.fixture(scope="module")
def box():
    world = cell("box-on-table.lama")
    return world, plan_pick_and_place(world, Operation("BOX", (BOX_GOAL,)))


def test_the_box_is_lifted_carried_and_set_down(box):
    world, pick = box
    t = pick.transfer_leg
    legs = [leg.method for leg in pick.transfer.legs]
    assert legs[0] == "lift" and legs[-1] == "set-down" and "lift" not in legs[1:-1]
    w = pick.transfer.path.waypoints
    h = LIFT_MARGIN + ACCURACY  # the box is certain
    assert (w[1].x, w[1].y, w[1].r) == (w[0].x, w[0].y, w[0].r) and w[1].z - w[0].z == pytest.approx(h)
    assert (w[-2].x, w[-2].y) == (w[-1].x, w[-1].y) and w[-2].z - w[-1].z == pytest.approx(h)
    assert t.lift.solids == ("TABLE",) and t.set_down.solids == ("TABLE",)
    assert t.lift.direction == pytest.approx((0.0, 0.0, 1.0)) and t.lift.height == pytest.approx(h)
    # the carry between them keeps the box that far off the table
    assert all(p.z >= w[0].z + h - 1e-12 for p in w[1:-1])
    _checked(world, "BOX", pick.transfer)


def test_the_old_straight_carry_is_a_slide_the_checker_sees(box):
    """The path the transfer used to take -- straight from the grasp to the goal
    at table height -- drags the box 3.354 in along the table: the no-slide
    check fails on it."""
    world, pick = box
    t = pick.transfer.path
    raw = RawChecker(world.attach("BOX", HAND), t.start.as_tuple(), ("BOX",), t.opening)
    dragged = slides(raw, [t.start.as_tuple(), t.goal.as_tuple()])
    assert set(dragged) == {"TABLE"} and dragged["TABLE"] == pytest.approx(math.hypot(1.5, 3.0) * INCH, rel=1e-3)


def test_the_report_shows_the_lift_and_the_set_down_and_no_long_slide(box):
    world, _ = box
    doc, text = path_report(world, "BOX", BOX_GOAL, "INCH")
    json.dumps(doc)
    assert doc["ok"] is True
    assert "lift: 0.105 in straight up off TABLE" in text and "set-down: 0.105 in straight down onto TABLE" in text
    assert "desired contacts at its end (the part on its support): BOX BOX-BODY on TABLE TABLE-SLAB" in text
    # the box on the table at the goal is the desired contact, within the set-down's 0.105 in
    assert doc["unavoidable_contacts"]["solids"] == [] and doc["desired_contacts"]["solids"] == ["TABLE"]
    (approach,) = [r for r in doc["desired_contacts"]["ranges"] if r["axis"] == "APPROACH"]
    assert approach["range"][0] > -0.006  # met in the last accuracy of the way down, not 3.354 in before
    assert "3.354" not in text
    assert [leg["method"] for leg in doc["path"]["legs"]][::len(doc["path"]["legs"]) - 1] == ["lift", "set-down"]


def test_the_box_is_set_down_on_a_platform():
    world = cell("box-on-table.lama")
    goal = Frame.translation_only((-3.0 * INCH, 2.0 * INCH, 1.1 * INCH))  # on the 0.6 in platform
    pick = plan_pick_and_place(world, Operation("BOX", (goal,)))
    t = pick.transfer_leg
    assert t.lift.solids == ("TABLE",) and t.set_down.solids == ("PLATFORM",)
    assert t.set_down.direction == pytest.approx((0.0, 0.0, 1.0))
    _checked(world, "BOX", pick.transfer)


# --- the piston cell (the acceptance command) -------------------------------------------------


def test_lama_path_in_the_piston_cell_lifts_and_sets_down(capsys):
    cell_file = str(example_path("piston", "cell.lama"))
    assert main(["path", cell_file, "--part", "PISTON-PIN", "--to", "3 3 0.0805", "--angles", "0 PI/2 0"]) == 0
    text = capsys.readouterr().out
    # the pin's declared 0.02 in uncertainty is in the lift height
    assert "lift: 0.125 in straight up off TABLE" in text and "set-down: 0.125 in straight down onto TABLE" in text
    assert main(["path", cell_file, "--part", "PISTON-PIN", "--to", "3 3 0.0805", "--angles", "0 PI/2 0",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    methods = [leg["method"] for leg in doc["path"]["legs"]]
    assert methods[0] == "lift" and methods[-1] == "set-down"
    model = load(cell_file)
    world = build_world(model.cell, dict(model.parts))[0]
    ws = [(w["x"] * INCH, w["y"] * INCH, w["z"] * INCH, w["r"]) for w in doc["path"]["waypoints"]]
    raw = RawChecker(world.attach("PISTON-PIN", HAND), ws[0], ("PISTON-PIN",), doc["grip"]["opening"] * INCH)
    assert raw.overlaps_along(ws, step=0.02 * INCH) == []
    assert slides(raw, ws) == {}


# --- supports other than the table, uncertainty, corners --------------------------------------


def test_a_pin_lifted_off_a_platform_clears_it_by_its_uncertainty():
    world = cell("pin-on-platform.lama")
    (s,) = supports(world, "PIN")
    assert (s.solid, s.mover_label) == ("PLATFORM", "PIN-BODY") and s.normal == pytest.approx((0.0, 0.0, 1.0))
    goal = Frame.from_offset_angles((3.0 * INCH, 2.0 * INCH, 0.15 * INCH), (0.0, math.pi / 2, 0.0))
    pick = plan_pick_and_place(world, Operation("PIN", (goal,)))
    t = pick.transfer_leg
    h = LIFT_MARGIN + ACCURACY + 0.03 * INCH  # its declared POSITION uncertainty
    assert t.lift.height == pytest.approx(h) and t.set_down.height == pytest.approx(h)
    assert t.lift.solids == ("PLATFORM",) and t.set_down.solids == ("TABLE",)
    _checked(world, "PIN", pick.transfer)


def test_a_box_against_a_wall_leaves_the_table_and_the_wall_at_once():
    world = cell("box-in-corner.lama")
    assert {s.solid for s in supports(world, "BOX")} == {"TABLE", "WALL"}
    goal = Frame.translation_only((-2.0 * INCH, 2.0 * INCH, 0.3 * INCH))
    pick = plan_pick_and_place(world, Operation("BOX", (goal,)))
    lift = pick.transfer_leg.lift
    r = 1.0 / math.sqrt(2.0)
    assert lift.direction == pytest.approx((-r, 0.0, r))  # away from the wall's face and the table's
    assert lift.distance == pytest.approx(lift.height * math.sqrt(2.0))  # clear of both by the height
    _checked(world, "BOX", pick.transfer)


def test_departure_directions():
    up, wall, back = (0.0, 0.0, 1.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    d, rate = departure_direction([up])
    assert d == pytest.approx(up) and rate == pytest.approx(1.0)
    d, rate = departure_direction([up, wall, back])  # a corner: out along the diagonal
    assert d == pytest.approx(np.ones(3) * [-1, 1, 1] / math.sqrt(3.0)) and rate == pytest.approx(1 / math.sqrt(3.0))
    assert departure_direction([up, wall, (1.0, 0.0, 0.0)]) is None  # pinched between opposed faces
    assert departure_direction([]) is None


def test_a_wedged_part_cannot_be_lifted_without_sliding():
    world = cell("wedged.lama")
    assert {s.solid for s in supports(world, "BOX")} == {"TABLE", "LEFT-WALL", "RIGHT-WALL"}
    with pytest.raises(NoPickAndPlace) as e:
        plan_pick_and_place(world, Operation("BOX", (Frame.translation_only((3 * INCH, 3 * INCH, 0.3 * INCH)),)))
    errors = [r.error for r in e.value.rejected]
    assert errors and all(isinstance(x, NoDeparture) and x.reason == "trapped" and x.kind == "LIFT" for x in errors)
    assert set(errors[0].blocking) == {"TABLE", "LEFT-WALL", "RIGHT-WALL"}
    json.dumps(e.value.evidence())


def test_the_lift_height_counts_a_tilt_toward_the_support():
    """TILT lets a corner of the pin reach below its nominal bottom: the lift
    clears the deeper of that and the declared POSITION."""
    text = (DATA / "pin-on-platform.lama").read_text().replace(
        "(UNCERTAINTY (POSITION 0.03))", "(UNCERTAINTY (POSITION 0.001) (TILT (DEGREES 5)))")
    model = __import__("lama.read", fromlist=["loads"]).loads(text, str(DATA / "tilted.lama"))
    world = build_world(model.cell, dict(model.parts))[0]
    h = lift_height(world, "PIN", (0.0, 0.0, 1.0))
    # the 1.2 in pin turned 5 degrees about its centre dips 0.6 sin 5 deg (less its radius' rise) below
    assert h > LIFT_MARGIN + ACCURACY + 0.04 * INCH


# --- the vise ------------------------------------------------------------------------------------

OFF_VISE = Frame.translation_only((4.5 * INCH, 3.0 * INCH, 0.5 * INCH))


def test_a_clamped_part_cannot_leave_the_closed_vise():
    world = cell("clamped.lama")
    with pytest.raises(ClampedInVise) as e:
        plan_pick_and_place(world, Operation("BLOCK", (OFF_VISE,)))
    err = e.value
    assert err.vise == "VISE" and err.blocking == ("VISE",) and err.part == "BLOCK"
    assert err.opening == pytest.approx(0.75 * INCH)
    assert {s.label for s in err.jaws} == {"BASE", "FIXED-JAW", "MOVING-JAW"}
    assert "VISE" in err.message and "open" in err.message
    ev = err.evidence()
    json.dumps(ev)
    assert ev["kind"] == "ClampedInVise" and ev["vise"] == "VISE"
    doc, text = path_report(world, "BLOCK", OFF_VISE, "INCH")
    assert doc["ok"] is False and doc["error"]["kind"] == "ClampedInVise"
    assert "the VISE holds BLOCK at an opening of 0.75 in" in text and "blocked by: VISE" in text


def test_with_the_vise_opening_first_the_block_is_lifted_off_its_base():
    world = cell("clamped.lama")
    pick = plan_pick_and_place(world, Operation("BLOCK", (OFF_VISE,)), open_vise=True)
    t = pick.transfer_leg
    assert t.vise_opened and t.lift.solids == ("VISE",) and {s.label for s in t.lift.supports} == {"BASE"}
    assert t.lift.direction == pytest.approx((0.0, 0.0, 1.0)) and t.set_down.solids == ("TABLE",)
    # the hand came down onto the block in the closed vise (the approach is clear there) ...
    a = pick.approach.path
    assert RawChecker(world, a.start.as_tuple(), (), a.opening).overlaps_along(as_tuples(a), step=0.02 * INCH) == []
    # ... and carries it out of the open one without touching or sliding
    opened = opened_vise(world)
    assert opened.vise.gap == pytest.approx(2.0 * INCH) and opened.parts["BLOCK"].holder is None
    _checked(opened, "BLOCK", pick.transfer)
    doc, text = path_report(world, "BLOCK", OFF_VISE, "INCH", open_vise=True)
    assert doc["ok"] and doc["path"]["vise_opened"] is True
    assert "the VISE opens first" in text and "lift: 0.105 in straight up off VISE" in text
