"""The path planner: straight if clear, rise above if not, sample where rising fails
(thesis IV.7).

:class:`PathPlanner` (a scene and a :class:`PathOptions`) has one method,
:meth:`PathPlanner.plan`:

1. Both ends must be in reach and free of collision (:class:`OutOfReach`,
   :class:`EndpointInCollision`, with the collisions).
2. The straight segment is checked (IV.7.1); when clear it is the path.
3. Otherwise the rise-above strategy (IV.7.2, :func:`lama.paths.rise.rise_above`)
   rebuilds it recursively.  Each sub-segment rising cannot fix (a part inside
   another, close-up motion near the target) goes to RRT-Connect
   (:func:`lama.paths.sampling.rrt_connect`): first in a box local to the
   sub-problem, then, if that fails, in the whole reach.  If both fail,
   :class:`NoPathFound` carries the rise-above failure (the segment and what
   blocked it) and every query (its box, its status, its counts, which solids
   rejected it).
4. Once sampling has had a part, the whole path is shortcut
   (:func:`lama.paths.sampling.shortcut`): a sampled stretch ends where its
   sub-problem ended (above the start, say), not where the rest of the path
   would have it.  Without sampling the rise-above path is kept as the thesis
   builds it.
5. The whole path is checked once more, segment by segment, before it is
   returned with the straight segment's check (the evidence that avoidance was
   needed) and the queries run.

Every knob, and the seed, is in :class:`PathOptions`.  Each sampling query gets
its own seed, drawn from the options' seed in the order the queries are made,
so a plan is a function of the scene, the ends and the options.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lama.errors import LamaInternalError
from lama.paths.errors import EndpointInCollision, NoPathFound, OutOfReach, RiseAboveFailed
from lama.paths.path import HandPose, Path
from lama.paths.rise import Leg, rise_above
from lama.paths.sampling import SamplingQuery, query_box, query_turn, rrt_connect, shortcut
from lama.paths.scene import PathScene
from lama.paths.segment import PathCheck, SegmentCheck, check_path, check_pose, check_segment
from lama.paths.tolerances import (
    DEFAULT_SEED,
    RISE_CLEARANCE,
    RISE_MAX_DEPTH,
    RRT_MAX_MOTION_CHECKS,
    RRT_MAX_TIME,
    RRT_RANGE_FRACTION,
    SAMPLING_MARGIN,
    SAMPLING_TURN_MARGIN,
    SHORTCUT_ATTEMPTS,
)
from lama.units import LENGTH_UNITS


@dataclass(frozen=True)
class PathOptions:
    """Every knob of the path planner, with the seed (defaults in
    :mod:`lama.paths.tolerances`).

    ``rise``: use the rise-above strategy (False: straight, else sample).
    ``sampling``: hand what rising cannot solve to RRT-Connect (False: raise
    :class:`RiseAboveFailed`).  ``sampling_boxes``: the boxes tried in turn,
    ``"local"`` (:func:`lama.paths.sampling.query_box`) and ``"reach"``.
    """

    seed: int = DEFAULT_SEED
    rise: bool = True
    rise_clearance: float = RISE_CLEARANCE
    rise_max_depth: int = RISE_MAX_DEPTH
    sampling: bool = True
    sampling_boxes: tuple[str, ...] = ("local", "reach")
    sampling_margin: float = SAMPLING_MARGIN
    sampling_turn_margin: float = SAMPLING_TURN_MARGIN
    rrt_range_fraction: float = RRT_RANGE_FRACTION
    rrt_max_motion_checks: int = RRT_MAX_MOTION_CHECKS
    rrt_max_time: float = RRT_MAX_TIME
    shortcut_attempts: int = SHORTCUT_ATTEMPTS

    def __post_init__(self):
        for b in self.sampling_boxes:
            if b not in ("local", "reach"):
                raise ValueError(f"expected sampling boxes among local, reach; got {b!r}")


@dataclass(frozen=True)
class PlannedPath:
    """A path found, how, and the evidence.

    ``method``: ``"straight"`` (the direct segment was clear), ``"rise-above"``,
    ``"rise-above+rrt-connect"`` (rising, with sampling where it failed) or
    ``"rrt-connect"`` (rising switched off).  ``legs``: each segment with the
    method that produced it (``"shortcut"``: a straight segment that replaced
    several once sampling was used).  ``straight``: the check of the direct
    segment (its collisions are why avoidance was needed).  ``queries``: every
    sampling query run; ``failures``: the rise-above failures handed to the
    sampler; ``check``: the final check of the whole path (clear).
    """

    path: Path
    method: str
    legs: tuple[Leg, ...]
    straight: SegmentCheck
    queries: tuple[SamplingQuery, ...]
    check: PathCheck
    failures: tuple[RiseAboveFailed, ...] = field(default=(), compare=False)

    @property
    def methods(self) -> tuple[str, ...]:
        """The legs' methods, in the order first used."""
        return tuple(dict.fromkeys(leg.method for leg in self.legs))

    def to_dict(self, unit: str = "M") -> dict:
        k = 1.0 / LENGTH_UNITS[unit]
        return {
            "method": self.method,
            "length": self.path.length() * k,
            "turn": self.path.turn(),
            "waypoints": [{"x": w.x * k, "y": w.y * k, "z": w.z * k, "r": w.r} for w in self.path.waypoints],
            "legs": [{"from": i, "to": i + 1, "method": leg.method} for i, leg in enumerate(self.legs)],
            "straight": self.straight.to_dict(unit),
            "rise_failures": [f.evidence() for f in self.failures],
            "queries": [q.to_dict() for q in self.queries],
        }


