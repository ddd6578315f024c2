"""Choosing a strategy by its PRE-REQS on the cell's geometry (thesis V.1.3,
V.5.1; lama.strategy.choose): Inoue's horizontal hole (0.0005 in clearance, a
0.005 in positioning error) takes PEG-IN-HOLE and not the straight insertion;
a vertical hole cannot be tilted against by the Little Robot (it turns only
about its vertical R axis) and takes the square-spiral search, or the straight
insertion when its clearance is loose; a hole on a thin ledge has no surface
to slide on; TYPE decides between cylinders and cuboids."""

from __future__ import annotations

import pytest

from lama.read.model import loads
from lama.read.plan import plan_of
from lama.read.strategy import library
from lama.strategy.choose import NoStrategy, applicable, choose, solid, _Context
from lama.strategy.check import check_plan
from lama.strategy.expand import roles
from lama.units import INCH
from tests.strategy._cells import cell_world, read_plan

INOUE_INSERT = '(INCLUDE "cell.lama")\n(ASSEMBLY A (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE]))'


def test_inoue_takes_peg_in_hole_not_the_straight_insertion():
    plan, world = read_plan(INOUE_INSERT)
    step = plan.steps[0]
    lib = plan.strategies
    ok, why = applicable(lib["PEG-IN-HOLE"], step, world, lib)
    assert ok is True and len(why) == 3
    assert why[0] == "(CLEARANCE PEG HOLE) = 0.0005 in < 0.01 in: holds"
    assert why[1].startswith("the axis of [BLOCK HOLE] is") and why[1].endswith("horizontal (a tilt about the vertical R axis tilts the peg against it)")
    ok, why = applicable(lib["STRAIGHT-INSERT"], step, world, lib)
    assert ok is False and why[0].startswith("(CLEARANCE PEG HOLE) = 0.0005 in > (LATERAL-ERROR PEG HOLE) = 0.01")
    c = choose(step, world, lib)
    assert c.expansion.name == "PEG-IN-HOLE" and c.applies and not c.named
    assert [n for n, _, _ in c.considered] == ["STRAIGHT-INSERT", "PEG-IN-HOLE"]


def test_inoue_measures():
    plan, world = read_plan(INOUE_INSERT)
    s = library()["PEG-IN-HOLE"]
    ctx = _Context(world, {"PEG": plan.steps[0].peg, "HOLE": plan.steps[0].hole}, roles(s))
    assert ctx.clearance("PEG", "HOLE") == pytest.approx(0.0005 * INCH, abs=1e-12)
    assert ctx.radius("PEG") == pytest.approx(0.0805 * INCH) and ctx.radius("HOLE") == pytest.approx(0.081 * INCH)
    # The hand's 0.005 in, the block's 0.005 in (each table axis: sqrt 2) and its 0.5 deg over the mouth's far rim.
    lever = (0.25 + 0.081) * INCH  # block origin -> mouth centre, + the rim
    want = 0.005 * INCH + 2 ** 0.5 * 0.005 * INCH + 0.5 * 3.141592653589793 / 180 * lever
    assert ctx.lateral_error("PEG", "HOLE") == pytest.approx(want, rel=1e-9)
    m = ctx.mouth_of("HOLE")
    assert m.normal == pytest.approx([-1.0, 0.0, 0.0]) and m.centre == pytest.approx([-0.25 * INCH, 0.0, 1.5 * INCH])


VERTICAL = """(UNITS INCH)
(OBJECT (TYPE CYL) (RADIUS 0.0805) (LENGTH 0.5) (NAME PEG-BODY))
(PART PEG PEG-BODY)
(OBJECT (TYPE RECT) (X {block}) (Y {block}) (Z 0.5) (NAME B-BODY))
(OBJECT (TYPE CYL-HOLE) (RADIUS {radius}) (LENGTH 0.3) (NAME VHOLE))
(LINK VHOLE B-BODY (OFFSET 0 0 0.1))
(PART BLOCK B-BODY VHOLE)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005))
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT 0 0 0.25))
(PLACE PEG (AT 3 0 0.25))
(ASSEMBLY DOWN-IN (INSERT OBJ1: [PEG] OBJ2: [BLOCK VHOLE]))
"""


def vertical(radius: float = 0.081, block: float = 1.0):
    from lama.constraints.placement import build_world

    model = loads(VERTICAL.format(radius=radius, block=block), file="vertical.lama")
    world = build_world(model.cell, dict(model.parts))[0]
    plan = plan_of(model)
    return plan, world


def test_a_vertical_hole_cannot_be_tilted_against():
    plan, world = vertical()
    step = plan.steps[0]
    lib = plan.strategies
    for name in ("PEG-IN-HOLE", "DROP-INTO"):
        ok, why = applicable(lib[name], step, world, lib)
        assert ok is False
        assert any(w.startswith("the axis of [BLOCK VHOLE] is 90 deg out of the table's plane: not horizontal (the Little "
                                "Robot tilts only about its vertical R axis") for w in why), why
    ok, why = applicable(lib["STRAIGHT-INSERT"], step, world, lib)
    assert ok is False  # 0.0005 in clearance, 0.005 in error
    ok, why = applicable(lib["SQUIRAL-INSERT"], step, world, lib)
    assert ok is True and why[0].startswith("material all round the mouth of [BLOCK VHOLE] out to 0.01 in")
    assert choose(step, world, lib).expansion.name == "SQUIRAL-INSERT"


