"""The strategy language read and expanded (thesis V.1.3, figs. 1.10, 5.3;
LANGUAGE.md 7): the shipped library reads and expands, fig. 5.3's text reads
as written, and every refusal of the expansion pass names its place."""

from __future__ import annotations

import pytest

from lama.errors import LamaModelError
from lama.read.model import loads
from lama.read.strategy import library
from lama.strategy.expand import ExpandedRepeat, expand
from lama.strategy.tree import Call, Measure, Motion, Parameter, Quantity, Reading
from lama.units import INCH

LIBRARY = ("STRAIGHT-INSERT", "PEG-IN-HOLE", "RECT-PEG-IN-HOLE", "DROP-INTO", "MATE", "MATE-RECT", "PUSH-INTO",
           "SQUIRAL-INSERT", "GRASP", "CENTRING-GRASP", "UNGRASP", "PLACE", "PLACE-IN-VISE", "REMOVE-FROM-VISE")


def test_every_library_strategy_reads_and_expands():
    lib = library()
    assert tuple(lib) == LIBRARY
    for name, s in lib.items():
        x = expand(s, lib)
        assert x.steps, name
        assert s.source.endswith(".lama") and s.span.line > 0
        for step in x.motions():
            assert isinstance(step.action, Motion) and step.action.amount is not None


def test_peg_in_hole_expands_as_figs_1_10_and_5_3():
    lib = library()
    x = expand(lib["PEG-IN-HOLE"], lib)
    assert [s.path for s in x.steps] == [
        ("DROP", "ROTATE"), ("DROP", "SHIFT"), ("DROP", "LANDING"),
        ("MATE", "EDGE+"), ("MATE", "SAVE1"), ("MATE", "EDGE-"), ("MATE", "SAVE2"), ("MATE", "CENTER"),
        ("MATE", "CONTACT"), ("MATE", "MATE"), ("INSERT", "PUSH")]
    rotate, shift, landing = x.steps[:3]
    assert rotate.action.axis == "R" and rotate.action.amount == Quantity(0.1, "angle")
    # (CHANGE Y): the distance is the Feedback Planner's, symbolic until then.
    assert shift.action.amount == Parameter("DISTANCE", implied=True)
    assert str(shift.such_that) == "(LEFT-OF [PEG CENTER] [HOLE CENTER])"
    assert [str(g) for g in landing.goals] == ["(PARTLY (FITS-IN [PEG] [HOLE]))"]
    assert landing.strategy == "DROP-INTO" and landing.reference.kind == "ALIGNED&CENTERED"
    mate = x.steps[9].action
    assert mate.mode == "WITH" and mate.condition.args[1].right == Parameter("MAINTAIN-CONTACT")
    assert x.called == ("DROP-INTO", "MATE", "PUSH-INTO")
    # DROP-INTO's and MATE's PRE-REQS join PEG-IN-HOLE's: the clearance (0.01 in), the horizontal hole.
    names = [getattr(t, "name", None) or t.left.name for t in x.prereqs]
    assert names == ["CLEARANCE", "HORIZONTAL", "LATERAL-ERROR"]
    assert x.prereqs[0].right.value == pytest.approx(0.01 * INCH)
    assert x.prereqs[0].left == Measure("CLEARANCE", ("PEG", "HOLE"))


def test_the_square_spiral_is_a_loop():
    lib = library()
    x = expand(lib["SQUIRAL-INSERT"], lib)
    spiral = x.steps[2].action
    assert isinstance(spiral, ExpandedRepeat) and spiral.count == Parameter("TURNS")
    assert [s.path[-1] for s in spiral.steps][:2] == ["OUT-Y", "FOUND-Y"]
    assert len(x.motions()) == 1 + 4 + 1  # touch, four legs, push


