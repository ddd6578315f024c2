"""Relations checked on concrete states, with residuals (thesis III.4)."""

import math

import pytest

from lama.constraints.evaluate import evaluate
from lama.geometry.frame import Frame
from lama.read import load, loads
from lama.read.relations import read_relation
from lama.read.sexpr import parse
from lama.cli import example_path
from lama.spatial.world import Manipulator, Placed, Table, World
from lama.units import INCH

PARTS = load(example_path("piston", "parts.lama")).parts
HOLE = PARTS["PISTON"].object("PIN-HOLE")


def rel(text):
    return read_relation(parse(text)[0], "INCH")


def world(**poses):
    fixtures = {"TABLE": Placed(Table().part(), Frame.identity())}
    parts = {name.replace("_", "-"): Placed(PARTS[name.replace("_", "-")], pose) for name, pose in poses.items()}
    return World(Manipulator(), Table(), None, fixtures, parts)


def pin_in_hole(depth_in, lateral_in=0.0):
    """The pin along the piston's pin-hole (x axis), its leading end ``depth_in`` past the hole's mouth."""
    hole_len = 0.7
    # The hole runs x in [-0.35, 0.35] in; the pin (0.55 long) enters from +x.
    centre_x = 0.35 - depth_in + 0.275
    return Frame.from_offset_angles((centre_x * INCH, lateral_in * INCH, 0.3 * INCH), (0, math.pi / 2, 0)), hole_len


def test_rod_lying_on_its_bar_is_against_the_table_and_the_residual_is_the_gap():
    pose = Frame.from_offset_angles((6 * INCH, 4 * INCH, 0.1 * INCH), (0, math.pi / 2, 0))
    w = world(ROD=pose)
    # Ry(pi/2) turns the bar's local +x (RIGHT) face down.
    v = evaluate(rel("(AGAINST [ROD BAR RIGHT] [TABLE TOP])"), w)
    assert v.holds and v.residual < 1e-12
    raised = world(ROD=Frame.from_offset_angles((6 * INCH, 4 * INCH, 0.15 * INCH), (0, math.pi / 2, 0)))
    v2 = evaluate(rel("(AGAINST [ROD BAR RIGHT] [TABLE TOP])"), raised)
    assert not v2.holds
    assert v2.residual == pytest.approx(0.05 * INCH, rel=1e-9)
    # The LEFT face points up: normals not opposed, a half turn off.
    v3 = evaluate(rel("(AGAINST [ROD BAR LEFT] [TABLE TOP])"), w)
    assert not v3.holds and v3.angle == pytest.approx(math.pi, abs=1e-9)


def test_cylinder_side_against_face_residual():
    pin_on_table = Frame.from_offset_angles((0, 0, 0.0805 * INCH), (0, math.pi / 2, 0))
    assert evaluate(rel("(AGAINST [PISTON-PIN SIDE] [TABLE TOP])"), world(PISTON_PIN=pin_on_table)).holds
    tilted = Frame.from_offset_angles((0, 0, 0.0805 * INCH), (0, math.pi / 2 - 0.01, 0))
    v = evaluate(rel("(AGAINST [PISTON-PIN SIDE] [TABLE TOP])"), world(PISTON_PIN=tilted))
    assert not v.holds and v.angle == pytest.approx(0.01, rel=1e-6)


