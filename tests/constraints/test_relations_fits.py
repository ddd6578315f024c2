"""FITS-IN and PARTLY for every pairing of CYL or RECT in CYL-HOLE or RECT-HOLE
(thesis III.4 (9): the two ALIGNED, their axes overlapping, the object's extent
within the hole's), in checks and in ranges.  Cells: tests/data/relations/fits.lama."""

import math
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


@pytest.fixture(scope="module")
def world():
    m = load(DATA / "fits.lama")
    return build_world(m.cell, dict(m.parts))[0]


def rel(text):
    return read_relation(parse(text)[0], "INCH")


def upright(x, y, z=0.75, turn=0.0):
    return Frame.from_offset_angles((x * INCH, y * INCH, z * INCH), (0, 0, turn))


def test_a_cuboid_peg_in_a_rect_hole_fits_and_turned_a_quarter_it_does_not(world):
    # The slot is centred at x = -0.5 in.
    assert evaluate(rel("(FITS-IN [PEG] [PLATE SLOT])"), world).holds
    turned = world.moved("PEG", upright(-0.5, 0, turn=math.pi / 2))
    v = evaluate(rel("(FITS-IN [PEG] [PLATE SLOT])"), turned)
    assert not v.holds
    # Turned a quarter, its 0.4 in side lies across the 0.22 in width: 0.09 in beyond.
    assert v.residual == pytest.approx(0.09 * INCH, rel=1e-9)
    # A half turn fits again; 2 degrees is within the slack (about 2.9 degrees); 4 is not.
    assert evaluate(rel("(FITS-IN [PEG] [PLATE SLOT])"), world.moved("PEG", upright(-0.5, 0, turn=math.pi))).holds
    assert evaluate(rel("(FITS-IN [PEG] [PLATE SLOT])"), world.moved("PEG", upright(-0.5, 0, turn=math.radians(2)))).holds
    assert not evaluate(rel("(FITS-IN [PEG] [PLATE SLOT])"), world.moved("PEG", upright(-0.5, 0, turn=math.radians(4)))).holds
    # Off the slot's axis by more than the 0.01 in clearance.
    assert not evaluate(rel("(FITS-IN [PEG] [PLATE SLOT])"), world.moved("PEG", upright(-0.5 + 0.011, 0))).holds


def test_partly_on_a_cuboid_peg(world):
    half = world.moved("PEG", upright(-0.5, 0, z=1.25))  # its bottom 0.5 in up: half in
    assert evaluate(rel("(PARTLY (FITS-IN [PEG] [PLATE SLOT]))"), half).holds
    assert evaluate(rel("(PARTLY (FITS-IN [PEG] [PLATE SLOT]) 0.5)"), half).holds
    assert not evaluate(rel("(FITS-IN [PEG] [PLATE SLOT])"), half).holds


def test_a_peg_too_big_for_the_hole_at_any_turn_says_so(world):
    v = evaluate(rel("(FITS-IN [PEG] [PLATE SQUARE-HOLE])"), world.moved("PEG", upright(0.5, 0)))
    assert not v.holds and "at any turn" in v.render("INCH")


def test_a_cylinder_in_a_rect_hole_and_a_cuboid_in_a_bore(world):
    # The rod (radius 0.1 in) upright in the square hole (0.32 in): fits.
    w = world.moved("SQUARE", upright(8, 8)).moved("ROD", upright(0.5, 0))
    assert evaluate(rel("(FITS-IN [ROD] [PLATE SQUARE-HOLE])"), w).holds
    assert not evaluate(rel("(FITS-IN [ROD] [PLATE SQUARE-HOLE])"), w.moved("ROD", upright(0.5 + 0.07, 0))).holds
    # The square peg (0.3 in, diagonal 0.424 in) in the bore (radius 0.25 in, diameter 0.5 in), at y = 0.6 in.
    w2 = world.moved("SQUARE", upright(0, 0.6, turn=0.4))
    assert evaluate(rel("(FITS-IN [SQUARE] [PLATE BORE])"), w2).holds
    # The rod in the bore: a cylinder in a cylindrical hole, as before.
    w3 = world.moved("ROD", upright(0, 0.6))
    assert evaluate(rel("(FITS-IN [ROD] [PLATE BORE])"), w3).holds


def _turns(ranges):
    """The turns (degrees, 0..360) the ranges allow, sampled every degree."""
    out = set()
    for r in ranges.ranges:
        for iv in r.angles:
            for d in range(360):
                t = math.radians(d)
                if iv.lo - 1e-9 <= t <= iv.hi + 1e-9:
                    out.add(d)
    return out


def test_the_range_of_a_cuboid_in_a_rect_hole_turns_only_as_the_fit_allows(world):
    """0.4 x 0.2 in the 0.42 x 0.22 slot: turns near 0 and 180 degrees only
    (the slack the clearance gives, under 3 degrees); a square peg in a square
    hole: 4 turns."""
    ranges = compile_relation(rel("(FITS-IN [PEG] [PLATE SLOT])"), world, "PEG")
    turns = _turns(ranges)
    assert {0, 1, 2, 180, 181, 182, 358, 359} <= turns
    assert not turns & set(range(4, 177)) and not turns & set(range(184, 357))
    # The turn of the peg's own frame: in range at 0 and 180 degrees, out at 90.
    assert ranges.contains(upright(-0.5, 0))
    assert ranges.contains(upright(-0.5, 0, turn=math.pi))
    assert not ranges.contains(upright(-0.5, 0, turn=math.pi / 2))
    sq = compile_relation(rel("(FITS-IN [SQUARE] [PLATE SQUARE-HOLE])"), world, "SQUARE")
    turns = _turns(sq)
    for k in range(4):
        assert 90 * k in turns and (90 * k + 45) not in turns
    # The square peg in the square hole has 0.01 in of clearance each side, about 3.8 degrees of slack.
    assert 3 in turns and 6 not in turns


CASES = [
    ("PEG", "(FITS-IN [PEG] [PLATE SLOT])"),
    ("PEG", "(PARTLY (FITS-IN [PEG] [PLATE SLOT]))"),
    ("PEG", "(PARTLY (FITS-IN [PEG] [PLATE SLOT]) 0.25)"),
    ("SQUARE", "(FITS-IN [SQUARE] [PLATE SQUARE-HOLE])"),
    ("SQUARE", "(FITS-IN [SQUARE] [PLATE BORE])"),
    ("ROD", "(FITS-IN [ROD] [PLATE SQUARE-HOLE])"),
    ("ROD", "(FITS-IN [ROD] [PLATE BORE])"),
    ("ROD", "(PARTLY (FITS-IN [ROD] [PLATE SLOT]))"),
]


@pytest.mark.parametrize("obj, text", CASES, ids=[c[1] for c in CASES])
def test_every_pose_drawn_from_a_fit_range_fits(world, obj, text):
    relation = rel(text)
    ranges = compile_relation(relation, world, obj)
    assert not ranges.is_empty
    rng = np.random.default_rng(4)
    for _ in range(40):
        pose = ranges.sample(rng, bound=0.2)
        assert ranges.contains(pose)
        v = evaluate(relation, world.moved(obj, pose))
        assert v.holds, (text, v.detail)
