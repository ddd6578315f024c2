"""Collision avoidance by rising above the obstacles (thesis IV.7.2).

"Identify a cuboid that includes all the objects which give rise to the
collisions and attempt to avoid the object by going above it.  This involves
generating two intermediate points in the path.  One is at the same xy location
as the previous start point, the other is at the xy of the destination but both
have a z coordinate sufficient to clear all the objects that gave rise to the
collisions.  The path computation process is applied recursively to these new
points.  This process uses the fact that the space directly above objects is
usually clear." (IV.7.2)

:func:`rise_above` does exactly that.  The height cleared is the top of the
blocking solids plus a margin: :data:`~lama.paths.tolerances.RISE_CLEARANCE`,
the largest declared position uncertainty of the blocking solids and the
manipulator's accuracy; the hand rises until the lowest point of the hand and
its load is that far above the top.

A blocked rise or descent that also turns the hand (R) is split, beyond the
thesis, into a turn at its higher end and a straight rise or descent without
turning: the hand coming down onto a grasp turns above the clutter, where there
is room.

The thesis names the case where the heuristic fails: "If part of the object is
inserted into another object ... we cannot rely on moving up to avoid the
collision which happens when we try to move it" -- and close-up motion near the
target in general.  Here that shows as a segment that is already a straight
rise or descent and still collides; rising again would repeat it.  Such a
segment, and one that would need a height out of reach or more than
:data:`~lama.paths.tolerances.RISE_MAX_DEPTH` levels of recursion, is handed to
``fallback`` (the planner passes the sampling planner,
:mod:`lama.paths.sampling`) or, without one, raises :class:`RiseAboveFailed`
with the segment's collisions as evidence.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from lama.paths.errors import RiseAboveFailed
from lama.paths.path import HandPose
from lama.paths.scene import PathScene
from lama.paths.segment import SegmentCheck, check_segment
from lama.paths.tolerances import ANGLE_EPS, POSE_EPS, RISE_CLEARANCE, RISE_MAX_DEPTH


@dataclass(frozen=True, slots=True)
class Leg:
    """One straight segment of a planned path and how it was found.

    ``method``: ``"straight"`` (the direct segment was clear), ``"rise-above"``
    (a segment of the rise-above strategy), ``"rrt-connect"`` (a segment of a
    sampled, shortcut path) or ``"shortcut"`` (a clear segment that replaced
    several after sampling, :mod:`lama.paths.planner`).  ``depth`` is the rise-above recursion level.
    """

    start: HandPose
    end: HandPose
    method: str
    depth: int = 0


#: ``fallback(start, end, failure, depth)``: legs from ``start`` to ``end`` where
#: rising failed, or raise.
Fallback = Callable[[HandPose, HandPose, RiseAboveFailed, int], list[Leg]]


def clearance_height(scene: PathScene, blocking: tuple[str, ...], clearance: float = RISE_CLEARANCE) -> float:
    """The height of the hand's origin at which the lowest point of the hand and
    its load clears the top of every solid in ``blocking`` by the margin
    (``clearance`` + the largest declared position uncertainty among them + the
    manipulator's accuracy)."""
    top = max(scene.obstacle_top(n) for n in blocking)
    margin = clearance + max(scene.position_uncertainty(n) for n in blocking) + scene.accuracy
    return top + margin - scene.lowest


def _vertical(a: HandPose, b: HandPose) -> bool:
    return abs(a.x - b.x) <= POSE_EPS and abs(a.y - b.y) <= POSE_EPS


def rise_above(
    scene: PathScene,
    start: HandPose,
    goal: HandPose,
    clearance: float = RISE_CLEARANCE,
    max_depth: int = RISE_MAX_DEPTH,
    fallback: Fallback | None = None,
    first: SegmentCheck | None = None,
) -> list[Leg]:
    """Legs from ``start`` to ``goal`` by the rise-above strategy, applied recursively
    (IV.7.2).

    A clear segment is kept; a blocked one becomes rise (at ``start``'s xy),
    across, descend (at ``goal``'s xy) at :func:`clearance_height` of the solids
    it hit, each planned again the same way.  ``first`` is the check of the
    direct segment when the caller has it.  Raises :class:`RiseAboveFailed`
    (no ``fallback``) or whatever ``fallback`` raises.
    """
    top_z = scene.reach.hi[2]

    def plan(a: HandPose, b: HandPose, depth: int, check: SegmentCheck | None) -> list[Leg]:
        method = "straight" if depth == 0 else "rise-above"
        if a.same(b):
            return []
        chk = check if check is not None else check_segment(scene, a, b, exact_boxes=False)
        if chk.clear:
            return [Leg(a, b, method, depth)]

        def fail(reason: str, why: str, height: float | None = None) -> list[Leg]:
            err = RiseAboveFailed(
                f"cannot rise above {', '.join(chk.blocking)}: {why}", chk, reason, height
            )
            if fallback is None:
                raise err
            return fallback(a, b, err, depth)

        if _vertical(a, b):
            if abs(a.r - b.r) > ANGLE_EPS and abs(a.z - b.z) > POSE_EPS and depth < max_depth:
                # a rise or descent that also turns: turn at the higher end, where
                # there is room, and go straight up or down without turning
                high, low = (a, b) if a.z >= b.z else (b, a)
                turned = high.moved(r=low.r)
                legs: list[Leg] = []
                for p, q in ((a, turned), (turned, b)):
                    legs.extend(plan(p, q, depth + 1, None))
                return legs
            return fail("vertical", "the segment is a straight rise or descent and still collides "
                        "(a part inside another, or close-up motion near the target; thesis IV.7.2)")
        if depth >= max_depth:
            return fail("depth", f"more than {max_depth} levels of rising were needed")
        z = clearance_height(scene, chk.blocking, clearance)
        if z > top_z + POSE_EPS:
            return fail("reach", f"clearing them needs the hand at z = {z:.6g} m, above the reach ({top_z:.6g} m)", z)
        a_up = a.moved(z=max(a.z, z))
        b_up = b.moved(z=max(b.z, z))
        if a_up.same(a) and b_up.same(b):
            return fail("no-gain", f"both ends are already at or above z = {z:.6g} m", z)
        legs: list[Leg] = []
        for p, q in ((a, a_up), (a_up, b_up), (b_up, b)):
            legs.extend(plan(p, q, depth + 1, None))
        return legs

    return plan(start, goal, 0, first)


__all__ = ["Fallback", "Leg", "clearance_height", "rise_above"]
