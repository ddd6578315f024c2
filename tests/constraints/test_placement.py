"""Building the world from a cell: PLACE by pose and PLACE ... SUCH-THAT (FINDSPACE).

The checks are independent of the solver: relations are re-evaluated, collisions
are re-checked with raw coal on the parts' convex pieces, and nearness is
checked against a grid search over the same legal regions.
"""

import math

import coal
import numpy as np
import pytest

from lama.cli import example_path
from lama.constraints.evaluate import evaluate
from lama.constraints.placement import (ORIENTATION_STEPS, SUPPORT_WITHIN, InitialCollision, NoPlacement,
                                        PlacementOptions, build_world)
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame, rot_z
from lama.read import load, loads
from lama.units import INCH
from lama.tolerances import OVERLAP_EPS
from tests._shared import coal_convex


def world_of(path):
    model = load(path)
    return model, *build_world(model.cell, dict(model.parts))


def raw_collisions(world):
    """Every pair of solids whose convex pieces coal finds overlapping beyond OVERLAP_EPS."""
    shapes = {}
    for name, placed in world.placed_all().items():
        shapes[name] = [coal_convex(p.polyhedron.transformed(placed.pose)) for p in decompose(placed.part).pieces]
    names = list(shapes)
    hits = []
    req = coal.DistanceRequest()
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            for sa in shapes[a]:
                for sb in shapes[b]:
                    res = coal.DistanceResult()
                    d = coal.distance(sa, coal.Transform3s(), sb, coal.Transform3s(), req, res)
                    if d < -OVERLAP_EPS:
                        hits.append((a, b, d))
    return hits


def test_piston_cell_resolves_every_part_and_is_free_of_collision():
    model, world, reports = world_of(example_path("piston", "cell.lama"))
    assert set(world.parts) == {"ROD", "PISTON-PIN", "PISTON"}
    assert set(reports) == {"PISTON-PIN", "PISTON"}
    for spec in model.cell.places:
        for rel in spec.such_that:
            assert evaluate(rel, world).holds, rel
    # The pin lies on its side: its axis horizontal, its centre a radius up.
    pin = world.parts["PISTON-PIN"].pose
    assert abs(pin.axis(2)[2]) < 1e-12
    assert pin.translation[2] == pytest.approx(0.0805 * INCH, abs=1e-12)
    assert raw_collisions(world) == []


def test_cluttered_cell_placement_is_legal_free_and_nearest():
    path = example_path("clutter", "cell.lama")
    model, world, reports = world_of(path)
    assert len(model.cell.obstacles) >= 20
    spec = model.cell.places[0]
    for rel in spec.such_that:
        assert evaluate(rel, world).holds
    assert raw_collisions(world) == []
    placed = world.parts["BRACKET"]
    near = np.array(spec.near)
    found = np.linalg.norm(placed.pose.translation[:2] - near)
    # NEAR itself is blocked, so the answer is a real search result.
    assert found > 0.005
    # Grid search with an independent exact test (separating axes on the
    # footprints): no legal spot is nearer NEAR, at any orientation tried.
    assert not _nearer_legal_spot(world, "BRACKET", near, found, step=0.002)


def _footprints(world, name):
    out = []
    for n, p in world.placed_all().items():
        if n == name:
            continue
        for piece in decompose(p.part).pieces:
            v = p.pose.apply(piece.polyhedron.vertices)
            out.append((v[:, 2].min(), v[:, 2].max(), _hull(v[:, :2])))
    return out


def _hull(points):
    from scipy.spatial import ConvexHull

    return points[ConvexHull(points).vertices]


def _separated(a, b):
    """Separating-axis test for two convex polygons: apart or touching within OVERLAP_EPS."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        normals = np.column_stack([edges[:, 1], -edges[:, 0]])
        normals /= np.linalg.norm(normals, axis=1)[:, None]
        pa, pb = a @ normals.T, b @ normals.T
        gap = np.maximum(pb.min(axis=0) - pa.max(axis=0), pa.min(axis=0) - pb.max(axis=0))
        if np.any(gap >= -OVERLAP_EPS):
            return True
    return False


def _nearer_legal_spot(world, name, near, found, step):
    placed = world.parts[name]
    pieces = decompose(placed.part).pieces
    z = placed.pose.translation[2]
    base = Frame(rot_z(0.0), (0, 0, 0)).rotation
    obstacles = _footprints(world, name)
    table = world.fixtures["TABLE"].part.bounds()
    r = found - 2 * step
    if r <= 0:
        return None
    gx, gy = np.meshgrid(np.arange(-r, r + step, step), np.arange(-r, r + step, step))
    pts = np.column_stack([gx.ravel(), gy.ravel()])
    pts = pts[np.linalg.norm(pts, axis=1) < r] + near
    tilt = placed.pose.rotation
    # The resting orientation without its turn about z (theta = 0).
    _, _, az = placed.pose.angles()
    rest = rot_z(-az) @ tilt
    for k in range(ORIENTATION_STEPS):
        frame = Frame(rot_z(2 * math.pi * k / ORIENTATION_STEPS) @ rest, (0, 0, z))
        v = np.vstack([frame.apply(p.polyhedron.vertices) for p in pieces])
        fp = _hull(v[:, :2])
        lo, hi = v.min(axis=0), v.max(axis=0)
        band = [o for o in obstacles if o[1] > lo[2] + OVERLAP_EPS and o[0] < hi[2] - OVERLAP_EPS]
        for p in pts:
            if np.any(p + fp.min(axis=0) < table[0][:2]) or np.any(p + fp.max(axis=0) > table[1][:2]):
                continue
            moved = fp + p
            if all(_separated(moved, o[2]) for o in band if np.all(o[2].min(axis=0) < moved.max(axis=0)) and np.all(moved.min(axis=0) < o[2].max(axis=0))):
                return (k, p)
    _ = base
    return None


def test_a_long_part_fits_only_turned_fig_3_6():
    """Thesis fig. 3.6: the box FINDSPACE of III.3.2 cannot find this; LAMA does."""
    text = """(OBJECT (TYPE RECT) (X 4) (Y 0.4) (Z 0.4) (NAME ROD-BODY)) (PART LONG ROD-BODY)
