"""FREE-TO-MOVE and FREE-TO-ROTATE (thesis III.4; LANGUAGE.md 5): checked on a
state along the motion on exact geometry, and compiled to ranges.  Cells under
tests/data/relations/."""

from pathlib import Path

import numpy as np
import pytest

from lama.constraints.evaluate import evaluate
from lama.constraints.placement import build_world
from lama.constraints.ranges import compile_relation
from lama.read import load
from lama.read.relations import read_relation
from lama.read.sexpr import parse

DATA = Path(__file__).resolve().parents[1] / "data" / "relations"


def cell(name):
    m = load(DATA / name)
    return build_world(m.cell, dict(m.parts))[0]


@pytest.fixture(scope="module")
def free():
    return cell("free.lama")


@pytest.fixture(scope="module")
def piston():
    return cell("piston-on-pin.lama")


def rel(text):
    return read_relation(parse(text)[0], "INCH")


def test_the_piston_on_its_pin_is_free_to_turn_about_it(piston):
    """Thesis VI.2: "once the piston is on the pin, it inherits the pin's degrees
    of freedom plus its own freedom to rotate on the pin"."""
    assert evaluate(rel("(FREE-TO-ROTATE [PISTON] [PISTON-PIN SIDE])"), piston).holds
    assert evaluate(rel("(FREE-TO-ROTATE [PISTON] [PISTON PIN-HOLE] (DEGREES 90))"), piston).holds
    # Not about the vertical: the pin runs through both walls.
    v = evaluate(rel("(FREE-TO-ROTATE [PISTON] Z)"), piston)
    assert not v.holds and "PISTON-PIN" in v.render("INCH")
    # The pin slides along its own axis in the bore.
    assert evaluate(rel("(FREE-TO-MOVE [PISTON-PIN] X)"), piston).holds


CHECKS = [
    ("(FREE-TO-MOVE [BLOCK] Z)", False),        # down into the table
    ("(FREE-TO-MOVE [BLOCK] Z 1)", True),       # lifted 1 in
    ("(FREE-TO-MOVE [BLOCK] X)", True),         # slides on the table: touching is not colliding
    ("(FREE-TO-MOVE [BLOCK] DOWN 0.5)", False),
    ("(FREE-TO-MOVE [BOXED] X)", False),        # walls touch it both ways
    ("(FREE-TO-MOVE [BOXED] Y -0.5)", False),
    ("(FREE-TO-MOVE [BOXED] UP 0.5)", False),   # the lid
    ("(FREE-TO-ROTATE [BOXED] Z)", False),
    ("(FREE-TO-ROTATE [PEG] Z)", False),        # a cuboid in its slot turns under 3 degrees
    ("(FREE-TO-ROTATE [PEG] [PLATE SLOT] (DEGREES 2))", True),
    ("(FREE-TO-MOVE [PEG] UP 1)", True),
    ("(FREE-TO-ROTATE [ROUND] Z)", True),       # a cylinder in its bore
    ("(FREE-TO-ROTATE [ROUND] [DISK BORE] (DEGREES 360))", True),
    ("(FREE-TO-ROTATE [ROUND] X)", False),      # tipping it: the bore's wall
]


@pytest.mark.parametrize("text, holds", CHECKS, ids=[c[0] for c in CHECKS])
def test_motion_relations_on_a_state(free, text, holds):
    v = evaluate(rel(text), free)
    assert v.holds is holds, (text, v.detail)
    if not holds:
        assert v.residual > 0 and " meets " in v.render("INCH")


def test_the_axis_must_be_an_axis(free):
    from lama.errors import LamaModelError

    with pytest.raises(LamaModelError, match="a point"):
        evaluate(rel("(FREE-TO-ROTATE [PEG] [PLATE CENTER])"), free)
    with pytest.raises(LamaModelError, match="movable part"):
        evaluate(rel("(FREE-TO-MOVE [TABLE] Z)"), free)
    with pytest.raises(LamaModelError, match="axis"):
        rel("(FREE-TO-MOVE [PEG] SIDEWAYS)")


@pytest.mark.parametrize("text", ["(FREE-TO-MOVE [BLOCK] Z 1)", "(FREE-TO-ROTATE [BLOCK] Z)",
                                  "(FREE-TO-MOVE [BLOCK] [BLOCK TOP] 0.5)"])
def test_motion_ranges_are_sound_and_marked_inner(free, text):
    relation = rel(text)
    ranges = compile_relation(relation, free, "BLOCK")
    assert not ranges.is_empty and ranges.inner
    rng = np.random.default_rng(9)
    for _ in range(8):
        pose = ranges.sample(rng, bound=0.3)
        assert evaluate(relation, free.moved("BLOCK", pose)).holds
    # Where it stands now (on the table) is not in the range: the range is inner.
    assert not ranges.contains(free.placed("BLOCK").pose)
