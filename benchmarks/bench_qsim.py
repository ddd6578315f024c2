"""The cost of a contact history (thesis V.2.2) against one exact motion, in one process.

    python benchmarks/bench_qsim.py [--quick]

For each case of tests/feedback (the Inoue pin into the block's face, a held
block down onto the table and against a wall, a turn of R bringing a held bar
into a post, the piston rod down onto the pin) this script times

- :func:`lama.feedback.qsim.contact_history`: the history of the motion over
  every pose its uncertainty allows;
- :func:`lama.feedback.exact.exact_contact`: the same motion moved exactly from
  one pose (the kinematic backend's time of impact, the solids built as the
  backend builds them);

and reports the ratio: how many exact motions one history costs.  It also
runs the sampled acceptance check (SAMPLES poses, every other at the ranges'
corners) and reports the predicted interval against the sampled spread.  Each
time is the best of REPEATS runs.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from lama.feedback.exact import draw_pose, exact_contact  # noqa: E402
from lama.feedback.history import HandMotion, MotionStart  # noqa: E402
from lama.feedback.qsim import contact_history  # noqa: E402
from tests.feedback._cells import (  # noqa: E402
    HELD_BAR,
    HELD_BLOCK,
    IN,
    WALL,
    check_against_samples,
    inoue_world,
    piston_rod_world,
    world_of,
)

REPEATS = 3
SAMPLES = 24


def cases():
    w, hand, g = piston_rod_world()
    return [
        ("inoue pin +X 0.3 in", MotionStart.at_cell_start(inoue_world()), HandMotion.translation((1, 0, 0), 0.3 * IN)),
        ("block down 0.8 in", MotionStart.at_cell_start(world_of(HELD_BLOCK)), HandMotion.translation((0, 0, -1), 0.8 * IN)),
        ("block to wall +Y 0.8 in", MotionStart.at_cell_start(world_of(HELD_BLOCK + WALL)),
         HandMotion.translation((0, 1, 0), 0.8 * IN)),
        ("bar turn R 0.8 rad", MotionStart.at_cell_start(world_of(HELD_BAR)), HandMotion.turn(0.8)),
        ("piston rod down 0.4 in", MotionStart(w, hand, g), HandMotion.translation((0, 0, -1), 0.4 * IN)),
    ]


def best(f, repeats: int) -> float:
    out = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        out = min(out, time.perf_counter() - t)
    return out


def main(argv) -> int:
    quick = "--quick" in argv
    repeats = 1 if quick else REPEATS
    samples = 6 if quick else SAMPLES
    print(f"{'case':26} {'history s':>10} {'exact s':>9} {'ratio':>7} {'contacts':>8} "
          f"{'predicted':>22} {'sampled':>22}")
    for name, start, motion in cases():
        t_hist = best(lambda: contact_history(start, motion), repeats)
        pose = draw_pose(start, np.random.default_rng(0))
        t_exact = best(lambda: exact_contact(start, motion, pose), repeats)
        history, stops = check_against_samples(start, motion, samples=samples)
        k = 1.0 / IN if motion.kind == "TRANSLATION" else 1.0
        unit = "in" if motion.kind == "TRANSLATION" else "rad"
        lo = min(c.earliest for c in history.contacts) * k if history.contacts else math.nan
        hi = max(c.latest for c in history.contacts) * k if history.contacts else math.nan
        d = [s.displacement * k for s in stops if math.isfinite(s.displacement)]
        sampled = f"{min(d):.4f}..{max(d):.4f} {unit}" if d else "none"
        print(f"{name:26} {t_hist:10.3f} {t_exact:9.4f} {t_hist / t_exact:7.1f} {len(history.contacts):8d} "
              f"{lo:.4f}..{hi:.4f} {unit:>3} {sampled:>22}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
