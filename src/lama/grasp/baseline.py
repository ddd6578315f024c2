"""Generate and test: the grasp method the thesis argues against (IV.1.1).

"This approach to grasping, computing the ranges of legal grasp positions,
contrasts to a generate-and-test approach, which would entail suggesting a
grasp point and testing whether it is reachable without collisions.  I believe
the 'grasp set method' to be preferable for two reasons: (1) [it] is likely to
be more efficient.  The major computational cost of the grasping computation
operation is proportional to the number of intersections that are performed.
A technique that relies on trial and error is likely to perform more
intersection operations.  (2) By computing ranges of positions the grasp set
method provides the information needed for the choice of a good grasp point,
rather than merely an adequate one" (IV.1.1).

This module is that baseline, and the independent check of the pruning: a
grasp is tested by *placing the hand there* (:meth:`GraspSet.world_hand_frame`,
:meth:`lama.spatial.world.Manipulator.hand`) and intersecting it with the cell
at every stage of the operation -- the hand swept along each straight motion
by :func:`lama.spatial.swept.translation_hull_all` -- with nothing of the
pruning rules.  The same notion of legality as :mod:`lama.grasp.prune`:

- no solid of the cell overlaps the hand by more than
  :data:`lama.tolerances.OVERLAP_EPS` (coal's signed distance; touching is
  allowed);
- the hand's origin lies in the reach box
  (:meth:`lama.spatial.world.World.reach_box`), the width in the MAX-OPENING;
- no finger is over a hole's mouth: the fingers, thickened towards the part by
  the clearance and MOUTH_DEPTH, meet no hole inside the gripped primitive.

Samples lie on a grid over each grasp set's surface (``spacing`` metres, an
angle's step the spacing over the grasp set's radius) or are drawn at random
from a seeded generator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lama.geometry.convex import ConvexPolyhedron, box_polyhedron
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame
from lama.grasp.choose import centre_of_mass, score_point
from lama.grasp.gsets import GraspSet, tailor
from lama.grasp.operation import Operation, stages, still_accessible
from lama.grasp.prune import GraspOptions, GraspScene, grip_error, opening_for
from lama.grasp.tolerances import AREA_TIE_RATIO, DISTANCE_TIE_STEP, MOUTH_DEPTH
from lama.spatial.intersection import Solid, distance, intersect
from lama.spatial.swept import Motion, sweep_all
from lama.spatial.world import Manipulator, World
from lama.tolerances import DIVISION_FLOOR, OVERLAP_EPS, ROUNDING_LENGTH


@dataclass(frozen=True)
class BaselineOptions:
    """``spacing``: the grid's step in metres (None: the manipulator's accuracy);
    ``samples``: draw this many random grasps per grasp set instead of a grid,
    from ``numpy.random.default_rng(seed)``."""

    spacing: float | None = None
    samples: int | None = None
    seed: int = 0


@dataclass(frozen=True)
class GraspTest:
    """One grasp tested: legal or not, and what it met (``(stage, solid,
    primitive)``; solid REACH, MAX-OPENING or NOT-ACCESSIBLE for those; the
    hole's name for a mouth)."""

    legal: bool
    hits: tuple[tuple[str, str, str], ...]


@dataclass(frozen=True)
class SampledSet:
    """A grasp set's samples, which were legal, and the step of the grid."""

    gset: GraspSet
    points: np.ndarray
    legal: np.ndarray
    step: np.ndarray


@dataclass(frozen=True)
class BaselineResult:
    """Every grasp set's samples; ``queries`` hand volumes intersected with the
    cell, ``tests`` volume-solid pairs examined (as :class:`~lama.grasp.prune.Pruned`)."""

    sets: tuple[SampledSet, ...]
    queries: int
    tests: int

    def sample_count(self) -> int:
        return int(sum(len(s.points) for s in self.sets))


class HandTester:
    """Places the hand at grasps of one grasp set and tests them over an operation."""

    def __init__(self, world: World, operation: Operation, gset: GraspSet, options: GraspOptions = GraspOptions(),
                 scenes: dict | None = None):
        self.world = world
        self.gset = gset
        self.manipulator: Manipulator = world.manipulator
        self.options = options
        self.z_only = options.tailored(self.manipulator)
        self.clearance = options.clearance_for(self.manipulator)
        # the part's own uncertainty opens the fingers wider, as pruning does (IV.2, V.1)
        self.slack = grip_error(gset, world).squeeze if options.uncertainty else 0.0
        self.opening = opening_for(gset, self.manipulator, self.clearance, self.slack)
        self.stages = stages(world, operation)
        self.scenes = {} if scenes is None else scenes
        self.queries = 0
        self.tests = 0
        if self.opening is not None:
            hand = self.manipulator.hand(self.opening)
            self.hand = Solid.from_part(hand, Frame.identity(), name="HAND")
            self.hand_pieces = tuple(p.polyhedron for p in decompose(hand).pieces)
            self.thick = self._thick_fingers()
            self.mouths = self._mouth_solids() if options.holes else ()

    def _thick_fingers(self) -> tuple[ConvexPolyhedron, ...]:
        fx, fy, fz = self.manipulator.finger
        g2 = self.opening / 2.0
        inner = g2 - self.clearance - self.slack - MOUTH_DEPTH
        return (box_polyhedron((inner, -fy / 2, 0.0), (g2 + fx, fy / 2, fz)), box_polyhedron((-g2 - fx, -fy / 2, 0.0), (-inner, fy / 2, fz)))

    def _mouth_solids(self) -> tuple[tuple[str, ConvexPolyhedron], ...]:
        part = self.world.placed(self.gset.part).part
        obj = part.object(self.gset.primitive)
        solid = obj.primitive.fine_polyhedron().transformed(obj.frame)
        out = []
        for hole in part.objects:
            if hole.negative:
                inside = solid.intersect(hole.polyhedron())
                if not inside.is_empty:
                    out.append((hole.name, inside))
        return tuple(out)

    def _scene(self, at: World, excluded) -> GraspScene:
        key = (id(at), excluded)
        if key not in self.scenes:
            self.scenes[key] = GraspScene(at, excluded, grasped=self.gset.part, uncertainty=self.options.uncertainty)
        return self.scenes[key]

    def test(self, params, explain: bool = False) -> GraspTest:
        """Whether the grasp at ``params`` is legal at every stage, and what it met
        (each solid; with ``explain`` also its primitives, by INTERSECTION --
        otherwise a signed distance decides, as a generate-and-test method would)."""
        if self.opening is None:
            return GraspTest(False, (("INITIAL", "MAX-OPENING", ""),))
        hits: list[tuple[str, str, str]] = []
        local = self.gset.hand_frame(params)
        for name, at, pose, disp, excluded in self.stages:
            frame = pose @ local
            if disp is None and self.z_only and not still_accessible(self.gset, pose):
                hits.append((name, "NOT-ACCESSIBLE", ""))
                continue
            scene = self._scene(at, excluded)
            if disp is None:
                volume = self.hand.at(frame)
            else:  # the hand rides with the part from its pose to ``disp``, the motion's end
                pieces = sweep_all(tuple(p.transformed(local) for p in self.hand_pieces), pose, disp, Motion.LINEAR)
                volume = Solid.from_polyhedra("HAND", [("HAND", p) for p in pieces])
            self.queries += 1
            for other in scene.index.candidates(volume):
                self.tests += 1
                solid = scene.index.solid(other)
                if explain:
                    hits.extend((name, h.solid_b, h.label_b) for h in intersect(volume, solid))
                elif distance(volume, solid) < -OVERLAP_EPS:
                    hits.append((name, other, ""))
            if disp is not None:
                continue
            if self.options.reach:
                lo, hi = self.world.reach_box()
                o = frame.translation
                if np.any(o < np.asarray(lo) - ROUNDING_LENGTH) or np.any(o > np.asarray(hi) + ROUNDING_LENGTH):
                    hits.append((name, "REACH", ""))
            if self.mouths:
                fingers = Solid.from_polyhedra("FINGERS", [("F", p.transformed(frame)) for p in self.thick])
                for hole, piece in self.mouths:
                    if distance(fingers, Solid.from_polyhedra(hole, [(hole, piece.transformed(pose))])) < -OVERLAP_EPS:
                        hits.append((name, self.gset.part, hole))
        return GraspTest(not hits, tuple(dict.fromkeys(hits)))


def sample_points(gset: GraspSet, spacing: float | None, samples: int | None, rng) -> tuple[np.ndarray, np.ndarray]:
    """Grasp parameters on ``gset``'s surface: a grid of ``spacing`` (cell centres)
    or ``samples`` random ones; and the grid's step per parameter."""
    b = gset.surface.bounds()
    lo, hi = b.lo, b.hi
    scale = np.maximum(gset.scale(), DIVISION_FLOOR)
    if samples is not None:
        pts = lo + rng.random((samples * 4, 2)) * (hi - lo)
        pts = pts[gset.surface.contains_points(pts)][:samples]
        step = (hi - lo) / max(np.sqrt(max(len(pts), 1)), 1.0)
        return pts, step
    step = spacing / scale
    n = np.maximum(np.ceil((hi - lo) / step).astype(int), 1)
    axes = [lo[i] + (np.arange(n[i]) + 0.5) * (hi[i] - lo[i]) / n[i] for i in range(2)]
    grid = np.array(np.meshgrid(axes[0], axes[1], indexing="ij")).reshape(2, -1).T
    step = (hi - lo) / n
    return grid[gset.surface.contains_points(grid)], step


def generate_and_test(world: World, operation: Operation, options: GraspOptions = GraspOptions(),
                      baseline: BaselineOptions = BaselineOptions(), gsets=None) -> BaselineResult:
    """Sample grasps on every accessible grasp set and test each by placing the hand."""
    placed = world.placed(operation.part)
    if gsets is None:
        gsets = tailor(placed.part, placed.pose, options.tailored(world.manipulator)).accessible
    spacing = world.manipulator.accuracy if baseline.spacing is None else baseline.spacing
    rng = np.random.default_rng(baseline.seed)
    scenes: dict = {}
    out = []
    queries = tests = 0
    for g in gsets:
        tester = HandTester(world, operation, g, options, scenes)
        pts, step = sample_points(g, spacing, baseline.samples, rng)
        legal = np.array([tester.test(p).legal for p in pts], dtype=bool)
        queries += tester.queries
        tests += tester.tests
        out.append(SampledSet(g, pts, legal, step))
    return BaselineResult(tuple(out), queries, tests)





@dataclass(frozen=True)
class BaselineChoice:
    """The baseline's best legal sample, scored as :mod:`lama.grasp.choose` scores
    (preference; the legal area, estimated as legal samples times a cell, in
    AREA_TIE_RATIO buckets; the grip's distance to the centre of gravity in
    DISTANCE_TIE_STEP steps; the slip torque) -- without the robust range,
    which sampling does not give."""

    name: str
    params: tuple[float, float]
    area: float
    distance: float
    slip_torque: float


def baseline_best(result: BaselineResult, world: World, operation: Operation) -> BaselineChoice | None:
    """The best legal sample of a generate-and-test run (None when no sample is legal)."""
    part = world.placed(operation.part).part
    cog = centre_of_mass(part)
    fz = world.manipulator.finger[2]
    dest = operation.poses[-1] if operation.poses else world.placed(operation.part).pose
    rows = []
    for s in result.sets:
        if not s.legal.any():
            continue
        area = float(s.legal.sum() * np.prod(s.step) * np.prod(s.gset.scale()))
        best = None
        for p in s.points[s.legal]:
            d, slip, _ = score_point(s.gset, p, cog, fz, operation.reactions, dest)
            if best is None or (round(d, 12), round(slip, 12)) < best[0]:
                best = ((round(d, 12), round(slip, 12)), tuple(float(v) for v in p), d, slip)
        rows.append((s.gset, area, best))
    if not rows:
        return None
    top: dict[int, float] = {}
    for g, area, _ in rows:
        top[g.preference] = max(top.get(g.preference, 0.0), area)

    def key(row):
        g, area, best = row
        bucket = int(math.floor(math.log(top[g.preference] / area) / math.log(AREA_TIE_RATIO)))
        return (g.preference, bucket, int(math.floor(best[2] / DISTANCE_TIE_STEP)), round(best[3], 12), g.name)

    g, area, best = min(rows, key=key)
    return BaselineChoice(g.name, best[1], area, best[2], best[3])


__all__ = ["BaselineChoice", "BaselineOptions", "BaselineResult", "GraspTest", "HandTester", "SampledSet", "baseline_best",
           "generate_and_test", "sample_points"]
