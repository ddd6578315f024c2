"""The thesis's example (IV.8, figs. 4.20-4.23): grasping the rod to put it onto the
pin held in the vise with the piston on it.

The thesis's narrative, set by set, with what LAMA's exact geometry says:

- the pin end's PGSET[1] is not accessible (its axis is not upright) -- agrees;
- its LGSET[3] puts the fingers (here: the wrist) on the shaft end above -- agrees;
- its LGSET[2] is "completely accessible" at the initial position -- LAMA
  disagrees: the bar (0.2 in wide) stands over the pin end's end faces (0.16 in
  apart), so fingers on them run into it; and in any case the insertion rules
  the pin end out: at the destination the fingers meet the piston and the pin;
- the bar's two LGSETs "generate collisions between the fingers and the shaft
  end" -- the pair across the bar's y faces does; the pair across its x faces
  (0.2 in apart) passes beside the shaft end, which is only 0.114 in long along
  x.  Only the wrist meets the shaft end there, and with the project's 0.75 in
  Little Robot fingers it clears the shaft end's top for tips above 0.128 in
  below the rod's centre: that grasp survives the insertion;
- the shaft end's LGSET[2] and LGSET[3] are legal throughout, and LGSET[2] is
  chosen over LGSET[3] -- agrees, and V.2.3 agrees too: the insertion force
  turns the rod about the LGSET[3]'s grip axis, not about the LGSET[2]'s.

The bar's x faces are ruled out by the shaft end only if the hand cannot reach
the bar beneath it: fingers shorter than the shaft end's rise over the bar
(0.312 in).  The thesis's fig. 4.7, which gave the hand's sizes, is lost in the
scan, so the example cell takes that from the narrative: its fingers are
0.3 in long, and with them every choice of the thesis is reproduced (the
``thesis_hand`` fixture, the cell as written).  With the project's default
0.75 in fingers (``long_fingers``) the bar's x faces win instead (an LGSET on
a cuboid is preferred, IV.6).  Both are pinned here.
"""

from dataclasses import replace

import pytest

from lama.grasp import plan_grasp
from lama.spatial.boxes import union_all
from lama.spatial.intersection import IntersectionIndex, Solid

from tests.grasp._helpers import IN, ROD_DESTINATION, ROD_INSERTION, example_world, raw_clearance

CELL = "piston/rod-onto-pin.lama"


def _obstacles(result, stage):
    return {r.obstacle for r in result.stage(stage).rulings}


#: The project's default Little Robot fingers (lama.spatial.world.Manipulator).
LONG_FINGERS = (0.25 * IN, 0.1 * IN, 0.75 * IN)


def _world(fixture: str):
    w = example_world(CELL)
    if fixture == "long_fingers":
        w = replace(w, manipulator=replace(w.manipulator, finger=LONG_FINGERS))
    return w


@pytest.fixture(scope="module")
def long_fingers():
    return plan_grasp(_world("long_fingers"), ROD_INSERTION)


@pytest.fixture(scope="module")
def thesis_hand():
    return plan_grasp(_world("thesis_hand"), ROD_INSERTION)


def test_the_example_cell_has_the_thesis_hand():
    assert example_world(CELL).manipulator.finger == pytest.approx((0.25 * IN, 0.1 * IN, 0.3 * IN))
    assert 0.3 * IN < 2 * 0.156 * IN  # shorter than the shaft end's rise over the bar


def test_the_cell_is_the_fig_4_20_state():
    w = example_world(CELL)
    rod = w.parts["ROD"]
    assert rod.pose.axis(2) @ (0, 0, 1) == pytest.approx(1.0)  # upright, shaft end up
    assert w.parts["PISTON"].pose.axis(2) @ (0, 0, 1) == pytest.approx(-1.0)  # cavity up
    at = w.moved("ROD", ROD_DESTINATION)
    index = IntersectionIndex(Solid.from_part(p.part, p.pose, name=n) for n, p in at.placed_all().items())
    assert index.collisions() == ()  # the rod fits on the pin inside the cavity


@pytest.mark.parametrize("fixture", ["long_fingers", "thesis_hand"])
def test_pin_end_grasp_sets_are_ruled_out_by_the_insertion(fixture, request):
    grasps = request.getfixturevalue(fixture).grasps
    for name in ("PIN-END-CYL LGSET[2]", "PIN-END-CYL LGSET[3]"):
        r = grasps.result(name)
        assert not r.usable
        dest = r.stage("DESTINATION")
        assert dest.legal.measure() == 0.0  # on its own, the destination leaves nothing
        assert "PISTON" in _obstacles(r, "DESTINATION")
    assert "PISTON-PIN" in _obstacles(grasps.result("PIN-END-CYL LGSET[2]"), "DESTINATION")
    assert not grasps.result("PIN-END-CYL PGSET[1] TOP").accessible


