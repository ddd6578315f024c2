"""The grip a path is planned for, and a plain stand-in grip from above.

Grasp sets and their choice are the thesis's IV.4-IV.6 and live in
:mod:`lama.grasp`; a path is planned *for* a grip.  :class:`Grip` is the value
the path layer needs from one: where the hand is in the part's frame and how
far it is open (:func:`lama.paths.pick.grip_of` makes one from a grasp choice;
``lama path`` plans with that).  :func:`simple_top_grip` gives a plain one from
above, for benchmarks and for callers that want no grasp analysis: the hand
over the centre of the part's extent,
its fingers closing across its narrowest horizontal extent, the fingertips
:data:`~lama.paths.tolerances.GRIP_HEIGHT_FRACTION` of the part's height below
its top.  It is checked for collisions by the planner like any start pose; it
is not a grasp analysis (no stability, no accessibility beyond that check).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lama.errors import LamaModelError
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame
from lama.paths.errors import OutOfReach, PathPlanningError
from lama.paths.path import HandPose
from lama.paths.tolerances import GRIP_HEIGHT_FRACTION, POSE_EPS
from lama.tolerances import DIRECTION_EPS
from lama.spatial.world import World


class NoGrip(PathPlanningError):
    """The stand-in grip cannot hold the part: ``width`` is its narrowest
    horizontal extent (metres), wider than the hand opens."""

    def __init__(self, message: str, part: str, width: float, max_opening: float):
        super().__init__(message)
        self.part = part
        self.width = width
        self.max_opening = max_opening

    def evidence(self) -> dict:
        d = super().evidence()
        d.update(part=self.part, width=self.width, max_opening=self.max_opening)
        return d


@dataclass(frozen=True)
class Grip:
    """A part held in the hand: the hand's frame in the part's frame, and the opening."""

    part: str
    hand_in_part: Frame
    opening: float

    def hand_frame(self, part_pose: Frame) -> Frame:
        """Where the hand is when the part is at ``part_pose``."""
        return part_pose @ self.hand_in_part

    def hand_pose(self, part_pose: Frame) -> HandPose:
        """The hand pose for ``part_pose``; ValueError if the hand would have to tilt."""
        return HandPose.of(self.hand_frame(part_pose))

    def goal_pose(self, part_pose: Frame) -> HandPose:
        """The hand pose that puts the part at ``part_pose``, as a planning goal:
        :class:`OutOfReach` if the hand would have to tilt (the Little Robot
        turns about z only)."""
        try:
            return self.hand_pose(part_pose)
        except ValueError as e:
            raise OutOfReach(f"the goal needs the hand to tilt: {e}", None, ("rotation about a horizontal axis",)) from None


def simple_top_grip(world: World, part: str) -> Grip:
    """The stand-in grip from above (see the module notes).

    The fingers close along the part's narrowest horizontal extent among four
    directions: the table's x and y and the part's own x and y as seen from
    above.
    """
    if part not in world.parts:
        raise LamaModelError(f"expected a movable part of the cell, found {part}; parts: {', '.join(world.parts) or 'none'}")
    placed = world.parts[part]
    v = np.vstack([p.polyhedron.vertices for p in decompose(placed.part).pieces])
    v = placed.pose.apply(v)
    m = world.manipulator
    x_axis = placed.pose.axis(0)
    yaw = math.atan2(x_axis[1], x_axis[0]) if math.hypot(x_axis[0], x_axis[1]) > DIRECTION_EPS else 0.0
    best = None
    for r in (0.0, math.pi / 2.0, yaw, yaw + math.pi / 2.0):
        r = math.remainder(r, math.pi)  # the hand is the same turned by a half turn
        local = v[:, :2] @ np.array([[math.cos(r), -math.sin(r)], [math.sin(r), math.cos(r)]])
        lo, hi = local.min(axis=0), local.max(axis=0)
        width = float(hi[0] - lo[0])
        if best is None or width < best[0] - POSE_EPS:
            best = (width, r, (lo + hi) / 2.0)
    width, r, centre = best
    if width > m.max_opening:
        raise NoGrip(
            f"expected {part} to fit between the fingers from above, found it {width:.4g} m wide "
            f"at its narrowest (the hand opens {m.max_opening:.4g} m)", part, width, float(m.max_opening))
    c, sn = math.cos(r), math.sin(r)
    x, y = c * centre[0] - sn * centre[1], sn * centre[0] + c * centre[1]
    top, bottom = float(v[:, 2].max()), float(v[:, 2].min())
    z = top - min(GRIP_HEIGHT_FRACTION * (top - bottom), float(m.finger[2]))
    hand = HandPose(x, y, z, r).frame()
    return Grip(part, placed.pose.inverse() @ hand, width)


__all__ = ["Grip", "NoGrip", "simple_top_grip"]
