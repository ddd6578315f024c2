"""Cost of LLAMA (lama.llama) and the kinematic backend (lama.sim.kinematic): a plain script.

    python benchmarks/bench_llama.py

1. The interpreter: steps (evaluations of compound forms) per second on a
   counting loop (PROG, GO, COND, SETQ, + and <), against a plain Python loop
   doing the same arithmetic in the same process, and the reading of a
   program (text to checked tree) in forms per second.
2. The kinematic backend: motions per second, for a guarded descent that stops
   on a block and its free return, a closing grip that measures the block, a
   complying slide up a ramp, a rotation sliding on a block's top and one
   stopped by the block, against
   raw ``coal.distance`` queries between two boxes (the unit of work every
   motion is made of), in the same process.

Deterministic; about twenty seconds.
"""

from __future__ import annotations

import sys
import time

import coal
import numpy as np

from lama.constraints.placement import build_world
from lama.llama import read_program, run_program
from lama.read import loads
from lama.sim.registry import build_backend
from lama.sim.start import nominal_start

INCH = 0.0254

CELL = """
(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT)
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT 0 0 0.4))
(OBSTACLE RAMP (TYPE RECT) (X 4) (Y 4) (Z 0.2) (AT 5 0 0.8) (ANGLES 0 (DEGREES -20) 0))
"""


def timed(fn, min_time=1.0):
    """(calls, seconds) of repeating ``fn`` for at least ``min_time`` seconds."""
    fn()
    n, t0 = 0, time.perf_counter()
    while True:
        fn()
        n += 1
        dt = time.perf_counter() - t0
        if dt >= min_time:
            return n, dt


# --- 1. the interpreter ------------------------------------------------------------------


LOOP = """
(SETQ I 0) (SETQ S 0)
(PROG ()
  L (SETQ I (+ I 1))
    (SETQ S (+ S (* I 2)))
    (COND ((< I {n}) (GO L))))
S
"""


def python_loop(n: int) -> int:
    i = s = 0
    while True:
        i = i + 1
        s = s + i * 2
        if not i < n:
            return s


class _NoArm:
    """A backend for programs that do not move."""

    name = "NONE"
    axes = ("X", "Y", "Z", "R", "G", "VRY", "VG")
    rotations = ("R", "VRY")
    accuracy = resolution = 0.0


def bench_interpreter(out):
    n = 20000
    program = read_program(LOOP.format(n=n))
    result = run_program(program, _NoArm())
    assert result.value == python_loop(n)
    calls, dt = timed(lambda: run_program(program, _NoArm()))
    steps_rate = result.steps * calls / dt
    pcalls, pdt = timed(lambda: python_loop(n))
    # The Python loop's "steps": the same compound forms, one per operation.
    py_rate = result.steps * pcalls / pdt
    out.append(("interpreter", "steps/s", steps_rate, "python loop, same operations", py_rate))
    text = "\n".join(
        f"(DEFUN F{i} (A B) (CHANGE X BY (INCH 0.1) WHILE (XFORCE < DETECT-CONTACT)) "
        f"(COND ((CONTACT? X 0.0 0.1) (ERROR \"missed {i}\"))) (SETQ A (+ A B)))"
        for i in range(200)
    )
    forms = 200
    rcalls, rdt = timed(lambda: read_program(text))
    out.append(("reader", "forms/s", forms * rcalls / rdt, "", None))


# --- 2. the kinematic backend ------------------------------------------------------------------


def bench_backend(out):
    model = loads(CELL, "bench.lama")
    world, _ = build_world(model.cell, dict(model.parts))
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    req.gjk_tolerance = 1e-9
    res = coal.DistanceResult()
    a, b = coal.Box(0.0254, 0.0254, 0.0254), coal.Box(0.0254, 0.0127, 0.02)
    ta = coal.Transform3s(np.eye(3), np.zeros(3))
    poses = [coal.Transform3s(np.eye(3), np.array([0.03 + 0.001 * k, 0.002 * k, 0.0])) for k in range(50)]

    def raw():
        for tb in poses:
            res.clear()
            coal.distance(a, ta, b, tb, req, res)

    rcalls, rdt = timed(raw)
    coal_rate = len(poses) * rcalls / rdt

    # Each case returns the hand to where it started, so one backend serves every repetition.
    cases = {
        "guarded descent onto a block and back": (
            {"Z": 3 * INCH, "G": 0.0},
            "(CHANGE Z BY -3 WHILE (ZFORCE < (OUNCE 4))) (MOVE Z TO 3)",
            2,
        ),
        "grip closing on a block, then opening": (
            {"Z": 0.3 * INCH},
            "(MOVE G TO 0 WHILE (GFORCE < (NEWTON 5))) (MOVE G TO 1.5)",
            2,
        ),
        "complying slide up a 20 degree ramp and back": (
            {"X": 1.5 * INCH, "Z": 0.3 * INCH, "G": 0.0},
            "(CHANGE X BY 3 WITH (ZFORCE = 0)) (MOVE X TO 1.5) (MOVE Z TO 0.3)",
            3,
        ),
        "quarter turn sliding on the block's top and back": (
            {"Z": 0.05 * INCH + 1e-8},
            "(CHANGE R BY (DEGREE 90)) (CHANGE R BY (DEGREE -90))",
            2,
        ),
        "quarter turn into the block, blocked, and back": (
            {"Y": 0.5 * INCH, "Z": 0.3 * INCH, "G": 0.0},
            "(CHANGE R BY (DEGREE 90) WHILE (RFORCE < 0.05)) (MOVE R TO 0)",
            2,
        ),
    }
    for name, (start, text, motions) in cases.items():
        program = read_program(text)
        backend = build_backend("kinematic", nominal_start(world, start))
        before = backend.positions()

        def once():
            run_program(program, backend)

        calls, dt = timed(once, 2.0)
        after = backend.positions()
        assert all(abs(after[k] - before[k]) < 1e-9 for k in before), (name, before, after)
        out.append((f"kinematic: {name}", "motions/s", motions * calls / dt, "raw coal box-box distances", coal_rate))


def main() -> int:
    out: list = []
    bench_interpreter(out)
    bench_backend(out)
    width = max(len(r[0]) for r in out)
    for name, unit, rate, base_name, base in out:
        line = f"{name:<{width}}  {rate:12.1f} {unit}"
        if base is not None:
            line += f"   ({base_name}: {base:,.0f}/s; ratio {rate / base:.3g})"
        sys.stdout.write(line + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
