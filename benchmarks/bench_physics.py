"""Time the physical backend (lama.sim.physics) against bare MuJoCo, in one process.

    python benchmarks/bench_physics.py

On the Inoue cell (src/lama/examples/inoue/cell.lama: a pin gripped by friction
in the hand, a block clamped in the vise), two motions:

- *free*: the hand carries the pin 0.3 in up and back down in free space;
- *contact*: the aligned pin pushed into the hole and along it (the pin touching
  the bore, the grip squeezing it).

For each, the simulated seconds per wall second of ``PhysicsBackend.execute``
(its 1 kHz controller, the sensor model, the penetration measurement every tick)
and of a bare loop on the same model from the same state: one
``mujoco.mj_step(model, data)`` call per physics step, and one call per control
tick with ``nstep=10``.  Each is printed, and the backend's as a ratio to each
bare loop's (its overhead).  Also the backend with the penetration measurement
off, to show what it costs.  Seeded; wall times vary with the machine.

    python benchmarks/bench_physics.py --sampling [--repeats N]

The cost of pose samples for replay (docs/views.md): the Inoue program
(examples/inoue/peg.llama, seed 3) run by the trial runner on the physical
backend with and without ``on_sample`` (50 Hz of simulated time, the samples
kept in a list), alternately in this process (the order alternating), N
times each; the wall time of each and the median ratios sampled / plain of
wall and of CPU time (the CPU's is the steadier on a shared machine).
"""

from __future__ import annotations

import statistics
import sys
import time

import mujoco

from lama.constraints.placement import build_world
from lama.read import load
from lama.sim.physics import PhysicsBackend, PhysicsOptions
from lama.sim.protocol import AxisMotion, MotionCommand
from lama.sim.registry import backend_at
from lama.sim.start import Sampling
from lama.units import INCH

CELL = "src/lama/examples/inoue/cell.lama"
SEED = 1976
#: Nominal geometry: neither the parts' uncertainty nor the hand's positioning error drawn.
NOMINAL = Sampling(uncertainty=False, positioning_error=False)


def _backend(penetration: bool) -> PhysicsBackend:
    """The physical backend on the Inoue cell as read, from the start the cell
    states (the PIN held by the HAND, the BLOCK clamped by the VISE, the
    MANIPULATOR's START), with or without the penetration measurement."""
    model = load(CELL)
    world, _ = build_world(model.cell, dict(model.parts))
    options = PhysicsOptions(penetration_every=1 if penetration else 0)
    return backend_at("physics", world, SEED, dict(world.manipulator.start), options, NOMINAL)


def _bare(backend: PhysicsBackend, seconds: float) -> tuple[float, float]:
    """Simulated seconds per wall second of bare mj_step loops from the backend's
    present state (on a copy of its data): per step, and per tick of 10 steps."""
    md = backend.model
    steps = int(round(seconds / md.opt.timestep))
    out = []
    for batched in (False, True):
        d = mujoco.MjData(md)
        d.qpos[:] = backend.data.qpos
        d.qvel[:] = backend.data.qvel
        d.act[:] = backend.data.act
        d.ctrl[:] = backend.data.ctrl
        d.eq_active[:] = backend.data.eq_active
        mujoco.mj_forward(md, d)
        t0 = time.perf_counter()
        if batched:
            for _ in range(steps // 10):
                mujoco.mj_step(md, d, nstep=10)
        else:
            for _ in range(steps):
                mujoco.mj_step(md, d)
        out.append(seconds / (time.perf_counter() - t0))
    return out[0], out[1]


def _run(backend: PhysicsBackend, commands) -> float:
    t_sim = backend.time
    t0 = time.perf_counter()
    for c in commands:
        backend.execute(c)
    return (backend.time - t_sim) / (time.perf_counter() - t0)


def free_motion(penetration: bool) -> tuple[float, PhysicsBackend]:
    b = _backend(penetration)
    up = MotionCommand((AxisMotion("Z", 0.3 * INCH),), emergency_stop=30.0)
    down = MotionCommand((AxisMotion("Z", -0.3 * INCH),), emergency_stop=30.0)
    return _run(b, [up, down]), b


def contact_motion(penetration: bool) -> tuple[float, PhysicsBackend]:
    b = _backend(penetration)
    b.execute(MotionCommand((AxisMotion("X", 0.1 * INCH + 0.5e-3),), emergency_stop=30.0))  # 0.5 mm into the hole
    push = MotionCommand((AxisMotion("X", 0.2 * INCH, push=3.0),), emergency_stop=30.0, comply={"Y": 0.0, "Z": 0.0})
    return _run(b, [push]), b


def sampling_cost(repeats: int = 3) -> int:
    """The Inoue program with and without pose samples (the module notes)."""
    from lama.llama import read_file
    from lama.verify.trial import Trial, run_trial

    model = load("examples/inoue/cell.lama")
    world, _ = build_world(model.cell, dict(model.parts))
    program = read_file("examples/inoue/peg.llama")
    trial = Trial(program, world, (), backend="physics", seed=3, unit=model.unit)
    plain, sampled, counts = [], [], []
    for i in range(repeats):  # the order alternates (plain first, then sampled first), against drift
        for with_samples in ((False, True) if i % 2 == 0 else (True, False)):
            samples: list = []
            w0, c0 = time.perf_counter(), time.process_time()
            run_trial(trial, on_sample=samples.append if with_samples else None)
            took = (time.perf_counter() - w0, time.process_time() - c0)
            (sampled if with_samples else plain).append(took)
            if with_samples:
                counts.append(len(samples))

    def ratio(k: int) -> float:
        return statistics.median(b[k] / a[k] for a, b in zip(plain, sampled))

    print(f"Inoue on physics, {repeats} runs each ({counts[0]} samples at 50 Hz): wall s plain "
          f"{' '.join(f'{t[0]:.2f}' for t in plain)}, sampled {' '.join(f'{t[0]:.2f}' for t in sampled)}; "
          f"ratio sampled/plain median: wall {ratio(0):.3f}, CPU {ratio(1):.3f}")
    return 0


def main() -> int:
    if "--sampling" in sys.argv:
        n = int(sys.argv[sys.argv.index("--repeats") + 1]) if "--repeats" in sys.argv else 3
        return sampling_cost(n)
    print(f"{'motion':8s} {'backend':>9s} {'no pen.':>9s} {'bare/step':>10s} {'bare/tick':>10s} "
          f"{'ratio/step':>11s} {'ratio/tick':>11s}   (simulated s per wall s)")
    for name, fn in (("free", free_motion), ("contact", contact_motion)):
        rate, b = fn(True)
        rate_nopen, _ = fn(False)
        step, tick = _bare(b, 1.0)
        print(f"{name:8s} {rate:9.3f} {rate_nopen:9.3f} {step:10.3f} {tick:10.3f} {rate / step:11.3f} {rate / tick:11.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