def test_fits_in_full_partly_and_off_axis():
    piston = Frame.translation_only((0, 0, 0.3 * INCH))
    full, _ = pin_in_hole(0.55)
    w = world(PISTON=piston, PISTON_PIN=full)
    assert evaluate(rel("(FITS-IN [PISTON-PIN] [PISTON PIN-HOLE])"), w).holds
    assert not evaluate(rel("(PARTLY (FITS-IN [PISTON-PIN] [PISTON PIN-HOLE]))"), w).holds
    half, _ = pin_in_hole(0.275)
    w2 = world(PISTON=piston, PISTON_PIN=half)
    v = evaluate(rel("(FITS-IN [PISTON-PIN] [PISTON PIN-HOLE])"), w2)
    # Judged to the manipulator's resolution (0.001 in).
    assert not v.holds and v.residual == pytest.approx(0.275 * INCH - (0.001 * INCH - 1e-6), rel=1e-9)
    assert evaluate(rel("(PARTLY (FITS-IN [PISTON-PIN] [PISTON PIN-HOLE]))"), w2).holds
    assert evaluate(rel("(PARTLY (FITS-IN [PISTON-PIN] [PISTON PIN-HOLE]) 0.5)"), w2).holds
    # Off the axis by more than the clearance (0.0812 - 0.0805 = 0.0007 in).
    off, _ = pin_in_hole(0.55, lateral_in=0.001)
    v3 = evaluate(rel("(FITS-IN [PISTON-PIN] [PISTON PIN-HOLE])"), world(PISTON=piston, PISTON_PIN=off))
    assert not v3.holds and v3.residual == pytest.approx(0.0003 * INCH, rel=1e-6)
    inside, _ = pin_in_hole(0.55, lateral_in=0.0006)
    assert evaluate(rel("(FITS-IN [PISTON-PIN] [PISTON PIN-HOLE])"), world(PISTON=piston, PISTON_PIN=inside)).holds


def test_order_relations_and_logic():
    w = world(PISTON=Frame.translation_only((0, 0, 0.3 * INCH)), PISTON_PIN=Frame.translation_only((1 * INCH, 0, 0.3 * INCH)))
    assert evaluate(rel("(LEFT-OF [PISTON] [PISTON-PIN])"), w).holds
    v = evaluate(rel("(RIGHT-OF [PISTON] [PISTON-PIN])"), w)
    # RIGHT-OF: the PISTON's leftmost (-0.295) right of the PIN's rightmost (1.0805): misses by 1.3755 in.
    assert not v.holds and v.residual == pytest.approx(1.3755 * INCH, rel=1e-9)
    assert evaluate(rel("(NOT (RIGHT-OF [PISTON] [PISTON-PIN]))"), w).holds
    assert evaluate(rel("(OR (RIGHT-OF [PISTON] [PISTON-PIN]) (LEFT-OF [PISTON] [PISTON-PIN]))"), w).holds
    assert not evaluate(rel("(AND (RIGHT-OF [PISTON] [PISTON-PIN]) (LEFT-OF [PISTON] [PISTON-PIN]))"), w).holds
    assert evaluate(rel("(WEAK-LEFT-OF [PISTON] [PISTON-PIN])"), w).holds
    assert evaluate(rel("(BETWEEN [PISTON] [TABLE] [PISTON-PIN])"), w).holds


def test_almost_widens_the_tolerance():
    tilted = Frame.from_offset_angles((0, 0, 0.3 * INCH), (0.01, 0, 0))
    w = world(PISTON=tilted)
    assert not evaluate(rel("(FACING+ [PISTON TOP] UP)"), w).holds
    assert evaluate(rel("(ALMOST (FACING+ [PISTON TOP] UP) (DEGREES 1))"), w).holds
    assert not evaluate(rel("(ALMOST (FACING+ [PISTON TOP] UP) (DEGREES 0.5))"), w).holds


def test_relation_shape_errors_point_at_the_text():
    from lama.errors import LamaModelError

    with pytest.raises(LamaModelError) as e:
        rel("(PARTLY (AGAINST [A TOP] [B TOP]))")
    assert "FITS-IN" in e.value.message
    with pytest.raises(LamaModelError) as e:
        rel("(AGAINST [A TOP])")
    assert "expected 2 arguments" in e.value.message
    with pytest.raises(LamaModelError) as e:
        rel("(TOUCHES [A TOP] [B TOP])")
    assert e.value.span.column == 2
    with pytest.raises(LamaModelError) as e:
        evaluate(rel("(AGAINST [PISTON NOSUCH] [TABLE TOP])"), world(PISTON=Frame.identity()))
    assert "features" in e.value.message and e.value.span is not None
    _ = loads
