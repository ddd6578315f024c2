"""Traces that can be replayed (issue 14, deliverable 2; docs/views.md).

Inoue's insertion (examples/inoue/peg.llama on examples/inoue/cell.lama) is
run with a trace on the kinematic backend (by ``lama run --trace``, and by the
trial runner in this process with the same writer, to hold the backend's final
world) and once on the physical one.  The trace's pose samples must be spaced
0.02 s of simulated time within each motion (50 Hz, from the motion's start),
end each motion with a sample at its end, and place the PIN, at the last
sample, where the backend left it (within 0.1 mm, every corner of its
bounds).  ``lama view --trace`` builds the page from the trace; where Chromium
is installed, the page scrubbed to its end draws the PIN there too.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lama.cli import _TraceWriter, load_world
from lama.geometry.frame import Frame
from lama.geometry.mesh import part_mesh
from lama.llama import read_file
from lama.read.relations import read_relation
from lama.read.sexpr import parse
from lama.units import LENGTH_UNITS
from lama.verify.trial import Goal, Trial, run_trial
from lama.view.headless import Browser, find_chromium

ROOT = Path(__file__).resolve().parents[2]
INOUE = ROOT / "examples" / "inoue"
CELL, PROGRAM = INOUE / "cell.lama", INOUE / "peg.llama"
GOAL = "(FITS-IN [PIN] [BLOCK HOLE])"
SEED = 3
#: The acceptance's bound (metres) and the default sample spacing (s).
WITHIN = 1e-4
PERIOD = 0.02
#: Float rounding of summed durations (s).
TIME_EPS = 1e-9


def _lama(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lama.cli", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, timeout=300)


def _trial_with_trace(backend: str, path: Path):
    """Run the Inoue trial in this process, its trace written by ``lama run``'s own writer."""
    model, world, _ = load_world(str(CELL))
    program = read_file(str(PROGRAM))
    goal = Goal(read_relation(parse(GOAL, "<goal>")[0], model.unit), GOAL)
    writer = _TraceWriter(str(path))
    writer.header(str(PROGRAM), str(CELL), backend, SEED, program.unit)
    try:
        result = run_trial(Trial(program, world, (goal,), backend=backend, seed=SEED, unit=model.unit),
                           writer.motion, writer.sample)
    finally:
        writer.close()
    return model, result


def _lines(path: Path) -> list[dict]:
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()]


