"""Numbers, units and angles in .lama forms (LANGUAGE.md 2; lama.read.values)."""

from __future__ import annotations

import math

import pytest

from lama.errors import LamaModelError, LamaUserError
from lama.read.sexpr import parse
from lama.read.values import positive_scalar, scalar, vector
from lama.units import Dimension

LENGTH, ANGLE, FORCE, NUMBER = Dimension.LENGTH, Dimension.ANGLE, Dimension.FORCE, Dimension.NUMBER
INCH = 0.0254
DEG = math.pi / 180


def node(text):
    (n,) = parse(text, "v.lama")
    return n


def value(text, slot, unit="INCH"):
    return scalar(node(text), slot, unit)


def vec(form_text, slot, unit="INCH"):
    form = node(form_text)
    return vector(form.items[1:], slot, unit, form)


# --- scalars ------------------------------------------------------------------------------
SCALAR_CASES = [
    # text, slot, file unit, SI value
    ("PI", ANGLE, "INCH", math.pi),
    ("-PI", ANGLE, "INCH", -math.pi),
    ("PI/2", ANGLE, "INCH", math.pi / 2),
    ("pi/2", ANGLE, "INCH", math.pi / 2),
    ("-PI/2", ANGLE, "INCH", -math.pi / 2),
    ("PI/4", ANGLE, "INCH", math.pi / 4),
    ("-PI/4", ANGLE, "INCH", -math.pi / 4),
    ("(/ PI 2)", ANGLE, "INCH", math.pi / 2),
    ("(* 2 PI)", ANGLE, "INCH", 2 * math.pi),
    ("(- PI/2)", ANGLE, "INCH", -math.pi / 2),
    ("(+ PI/2 PI/4)", ANGLE, "INCH", 0.75 * math.pi),
    ("(- PI PI/4 PI/4)", ANGLE, "INCH", math.pi / 2),
    ("0.5", ANGLE, "INCH", 0.5),  # bare angles are radians, whatever the file unit
    ("0.5", ANGLE, "MM", 0.5),
    # arithmetic on bare lengths, then the file unit
    ("(+ 1 2)", LENGTH, "INCH", 3 * INCH),
    ("(+ 1 2 3)", LENGTH, "MM", 0.006),
    ("(- 5 1 1)", LENGTH, "INCH", 3 * INCH),
    ("(- 1)", LENGTH, "INCH", -INCH),
    ("(* 2 3)", LENGTH, "M", 6.0),
    ("(/ 1 4)", LENGTH, "INCH", INCH / 4),
    ("(/ (+ 1 1) (* 2 2))", LENGTH, "INCH", INCH / 2),
    # bare numbers in each file unit
    ("1", LENGTH, "INCH", INCH),
    ("1", LENGTH, "MM", 0.001),
    ("1", LENGTH, "M", 1.0),
    ("0.466", LENGTH, "INCH", 0.466 * INCH),
    # unit wrappers, singular and plural, whatever the file unit
    ("(INCH 0.5)", LENGTH, "MM", 0.5 * INCH),
    ("(INCHES 2)", LENGTH, "M", 2 * INCH),
    ("(MM 3)", LENGTH, "INCH", 0.003),
    ("(M 2)", LENGTH, "INCH", 2.0),
    ("(METRE 2)", LENGTH, "INCH", 2.0),
    ("(METRES 2)", LENGTH, "INCH", 2.0),
    ("(CM 5)", LENGTH, "INCH", 0.05),
    ("(DEGREES 90)", ANGLE, "INCH", math.pi / 2),
    ("(DEGREE 90)", ANGLE, "INCH", math.pi / 2),
    ("(degrees 45)", ANGLE, "INCH", math.pi / 4),
    ("(RADIAN 0.1)", ANGLE, "INCH", 0.1),
    ("(RADIANS 0.1)", ANGLE, "INCH", 0.1),
    ("(NEWTON 2)", FORCE, "INCH", 2.0),
    ("(NEWTONS 2)", FORCE, "INCH", 2.0),
    ("3", FORCE, "MM", 3.0),  # bare forces are newtons
    ("(OUNCE 4)", FORCE, "INCH", 4 * 0.028349523125 * 9.80665),
    ("(OUNCES 1)", FORCE, "INCH", 0.028349523125 * 9.80665),
    ("(POUND 1)", FORCE, "INCH", 0.45359237 * 9.80665),
    ("(POUNDS 2)", FORCE, "INCH", 2 * 0.45359237 * 9.80665),
    # arithmetic inside and around wrappers
    ("(INCH PI)", LENGTH, "INCH", math.pi * INCH),
    ("(DEGREES (* 45 2))", ANGLE, "INCH", math.pi / 2),
    ("(DEGREES (/ 180 2))", ANGLE, "INCH", math.pi / 2),
    ("(* 2 (INCH 1))", LENGTH, "MM", 2 * INCH),
    ("(* (INCH 1) 2)", LENGTH, "MM", 2 * INCH),
    ("(/ (INCH 6) 2)", LENGTH, "MM", 3 * INCH),
    ("(+ (INCH 1) 1)", LENGTH, "INCH", 2 * INCH),  # bare terms take the file unit
    ("(+ 1 (MM 1))", LENGTH, "INCH", INCH + 0.001),
    ("(+ 1 (MM 1))", LENGTH, "MM", 0.002),
    ("(- (INCH 1) (MM 1))", LENGTH, "INCH", INCH - 0.001),
    ("(- (DEGREES 90))", ANGLE, "INCH", -math.pi / 2),
    ("(+ PI (DEGREES 90))", ANGLE, "INCH", 1.5 * math.pi),
    ("(* 2 (+ 1 (INCH 1)))", LENGTH, "MM", 2 * (0.001 + INCH)),
]


