"""Inoue's insertion in LLAMA on the physical backend: a few real trials (issue 4).

The 20-seed campaign is `lama run examples/inoue/peg.llama --cell
examples/inoue/cell.lama --backend physics --seed N --goal '(FITS-IN [PIN]
[BLOCK HOLE])'` for N = 0..19; CI runs two seeds of it and of the baseline.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CLEARANCE = (0.081 - 0.0805) * 0.0254
GOAL = "(FITS-IN [PIN] [BLOCK HOLE])"


def run(program, seed):
    r = subprocess.run(
        [sys.executable, "-m", "lama.cli", "run", f"examples/inoue/{program}", "--cell", "examples/inoue/cell.lama",
         "--backend", "physics", "--seed", str(seed), "--goal", GOAL, "--json"],
        cwd=ROOT, capture_output=True, text=True, timeout=300)
    return r.returncode, json.loads(r.stdout)


@pytest.mark.parametrize("seed", [0, 7])
def test_drop_into_mate_push_into_assembles_without_false_penetration(seed):
    code, doc = run("peg.llama", seed)
    assert code == 0 and doc["outcome"] == "assembled", doc
    assert doc["goals"][0]["holds"]
    assert doc["penetration_between_parts_m"] < 0.2 * CLEARANCE


def test_position_only_does_not_assemble():
    code, doc = run("position-only.llama", 0)
    assert code == 1 and doc["outcome"] != "assembled"
