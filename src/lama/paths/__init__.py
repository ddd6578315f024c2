"""Paths for the hand and its load: collision detection and avoidance (thesis IV.7).

One module per step (STYLE: a pipeline stage a module):

- :mod:`~lama.paths.path` -- :class:`HandPose` (x, y, z and R, the Little Robot's
  axes), :class:`Path` (a frozen tuple of them, its length) and :class:`Reach`: values only.
- :mod:`~lama.paths.scene` -- :class:`PathScene`: the world split into what
  moves with the hand and what it must miss.
- :mod:`~lama.paths.segment` -- collision detection along a straight segment
  (IV.7.1): swept volumes against the cell, collisions with names and boxes.
- :mod:`~lama.paths.rise` -- the thesis's rise-above strategy, recursively (IV.7.2).
- :mod:`~lama.paths.sampling` -- RRT-Connect (OMPL) where rising fails: a part
  inside another, close-up motion (IV.7.2).
- :mod:`~lama.paths.planner` -- :class:`PathPlanner` with :class:`PathOptions`:
  straight, rise above, sample.
- :mod:`~lama.paths.approach` -- the contacts the manipulator's accuracy makes
  unavoidable near the target, with their ranges (IV.7.2, V.2.2).
- :mod:`~lama.paths.grip` -- :class:`Grip` and a stand-in grip from above.
- :mod:`~lama.paths.depart` -- the transfer's lift and set-down (IV.1): what a
  part rests on or touches, the direction that leaves it all, the lift height.
- :mod:`~lama.paths.pick` -- pick and place (IV.1.3): the grasp chosen
  (:mod:`lama.grasp`), the hand's approach to it and the part's transfer --
  lifted off its supports, carried clear, set down (the vise opening first for
  a clamped part) -- backtracking to the next grasp set when a leg cannot be planned.
- :mod:`~lama.paths.report` -- :func:`path_report` for ``lama path``.
- :mod:`~lama.paths.kernel` -- the broad phase the checks share (their coal
  shapes come from :mod:`lama.spatial.coal_adapter`).
- :mod:`~lama.paths.errors` -- failures with their evidence.
- :mod:`~lama.paths.tolerances` -- every margin, tolerance and budget.
"""

from lama.paths.approach import ApproachContacts, ContactRange, approach_contacts
from lama.paths.depart import Departure, Support, departure_direction, lift_height, plan_departure, supports
from lama.paths.errors import (
    ClampedInVise,
    EndpointInCollision,
    NoDeparture,
    NoPathFound,
    OutOfReach,
    PathPlanningError,
    RiseAboveFailed,
)
from lama.paths.grip import Grip, NoGrip, simple_top_grip
from lama.paths.path import HandPose, Path, Reach
from lama.paths.pick import (
    NoPickAndPlace,
    PartPoseInCollision,
    PickAndPlace,
    Rejected,
    TransferPlan,
    grip_of,
    hand_start,
    opened_vise,
    plan_approach,
    plan_carry,
    plan_pick_and_place,
    plan_transfer,
)
from lama.paths.planner import PathOptions, PathPlanner, PlannedPath, plan_path
from lama.paths.report import path_report
from lama.paths.rise import Leg, clearance_height, rise_above
from lama.paths.sampling import SamplingQuery, query_box, query_turn, rrt_connect, shortcut
from lama.paths.scene import HAND, PathScene
from lama.paths.segment import (
    Collision,
    PathCheck,
    SegmentCheck,
    check_path,
    check_path_in,
    check_pose,
    check_segment,
    pose_blocker,
    segment_blocker,
    segment_is_clear,
)

__all__ = [
    "HAND",
    "ApproachContacts",
    "ClampedInVise",
    "Collision",
    "ContactRange",
    "Departure",
    "EndpointInCollision",
    "Grip",
    "HandPose",
    "Leg",
    "NoDeparture",
    "NoGrip",
    "NoPathFound",
    "NoPickAndPlace",
    "PartPoseInCollision",
    "PickAndPlace",
    "Rejected",
    "OutOfReach",
    "Path",
    "PathCheck",
    "PathOptions",
    "PathPlanner",
    "PathPlanningError",
    "PathScene",
    "PlannedPath",
    "Reach",
    "RiseAboveFailed",
    "SamplingQuery",
    "SegmentCheck",
    "Support",
    "TransferPlan",
    "approach_contacts",
    "check_path",
    "check_path_in",
    "check_pose",
    "check_segment",
    "clearance_height",
    "departure_direction",
    "grip_of",
    "hand_start",
    "lift_height",
    "opened_vise",
    "path_report",
    "plan_approach",
    "plan_carry",
    "plan_departure",
    "plan_path",
    "plan_pick_and_place",
    "plan_transfer",
    "pose_blocker",
    "query_box",
    "query_turn",
    "rise_above",
    "rrt_connect",
    "segment_blocker",
    "segment_is_clear",
    "shortcut",
    "supports",
    "simple_top_grip",
]
