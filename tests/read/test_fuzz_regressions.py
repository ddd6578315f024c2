"""Defects the input fuzzer (benchmarks/fuzz_inputs.py) found, each from its minimal input.

Each input must be refused with a LamaUserError at a file, line and column
(or accepted): never a crash, a hang or a refusal without a position.  The
seed and index of the input that found it are named in each test.
"""

from __future__ import annotations

import pytest

from lama.constraints.placement import build_world
from lama.errors import LamaModelError, LamaSyntaxError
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


# --- seed 4, inputs 10088, 16511, 19149: a subnormal emergency stop -------------
def test_a_subnormal_number_is_refused_where_it_is_written(tmp_path):
    """(NEWTON 5e-324) was read, passed the interpreter's "positive" check and
    became a torque bound of 0 N m at its first motion (a ValueError).  A
    number below a double's smallest normal is refused at the number."""
    from lama.llama import read_file
    from lama.llama.errors import LlamaSyntaxError
    from lama.read.limits import MIN_MAGNITUDE

    p = tmp_path / "tiny.llama"
    p.write_text("(UNITS INCH)\n(SETQ EMERGENCY-STOP (NEWTON 5e-324))\n(MOVE X TO 1)\n")
    with pytest.raises(LlamaSyntaxError) as info:
        read_file(p)
    _at(info.value, str(p), 2, 30)
    assert info.value.message.startswith(f"expected 0 or a number of magnitude at least {MIN_MAGNITUDE:.6g}, found 5e-324")
    with pytest.raises(LamaSyntaxError) as info:
        loads("(OBJECT (TYPE RECT) (X 1e-320) (Y 1) (Z 1) (NAME A))\n(PART P A)\n", "tiny.lama")
    _at(info.value, "tiny.lama", 1, 24)
    # 0, the smallest normal and its negative are numbers.
    from lama.read.sexpr import parse

    assert [n.value for n in parse(f"0.0 {MIN_MAGNITUDE!r} {-MIN_MAGNITUDE!r} -0.0")] == [0.0, MIN_MAGNITUDE, -MIN_MAGNITUDE, 0.0]
