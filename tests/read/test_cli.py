"""The ``lama`` command on .lama files (LANGUAGE.md 9), run as a subprocess."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PISTON = "examples/piston/parts.lama"
INCH3 = 0.0254**3

ROD_TRUE_IN3 = 0.2 * 0.2 * 0.62 + math.pi * 0.114 * (0.156**2 - 0.089**2) + math.pi * 0.16 * (0.134**2 - 0.081**2)


def lama(*args: str, cwd: Path = REPO, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "lama.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


@pytest.fixture(scope="module")
def check_text() -> subprocess.CompletedProcess:
    return lama("check", PISTON)


@pytest.fixture(scope="module")
def check_json() -> subprocess.CompletedProcess:
    return lama("check", "--json", PISTON)


def test_check_prints_the_three_parts(check_text):
    r = check_text
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    out = r.stdout
    assert out.startswith(f"{PISTON}: 3 parts, 11 objects (units: INCH)")
    heads = re.findall(r"^  PART (\S+)  root (\S+)", out, re.M)
    assert heads == [("ROD", "BAR"), ("PISTON-PIN", "PIN"), ("PISTON", "BODY")]
    volumes = re.findall(r"^    volume (\S+) in\^3 true(?: \(estimated\))?, (\S+) in\^3 polyhedral", out, re.M)
    assert len(volumes) == 3
    for true, poly in volumes:
        assert float(true) > 0 and float(poly) > 0
    assert float(volumes[0][0]) == pytest.approx(ROD_TRUE_IN3, rel=1e-5)
    assert float(volumes[1][0]) == pytest.approx(math.pi * 0.0805**2 * 0.55, rel=1e-5)
    assert "SHAFT-END-CYL      at (0 0 0.466) in" in out
    assert "ALIAS SMALL-END-HOLE -> PIN-END-HOLE" in out


def test_check_json_is_one_document(check_json):
    r = check_json
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)  # one document, nothing else on stdout
    assert doc["unit"] == "INCH"
    assert doc["objects"] == 11
    assert [p["name"] for p in doc["parts"]] == ["ROD", "PISTON-PIN", "PISTON"]
    for p in doc["parts"]:
        assert p["true_volume"] > 0 and p["polyhedral_volume"] > 0
        assert p["mass_kg"] > 0
    rod = doc["parts"][0]
    assert rod["root"] == "BAR"
    assert rod["true_volume"] == pytest.approx(ROD_TRUE_IN3, rel=1e-9)
    assert rod["true_volume_exact"] is True
    assert rod["aliases"]["SMALL-END-HOLE"] == ["PIN-END-HOLE"]
    shaft = next(o for o in rod["primitives"] if o["name"] == "SHAFT-END-CYL")
    assert shaft["type"] == "CYL"
    assert shaft["offset"] == pytest.approx([0.0, 0.0, 0.466], abs=1e-12)
    assert rod["mass_kg"] == pytest.approx(7850.0 * ROD_TRUE_IN3 * INCH3, rel=1e-9)


def test_check_json_in_mm_reports_mm(tmp_path):
    (tmp_path / "cube.lama").write_text("(UNITS MM)\n(OBJECT (TYPE RECT) (X 10) (Y 20) (Z 30) (NAME A))\n(PART CUBE A)\n")
    r = lama("check", "--json", "cube.lama", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["unit"] == "MM"
    (part,) = doc["parts"]
    assert part["true_volume"] == pytest.approx(6000.0, rel=1e-9)
    assert part["bounds"][0] == pytest.approx([-5, -10, -15])
    assert part["bounds"][1] == pytest.approx([5, 10, 15])


def test_export_writes_a_glb(tmp_path):
    r = lama("export", str(REPO / PISTON), "--part", "ROD", "-o", "rod.glb", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "rod.glb"
    assert out.is_file() and out.stat().st_size > 100
    assert out.read_bytes()[:4] == b"glTF"
    assert r.stdout.startswith("wrote rod.glb: ROD, ")
    assert "watertight" in r.stdout and "NOT watertight" not in r.stdout


def test_export_json(tmp_path):
    r = lama("export", str(REPO / PISTON), "--part", "piston-pin", "-o", "pin.stl", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["part"] == "PISTON-PIN"
    assert doc["watertight"] is True
    assert doc["triangles"] > 0
    assert doc["mesh_volume_m3"] == pytest.approx(doc["polyhedral_volume_m3"], rel=1e-6)
    assert (tmp_path / "pin.stl").is_file()


def test_export_of_an_unknown_part_lists_the_parts(tmp_path):
    r = lama("export", str(REPO / PISTON), "--part", "CRANKSHAFT", "-o", "x.glb", cwd=tmp_path)
    assert r.returncode == 2
    assert "CRANKSHAFT" in r.stderr
    assert "parts: ROD, PISTON-PIN, PISTON" in r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "x.glb").exists()


BOX = "(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME {}))"
MALFORMED = [
    # id, file text, line, column, a piece of the message
    ("unbalanced parenthesis", BOX.format("A") + "\n(PART P A\n", 2, 1, "expected ')' to close this '('"),
    ("unknown TYPE", "; a sphere\n(OBJECT (TYPE SPHERE) (RADIUS 1) (NAME S))\n", 2, 15, "found SPHERE"),
    ("LINK to an undefined object", BOX.format("A") + "\n(LINK A NOPE)\n", 2, 9, "objects: A"),
    ("bad unit", "(UNITS FURLONG)\n", 1, 8, "expected (UNITS INCH|MM|M), found FURLONG"),
    ("ALIAS naming nothing", BOX.format("A") + "\n(PART P A)\n(ALIAS P HANDLE NOSUCH)\n", 3, 17,
     "found NOSUCH; members: A"),
    ("UNITS not at the top", BOX.format("A") + "\n(UNITS MM)\n", 2, 1, "at the top of the file"),
    ("a vector as a size", "(OBJECT (TYPE RECT) (X (INCH (1 2 3))) (Y 1) (Z 1) (NAME A))\n(PART P A)\n", 1, 30,
     "found a list"),
]


@pytest.mark.parametrize("name, text, line, column, message", MALFORMED, ids=[c[0] for c in MALFORMED])
def test_malformed_file_exits_2_with_its_position(tmp_path, name, text, line, column, message):
    (tmp_path / "bad.lama").write_text(text)
    r = lama("check", "bad.lama", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stdout == ""
    assert r.stderr.startswith(f"bad.lama:{line}:{column}: "), r.stderr
    assert message in r.stderr
    assert "Traceback" not in r.stderr
    lines = r.stderr.split("\n")
    assert lines[1] == "    " + text.split("\n")[line - 1]
    assert lines[2].index("^") == 4 + column - 1


def test_malformed_file_exits_2_for_export_too(tmp_path):
    (tmp_path / "bad.lama").write_text("(UNITS FURLONG)\n")
    r = lama("export", "bad.lama", "--part", "P", "-o", "p.glb", cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.startswith("bad.lama:1:8: ")
    assert not (tmp_path / "p.glb").exists()


def test_missing_file_exits_2(tmp_path):
    r = lama("check", "absent.lama", cwd=tmp_path)
    assert r.returncode == 2
    assert "absent.lama" in r.stderr
    assert "Traceback" not in r.stderr


def test_help():
    r = lama("--help")
    assert r.returncode == 0
    for word in ("check", "export", "demo", "Exit codes"):
        assert word in r.stdout
    r = lama("check", "--help")
    assert r.returncode == 0
    assert "--json" in r.stdout and "FILE" in r.stdout
    r = lama("export", "--help")
    assert r.returncode == 0
    assert "--part" in r.stdout


def test_usage_errors_exit_2():
    r = lama()
    assert r.returncode == 2
    r = lama("check")
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    r = lama("frobnicate")
    assert r.returncode == 2
