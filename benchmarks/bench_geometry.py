"""Cost of the foundation: reading, exact volumes, meshes, convex pieces.

Run: python benchmarks/bench_geometry.py

Each figure is a ratio against a baseline measured in the same process (the
machines are shared and noisy): the raw manifold3d CSG of the same primitives,
built directly from manifold3d's own cube and cylinder constructors.
"""

from __future__ import annotations

import time

import manifold3d

from lama.cli import example_path
from lama.geometry.decompose import _decompose as decompose  # uncached: measure the work
from lama.geometry.mesh import part_mesh
from lama.geometry.primitives import Cuboid
from lama.read.model import load


def best_of(fn, repeat: int = 7, number: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return min(times)


def raw_manifold(part):
    """The baseline: the same CSG with manifold3d's own primitives."""
    pos, neg = [], []
    for o in part.objects:
        p = o.primitive
        if isinstance(p, Cuboid):
            m = manifold3d.Manifold.cube((p.x, p.y, p.z), True)
        else:
            m = manifold3d.Manifold.cylinder(p.length, p.polygon_radius, p.polygon_radius, p.sides, True)
        m = m.transform(o.frame.matrix3x4())
        (neg if p.negative else pos).append(m)
    body = manifold3d.Manifold.batch_boolean(pos, manifold3d.OpType.Add)
    if neg:
        body = body - manifold3d.Manifold.batch_boolean(neg, manifold3d.OpType.Add)
    return body.volume()


def main() -> None:
    path = example_path("piston", "parts.lama")
    t_load = best_of(lambda: load(path))
    model = load(path)
    rows = []
    for name in model.top_parts:
        part = model.parts[name]
        base = best_of(lambda: raw_manifold(part))
        t_vol = best_of(lambda: part.polyhedral_volume())
        t_mesh = best_of(lambda: part_mesh(part))
        t_dec = best_of(lambda: decompose(part, True, 1e-6), repeat=3, number=1)
        rows.append((name, base, t_vol, t_mesh, t_dec, len(decompose(part, True, 1e-6).pieces)))
    print(f"load examples/piston/parts.lama: {t_load * 1e3:.2f} ms")
    print(f"{'part':<11} {'raw CSG ms':>10} {'volume x':>9} {'mesh x':>7} {'pieces x':>9} {'pieces':>6}")
    for name, base, t_vol, t_mesh, t_dec, n in rows:
        print(f"{name:<11} {base * 1e3:>10.3f} {t_vol / base:>9.1f} {t_mesh / base:>7.2f} {t_dec / base:>9.0f} {n:>6}")
    print("(x: time as a multiple of the raw manifold3d CSG of the same part, same process)")


if __name__ == "__main__":
    main()
