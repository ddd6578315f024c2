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
"""

from __future__ import annotations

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


def main() -> int:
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
