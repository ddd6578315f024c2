"""Cost of INTERSECTION (lama.spatial.intersection): a plain script, not a test.

    python benchmarks/bench_intersection.py

1. Pairs of one-piece solids through ``intersect`` against raw ``coal.collide``
   on the same shapes and placements, in the same process: queries per second
   and their ratio, for pairs apart (the bounds reject them), pairs that overlap
   (coal's signed distance plus the exact intersection polyhedron) and the
   piston pin pushed 1 mm into its pin-hole (a part of 28 convex pieces).
2. The broad phase: ``IntersectionIndex.query`` on scenes of 10, 100 and 1000
   boxes at constant density, against brute force (``intersect`` with every
   solid), and ``collisions()`` against all pairs.

Seeded; about half a minute.
"""

from __future__ import annotations

import sys
import time

import coal
import numpy as np

from lama.geometry.frame import Frame
from lama.geometry.primitives import Cuboid
from lama.cli import example_path
from lama.read.model import load
from lama.spatial.intersection import IntersectionIndex, Solid, intersect

def rotation(rng) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def box(rng, name, centre, size) -> Solid:
    poly = Cuboid(*size).polyhedron.transformed(Frame(rotation(rng), centre))
    return Solid.from_polyhedra(name, [(name, poly)])


def convex(rng, name, centre) -> Solid:
    poly = Cuboid(*rng.uniform(0.5, 1.0, 3)).polyhedron.transformed(Frame(rotation(rng), centre))
    for _ in range(3):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        cut = poly.clip(n, float(n @ centre) + 0.25)
        if not cut.is_empty:
            poly = cut
    return Solid.from_polyhedra(name, [(name, poly)])


def rate(fn, items, min_time=0.5) -> float:
    """Calls per second of ``fn(*item)`` over ``items``, repeated for ``min_time`` s."""
    for it in items[: min(len(items), 20)]:
        fn(*it)
    n, t0 = 0, time.perf_counter()
    while True:
        for it in items:
            fn(*it)
        n += len(items)
        dt = time.perf_counter() - t0
        if dt >= min_time:
            return n / dt


def raw_collide_fn():
    req, res = coal.CollisionRequest(), coal.CollisionResult()

    def collide(a: Solid, b: Solid):
        hit = False
        for p in a.pieces:
            for q in b.pieces:
                res.clear()
                hit |= coal.collide(p.geometry, p.transform, q.geometry, q.transform, req, res)
        return hit

    return collide


def pairs_bench(out) -> None:
    rng = np.random.default_rng(1)
    collide = raw_collide_fn()
    kinds = {}
    for label, make in (("box-box", box), ("convex-convex", None)):
        apart, over = [], []
        while len(apart) < 200 or len(over) < 200:
            c = rng.uniform(-1.5, 1.5, 3)
            if make is box:
                a = box(rng, "A", np.zeros(3), rng.uniform(0.5, 1.0, 3))
                b = box(rng, "B", c, rng.uniform(0.5, 1.0, 3))
            else:
                a, b = convex(rng, "A", np.zeros(3)), convex(rng, "B", c)
            a.pieces, b.pieces
            (over if intersect(a, b) else apart).append((a, b))
        kinds[label + ", apart"] = apart[:200]
        kinds[label + ", overlapping"] = over[:200]
    model = load(example_path("piston", "parts.lama"))
    part = model.parts["PISTON"]
    piston = Solid.from_part(part, Frame.from_offset_angles((0.1, 0.2, 0.0), (0.2, 0.1, 0.3)))
    pin = Solid.from_part(model.parts["PISTON-PIN"], piston.pose @ part.object("PIN-HOLE").frame)
    side = piston.pose.apply_direction((0.0, 1.0, 0.0))
    kinds["pin in pin-hole (clear)"] = [(pin, piston)]
    kinds["pin 1 mm into the wall"] = [(pin.moved(Frame.translation_only(1e-3 * side)), piston)]
    out.append("1. intersection queries per second, lama.intersect vs raw coal.collide on the same pieces")
    out.append(f"   {'pairs':<28}{'intersect/s':>14}{'coal.collide/s':>16}{'ratio':>9}")
    for label, items in kinds.items():
        ours = rate(lambda a, b: intersect(a, b), items)
        raw = rate(collide, items)
        out.append(f"   {label:<28}{ours:>14,.0f}{raw:>16,.0f}{raw / ours:>8.1f}x")


def scene(rng, n):
    # Constant density: about 0.1 of the volume is filled, whatever n.
    side = (n * 1.0 / 0.1) ** (1.0 / 3.0)
    return [box(rng, f"S{k}", rng.uniform(0, side, 3), rng.uniform(0.4, 1.6, 3)) for k in range(n)], side


def broad_bench(out) -> None:
    rng = np.random.default_rng(2)
    out.append("")
    out.append("2. broad phase: IntersectionIndex against brute force (boxes at constant density, 50 probes)")
    out.append("   tree us: candidates() alone; query us: tree + narrow phase; brute us: intersect() with every solid")
    out.append(
        f"   {'solids':>7}{'build ms':>10}{'tree us':>9}{'query us':>10}{'brute us':>10}{'speed-up':>10}"
        f"{'near':>6}{'collisions() ms':>17}{'all pairs ms':>14}"
    )
    for n in (10, 100, 1000):
        solids, side = scene(rng, n)
        for s in solids:
            s.pieces
        t0 = time.perf_counter()
        index = IntersectionIndex(solids)
        build = (time.perf_counter() - t0) * 1e3
        probes = [(box(rng, f"Q{k}", rng.uniform(0, side, 3), rng.uniform(0.4, 1.6, 3)),) for k in range(50)]
        for (p,) in probes:  # the answers agree
            assert index.query(p) == tuple(h for s in solids for h in intersect(p, s))
        tree = 1e6 / rate(lambda p: index.candidates(p), probes)
        query = 1e6 / rate(lambda p: index.query(p), probes)
        brute = 1e6 / rate(lambda p: [h for s in solids for h in intersect(p, s)], probes, 0.3)
        near = np.mean([len(index.candidates(p)) for (p,) in probes])
        t0 = time.perf_counter()
        got = index.collisions()
        coll = (time.perf_counter() - t0) * 1e3
        t0 = time.perf_counter()
        every = tuple(h for i in range(n) for j in range(i + 1, n) for h in intersect(solids[i], solids[j]))
        allp = (time.perf_counter() - t0) * 1e3
        assert got == every
        out.append(
            f"   {n:>7}{build:>10.2f}{tree:>9.1f}{query:>10.1f}{brute:>10.1f}{brute / query:>9.1f}x"
            f"{near:>6.1f}{coll:>17.1f}{allp:>14.1f}"
        )


def main() -> int:
    out: list[str] = []
    t0 = time.perf_counter()
    pairs_bench(out)
    broad_bench(out)
    out.append("")
    out.append(f"total {time.perf_counter() - t0:.1f} s; Python {sys.version.split()[0]}, coal {coal.__version__}")
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
