"""The cost of ``lama compile`` by stage, for the Inoue plan (issue 12.9).

Stages as :func:`lama.feedback.compile.compile_plan` times them: ``read``
(the plan, its cell and the strategy library read, the world built, the plan
checked), ``choose`` (the PRE-REQS of each candidate strategy), ``instantiate``
(the reference frame, the measures and the contact histories of DROP-INTO's
motions: the qualitative simulation), ``codegen`` (the LLAMA tree) and
``check`` (printing, reading back, the LLAMA check and the force bounds).
Best of ``--repeat`` runs in one process.

    python benchmarks/bench_compile.py --repeat 3
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from lama.feedback.compile import compile_plan

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "lama" / "examples"
PLANS = {"inoue": EXAMPLES / "inoue" / "plan.lama"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    for name, path in PLANS.items():
        best: dict[str, float] = {}
        totals = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            c = compile_plan(path)
            totals.append(time.perf_counter() - t)
            for k, v in c.stages.items():
                best[k] = min(best.get(k, v), v)
        stages = ", ".join(f"{k} {v * 1e3:.1f} ms" for k, v in best.items())
        sys.stdout.write(f"{name}: total best {min(totals):.3f} s (of {args.repeat}); stages best: {stages}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
