"""Why a path could not be found, as data (STYLE: failure that carries its reasons).

Every failure is a :class:`PathPlanningError` (a
:class:`lama.errors.LamaPlanningError`) and carries its evidence: which poses,
which volumes blocked them (solid names and the collisions with their boxes),
which queries were tried and how each ended.  A planner above (grasp choice,
the Assembly Planner) backtracks on these facts; :meth:`PathPlanningError.evidence`
gives them as a JSON-ready dict.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lama.errors import LamaPlanningError

if TYPE_CHECKING:  # pragma: no cover
    from lama.paths.path import HandPose
    from lama.paths.sampling import SamplingQuery
    from lama.paths.segment import Collision, SegmentCheck


def _pose(p) -> list[float]:
    return [p.x, p.y, p.z, p.r]


class PathPlanningError(LamaPlanningError):
    """No path: the root of the path layer's failures."""

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message

    @property
    def blocking(self) -> tuple[str, ...]:
        """The names of the solids that blocked (none known here)."""
        return ()

    def evidence(self) -> dict:
        """The facts behind the failure, JSON-ready (metres, radians)."""
        return {"kind": type(self).__name__, "message": self.message, "blocking": list(self.blocking)}


class EndpointInCollision(PathPlanningError):
    """The start or the goal pose itself collides: no path can begin or end there.

    ``which`` is ``"start"`` or ``"goal"``; ``collisions`` the hand's and load's
    collisions at that pose.
    """

    def __init__(self, message: str, which: str, pose: "HandPose", collisions: tuple["Collision", ...]):
        super().__init__(message)
        self.which = which
        self.pose = pose
        self.collisions = tuple(collisions)

    @property
    def blocking(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(c.solid for c in self.collisions))

    def evidence(self) -> dict:
        d = super().evidence()
        d.update(which=self.which, pose=_pose(self.pose), collisions=[c.to_dict() for c in self.collisions])
        return d


class OutOfReach(PathPlanningError):
    """A pose the manipulator cannot take: ``violations`` names each axis
    (``"Z above 0.3048 m"``, or the rotation the Little Robot lacks)."""

    def __init__(self, message: str, pose: "HandPose | None", violations: tuple[str, ...]):
        super().__init__(message)
        self.pose = pose
        self.violations = tuple(violations)

    def evidence(self) -> dict:
        d = super().evidence()
        d.update(pose=None if self.pose is None else _pose(self.pose), violations=list(self.violations))
        return d


class RiseAboveFailed(PathPlanningError):
    """The rise-above strategy (IV.7.2) cannot clear a segment.

    ``segment`` is the :class:`~lama.paths.segment.SegmentCheck` of the segment
    that rising could not fix (its collisions name the blocking volumes and
    where they were hit); ``reason`` says why: ``"vertical"`` (the segment is
    already a straight rise or descent and still collides -- a part inside
    another, IV.7.2), ``"reach"`` (the height needed is out of reach),
    ``"depth"`` (too many levels of recursion), ``"no-gain"`` (both ends
    already clear the obstacles' top and the segment still collides) or
    ``"off"`` (the planner's options switched rising off).
    """

    def __init__(self, message: str, segment: "SegmentCheck", reason: str, height: float | None = None):
        super().__init__(message)
        self.segment = segment
        self.reason = reason
        self.height = height

    @property
    def blocking(self) -> tuple[str, ...]:
        return self.segment.blocking

    def evidence(self) -> dict:
        d = super().evidence()
        d.update(reason=self.reason, height=self.height, segment=self.segment.to_dict())
        return d


class NoPathFound(PathPlanningError):
    """Neither rise-above nor the sampling planner found a path.

    ``rise`` is the rise-above failure that sent the problem to the sampler;
    ``queries`` every RRT-Connect query tried (its box, how it ended, how many
    states and motions it checked and which solids rejected them).
    """

    def __init__(self, message: str, rise: RiseAboveFailed | None, queries: tuple["SamplingQuery", ...]):
        super().__init__(message)
        self.rise = rise
        self.queries = tuple(queries)

    @property
    def blocking(self) -> tuple[str, ...]:
        names: dict[str, None] = {}
        if self.rise is not None:
            names.update(dict.fromkeys(self.rise.blocking))
        for q in self.queries:
            names.update(dict.fromkeys(q.blocking))
        return tuple(names)

    def evidence(self) -> dict:
        d = super().evidence()
        d.update(
            rise=None if self.rise is None else self.rise.evidence(),
            queries=[q.to_dict() for q in self.queries],
        )
        return d


class NoDeparture(PathPlanningError):
    """A lift off the part's supports, or a set-down onto them, cannot be made
    (thesis IV.1: the transfer lifts the part, moves it and puts it down;
    :mod:`lama.paths.depart`).

    ``kind``: ``LIFT`` or ``SET-DOWN``; ``supports``: the contacts the part
    has there, each with its normal; ``reason``: ``"trapped"`` (no direction
    leaves every face it touches: it could only slide), ``"reach"`` (the pose
    clear of the supports is out of reach) or ``"blocked"`` (``segment``, the
    leg's check, names what is in the way).
    """

    def __init__(self, message: str, kind: str, part: str, supports: tuple[object, ...], reason: str,
                 segment: "SegmentCheck | None" = None):
        super().__init__(message)
        self.kind = kind
        self.part = part
        self.supports = tuple(supports)
        self.reason = reason
        self.segment = segment

    @property
    def blocking(self) -> tuple[str, ...]:
        if self.segment is not None:
            return self.segment.blocking
        return tuple(dict.fromkeys(s.solid for s in self.supports))

    def evidence(self) -> dict:
        d = super().evidence()
        d.update(leg=self.kind, part=self.part, reason=self.reason,
                 supports=[s.to_dict() for s in self.supports],
                 segment=None if self.segment is None else self.segment.to_dict())
        return d


class ClampedInVise(PathPlanningError):
    """The part is clamped in the vise (CLAMPED-BY VISE) and its removal was
    planned without the vise opening first: it cannot leave closed jaws.

    ``vise``: the vise's name; ``opening``: the gap between its jaws (metres);
    ``jaws``: the part's contacts with the vise (its jaws and base), each with
    its normal.  Plan the removal with the vise opening first
    (:func:`lama.paths.pick.plan_pick_and_place`'s ``open_vise``).
    """

    def __init__(self, message: str, part: str, vise: str, opening: float, jaws: tuple[object, ...]):
        super().__init__(message)
        self.part = part
        self.vise = vise
        self.opening = float(opening)
        self.jaws = tuple(jaws)

    @property
    def blocking(self) -> tuple[str, ...]:
        return (self.vise,)

    def evidence(self) -> dict:
        d = super().evidence()
        d.update(part=self.part, vise=self.vise, opening=self.opening, jaws=[s.to_dict() for s in self.jaws])
        return d


__all__ = ["ClampedInVise", "EndpointInCollision", "NoDeparture", "NoPathFound", "OutOfReach", "PathPlanningError",
           "RiseAboveFailed"]