@pytest.mark.parametrize("fixture", ["long_fingers", "thesis_hand"])
def test_bar_y_faces_are_ruled_out_by_the_fingers_on_the_shaft_end(fixture, request):
    r = request.getfixturevalue(fixture).grasps.result("BAR LGSET Y/+Z")
    init = r.stage("INITIAL")
    assert init.legal.measure() == 0.0
    by_shaft_end = [x for x in init.rulings if x.primitive == "SHAFT-END-CYL"]
    assert all(x.obstacle == "ROD" for x in by_shaft_end)
    assert any(x.volume.startswith("FINGER") for x in by_shaft_end)
    assert r.gset.surface.within(union_all([x.ruled_out for x in by_shaft_end]))  # the shaft end alone rules it out


@pytest.mark.parametrize("fixture", ["long_fingers", "thesis_hand"])
def test_shaft_end_lgsets_are_legal_throughout_and_lgset2_beats_lgset3(fixture, request):
    choice = request.getfixturevalue(fixture)
    g = choice.grasps
    for name in ("SHAFT-END-CYL LGSET[2]", "SHAFT-END-CYL LGSET[3]"):
        r = g.result(name)
        assert r.usable
        # "will not generate any contacts": the destination and the motion take nothing away
        assert r.stage("DESTINATION").legal.same_set_as(r.stage("INITIAL").legal)
        assert r.legal.same_set_as(r.stage("INITIAL").legal)
    order = [c.name for c in choice.ranking]
    assert order.index("SHAFT-END-CYL LGSET[2]") < order.index("SHAFT-END-CYL LGSET[3]")
    ranked = {c.name: c for c in choice.ranking}
    assert ranked["SHAFT-END-CYL LGSET[3]"].slip_torque > 1e-3  # the push turns it between the pads
    assert ranked["SHAFT-END-CYL LGSET[2]"].slip_torque < 1e-9
    # the mouth of the shaft-end hole leaves LGSET[2] only the cap above it (VII.2)
    assert any(x.reason == "HOLE-MOUTH" and x.primitive == "SHAFT-END-HOLE" for x in g.result("SHAFT-END-CYL LGSET[2]").rulings())


def test_thesis_hand_chooses_the_shaft_end_lgset2(thesis_hand):
    r = thesis_hand.grasps.result("BAR LGSET X/+Z")
    assert not r.usable
    assert "SHAFT-END-CYL" in {x.primitive for x in r.stage("INITIAL").rulings if x.volume == "WRIST"}
    assert thesis_hand.chosen.name == "SHAFT-END-CYL LGSET[2]"
    assert [c.name for c in thesis_hand.ranking] == ["SHAFT-END-CYL LGSET[2]", "SHAFT-END-CYL LGSET[3]"]


def test_long_fingers_choose_the_bar_x_faces_beside_the_shaft_end(long_fingers):
    r = long_fingers.grasps.result("BAR LGSET X/+Z")
    init = r.stage("INITIAL")
    lowest = min(b.intervals[1].lo for b in init.legal.boxes)
    # the wrist rises over the shaft end's top (the box of a true cylinder's
    # intersection comes from its circumscribed fine polygon: within a micrometre)
    assert lowest == pytest.approx((0.622 - 0.75) * IN, abs=2e-6)
    assert {x.primitive for x in init.rulings} == {"SHAFT-END-CYL"}
    assert {x.volume for x in init.rulings} == {"WRIST"}
    assert {"PISTON", "VISE"} <= _obstacles(r, "DESTINATION")
    assert long_fingers.chosen.name == "BAR LGSET X/+Z"
    assert [c.name for c in long_fingers.ranking][:3] == ["BAR LGSET X/+Z", "SHAFT-END-CYL LGSET[2]", "SHAFT-END-CYL LGSET[3]"]


@pytest.mark.parametrize("fixture", ["long_fingers", "thesis_hand"])
def test_chosen_grasp_is_clear_at_the_start_and_on_the_pin(fixture, request):
    """Placed independently: the hand at the chosen grasp meets nothing, on raw
    coal (holes filled, so stricter) and on LAMA's intersection (holes kept)."""
    choice = request.getfixturevalue(fixture)
    w = _world(fixture)
    hand = w.manipulator.hand(choice.opening)
    for world, frame in ((w, choice.initial_hand_frame), (w.moved("ROD", ROD_DESTINATION), ROD_DESTINATION @ choice.hand_frame)):
        index = IntersectionIndex(Solid.from_part(p.part, p.pose, name=n) for n, p in world.placed_all().items())
        assert index.query(Solid.from_part(hand, frame, name="HAND")) == ()
        clear = raw_clearance(world, hand, frame, skip=("PISTON",) if world is not w else ())
        assert min(clear.values()) > -1e-9, clear
