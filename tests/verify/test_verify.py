"""lama verify (issue 13): campaigns over seeds on the kinematic backend, their
kinds, intervals, the log and its resume, faults, the engines agreeing, the
command line; one tiny physical campaign."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from lama.cli import main
from lama.verify.campaign import (ASSEMBLED, DETECTED, UNDETECTED, Campaign, Subject, TrialLog, run_campaign,
                                  run_row, same_results, summarise)
from lama.verify.stats import newcombe, wilson

ROOT = Path(__file__).resolve().parents[2]
INOUE = ROOT / "src" / "lama" / "examples" / "inoue"
CELL = str(INOUE / "cell.lama")
PEG = str(INOUE / "peg.llama")
POSITION = str(INOUE / "position-only.llama")
PLAN = str(INOUE / "plan.lama")
FITS = "(FITS-IN [PIN] [BLOCK HOLE])"


def subject(role: str, path: str) -> Subject:
    return Subject(role, Path(path).read_text(), path)


def campaign(*, baseline: bool = False, fault: str | None = None, backend: str = "kinematic") -> Campaign:
    subjects = (subject("program", PEG),) + ((subject("baseline", POSITION),) if baseline else ())
    return Campaign(subjects, CELL, (FITS,), backend, fault)


# --- the intervals -----------------------------------------------------------------------------


def test_wilson_matches_its_closed_form_and_stays_in_the_unit_interval():
    lo, hi = wilson(20, 20)
    assert hi == 1.0 and lo == pytest.approx(0.8389, abs=1e-4)  # docs/compile.md: 20/20 -> 0.84-1.00
    lo, hi = wilson(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)
    with pytest.raises(ValueError):
        wilson(3, 2)


def test_newcombe_hybrid_matches_newcombes_worked_example():
    # Newcombe (1998), table II, example (a): 56/70 against 48/80: 0.2 (0.0524, 0.3339).
    d, lo, hi = newcombe(56, 70, 48, 80)
    assert d == pytest.approx(0.2) and lo == pytest.approx(0.0524, abs=1e-4) and hi == pytest.approx(0.3339, abs=1e-4)
    d, lo, hi = newcombe(10, 10, 0, 10)
    assert d == 1.0 and 0.5 < lo < 1.0 and hi == 1.0


# --- campaigns -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def three():
    """The feedback program and the position-only baseline over seeds 0-2, in this process."""
    c = campaign(baseline=True)
    return c, run_campaign(c, range(3), workers=1)


def test_a_campaign_reports_rates_intervals_kinds_and_seeds(three):
    c, rows = three
    assert [(r["program"], r["seed"]) for r in rows] == [(p, s) for s in range(3) for p in ("program", "baseline")]
    s = summarise(rows, c)
    prog, base = s.programs
    assert prog.counts[ASSEMBLED] == 3 and prog.interval == wilson(3, 3)
    # Straight in by position jams on the hole's rim, and the baseline's own check says so.
    assert base.counts[DETECTED] == 3 and base.seeds[DETECTED] == [0, 1, 2]
    assert s.difference == newcombe(3, 3, 0, 3)
    assert s.clearance == pytest.approx(0.0005) and prog.penetration_bound == pytest.approx(0.0001)
    assert prog.peak_forces["x"] > 1.0 and prog.wall_s > 0 and prog.simulated_s > 5
    text = s.render()
    assert "3/3 assembled" in text and "detected failure: seeds 0 1 2" in text and "Newcombe" in text


def test_a_row_is_the_trial_lama_run_gives_for_its_seed(three, capsys):
    _, rows = three
    row = next(r for r in rows if r["program"] == "baseline" and r["seed"] == 1)
    assert main(["run", POSITION, "--cell", CELL, "--seed", "1", "--goal", FITS, "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["outcome"] == row["outcome"] == "error" and doc["message"] == row["message"]
    assert doc["start"] == row["start"] and doc["simulated_s"] == row["simulated_s"]


def test_results_do_not_depend_on_the_number_of_workers(three):
    c, rows = three
    pooled = run_campaign(c, range(3), workers=2)
    assert same_results(rows, pooled)
    assert not same_results(rows, pooled[:-1])


def test_the_log_is_written_as_trials_end_and_resume_skips_them(tmp_path):
    c = campaign()
    seeds = range(2)
    log = TrialLog(tmp_path, c, seeds)
    seen = []
    run_campaign(c, range(1), on_row=lambda r: (log.append(r), seen.append(r)))
    log.close()
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert json.loads(lines[0])["lama_verify"] == 1 and len(lines) == 2 and json.loads(lines[1])["seed"] == 0
    with open(tmp_path / "trials.jsonl", "a") as f:
        f.write('{"program": "program", "seed": 1, "kin')  # killed mid-write
    from lama.errors import LamaUserError

    with pytest.raises(LamaUserError, match="--resume"):
        TrialLog(tmp_path, c, seeds)
    with pytest.raises(LamaUserError, match="different backend"):
        TrialLog(tmp_path, Campaign(c.subjects, c.cell, c.goals, "physics"), seeds, resume=True)
    log = TrialLog(tmp_path, c, seeds, resume=True)
    assert log.done() == {("program", 0)}
    new = run_campaign(c, seeds, done=log.done(), on_row=log.append)
    log.close()
    assert [r["seed"] for r in new] == [1]
    rows = [json.loads(x) for x in (tmp_path / "trials.jsonl").read_text().splitlines()[1:]]
    assert [r["seed"] for r in rows] == [0, 1]


# --- faults ----------------------------------------------------------------------------------


def test_a_missing_pin_is_caught_by_the_programs_own_error():
    c = campaign(fault="missing:PIN")
    rows = run_campaign(c, range(2))
    assert {r["kind"] for r in rows} == {DETECTED} and all(r["raised_by_program"] for r in rows)
    assert all("did not land" in r["message"] for r in rows)
    assert all(not r["goals"][0]["holds"] and "PIN not in the cell" in r["goals"][0]["detail"] for r in rows)
    assert summarise(rows, c).programs[0].not_caught == {}


def test_a_misplaced_block_is_three_times_its_uncertainty_off_and_the_rest_of_the_start_unchanged():
    from lama.sim.start import Fault, draw_start

    c = campaign()
    from lama.verify.campaign import _context

    world = _context(c).world
    plain = draw_start(world, 5)
    off = draw_start(world, 5, fault=Fault.parse("misplaced:BLOCK"))
    assert off.hand_error == plain.hand_error and off.sensor_bias == plain.sensor_bias
    d = off.vise_error.translation
    bound = world.parts["BLOCK"].uncertainty.position
    assert all(abs(abs(float(v)) - 3 * bound) < 1e-12 for v in d[:2])
    yaw = math.atan2(off.vise_error.rotation[1][0], off.vise_error.rotation[0][0])
    assert abs(abs(yaw) - 3 * world.parts["BLOCK"].uncertainty.angle) < 1e-9


def test_an_oversize_pin_is_an_undetected_failure_named_in_the_report():
    """A pin 2 % larger (radius 0.08211 in for a 0.081 in hole) cannot go in, and
    the hand-written Inoue program ends without an ERROR on the kinematic
    backend: the report names the seed as not caught -- what --fault is for."""
    from lama.sim.start import Fault, draw_start

    c = campaign(fault="oversize:PIN")
    rows = run_campaign(c, range(1))
    start = draw_start(_world(), 0, fault=Fault.parse("oversize:PIN"))
    r = start.world.resolve(("PIN", "PIN-BODY"))[0].obj.primitive.radius
    assert r == pytest.approx(1.02 * _world().resolve(("PIN", "PIN-BODY"))[0].obj.primitive.radius)
    assert [row["kind"] for row in rows] == [UNDETECTED]
    assert summarise(rows, c).programs[0].not_caught == {UNDETECTED: [0]}


def _world():
    from lama.verify.campaign import _context

    return _context(campaign()).world


def test_slip_halves_the_grips_hold():
    from lama.sim.kinematic import KinematicOptions
    from lama.sim.physics import PhysicsOptions
    from lama.sim.start import Fault
    from lama.verify.campaign import backend_options

    # physics: the pads' friction halved, the squeeze kept; kinematic (no friction): the squeeze halved
    slipping = backend_options("physics", Fault("slip"))
    assert slipping.grip_friction == 0.5 and slipping.grip_force == PhysicsOptions().grip_force
    assert backend_options("kinematic", Fault("slip")).grip_force == KinematicOptions().grip_force / 2
    assert backend_options("physics", None) is None


def test_faults_the_cell_cannot_have_are_refused(capsys):
    for fault, says in (("missing:NOPE", "found NOPE"), ("misplaced:PIN", "declares none"),
                        ("slip:PIN", "slip alone"), ("broken:PIN", "expected a fault")):
        assert main(["verify", PEG, "--cell", CELL, "--trials", "1", "--fault", fault]) == 2
        assert says in capsys.readouterr().err


# --- the command line --------------------------------------------------------------------------


def test_lama_verify_a_plan_compiles_it_and_writes_every_trial(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["verify", PLAN, "--trials", "2", "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["goals"] == [FITS] and doc["programs"][0]["counts"][ASSEMBLED] == 2
    assert "Compiled by lama compile" in (out / "program.llama").read_text()
    rows = (out / "trials.jsonl").read_text().splitlines()
    assert len(rows) == 3 and json.loads((out / "summary.json").read_text())["seeds"] == [0, 1]
    # Resumed with more trials, only the new seed runs.
    assert main(["verify", PLAN, "--trials", "3", "--out", str(out), "--resume", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["programs"][0]["trials"] == 3
    assert len((out / "trials.jsonl").read_text().splitlines()) == 4
    assert main(["verify", PLAN, "--trials", "1", "--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err


def test_lama_verify_names_the_failed_seeds_and_how_to_replay_one(capsys):
    assert main(["verify", POSITION, "--cell", CELL, "--trials", "2", "--seed", "4", "--goal", FITS]) == 0
    text = capsys.readouterr().out
    assert "0/2 assembled" in text and "detected failure: seeds 4 5" in text
    assert f"lama run {POSITION} --cell {CELL} --backend kinematic --seed 4 --goal '{FITS}'" in text


def test_lama_verify_refuses_what_it_cannot_run(capsys, tmp_path):
    assert main(["verify", PEG, "--trials", "1"]) == 2
    assert "--cell" in capsys.readouterr().err
    assert main(["verify", PLAN, "--cell", CELL, "--trials", "1"]) == 2
    assert "names its own cell" in capsys.readouterr().err
    assert main(["verify", PEG, "--cell", CELL, "--trials", "1", "--baseline"]) == 2  # a program: name its baseline
    assert "--no-feedback" in capsys.readouterr().err
    assert main(["verify", PEG, "--cell", CELL, "--trials", "0"]) == 2
    assert main(["verify", PEG, "--cell", CELL, "--trials", "1", "--goal", "(FITS-IN [PIN] [NOPE HOLE])"]) == 2
    assert main(["verify", PEG, "--cell", CELL, "--trials", "1", "--resume"]) == 2


# --- engines ---------------------------------------------------------------------------------


def test_ray_gives_the_local_pools_rows():
    ray = pytest.importorskip("ray")
    c = campaign(baseline=True)
    local = run_campaign(c, range(2), workers=2)
    try:
        remote = run_campaign(c, range(2), workers=2, engine="ray")
    finally:
        if ray.is_initialized():
            ray.shutdown()
    assert same_results(local, remote)


# --- physics ---------------------------------------------------------------------------------


def test_a_tiny_physical_campaign_assembles_with_its_penetration_bounded():
    c = campaign(backend="physics")
    row = run_row(c, "program", 3)
    assert row["kind"] == ASSEMBLED and row["backend"] == "physics"
    assert 0 < row["penetration"]["between_parts"] < 0.2 * row["clearance"]


# --- the baseline compiled from the plan (lama compile --no-feedback) ---------------------------


def test_lama_verify_plan_baseline_compiles_the_position_only_program_and_reports_both_rates(capsys, tmp_path):
    out = tmp_path / "run"
    assert main(["verify", PLAN, "--trials", "3", "--backend", "kinematic", "--baseline", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert f"program {PLAN} on kinematic: 3/3 assembled" in text
    # by position alone the pin stops on the rim at EMERGENCY-STOP, and nothing checks it
    assert f"baseline {PLAN} on kinematic: 0/3 assembled" in text and "undetected failure: seeds 0 1 2" in text
    assert "difference (program - baseline): +100.0 points" in text
    base = (out / "baseline.llama").read_text()
    assert "COND" not in base and "EMERGENCY-STOP" in base
    assert f"lama run {out / 'baseline.llama'} --cell {PLAN}" in text
    header, *rows = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()]
    assert set(header["programs"]) == {"program", "baseline"}
    assert sorted((r["program"], r["seed"]) for r in rows) == sorted((p, s) for s in range(3)
                                                                     for p in ("program", "baseline"))


def test_lama_verify_keeps_an_explicit_baseline_program_with_a_plan(capsys):
    assert main(["verify", PLAN, "--trials", "1", "--backend", "kinematic", "--baseline", POSITION]) == 0
    assert f"baseline {POSITION} on kinematic" in capsys.readouterr().out


# --- slip on the physical backend: the pads' friction ------------------------------------------


def test_grip_friction_scales_the_fingers_pads_and_not_the_jaws():
    import mujoco
    import numpy as np

    from lama.sim import mjcf

    world = _world()

    def frictions(factor):
        md = mujoco.MjModel.from_xml_string(mjcf.model_xml(world, grip_friction=factor))
        return {n: md.geom_friction[mujoco.mj_name2id(md, mujoco.mjtObj.mjOBJ_GEOM, n)].copy()
                for n in mjcf.FINGERS + mjcf.JAWS}

    full, half = frictions(1.0), frictions(0.5)
    for n in mjcf.FINGERS:
        assert np.allclose(full[n], mjcf.GRIP_FRICTION) and np.allclose(half[n], np.array(mjcf.GRIP_FRICTION) / 2)
    for n in mjcf.JAWS:
        assert np.allclose(half[n], full[n])
    with pytest.raises(Exception, match="above 0"):
        mjcf.model_xml(world, grip_friction=0.0)


def test_the_physical_backend_builds_its_pads_with_the_options_grip_friction():
    import mujoco
    import numpy as np

    from lama.sim import mjcf
    from lama.sim.physics import PhysicsOptions
    from lama.sim.registry import backend_at
    from lama.sim.start import Fault, fault_options

    options = fault_options(PhysicsOptions(), Fault("slip"))
    b = backend_at("physics", _world(), 0, options=options)
    md = b._model
    for n in mjcf.FINGERS:
        k = mujoco.mj_name2id(md, mujoco.mjtObj.mjOBJ_GEOM, n)
        assert np.allclose(md.geom_friction[k], np.array(mjcf.GRIP_FRICTION) * 0.5)
    assert fault_options(options, None) is options and fault_options(options, Fault("missing", "PIN")) is options
    with pytest.raises(ValueError, match="grip_friction"):
        PhysicsOptions(grip_friction=-1.0)


def test_slip_on_physics_lets_the_pin_slide_in_the_fingers_below_emergency_stop():
    """The position-only baseline pushes the pin onto the rim: with the pads' friction as modelled the
    grip (2 x 0.8 x 15 N = 24 N) outlasts EMERGENCY-STOP (19.2 N), which stops the push; with it halved
    the pin slides in the fingers at about 12 N and the stop never trips (seed 0; ~15 s)."""
    from lama.feedback.baseline import compile_baseline
    from lama.sim import mjcf
    from lama.sim.physics import PhysicsOptions
    from lama.sim.physics.constants import GRIP_FORCE
    from lama.sim.start import Fault, fault_options
    from lama.verify.trial import Goal, Trial, run_trial
    from lama.constraints.relations import Ref, Relation

    baseline = compile_baseline(PLAN)
    program, (_, stop) = baseline.program, baseline.bounds[0]  # EMERGENCY-STOP, its one bound
    goal = Goal(Relation("FITS-IN", (Ref(("PIN",)), Ref(("BLOCK", "HOLE")))), FITS)
    peaks = {}
    for name, options in (("held", PhysicsOptions()), ("slip", fault_options(PhysicsOptions(), Fault("slip")))):
        r = run_trial(Trial(program, _world(), (goal,), backend="physics", seed=0, unit="INCH", options=options))
        assert not r.assembled
        peaks[name] = r.to_dict("INCH")["peak_forces"]["x"]
    hold = 2.0 * mjcf.GRIP_FRICTION[0] * GRIP_FORCE
    assert peaks["held"] >= stop and peaks["slip"] < 0.55 * hold < stop, peaks
