"""Deciding predicted errors: ``lama compile PLAN --decisions FILE`` (thesis V.3.2, V.6; issue 12.7).

tests/feedback/data/decide: Inoue's cell with a post behind the hand's +y finger, which the
finger may meet near the end of DROP-INTO's tilt (by the hand's error): an accidental contact
at ``(PIN-INTO-BLOCK 1 DROP ROTATE)``; the shift, along the post's face, may touch it from its
start (``... DROP SHIFT``); MATE's hook (``... MATE EDGE-``) and jam (``... MATE MATE``) are
predicted as in every PEG-IN-HOLE.  By default the contacts and the jam are FATAL and the hook
CORRECT (the planner's back-off); the kinematic backend meets the post from seeds 2 and 3 (the
hand's error toward it), so the default program stops there with the contact's ERROR, and the
program that IGNOREs it assembles.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from lama.constraints.placement import build_world
from lama.constraints.relations import Ref, Relation
from lama.errors import LamaModelError
from lama.feedback.compile import compile_plan, load_decisions
from lama.feedback.decisions import DEFAULTS
from lama.feedback.report import explain
from lama.llama import read_program, to_text
from lama.llama import tree as T
from lama.read import load
from lama.sim.start import Sampling
from lama.verify.trial import Goal, Trial, run_trial

DATA = Path(__file__).resolve().parent / "data" / "decide"
PLAN = DATA / "plan.lama"
INOUE = Path(__file__).resolve().parents[2] / "src" / "lama" / "examples" / "inoue" / "plan.lama"
GOAL = Goal(Relation("FITS-IN", (Ref(("PIN",)), Ref(("BLOCK", "HOLE")))), "(FITS-IN [PIN] [BLOCK HOLE])")
ROTATE, SHIFT = "(PIN-INTO-BLOCK 1 DROP ROTATE)", "(PIN-INTO-BLOCK 1 DROP SHIFT)"
HOOK, JAM = "(PIN-INTO-BLOCK 1 MATE EDGE-)", "(PIN-INTO-BLOCK 1 MATE MATE)"


def decisions_file(tmp_path, text: str, units: str = "INCH") -> Path:
    p = tmp_path / "decisions.lama"
    p.write_text(f"(UNITS {units})\n{text}\n")
    return p


def compiled_with(tmp_path, text: str, units: str = "INCH"):
    return compile_plan(PLAN, decisions=decisions_file(tmp_path, text, units))


def drop_into(c) -> tuple:
    return c.program.defuns()["DROP-INTO"].body


def after(body, axis: str):
    """The statement after the first motion of ``axis`` (its test), or None."""
    i = next(k for k, n in enumerate(body) if isinstance(n, T.Motion) and n.axis == axis)
    return body[i + 1] if i + 1 < len(body) and not isinstance(body[i + 1], T.Motion) else None


@pytest.fixture(scope="module")
def default():
    return compile_plan(PLAN)


@pytest.fixture(scope="module")
def world():
    model = load(DATA / "cell.lama")
    return build_world(model.cell, dict(model.parts))[0]


def _run(c, world, seed):
    return run_trial(Trial(c.program, world, (GOAL,), backend="kinematic", seed=seed, sampling=Sampling(), unit="INCH"))


def test_the_predicted_errors_their_defaults_and_the_undecided_list(default):
    assert DEFAULTS == {"accidental contact": "FATAL", "jam": "FATAL", "hooked": "CORRECT"}
    got = [(e.path, e.kind, e.decision, e.decided) for e in default.errors]
    assert got == [(ROTATE, "accidental contact", "FATAL", False), (SHIFT, "accidental contact", "FATAL", False),
                   (HOOK, "hooked", "CORRECT", False), (JAM, "jam", "FATAL", False)]
    assert [e.path for e in default.undecided] == [ROTATE, SHIFT, HOOK, JAM]
    assert "HAND FINGER-2 meets POST POST-BODY" in default.errors[0].what
    # FATAL: the accidental contact's branch raises an ERROR naming the step path
    test = after(drop_into(default), "R")
    (clause,) = test.clauses
    assert isinstance(clause.test, T.Contact) and isinstance(clause.body[0], T.Error)
    assert "PIN-INTO-BLOCK 1 DROP ROTATE" in clause.body[0].message.value
    doc = default.to_dict()
    assert doc["undecided"] == [ROTATE, SHIFT, HOOK, JAM]
    assert [e["decision"] for e in doc["predicted_errors"]] == ["FATAL", "FATAL", "CORRECT", "FATAL"]
    report = explain(default)
    assert "Left undecided" in report and f"- `{ROTATE}` (accidental contact)" in report


def test_inoue_without_decisions_predicts_the_hook_and_the_jam_only():
    c = compile_plan(INOUE)
    assert [(e.path, e.decision) for e in c.errors] == [(HOOK, "CORRECT"), (JAM, "FATAL")]


def test_fatal_stops_where_the_finger_meets_the_post_and_ignore_lets_it_through(tmp_path, default, world):
    for seed in (2, 3):
        r = _run(default, world, seed)
        assert r.outcome.value == "error" and "DROP ROTATE: unexpected contact of HAND with POST" in r.message
    ignored = compiled_with(tmp_path, f"(DECIDE {ROTATE} IGNORE)")
    assert after(drop_into(ignored), "R") is None  # the branch dropped: no test after the tilt
    assert [(e.path, e.decision, e.decided) for e in ignored.errors][:2] == [(ROTATE, "IGNORE", True),
                                                                             (SHIFT, "FATAL", False)]
    assert [e.path for e in ignored.undecided] == [SHIFT, HOOK, JAM]
    for seed in (2, 3):
        assert _run(ignored, world, seed).assembled


def test_a_path_may_name_the_called_strategy_and_a_shorter_path_decides_everything_inside(tmp_path):
    by_name = compiled_with(tmp_path, "(DECIDE (PIN-INTO-BLOCK 1 DROP-INTO ROTATE) IGNORE)")
    assert [e.decision for e in by_name.errors] == ["IGNORE", "FATAL", "CORRECT", "FATAL"]
    whole = compiled_with(tmp_path, "(DECIDE (PIN-INTO-BLOCK 1 DROP) IGNORE)\n"
                                    f"(DECIDE {SHIFT} FATAL)\n(DECIDE (PIN-INTO-BLOCK 1) IGNORE)")
    assert [e.decision for e in whole.errors] == ["IGNORE", "FATAL", "IGNORE", "IGNORE"]  # the longest path decides
    assert whole.undecided == ()
    mate = whole.program.defuns()["MATE"].body
    assert not [n for n in mate if isinstance(n, T.Cond) and isinstance(n.clauses[0].test, T.Call)]  # no hook check
    assert after(mate, "R") is None  # no jam test


def test_correct_puts_the_users_statements_in_the_branch(tmp_path, world):
    c = compiled_with(tmp_path, f"(DECIDE {ROTATE} (CORRECT (CHANGE R BY (RADIAN -0.005)) (SETQ BUMPED RPOS)))\n"
                                f"(DECIDE {HOOK} (CORRECT (CHANGE X BY -0.05 WHILE (XFORCE < 2))))", units="MM")
    (clause,) = after(drop_into(c), "R").clauses
    back, setq = clause.body
    # a corrective motion without WITH or WHILE is guarded by DETECT-CONTACT (no contact history)
    assert back == T.Motion("CHANGE", "R", T.Quantity("RADIAN", T.Num(-0.005)), "WHILE",
                            T.ForceTest("RFORCE", "<", T.Var("DETECT-CONTACT")))
    assert setq == T.SetQ("BUMPED", T.GetHF("RPOS"))
    hook = next(n for n in c.program.defuns()["MATE"].body if isinstance(n, T.Cond) and isinstance(n.clauses[0].test, T.Call))
    # the decisions file is in millimetres, the program in inches
    assert hook.clauses[0].body == (T.Motion("CHANGE", "X", T.Num(round(-0.05 / 25.4, 6)), "WHILE",
                                             T.ForceTest("XFORCE", "<", T.Num(2.0))),)
    assert [(e.decision, e.decided) for e in c.errors] == [("CORRECT", True), ("FATAL", False), ("CORRECT", True),
                                                          ("FATAL", False)]
    assert read_program(to_text(c.program)) == c.program
    assert all(b <= 19.2 for _, b in c.bounds)
    assert _run(c, world, 2).assembled  # turned back off the post, the rest goes as planned


def test_fatal_for_the_hook_raises_an_error_instead_of_backing_off(tmp_path):
    c = compiled_with(tmp_path, f"(DECIDE {HOOK} FATAL)")
    hook = next(n for n in c.program.defuns()["MATE"].body if isinstance(n, T.Cond) and isinstance(n.clauses[0].test, T.Call))
    (err,) = hook.clauses[0].body
    assert isinstance(err, T.Error) and "MATE EDGE-: the peg hooked" in err.message.value


@pytest.mark.parametrize("text, line_col, words", [
    ("(DECIDE (PIN-INTO-BLOCK 1 DROP FALL) IGNORE)", (2, 9), ["DROP-INTO", "FALL", "LANDING", "ROTATE", "SHIFT"]),
    ("(DECIDE (PIN-INTO-BLOCK 2 DROP ROTATE) IGNORE)", (2, 9), ["a step of PIN-INTO-BLOCK", "found 2"]),
    ("(DECIDE (ROD-ONTO-PIN 1 DROP ROTATE) IGNORE)", (2, 9), ["plan PIN-INTO-BLOCK", "ROD-ONTO-PIN"]),
    ("(DECIDE (PIN-INTO-BLOCK 1 DROP LANDING) IGNORE)", (2, 9), ["none is predicted", ROTATE]),
    ("(DECIDE (PIN-INTO-BLOCK 1 DROP ROTATE) (CORRECT (CHANGE X)))", (2, 49), ["distance of the corrective"]),
    ("(DECIDE (PIN-INTO-BLOCK 1 DROP ROTATE) (CORRECT (CHANGE X BY 0.1 WHILE (XFORCE < 50))))", (2, 82),
     ["at most EMERGENCY-STOP (19.2 N)", "50 N"]),
    ("(DECIDE (PIN-INTO-BLOCK 1 DROP ROTATE) IGNORE)\n(DECIDE (PIN-INTO-BLOCK 1 DROP-INTO ROTATE) FATAL)", (3, 1),
     ["one decision for (PIN-INTO-BLOCK 1 DROP ROTATE)"]),
])
def test_a_decision_that_names_nothing_is_refused_at_its_place(tmp_path, text, line_col, words):
    with pytest.raises(LamaModelError) as e:
        compiled_with(tmp_path, text)
    assert e.value.span is not None and (e.value.span.line, e.value.span.column) == line_col, e.value.span
    for w in words:
        assert w in str(e.value)


def test_decisions_in_the_plans_own_file_count_too(tmp_path):
    (tmp_path / "cell.lama").write_text((DATA / "cell.lama").read_text())
    plan = tmp_path / "plan.lama"
    plan.write_text(PLAN.read_text() + f"\n(DECIDE {SHIFT} IGNORE)\n")
    c = compile_plan(plan)
    assert [(e.path, e.decision) for e in c.errors if e.decided] == [(SHIFT, "IGNORE")]
    assert load_decisions(decisions_file(tmp_path, f"(DECIDE {ROTATE} IGNORE)"))[0].kind == "IGNORE"


def test_cli_compile_decisions(tmp_path):
    good = decisions_file(tmp_path, f"(DECIDE {ROTATE} IGNORE)")
    p = subprocess.run([sys.executable, "-m", "lama.cli", "compile", str(PLAN), "--decisions", str(good), "--json"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    assert doc["undecided"] == [SHIFT, HOOK, JAM]
    assert doc["predicted_errors"][0] == {**doc["predicted_errors"][0], "path": ROTATE, "decision": "IGNORE",
                                          "decided": True}
    out = tmp_path / "p.llama"
    p = subprocess.run([sys.executable, "-m", "lama.cli", "compile", str(PLAN), "--decisions", str(good), "-o", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0 and f"{SHIFT} accidental contact FATAL" in p.stdout
    bad = tmp_path / "bad.lama"
    bad.write_text("(DECIDE (PIN-INTO-BLOCK 1 DROP FALL) IGNORE)\n")
    p = subprocess.run([sys.executable, "-m", "lama.cli", "compile", str(PLAN), "--decisions", str(bad)],
                       capture_output=True, text=True)
    assert p.returncode == 2 and f"{bad}:1:9:" in p.stderr
