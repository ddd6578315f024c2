"""The page of `lama view` in headless Chromium (issue 14's acceptance).

The piston cell's page is loaded from file:// with the network off; the test
waits for the page's ready flag, takes screenshots and checks that the 3-D
canvas is not blank and that each part's silhouette sits where the cell's
pose projects it through the page's own camera (its view-projection, read
from the page; the projection of the exact meshes is rasterised here), that
hovering names a part, that a pick names a feature path that resolves, that a
trace's timeline scrubs to its last motion, and that the console shows no
error.  Skipped where no Chromium is installed, unless LAMA_REQUIRE_CHROMIUM
is set (.ci/run sets it and installs Debian's chromium).
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from lama.cli import load_world
from lama.geometry.mesh import part_mesh
from lama.geometry.parts import resolve
from lama.view.headless import Browser, find_chromium

ROOT = Path(__file__).resolve().parents[2]
PISTON = ROOT / "examples" / "piston" / "cell.lama"
INOUE = ROOT / "examples" / "inoue"

if find_chromium() is None:
    if os.environ.get("LAMA_REQUIRE_CHROMIUM"):
        raise RuntimeError("LAMA_REQUIRE_CHROMIUM is set but no chromium is on PATH")
    pytest.skip("no Chromium on PATH (Debian: apt-get install chromium)", allow_module_level=True)

Image = pytest.importorskip("PIL.Image")

W, H = 960, 640


def _lama(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lama.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, timeout=120)


@pytest.fixture(scope="module")
def piston_page(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("view") / "piston.html"
    r = _lama("view", PISTON, "-o", out)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def browser():
    with Browser(W, H) as b:
        yield b


def _pixels(png: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int32)


def _rasterise(points_ndc: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The pixels whose centres lie in a projected triangle (no depth: the silhouette)."""
    mask = np.zeros((H, W), dtype=bool)
    px = np.column_stack([(points_ndc[:, 0] + 1.0) / 2.0 * W, (1.0 - points_ndc[:, 1]) / 2.0 * H])
    for a, b, c in px[faces]:
        lo = np.floor(np.minimum(np.minimum(a, b), c)).astype(int)
        hi = np.ceil(np.maximum(np.maximum(a, b), c)).astype(int)
        lo = np.clip(lo, 0, [W - 1, H - 1])
        hi = np.clip(hi, 0, [W - 1, H - 1])
        if (hi < lo).any():
            continue
        xs, ys = np.meshgrid(np.arange(lo[0], hi[0] + 1) + 0.5, np.arange(lo[1], hi[1] + 1) + 0.5)

        def edge(p, q):
            return (q[0] - p[0]) * (ys - p[1]) - (q[1] - p[1]) * (xs - p[0])

        e0, e1, e2 = edge(a, b), edge(b, c), edge(c, a)
        inside = ((e0 >= 0) & (e1 >= 0) & (e2 >= 0)) | ((e0 <= 0) & (e1 <= 0) & (e2 <= 0))
        mask[lo[1]:hi[1] + 1, lo[0]:hi[0] + 1] |= inside
    return mask


def _dilate(mask: np.ndarray, r: int) -> np.ndarray:
    out = mask.copy()
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            out |= np.roll(np.roll(mask, dy, axis=0), dx, axis=1)
    return out


def _project(vp: np.ndarray, world_points: np.ndarray) -> np.ndarray:
    h = np.column_stack([world_points, np.ones(len(world_points))]) @ vp.T
    return h[:, :3] / h[:, 3:4]


