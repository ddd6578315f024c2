"""Inoue's peg-in-hole insertion on the physical backend: a seeded campaign of trials.

Thesis V.1.1 (fig. 5.2, Inoue's program) and fig. 1.10 (the strategy as LAMA
holds it): DROP-INTO (tilt about R, shift in Y, land in X), MATE (find the
hole's edges in Z, centre, make contact in Y, rotate back with Z and Y
complying), PUSH-INTO (push in X with Y, Z and R complying).  The feedback
program is ``examples/inoue/peg.llama`` and the baseline ``position-only.llama``
(straight in by position), both in LLAMA, on ``examples/inoue/cell.lama``
(the pin in the hand, the block in the vise, as the cell states its start).

Every trial is one :func:`lama.verify.trial.run_trial` -- the same runner as
``lama run`` -- so seed N here is ``lama run PROGRAM --cell CELL --backend
physics --seed N``: the cell's declared uncertainty (the block's UNCERTAINTY
with the vise, the manipulator's ACCURACY, the sensor's bias) is drawn once
from the seed by :func:`lama.sim.start.draw_start`.  A trial assembles when
the program ends without an ERROR, the pin is fully in the hole (FITS-IN on
the final world, within :data:`FITS_LENGTH_TOL` and the lean a pin fully in
the hole can have) and the geometric penetration between the parts stayed
below :data:`PENETRATION_LIMIT` times the clearance (PHYSICS.md: a soft
contact's false pass sinks the pin 70-120 um into the walls).

    python benchmarks/campaign_inoue.py --seeds 40 --workers 2

Each program's success rate is printed with its Wilson 95 % interval and the
seeds it ran.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from lama.constraints.placement import build_world
from lama.constraints.relations import Ref, Relation
from lama.llama import read_file
from lama.read import load
from lama.sim.physics import PhysicsOptions
from lama.units import INCH
from lama.verify.trial import Goal, Trial, run_trial
from lama.verify.stats import wilson

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "lama" / "examples" / "inoue"
CELL = EXAMPLES / "cell.lama"
PROGRAMS = {"inoue": EXAMPLES / "peg.llama", "position": EXAMPLES / "position-only.llama"}

#: Success: the geometric penetration of the parts below this fraction of the
#: radial clearance all along.
PENETRATION_LIMIT = 0.2
#: ... and FITS-IN on the final state within FITS_LENGTH_TOL (metres: the pin's
#: tip within one RESOLUTION step, 0.001 in, of the hole's bottom, which no
#: encoder reading could tell apart) and the angle a pin fully in the hole can
#: lean, 2 (clearance + the penetration allowed) / depth.
FITS_LENGTH_TOL = 0.001 * INCH

FITS = Relation("FITS-IN", (Ref(("PIN", "PIN-BODY")), Ref(("BLOCK", "HOLE"))))


def _cell():
    model = load(CELL)
    world, _ = build_world(model.cell, dict(model.parts))
    return model, world


def trial(args) -> dict:
    """One seed, one program: the trial's outcome as plain numbers (micrometres)."""
    seed, program, grasp = args
    model, world = _cell()
    hole = world.resolve(("BLOCK", "HOLE"))[0].obj.primitive
    pin = world.resolve(("PIN", "PIN-BODY"))[0].obj.primitive
    clearance = hole.radius - pin.radius
    lean = 2.0 * (1.0 + PENETRATION_LIMIT) * clearance / hole.length
    goal = Goal(FITS, "(FITS-IN [PIN PIN-BODY] [BLOCK HOLE])", length_tol=FITS_LENGTH_TOL, angle_tol=lean)
    t = Trial(read_file(PROGRAMS.get(program, program)), world, (goal,), backend="physics", seed=seed,
              options=PhysicsOptions(grasp=grasp), max_penetration=PENETRATION_LIMIT * clearance, unit=model.unit)
    r = run_trial(t)
    block = r.start.world.parts["BLOCK"].pose.translation - world.parts["BLOCK"].pose.translation
    return {
        "seed": seed, "program": program, "grasp": grasp, "outcome": r.outcome.value, "assembled": r.assembled,
        "message": r.message, "fits": r.goals[0].holds, "detail": r.goals[0].verdict.render("INCH"),
        "penetration_um": r.penetration_between_parts * 1e6, "motions": len(r.trace),
        "steps": [(rec.text[:40], rec.result.termination.value, round(rec.result.duration, 4)) for rec in r.trace],
        "simulated_s": r.simulated_s, "wall_s": r.wall_s,
        "errors": {"hand_um": [e * 1e6 for e in r.start.hand_error], "block_um": [float(v) * 1e6 for v in block]},
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--grasp", default="friction", choices=("friction", "weld", "rigid"))
    ap.add_argument("--programs", default="inoue,position",
                    help="comma-separated: " + ", ".join(PROGRAMS) + ", or paths of LLAMA programs")
    ap.add_argument("--json", default=None, help="write every trial here")
    args = ap.parse_args(argv)
    programs = args.programs.split(",")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(s, p, args.grasp) for s in seeds for p in programs]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(trial, jobs))
    wall = time.perf_counter() - t0
    out = sys.stdout
    for p in programs:
        rows = [r for r in results if r["program"] == p]
        ok = sum(r["assembled"] for r in rows)
        lo, hi = wilson(ok, len(rows))
        pens = [r["penetration_um"] for r in rows]
        out.write(f"{p:9s} grasp={args.grasp}: {ok}/{len(rows)} assembled (95% interval {lo:.2f}-{hi:.2f}), "
                  f"seeds {seeds.start}-{seeds.stop - 1}; penetration between parts max {max(pens):.2f} um, "
                  f"median {float(np.median(pens)):.2f} um; simulated {sum(r['simulated_s'] for r in rows):.1f} s, "
                  f"wall {sum(r['wall_s'] for r in rows):.1f} s\n")
        for r in rows:
            if not r["assembled"]:
                out.write(f"  seed {r['seed']}: {r['outcome']}: {r['message'] or r['detail']} "
                          f"(penetration {r['penetration_um']:.2f} um)\n")
    out.write(f"campaign wall time {wall:.1f} s on {args.workers} workers\n")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
