"""The command line on work cells: check --json resolves the cell; query answers."""

import json

import pytest
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def lama(*args, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "lama.cli", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_check_cell_json_resolves_every_part():
    r = lama("check", "examples/piston/cell.lama", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    parts = doc["cell"]["parts"]
    assert set(parts) == {"ROD", "PISTON-PIN", "PISTON"}
    assert parts["ROD"]["offset"] == pytest.approx([6.0, 4.0, 0.1], abs=1e-12)
    assert parts["PISTON-PIN"]["solved"]["support"] == "TABLE"
    assert abs(parts["PISTON-PIN"]["offset"][2] - 0.0805) < 1e-9
    assert parts["ROD"]["uncertainty"]["position"] == 0.02
    assert set(doc["cell"]["fixtures"]) == {"TABLE", "VISE"}


def test_query_prints_whether_it_holds_and_the_residual():
    r = lama("query", "examples/piston/cell.lama", "(AGAINST [ROD BAR RIGHT] [TABLE TOP])")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("holds:") and "residual 0 in" in r.stdout
    r = lama("query", "examples/piston/cell.lama", "(AGAINST [ROD BAR BACK] [TABLE TOP])", "--json")
    assert r.returncode == 1
    doc = json.loads(r.stdout)
    assert doc["holds"] is False and abs(doc["angle_rad"] - 1.5707963267948966) < 1e-9
    # The bar's back face is 0.1 in off the table plane... its centre is 0.1 in up.
    assert abs(doc["residual"] - 0.1) < 1e-9


def test_query_errors_point_at_the_relation():
    r = lama("query", "examples/piston/cell.lama", "(AGAINST [ROD NOSUCH] [TABLE TOP])")
    assert r.returncode == 2
    assert r.stderr.startswith("<query>:1:10:") and "Traceback" not in r.stderr
    r = lama("query", "examples/piston/cell.lama", "(AGAINST [ROD BAR TOP]")
    assert r.returncode == 2 and r.stderr.startswith("<query>:1:1:")


def test_cell_with_parts_in_each_other_exits_2_naming_both(tmp_path):
    f = tmp_path / "bad.lama"
    f.write_text(
        f'(INCLUDE "{ROOT / "examples/piston/parts.lama"}")\n(TABLE (X 24) (Y 24))\n'
        "(PLACE ROD (AT 6.0 4.0 0.1) (ANGLES 0 PI/2 0))\n"
        "(PLACE PISTON-PIN (AT 6.1 4.0 0.1) (ANGLES 0 PI/2 0))\n"
    )
    r = lama("check", str(f))
    assert r.returncode == 2
    assert r.stderr.startswith(f"{f}:4:1:") and "ROD" in r.stderr and "PISTON-PIN" in r.stderr


def test_path_prints_a_collision_free_path():
    r = lama("path", "examples/piston/cell.lama", "--part", "PISTON-PIN", "--to", "3 3 0.0805", "--angles", "0 PI/2 0", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["ok"] is True
    r = lama("path", "examples/piston/cell.lama", "--part", "NOSUCH", "--to", "3 3 0.0805")
    assert r.returncode == 2 and "parts:" in r.stderr
    # the path is planned for the grasp chosen for the move, and the hand's approach to it
    assert doc["grasp"]["grasp_set"].startswith("PIN ") and doc["grip"]["given"] is False
    assert doc["approach"]["waypoints"][-1] == pytest.approx(doc["path"]["waypoints"][0])


def test_grasp_at_the_start_and_at_a_destination():
    """IV.8 from the command line: the shaft end's LGSET[2] at the start; with the
    rod's destination on the pin (--to), the pin end's sets are ruled out there."""
    r = lama("grasp", "examples/piston/rod-onto-pin.lama", "--part", "ROD", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["chosen"]["grasp_set"] == "SHAFT-END-CYL LGSET[2]" and doc["destination"] is None
    r = lama("grasp", "examples/piston/rod-onto-pin.lama", "--part", "ROD", "--to", "1.045 0 1.944", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["destination"]["offset"] == pytest.approx([1.045, 0.0, 1.944])
    assert doc["chosen"]["grasp_set"] == "SHAFT-END-CYL LGSET[2]"
    sets = {s["name"]: s for s in doc["grasp_sets"]}
    assert {"PISTON", "PISTON-PIN"} <= {c["obstacle"] for c in sets["PIN-END-CYL LGSET[2]"]["ruled_out_by"]
                                        if c["stage"] == "DESTINATION"}
    r = lama("grasp", "examples/piston/rod-onto-pin.lama", "--part", "ROD", "--to", "1.045 0 1.944")
    assert r.returncode == 0 and r.stdout.startswith("grasps of ROD at its initial position and at the destination")
    r = lama("grasp", "examples/piston/rod-onto-pin.lama", "--part", "ROD", "--angles", "0 0 0")
    assert r.returncode == 2 and "expected --to with --angles" in r.stderr
    r = lama("grasp", "examples/piston/rod-onto-pin.lama", "--part", "ROD", "--to", "1.045 0")
    assert r.returncode == 2 and "Traceback" not in r.stderr


def test_mjcf_writes_a_model_mujoco_loads(tmp_path):
    import mujoco

    out = tmp_path / "cell.xml"
    r = lama("mjcf", "examples/piston/cell.lama", "-o", str(out))
    assert r.returncode == 0, r.stderr
    model = mujoco.MjModel.from_xml_path(str(out))
    names = {model.body(i).name for i in range(model.nbody)}
    assert any("ROD" in n for n in names) and any("PISTON" in n for n in names)
    # the start state as a keyframe (tests/sim/test_mjcf_keyframe.py steps it)
    assert model.key("START").id == 0 and "keyframe START (the start state): the hand at (0 0 6) in" in r.stdout


def test_grasp_prints_every_grasp_set_and_the_choice():
    r = lama("grasp", "examples/piston/cell.lama", "--part", "ROD", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["chosen"] and doc["grasp_sets"]
    r = lama("grasp", "examples/piston/cell.lama", "--part", "ROD")
    assert r.returncode == 0 and "grasps of ROD" in r.stdout


def test_check_prints_the_vise_where_it_stands(tmp_path):
    """`(VISE (AT 100 0))` is printed at (100 0 0), not at the table's origin (its
    part keeps the table's frame), in the file's unit, with its jaws' opening."""
    for unit, table, at, said in (("INCH", 240, "100 0", "(100 0 0) in"), ("MM", 600, "100 -50", "(100 -50 0) mm")):
        f = tmp_path / f"vise-{unit}.lama"
        f.write_text(f"(UNITS {unit})\n(TABLE (X {table}) (Y {table}))\n(VISE (AT {at}) (OPENING 1))\n")
        r = lama("check", str(f))
        assert r.returncode == 0, r.stderr
        line = next(t for t in r.stdout.splitlines() if t.strip().startswith("VISE"))
        assert f"at {said}" in line and f"jaws open 1 {said.split()[-1]}" in line, line
        doc = json.loads(lama("check", str(f), "--json").stdout)
        vise = doc["cell"]["fixtures"]["VISE"]
        x, y = (float(v) for v in at.split())
        assert vise["offset"] == pytest.approx([x, y, 0.0]) and vise["opening"] == pytest.approx(1.0)
        (lo, hi) = vise["bounds"]
        assert (lo[0] + hi[0]) / 2 == pytest.approx(x) and (lo[1] + hi[1]) / 2 == pytest.approx(y)


NO_ROOM = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME P-BODY))
(PART P P-BODY)
(TABLE (X 4) (Y 4))
(OBSTACLE SLAB (TYPE RECT) (X 4) (Y 4) (Z 0.5) (AT 0 0 0.25))
(PLACE P SUCH-THAT (AGAINST [P BOTTOM] [TABLE TOP]) (NEAR 0 0))
"""


def test_check_json_prints_the_failure_when_it_exits_1(tmp_path):
    f = tmp_path / "no-room.lama"
    f.write_text(NO_ROOM)
    r = lama("check", str(f), "--json")
    # Standard error names the PLACE that failed, file:line:col, and shows it.
    assert r.returncode == 1 and r.stderr.startswith(f"{f}:6:1: no room for P"), r.stderr
    assert "(PLACE P SUCH-THAT" in r.stderr
    doc = json.loads(r.stdout)
    assert doc["ok"] is False and doc["parts"][0]["name"] == "P" and "cell" not in doc
    error = doc["error"]
    assert error["kind"] == "NoPlacement" and error["message"].startswith("no room for P on TABLE")
    assert error["location"] == f"{f}:6:1" and error["part"] == "P" and error["obstacles"] == ["SLAB"]
    # without --json the report stays off standard output
    r = lama("check", str(f))
    assert r.returncode == 1 and r.stdout == "" and "no room for P" in r.stderr
    # a check that succeeds says so
    assert json.loads(lama("check", "examples/piston/cell.lama", "--json").stdout)["ok"] is True


def test_a_job_that_fails_answers_json_with_the_failure(tmp_path):
    """Every --json subcommand that exits 1 on an error prints one JSON document."""
    f = tmp_path / "no-room.lama"
    f.write_text(NO_ROOM)
    r = lama("query", str(f), "(AGAINST [P BOTTOM] [TABLE TOP])", "--json")
    assert r.returncode == 1
    doc = json.loads(r.stdout)
    assert doc["ok"] is False and doc["command"] == "query" and doc["error"]["kind"] == "NoPlacement"


def test_lama_check_checks_a_plan_against_its_cell(tmp_path):
    # The shipped Inoue plan passes; a GRASP of the pin the cell already puts in
    # the hand is refused at that step, exit 2.
    ok = lama("check", "examples/inoue/plan.lama", "--json")
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["assemblies"] == {"PIN-INTO-BLOCK": 1}
    text = (ROOT / "examples" / "inoue" / "plan.lama").read_text()
    text = text.replace('(INCLUDE "cell.lama")', f'(INCLUDE "{ROOT / "examples" / "inoue" / "cell.lama"}")')
    text = text.replace("(INSERT OBJ1:", "(GRASP OBJ: [PIN])\n  (INSERT OBJ1:")
    bad = tmp_path / "bad-plan.lama"
    bad.write_text(text)
    r = lama("check", str(bad))
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "(GRASP OBJ: [PIN])" in t)
    assert r.returncode == 2
    assert f"bad-plan.lama:{line}:" in r.stderr and "already held by the HAND" in r.stderr
