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


def test_grasp_prints_every_grasp_set_and_the_choice():
    r = lama("grasp", "examples/piston/cell.lama", "--part", "ROD", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["chosen"] and doc["grasp_sets"]
    r = lama("grasp", "examples/piston/cell.lama", "--part", "ROD")
    assert r.returncode == 0 and "grasps of ROD" in r.stdout
