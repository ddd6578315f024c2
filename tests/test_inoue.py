"""Inoue's insertion in LLAMA on the physical backend: a few real trials (issue 4),
and ``lama run`` giving what the library's trial gives for the same seed (issue 9).

The campaign is benchmarks/campaign_inoue.py: `lama run examples/inoue/peg.llama
--cell examples/inoue/cell.lama --backend physics --seed N --goal '(FITS-IN [PIN]
[BLOCK HOLE])'` for many N; CI runs a few seeds of it and one of the baseline.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from lama.cli import load_world
from lama.llama import read_file
from lama.read.relations import read_relation
from lama.read.sexpr import parse
from lama.verify.trial import Goal, Trial, run_trial

ROOT = Path(__file__).resolve().parents[1]
CLEARANCE = (0.081 - 0.0805) * 0.0254
GOAL = "(FITS-IN [PIN] [BLOCK HOLE])"
CELL = ROOT / "examples" / "inoue" / "cell.lama"


def run(program, seed):
    r = subprocess.run(
        [sys.executable, "-m", "lama.cli", "run", f"examples/inoue/{program}", "--cell", "examples/inoue/cell.lama",
         "--backend", "physics", "--seed", str(seed), "--goal", GOAL, "--json"],
        cwd=ROOT, capture_output=True, text=True, timeout=300)
    return r.returncode, json.loads(r.stdout)


def model_unit():
    return load_world(str(CELL))[0].unit


def library(program, seed):
    model, world, _ = load_world(str(CELL))
    goal = Goal(read_relation(parse(GOAL, "<goal>")[0], model.unit), GOAL)
    return run_trial(Trial(read_file(ROOT / "examples" / "inoue" / program), world, (goal,), backend="physics",
                           seed=seed, unit=model.unit))


@pytest.mark.parametrize("seed", [0, 7])
def test_drop_into_mate_push_into_assembles_without_false_penetration(seed):
    code, doc = run("peg.llama", seed)
    assert code == 0 and doc["outcome"] == "assembled", doc
    assert doc["goals"][0]["holds"]
    assert doc["penetration_between_parts_m"] < 0.2 * CLEARANCE
    # The library's trial of the same seed: the same outcome, the same penetration, bit for bit.
    r = library("peg.llama", seed)
    assert r.outcome.value == doc["outcome"]
    assert r.penetration_between_parts == doc["penetration_between_parts_m"]
    assert r.penetration.deepest == doc["penetration_m"]
    assert len(r.trace) == doc["motions"]


@pytest.mark.parametrize("seed", [3, 11, 19])
def test_lama_run_and_the_library_agree_on_the_same_seed(seed):
    code, doc = run("peg.llama", seed)
    r = library("peg.llama", seed)
    assert (code == 0) == r.assembled and r.outcome.value == doc["outcome"]
    assert r.penetration_between_parts == doc["penetration_between_parts_m"]
    assert r.penetration.deepest == doc["penetration_m"]
    assert r.start.to_dict(model_unit()) == doc["start"]


def test_position_only_does_not_assemble():
    code, doc = run("position-only.llama", 0)
    assert code == 1 and doc["outcome"] != "assembled"