(TABLE (X 3.4) (Y 3.4))
(OBSTACLE NW (TYPE RECT) (X 1) (Y 1) (Z 1) (AT -1.2 1.2 0.5))
(OBSTACLE SE (TYPE RECT) (X 1) (Y 1) (Z 1) (AT 1.2 -1.2 0.5))
(PLACE LONG SUCH-THAT (AGAINST [LONG BOTTOM] [TABLE TOP]) (NEAR 0 0))"""
    model = loads(text, "fig36.lama")
    # The thesis's figure keeps the rod on the table: the support rule that
    # asks the footprint to stay within the support face.
    world, reports = build_world(model.cell, dict(model.parts), PlacementOptions(support=SUPPORT_WITHIN))
    theta = reports["LONG"]["theta_rad"]
    # Longer than the table's side (3.4 in): it fits only along the free diagonal.
    assert math.cos(theta) * math.sin(theta) > 0.4  # near 45 (or 225) degrees
    assert raw_collisions(world) == []
    assert evaluate(model.cell.places[0].such_that[0], world).holds


def test_two_parts_placed_in_each_other_are_rejected_with_both_names(tmp_path):
    parts = example_path("piston", "parts.lama")
    f = tmp_path / "bad.lama"
    f.write_text(
        f'(INCLUDE "{parts}")\n(TABLE (X 24) (Y 24))\n'
        "(PLACE ROD (AT 6.0 4.0 0.1) (ANGLES 0 PI/2 0))\n"
        "(PLACE PISTON-PIN (AT 6.1 4.0 0.1) (ANGLES 0 PI/2 0))\n"
    )
    model = load(f)
    with pytest.raises(InitialCollision) as e:
        build_world(model.cell, dict(model.parts))
    msg = e.value.message
    assert "ROD" in msg and "PISTON-PIN" in msg and "overlapping by" in msg
    assert e.value.span.line == 4
    assert e.value.pairs and {e.value.pairs[0][0], e.value.pairs[0][1]} == {"ROD", "PISTON-PIN"}


def test_pin_resting_in_the_piston_pin_hole_is_not_a_collision(tmp_path):
    parts = example_path("piston", "parts.lama")
    f = tmp_path / "ok.lama"
    f.write_text(
        f'(INCLUDE "{parts}")\n(TABLE (X 24) (Y 24))\n'
        "(PLACE PISTON (AT 0 0 0.3))\n"
        "(PLACE PISTON-PIN (AT 0 0 0.3) (ANGLES 0 PI/2 0))\n"
    )
    model = load(f)
    world, _ = build_world(model.cell, dict(model.parts))
    assert raw_collisions(world) == []


def test_no_room_carries_its_evidence():
    text = """(OBJECT (TYPE RECT) (X 5) (Y 5) (Z 1) (NAME SLAB)) (PART BIG SLAB)
(TABLE (X 6) (Y 6))
(OBSTACLE POST (TYPE RECT) (X 1) (Y 1) (Z 2) (AT 0 0 1))
(PLACE BIG SUCH-THAT (AGAINST [BIG BOTTOM] [TABLE TOP]))"""
    model = loads(text, "room.lama")
    with pytest.raises(NoPlacement) as e:
        build_world(model.cell, dict(model.parts), PlacementOptions(support=SUPPORT_WITHIN))
    assert e.value.support == "TABLE" and "POST" in e.value.obstacles


def test_order_relations_narrow_the_region():
    text = """(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME CUBE)) (PART BLOCK CUBE)
(TABLE (X 12) (Y 12))
(OBSTACLE WALL (TYPE RECT) (X 1) (Y 4) (Z 2) (AT 2 0 1))
(PLACE BLOCK SUCH-THAT (AGAINST [BLOCK BOTTOM] [TABLE TOP]) (RIGHT-OF [BLOCK] [WALL]) (NEAR 0 0))"""
    model = loads(text, "order.lama")
    world, _ = build_world(model.cell, dict(model.parts))
    x = world.parts["BLOCK"].pose.translation[0]
    # Right of the wall (x >= 2.5 in) with the block's half width 0.5 in: x = 3.0 in.
    assert x == pytest.approx(3.0 * INCH, abs=1e-9)