FIG_5_3 = """(UNITS INCH)
(STRATEGY MY-PEG-IN-HOLE (PEG HOLE)
 (TYPE (PEG CYL) (HOLE CYL-HOLE))
 (REFERENCE (ALIGNED&CENTERED (REFERENCE X) (HOLE FRONT)))
 (PRE-REQS (CLEARANCE < 0.01))
 (INITIAL (AND (ALIGNED&CENTERED (PEG FRONT) (HOLE FRONT))
               (IN-FRONT-OF PEG HOLE)))
 (DROP : (MY-DROP-INTO PEG HOLE)
  SUCH-THAT (PARTLY (FITS-IN PEG HOLE)))
 (INSERT : (PUSH-INTO PEG HOLE)
  SUCH-THAT (FITS-IN PEG HOLE)))
(STRATEGY MY-DROP-INTO (PEG HOLE)
 (ROTATE : (CHANGE R BY (RADIAN 0.1))
  SUCH-THAT (ALMOST (ALIGNED- PEG HOLE) (RADIANS 0.1)))
 (SHIFT : (CHANGE Y)
  SUCH-THAT (LEFT-OF (PEG CENTER) (HOLE CENTER)))
 (LANDING : (CHANGE X WHILE (XFORCE < DETECT-CONTACT))
  SUCH-THAT (CONTACT (PEG FRONT) (HOLE FRONT))))
"""


def test_a_users_strategies_read_as_fig_5_3_writes_them():
    """A later STRATEGY may be called (the calls are checked once the file is read)."""
    model = loads(FIG_5_3, file="mine.lama")
    assert tuple(model.strategies) == ("MY-PEG-IN-HOLE", "MY-DROP-INTO")
    call = model.strategies["MY-PEG-IN-HOLE"].steps[0].action
    assert call == Call("MY-DROP-INTO", ("PEG", "HOLE"))
    x = expand(model.strategies["MY-PEG-IN-HOLE"], {**library(), **model.strategies})
    landing = x.steps[2].action
    assert landing.condition.left == Reading("XFORCE") and landing.condition.right == Parameter("DETECT-CONTACT")


def refused(body: str, args: str = "(PEG HOLE)", types: str = "(TYPE (PEG CYL) (HOLE CYL-HOLE))", more: str = "") -> LamaModelError:
    text = f"(UNITS INCH)\n(STRATEGY S {args} {types}\n{body}\n{more}"
    with pytest.raises(LamaModelError) as e:
        loads(text, file="s.lama")
    return e.value


def at(e: LamaModelError) -> tuple[int, int]:
    return e.span.line, e.span.column


def test_unknown_axis():
    e = refused("  (GO : (CHANGE W BY 0.1)))")
    assert e.message == "expected an axis of the strategy's frame (X, Y, Z, RX, RY, R, G, VRX, VRY, VRZ, VG), found W"
    assert at(e) == (3, 9)


def test_unknown_argument_in_a_constraint():
    e = refused("  (SHIFT : (CHANGE Y) SUCH-THAT (LEFT-OF (PEG CENTER) (HOL CENTER))))")
    assert e.message == "expected an argument of S (PEG, HOLE), found HOL" and at(e) == (3, 55)


def test_unknown_argument_in_a_call():
    e = refused("  (DROP : (DROP-INTO PEG HOL)))")
    assert e.message == "expected an argument of S (PEG, HOLE), found HOL" and at(e) == (3, 26)


def test_call_with_the_wrong_number_of_arguments():
    e = refused("  (DROP : (DROP-INTO PEG)))")
    assert e.message == "expected 2 arguments to DROP-INTO (PEG HOLE), found 1" and at(e) == (3, 11)


def test_call_of_an_undefined_strategy():
    e = refused("  (DROP : (WIGGLE-INTO PEG HOLE)))")
    assert e.message.startswith("expected a motion (CHANGE, MOVE), SETQ, SIMULT, COND or a call of a defined strategy, "
                                "found (WIGGLE-INTO ...); strategies: CENTRING-GRASP")
    assert at(e) == (3, 11)


def test_recursion():
    e = refused("  (AGAIN : (T2 PEG HOLE)))", more="(STRATEGY T2 (PEG HOLE) (TYPE (PEG CYL) (HOLE CYL-HOLE))\n  (BACK : (S PEG HOLE)))")
    assert e.message == "expected no recursion among strategies, found S -> T2 -> S" and at(e) == (5, 11)
    e = refused("  (AGAIN : (S PEG HOLE)))")
    assert e.message == "expected no recursion among strategies, found S -> S" and at(e) == (3, 12)


