"""Reading plans (LANGUAGE.md 6; thesis fig. 1.8) and checking them against
their cells before anything is planned (lama.strategy.check.check_plan):
every refusal with its message and its line:column, and the plans that pass."""

from __future__ import annotations

import pytest

from lama.constraints.relations import Ref
from lama.errors import LamaModelError
from lama.read.model import load_plan, loads
from lama.read.plan import plan_of
from lama.strategy.check import check_plan, step_states
from lama.strategy.plan import Grasp, Insert, PlaceInVise, PushInto, RemoveFromVise, Ungrasp
from tests.strategy._cells import EXAMPLES, cell_world, plan_file, read_plan

HEAD = '(INCLUDE "cell.lama")\n'


def refused(text: str, cell: str = "inoue") -> LamaModelError:
    plan, world = read_plan(HEAD + text, cell)
    with pytest.raises(LamaModelError) as e:
        check_plan(plan, world)
    return e.value


def where(e: LamaModelError) -> tuple[int, int]:
    assert e.span is not None and e.span.file.endswith("test-plan.lama")
    return e.span.line, e.span.column


# --- the shipped plans ----------------------------------------------------------


def test_piston_plan_reads_as_fig_1_8_and_passes():
    plan, model = load_plan(EXAMPLES / "piston" / "plan.lama")
    world = cell_world("piston")
    check_plan(plan, world)
    assert plan.name == "PISTON-SUBASSEMBLY"
    assert [s.operator for s in plan.steps] == [
        "GRASP", "PLACE-IN-VISE", "UNGRASP", "GRASP", "INSERT", "UNGRASP", "GRASP", "INSERT", "UNGRASP",
        "GRASP", "REMOVE-FROM-VISE", "PUSH-INTO", "UNGRASP"]
    five = plan.steps[4]
    assert isinstance(five, Insert) and five.peg == Ref(("PISTON-PIN",)) and five.hole == Ref(("PISTON", "PIN-HOLE"))
    # OBJ1 and OBJ2 in SUCH-THAT stand for the paths they name; PARTLY keeps its fraction.
    assert five.such_that.kind == "PARTLY" and five.such_that.value == 0.25
    assert five.such_that.args[0].args == (Ref(("PISTON-PIN",)), Ref(("PISTON", "PIN-HOLE")))
    assert plan.step("ROD-ON-PIN").index == 8
    push = plan.steps[11]
    assert isinstance(push, PushInto) and push.holes == (Ref(("PISTON", "PIN-HOLE")), Ref(("ROD", "SMALL-END-HOLE")))
    # Spans: each step where it is written.
    assert plan.steps[0].span.line == 13 and plan.steps[0].span.column == 3
    states = step_states(plan, world)
    assert [s.held for s in states] == [None, "PISTON-PIN", "PISTON-PIN", None, "PISTON", "PISTON", None, "ROD",
                                        "ROD", None, "PISTON", "PISTON", "PISTON", None]
    assert [s.clamped for s in states][2:11] == ["PISTON-PIN"] * 9 and states[11].clamped is None
    assert states[-1].group("ROD") == {"ROD", "PISTON", "PISTON-PIN"}


def test_inoue_plan_inserts_the_held_pin():
    plan, model = load_plan(EXAMPLES / "inoue" / "plan.lama")
    world = cell_world("inoue")
    check_plan(plan, world)
    (step,) = plan.steps
    assert isinstance(step, Insert) and step.peg == Ref(("PIN",)) and step.hole == Ref(("BLOCK", "HOLE"))
    assert step_states(plan, world)[0].held == "PIN" and step_states(plan, world)[0].clamped == "BLOCK"


def test_plan_steps_are_frozen_values():
    plan, _ = read_plan(HEAD + "(ASSEMBLY A (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE]))")
    with pytest.raises(AttributeError):
        plan.steps[0].peg = None  # type: ignore[misc]


def test_the_thesis_spellings_read_the_same():
    """fig. 1.8 writes ``OBJ1 :`` and ``SUCH-THAT`` without its colon."""
    a, _ = read_plan(HEAD + "(ASSEMBLY A (INSERT OBJ1 : [PIN] OBJ2 : [BLOCK HOLE] SUCH-THAT (FITS-IN OBJ1 OBJ2)))")
    b, _ = read_plan(HEAD + "(ASSEMBLY A (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE] SUCH-THAT: (FITS-IN [PIN] [BLOCK HOLE])))")
    assert a.steps == b.steps


