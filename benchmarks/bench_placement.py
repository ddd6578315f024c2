"""Cost of PLACE ... SUCH-THAT: exact rotated FINDSPACE against a grid search.

Run: python benchmarks/bench_placement.py

A rectangular target (0.06 x 0.02 m) is put down on a 1 m table among n
random boxes (n = 10, 100, 1000, seeded) as near the table's centre as there is
room, over 72 orientations.  The baseline, in the same process, is a grid search
over the same orientations at 2 mm with the separating-axis test on footprints;
times are reported as ratios against it (the machines are shared and noisy).
"""

from __future__ import annotations

import math
import time

import numpy as np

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


if __name__ == "__main__":
    main()