@pytest.mark.parametrize("text, slot, unit, expected", SCALAR_CASES, ids=[f"{c[0]}:{c[1].name}:{c[2]}" for c in SCALAR_CASES])
def test_scalar(text, slot, unit, expected):
    assert value(text, slot, unit) == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_positive_scalar_accepts_positive_and_returns_si():
    assert positive_scalar(node("0.2"), LENGTH, "INCH", "X") == pytest.approx(0.2 * INCH)
    assert positive_scalar(node("(MM 5)"), LENGTH, "INCH", "X") == pytest.approx(0.005)


# --- scalar errors --------------------------------------------------------------------------
SCALAR_ERRORS = [
    # text, slot, (line, column), a piece of the message
    ("(DEGREES 90)", LENGTH, (1, 1), "expected a length, found an angle"),
    ("(RADIANS 1)", LENGTH, (1, 1), "expected a length, found an angle"),
    ("(OUNCE 4)", LENGTH, (1, 1), "expected a length, found a force"),
    ("(INCH 1)", ANGLE, (1, 1), "expected an angle, found a length"),
    ("(MM 1)", FORCE, (1, 1), "expected a force, found a length"),
    ("(* 2 (DEGREES 45))", LENGTH, (1, 1), "expected a length, found an angle"),
    ("(+ 1 (DEGREES 45))", LENGTH, (1, 1), "expected a length, found an angle"),
    ("(* (INCH 1) (MM 2))", LENGTH, (1, 1), "at most one factor with a unit"),
    ("(* (DEGREES 90) (DEGREES 1))", ANGLE, (1, 1), "at most one factor with a unit"),
    ("(* (INCH 1) 2 (DEGREES 2))", LENGTH, (1, 1), "at most one factor with a unit"),
    ("(+ (INCH 1) (DEGREES 1))", LENGTH, (1, 1), "terms of one dimension"),
    ("(/ 1 0)", LENGTH, (1, 6), "expected a divisor other than 0"),
    ("(/ PI 0.0)", ANGLE, (1, 7), "divisor other than 0"),
    ("(/ 1 (- 1 1))", LENGTH, (1, 6), "divisor other than 0"),
    ("(/ (INCH 1) (MM 1))", LENGTH, (1, 13), "expected a plain number as the divisor"),
    ("(/ 4)", LENGTH, (1, 1), "expected (/ a b)"),
    ("(/ 1 2 3)", LENGTH, (1, 1), "expected (/ a b)"),
    ("(+)", LENGTH, (1, 1), "expected (+ a b ...)"),
    ("FOO", LENGTH, (1, 1), "expected a number, found the name FOO"),
    ("(+ 1 WIDTH)", LENGTH, (1, 6), "found the name WIDTH"),
    ("PIE", ANGLE, (1, 1), "found the name PIE"),
    ('"1"', LENGTH, (1, 1), 'expected a length, found "1"'),
    ("[A B]", LENGTH, (1, 1), "expected a length, found [A B]"),
    ("()", LENGTH, (1, 1), "expected a length, found ()"),
    ("(FOO 1)", LENGTH, (1, 1), "expected a length, found (FOO 1)"),
    ("(INCH)", LENGTH, (1, 1), "expected (INCH number), found (INCH)"),
    ("(INCH 1 2)", LENGTH, (1, 1), "expected (INCH number), found (INCH 1 2)"),
    ("(INCH (MM 1))", LENGTH, (1, 7), "expected a plain number inside (INCH ...)"),
    ("(DEGREES (DEGREES 1))", ANGLE, (1, 10), "plain number inside (DEGREES ...)"),
    # A vector where one number is expected: a user error, not a crash.
    ("(INCH (1 2 3))", LENGTH, (1, 7), "expected one number in (INCH ...), found a list"),
    ("(DEGREES (0 0 90))", ANGLE, (1, 10), "found a list"),
    # PI/k with k = 0: a user error, not a ZeroDivisionError.
    ("PI/0", ANGLE, (1, 1), "expected a divisor other than 0 in PI/k"),
]


@pytest.mark.parametrize("text, slot, where, message", SCALAR_ERRORS, ids=[f"{c[0]}:{c[1].name}" for c in SCALAR_ERRORS])
def test_scalar_errors(text, slot, where, message):
    with pytest.raises(LamaModelError) as info:
        value(text, slot)
    e = info.value
    assert isinstance(e, LamaUserError)
    assert e.span is not None
    assert (e.span.file, e.span.line, e.span.column) == ("v.lama", *where)
    assert message in e.message
    assert e.render().startswith(f"v.lama:{where[0]}:{where[1]}: ")


