"""A sampling-based planner for what rising cannot solve (thesis IV.7.2).

The thesis leaves one case open: "If part of the object is inserted into another
object ... we cannot rely on moving up to avoid the collision ... the techniques
that are adequate for the rough free-flight trajectory computation need to be
modified for close-up work ... The main idea is to consider alternate motions in
the collision avoidance process."  LAMA considers them by sampling: OMPL's
RRT-Connect over the Little Robot's own degrees of freedom -- x, y, z and the
rotation R about the vertical, nothing else -- on the same collision checker as
every other path:

- a state is valid when the hand and its load at that pose overlap nothing
  (:func:`lama.paths.segment.pose_blocker`, true solids);
- a motion is valid when the volume swept along it overlaps nothing
  (:func:`lama.paths.segment.segment_blocker`, the exact swept hull or the
  conservative cover when R turns) -- not a test at sampled states, so a path
  the planner returns cannot pass through a thin wall between two samples.

The state space is OMPL's real vector space of dimension 4 with coordinates
``(x, y, z, rho R)``: ``rho`` is the scene's radius (the furthest point of the
hand and its load from the hand's axis), so a unit of every coordinate moves no
point of the moving solids further than about a unit, and OMPL's distances and
step mean lengths.  R is bounded by the reach's limits and never wraps.

Determinism: every random choice comes from the caller's seed.  OMPL's
generators are seeded through ``ompl.util.RNG.setSeed`` immediately before the
query builds its planner (every generator OMPL makes after that is seeded from
it), the query stops after a number of motion checks
(:data:`~lama.paths.tolerances.RRT_MAX_MOTION_CHECKS`), not after a time, and
the shortcutting that follows draws from ``numpy.random.default_rng`` seeded
from the same seed.  OMPL's console output is silenced during a query and
restored after.

The raw path is shortcut: a greedy pass joins each waypoint to the furthest one
it sees directly, then :data:`~lama.paths.tolerances.SHORTCUT_ATTEMPTS` random
shortcuts between points along the path; every new segment is checked with the
same swept test, and the result is checked once more, segment by segment,
before it is returned.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from lama.errors import LamaInternalError
from lama.paths.path import HandPose
from lama.paths.scene import PathScene
from lama.paths.segment import check_segment, pose_blocker, segment_blocker
from lama.paths.tolerances import (
    DEFAULT_SEED,
    POSE_EPS,
    RRT_MAX_MOTION_CHECKS,
    RRT_MAX_TIME,
    RRT_RANGE_FRACTION,
    SAMPLING_MARGIN,
    SAMPLING_TURN_MARGIN,
    SHORTCUT_ATTEMPTS,
)


@dataclass(frozen=True)
class SamplingQuery:
    """One RRT-Connect query and how it ended (evidence for a failure, or a record).

    ``box_lo``/``box_hi``: the box of the hand's origin it sampled in (metres),
    ``turn`` its range of R (radians);
    ``status``: OMPL's planner status (``"Exact solution"``, ``"Timeout"``, ...)
    or why it was not run; ``states_checked``/``motions_checked`` and the
    invalid ones among them; ``rejected_by``: for each obstacle, how many states
    and motions it rejected; ``raw_waypoints``/``waypoints``: the path's size
    before and after shortcutting.  ``seconds`` (wall time) is neither compared
    nor in :meth:`to_dict`, so that a report is a function of its input.
    """

    start: HandPose
    goal: HandPose
    box_lo: tuple[float, float, float]
    box_hi: tuple[float, float, float]
    turn: tuple[float, float]
    seed: int
    solved: bool
    status: str
    states_checked: int
    motions_checked: int
    invalid_states: int
    invalid_motions: int
    rejected_by: tuple[tuple[str, int], ...]
    raw_waypoints: int
    waypoints: int
    seconds: float = field(compare=False)

    @property
    def blocking(self) -> tuple[str, ...]:
        """The obstacles that rejected states or motions, most often first."""
        return tuple(n for n, _ in self.rejected_by)

    def to_dict(self) -> dict:
        return {
            "start": [self.start.x, self.start.y, self.start.z, self.start.r],
            "goal": [self.goal.x, self.goal.y, self.goal.z, self.goal.r],
            "box": {"lo": list(self.box_lo), "hi": list(self.box_hi)},
            "turn": list(self.turn),
            "seed": self.seed,
            "solved": self.solved,
            "status": self.status,
            "states_checked": self.states_checked,
            "motions_checked": self.motions_checked,
            "invalid_states": self.invalid_states,
            "invalid_motions": self.invalid_motions,
            "rejected_by": {n: c for n, c in self.rejected_by},
            "raw_waypoints": self.raw_waypoints,
            "waypoints": self.waypoints,
        }


Box = tuple[tuple[float, float, float], tuple[float, float, float]]


def query_box(scene: PathScene, start: HandPose, goal: HandPose, blocking: tuple[str, ...] = (),
              margin: float = SAMPLING_MARGIN) -> Box:
    """A local box for the hand's origin around a sub-problem, clipped to the reach.

    It holds both ends, and room for the hand and its load to pass round and
    above every solid in ``blocking`` (their bounds grown by the scene's radius
    in x and y and by the load's depth below the hand in z), grown by
    ``margin``.
    """
    pts = [start.position, goal.position]
    for name in blocking:
        b = scene.obstacle(name).bounds()
        r = scene.radius
        pts.append(np.array(b.lo) - np.array([r, r, scene.highest]))
        pts.append(np.array(b.hi) + np.array([r, r, -scene.lowest]))
    p = np.array(pts)
    lo = np.maximum(p.min(axis=0) - margin, scene.reach.lo)
    hi = np.minimum(p.max(axis=0) + margin, scene.reach.hi)
    return tuple(float(v) for v in lo), tuple(float(v) for v in hi)


def query_turn(scene: PathScene, start: HandPose, goal: HandPose, margin: float = SAMPLING_TURN_MARGIN) -> tuple[float, float]:
    """A local range of R: the ends' R grown by ``margin``, within the reach's limits."""
    lo, hi = scene.reach.r
    return max(lo, min(start.r, goal.r) - margin), min(hi, max(start.r, goal.r) + margin)


def _seeds(seed: int) -> tuple[int, np.random.Generator]:
    """The OMPL seed (positive, 31 bits) and the shortcut generator for ``seed``."""
    ss = np.random.SeedSequence(int(seed))
    ompl_seed = int(ss.generate_state(1, dtype=np.uint32)[0] & 0x7FFFFFFF) or 1
    return ompl_seed, np.random.default_rng(ss.spawn(1)[0])


class _Tally:
    def __init__(self):
        self.states = self.motions = self.bad_states = self.bad_motions = 0
        self.rejected: Counter = Counter()


def rrt_connect(
    scene: PathScene,
    start: HandPose,
    goal: HandPose,
    box: Box | None = None,
    turn: tuple[float, float] | None = None,
    seed: int = DEFAULT_SEED,
    range_fraction: float = RRT_RANGE_FRACTION,
    max_motion_checks: int = RRT_MAX_MOTION_CHECKS,
    max_time: float = RRT_MAX_TIME,
    shortcut_attempts: int = SHORTCUT_ATTEMPTS,
) -> tuple[tuple[HandPose, ...], SamplingQuery]:
    """A collision-free path from ``start`` to ``goal`` by OMPL's RRT-Connect,
    shortcut and re-checked; ``()`` and the query's record when none was found.

    ``box`` bounds the hand's origin and ``turn`` its R (defaults: the reach and
    its limits).  Both ends must lie in them and be collision-free.
    """
    try:
        import ompl.base as ob
        import ompl.geometric as og
        import ompl.util as ou
    except ImportError as e:  # pragma: no cover - depends on the installation
        raise LamaInternalError(
            "the sampling planner needs OMPL (pip install ompl==2.0.1): " + str(e)
        ) from None

    lo, hi = box if box is not None else (scene.reach.lo, scene.reach.hi)
    rho = max(scene.radius, POSE_EPS)
    r_lo, r_hi = turn if turn is not None else scene.reach.r
    began = time.perf_counter()
    ompl_seed, rng = _seeds(seed)
    tally = _Tally()

    def record(solved: bool, status: str, raw: int, final: int) -> SamplingQuery:
        return SamplingQuery(
            start, goal, tuple(lo), tuple(hi), (float(r_lo), float(r_hi)), int(seed), solved, status, tally.states, tally.motions,
            tally.bad_states, tally.bad_motions, tuple(sorted(tally.rejected.items(), key=lambda kv: (-kv[1], kv[0]))),
            raw, final, time.perf_counter() - began,
        )

    for which, p in (("start", start), ("goal", goal)):
        if any(v < l - POSE_EPS or v > h + POSE_EPS for v, l, h in zip(p.position, lo, hi)) or not (r_lo <= p.r <= r_hi):
            return (), record(False, f"{which} outside the query box", 0, 0)

    def pose(s) -> HandPose:
        return HandPose(s[0], s[1], s[2], s[3] / rho)

    def state_ok(s) -> bool:
        tally.states += 1
        name = pose_blocker(scene, pose(s))
        if name is not None:
            tally.bad_states += 1
            tally.rejected[name] += 1
            return False
        return True

    class SweptMotionValidator(ob.MotionValidator):
        """A motion is valid when its swept volume overlaps nothing."""

        def checkMotion(self, s1, s2):  # noqa: N802 - OMPL's name
            tally.motions += 1
            name = segment_blocker(scene, pose(s1), pose(s2))
            if name is not None:
                tally.bad_motions += 1
                tally.rejected[name] += 1
                return False
            return True

    def stop() -> bool:
        return tally.motions >= max_motion_checks or time.perf_counter() - began > max_time

    ou.noOutputHandler()
    try:
        ou.RNG.setSeed(ompl_seed)
        space = ob.RealVectorStateSpace(4)
        bounds = ob.RealVectorBounds(4)
        for i in range(3):
            bounds.setLow(i, float(lo[i]))
            bounds.setHigh(i, float(hi[i]))
        bounds.setLow(3, rho * r_lo)
        bounds.setHigh(3, rho * r_hi)
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        si.setStateValidityChecker(state_ok)
        validator = SweptMotionValidator(si)
        si.setMotionValidator(validator)
        si.setup()
        a, b = space.allocState(), space.allocState()
        for i, v in enumerate((start.x, start.y, start.z, rho * start.r)):
            a[i] = v
        for i, v in enumerate((goal.x, goal.y, goal.z, rho * goal.r)):
            b[i] = v
        pdef = ob.ProblemDefinition(si)
        pdef.setStartAndGoalStates(a, b)
        planner = og.RRTConnect(si)
        extent = max(max(h - l for l, h in zip(lo, hi)), rho * (r_hi - r_lo))
        planner.setRange(range_fraction * extent)
        planner.setProblemDefinition(pdef)
        planner.setup()
        status = planner.solve(ob.PlannerTerminationCondition(stop))
        status_text = str(status)
        solved = status_text == "Exact solution"
        raw: list[HandPose] = []
        if solved:
            path = pdef.getSolutionPath()
            raw = [pose(path.getState(i)) for i in range(path.getStateCount())]
    finally:
        ou.restorePreviousOutputHandler()
    if tally.motions >= max_motion_checks and not solved:
        status_text = f"{status_text} (budget of {max_motion_checks} motion checks spent)"
    if not solved:
        return (), record(False, status_text, 0, 0)
    raw[0], raw[-1] = start, goal  # the exact ends, not their round trip through rho
    short = shortcut(scene, tuple(raw), rng, shortcut_attempts)
    for p, q in zip(short, short[1:]):
        chk = check_segment(scene, p, q, exact_boxes=False)
        if not chk.clear:
            raise LamaInternalError(f"a shortcut segment collides with {', '.join(chk.blocking)} after it was checked clear")
    return short, record(True, status_text, len(raw), len(short))


def shortcut(scene: PathScene, waypoints: tuple[HandPose, ...], rng: np.random.Generator,
             attempts: int = SHORTCUT_ATTEMPTS) -> tuple[HandPose, ...]:
    """A shorter path through the same free space: each waypoint joined to the
    furthest later one it reaches by a clear segment, then ``attempts`` random
    shortcuts between two points along the path (each new segment checked
    clear), then the first pass again (a random shortcut adds two waypoints)."""
    pts = _greedy(scene, [w for i, w in enumerate(waypoints) if i == 0 or not w.same(waypoints[i - 1])])

    def cost(a: HandPose, b: HandPose) -> float:
        return a.distance(b) + scene.radius * abs(b.r - a.r)

    for _ in range(attempts):
        if len(pts) < 3:
            break
        lengths = np.array([cost(a, b) for a, b in zip(pts, pts[1:])])
        total = float(lengths.sum())
        if total <= POSE_EPS:
            break
        u, v = np.sort(rng.uniform(0.0, total, size=2))
        cum = np.concatenate([[0.0], np.cumsum(lengths)])
        i = min(int(np.searchsorted(cum, u, side="right") - 1), len(lengths) - 1)
        j = min(int(np.searchsorted(cum, v, side="right") - 1), len(lengths) - 1)
        if j <= i:
            continue
        p = pts[i].interpolate(pts[i + 1], (u - cum[i]) / lengths[i] if lengths[i] > 0 else 0.0)
        q = pts[j].interpolate(pts[j + 1], (v - cum[j]) / lengths[j] if lengths[j] > 0 else 0.0)
        old = cost(p, pts[i + 1]) + float(lengths[i + 1 : j].sum()) + cost(pts[j], q)
        if cost(p, q) >= old - POSE_EPS:
            continue
        new = [pts[i]] + [w for w in (p, q) if not (w.same(pts[i]) or w.same(pts[j + 1]))] + [pts[j + 1]]
        # Every new segment is checked: a piece of a clear segment that turns R
        # has a cover of its own, not a subset of the whole segment's.
        if all(segment_blocker(scene, a, b) is None for a, b in zip(new, new[1:])):
            pts = pts[:i] + new + pts[j + 2 :]
    return tuple(_greedy(scene, pts))


def _greedy(scene: PathScene, pts: list[HandPose]) -> list[HandPose]:
    """Each waypoint joined to the furthest later one a clear segment reaches."""
    out = [pts[0]]
    i = 0
    while i < len(pts) - 1:
        j = len(pts) - 1
        while j > i + 1 and segment_blocker(scene, pts[i], pts[j]) is not None:
            j -= 1
        out.append(pts[j])
        i = j
    return out


__all__ = ["Box", "SamplingQuery", "query_box", "query_turn", "rrt_connect", "shortcut"]
