"""The grasp-set method against generate and test (thesis IV.1.1), in one process.

    python benchmarks/bench_grasp.py [--quick]

The thesis prefers computing ranges of legal grasps to "suggesting a grasp point
and testing whether it is reachable without collisions" because "the major
computational cost of the grasping computation operation is proportional to
the number of intersections that are performed" (IV.1.1).  For each scene this
script runs

- the grasp-set method (:func:`lama.grasp.plan_grasp`): every accessible grasp
  set pruned at every stage of the operation, intersected, the best chosen;
- generate and test (:func:`lama.grasp.baseline.generate_and_test`): the hand
  placed at every point of a grid over each grasp set's surface and
  intersected with the cell at every stage, at grid steps from coarse to fine,

and reports, as ratios baseline / grasp sets: the intersection operations
("queries": hand volumes intersected with the cell; "tests": volume-solid
pairs the narrow phase examined) and the time to the best legal grasp.

Equal coverage: a grid finds only the legal grasps at its points.  Its
*coverage* is the share of the grasp-set method's legal ranges whose grid cell
it found legal (estimated on COVERAGE_POINTS points drawn, seeded, uniformly
from those ranges).  Coverage is not monotone in the step (it depends on where
the cells fall), so the ratios are quoted at the coarsest step from which
every finer step of the table keeps COVERAGE_TARGET; the table shows every
step.  The grasp-set ranges are
sound and, for LGSETs among aligned cuboids, exact (tests/grasp/test_prune.py),
so they are the reference.  Each time is the best of REPEATS runs.

Scenes: the thesis's rod onto the pin (IV.8, its four stages), the clutter cell
(24 obstacles; the bracket at its FINDSPACE position) and the hemmed-in block.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from lama.constraints.placement import build_world
from lama.geometry.frame import Frame
from lama.grasp import Operation, Reaction, plan_grasp
from lama.grasp.baseline import BaselineOptions, baseline_best, generate_and_test
from lama.read.model import load, loads

IN = 0.0254
SEED = 1976
REPEATS = 3
COVERAGE_TARGET = 0.95
COVERAGE_POINTS = 4000
STEPS_IN = (0.08, 0.04, 0.02, 0.01)
QUICK_STEPS_IN = (0.08, 0.04)
EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "lama" / "examples"

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.grasp.test_prune import HEMMED  # noqa: E402  (the test's cell: a block hemmed in on three sides)


def scenes():
    m = load(EXAMPLES / "piston" / "rod-onto-pin.lama")
    rod_world = build_world(m.cell, dict(m.parts))[0]
    # the rod on the pin (tests/grasp/_helpers.py ROD_INSERTION): the initial
    # position and the destination, the pin then pushed through the small end
    dest = Frame.translation_only((1.045 * IN, 0.0, (1.5 + 0.444) * IN))
    rod_op = Operation("ROD", (dest,), (Reaction((0.0, 0.0, -0.444 * IN), (2.0, 0.0, 0.0)),))
    m = load(EXAMPLES / "clutter" / "cell.lama")
    clutter = build_world(m.cell, dict(m.parts))[0]
    m = loads(HEMMED)
    hemmed = build_world(m.cell, dict(m.parts))[0]
    return [
        ("rod onto pin (IV.8, 2 stages)", rod_world, rod_op),
        (f"clutter ({len(clutter.fixtures) - 1} obstacles)", clutter, Operation("BRACKET")),
        ("hemmed-in block", hemmed, Operation("BLOCK")),
    ]


def best_time(fn):
    best, out = np.inf, None
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def coverage(choice, base, rng) -> float:
    """Share of the grasp-set legal ranges (by area) whose grid cell the baseline found legal."""
    legal = [(r.gset.name, r.legal, r.gset.scale()) for r in choice.grasps.legal()]
    areas = np.array([rl.measure() * np.prod(sc) for _, rl, sc in legal])
    if areas.sum() <= 0.0:
        return 1.0
    by_name = {s.gset.name: s for s in base.sets}
    hits = 0
    picks = rng.choice(len(legal), size=COVERAGE_POINTS, p=areas / areas.sum())
    for k, count in zip(*np.unique(picks, return_counts=True)):
        name, ranges, _ = legal[k]
        s = by_name[name]
        pts = _uniform(ranges, count, rng)
        lo = s.gset.surface.bounds().lo
        cells = {tuple(np.floor((p - lo) / s.step).astype(int)): ok for p, ok in zip(s.points, s.legal)}
        hits += sum(cells.get(tuple(np.floor((p - lo) / s.step).astype(int)), False) for p in pts)
    return hits / COVERAGE_POINTS


def _uniform(ranges, n, rng):
    w = np.prod(ranges.hi - ranges.lo, axis=1)
    k = rng.choice(len(w), size=n, p=w / w.sum())
    return ranges.lo[k] + rng.random((n, 2)) * (ranges.hi[k] - ranges.lo[k])


def main(quick: bool = False) -> None:
    steps = QUICK_STEPS_IN if quick else STEPS_IN
    rng = np.random.default_rng(SEED)
    print(f"grasp sets vs generate and test; times best of {REPEATS}; coverage target {COVERAGE_TARGET:.0%}")
    for title, world, op in scenes():
        t_gs, choice = best_time(lambda: plan_grasp(world, op))
        g = choice.grasps
        print(f"\n{title}: grasp sets {t_gs * 1e3:.1f} ms, {g.queries} queries, {g.tests} tests; "
              f"best {choice.chosen.name}")
        print(f"  {'step in':>8} {'samples':>8} {'queries':>8} {'tests':>8} {'time ms':>9} {'coverage':>9} "
              f"{'x queries':>9} {'x tests':>8} {'x time':>7}  best")
        rows = []
        for step in steps:
            t_b, base = best_time(lambda: generate_and_test(world, op, baseline=BaselineOptions(spacing=step * IN)))
            cov = coverage(choice, base, rng)
            best = baseline_best(base, world, op)
            row = (step, base.sample_count(), base.queries, base.tests, t_b * 1e3, cov,
                   base.queries / max(g.queries, 1), base.tests / max(g.tests, 1), t_b / t_gs)
            agree = "none" if best is None else ("same" if best.name == choice.chosen.name else best.name)
            print(f"  {row[0]:8.3f} {row[1]:8d} {row[2]:8d} {row[3]:8d} {row[4]:9.1f} {row[5]:9.3f} "
                  f"{row[6]:9.1f} {row[7]:8.1f} {row[8]:7.1f}  {agree}")
            rows.append(row)
        # the coarsest step from which every finer step keeps the coverage (a
        # grid's coverage is not monotone: it depends on where its cells fall)
        quoted = None
        for row in reversed(rows):
            if row[5] < COVERAGE_TARGET:
                break
            quoted = row
        if quoted is None:
            print(f"  coverage {COVERAGE_TARGET:.0%} not reached at {steps[-1]} in")
        else:
            print(f"  at equal coverage (step {quoted[0]} in, {quoted[5]:.1%}): generate and test makes "
                  f"{quoted[6]:.1f}x the queries, {quoted[7]:.1f}x the tests, and takes {quoted[8]:.1f}x the time")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv[1:])