@pytest.mark.parametrize("text", ["0", "-1", "(- 0.2)", "(MM -3)", "(* 0 (INCH 1))"])
def test_positive_scalar_refuses_zero_and_negative(text):
    with pytest.raises(LamaModelError) as info:
        positive_scalar(node(text), LENGTH, "INCH", "RADIUS")
    assert info.value.message.startswith("expected a positive RADIUS, found ")
    assert (info.value.span.line, info.value.span.column) == (1, 1)


@pytest.mark.parametrize("text", ["1e400", "(* 1e300 1e300)"])
def test_positive_scalar_refuses_infinity_as_a_user_error(text):
    # An overflowing literal is the user's mistake: a located LamaUserError,
    # not a ValueError from printing the number back.
    with pytest.raises(LamaUserError) as info:
        positive_scalar(node(text), LENGTH, "INCH", "X")
    assert (info.value.span.line, info.value.span.column) == (1, 1)
    assert "expected a finite number" in info.value.message


# --- vectors ------------------------------------------------------------------------------
VECTOR_CASES = [
    ("(OFFSET 1 2 3)", LENGTH, "INCH", (INCH, 2 * INCH, 3 * INCH)),
    ("(OFFSET (1 2 3))", LENGTH, "MM", (0.001, 0.002, 0.003)),
    ("(OFFSET (INCH (0.5 0 0.5)))", LENGTH, "MM", (0.5 * INCH, 0.0, 0.5 * INCH)),
    ("(OFFSET (INCHES (0.5 0 0.5)))", LENGTH, "M", (0.5 * INCH, 0.0, 0.5 * INCH)),
    ("(OFFSET (MM (1 2 3)))", LENGTH, "INCH", (0.001, 0.002, 0.003)),
    ("(OFFSET (MM 1) (INCH 1) 0)", LENGTH, "M", (0.001, INCH, 0.0)),
    ("(OFFSET 0.0 0.0 0.466)", LENGTH, "INCH", (0.0, 0.0, 0.466 * INCH)),
    ("(OFFSET (INCH ((+ 1 1) (- 1) (/ 1 2))))", LENGTH, "MM", (2 * INCH, -INCH, 0.5 * INCH)),
    ("(ANGLES (DEGREE (0 0 90)))", ANGLE, "INCH", (0.0, 0.0, math.pi / 2)),
    ("(ANGLES (DEGREES (90 -45 180)))", ANGLE, "INCH", (math.pi / 2, -math.pi / 4, math.pi)),
    ("(ANGLES (RADIANS (0.1 0.2 0.3)))", ANGLE, "INCH", (0.1, 0.2, 0.3)),
    ("(ANGLES 0.0 PI/2 0.0)", ANGLE, "INCH", (0.0, math.pi / 2, 0.0)),
    ("(ANGLES 0 PI/2 (DEGREES 90))", ANGLE, "MM", (0.0, math.pi / 2, math.pi / 2)),
]


@pytest.mark.parametrize("text, slot, unit, expected", VECTOR_CASES, ids=[c[0] for c in VECTOR_CASES])
def test_vector(text, slot, unit, expected):
    got = vec(text, slot, unit)
    assert isinstance(got, tuple) and len(got) == 3
    assert got == pytest.approx(expected, rel=1e-12, abs=1e-15)


VECTOR_ERRORS = [
    ("(OFFSET 1 2)", LENGTH, (1, 1), "expected 3 components, found 2"),
    ("(OFFSET)", LENGTH, (1, 1), "expected 3 components, found 0"),
    ("(OFFSET 1 2 3 4)", LENGTH, (1, 1), "expected 3 components, found 4"),
    ("(OFFSET (INCH (1 2)))", LENGTH, (1, 15), "expected 3 components, found 2"),
    ("(OFFSET (DEGREE (0 0 90)))", LENGTH, (1, 9), "expected a length, found an angle"),
    ("(ANGLES (INCH (0 0 1)))", ANGLE, (1, 9), "expected an angle, found a length"),
    ("(OFFSET (INCH ((MM 1) 2 3)))", LENGTH, (1, 16), "plain numbers inside the unit wrapper"),
    ("(OFFSET (INCH (1 2 FOO)))", LENGTH, (1, 20), "found the name FOO"),
    ("(OFFSET 1 (DEGREES 2) 3)", LENGTH, (1, 11), "expected a length, found an angle"),
    ("(ANGLES 0 (/ PI 0) 0)", ANGLE, (1, 17), "divisor other than 0"),
]


@pytest.mark.parametrize("text, slot, where, message", VECTOR_ERRORS, ids=[c[0] for c in VECTOR_ERRORS])
def test_vector_errors(text, slot, where, message):
    with pytest.raises(LamaModelError) as info:
        vec(text, slot)
    e = info.value
    assert (e.span.file, e.span.line, e.span.column) == ("v.lama", *where)
    assert message in e.message
