"""Trials per minute of ``lama verify`` (issue 13, deliverable 5).

Runs the same campaign ``lama verify`` runs (:mod:`lama.verify.campaign`, one
:func:`lama.verify.trial.run_trial` per seed) for the Inoue cell -- the
hand-written ``examples/inoue/peg.llama`` and the program compiled from
``examples/inoue/plan.lama`` -- and for the piston plan (``examples/piston/
plan.lama``, fig. 1.8) when it compiles, and prints, for each, the trials per
minute of wall time, the wall and simulated seconds per trial and their ratio,
beside the issue's old figure (a physical Inoue trial took about 4 s of wall
time, 2.1 simulated seconds per wall second: 15 trials a minute on one core).

    python benchmarks/bench_verify.py --trials 4 --workers 1 [--backend physics]

The figures depend on the machine and on what else runs on it: compare runs
made on the same machine in the same minute.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from lama.errors import LamaError
from lama.verify.campaign import ASSEMBLED, Campaign, Subject, run_campaign

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "lama" / "examples"
FITS = "(FITS-IN [PIN] [BLOCK HOLE])"
#: The issue's figure before any work on speed: seconds of wall time a physical
#: Inoue trial took, and simulated seconds per wall second.
OLD_WALL_PER_TRIAL = 4.0
OLD_SIM_PER_WALL = 2.1


def _compiled(plan: Path) -> tuple[Subject | None, str]:
    from lama.feedback.compile import compile_plan

    try:
        c = compile_plan(plan)
    except LamaError as e:
        return None, str(e).splitlines()[0]
    return Subject("program", c.text, str(plan)), ""


def cases() -> list[tuple[str, Campaign | None, str]]:
    """(name, campaign or None, why not)."""
    inoue = EXAMPLES / "inoue"
    out = [("inoue peg.llama", Campaign((Subject("program", (inoue / "peg.llama").read_text(), str(inoue / "peg.llama")),),
                                        str(inoue / "cell.lama"), (FITS,)), "")]
    for name, plan in (("inoue plan.lama", inoue / "plan.lama"), ("piston plan.lama", EXAMPLES / "piston" / "plan.lama")):
        subject, why = _compiled(plan)
        out.append((name, Campaign((subject,), str(plan)) if subject else None, why))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=4)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--backend", default="physics", choices=("physics", "kinematic"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    out = sys.stdout
    out.write(f"old figure (issue 13): {OLD_WALL_PER_TRIAL:.1f} s wall per physical Inoue trial, "
              f"{60.0 / OLD_WALL_PER_TRIAL:.1f} trials/min per core, {OLD_SIM_PER_WALL} simulated s per wall s\n")
    for name, campaign, why in cases():
        if campaign is None:
            out.write(f"{name}: not run, it does not compile yet: {why}\n")
            continue
        from dataclasses import replace

        campaign = replace(campaign, backend=args.backend)
        t0 = time.perf_counter()
        rows = run_campaign(campaign, range(args.seed, args.seed + args.trials), workers=args.workers)
        wall = time.perf_counter() - t0
        per = sum(r["wall_s"] for r in rows) / len(rows)
        sim = sum(r["simulated_s"] for r in rows) / len(rows)
        ok = sum(r["kind"] == ASSEMBLED for r in rows)
        out.write(f"{name} on {args.backend}: {len(rows)} trials in {wall:.1f} s on {args.workers} workers: "
                  f"{60.0 * len(rows) / wall:.1f} trials/min ({60.0 / per:.1f} per core from the trials' own "
                  f"wall time, old {60.0 / OLD_WALL_PER_TRIAL:.1f}); {per:.2f} s wall and {sim:.2f} s simulated per "
                  f"trial ({sim / per:.2f} simulated s per wall s); {ok}/{len(rows)} assembled\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
