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
3. Exact convex clipping and intersection (``ConvexPolyhedron.clip`` and
   ``.intersect``, vectorised) against the per-face loop they replaced, kept as
   the reference in tests/geometry/test_convex_clip_equivalence.py, on the
   same inputs in the same process: the piece pairs the thesis's IV.8 grasp
   computation intersects (``legal_grasps`` on examples/piston/rod-onto-pin.lama,
   ROD_INSERTION), fine cylinders (within 1 um of the circle, as the collision
   pieces are) crossing at random, and ``legal_grasps`` itself with the
   reference swapped in.  The answers are checked equal.

Seeded; about a minute.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import coal
import numpy as np

from lama.constraints.placement import build_world
from lama.geometry.convex import ConvexPolyhedron
from lama.geometry.frame import Frame
from lama.geometry.primitives import Cuboid, Cylinder
from lama.cli import example_path
from lama.grasp.operation import legal_grasps
from lama.read.model import load
from lama.spatial.intersection import IntersectionIndex, Solid, intersect

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.geometry.test_convex_clip_equivalence import (  # noqa: E402  (the reference loop)
    assert_same,
    reference_clip,
    reference_intersect,
)
from tests._shared import random_rotation  # noqa: E402
from tests.grasp._helpers import ROD_INSERTION  # noqa: E402

def box(rng, name, centre, size) -> Solid:
    poly = Cuboid(*size).polyhedron.transformed(Frame(random_rotation(rng), centre))
    return Solid.from_polyhedra(name, [(name, poly)])


def convex(rng, name, centre) -> Solid:
    poly = Cuboid(*rng.uniform(0.5, 1.0, 3)).polyhedron.transformed(Frame(random_rotation(rng), centre))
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


def iv8_world():
    model = load(example_path("piston", "rod-onto-pin.lama"))
    return build_world(model.cell, dict(model.parts))[0]


def iv8_pairs() -> list[tuple[ConvexPolyhedron, ConvexPolyhedron]]:
    """The (solid, solid) pairs one IV.8 ``legal_grasps`` intersects."""
    pairs = []
    own = ConvexPolyhedron.intersect

    def recording(a, b):
        pairs.append((a, b))
        return own(a, b)

    ConvexPolyhedron.intersect = recording
    try:
        legal_grasps(iv8_world(), ROD_INSERTION)
    finally:
        ConvexPolyhedron.intersect = own
    return pairs


def fine_cylinder_pairs(rng, n=12) -> list[tuple[ConvexPolyhedron, ConvexPolyhedron]]:
    out = []
    while len(out) < n:
        r = rng.uniform(0.003, 0.0127, 2)  # 1/8 to 1/2 in: 128 to 256 sides
        a = Cylinder(r[0], 0.05).fine_polyhedron().transformed(Frame(random_rotation(rng), np.zeros(3)))
        b = Cylinder(r[1], 0.05).fine_polyhedron().transformed(Frame(random_rotation(rng), rng.uniform(-0.005, 0.005, 3)))
        if not reference_intersect(a, b).is_empty:
            out.append((a, b))
    return out


def best_time(fn, items, repeat=5) -> float:
    """Seconds for ``fn(*item)`` over all ``items``, best of ``repeat``."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for it in items:
            fn(*it)
        best = min(best, time.perf_counter() - t0)
    return best


def clip_bench(out) -> None:
    rng = np.random.default_rng(3)
    pairs = iv8_pairs()
    fine = fine_cylinder_pairs(rng)
    out.append("")
    out.append("3. exact convex clip and intersect: vectorised against the reference loop (same inputs, same answers)")
    out.append(f"   {'inputs':<40}{'calls':>7}{'reference ms':>14}{'lama ms':>10}{'speed-up':>10}")

    def row(label, ours, ref, items):
        for it in items:  # the answers agree
            assert_same(ours(*it), ref(*it), *[x for x in it if isinstance(x, ConvexPolyhedron)])
        t_ref, t_ours = best_time(ref, items), best_time(ours, items)
        out.append(f"   {label:<40}{len(items):>7}{t_ref * 1e3:>14.1f}{t_ours * 1e3:>10.1f}{t_ref / t_ours:>9.1f}x")

    row("intersect: IV.8 grasp's piece pairs", ConvexPolyhedron.intersect, reference_intersect, pairs)
    row("intersect: fine cylinders crossing", ConvexPolyhedron.intersect, reference_intersect, fine)
    # Each IV.8 piece (the smaller of its pair) cut by planes through its centre.
    cuts = []
    for a, b in pairs:
        p = a if len(a.vertices) <= len(b.vertices) else b
        for _ in range(4):
            n = rng.normal(size=3)
            n /= np.linalg.norm(n)
            cuts.append((p, n, float(n @ p.vertices.mean(axis=0))))
    row("clip: IV.8 pieces through their centres", ConvexPolyhedron.clip, reference_clip, cuts)
    # The whole grasp computation, with the reference loop swapped in.
    own_clip, own_intersect = ConvexPolyhedron.clip, ConvexPolyhedron.intersect
    times, answers = {}, {}
    for label in ("reference", "lama") * 3:
        if label == "reference":
            ConvexPolyhedron.clip, ConvexPolyhedron.intersect = reference_clip, reference_intersect
        try:
            world = iv8_world()
            t0 = time.perf_counter()
            answers[label] = repr(legal_grasps(world, ROD_INSERTION))
            times[label] = min(times.get(label, float("inf")), time.perf_counter() - t0)
        finally:
            ConvexPolyhedron.clip, ConvexPolyhedron.intersect = own_clip, own_intersect
    assert answers["reference"] == answers["lama"]
    out.append(
        f"   {'legal_grasps, IV.8 (ROD_INSERTION)':<40}{1:>7}{times['reference'] * 1e3:>14.1f}"
        f"{times['lama'] * 1e3:>10.1f}{times['reference'] / times['lama']:>9.1f}x"
    )


def main() -> int:
    out: list[str] = []
    t0 = time.perf_counter()
    pairs_bench(out)
    broad_bench(out)
    clip_bench(out)
    out.append("")
    out.append(f"total {time.perf_counter() - t0:.1f} s; Python {sys.version.split()[0]}, coal {coal.__version__}")
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
