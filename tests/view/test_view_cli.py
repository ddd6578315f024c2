"""`lama view` and `lama plot` from the command line, and the page's scene as data:
every cell and plan of the examples and the tests gets a page (or, where its
placement is unsatisfiable, the same failure as `lama check`); malformed
inputs exit 2 at their file:line:column; the forces plot holds one span per
motion (issue 14)."""

from __future__ import annotations

import json
import re
import subprocess
import tempfile
import sys
from pathlib import Path

import numpy as np
import pytest

from lama.cli import main
from lama.constraints.placement import build_world
from lama.errors import LamaError
from lama.geometry.mesh import part_mesh
from lama.geometry.parts import resolve
from lama.read.model import load
from lama.view.build import view_scene
from lama.view.scene import MATERIAL_COLOUR, tag_triangles
from lama.view.trace import read_trace

ROOT = Path(__file__).resolve().parents[2]
CELLS = sorted(p for p in (ROOT / "examples").rglob("*.lama")) + sorted((ROOT / "tests" / "data").rglob("*.lama"))
INOUE = ROOT / "examples" / "inoue"


def _lama(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lama.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)


@pytest.mark.parametrize("path", CELLS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_cell_and_plan_gets_a_scene(path):
    model = load(path)
    if model.cell is None:
        scene = view_scene(model, None, path.name)
        assert {s["name"] for s in scene["solids"]} == set(model.top_parts)
        return
    try:
        world, _ = build_world(model.cell, dict(model.parts))
    except LamaError:  # a cell made to fail (no room, a start the hand cannot hold): lama view fails as lama check does
        check, view = _lama("check", path), _lama("view", path, "-o", Path(tempfile.mkdtemp()) / "v.html")
        assert check.returncode in (1, 2) and view.returncode == check.returncode, (check.stderr, view.stderr)
        return
    scene = view_scene(model, world, path.name)
    names = [s["name"] for s in scene["solids"]]
    assert set(world.parts) <= set(names) and "TABLE" in names
    for s in scene["solids"]:
        pose = np.asarray(s["pose"]).reshape(4, 4).T
        assert np.allclose(pose, world.placed(s["name"]).pose.matrix())
        if s["kind"] == "part":
            assert s["colour"] == MATERIAL_COLOUR[world.parts[s["name"]].part.material]


def test_every_triangle_of_the_piston_parts_names_a_feature_that_resolves():
    model = load(ROOT / "examples" / "piston" / "parts.lama")
    for name in model.top_parts:
        part = model.parts[name]
        mesh = part_mesh(part)
        paths, tags = tag_triangles(part, np.asarray(mesh.vertices), np.asarray(mesh.faces))
        assert (tags >= 0).all(), f"{name}: {(tags < 0).sum()} triangles on no feature"
        for p in {paths[i] for i in tags}:
            resolve(part, tuple(p.strip("[]").split()[1:]))
    piston = model.parts["PISTON"]
    mesh = part_mesh(piston)
    paths, tags = tag_triangles(piston, np.asarray(mesh.vertices), np.asarray(mesh.faces))
    hole = paths.index("[PISTON PIN-HOLE]")
    # The pin hole's wall: its triangles' centroids lie at the hole's radius from the pin's axis (the body's x).
    tri = np.asarray(mesh.vertices)[np.asarray(mesh.faces)[tags == hole]].mean(axis=1)
    rho = np.hypot(tri[:, 1], tri[:, 2])
    r = 0.0812 * 0.0254
    assert len(tri) >= 8 and (rho >= r * np.cos(np.pi / 8) - 1e-9).all() and (rho <= r / np.cos(np.pi / 8) + 1e-9).all()


def test_view_writes_a_page_with_grasp_and_path(tmp_path):
    out = tmp_path / "p.html"
    code = main(["view", str(ROOT / "examples" / "piston" / "cell.lama"), "--grasp", "ROD", "--path", "PISTON-PIN",
                 "--to", "3 3 0.0805", "--angles", "0 PI/2 0", "-o", str(out), "--json"])
    assert code == 0
    text = out.read_text()
    assert 'src="http' not in text and "<script src" not in text  # everything inline
    scene = json.loads(re.search(r'<script type="application/json" id="lama-scene">(.*?)</script>', text, re.S)
                       .group(1).replace("<\\/", "</"))
    (grasp,) = scene["grasps"]
    assert grasp["chosen"] and grasp["ranges"] and all(len(loop) >= 4 for loop in grasp["ranges"])
    (path,) = scene["paths"]
    assert path["ok"] and [leg["label"] for leg in path["legs"]] == ["approach", "transfer"]


def test_view_refuses_malformed_files_at_their_place(tmp_path):
    bad = tmp_path / "bad.lama"
    bad.write_text("(UNITS INCH)\n(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME B)\n")
    r = _lama("view", bad, "-o", tmp_path / "v.html")
    assert r.returncode == 2 and re.search(rf"{re.escape(str(bad))}:\d+:\d+:", r.stderr), r.stderr
    assert not (tmp_path / "v.html").exists()
    trace = tmp_path / "t.jsonl"
    trace.write_text('{"lama_trace": 1, "units": {"length": "in"}}\n{"statement": "(MOVE)", "termination": "SIDEWAYS"}\n')
    r = _lama("view", INOUE / "cell.lama", "--trace", trace, "-o", tmp_path / "v.html")
    assert r.returncode == 2 and f"{trace}:2:" in r.stderr and "POSITION, FORCE, TIME" in r.stderr, r.stderr
    trace.write_text('{"lama_trace": 1}\n{"statement": \n')
    r = _lama("plot", trace, "-o", tmp_path / "f.svg")
    assert r.returncode == 2 and f"{trace}:2:" in r.stderr, r.stderr
    r = _lama("view", ROOT / "examples" / "piston" / "parts.lama", "--grasp", "ROD", "-o", tmp_path / "v.html")
    assert r.returncode == 2 and "expected a work cell" in r.stderr
    r = _lama("view", INOUE / "cell.lama", "-o", INOUE / "cell.lama")
    assert r.returncode == 2


def test_plot_holds_one_span_per_motion(tmp_path):
    pytest.importorskip("matplotlib")
    trace = tmp_path / "inoue.jsonl"
    r = _lama("run", INOUE / "peg.llama", "--cell", INOUE / "cell.lama", "--backend", "kinematic", "--seed", "3",
              "--trace", trace)
    assert r.returncode == 0, r.stderr
    svg = tmp_path / "forces.svg"
    r = _lama("plot", trace, "-o", svg, "--json")
    assert r.returncode == 0, r.stderr
    t = read_trace(str(trace))
    assert json.loads(r.stdout)["motions"] == len(t.motions) == 9
    text = svg.read_text()
    spans = re.findall(r'<g id="motion-span-(\d+)"', text)
    assert sorted(map(int, spans)) == list(range(len(t.motions)))
    for m in t.motions:
        block = re.search(rf'<g id="termination-{m["index"]}">.*?</g>', text, re.S).group(0)
        assert m["termination"] in block or f"<!-- {m['termination']} -->" in block
    # Spans tile the run: each starts where the one before it ended.
    assert [m["t0"] for m in t.motions[1:]] == pytest.approx([m["t1"] for m in t.motions[:-1]])
