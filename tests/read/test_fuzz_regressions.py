"""Defects the input fuzzer (benchmarks/fuzz_inputs.py) found, each from its minimal input.

Each input must be refused with a LamaUserError at a file, line and column
(or accepted): never a crash, a hang or a refusal without a position.  The
seed and index of the input that found it are named in each test.
"""

from __future__ import annotations

import pytest

from lama.constraints.placement import build_world
from lama.errors import LamaModelError
from lama.read.model import load, loads


def _at(e, file, line, column):
    assert e.span is not None, e.render()
    assert (e.span.file, e.span.line, e.span.column) == (file, line, column), e.render()


# --- seed 2, input 13064: a part whose hole takes in all of it ----------------
#: The piston's pin hole 2 in in radius, wider than the 0.295 in body.
ALL_HOLE = """(OBJECT (TYPE CYL) (RADIUS 0.295) (LENGTH 0.6) (NAME BODY))
(OBJECT (TYPE CYL-HOLE) (RADIUS 2) (LENGTH 0.7) (NAME PIN-HOLE))
(LINK PIN-HOLE BODY (ANGLES 0 PI/2 0))
(PART PISTON BODY PIN-HOLE (MATERIAL ALUMINIUM))
(TABLE (X 24) (Y 24))
(PLACE PISTON SUCH-THAT (AGAINST [PISTON BOTTOM] [TABLE TOP]) (NEAR 8 7))
"""


def test_a_part_whose_hole_takes_in_all_of_it_is_refused_at_its_part():
    with pytest.raises(LamaModelError) as info:
        loads(ALL_HOLE, "hole.lama")
    _at(info.value, "hole.lama", 4, 1)
    assert info.value.message == "expected the PART PISTON to have material once its holes are cut, found none"


def test_a_part_of_holes_alone_is_refused_and_one_with_material_left_is_not():
    only = "(OBJECT (TYPE CYL-HOLE) (RADIUS 1) (LENGTH 1) (NAME H))\n(PART VOID H)\n"
    with pytest.raises(LamaModelError) as info:
        loads(only, "void.lama")
    _at(info.value, "void.lama", 2, 1)
    # The same hole 0.1 in in radius leaves a ring: a part.
    model = loads(ALL_HOLE.replace("(RADIUS 2)", "(RADIUS 0.1)"), "ring.lama")
    build_world(model.cell, dict(model.parts))


def test_a_nested_part_of_holes_alone_is_a_member_not_an_error():
    """Only a part that is a member of no other must have material: a nested
    part of holes is cut from the part that has it."""
    text = """(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME BLOCK))
(OBJECT (TYPE CYL-HOLE) (RADIUS 0.1) (LENGTH 1) (NAME BORE))
(PART BORES BORE)
(LINK BORE BLOCK)
(PART HOLDER BLOCK BORES)
"""
    model = loads(text, "nested.lama")
    assert model.top_parts == ("HOLDER",)
