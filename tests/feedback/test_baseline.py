"""lama compile --no-feedback: the plan by position alone (thesis I.1, V.1; issue 13.2).

The baseline program's shape (no check, no force strategy, every motion bounded
by EMERGENCY-STOP alone, the feedback compile's hole frame, the nominal final
depth from the cell's geometry), its text reading back, and what it does on the
kinematic backend: at sampled seeds the hand's positioning error (0.005 in)
exceeds the clearance (0.0005 in), so the pin stops on the rim at
EMERGENCY-STOP and nothing notices (an undetected failure); at the nominal pose
it goes in.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from lama.cli import main
from lama.constraints.placement import build_world
from lama.constraints.relations import Ref, Relation
from lama.errors import LamaPlanningError
from lama.feedback.baseline import compile_baseline
from lama.feedback.compile import compile_plan
from lama.llama import read_file, read_program
from lama.llama import tree as T
from lama.read import load
from lama.sim.start import Sampling
from lama.units import INCH, LENGTH_UNITS
from lama.verify.trial import Goal, Trial, run_trial

ROOT = Path(__file__).resolve().parents[2]
INOUE = ROOT / "src" / "lama" / "examples" / "inoue"
PLAN = INOUE / "plan.lama"
SHAFT = Path(__file__).resolve().parent / "data" / "shaft" / "plan.lama"
PISTON = ROOT / "src" / "lama" / "examples" / "piston" / "plan.lama"
GOAL = Goal(Relation("FITS-IN", (Ref(("PIN",)), Ref(("BLOCK", "HOLE")))), "(FITS-IN [PIN] [BLOCK HOLE])")


@pytest.fixture(scope="module")
def baseline():
    return compile_baseline(PLAN)


@pytest.fixture(scope="module")
def world():
    model = load(INOUE / "cell.lama")
    return build_world(model.cell, dict(model.parts))[0]


def _nodes(program, kind):
    return [n for f in program.forms for n in T.walk(f) if isinstance(n, kind)]


def test_the_baseline_has_no_check_and_every_motion_is_bounded_by_emergency_stop_alone(baseline):
    p = baseline.program
    assert not _nodes(p, T.Cond) and not _nodes(p, T.Contact) and not _nodes(p, T.Error) and not _nodes(p, T.Defun)
    motions = _nodes(p, T.Motion)
    assert len(motions) == 1
    for m in motions:
        assert m.mode == "WHILE"  # no WITH: no compliance, no force strategy
        tests = [t for t in T.walk(m.condition) if isinstance(t, T.ForceTest)]
        assert [(t.force, t.op, t.threshold) for t in tests] == [("XFORCE", "<", T.Var("EMERGENCY-STOP"))]
    assert [b for _, b in baseline.bounds] == [19.2]  # the feedback compile's EMERGENCY-STOP
    assert "COND" not in baseline.text and "CONTACT?" not in baseline.text and "ERROR" not in baseline.text
    assert read_program(baseline.text, str(PLAN)) == p


def test_the_baseline_moves_in_the_feedback_compiles_hole_frame_to_the_nominal_depth(baseline):
    feedback = compile_plan(PLAN)
    s, inst = baseline.steps[0], feedback.steps[0].instance
    assert s.origin == pytest.approx(tuple(inst.reference.frame.translation), abs=1e-12) and s.yaw == inst.reference.yaw
    # the front from 0.1 in before the mouth to the hole's bottom, 0.4 in in
    assert s.travel == pytest.approx(inst.geometry.tip_distance + inst.geometry.depth)
    assert s.travel == pytest.approx(0.5 * INCH)
    (m,) = _nodes(baseline.program, T.Motion)
    assert (m.verb, m.axis, m.amount) == ("CHANGE", "X", T.Num(0.5))
    reff = next(f for f in baseline.program.forms if isinstance(f, T.SetQ) and f.name == "LOCAL-REFF")
    assert "(INCH (-0.25 0.0 1.5))" in baseline.text and reff.value.name == "REFF"


def test_a_turned_hole_in_millimetres_keeps_its_frame_and_depth():
    b = compile_baseline(SHAFT)
    f = compile_plan(SHAFT).steps[0].instance
    assert b.unit == "MM" and b.steps[0].yaw == pytest.approx(f.reference.yaw)
    assert b.steps[0].travel == pytest.approx(f.geometry.tip_distance + f.geometry.depth)
    assert "(CHANGE X BY 17.0 WHILE (XFORCE < EMERGENCY-STOP))" in b.text
    assert b.steps[0].travel == pytest.approx(17.0 * LENGTH_UNITS["MM"])


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_the_baseline_fails_undetected_where_the_positioning_error_exceeds_the_clearance(baseline, world, seed):
    r = run_trial(Trial(baseline.program, world, (GOAL,), backend="kinematic", seed=seed, unit="INCH"))
    assert not r.assembled and not r.raised_by_program, (r.outcome, r.message)


def test_the_baseline_assembles_at_the_nominal_pose(baseline, world):
    # position alone works where there is no error: the failures above are the error's, not the program's
    r = run_trial(Trial(baseline.program, world, (GOAL,), backend="kinematic", seed=0, sampling=Sampling.none(),
                        unit="INCH"))
    assert r.assembled, (r.outcome, r.message, r.goals[0].verdict.render("INCH"))


def test_the_hand_written_position_only_program_fails_at_the_same_seeds_but_detects_it(baseline, world):
    hand = read_file(str(INOUE / "position-only.llama"))
    for seed in (0, 1):
        mine = run_trial(Trial(baseline.program, world, (GOAL,), backend="kinematic", seed=seed, unit="INCH"))
        theirs = run_trial(Trial(hand, world, (GOAL,), backend="kinematic", seed=seed, unit="INCH"))
        assert not mine.assembled and not theirs.assembled
        # the hand-written one checks CONTACT? at the bottom; the compiled baseline checks nothing
        assert theirs.raised_by_program and not mine.raised_by_program


def test_steps_the_feedback_compile_does_not_do_are_refused_naming_the_step():
    with pytest.raises(LamaPlanningError, match=r"\(PISTON-SUBASSEMBLY 1\).*INSERT.*found GRASP"):
        compile_baseline(PISTON)


def test_cli_compile_no_feedback_writes_the_program(tmp_path, capsys):
    out = tmp_path / "baseline.llama"
    assert main(["compile", str(PLAN), "--no-feedback", "-o", str(out)]) == 0
    assert "1 motions, every one force-bounded" in capsys.readouterr().out
    assert read_file(str(out)) == read_program(compile_baseline(PLAN).text, str(out))
    assert main(["compile", str(PLAN), "--no-feedback", "--explain", str(tmp_path / "x.md")]) == 2
    assert "--no-feedback" in capsys.readouterr().err


def test_position_alone_assembles_where_the_clearance_exceeds_the_error_and_not_where_it_is_tight(capsys):
    # the thesis's argument (I.1) on a cell nobody tuned it to: the loose shaft goes in by position,
    # the tight one (0.0127 mm clearance, below the error) stops on the bore's rim unnoticed
    loose = Path(__file__).resolve().parent / "data" / "shaft-loose" / "plan.lama"
    for plan, says in ((loose, "baseline {} on kinematic: 2/2 assembled"),
                       (SHAFT, "baseline {} on kinematic: 0/2 assembled")):
        assert main(["verify", str(plan), "--trials", "2", "--backend", "kinematic", "--baseline"]) == 0
        assert says.format(plan) in capsys.readouterr().out
