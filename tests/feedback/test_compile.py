"""lama compile, the Inoue slice of the Feedback Planner (issue 12; docs/compile.md).

The compiled program of examples/inoue/plan.lama: its numbers come from the
cell (the legal shift's midpoint, the landing past the last possible desired
contact, PUSH-INTO complying in R, MATE's hook check), every motion is
force-bounded, every statement has an origin, the printed text reads back to
the same tree and equals the golden program; it assembles on the kinematic
backend at the nominal pose and from sampled seeds, and on the physical one
from one seed; a peg larger than its hole fails with exit 1 naming the step
and the radii.

The golden program is refreshed only on request:
``LAMA_REFRESH_GOLDEN=1 python -m pytest tests/feedback/test_compile.py -k golden``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from lama.constraints.placement import build_world
from lama.constraints.relations import Ref, Relation
from lama.feedback.codegen import at
from lama.feedback.compile import compile_plan, force_bounds
from lama.feedback.instantiate import InstantiationError
from lama.llama import read_program, to_text
from lama.llama import tree as T
from lama.read import load
from lama.sim.start import Sampling
from lama.units import INCH
from lama.verify.trial import Goal, Trial, run_trial

ROOT = Path(__file__).resolve().parents[2]
INOUE = ROOT / "src" / "lama" / "examples" / "inoue"
PLAN = INOUE / "plan.lama"
GOLDEN = Path(__file__).resolve().parent / "golden" / "inoue.llama"
BIG_PEG = Path(__file__).resolve().parent / "data" / "big-peg" / "plan.lama"
GOAL = Goal(Relation("FITS-IN", (Ref(("PIN",)), Ref(("BLOCK", "HOLE")))), "(FITS-IN [PIN] [BLOCK HOLE])")


@pytest.fixture(scope="module")
def compiled():
    return compile_plan(PLAN)


@pytest.fixture(scope="module")
def world():
    model = load(INOUE / "cell.lama")
    return build_world(model.cell, dict(model.parts))[0]


def _decision(compiled, at_, name):
    return next(d for a, d in compiled.steps[0].instance.decisions if a == at_ and d.name == name)


def test_the_chooser_takes_peg_in_hole_and_the_frame_is_the_holes(compiled):
    s = compiled.steps[0]
    assert s.choice.expansion.name == "PEG-IN-HOLE"
    ref = s.instance.reference
    assert ref.frame.translation == pytest.approx([-0.25 * INCH, 0.0, 1.5 * INCH], abs=1e-12)
    assert ref.yaw == 0.0
    g = s.instance.geometry
    assert g.clearance == pytest.approx(0.0005 * INCH)
    assert g.tip_distance == pytest.approx(0.1 * INCH)


def test_the_shift_is_at_least_the_lateral_error_and_keeps_the_corner_over_the_mouth(compiled):
    g = compiled.steps[0].instance.geometry
    shift = _decision(compiled, "DROP SHIFT", "distance").value
    assert abs(shift) >= g.lateral_error  # PHYSICS.md
    # the leading corner after the 0.1 rad tilt about the hand's axis 0.5 in behind the front
    import math
    corner = 0.5 * INCH * math.sin(0.1) - g.peg_radius * math.cos(0.1)
    assert abs(corner + shift) <= g.hole_radius - g.lateral_error  # fig. 5.11b
    tip = 0.5 * INCH * math.sin(0.1)
    assert tip + shift >= g.lateral_error  # LEFT-OF under the error


def test_the_landing_goes_past_the_last_desired_contact(compiled):
    (h,) = [h for a, h in compiled.steps[0].instance.histories if a == "DROP LANDING"]
    (c,) = h.desired
    assert c.world == "BLOCK"
    d = _decision(compiled, "DROP LANDING", "distance").value
    assert d > c.latest
    # the tip 0.1 in in front of the face, the rim 0.0805 sin 0.1 behind it
    assert c.earliest < 0.1 * INCH < c.latest


def test_every_motion_is_fully_specified_and_force_bounded(compiled):
    motions = [n for f in compiled.program.forms for n in T.walk(f) if isinstance(n, T.Motion)]
    assert len(motions) == len(compiled.bounds) == 12
    assert all(m.mode in ("WHILE", "WITH") for m in motions)
    es = 0.8 * 0.8 * 2 * 15.0
    assert all(0 < b <= es for _, b in compiled.bounds)
    push = [m for m in motions if m.mode == "WITH" and m.axis == "X"][0]
    complying = {t.force for t in T.walk(push.condition) if isinstance(t, T.ForceTest)}
    assert complying == {"XFORCE", "YFORCE", "ZFORCE", "RFORCE"}  # PUSH-INTO complies in R (PHYSICS.md)


def test_the_force_check_refuses_an_unbounded_motion(compiled):
    from lama.errors import LamaInternalError

    forms = list(compiled.program.forms)
    forms.append(T.Motion("CHANGE", "X", T.Num(0.1), "WHILE", T.ForceTest("XFORCE", "<", T.Num(50.0))))
    with pytest.raises(LamaInternalError, match="at no more than EMERGENCY-STOP"):
        force_bounds(T.Program(compiled.program.unit, tuple(forms)))
    forms[-1] = T.Motion("CHANGE", "X", T.Num(0.1), None, None)
    with pytest.raises(LamaInternalError, match="fully specified"):
        force_bounds(T.Program(compiled.program.unit, tuple(forms)))


def test_mate_backs_off_when_both_probes_stop_together(compiled):
    mate = compiled.program.defuns()["MATE"]
    hooks = [n for n in mate.body if isinstance(n, T.Cond) and isinstance(n.clauses[0].test, T.Call)]
    (hook,) = hooks
    body = hook.clauses[0].body
    assert isinstance(body[0], T.Motion) and body[0].axis == "X" and body[0].amount.value < 0
    assert [b.axis for b in body if isinstance(b, T.Motion)] == ["X", "Z", "Z"]


def test_origins_name_the_plan_step_and_strategy_step_and_read_back(compiled):
    p = compiled.program
    assert read_program(to_text(p)) == p
    assert compiled.text == to_text(p)
    assert set(p.defuns()) == {"DROP-INTO", "MATE", "PUSH-INTO", "PEG-IN-HOLE"}
    addressed = {a for a, _ in compiled.generated.origins}
    for i, f in enumerate(p.forms):
        if isinstance(f, T.Defun):
            assert {(i, j) for j in range(len(f.body))} <= addressed
        else:
            assert (i,) in addressed
    for a, o in compiled.generated.origins:
        assert o.plan_step == "(PIN-INTO-BLOCK 1)" and o.plan_span is not None
        node = at(p, a)
        assert "(PIN-INTO-BLOCK 1" in node.comment
        if isinstance(node, T.Motion):
            assert o.strategy_span is not None and o.strategy_step and o.decisions
            assert all(d.reason for d in o.decisions)


def test_golden_program(compiled):
    if os.environ.get("LAMA_REFRESH_GOLDEN"):
        GOLDEN.write_text(compiled.text)
    assert compiled.text == GOLDEN.read_text(), "refresh with LAMA_REFRESH_GOLDEN=1 after checking the diff"


@pytest.mark.parametrize("seed, sampling", [(0, Sampling.none()), (0, Sampling()), (1, Sampling()), (2, Sampling()),
                                            (7, Sampling())])
def test_the_compiled_program_assembles_on_the_kinematic_backend(compiled, world, seed, sampling):
    r = run_trial(Trial(compiled.program, world, (GOAL,), backend="kinematic", seed=seed, sampling=sampling,
                        unit="INCH"))
    assert r.assembled, (r.outcome, r.message, r.goals[0].verdict.render("INCH"))


def test_the_compiled_program_assembles_on_the_physical_backend(compiled, world):
    clearance = 0.0005 * INCH
    r = run_trial(Trial(compiled.program, world, (GOAL,), backend="physics", seed=3, unit="INCH",
                        max_penetration=0.2 * clearance))
    assert r.assembled, (r.outcome, r.message)
    assert r.penetration_between_parts < 0.2 * clearance


def test_a_peg_larger_than_its_hole_fails_naming_the_step_and_the_radii():
    with pytest.raises(InstantiationError) as e:
        compile_plan(BIG_PEG)
    assert e.value.step == "(PIN-INTO-BLOCK 1)" and e.value.span.line == 7
    assert "0.09 in" in str(e.value) and "0.081 in" in str(e.value) and "empty" in str(e.value)


def test_cli_compile_writes_the_program_and_the_explanation(tmp_path):
    out, md = tmp_path / "inoue.llama", tmp_path / "inoue.md"
    p = subprocess.run([sys.executable, "-m", "lama.cli", "compile", str(PLAN), "-o", str(out), "--explain", str(md)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert read_program(out.read_text()) == compile_plan(PLAN).program
    text = md.read_text()
    assert "PEG-IN-HOLE" in text and "DROP LANDING" in text and "desired, unavoidable" in text
    bad = subprocess.run([sys.executable, "-m", "lama.cli", "compile", str(BIG_PEG)], capture_output=True, text=True)
    assert bad.returncode == 1
    assert "plan.lama:7:3: (PIN-INTO-BLOCK 1)" in bad.stderr and "0.09 in" in bad.stderr
