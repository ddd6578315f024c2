"""A physical campaign of any compiled INSERT plan (issue 12's acceptance, for the plans besides Inoue's).

``benchmarks/campaign_compiled.py`` runs the Inoue plan on the Inoue cell; this runs the program
``lama compile PLAN`` writes on the plan's own cell with the same judgement as
``benchmarks/campaign_inoue.py``: a trial assembles when FITS-IN of the step's peg in its hole holds
at the end (within one RESOLUTION along the axis, and the lean a peg fully in may have) and the
penetration between the parts stayed below 0.2 x the radial clearance all along.  Seed N is
``lama run PROGRAM --cell CELL --backend physics --seed N``.

    python tests/feedback/campaign_plan.py tests/feedback/data/shaft/plan.lama --seeds 10 --workers 2
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor

from lama.constraints.placement import build_world
from lama.constraints.relations import Relation
from lama.feedback.compile import compile_plan
from lama.read.model import load_plan
from lama.units import LENGTH_UNITS
from lama.verify.trial import Goal, Trial, run_trial
from lama.verify.stats import wilson

#: As benchmarks/campaign_inoue.py: the penetration bound, a fraction of the radial clearance.
PENETRATION_LIMIT = 0.2


def _trial(args) -> dict:
    plan_path, seed = args
    compiled = compile_plan(plan_path)
    plan, model = load_plan(plan_path)
    world, _ = build_world(model.cell, dict(model.parts))
    step = plan.steps[0]
    g = compiled.steps[0].instance.geometry
    lean = 2.0 * (1.0 + PENETRATION_LIMIT) * g.clearance / g.depth
    goal = Goal(Relation("FITS-IN", (step.peg, step.hole)), f"(FITS-IN {step.peg} {step.hole})",
                length_tol=world.manipulator.resolution, angle_tol=lean)
    r = run_trial(Trial(compiled.program, world, (goal,), backend="physics", seed=seed,
                        max_penetration=PENETRATION_LIMIT * g.clearance, unit=compiled.unit))
    return {"seed": seed, "outcome": r.outcome.value, "assembled": r.assembled, "message": r.message,
            "detail": r.goals[0].verdict.render(compiled.unit), "penetration_um": r.penetration_between_parts * 1e6,
            "motions": len(r.trace), "simulated_s": r.simulated_s, "wall_s": r.wall_s,
            "bound_um": PENETRATION_LIMIT * g.clearance * 1e6}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plan")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    compiled = compile_plan(args.plan)
    u = compiled.unit
    for d in compiled.steps[0].instance.thresholds.decisions:
        sys.stdout.write(f"  {d.name:32s} {d.value_text(u)}\n")
    for at, d in compiled.steps[0].instance.decisions:
        sys.stdout.write(f"  {at + ' ' + d.name:32s} {d.value_text(u)}\n")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(_trial, [(args.plan, s) for s in seeds]))
    for r in rows:
        sys.stdout.write(f"seed {r['seed']:3d} {r['outcome']:14s} pen {r['penetration_um']:.3f} um "
                         f"(bound {r['bound_um']:.3f}) motions {r['motions']} sim {r['simulated_s']:.2f} s "
                         f"wall {r['wall_s']:.1f} s {r['message']}\n")
    k = sum(r["assembled"] for r in rows)
    lo, hi = wilson(k, len(rows))
    pens = sorted(r["penetration_um"] for r in rows)
    sys.stdout.write(f"assembled {k}/{len(rows)} (Wilson 95 % {lo:.2f}-{hi:.2f}); penetration max "
                     f"{pens[-1]:.3f} um, median {pens[len(pens) // 2]:.3f} um; unit {u} "
                     f"({LENGTH_UNITS[u]} m)\n")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0 if k == len(rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
