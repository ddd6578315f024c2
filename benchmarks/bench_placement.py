"""Cost of PLACE ... SUCH-THAT: exact rotated FINDSPACE against a grid search.

Run: python benchmarks/bench_placement.py

A rectangular target (0.06 x 0.02 m) is put down on a 1 m table among n
random boxes (n = 10, 100, 1000, seeded) as near the table's centre as there is
room, over 72 orientations.  The baseline, in the same process, is a grid search
over the same orientations at 2 mm with the separating-axis test on footprints;
times are reported as ratios against it (the machines are shared and noisy).

Then whole placements through ``build_world`` (thesis III.3.2 over the ranges
of III.4): a part put down in a cell of n random blocks by its support alone
(the baseline, in the same process), by the support and an ALIGNED+ range (its
back face in a wall's back plane), and a peg by the support and a FITS-IN range
(into a hole of a block); each the median of three runs, as a ratio against the
support-only placement of the same cell.
"""

from __future__ import annotations

import math
import time

import numpy as np

from lama.constraints.placement import build_world
from lama.read import loads
from lama.spatial.boxes import Box
from lama.spatial.findspace_rotated import convex_hull_2d, nearest_free_point

SEED = 1976
STEPS = 72


def scene(n: int, rng: np.random.Generator):
    # A block over the wanted spot, so the answer is a real search.
    obstacles = [np.array([[-0.05, -0.05], [0.05, -0.05], [0.05, 0.05], [-0.05, 0.05]])]
    for _ in range(n):
        c = rng.uniform(-0.45, 0.45, 2)
        h = rng.uniform(0.005, 0.04, 2) * (10 / max(n, 10)) ** 0.5
        a = rng.uniform(0, math.pi)
        r = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        corners = np.array([[-h[0], -h[1]], [h[0], -h[1]], [h[0], h[1]], [-h[0], h[1]]]) @ r.T + c
        obstacles.append(convex_hull_2d(corners))
    return obstacles


def target_at(theta: float) -> np.ndarray:
    r = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    return np.array([[-0.03, -0.01], [0.03, -0.01], [0.03, 0.01], [-0.03, 0.01]]) @ r.T


def exact(region, obstacles, near):
    best = None
    for k in range(STEPS):
        fit = nearest_free_point(region, obstacles, target_at(2 * math.pi * k / STEPS), near,
                                 limit=best.distance if best else np.inf)
        if fit is not None and (best is None or fit.distance < best.distance):
            best = fit
        if best is not None and best.distance == 0:
            break
    return best


def separated(a, b):
    for poly in (a, b):
        e = np.roll(poly, -1, axis=0) - poly
        n = np.column_stack([e[:, 1], -e[:, 0]])
        pa, pb = a @ n.T, b @ n.T
        if np.any(np.maximum(pb.min(0) - pa.max(0), pa.min(0) - pb.max(0)) >= 0):
            return True
    return False


def grid(region, obstacles, near, step=0.002, radius=0.1):
    xs = np.arange(-radius, radius + step, step)
    pts = np.array([(x, y) for x in xs for y in xs if x * x + y * y <= radius * radius]) + near
    order = np.argsort(np.linalg.norm(pts - near, axis=1))
    lows = np.array([o.min(0) for o in obstacles])
    highs = np.array([o.max(0) for o in obstacles])
    for i in order:
        p = pts[i]
        for k in range(STEPS):
            t = target_at(2 * math.pi * k / STEPS) + p
            lo, hi = t.min(0), t.max(0)
            if np.any(lo < region.lo) or np.any(hi > region.hi):
                continue
            near_obs = np.nonzero(np.all(lows < hi, axis=1) & np.all(highs > lo, axis=1))[0]
            if all(separated(t, obstacles[j]) for j in near_obs):
                return p
    return None