def test_a_feature_the_type_lacks():
    e = refused("  (TOUCH : (CHANGE X) SUCH-THAT (CONTACT (PEG LEFT) (HOLE FRONT))))")
    assert e.message == "expected a feature of PEG, a CYL (TOP, BOTTOM, SIDE, CENTER, FRONT, BACK), found LEFT"
    assert at(e) == (3, 42)
    # A cuboid has LEFT: the same text passes for a RECT peg.
    loads("(STRATEGY S (PEG HOLE) (TYPE (PEG RECT) (HOLE RECT-HOLE))\n"
          "  (TOUCH : (CHANGE X) SUCH-THAT (CONTACT (PEG LEFT) (HOLE FRONT))))", file="s.lama")


def test_an_argument_whose_type_the_callee_does_not_admit():
    e = refused("  (MATE : (MATE PEG HOLE)))", types="(TYPE (PEG RECT) (HOLE RECT-HOLE))")
    assert e.message == "expected an argument MATE admits as PEG (CYL), found PEG, a RECT" and at(e) == (3, 17)


def test_a_type_that_is_not_one():
    e = refused("  (GO : (CHANGE X)))", types="(TYPE (PEG CONE))")
    assert e.message == "expected a TYPE of CYL, CYL-HOLE, RECT, RECT-HOLE, PART, found CONE for PEG" and at(e) == (2, 1)


def test_a_variable_no_setq_sets():
    e = refused("  (CENTER : (MOVE Z TO (/ (+ Z1 Z2) 2))))")
    assert e.message.startswith("expected a value: a number, a quoted parameter, a variable an earlier SETQ sets")
    assert "found Z1, which no earlier SETQ of S sets" in e.message and at(e) == (3, 30)


def test_exit_outside_a_repeat_and_an_axis_twice_in_simult():
    e = refused("  (STOP : (EXIT)))")
    assert e.message == "expected (EXIT) inside a REPEAT, found it outside every REPEAT" and at(e) == (3, 11)
    e = refused("  (BOTH : (SIMULT (CHANGE X BY 0.1) (CHANGE X BY 0.2))))")
    assert e.message == "expected each axis once in a SIMULT, found X twice" and at(e) == (3, 37)


def test_prereq_refusals():
    e = refused("  (GO : (CHANGE X)))", types="(TYPE (PEG CYL) (HOLE CYL-HOLE)) (PRE-REQS (HORIZONTAL PEG))")
    assert e.message == "expected a hole argument (CYL-HOLE or RECT-HOLE), found PEG, a CYL" and at(e) == (2, 67)
    e = refused("  (GO : (CHANGE X)))", args="(OBJ)", types="(PRE-REQS (CLEARANCE < 0.01))")
    assert e.message.startswith("expected (CLEARANCE peg hole): S has no argument of solid TYPE and one of hole TYPE")
    e = refused("  (GO : (CHANGE X)))", types='(TYPE (PEG CYL) (HOLE CYL-HOLE)) (PRE-REQS (CLEARANCE < "c"))')
    assert e.message == ("expected a PRE-REQ to compare measures of the cell and numbers, found C, which is known "
                         "only when the strategy runs") and at(e) == (2, 80)


def test_a_users_strategy_shadows_the_librarys_and_a_duplicate_is_refused():
    text = "(STRATEGY PUSH-INTO (PEG HOLE) (OPERATOR PUSH-INTO) (PUSH : (CHANGE X WITH (XFORCE = (NEWTON 5)))))"
    model = loads(text, file="mine.lama")
    assert model.strategies["PUSH-INTO"].steps[0].action.condition.right == Quantity(5.0, "force")
    with pytest.raises(LamaModelError) as e:
        loads(text + "\n" + text, file="mine.lama")
    assert e.value.message.startswith("expected a new strategy name, found PUSH-INTO, already defined at mine.lama:1:1")
    assert at(e.value) == (2, 11)
