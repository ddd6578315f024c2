"""One trial (lama.verify.trial): a program on a cell with goals, drawn once from
its seed, judged; the same through the library and through ``lama run``."""

from __future__ import annotations

import dataclasses
import re
import json
import subprocess
import sys
from pathlib import Path

import pytest

from lama.constraints.relations import Ref, Relation
from lama.errors import LamaUserError
from lama.llama import read_program
from lama.sim.protocol import Forces
from lama.sim.registry import BACKENDS, backend_names, build_backend
from lama.sim.start import draw_start
from lama.units import INCH
from lama.verify.trial import Goal, Outcome, Trial, run_trial
from tests._shared import BLOCK_CELL, world_from

ROOT = Path(__file__).resolve().parents[2]

CELL = BLOCK_CELL

DESCEND = """(UNITS INCH)
(SETQ DETECT-CONTACT (NEWTON 1))
(MOVE Z TO 0 WHILE (ZFORCE < DETECT-CONTACT))
(COND ((CONTACT? Z -20 0)) (T (ERROR "no contact with the block")))
"""

ON_TABLE = Relation("AGAINST", (Ref(("BLOCK", "BOTTOM")), Ref(("TABLE", "TOP"))))
UPSIDE_DOWN = Relation("AGAINST", (Ref(("BLOCK", "TOP")), Ref(("TABLE", "TOP"))))


@pytest.fixture(scope="module")
def world():
    return world_from(CELL)


def _trial(world, text, goals=(), **kw):
    return Trial(read_program(text, "prog.llama"), world, tuple(goals), unit="INCH", **kw)


def test_a_descent_onto_the_block_assembles_and_streams_its_trace(world):
    seen = []
    r = run_trial(_trial(world, DESCEND, (Goal(ON_TABLE),), seed=3), seen.append)
    assert r.outcome is Outcome.ASSEMBLED and r.assembled and r.message == ""
    assert [g.holds for g in r.goals] == [True]
    assert len(r.trace) == 1 and tuple(seen) == r.trace
    assert r.trace[0].result.termination.value == "FORCE"
    # The guard stopped the descent at DETECT-CONTACT: the peak reading is the stop's.
    assert r.peak_forces.z == pytest.approx(1.0, rel=1e-6)
    # The block was drawn once, from the seed: it moved, within its POSITION, and the final world has it there.
    d = r.start.world.parts["BLOCK"].pose.translation - world.parts["BLOCK"].pose.translation
    assert 0 < max(abs(d[0]), abs(d[1])) <= 0.01 * INCH and d[2] == 0.0
    assert r.final.parts["BLOCK"].pose.translation.tolist() == r.start.world.parts["BLOCK"].pose.translation.tolist()
    assert r.simulated_s > 0 and r.wall_s > 0
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.outcome = Outcome.ERROR
    doc = r.to_dict("INCH")
    assert doc["outcome"] == "assembled" and doc["unit"] == "INCH" and doc["motions"] == 1
    assert json.loads(json.dumps(doc)) == doc


def test_each_outcome(world):
    assert run_trial(_trial(world, DESCEND, (Goal(UPSIDE_DOWN),))).outcome is Outcome.GOAL_NOT_MET
    e = run_trial(_trial(world, '(UNITS INCH)\n(SETQ A 1)\n(ERROR "gave up")\n'))
    assert e.outcome is Outcome.ERROR and "gave up" in e.message and e.span.line == 3
    from lama.llama.interpreter import RunOptions

    lim = run_trial(_trial(world, "(PROG () LOOP (SETQ A 1) (GO LOOP))\n", run=RunOptions(max_steps=500)))
    assert lim.outcome is Outcome.LIMIT and lim.span is not None
    # A motion the backend refuses is an ERROR at its statement, in the program's unit.
    far = run_trial(_trial(world, "(UNITS INCH)\n(CHANGE X BY 100)\n"))
    assert far.outcome is Outcome.ERROR and far.span.line == 2 and " in" in far.message
    assert not re.search(r"\d m\b", far.message), far.message


def test_a_goal_the_cell_cannot_judge_is_refused_before_anything_runs(world):
    bad = Relation("AGAINST", (Ref(("NOTHING", "TOP")), Ref(("TABLE", "TOP"))))
    with pytest.raises(LamaUserError):
        run_trial(_trial(world, DESCEND, (Goal(bad),)))


def test_the_registry_builds_every_backend_from_one_start(world):
    assert set(backend_names()) == {"kinematic", "physics"} == set(BACKENDS)
    start = draw_start(world, 4)
    for name in backend_names():
        b = build_backend(name, start)
        assert b.start is start
        for part, placed in start.world.parts.items():
            # The kinematic backend starts exactly there; the physical one after settling (a micrometre).
            assert b.world.parts[part].pose.translation == pytest.approx(placed.pose.translation, abs=2e-6)
        for axis in ("X", "Y", "Z"):
            assert b.position(axis) == pytest.approx(start.commanded[axis], abs=world.manipulator.resolution)
        assert isinstance(b.peak_forces, Forces)
    with pytest.raises(LamaUserError):
        build_backend("nonesuch", start)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "lama.cli", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