def main() -> None:
    region = Box.from_bounds([-0.5, -0.5], [0.5, 0.5])
    near = np.array([0.0, 0.0])
    print(f"{'obstacles':>9} {'grid s':>8} {'exact s':>8} {'x grid':>7} {'exact dist mm':>13} {'grid dist mm':>12}")
    for n in (10, 100, 1000):
        rng = np.random.default_rng(SEED + n)
        obs = scene(n, rng)
        t0 = time.perf_counter()
        g = grid(region, obs, near)
        tg = time.perf_counter() - t0
        t0 = time.perf_counter()
        e = exact(region, obs, near)
        te = time.perf_counter() - t0
        gd = float("nan") if g is None else float(np.linalg.norm(g - near)) * 1e3
        ed = float("nan") if e is None else e.distance * 1e3
        print(f"{n:>9} {tg:>8.3f} {te:>8.3f} {te / tg:>7.2f} {ed:>13.3f} {gd:>12.3f}")
    print("(exact: rotated FINDSPACE; grid: 2 mm, 72 orientations, separating axes; same process)")


def cell(n: int, rng: np.random.Generator, place: str) -> str:
    lines = ["(UNITS INCH)",
             "(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME P-BODY)) (PART P P-BODY)",
             "(OBJECT (TYPE CYL) (RADIUS 0.25) (LENGTH 1.5) (NAME PEG-BODY)) (PART PEG PEG-BODY)",
             "(OBJECT (TYPE RECT) (X 2) (Y 2) (Z 1) (NAME BLOCK-BODY))",
             "(OBJECT (TYPE CYL-HOLE) (RADIUS 0.3) (LENGTH 1) (NAME BLOCK-HOLE)) (LINK BLOCK-HOLE BLOCK-BODY)",
             "(PART BLOCK BLOCK-BODY BLOCK-HOLE)",
             "(TABLE (X 40) (Y 40))",
             "(OBSTACLE WALL (TYPE RECT) (X 6) (Y 0.5) (Z 2) (AT 0 3 1) (ANGLES 0 0 (DEGREES 17)))",
             "(PLACE BLOCK (AT 5 -5 0.5))"]
    centres: list[np.ndarray] = []
    while len(centres) < n:
        c = rng.uniform(-18, 18, 2)
        # Apart from the wall, the block and each other (half diagonals under 1.1 in).
        if np.linalg.norm(c) < 7 or np.linalg.norm(c - [5, -5]) < 3 or any(np.linalg.norm(c - d) < 2.2 for d in centres):
            continue
        i = len(centres)
        centres.append(c)
        lines.append(f"(OBSTACLE B{i} (TYPE RECT) (X {rng.uniform(0.3, 1.5):.3f}) (Y {rng.uniform(0.3, 1.5):.3f}) "
                     f"(Z 1) (AT {c[0]:.3f} {c[1]:.3f} 0.5) (ANGLES 0 0 (DEGREES {rng.uniform(0, 90):.2f})))")
    return "\n".join(lines + [place])


PLACEMENTS = {
    "support only": "(PLACE P SUCH-THAT (AGAINST [P BOTTOM] [TABLE TOP]) (NEAR 0 3))",
    "+ ALIGNED+ range": "(PLACE P SUCH-THAT (AGAINST [P BOTTOM] [TABLE TOP]) (ALIGNED+ [P BACK] [WALL BACK]) (NEAR 0 3))",
    "+ FITS-IN range": "(PLACE PEG SUCH-THAT (AGAINST [PEG BOTTOM] [TABLE TOP]) (FITS-IN [PEG] [BLOCK BLOCK-HOLE]) (NEAR 0 3))",
}


def timed(text: str) -> float:
    model = loads(text, "bench.lama")
    runs = []
    for _ in range(3):
        t0 = time.perf_counter()
        build_world(model.cell, dict(model.parts))
        runs.append(time.perf_counter() - t0)
    return sorted(runs)[1]


def main_ranges() -> None:
    print()
    print(f"{'obstacles':>9} " + " ".join(f"{k:>18}" for k in PLACEMENTS) + "   (s; x support only)")
    for n in (10, 50, 100):
        times = {k: timed(cell(n, np.random.default_rng(SEED + n), v)) for k, v in PLACEMENTS.items()}
        base = times["support only"]
        print(f"{n:>9} " + " ".join(f"{t:>8.3f} ({t / base:>5.2f}x)" for t in times.values()))
    print("(build_world on the same cell, median of 3; ratios against the support-only placement, same process)")


if __name__ == "__main__":
    main()
    main_ranges()
