"""PLACE ... SUCH-THAT by ranges (issue 11): every relation of the repertoire
narrows the search, cylinders are one model for placement and the overlap
check, AGAINST needs only overlapping faces, errors point at their relation.

The checks are independent of the solver: relations are re-evaluated on the
state (``evaluate``), collisions are checked on raw coal shapes (true
``coal.Cylinder`` for every whole positive cylinder, as LANGUAGE.md 3 says a
CYL is wherever a collision is decided) without the project's intersection code.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import coal
import numpy as np
import pytest

from lama.cli import main as cli_main
from lama.constraints.evaluate import evaluate
from lama.constraints.ranges import compile_relation
from lama.constraints.placement import (SUPPORT_CENTRE, SUPPORT_OVERLAP, SUPPORT_WITHIN, NoPlacement,
                                        PlacementOptions, build_world)
from lama.geometry.decompose import decompose
from lama.geometry.primitives import Cylinder
from lama.read import load, loads
from lama.tolerances import OVERLAP_EPS
from lama.units import INCH, LENGTH_UNITS
from tests._shared import coal_convex

#: The length units a .lama file can name (LANGUAGE.md 2; CM is a unit of the
#: library's, not of the reader's).
READABLE_UNITS = ["INCH", "M", "MM"]

DATA = Path(__file__).resolve().parents[1] / "data" / "placement"


def world_of(path, options=None):
    model = load(path)
    world, reports = build_world(model.cell, dict(model.parts), options)
    return model, world, reports


def raw_shapes(world, name):
    """coal shapes of one solid: a whole positive cylinder as coal.Cylinder, every
    other piece as a coal.Convex of its vertices."""
    placed = world.placed(name)
    part = placed.part
    pieces = decompose(part).pieces
    count = {}
    for pc in pieces:
        count[pc.source] = count.get(pc.source, 0) + 1
    out = []
    for pc in pieces:
        obj = part.object(pc.source)
        prim = obj.primitive
        if isinstance(prim, Cylinder) and not prim.negative and count[pc.source] == 1 and not part.negatives():
            f = placed.pose @ obj.frame
            out.append((coal.Cylinder(prim.radius, prim.length), coal.Transform3s(f.rotation, f.translation)))
        else:
            out.append((coal_convex(pc.polyhedron.transformed(placed.pose)), coal.Transform3s()))
    return out


def raw_distance(world, a, b) -> float:
    req = coal.DistanceRequest()
    best = math.inf
    for sa, ta in raw_shapes(world, a):
        for sb, tb in raw_shapes(world, b):
            res = coal.DistanceResult()
            best = min(best, coal.distance(sa, ta, sb, tb, req, res))
    return best


def raw_collisions(world):
    names = list(world.placed_all())
    hits = []
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            d = raw_distance(world, a, b)
            if d < -OVERLAP_EPS:
                hits.append((a, b, d))
    return hits


def assert_legal(model, world):
    for spec in model.cell.places:
        for rel in spec.such_that:
            v = evaluate(rel, world)
            assert v.holds, (rel, v.detail)
    assert raw_collisions(world) == []


# --- the examples ----------------------------------------------------------------


def test_aligned_back_face_lands_flush_with_the_wall():
    """Before: "off the plane by 0.1143 m"; the cube's back face is now in the
    plane of the wall's back face (y = 3.25 in) and it stands clear of the wall."""
    model, world, reports = world_of(DATA / "aligned_wall.lama")
    pose = world.parts["P"].pose
    assert pose.translation[1] + 0.5 * INCH == pytest.approx(3.25 * INCH, abs=1e-9)
    assert pose.translation[0] == pytest.approx(7 * INCH, abs=1e-9)  # NEAR itself is legal
    assert_legal(model, world)


def test_and_of_two_order_relations_is_the_two_written_separately():
    model, world, _ = world_of(DATA / "and_order.lama")
    text = (DATA / "and_order.lama").read_text().replace(
        "(AND (RIGHT-OF [BLOCK] [WALL])\n            (BEHIND [BLOCK] [POST]))",
        "(RIGHT-OF [BLOCK] [WALL]) (BEHIND [BLOCK] [POST])")
    assert "(AND" not in text
    separate = loads(text, "separate.lama")
    world2, _ = build_world(separate.cell, dict(separate.parts))
    assert world.parts["BLOCK"].pose.is_close(world2.parts["BLOCK"].pose)
    # Right of the wall (x >= 2.5 + 0.5 in), behind the post (y >= 1.5 + 0.5 in).
    assert world.parts["BLOCK"].pose.translation[:2] == pytest.approx([3 * INCH, 2 * INCH], abs=1e-9)
    assert_legal(model, world)


