"""A part the cell puts in the hand lies between the fingers at START (LANGUAGE.md 4)."""

import pytest

from lama.constraints.placement import build_world
from lama.errors import LamaModelError
from lama.read import loads

CELL = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT (START (X {x}) (Y 0) (Z 2.8) (R {r}) (G 1.0)))
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT {bx} 0 3) (HELD-BY HAND))
"""


def world(x=0, r=0, bx=0):
    model = loads(CELL.format(x=x, r=r, bx=bx), "held.lama")
    return build_world(model.cell, dict(model.parts))[0]


def test_a_part_between_the_fingers_is_held():
    assert world().parts["BLOCK"].holder == "HAND"
    assert world(x=5, bx=5).parts["BLOCK"].holder == "HAND"
    assert world(r="(DEGREES 180)").parts["BLOCK"].holder == "HAND"  # the fingers across the same 1 in
    with pytest.raises(LamaModelError) as e:  # a quarter turn: across the 0.5 in side, G still 1 in
        world(r="(DEGREES 90)")
    assert "width of BLOCK across the fingers' pads, 0.5 in" in str(e.value) and "found 1 in" in str(e.value)


def test_a_held_part_away_from_the_hand_is_refused_at_its_place():
    with pytest.raises(LamaModelError) as e:
        world(bx=5)
    # The block's near face is at 4.5 in, the fingers' inner faces at +-0.5 in.
    assert e.value.span.line == 6 and "BLOCK" in str(e.value) and "4 in from that space" in str(e.value)
    with pytest.raises(LamaModelError):
        world(x=-3)  # the hand moved away instead


CLEAR = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005)
             (START (X 3) (Y 0) (Z {z}) (R 0) (G 0.2)))
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT 3 0 0.4))
"""


def test_the_hand_at_its_start_is_clear_of_the_cell_by_its_accuracy():
    # The fingertips over the block's top (0.8 in): 0.01 in above is clear of
    # any draw within 0.005 in; 0.003 in above is not, nor 0.1 in into it.
    model = loads(CLEAR.format(z=0.81), "clear.lama")
    build_world(model.cell, dict(model.parts))
    for z, said in ((0.803, "0.003 in from BLOCK"), (0.7, "0.1 in into BLOCK")):
        model = loads(CLEAR.format(z=z), "clear.lama")
        with pytest.raises(LamaModelError) as e:
            build_world(model.cell, dict(model.parts))
        assert said in str(e.value) and (e.value.span.line, e.value.span.column) == (5, 14), str(e.value)