def test_remove_from_vise_takes_an_assembly_out():
    plan, world = read_plan(HEAD + """(ASSEMBLY A
  (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE])
  (REMOVE-FROM-VISE OBJ: [PIN])
  (UNGRASP OBJ: [PIN]))""")
    check_plan(plan, world)
    assert isinstance(plan.steps[1], RemoveFromVise) and isinstance(plan.steps[2], Ungrasp)
    assert step_states(plan, world)[2].clamped is None


# --- refusals: step by step -------------------------------------------------------


def test_grasp_of_a_part_already_held():
    e = refused("(ASSEMBLY A\n  (GRASP OBJ: [PIN]))")
    assert e.message == ("expected a part not held to GRASP, found PIN already held by the HAND "
                         "(since the start (the cell's HELD-BY HAND))")
    assert where(e) == (3, 15)


def test_grasp_with_the_hand_holding_another():
    e = refused("(ASSEMBLY A\n  (GRASP OBJ: [PISTON-PIN])\n  (GRASP OBJ: [ROD]))", "piston")
    assert e.message == "expected the hand empty to GRASP ROD, found it holding PISTON-PIN (since step 1); UNGRASP it first"
    assert where(e) == (4, 15)


def test_insert_with_neither_part_held():
    e = refused("(ASSEMBLY A\n  (UNGRASP OBJ: [PIN])\n  (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE]))")
    assert e.message == "expected the HAND to hold PIN or BLOCK (or a part assembled with one) to INSERT, found the hand empty"
    assert where(e) == (4, 3)


def test_insert_of_a_feature_that_does_not_exist():
    e = refused("(ASSEMBLY A\n  (INSERT OBJ1: [PIN] OBJ2: [BLOCK SLOT]))")
    assert e.message.startswith("expected a member or feature of BLOCK after [BLOCK], found SLOT; members: BLOCK-BODY, HOLE")
    assert where(e) == (3, 29)


def test_such_that_naming_a_feature_that_does_not_exist():
    e = refused("(ASSEMBLY A\n  (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE]\n    SUCH-THAT: (AGAINST [PIN TOP] [BLOCK HOLE LEFT])))")
    assert e.message.startswith("expected a member or feature of HOLE after [BLOCK HOLE], found LEFT")
    assert where(e) == (4, 35)


def test_a_part_the_cell_lacks():
    e = refused("(ASSEMBLY A\n  (UNGRASP OBJ: [PEG]))")
    assert e.message == "expected a part of the cell to UNGRASP, found PEG; parts: BLOCK, PIN"
    assert where(e) == (3, 17)


def test_obj2_that_is_not_a_hole():
    e = refused("(ASSEMBLY A\n  (INSERT OBJ1: [PIN] OBJ2: [BLOCK BLOCK-BODY]))")
    assert e.message == "expected OBJ2: to name a hole (a CYL-HOLE or RECT-HOLE), found [BLOCK BLOCK-BODY], a RECT"
    assert where(e) == (3, 29)


def test_ungrasp_of_a_part_not_held():
    e = refused("(ASSEMBLY A\n  (UNGRASP OBJ: [ROD]))", "piston")
    assert e.message == "expected ROD held by the HAND to UNGRASP it, found the hand empty"
    assert where(e) == (3, 17)


def test_place_in_vise_with_the_vise_occupied():
    e = refused("(ASSEMBLY A\n  (PLACE-IN-VISE OBJ: [PIN]))")
    assert e.message == ("expected the VISE empty to PLACE-IN-VISE PIN, found it clamping BLOCK "
                         "(since the start (the cell's CLAMPED-BY VISE))")
    assert where(e) == (3, 23)


def test_place_in_vise_after_the_vise_was_filled_by_the_plan():
    e = refused("""(ASSEMBLY A
  (GRASP OBJ: [PISTON-PIN])
  (PLACE-IN-VISE OBJ: [PISTON-PIN])
  (UNGRASP OBJ: [PISTON-PIN])
  (GRASP OBJ: [ROD])
  (PLACE-IN-VISE OBJ: [ROD]))""", "piston")
    assert e.message == "expected the VISE empty to PLACE-IN-VISE ROD, found it clamping PISTON-PIN (since step 2)"
    assert where(e) == (7, 23)


def test_remove_from_vise_of_a_part_not_clamped():
    e = refused("(ASSEMBLY A\n  (REMOVE-FROM-VISE OBJ: [PIN]))")
    assert e.message == ("expected PIN (or a part assembled with it) clamped in the VISE, found it clamping BLOCK "
                         "(since the start (the cell's CLAMPED-BY VISE)), not assembled with PIN")
    assert where(e) == (3, 26)
    e = refused("(ASSEMBLY A\n  (GRASP OBJ: [ROD])\n  (REMOVE-FROM-VISE OBJ: [ROD]))", "piston")
    assert e.message == "expected ROD (or a part assembled with it) clamped in the VISE, found the VISE empty"