def test_a_can_put_down_against_a_wall_is_not_refused_as_overlapping_it():
    """Before: "WALL and CAN overlapping by 3.854e-05 in", exit 2."""
    model, world, _ = world_of(DATA / "can_wall.lama")
    d = raw_distance(world, "CAN", "WALL")
    assert -OVERLAP_EPS <= d < 2e-6  # touching the true cylinder, within its sagitta
    assert_legal(model, world)


def test_a_box_put_down_by_a_round_post_is_not_refused_as_overlapping_it():
    model, world, _ = world_of(DATA / "box_by_post.lama")
    d = raw_distance(world, "BOX", "POST")
    assert -OVERLAP_EPS <= d < 2e-6
    assert_legal(model, world)


def test_a_tile_on_a_round_post_is_placed_its_centre_over_the_post():
    """Before: "no room" (the tile had to lie within the disc's inscribed square)."""
    model, world, reports = world_of(DATA / "tile_on_post.lama")
    assert world.parts["TILE"].pose.translation == pytest.approx([2 * INCH, 2 * INCH, 2.05 * INCH], abs=1e-9)
    assert reports["TILE"]["support_rule"] == SUPPORT_CENTRE
    assert_legal(model, world)
    # The old rule, by name: the footprint within the support face's bounds.
    with pytest.raises(NoPlacement):
        world_of(DATA / "tile_on_post.lama", PlacementOptions(support=SUPPORT_WITHIN))


def test_support_rules_differ_only_in_what_they_ask_of_the_support():
    """A bar whose centre of mass is off the table's edge: the thesis's AGAINST
    (overlap) places it there; the centre rule does not."""
    text = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 4) (Y 1) (Z 1) (NAME BAR-BODY)) (PART BAR BAR-BODY)
(TABLE (X 6) (Y 6))
(PLACE BAR SUCH-THAT (AGAINST [BAR BOTTOM] [TABLE TOP]) (NEAR 4 0))"""
    model = loads(text, "edge.lama")
    w_overlap, _ = build_world(model.cell, dict(model.parts), PlacementOptions(support=SUPPORT_OVERLAP))
    w_centre, _ = build_world(model.cell, dict(model.parts))
    # Overlap only: the faces need only overlap, so the bar may reach past the
    # edge (how far depends on how closely AGAINST's range follows the overlap).
    x_overlap = w_overlap.parts["BAR"].pose.translation[0]
    assert 3 * INCH - 1e-9 <= x_overlap <= 4 * INCH + 1e-9
    assert evaluate(model.cell.places[0].such_that[0], w_overlap).holds
    # The centre rule: the centre of mass over the table, at its edge x = 3 in.
    assert w_centre.parts["BAR"].pose.translation[0] == pytest.approx(3 * INCH, abs=1e-9)
    with pytest.raises(Exception):
        PlacementOptions(support="glued")


def test_an_error_about_a_relation_points_at_its_own_line():
    """Before: the PLACE's line (5), not the relation's (6)."""
    text = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME CUBE)) (PART BLOCK CUBE)
(TABLE (X 12) (Y 12))
(OBSTACLE WALL (TYPE RECT) (X 1) (Y 4) (Z 2) (AT 2 0 1))
(PLACE BLOCK SUCH-THAT (AGAINST [BLOCK BOTTOM] [TABLE TOP])
       (RIGHT-OF [BLOCK] [WALL])
       (LEFT-OF [BLOCK] [WALL]) (NEAR 0 0))"""
    model = loads(text, "lines.lama")
    with pytest.raises(NoPlacement) as e:
        build_world(model.cell, dict(model.parts))
    err = e.value
    assert err.span.line == 6
    named = [r for r, _ in err.relations]
    assert named == ["(RIGHT-OF [BLOCK] [WALL])", "(LEFT-OF [BLOCK] [WALL])"]
    # Their boxes: right of the wall x >= 3 in, left of it x <= 1 in, y anywhere.
    (lo_r, hi_r), (lo_l, hi_l) = (b for _, b in err.relations)
    assert lo_r[0] == pytest.approx(3 * INCH) and hi_l[0] == pytest.approx(1 * INCH)
    assert "x 3 to" in str(err) and "to 1 in" in str(err) and "any y" in str(err)


