"""`lama run`: a LLAMA program on the kinematic backend over a cell (LANGUAGE.md 8, 9)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests._shared import BLOCK_CELL

ROOT = Path(__file__).resolve().parents[1]

CELL = BLOCK_CELL

DESCEND = """(UNITS INCH)
(SETQ DETECT-CONTACT (NEWTON 1))
(SETQ EMERGENCY-STOP (NEWTON 20))
; Down onto the block's top (0.8 in) from the start height.
(MOVE Z TO 0 WHILE (ZFORCE < DETECT-CONTACT))
(COND ((CONTACT? Z -20 0)) (T (ERROR "no contact with the block")))
"""


def lama(*args, cwd):
    return subprocess.run([sys.executable, "-m", "lama.cli", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_run_reports_the_outcome_goal_and_trace(tmp_path):
    (tmp_path / "cell.lama").write_text(CELL)
    (tmp_path / "down.llama").write_text(DESCEND)
    r = lama("run", "down.llama", "--cell", "cell.lama", "--seed", "3", "--trace", "run.jsonl", "--json",
             "--goal", "(AGAINST [BLOCK BOTTOM] [TABLE TOP])", cwd=tmp_path)
    assert r.returncode == 0, r.stderr + r.stdout
    doc = json.loads(r.stdout)
    assert doc["outcome"] == "assembled" and doc["motions"] == 1
    assert doc["goals"][0]["holds"] is True
    lines = [json.loads(x) for x in (tmp_path / "run.jsonl").read_text().splitlines()]
    assert lines[0]["lama_trace"] == 1  # the header: units and frames
    assert lines[1]["termination"] == "FORCE"


def test_a_goal_not_met_exits_1(tmp_path):
    (tmp_path / "cell.lama").write_text(CELL)
    (tmp_path / "down.llama").write_text(DESCEND)
    r = lama("run", "down.llama", "--cell", "cell.lama", "--goal", "(AGAINST [BLOCK TOP] [TABLE TOP])", cwd=tmp_path)
    assert r.returncode == 1 and r.stdout.startswith("goal not met")


def test_a_missing_rotation_an_unbalanced_parenthesis_and_a_loop(tmp_path):
    (tmp_path / "cell.lama").write_text(CELL)
    (tmp_path / "rx.llama").write_text("(SETQ A 1)\n(CHANGE RX BY 0.1)\n")
    r = lama("run", "rx.llama", "--cell", "cell.lama", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("rx.llama:2:") and "RX" in r.stderr and "Traceback" not in r.stderr
    (tmp_path / "paren.llama").write_text("(SETQ A (+ 1 2)\n")
    r = lama("run", "paren.llama", "--cell", "cell.lama", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("paren.llama:1:")
    (tmp_path / "loop.llama").write_text("(DEFUN SPIN () (SPIN))\n(PROG () LOOP (SETQ A 1) (GO LOOP))\n")
    r = lama("run", "loop.llama", "--cell", "cell.lama", cwd=tmp_path)
    assert r.returncode == 1 and "loop.llama:2:" in r.stdout and r.stdout.startswith("limit")


def test_a_file_that_cannot_be_read_or_written_is_refused_before_any_work(tmp_path):
    (tmp_path / "cell.lama").write_text(CELL)
    (tmp_path / "down.llama").write_text(DESCEND)
    (tmp_path / "folder.llama").mkdir()
    cases = [
        (("run", "missing.llama", "--cell", "cell.lama"), "missing.llama"),
        (("run", "folder.llama", "--cell", "cell.lama"), "folder.llama"),
        (("run", "down.llama", "--cell", "nocell.lama"), "nocell.lama"),
        (("run", "down.llama", "--cell", "cell.lama", "--trace", "no/such/folder/run.jsonl"), "no/such/folder"),
        (("check", "missing.lama"), "missing.lama"),
        (("query", "missing.lama", "(AGAINST [A TOP] [TABLE TOP])"), "missing.lama"),
        (("mjcf", "cell.lama", "-o", "no/such/folder/cell.xml"), "no/such/folder"),
        (("export", "cell.lama", "--part", "BLOCK", "-o", "no/such/folder/b.glb"), "no/such/folder"),
        (("demo", "--out", "cell.lama"), "cell.lama"),
    ]
    for args, named in cases:
        r = lama(*args, cwd=tmp_path)
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        assert named in r.stderr and "internal error" not in r.stderr and "Traceback" not in r.stderr, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1, (args, r.stderr)
    assert not (tmp_path / "no").exists()


def test_the_trace_is_streamed_and_labels_its_units_and_frames(tmp_path):
    (tmp_path / "cell.lama").write_text(CELL)
    (tmp_path / "two.llama").write_text(DESCEND + "(CHANGE Z BY 0.5)\n(ERROR \"stop here\")\n")
    r = lama("run", "two.llama", "--cell", "cell.lama", "--trace", "run.jsonl", cwd=tmp_path)
    assert r.returncode == 1 and r.stdout.startswith("error")
    lines = [json.loads(x) for x in (tmp_path / "run.jsonl").read_text().splitlines()]
    head, motions = lines[0], lines[1:]
    assert head["units"]["length"] == "in" and head["units"]["force"] == "N" and "LOCAL-REFF" in head["frames"]["displacements"]
    # The run stopped on its ERROR; the trace still holds both motions made before it, lengths in inches.
    assert [m["termination"] for m in motions] == ["FORCE", "POSITION"]
    assert motions[1]["displacements"]["Z"] == pytest.approx(0.5, abs=1e-9)


def test_an_output_that_is_an_input_and_a_negative_seed_are_refused(tmp_path):
    (tmp_path / "cell.lama").write_text(CELL)
    (tmp_path / "down.llama").write_text(DESCEND)
    for target in ("down.llama", "cell.lama", "./cell.lama"):
        r = lama("run", "down.llama", "--cell", "cell.lama", "--trace", target, cwd=tmp_path)
        assert r.returncode == 2 and target in r.stderr and "input" in r.stderr, r.stderr
    assert (tmp_path / "down.llama").read_text() == DESCEND and (tmp_path / "cell.lama").read_text() == CELL
    r = lama("run", "down.llama", "--cell", "cell.lama", "--seed", "-1", cwd=tmp_path)
    assert r.returncode == 2 and "--seed" in r.stderr and "internal error" not in r.stderr


def test_a_program_refused_before_it_moves_leaves_no_trace(tmp_path):
    (tmp_path / "cell.lama").write_text(CELL)
    (tmp_path / "rx.llama").write_text("(CHANGE RX BY 0.1)\n")
    r = lama("run", "rx.llama", "--cell", "cell.lama", "--trace", "t.jsonl", cwd=tmp_path)
    assert r.returncode == 2 and r.stderr.startswith("rx.llama:1:")
    assert not (tmp_path / "t.jsonl").exists()


def test_lama_query_says_its_distances_in_the_cells_unit(tmp_path):
    (tmp_path / "cell.lama").write_text(CELL)
    r = lama("query", "cell.lama", "(AGAINST [BLOCK TOP] [TABLE TOP])", "--json", cwd=tmp_path)
    doc = json.loads(r.stdout)
    assert r.returncode == 1 and doc["unit"] == "INCH"
    assert " in" in doc["detail"] and " m " not in doc["detail"] + " " and doc["residual"] == pytest.approx(doc["residual_m"] / 0.0254)


def test_the_trace_names_every_axis_a_statement_moves_even_when_it_did_not_move(tmp_path):
    (tmp_path / "cell.lama").write_text(CELL)
    (tmp_path / "still.llama").write_text("(UNITS INCH)\n(CHANGE Z BY 0)\n(CHANGE X BY 0.5)\n")
    r = lama("run", "still.llama", "--cell", "cell.lama", "--seed", "0", "--trace", "t.jsonl", cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    still, move = [json.loads(x) for x in (tmp_path / "t.jsonl").read_text().splitlines()[1:]]
    assert still["displacements"] == {"Z": 0.0}
    assert move["displacements"] == {"X": pytest.approx(0.5)}


def test_run_says_when_the_penetration_is_past_a_fifth_of_the_clearance(monkeypatch, capsys):
    # lama verify counts a trial whose parts interpenetrate past 0.2 x the FITS-IN
    # goal's clearance as not assembled; lama run gives the bound and says so.
    from lama import cli
    from lama.verify import trial as trial_module

    argv = ["run", str(ROOT / "examples" / "inoue" / "peg.llama"), "--cell", str(ROOT / "examples" / "inoue" / "cell.lama"),
            "--backend", "kinematic", "--seed", "2", "--goal", "(FITS-IN [PIN] [BLOCK HOLE])"]
    assert cli.main(argv + ["--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["penetration_bound_m"] == pytest.approx(0.2 * 0.0005 * 0.0254) and doc["penetration_past_bound"] is False
    # The same run as if its parts had met 3 um deep (the physical backend's soft contacts can).
    monkeypatch.setattr(trial_module.TrialResult, "penetration_between_parts", property(lambda self: 3e-6))
    cli.main(argv)
    assert "is past 0.2 x the clearance (0.0001 in): lama verify counts this trial as not assembled" in capsys.readouterr().out