def test_unknown_strategy_name():
    e = refused("(ASSEMBLY A\n  (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE] STRATEGY: WIGGLE))")
    assert e.message.startswith("expected a defined strategy after STRATEGY:, found WIGGLE; strategies: CENTRING-GRASP, DROP-INTO")
    assert where(e) == (3, 52)


def test_a_named_strategy_must_fit_the_step():
    e = refused("(ASSEMBLY A\n  (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE] STRATEGY: GRASP))")
    assert e.message == "expected a strategy of 2 arguments for INSERT, found GRASP (OBJ)"
    e = refused("(ASSEMBLY A\n  (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE] STRATEGY: RECT-PEG-IN-HOLE))")
    assert e.message == "expected a strategy whose PEG admits [PIN], a CYL, found RECT-PEG-IN-HOLE, whose PEG is a RECT"
    assert where(e) == (3, 52)


def test_a_named_strategy_passes():
    plan, world = read_plan(HEAD + "(ASSEMBLY A (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE] STRATEGY: PEG-IN-HOLE))")
    check_plan(plan, world)
    assert plan.steps[0].strategy == "PEG-IN-HOLE"


# --- refusals: reading ----------------------------------------------------------------


def read_error(text: str) -> LamaModelError:
    with pytest.raises(LamaModelError) as e:
        loads(HEAD + text, file=plan_file("inoue"))
    return e.value


def test_reading_refusals():
    e = read_error("(ASSEMBLY A\n  (INSERT OBJ1: [PIN] OBJ3: [BLOCK HOLE]))")
    assert e.message == "expected a key of INSERT (OBJ1:, OBJ2:, SUCH-THAT:, STRATEGY:), found OBJ3:" and where(e) == (3, 23)
    e = read_error("(ASSEMBLY A\n  (INSERT OBJ1: [PIN]))")
    assert e.message == "expected OBJ2: in the INSERT step" and where(e) == (3, 3)
    e = read_error("(ASSEMBLY A\n  (SCREW OBJ: [PIN]))")
    assert e.message.startswith("expected a plan step (GRASP, UNGRASP, PLACE") and where(e) == (3, 3)
    e = read_error("(ASSEMBLY A\n  (X : (UNGRASP OBJ: [PIN]))\n  (X : (GRASP OBJ: [PIN])))")
    assert e.message.startswith("expected each tag of A once, found X again") and where(e) == (4, 3)
    e = read_error("(ASSEMBLY A\n  (PUSH-INTO OBJ: [PIN]))")
    assert e.message.startswith("expected OBJ2: or a SUCH-THAT: with (FITS-IN [PIN] hole)")
    e = read_error("(ASSEMBLY A\n  (PLACE OBJ: [PIN]))")
    assert e.message == "expected SUCH-THAT: in the PLACE step"


def test_a_plan_without_its_cell():
    model = loads("(ASSEMBLY A (UNGRASP OBJ: [PIN]))", file="lonely.lama")
    with pytest.raises(LamaModelError) as e:
        plan_of(model)
    assert e.value.message == "expected the plan A to INCLUDE its cell (a MANIPULATOR, TABLE and PLACEs), found no cell"
    assert (e.value.span.line, e.value.span.column) == (1, 1)


def test_decide_forms():
    model = loads(HEAD + """(ASSEMBLY A (INSERT OBJ1: [PIN] OBJ2: [BLOCK HOLE]))
(DECIDE (A 1 DROP ROTATE) IGNORE)
(DECIDE (A 1 DROP SHIFT) (CORRECT (CHANGE Y BY -0.01) (CHANGE X)))""", file=plan_file("inoue"))
    d1, d2 = model.decisions
    assert str(d1.path) == "(A 1 DROP ROTATE)" and d1.kind == "IGNORE"
    assert d2.kind == "CORRECT" and len(d2.correct) == 2
    assert d2.correct[0].action.amount.value == pytest.approx(-0.01 * 0.0254)


def test_kinds_of_steps():
    plan, world = read_plan(HEAD + """(ASSEMBLY A
  (UNGRASP OBJ: [PIN])
  (GRASP OBJ: [PIN] SUCH-THAT: (FACING+ (OBJ TOP) UP)))""")
    check_plan(plan, world)
    g = plan.steps[1]
    assert isinstance(g, Grasp) and g.such_that.args[0] == Ref(("PIN", "TOP"))
    assert not isinstance(g, PlaceInVise)
