"""``lama verify --out DIR`` draws its campaign: DIR/outcomes.svg holds one bar
per program and kind whose height is that kind's count, and penetration bars
whose heights sum to the trials (lama.view.verify_plot), read back as data
through each panel's scale marks (counts 0 and the number of trials)."""

import json
import re
import subprocess
import sys
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest

pytest.importorskip("matplotlib")

ROOT = Path(__file__).resolve().parents[2]
INOUE = ROOT / "examples" / "inoue"
SVG = "{http://www.w3.org/2000/svg}"


def _ys(group) -> list[float]:
    path = next(group.iter(SVG + "path"))
    numbers = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", path.get("d"))]
    return numbers[1::2]


def test_verify_draws_its_outcomes_and_penetration_as_their_counts(tmp_path):
    out = tmp_path / "campaign"
    r = subprocess.run([sys.executable, "-m", "lama.cli", "verify", str(INOUE / "peg.llama"), "--cell",
                        str(INOUE / "cell.lama"), "--trials", "3", "--backend", "kinematic",
                        "--goal", "(FITS-IN [PIN] [BLOCK HOLE])", "--baseline", str(INOUE / "position-only.llama"),
                        "--out", str(out), "--json"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["plots"] == [str(out / "outcomes.svg")]
    rows = [json.loads(line) for line in (out / "trials.jsonl").read_text().splitlines()[1:]]
    groups = {g.get("id"): g for g in ET.parse(out / "outcomes.svg").getroot().iter(SVG + "g") if g.get("id")}
    for panel in ("outcomes", "penetration"):
        y0, y1 = _ys(groups[f"scale-{panel}-0"])[0], _ys(groups[f"scale-{panel}-1"])[0]
        count = lambda g: (max(_ys(g)) - min(_ys(g))) / abs(y1 - y0) * 3  # noqa: E731
        for role in ("program", "baseline"):
            mine = [row for row in rows if row["program"] == role]
            if panel == "outcomes":
                for kind in {row["kind"] for row in mine} | {"assembled", "detected failure"}:
                    expected = sum(row["kind"] == kind for row in mine)
                    assert count(groups[f"outcome-{role}-{kind.replace(' ', '_')}"]) == pytest.approx(expected, abs=1e-3)
            else:
                bars = [g for k, g in groups.items() if k.startswith(f"penetration-{role}-")]
                assert sum(count(g) for g in bars) == pytest.approx(len(mine), abs=1e-3)
    # The feedback program assembles, the position-only one fails its own check.
    assert all(row["kind"] == "assembled" for row in rows if row["program"] == "program")
    assert all(row["kind"] == "detected failure" for row in rows if row["program"] == "baseline")