def _pose(vector, scale: float) -> Frame:
    x, y, z, qx, qy, qz, qw = vector
    rot = np.array([[1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
                    [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
                    [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)]])
    return Frame(rot, (x * scale, y * scale, z * scale), check=False)


def _corners(world, name: str) -> np.ndarray:
    """The corners of the part's bounds in its own frame (metres)."""
    verts = np.asarray(part_mesh(world.parts[name].part).vertices, dtype=float)
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    return np.array([[a, b, c] for a in (lo[0], hi[0]) for b in (lo[1], hi[1]) for c in (lo[2], hi[2])])


def _apart(a: Frame, b: Frame, corners: np.ndarray) -> float:
    return float(np.max(np.linalg.norm(a.apply(corners) - b.apply(corners), axis=1)))


def _check_samples(lines: list[dict], scale: float) -> list[dict]:
    """Every motion's samples, on its line: on the grid from its start (0 only for
    the first), its last one at its end (``end``); the samples, each with its
    motion's statement."""
    assert all("termination" in d for d in lines[1:]), "a line after the header that is not a motion's"
    groups = [(d, [{"statement": d["statement"], "at": d["at"], **x} for x in d.get("samples", [])])
              for d in lines[1:]]
    assert len(groups) == 9
    t0 = 0.0
    for i, (motion, pending) in enumerate(groups):
        t1 = t0 + motion["duration_s"]
        assert pending, f"no sample of motion {i}, {motion['statement']}"
        assert pending[-1].get("end") is True and pending[-1]["t"] == pytest.approx(t1, abs=TIME_EPS)
        grid = pending[:-1]
        assert all(s["statement"] == motion["statement"] and s["at"] == motion["at"] for s in pending)
        assert not any(s.get("end") for s in grid)
        k0 = 0 if i == 0 else 1
        expected = [t0 + k * PERIOD for k in range(k0, k0 + len(grid))]
        assert [s["t"] for s in grid] == pytest.approx(expected, abs=TIME_EPS)
        # the grid covers the motion: its next time would be at or past the end
        assert (expected[-1] if expected else t0) + PERIOD >= t1 - TIME_EPS
        assert all(s["t"] < t1 - TIME_EPS for s in grid)
        for s in pending:
            assert set(s["poses"]) >= {"HAND", "PIN", "BLOCK", "VISE"}
            for v in s["poses"].values():
                assert len(v) == 7 and np.linalg.norm(v[3:]) == pytest.approx(1.0, abs=1e-9)
            assert s["g"] * scale > 0.0
        t0 = t1
    return [s for _m, pending in groups for s in pending]


@pytest.fixture(scope="module")
def kinematic(tmp_path_factory):
    folder = tmp_path_factory.mktemp("replay")
    path = folder / "kinematic.jsonl"
    model, result = _trial_with_trace("kinematic", path)
    assert result.assembled, result.message
    return folder, path, model, result


def test_kinematic_trace_samples_every_motion_and_ends_on_the_final_pose(kinematic):
    _folder, path, model, result = kinematic
    lines = _lines(path)
    scale = LENGTH_UNITS[model.unit]
    samples = _check_samples(lines, scale)
    last = samples[-1]
    final = result.final
    corners = _corners(final, "PIN")
    assert _apart(_pose(last["poses"]["PIN"], scale), final.parts["PIN"].pose, corners) < WITHIN
    # the trace's motions carry the thresholds they ran under: the landing's WHILE
    # (XFORCE < 1 N) and the emergency stop (30 N, its torque bound)
    motions = lines[1:]
    landing = motions[2]
    assert landing["thresholds"]["x"] == pytest.approx(1.0)
    assert landing["thresholds"]["emergency"]["force"] == pytest.approx(30.0)
    assert motions[-1]["thresholds"]["x"] == pytest.approx(3.0)  # PUSH-INTO's WITH (XFORCE = 3)
    assert set(motions[0]["thresholds"]) == {"emergency"}  # a plain turn: the emergency stop alone


def test_lama_run_trace_writes_the_same_samples(kinematic):
    folder, path, _model, _result = kinematic
    out = folder / "cli.jsonl"
    r = _lama("run", PROGRAM, "--cell", CELL, "--backend", "kinematic", "--seed", SEED, "--trace", out)
    assert r.returncode == 0, r.stderr + r.stdout
    ours, theirs = _lines(path)[1:], _lines(out)[1:]
    assert len(ours) == len(theirs)
    for a, b in zip(ours, theirs):
        assert a["statement"] == b["statement"] and len(a["samples"]) == len(b["samples"])
        for x, y in zip(a["samples"], b["samples"]):
            assert x["t"] == pytest.approx(y["t"], abs=TIME_EPS)
            for name, v in x["poses"].items():
                assert v == pytest.approx(y["poses"][name], abs=1e-9)


def test_physics_trace_samples_every_motion_and_ends_on_the_final_pose(tmp_path):
    path = tmp_path / "physics.jsonl"
    model, result = _trial_with_trace("physics", path)
    assert result.assembled, result.message
    scale = LENGTH_UNITS[model.unit]
    samples = _check_samples(_lines(path), scale)
    final = result.final
    assert _apart(_pose(samples[-1]["poses"]["PIN"], scale), final.parts["PIN"].pose, _corners(final, "PIN")) < WITHIN
    # The held pin moves with the hand between samples: rigidly, whatever the grasp's slip.
    hand0, pin0 = (_pose(samples[0]["poses"][n], scale) for n in ("HAND", "PIN"))
    grip = hand0.inverse() @ pin0
    mid = samples[len(samples) // 2]
    held = _pose(mid["poses"]["HAND"], scale) @ grip
    assert _apart(held, _pose(mid["poses"]["PIN"], scale), _corners(final, "PIN")) < 5e-4


def test_lama_view_replays_the_trace_to_the_final_pose(kinematic):
    folder, path, model, result = kinematic
    page = folder / "inoue.html"
    r = _lama("view", CELL, "--trace", path, "--program", PROGRAM, "-o", page)
    assert r.returncode == 0, r.stderr
    assert page.stat().st_size > 0
    if find_chromium() is None:
        pytest.skip("no Chromium on PATH: the page is built, its drawing not checked")
    final = result.final
    with Browser(640, 480) as browser:
        browser.open(str(page))
        browser.evaluate("window.lama.setTime(window.lama.duration)")
        drawn = browser.evaluate("window.lama.poses()")
        assert browser.errors() == []
    m = np.asarray(drawn["PIN"], dtype=float).reshape(4, 4).T  # column-major, metres
    pin = Frame(m[:3, :3], m[:3, 3], check=False)
    assert _apart(pin, final.parts["PIN"].pose, _corners(final, "PIN")) < WITHIN
    hand = np.asarray(drawn["HAND"], dtype=float).reshape(4, 4).T
    last = _lines(path)[-1]["samples"][-1]
    true_hand = _pose(last["poses"]["HAND"], LENGTH_UNITS[model.unit])
    assert np.allclose(hand[:3, 3], true_hand.translation, atol=WITHIN)
