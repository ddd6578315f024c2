"""The compiled Inoue program on the physical backend (issue 12's acceptance).

``lama compile examples/inoue/plan.lama`` writes a program; this runs it, and
the hand-written ``examples/inoue/peg.llama`` beside it, over the same seeds
with :mod:`benchmarks.campaign_inoue`'s trial (the same runner as ``lama run
... --backend physics --seed N``; a trial assembles when FITS-IN holds at the
end and the penetration between the parts stayed below 0.2 x the clearance),
and prints the compiled parameters beside the hand-written ones.

    python benchmarks/campaign_compiled.py --seeds 20 --workers 2
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import campaign_inoue  # noqa: E402

from lama.feedback.compile import compile_plan  # noqa: E402

PLAN = campaign_inoue.EXAMPLES / "plan.lama"


def parameters(compiled) -> list[tuple[str, str]]:
    """(parameter, value) of the compiled program, as docs/compile.md tabulates them."""
    inst = compiled.steps[0].instance
    rows = [(d.name, d.value_text(compiled.unit)) for d in inst.thresholds.decisions]
    rows += [(f"{at} {d.name}", d.value_text(compiled.unit)) for at, d in inst.decisions]
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--hand-written", action="store_true", help="also run examples/inoue/peg.llama on the same seeds")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    compiled = compile_plan(PLAN)
    for name, value in parameters(compiled):
        sys.stdout.write(f"  {name:32s} {value}\n")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "inoue.llama"
        path.write_text(compiled.text)
        programs = str(path) + (",inoue" if args.hand_written else "")
        rest = ["--seeds", str(args.seeds), "--first-seed", str(args.first_seed), "--workers", str(args.workers),
                "--programs", programs] + (["--json", args.json] if args.json else [])
        return campaign_inoue.main(rest)


if __name__ == "__main__":
    raise SystemExit(main())