def test_a_loose_vertical_hole_takes_the_straight_insertion():
    plan, world = vertical(radius=0.1)  # 0.0195 in clearance > 0.005 in error
    c = choose(plan.steps[0], world, plan.strategies)
    assert c.expansion.name == "STRAIGHT-INSERT"
    assert c.considered[0][2][0] == "(CLEARANCE PEG HOLE) = 0.0195 in > (LATERAL-ERROR PEG HOLE) = 0.005 in: holds"


def test_a_hole_on_a_thin_ledge_has_no_surface_to_slide_on():
    plan, world = vertical(radius=0.081, block=0.17)  # 0.004 in of wall round the hole
    step = plan.steps[0]
    ok, why = applicable(plan.strategies["SQUIRAL-INSERT"], step, world, plan.strategies)
    assert ok is False and why[0].startswith("no material under the mouth's plane of [BLOCK VHOLE]")
    with pytest.raises(NoStrategy) as e:
        choose(step, world, plan.strategies)
    assert [n for n, _ in e.value.considered] == ["STRAIGHT-INSERT", "PEG-IN-HOLE", "RECT-PEG-IN-HOLE", "SQUIRAL-INSERT"]
    assert e.value.span is step.span


RECT = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.2) (Y 0.2) (Z 0.6) (NAME KEY-BODY))
(PART KEY KEY-BODY)
(OBJECT (TYPE RECT) (X 0.5) (Y 0.75) (Z 1.0) (NAME B-BODY))
(OBJECT (TYPE RECT-HOLE) (X 0.4) (Y 0.2004) (Z 0.2004) (NAME SLOT))
(LINK SLOT B-BODY (OFFSET -0.05 0 0))
(PART BLOCK B-BODY SLOT)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005))
(TABLE (X 24) (Y 24))
(VISE (AT 0 0) (JAW-LENGTH 0.5) (OPENING 0.75))
(PLACE BLOCK (AT 0 0 1.5) (CLAMPED-BY VISE))
(PLACE KEY (AT 3 0 0.3))
(ASSEMBLY KEY-IN (INSERT OBJ1: [KEY] OBJ2: [BLOCK SLOT]))
"""


def test_type_decides_between_cylinders_and_cuboids():
    from lama.constraints.placement import build_world

    model = loads(RECT, file="rect.lama")
    world = build_world(model.cell, dict(model.parts))[0]
    plan = plan_of(model)
    step = plan.steps[0]
    lib = plan.strategies
    ok, why = applicable(lib["PEG-IN-HOLE"], step, world, lib)
    assert ok is False and why == ("PEG is [KEY], a RECT; PEG-IN-HOLE takes CYL", "HOLE is [BLOCK SLOT], a RECT-HOLE; PEG-IN-HOLE takes CYL-HOLE")
    ok, why = applicable(lib["RECT-PEG-IN-HOLE"], step, world, lib)
    assert ok is True and why[0] == "(CLEARANCE PEG HOLE) = 0.0002 in < 0.01 in: holds"
    assert choose(step, world, lib).expansion.name == "RECT-PEG-IN-HOLE"


def test_the_finger_width_check():
    plan, world = read_plan('(INCLUDE "cell.lama")\n(ASSEMBLY A (UNGRASP OBJ: [PIN]) (GRASP OBJ: [BLOCK]))')
    check_plan(plan, world)
    lib = plan.strategies
    ok, why = applicable(lib["GRASP"], plan.steps[1], world, lib)
    assert ok is True and why == ("(WIDTH OBJ) = 0.5 in < MAX-OPENING = 1.5 in: holds",)
    wide = plan.steps[1]
    from dataclasses import replace
    narrow_hand = replace(world, manipulator=replace(world.manipulator, max_opening=0.4 * INCH))
    ok, why = applicable(lib["GRASP"], wide, narrow_hand, lib)
    assert ok is False and why == ("(WIDTH OBJ) = 0.5 in < MAX-OPENING = 0.4 in: fails",)


def test_a_named_strategy_is_used_and_its_prereqs_reported():
    plan, world = read_plan('(INCLUDE "cell.lama")\n(ASSEMBLY A (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE] STRATEGY: STRAIGHT-INSERT))')
    c = choose(plan.steps[0], world, plan.strategies)
    assert c.named and c.expansion.name == "STRAIGHT-INSERT" and c.applies is False


def test_a_users_strategy_comes_first():
    """A user's INCLUDEd strategy of the operator is preferred to the library's."""
    plan, world = read_plan('(INCLUDE "cell.lama")\n'
                            '(STRATEGY PUSH-HARD (PEG HOLE) (TYPE (PEG CYL) (HOLE CYL-HOLE)) (OPERATOR INSERT)\n'
                            '  (PRE-REQS (CLEARANCE < 0.001))\n'
                            '  (PUSH : (PUSH-INTO PEG HOLE)))\n'
                            '(ASSEMBLY A (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE]))')
    assert list(plan.strategies)[0] == "PUSH-HARD"
    assert choose(plan.steps[0], world, plan.strategies).expansion.name == "PUSH-HARD"
    assert solid(world, plan.steps[0].peg).part == "PIN"
    assert cell_world("inoue") is world
