"""Choosing a grasp (thesis IV.6): preference, area, distance to the centre of
gravity, slip torque; robust ranges; the failure with its evidence."""

import math

import numpy as np
import pytest

from lama.grasp import NoLegalGrasp, Operation, Reaction, centre_of_mass, plan_grasp
from lama.grasp.choose import erode
from lama.spatial.boxes import Box, BoxSet

from tests.grasp._helpers import IN, example_world, world_from

PARTS = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.6) (Y 0.6) (Z 0.6) (NAME CUBE))
(OBJECT (TYPE CYL) (RADIUS 0.3) (LENGTH 0.8) (NAME DRUM))
(PART BOX CUBE)
(PART ROLLER DRUM)
(MANIPULATOR LITTLE-ROBOT)
(TABLE (X 24) (Y 24))
"""


def test_preference_puts_a_cuboid_lgset_before_a_cylinder_on_its_side():
    w = world_from(PARTS + "(PLACE BOX (AT 0 0 0.3))\n(PLACE ROLLER (AT 5 0 0.3) (ANGLES 0 PI/2 0))\n")
    assert plan_grasp(w, Operation("BOX")).chosen.label == "LGSET"
    roller = plan_grasp(w, Operation("ROLLER"))
    assert roller.chosen.label == "LGSET[2]"  # its end faces before its side (IV.6, IV.8)
    assert [c.label for c in roller.ranking] == ["LGSET[2]", "LGSET[3]"]


def test_larger_legal_area_wins_within_a_preference():
    """IV.6 (2): a low step 0.1 in off the +x face leaves the x faces' fingers only
    the top quarter; the y faces stay whole, four times the area: chosen.  Areas
    within AREA_TIE_RATIO of each other tie (then the distance decides)."""
    w = world_from(PARTS + "(PLACE BOX (AT 0 0 0.3))\n"
                   "(OBSTACLE STEP (TYPE RECT) (X 0.1) (Y 0.6) (Z 0.45) (AT 0.45 0 0.225))\n")
    choice = plan_grasp(w, Operation("BOX"))
    areas = {c.name: c.area for c in choice.ranking}
    assert areas["CUBE LGSET Y/+Z"] == pytest.approx((0.6 * 0.6) * IN**2)
    assert areas["CUBE LGSET X/+Z"] == pytest.approx((0.6 * 0.15) * IN**2)
    assert choice.chosen.name == "CUBE LGSET Y/+Z"
    assert [c.area_bucket for c in choice.ranking] == [0, 2]


@pytest.mark.parametrize("force, expected", [((3.0, 0.0, 0.0), "CUBE LGSET X/+Z"), ((0.0, 3.0, 0.0), "CUBE LGSET Y/+Z")])
def test_slip_torque_decides_between_equal_grasps(force, expected):
    """V.2.3: a push at the cube's foot turns it about the grip axis of the pair not
    squeezing along the push; the other pair is chosen."""
    w = world_from(PARTS + "(PLACE BOX (AT 0 0 0.3))\n")
    op = Operation("BOX", reactions=(Reaction((0.0, 0.0, -0.3 * IN), force),))
    choice = plan_grasp(w, op)
    assert choice.chosen.name == expected
    torque = {c.name: c.slip_torque for c in choice.ranking}
    assert min(torque.values()) == pytest.approx(0.0, abs=1e-12) and max(torque.values()) > 1e-3


def test_chosen_grip_is_nearest_the_centre_of_gravity():
    w = world_from(PARTS + "(PLACE BOX (AT 0 0 0.3))\n")
    choice = plan_grasp(w, Operation("BOX"))
    # fingers 0.75 in long on a 0.6 in cube: the contact is tip to top, centred at
    # the centre when the tips are at the bottom; the robust range keeps the
    # accuracy (0.005 in) off the table.
    assert choice.chosen.params[1] == pytest.approx(-0.295 * IN)
    assert choice.chosen.distance == pytest.approx(0.0025 * IN)
    assert choice.chosen.robust


def test_no_legal_grasp_carries_every_grasp_sets_evidence():
    w = world_from(PARTS + "(PLACE BOX (AT 0 0 0.3))\n"
                   "(OBSTACLE LID (TYPE RECT) (X 3) (Y 3) (Z 0.2) (AT 0 0 0.7))\n")
    with pytest.raises(NoLegalGrasp) as e:
        plan_grasp(w, Operation("BOX"))
    evidence = {r.gset.name: {x.obstacle for x in r.rulings()} for r in e.value.results if r.accessible}
    assert evidence == {"CUBE LGSET X/+Z": {"LID"}, "CUBE LGSET Y/+Z": {"LID"}}
    assert "ruled out" in str(e.value)


def test_erode_keeps_the_grasps_with_room_for_the_positioning_error():
    s = BoxSet.of([Box.from_bounds((0.0, 0.0), (1.0, 1.0)), Box.from_bounds((1.0, 0.0), (3.0, 0.1))], dim=2)
    e = erode(s, np.array([0.1, 0.1]))
    assert e.same_set_as(BoxSet.from_box(Box.from_bounds((0.1, 0.1), (0.9, 0.9))))
    # a periodic angle: the range running off one end continues at the other
    ring = BoxSet.of([Box.from_bounds((0.0, 0.0), (0.5, 1.0)), Box.from_bounds((math.pi - 0.5, 0.0), (math.pi, 1.0))], dim=2)
    wrapped = erode(ring, np.array([0.1, 0.1]), angle_axis=0, wrap=math.pi)
    assert wrapped.contains((0.0, 0.5)) and not erode(ring, np.array([0.1, 0.1])).contains((0.0, 0.5))


def test_centre_of_mass_of_the_rod_weighs_its_holes():
    rod = example_world("piston/cell.lama").parts["ROD"].part
    c = centre_of_mass(rod)
    bar = 0.2 * 0.2 * 0.62
    octagon = 8.0 * math.tan(math.pi / 8.0)  # a bore is its circumscribed octagon (LANGUAGE.md 3)
    big = (math.pi * 0.156**2 - octagon * 0.089**2) * 0.114
    small = (math.pi * 0.134**2 - octagon * 0.081**2) * 0.16
    z = (big * 0.466 - small * 0.444) / (bar + big + small)
    assert c == pytest.approx(np.array([0.0, 0.0, z]) * IN, abs=1e-5 * IN)