def test_piston_page_opens_offline_and_draws_the_cell(piston_page, browser):
    seconds = browser.open(str(piston_page))
    assert seconds < 10.0  # the benchmark is < 2 s on this machine; a loaded CI box gets slack
    assert piston_page.stat().st_size < 5e6
    assert browser.evaluate("window.lama.size()") == [W, H]
    background = np.array([int(browser.evaluate("window.lama.scene.background").lstrip("#")[i:i + 2], 16)
                           for i in (0, 2, 4)])

    # The picture as a user sees it differs from the background over the cell.
    shot = _pixels(browser.screenshot())
    assert shot.shape == (H, W, 3)
    differs = np.abs(shot - background).sum(axis=2) > 30
    assert differs.mean() > 0.2

    # The parts' silhouettes sit where their poses project through the page's camera.
    vp = np.asarray(browser.evaluate("window.lama.viewProjection()"), dtype=float).reshape(4, 4).T
    colours = browser.evaluate("window.lama.setIdColours(true)")
    ids = _pixels(browser.screenshot())
    browser.evaluate("window.lama.setIdColours(false)")
    _, world, _ = load_world(str(PISTON))
    page_poses = browser.evaluate("window.lama.poses()")
    for name, placed in world.parts.items():
        pose = np.asarray(page_poses[name], dtype=float).reshape(4, 4).T
        assert np.allclose(pose, placed.pose.matrix(), atol=1e-9), name
        mesh = part_mesh(placed.part)
        ndc = _project(vp, placed.pose.apply(np.asarray(mesh.vertices)))
        expected = _rasterise(ndc, np.asarray(mesh.faces))
        seen = np.abs(ids - np.asarray(colours[name])).sum(axis=2) <= 6
        assert expected.sum() > 20, f"{name} projects to {expected.sum()} pixels"
        assert seen.sum() >= 0.6 * expected.sum(), f"{name}: {seen.sum()} pixels drawn of {expected.sum()} projected"
        inside = (seen & _dilate(expected, 2)).sum() / seen.sum()
        assert inside > 0.98, f"{name}: only {inside:.1%} of its drawn pixels lie in its projection"
        # Where the part is drawn the user's picture is not the background.
        assert differs[seen].mean() > 0.95

    # A name on hover: the pointer over the piston's projected centre.
    piston = world.parts["PISTON"]
    c = _project(vp, piston.pose.apply(np.asarray(part_mesh(piston.part).vertices)).mean(axis=0)[None, :])[0]
    x, y = (c[0] + 1) / 2 * W, (1 - c[1]) / 2 * H
    browser.call("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": float(x), "y": float(y)})
    time.sleep(0.1)
    assert browser.evaluate("document.getElementById('lama-tip').textContent").startswith("PISTON")

    # A feature picked: the path shown resolves in the part.
    features = browser.evaluate("window.lama.scene.solids.find(s => s.name === 'PISTON').features")
    k = features.index("[PISTON PIN-HOLE]")
    assert browser.evaluate(f"window.lama.pick('PISTON', {k})") == "[PISTON PIN-HOLE]"
    assert "[PISTON PIN-HOLE]" in browser.evaluate("document.getElementById('lama-picked').textContent")
    for path in features:
        names = path.strip("[]").split()
        assert resolve(piston.part, tuple(names[1:])).part is not None

    # The interaction volumes' toggle shows one per uncertain part.
    assert browser.evaluate("window.lama.toggle('uncertainty', true)") == 3
    assert browser.errors() == []


def test_trace_timeline_scrubs_to_the_last_motion(tmp_path, browser):
    trace = tmp_path / "inoue.jsonl"
    r = _lama("run", INOUE / "peg.llama", "--cell", INOUE / "cell.lama", "--backend", "kinematic", "--seed", "3",
              "--trace", trace)
    assert r.returncode == 0, r.stderr
    page = tmp_path / "inoue.html"
    r = _lama("view", INOUE / "cell.lama", "--trace", trace, "--program", INOUE / "peg.llama", "-o", page)
    assert r.returncode == 0, r.stderr
    browser.open(str(page))
    motions = browser.evaluate("window.lama.scene.trace.motions")
    assert len(motions) == 9
    duration = browser.evaluate("window.lama.duration")
    assert duration == pytest.approx(sum(m["duration_s"] for m in motions))
    browser.evaluate("window.lama.setTime(window.lama.duration)")
    status = browser.evaluate("document.getElementById('lama-status').textContent")
    last = motions[-1]
    assert last["statement"] in status and last["at"] in status and f"ended on {last['termination']}" in status
    current = browser.evaluate("[...document.querySelectorAll('#lama-program .line.current')].map(e => e.dataset.line)")
    assert current == [str(last["line"])]
    browser.evaluate("window.lama.setTime(0)")
    assert motions[0]["statement"] in browser.evaluate("document.getElementById('lama-status').textContent")
    assert browser.errors() == []
