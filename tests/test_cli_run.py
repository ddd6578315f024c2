"""`lama run`: a LLAMA program on the kinematic backend over a cell (LANGUAGE.md 8, 9)."""

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CELL = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001))
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT 0 0 0.4) (UNCERTAINTY (POSITION 0.01)))
"""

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
    assert lines[0]["termination"] == "FORCE"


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
