"""benchmarks/bench_agreement.py, on the kinematic backend alone: its marks,
its motion-by-motion comparison and its report (the physical runs are the
benchmark's own business: seconds each)."""

import copy
import importlib.util
import io
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_agreement", ROOT / "benchmarks" / "bench_agreement.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.modules.pop(spec.name, None)


@pytest.fixture(scope="module")
def guarded(bench):
    """guarded-stops on the kinematic backend from seed 0: its run (plain values) and tolerances."""
    trial, world, text = bench._trial(bench.CASES["guarded-stops"], 0, "kinematic")
    return bench.run_one(trial, text), bench.tolerances(world)


def test_every_case_has_its_program_and_its_cell(bench):
    for case in bench.CASES.values():
        assert case.program.is_file() and case.cell.is_file()


def test_a_may_differ_comment_marks_its_line_and_gives_the_reason(bench):
    text = ('(CHANGE X BY 1)  ; agreement: may-differ friction decides\n'
            '(ERROR "; agreement: may-differ inside a string")\n'
            '(CHANGE Y BY 1)  ; nothing to see\n'
            '(CHANGE Z BY 1) ;; Agreement: May-Differ\n')
    assert bench.may_differ_marks(text) == {1: "friction decides", 4: "marked may-differ"}
    ramp = bench.may_differ_marks(bench.CASES["ramp-comply"].program.read_text())
    assert list(ramp) == [11] and "friction" in ramp[11]


def test_the_rotation_radius_is_the_physical_backends(bench):
    from lama.sim.physics import ROTATION_RADIUS

    assert bench.ROTATION_RADIUS == ROTATION_RADIUS


def test_a_run_compared_with_itself_agrees_and_a_refusal_on_both_is_no_difference(bench, guarded):
    run, tol = guarded
    rows = bench.compare(run, copy.deepcopy(run), tol, {})
    assert len(rows) == len(run["motions"]) and not any(r["differs"] for r in rows)
    assert all(set(m["positions"]) >= {"X", "Y", "Z", "R", "G"} for m in run["motions"] if not m["stop"])
    last = rows[-1]  # the descent past the reach: refused today, or a real motion once it is not
    if run["motions"][-1]["stop"]:
        assert last["termination"] == {"kinematic": "refused", "physics": "refused"} and last["note"]


def test_a_position_beyond_the_tolerance_differs_and_what_follows_is_carried(bench, guarded):
    run, tol = guarded
    other = copy.deepcopy(run)
    for m in other["motions"][2:]:
        if m["positions"]:
            m["positions"]["R"] += 2 * tol["R"]
    other["motions"][2]["displacements"]["R"] = other["motions"][2]["displacements"].get("R", 0.0) + 2 * tol["R"]
    rows = bench.compare(run, other, tol, {})
    assert [r["differs"] for r in rows[:4]] == [False, False, True, True]
    assert rows[2]["positions_over"] == ["R"] and not rows[2]["carried"]
    assert rows[3]["carried"]


def test_a_motion_one_backend_never_made_differs_unless_marked(bench, guarded):
    run, tol = guarded
    short = copy.deepcopy(run)
    short["motions"] = short["motions"][:3]
    short.update(outcome="error", at=run["motions"][3]["at"], message="refused")
    short["motions"].append({**copy.deepcopy(run["motions"][3]), "stop": True, "termination": "refused",
                             "positions": {}, "displacements": {}, "forces": {}, "named_forces": [],
                             "message": "refused"})
    rows = bench.compare(run, short, tol, {run["motions"][5]["line"]: "marked"})
    assert rows[3]["differs"] and rows[3]["termination"]["physics"] == "refused"
    assert rows[4]["differs"] and rows[4]["termination"]["physics"] == "not reached"
    assert rows[5]["may_differ"] == "marked"
    result = {"program": "guarded-stops", "seed": 0, "file": "f", "cell": "c", "unit": "INCH", "tolerance": tol,
              "marks": {}, "runs": {"kinematic": run, "physics": short}, "comparison": rows}
    summary = bench.summarize([result])
    total = summary["total"]
    assert total["motions"] == len(rows) and total["may_differ"] == 1
    assert total["differ"] == sum(r["differs"] for r in rows if not r["may_differ"])
    assert total["outcome_differs"] == (run["outcome"] != "error")
    out = io.StringIO()
    bench.report([result], summary, range(0, 1), out)
    text = out.getvalue()
    assert "ends differently" in text and "may differ (marked" in text and "never reached it" in text
