"""Time FINDSPACE (thesis III.3.2) against a grid search, in one process.

    python benchmarks/bench_findspace.py

For 10, 100 and 1000 random obstacles (seeded) in a unit square, times the
configuration-space :func:`free_positions` and the thesis's strip algorithm
:func:`strip_findspace_2d`, and a grid search of the target's centre run in
the same process, and prints each time as a ratio to the grid search's.

The grid search is the strongest plain one: it rasterises each obstacle's
forbidden centres (the open obstacle grown by the target, less the touching
allowance) onto the grid with one slice assignment, so its cost is the grid's
size plus the obstacles' footprints.  Its step is a sixteenth of the target's
smaller side, fine enough that its free area is within about a percent of the
exact one (the "area err" column); the exact answers are checked against it on
a random sample of grid points ("agree") and against each other ("same").  Obstacle sizes shrink with their
number so that they cover about the same fraction of the square.
"""

from __future__ import annotations

import math
import time

import numpy as np

from lama.spatial.boxes import Box
from lama.spatial.findspace import free_positions, strip_findspace_2d
from lama.tolerances import OVERLAP_EPS

SEED = 1976
COUNTS = (10, 100, 1000)
GRID_PER_TARGET = 16  # grid steps across the target's smaller side
SAMPLE = 2000


def scene(n: int, seed: int = SEED):
    rng = np.random.default_rng(seed + n)
    scale = 0.6 / math.sqrt(n)
    centres = rng.uniform(0.0, 1.0, (n, 2))
    halves = rng.uniform(0.1, 0.5, (n, 2)) * scale
    region = Box.from_bounds([0.0, 0.0], [1.0, 1.0])
    obstacles = [Box.from_bounds(c - h, c + h) for c, h in zip(centres, halves)]
    target = np.array([scale / 2, scale / 3])
    return region, obstacles, target


def grid_search(region: Box, obstacles, target: np.ndarray, step: float):
    """Free centres on a grid over the shrunk region: (xs, ys, free[nx, ny])."""
    half = target / 2
    lo, hi = region.lo + half, region.hi - half
    xs = np.arange(lo[0], hi[0] + 1e-12, step)
    ys = np.arange(lo[1], hi[1] + 1e-12, step)
    free = np.ones((len(xs), len(ys)), dtype=bool)
    for o in obstacles:
        a = o.lo - half + OVERLAP_EPS
        b = o.hi + half - OVERLAP_EPS
        i0, i1 = np.searchsorted(xs, a[0], "right"), np.searchsorted(xs, b[0], "left")
        j0, j1 = np.searchsorted(ys, a[1], "right"), np.searchsorted(ys, b[1], "left")
        free[i0:i1, j0:j1] = False
    return xs, ys, free


def timed(fn, repeat: int):
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    rng = np.random.default_rng(SEED)
    rows = []
    for n in COUNTS:
        region, obstacles, target = scene(n)
        step = float(target.min()) / GRID_PER_TARGET
        repeat = 5 if n <= 100 else 2
        t_grid, (xs, ys, free) = timed(lambda: grid_search(region, obstacles, target, step), repeat)
        t_fp, fp = timed(lambda: free_positions(region, obstacles, target / 2), repeat)
        t_st, st = timed(lambda: strip_findspace_2d(region, obstacles, target), repeat)
        grid_area = float(np.count_nonzero(free)) * step * step
        exact = fp.measure()
        area_err = abs(grid_area - exact) / exact if exact > 0 else float("nan")
        ii = rng.integers(0, len(xs), SAMPLE)
        jj = rng.integers(0, len(ys), SAMPLE)
        pts = np.column_stack([xs[ii], ys[jj]])
        agree = float(np.mean(fp.contains_points(pts) == free[ii, jj]))
        agree_st = float(np.mean(st.contains_points(pts) == free[ii, jj]))
        rows.append(
            (n, f"{len(xs)}x{len(ys)}", t_grid, t_fp, t_fp / t_grid, t_st, t_st / t_grid, len(fp),
             area_err, min(agree, agree_st), fp.same_set_as(st))
        )
    head = (
        f"{'obstacles':>9} {'grid':>11} {'grid s':>9} {'free_pos s':>10} {'x grid':>7} "
        f"{'strip s':>9} {'x grid':>7} {'boxes':>6} {'area err':>9} {'agree':>6} {'same':>5}"
    )
    print("FINDSPACE, unit square, seed", SEED, "- times are the best of repeated runs")
    print(head)
    print("-" * len(head))
    for n, g, tg, tf, rf, ts, rs, nb, err, ag, same in rows:
        same_s = "yes" if same else "NO"
        print(
            f"{n:>9} {g:>11} {tg:>9.4f} {tf:>10.4f} {rf:>7.1f} {ts:>9.4f} {rs:>7.1f} {nb:>6} "
            f"{err:>9.2%} {ag:>6.1%} {same_s:>5}"
        )


if __name__ == "__main__":
    main()
