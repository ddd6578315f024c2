"""AGAINST as thesis III.4 (7) defines it: coplanar, opposed and OVERLAPPING
(not one face containing the other), the same in checks and in ranges."""

from pathlib import Path

import numpy as np
import pytest

from lama.constraints.evaluate import evaluate
from lama.constraints.placement import build_world
from lama.constraints.ranges import compile_relation
from lama.geometry.frame import Frame
from lama.read import load
from lama.read.relations import read_relation
from lama.read.sexpr import parse
from lama.units import INCH

DATA = Path(__file__).resolve().parents[1] / "data" / "relations"
AGAINST = "(AGAINST [TILE BOTTOM] [POST TOP])"


@pytest.fixture(scope="module")
def world():
    m = load(DATA / "tile-on-post.lama")
    return build_world(m.cell, dict(m.parts))[0]


def rel(text):
    return read_relation(parse(text)[0], "INCH")


def tile_at(x, y, turn=0.0):
    return Frame.from_offset_angles((x * INCH, y * INCH, 3.05 * INCH), (0, 0, turn))


def test_a_tile_wider_than_the_post_is_against_it(world):
    """The 1 x 1 in tile centred on the post of radius 0.65 in: neither face
    contains the other, the faces overlap."""
    assert evaluate(rel(AGAINST), world).holds


def test_overlap_decides_and_the_residual_is_the_gap(world):
    # Centre 1.0 in off: the tile's edge at 0.5 in reaches into the disc (0.65): overlaps.
    assert evaluate(rel(AGAINST), world.moved("TILE", tile_at(1.0, 0))).holds
    # Centre 1.2 in off: the edge at 0.7 in, 0.05 in clear of the disc.
    v = evaluate(rel(AGAINST), world.moved("TILE", tile_at(1.2, 0)))
    # The residual is the gap plus the least overlap the check asks (1 um, RELATION_LENGTH_EPS).
    assert not v.holds and v.residual == pytest.approx(0.05 * INCH + 2e-6, rel=1e-9)
    assert "apart by 0.05 in" in v.render("INCH")
    # Edge on the disc's tangent (1.15 in off): they touch, with no area.
    v = evaluate(rel(AGAINST), world.moved("TILE", tile_at(1.15, 0)))
    assert not v.holds and "only touch" in v.render("INCH")


def test_the_range_holds_every_overlapping_pose_not_only_the_contained(world):
    ranges = compile_relation(rel(AGAINST), world, "TILE")
    assert ranges.inner and ranges.reasons
    # The centred tile, and tiles whose centre is off the post's face (beyond
    # 0.65 in) yet overlapping it: the old range kept the centre in the face.
    assert ranges.contains(tile_at(0, 0))
    assert ranges.contains(tile_at(0.9, 0))
    assert ranges.contains(tile_at(0.8, 0.3, 0.2))
    assert ranges.contains(tile_at(0.55, 0.55))  # centre outside the disc, corner (0.05 0.05) over it
    # Off the post entirely: out.
    assert not ranges.contains(tile_at(1.2, 0))
    assert not ranges.contains(tile_at(0.0, 1.2, 0.5))


def test_every_pose_drawn_from_the_against_range_holds(world):
    relation = rel(AGAINST)
    ranges = compile_relation(relation, world, "TILE")
    rng = np.random.default_rng(2)
    far = 0
    for _ in range(60):
        pose = ranges.sample(rng, bound=0.05)
        v = evaluate(relation, world.moved("TILE", pose))
        assert v.holds, v.detail
        far += np.hypot(*pose.translation[:2]) > 0.65 * INCH
    assert far > 0  # some drawn tiles have their centre off the post's face


def test_a_face_against_a_smaller_face_in_placement_terms():
    """A cube's 1 in bottom on a 0.2 in pad: the pad's face lies inside the
    cube's; the range still holds the cube centred over the pad."""
    from lama.read import loads

    m = loads("(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME C-BODY)) (PART C C-BODY)\n(TABLE (X 24) (Y 24))\n"
              "(OBSTACLE PAD (TYPE RECT) (X 0.2) (Y 0.2) (Z 1) (AT 3 3 0.5))\n(PLACE C (AT 3 3 1.5))\n", "pad.lama")
    w = build_world(m.cell, dict(m.parts))[0]
    relation = rel("(AGAINST [C BOTTOM] [PAD TOP])")
    assert evaluate(relation, w).holds
    ranges = compile_relation(relation, w, "C")
    assert ranges.contains(Frame.from_offset_angles((3 * INCH, 3 * INCH, 1.5 * INCH), (0, 0, 0.1)))
    assert ranges.contains(Frame.from_offset_angles((3.5 * INCH, 3 * INCH, 1.5 * INCH), (0, 0, 0)))