class PathPlanner:
    """Paths for the hand and its load in one scene (thesis IV.7)."""

    def __init__(self, scene: PathScene, options: PathOptions | None = None):
        self.scene = scene
        self.options = options or PathOptions()

    def plan(self, start: HandPose, goal: HandPose) -> PlannedPath:
        """A collision-free path from ``start`` to ``goal``; raises a
        :class:`~lama.paths.errors.PathPlanningError` with its evidence."""
        scene, o = self.scene, self.options
        check_ends(scene, start, goal)
        straight = check_segment(scene, start, goal, exact_boxes=True)
        queries: list[SamplingQuery] = []
        failures: list[RiseAboveFailed] = []
        seeds = np.random.SeedSequence(int(o.seed))

        def sample(a: HandPose, b: HandPose, failure: RiseAboveFailed, depth: int) -> list[Leg]:
            failures.append(failure)
            if not o.sampling:
                raise failure
            for kind in o.sampling_boxes:
                local = kind == "local"
                box = query_box(scene, a, b, failure.blocking, o.sampling_margin) if local else None
                turn = query_turn(scene, a, b, o.sampling_turn_margin) if local else None
                child = seeds.spawn(1)[0]
                seed = int(child.generate_state(1, dtype=np.uint32)[0])
                waypoints, query = rrt_connect(
                    scene, a, b, box=box, turn=turn, seed=seed, range_fraction=o.rrt_range_fraction,
                    max_motion_checks=o.rrt_max_motion_checks, max_time=o.rrt_max_time,
                    shortcut_attempts=o.shortcut_attempts,
                )
                queries.append(query)
                if query.solved:
                    return [Leg(p, q, "rrt-connect", depth) for p, q in zip(waypoints, waypoints[1:])]
            raise NoPathFound(
                f"no path from {_show(a)} to {_show(b)}: rising fails ({failure.reason}: blocked by "
                f"{', '.join(failure.blocking)}) and RRT-Connect found none in {len(queries)} "
                f"quer{'y' if len(queries) == 1 else 'ies'}",
                failure, tuple(queries),
            )

        if straight.clear:
            legs = [Leg(start, goal, "straight")]
        elif o.rise:
            legs = rise_above(scene, start, goal, o.rise_clearance, o.rise_max_depth, sample,
                              first=straight)
        else:
            legs = sample(start, goal, RiseAboveFailed("rising is switched off", straight, "off"), 0)
        if queries:
            legs = _shortcut_legs(scene, legs, np.random.default_rng(seeds.spawn(1)[0]), o.shortcut_attempts)
        waypoints = [start] + [leg.end for leg in legs]
        path = Path(tuple(waypoints), scene.opening)
        final = check_path(scene, path, exact_boxes=False)
        if not final.clear:
            raise LamaInternalError(f"a planned path collides with {', '.join(final.blocking)} on re-checking")
        if straight.clear:
            method = "straight"
        elif not queries:
            method = "rise-above"
        else:
            method = "rise-above+rrt-connect" if o.rise else "rrt-connect"
        return PlannedPath(path, method, tuple(legs), straight, tuple(queries), final, tuple(failures))


def check_ends(scene: PathScene, start: HandPose, goal: HandPose) -> None:
    """Step 1 of the planner: both ends in reach (:class:`OutOfReach`) and free
    of collision (:class:`EndpointInCollision`, with the collisions)."""
    for which, p in (("start", start), ("goal", goal)):
        bad = scene.reach.violations(p)
        if bad:
            raise OutOfReach(f"the {which} pose is out of the manipulator's reach: {', '.join(bad)}", p, bad)
    for which, p in (("start", start), ("goal", goal)):
        hits = check_pose(scene, p)
        if hits:
            names = ", ".join(dict.fromkeys(f"{c.mover} into {c.solid}" for c in hits))
            raise EndpointInCollision(f"the {which} pose collides: {names}", which, p, hits)


def _shortcut_legs(scene: PathScene, legs: list[Leg], rng: np.random.Generator, attempts: int) -> list[Leg]:
    """The whole path shortcut once the sampler has had a part in it: the sampled
    stretch ends where a rise-above sub-problem ended (above the start, say),
    not where the rest of the path would have it.  A segment that is one of the
    old legs keeps its method; a new one is a ``"shortcut"``."""
    waypoints = (legs[0].start,) + tuple(leg.end for leg in legs)
    short = shortcut(scene, waypoints, rng, attempts)
    old = {(leg.start, leg.end): leg for leg in legs}
    out = []
    for a, b in zip(short, short[1:]):
        leg = old.get((a, b))
        out.append(leg if leg is not None else Leg(a, b, "shortcut", 0))
    return out


def _show(p: HandPose) -> str:
    return f"({p.x:.4g}, {p.y:.4g}, {p.z:.4g}, R {p.r:.4g}) m"


def plan_path(scene: PathScene, start: HandPose, goal: HandPose, options: PathOptions | None = None) -> PlannedPath:
    """:meth:`PathPlanner.plan` in one call."""
    return PathPlanner(scene, options).plan(start, goal)


__all__ = ["PathOptions", "PathPlanner", "PlannedPath", "check_ends", "plan_path"]