def test_check_json_says_which_ranges_are_inner_approximations(capsys):
    rc = cli_main(["check", str(DATA / "aligned_wall.lama"), "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    rels = doc["cell"]["parts"]["P"]["solved"]["relations"]
    assert rels[0]["used_as"] == "support and range" and rels[1]["used_as"] == "range"
    # An ALIGNED+ range (a plane) is exact; the report passes on what each
    # compiled range says of itself.
    assert rels[1]["inner_approximation"] is False
    model = load(DATA / "aligned_wall.lama")
    world, _ = build_world(model.cell, dict(model.parts))
    for entry, rel in zip(rels, model.cell.places[0].such_that):
        ranges = compile_relation(rel, world, "P")
        assert entry["inner_approximation"] == any(getattr(r, "inner", False) for r in ranges.ranges) or \
            not hasattr(ranges.ranges[0], "inner")


# --- every relation kind in PLACE -------------------------------------------------------

KINDS = sorted(p for p in (DATA / "kinds").glob("*.lama") if "unsatisfiable" not in p.name)


@pytest.mark.parametrize("path", KINDS, ids=[p.stem for p in KINDS])
def test_every_relation_kind_places_a_legal_free_pose(path):
    model, world, reports = world_of(path)
    assert_legal(model, world)
    for report in reports.values():
        assert all(r["used_as"] != "checked on the pose" for r in report["relations"]), report


@pytest.mark.parametrize("name, kind", [("below_unsatisfiable", "BELOW"),
                                        ("partly_through_hole_unsatisfiable", "PARTLY")])
def test_unsatisfiable_relations_are_named_with_their_ranges(name, kind):
    with pytest.raises(NoPlacement) as e:
        world_of(DATA / "kinds" / f"{name}.lama")
    assert any(kind in r for r, _ in e.value.relations)
    assert e.value.span.line == 16  # the PLACE's relations are on its one line


def test_aligned_with_a_turned_wall_turns_the_part_exactly():
    """The wall is turned 17 degrees, no multiple of the 5-degree grid: the
    orientation comes from the range, not the samples."""
    model, world, reports = world_of(DATA / "kinds" / "aligned.lama")
    assert math.degrees(reports["P"]["theta_rad"]) == pytest.approx(17.0, abs=1e-9)


def test_fits_in_puts_the_peg_in_the_hole():
    model, world, _ = world_of(DATA / "kinds" / "fitsin.lama")
    peg = world.parts["PEG"].pose.translation
    # Within the clearance square (0.05 in / sqrt 2) of the hole's axis at (5, 5).
    assert np.abs(peg[:2] - 5 * INCH).max() <= 0.05 * INCH / math.sqrt(2) + 1e-9


# --- property: next to cylinders, in every unit ------------------------------------------


@pytest.mark.parametrize("unit", READABLE_UNITS)
def test_parts_put_down_touching_cylinders_are_never_refused(unit):
    rng = np.random.default_rng(1100 + READABLE_UNITS.index(unit))
    k = INCH / LENGTH_UNITS[unit]  # one inch in the file's unit
    for trial in range(4):
        r = float(rng.uniform(0.2, 1.5)) * k
        w, d, h = (float(v) * k for v in rng.uniform(0.3, 2.0, 3))
        pr = float(rng.uniform(0.1, 0.8)) * k
        cx, cy = (float(v) * k for v in rng.uniform(-3, 3, 2))
        ang = float(rng.uniform(0, 360))
        can = rng.random() < 0.5
        # The wall stands clear of the post whatever its turn (its half diagonal
        # is under 2.02 in), a random gap beyond it.
        phi = float(rng.uniform(0, 2 * math.pi))
        gap = r + 2.02 * k + float(rng.uniform(0, 1.5)) * k
        target = (f"(OBJECT (TYPE CYL) (RADIUS {pr!r}) (LENGTH {h!r}) (NAME T-BODY))" if can
                  else f"(OBJECT (TYPE RECT) (X {w!r}) (Y {d!r}) (Z {h!r}) (NAME T-BODY))")
        text = f"""(UNITS {unit})
{target} (PART T T-BODY)
(TABLE (X {24 * k!r}) (Y {24 * k!r}))
(OBSTACLE POST (TYPE CYL) (RADIUS {r!r}) (LENGTH {3 * k!r}) (AT {cx!r} {cy!r} {1.5 * k!r}))
(OBSTACLE WALL (TYPE RECT) (X {4 * k!r}) (Y {0.5 * k!r}) (Z {2 * k!r}) (AT {cx + gap * math.cos(phi)!r} {cy + gap * math.sin(phi)!r} {k!r}) (ANGLES 0 0 (DEGREES {ang!r})))
(PLACE T SUCH-THAT (AGAINST [T BOTTOM] [TABLE TOP]) (NEAR {cx + float(rng.uniform(-0.5, 0.5)) * r!r} {cy + float(rng.uniform(-0.5, 0.5)) * r!r}))"""
        model = loads(text, f"cyl-{unit}-{trial}.lama")
        world, _ = build_world(model.cell, dict(model.parts))
        assert raw_collisions(world) == [], (unit, trial)
        # It was put where the post stood, so it ends touching something.
        gaps = [raw_distance(world, "T", o) for o in ("POST", "WALL")]
        assert min(gaps) < 2e-6, (unit, trial, gaps)
