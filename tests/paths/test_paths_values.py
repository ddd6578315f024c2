"""Hand poses, reach and paths as values (thesis IV.7)."""

import math

import pytest

from lama.geometry.frame import Frame, rot_x, rot_z
from lama.paths import HandPose, Path, Reach
from lama.spatial.world import Manipulator, Table, World
from lama.units import INCH


def test_hand_pose_round_trips_through_its_frame():
    p = HandPose(0.1, -0.2, 0.3, 0.7)
    q = HandPose.of(p.frame())
    assert q.as_tuple() == pytest.approx(p.as_tuple(), abs=1e-15)


def test_a_tilted_frame_is_not_a_hand_pose():
    with pytest.raises(ValueError, match="turned only about the vertical"):
        HandPose.of(Frame(rot_x(0.1) @ rot_z(0.2), (0.0, 0.0, 0.1)))


def test_hand_pose_rejects_non_finite_numbers():
    with pytest.raises(ValueError, match="finite"):
        HandPose(0.0, math.nan, 0.0)


def test_path_length_and_turn():
    path = Path((HandPose(0, 0, 0, 0), HandPose(3, 4, 0, 0.5), HandPose(3, 4, 2, -0.5)))
    assert path.length() == pytest.approx(7.0)
    assert path.turn() == pytest.approx(1.5)
    assert path.start == HandPose(0, 0, 0, 0) and path.goal == HandPose(3, 4, 2, -0.5)
    assert len(list(path.segments())) == 2


def test_a_path_needs_a_waypoint_and_is_frozen():
    with pytest.raises(ValueError, match="at least one waypoint"):
        Path(())
    path = Path((HandPose(0, 0, 0),))
    with pytest.raises(Exception):
        path.waypoints = ()  # type: ignore[misc]
    assert path.length() == 0.0


def test_simplified_drops_repeats_and_straight_runs_but_keeps_turns():
    a, b, c = HandPose(0, 0, 0), HandPose(1, 0, 0), HandPose(2, 0, 0)
    assert Path((a, a, b, c)).simplified().waypoints == (a, c)
    turned = HandPose(2, 0, 0, 0.3)
    assert Path((a, b, turned)).simplified().waypoints == (a, b, turned)
    bend = HandPose(1, 1, 0)
    assert Path((a, b, bend)).simplified().waypoints == (a, b, bend)
    back = HandPose(0.5, 0, 0)
    assert Path((a, b, back)).simplified().waypoints == (a, b, back)


def test_reach_names_each_axis_out_of_range():
    world = World(Manipulator(reach=((-0.1, -0.1, 0.0), (0.1, 0.1, 0.2))), Table(), None, {}, {})
    reach = Reach.of(world)
    assert reach.contains(HandPose(0, 0, 0.1))
    assert reach.violations(HandPose(0.2, 0, 0.3, 4.0)) == ("X above 0.1 m", "Z above 0.2 m", "R above 3.14159 rad")


def test_reach_defaults_to_the_table_and_twelve_inches():
    world = World(Manipulator(), Table(x=10 * INCH, y=8 * INCH), None, {}, {})
    reach = Reach.of(world)
    assert reach.lo == pytest.approx((-5 * INCH, -4 * INCH, 0.0))
    assert reach.hi == pytest.approx((5 * INCH, 4 * INCH, 12 * INCH))
