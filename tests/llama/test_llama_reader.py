"""The LLAMA reader: good programs give trees, malformed ones errors at line:column."""

import math

import pytest

from lama.errors import LamaUserError
from lama.llama import LlamaSyntaxError, read_program
from lama.llama import tree as T
from lama.llama.reader import read_expression



def one(text):
    """The single form of a program."""
    (form,) = read_program(text).forms
    return form


# --- good programs -> trees ------------------------------------------------------------

GOOD = [
    ("1", T.Num(1)),
    ("-2.5", T.Num(-2.5)),
    ('"why"', T.Str("why")),
    ("T", T.Bool(True)),
    ("nil", T.Bool(False)),
    ("()", T.Bool(False)),
    ("pi/2", T.Num(math.pi / 2)),
    ("-PI", T.Num(-math.pi)),
    ("detect-contact", T.Var("DETECT-CONTACT")),
    ("(INCH 0.5)", T.Quantity("INCH", T.Num(0.5))),
    ("(ounce (* 2 a))", T.Quantity("OUNCE", T.Call("*", (T.Num(2), T.Var("A"))))),
    ("(INCH (0.5 0.0 0.5))", T.QuantityVector("INCH", (T.Num(0.5), T.Num(0.0), T.Num(0.5)))),
    ("(DEGREE ((+ A 1) 0 90))", T.QuantityVector("DEGREE", (T.Call("+", (T.Var("A"), T.Num(1))), T.Num(0), T.Num(90)))),
    ("(SETQ Z1 (GETHF ZPOS))", T.SetQ("Z1", T.GetHF("ZPOS"))),
    ("(+ 1 2 3)", T.Call("+", (T.Num(1), T.Num(2), T.Num(3)))),
    ("(- A)", T.Call("-", (T.Var("A"),))),
    ("(<= A B)", T.Call("<=", (T.Var("A"), T.Var("B")))),
    ("(AND)", T.And(())),
    ("(OR A (NOT B))", T.Or((T.Var("A"), T.Call("NOT", (T.Var("B"),))))),
    ("(FOO 1 A)", T.Call("FOO", (T.Num(1), T.Var("A")))),
    (
        '(COND ((CONTACT? X 0.0 0.35)) (T (ERROR "missed")))',
        T.Cond(
            (
                T.Clause(T.Contact("X", T.Num(0.0), T.Num(0.35)), ()),
                T.Clause(T.Bool(True), (T.Error(T.Str("missed")),)),
            )
        ),
    ),
    ("(ERROR)", T.Error(None)),
    (
        "(CHANGE R BY (RADIAN 0.1) WHILE (RFORCE < DETECT-CONTACT))",
        T.Motion("CHANGE", "R", T.Quantity("RADIAN", T.Num(0.1)), "WHILE", T.ForceTest("RFORCE", "<", T.Var("DETECT-CONTACT"))),
    ),
    # The prefix spelling of a force test reads as the same test.
    (
        "(CHANGE X BY 0.35 WHILE (< XFORCE DETECT-CONTACT))",
        T.Motion("CHANGE", "X", T.Num(0.35), "WHILE", T.ForceTest("XFORCE", "<", T.Var("DETECT-CONTACT"))),
    ),
    (
        "(CHANGE X BY 0.2 WITH (AND (YFORCE = 0.) (ZFORCE = 0.)))",
        T.Motion(
            "CHANGE", "X", T.Num(0.2), "WITH",
            T.ForceAnd((T.ForceTest("YFORCE", "=", T.Num(0.0)), T.ForceTest("ZFORCE", "=", T.Num(0.0)))),
        ),
    ),
    ("(MOVE Z TO 1.5)", T.Motion("MOVE", "Z", T.Num(1.5), None, None)),
    ("(MOVE RZ TO 0)", T.Motion("MOVE", "RZ", T.Num(0), None, None)),
    # A force-driven motion may leave its distance out when it tests its own force.
    ("(CHANGE X WITH (XFORCE = INSERTING-FORCE))", T.Motion("CHANGE", "X", None, "WITH", T.ForceTest("XFORCE", "=", T.Var("INSERTING-FORCE")))),
    (
        "(CHANGE Z BY -1 WHILE (OR (ZFORCE > 2) (NOT (RXFORCE <= 1))))",
        T.Motion(
            "CHANGE", "Z", T.Num(-1), "WHILE",
            T.ForceOr((T.ForceTest("ZFORCE", ">", T.Num(2)), T.ForceNot(T.ForceTest("RXFORCE", "<=", T.Num(1))))),
        ),
    ),
    (
        "(SIMULT (CHANGE X BY 1) (MOVE G TO 0 WHILE (GFORCE < 5)))",
        T.Simult(
            (
                T.Motion("CHANGE", "X", T.Num(1), None, None),
                T.Motion("MOVE", "G", T.Num(0), "WHILE", T.ForceTest("GFORCE", "<", T.Num(5))),
            )
        ),
    ),
    ("(REFF (INCH (0 0 1)) (DEGREE (0 0 90)) TABLE)", T.Call("REFF", (
        T.QuantityVector("INCH", (T.Num(0), T.Num(0), T.Num(1))),
        T.QuantityVector("DEGREE", (T.Num(0), T.Num(0), T.Num(90))),
        T.Var("TABLE"),
    ))),
    ("(ATTACH F1 ARM)", T.Call("ATTACH", (T.Var("F1"), T.Var("ARM")))),
    (
        "(DEFUN DROP-INTO (PEG HOLE) (SETQ A PEG) HOLE)",
        T.Defun("DROP-INTO", ("PEG", "HOLE"), (T.SetQ("A", T.Var("PEG")), T.Var("HOLE"))),
    ),
    ("(DEFUN F () 1)", T.Defun("F", (), (T.Num(1),))),
    ("(DEFUN F NIL)", T.Defun("F", (), ())),
    (
        "(PROG (I) LOOP (SETQ I 1) (COND ((< I 3) (GO LOOP))) (RETURN I))",
        T.Prog(
            ("I",),
            (
                T.Tag("LOOP"),
                T.SetQ("I", T.Num(1)),
                T.Cond((T.Clause(T.Call("<", (T.Var("I"), T.Num(3))), (T.Go("LOOP"),)),)),
                T.Return(T.Var("I")),
            ),
        ),
    ),
    ("(PROG () (RETURN))", T.Prog((), (T.Return(None),))),
    ("(GETHF RFORCE)", T.GetHF("RFORCE")),
]


@pytest.mark.parametrize("text, tree", GOOD, ids=[g[0][:40] for g in GOOD])
def test_good_forms_read_to_their_trees(text, tree):
    assert one(text) == tree


def test_a_symbol_may_start_with_a_digit_when_it_is_no_number():
    assert one("2ND-TRY") == T.Var("2ND-TRY")
    assert one("(SETQ 3D-POINT 1)") == T.SetQ("3D-POINT", T.Num(1))


def test_program_keeps_its_unit_and_spans():
    p = read_program("(UNITS MM)\n(CHANGE X BY 1)\n  (SETQ A 2)", "p.llama")
    assert p.unit == "MM" and len(p.forms) == 2
    assert (p.forms[1].span.file, p.forms[1].span.line, p.forms[1].span.column) == ("p.llama", 3, 3)
    assert read_program("(CHANGE X BY 1)").unit == "INCH"


def test_spans_are_kept_on_nested_statements():
    p = read_program("(DEFUN F ()\n  (COND ((CONTACT? X 0 1)\n         (ERROR \"x\"))))")
    err = p.forms[0].body[0].clauses[0].body[0]
    assert isinstance(err, T.Error) and (err.span.line, err.span.column) == (3, 10)


def test_read_expression_reads_one_form_not_at_top_level():
    assert read_expression("(+ 1 2)") == T.Call("+", (T.Num(1), T.Num(2)))
    with pytest.raises(LlamaSyntaxError, match="only at the top level"):
        read_expression("(DEFUN F () 1)")


# --- malformed -> error at line:column -----------------------------------------------------

BAD = [
    ("(CHANGE Q BY 1)", 1, 9, "expected an axis"),
    ("(CHANGE X TO 1)", 1, 11, "expected BY after CHANGE X, found TO"),
    ("(MOVE X BY 1)", 1, 9, "expected TO after MOVE X, found BY"),
    ("(CHANGE X BY)", 1, 11, "expected an amount after BY"),
    ("(CHANGE X)", 1, 1, "expected BY and an amount"),
    ("(CHANGE X WHILE (XFORCE < 1))", 1, 1, "expected BY and an amount"),
    ("(CHANGE X BY 1 WHILE)", 1, 16, "expected a force condition after WHILE"),
    ("(CHANGE X BY 1 WHILE (XFORCE ~ 1))", 1, 30, "expected a comparison"),
    ("(CHANGE X BY 1 WHILE (FORCE < 1))", 1, 23, "expected a force"),
    ("(CHANGE X BY 1 WHILE 3)", 1, 22, "expected a force test"),
    ("(CHANGE X BY 1 FOO)", 1, 16, "expected BY, WHILE or WITH"),
    ("(SIMULT)", 1, 1, "at least one motion"),
    ("(SIMULT (CHANGE X BY 1) (SETQ A 1))", 1, 25, "expected a single axis motion"),
    ("(SIMULT (CHANGE R BY 1) (MOVE RZ TO 0))", 1, 25, "each axis once"),
    ("(SETQ A)", 1, 1, "expected (SETQ name value)"),
    ("(SETQ 1 2)", 1, 7, "expected a variable name"),
    ("(SETQ T 2)", 1, 7, "cannot be bound"),
    ("(DEFUN F (A A) 1)", 1, 13, "distinct parameter names"),
    ("(DEFUN CHANGE () 1)", 1, 8, "which LLAMA defines"),
    ("(DEFUN F 1)", 1, 10, "parameter list"),
    ("(COND ((DEFUN F () 1)))", 1, 8, "only at the top level"),
    ("(COND (T 1) ())", 1, 13, "expected a COND clause"),
    ("(GO L)", 1, 1, "expected GO inside a PROG"),
    ("(PROG () A (GO B))", 1, 16, "expected a tag of the enclosing PROG (A), found B"),
    ("(PROG () A A)", 1, 12, "distinct tags"),
    ("(RETURN 1)", 1, 1, "expected RETURN inside a PROG"),
    ("(PROG () (DEFUN F () (RETURN 1)))", 1, 10, "only at the top level"),
    ("(PROG (1) 1)", 1, 8, "expected a PROG variable name"),
    ("(CONTACT? X 0)", 1, 1, "expected (CONTACT? axis min max)"),
    ("(CONTACT? XX 0 1)", 1, 11, "expected an axis"),
    ("(GETHF ZZPOS)", 1, 8, "expected a reading"),
    ("(ERROR 1 2)", 1, 1, "expected (ERROR [message])"),
    ("(INCH 1 2)", 1, 1, "expected (INCH value)"),
    ("(INCH (1 2))", 1, 7, "expected three components"),
    ("(/ 1)", 1, 1, "expected 2 arguments to /"),
    ("(NOT 1 2)", 1, 1, "expected 1 argument to NOT"),
    ("(REFF A B)", 1, 1, "expected 3 arguments to REFF"),
    ("((F) 1)", 1, 2, "expected a function name or a special form"),
    ("(T 1)", 1, 2, "the constant T"),
    ("CHANGE", 1, 1, "special form name CHANGE alone"),
    ("(CHANGE X BY 1)\n(UNITS MM)", 2, 1, "only as the first form"),
    ("(UNITS FEET)", 1, 1, "expected (UNITS INCH|MM|M)"),
    ("[A B]", 1, 1, "feature paths"),
    ("OBJ1:", 1, 1, "keywords"),
    ("(SETQ A 1", 1, 1, "expected ')' to close this '('"),
    ("(SETQ A 1))", 1, 11, "unmatched ')'"),
    ("\n\n   (CHANGE X BY 1 WHILE (XFORCE < 1) WHILE (XFORCE < 2))", 3, 38, "expected BY, WHILE or WITH"),
    # Tokens that look like numbers but are not are malformed numbers, not unbound variables.
    ("(UNITS INCH)\n(CHANGE X BY 1.2.3)", 2, 14, "expected a number, found 1.2.3"),
    ("(CHANGE X BY 1e5e5)", 1, 14, "expected a number, found 1E5E5"),
    ("(CHANGE X BY -.5.)", 1, 14, "expected a number, found -.5."),
    ("(CHANGE X BY 2.5E)", 1, 14, "expected a number, found 2.5E"),
    ("(SETQ A 1/2)", 1, 9, "expected a number, found 1/2; write (/ 1 2) for a ratio"),
    ("(CHANGE Z BY -1 WHILE (ZFORCE < 1..5))", 1, 33, "expected a number, found 1..5"),
    ("(PROG () 1.2.3 (SETQ A 1))", 1, 10, "expected a number, found 1.2.3"),
    ("(DEFUN F (1.2.3) 1)", 1, 11, "expected a parameter name, found 1.2.3, which is neither a name nor a number"),
]


@pytest.mark.parametrize("text, line, column, message", BAD, ids=[b[0][:40] for b in BAD])
def test_malformed_programs_raise_at_the_exact_position(text, line, column, message):
    with pytest.raises(LlamaSyntaxError) as info:
        read_program(text, "bad.llama")
    e = info.value
    assert isinstance(e, LamaUserError)
    assert message in e.message
    assert (e.span.file, e.span.line, e.span.column) == ("bad.llama", line, column), e.render()
    assert e.render().startswith(f"bad.llama:{line}:{column}: ")


# --- issue 10: WITH takes any boolean combination of force tests, REFF plain triples ----------------

WITH_GOOD = [
    ("(CHANGE X BY 1 WITH (OR (YFORCE = 0) (ZFORCE < 1)))",
     T.Motion("CHANGE", "X", T.Num(1), "WITH",
              T.ForceOr((T.ForceTest("YFORCE", "=", T.Num(0)), T.ForceTest("ZFORCE", "<", T.Num(1)))))),
    ("(CHANGE X WITH (AND (XFORCE > 3) (YFORCE = 0)))",
     T.Motion("CHANGE", "X", None, "WITH",
              T.ForceAnd((T.ForceTest("XFORCE", ">", T.Num(3)), T.ForceTest("YFORCE", "=", T.Num(0)))))),
    ("(CHANGE X BY 1 WITH (NOT (AND (YFORCE > 0.5) (YFORCE < 2))))",
     T.Motion("CHANGE", "X", T.Num(1), "WITH",
              T.ForceNot(T.ForceAnd((T.ForceTest("YFORCE", ">", T.Num(0.5)), T.ForceTest("YFORCE", "<", T.Num(2))))))),
]


@pytest.mark.parametrize("text, tree", WITH_GOOD, ids=[g[0][:40] for g in WITH_GOOD])
def test_with_reads_any_boolean_combination_of_force_tests(text, tree):
    assert one(text) == tree


WITH_BAD = [
    ("(CHANGE X BY 1 WITH (NOT (YFORCE = 0)))", 1, 26, "names no force to reach"),
    ("(CHANGE X BY 1 WITH (OR (ZFORCE > 1) (NOT (AND (XFORCE < 1) (YFORCE = 0)))))", 1, 61, "names no force to reach"),
    ("(CHANGE X WITH (XFORCE < 3))", 1, 1, "expected BY and an amount"),
    ("(CHANGE X WITH (OR (XFORCE = 3) (YFORCE = 0)))", 1, 1, "expected BY and an amount"),
]


@pytest.mark.parametrize("text, line, column, message", WITH_BAD, ids=[b[0][:40] for b in WITH_BAD])
def test_with_refuses_what_no_motion_can_make_true_at_its_position(text, line, column, message):
    test_malformed_programs_raise_at_the_exact_position(text, line, column, message)


def test_a_list_of_three_that_is_not_a_call_is_a_plain_triple():
    assert one("(1 2 3)") == T.Triple((T.Num(1), T.Num(2), T.Num(3)))
    reff = one("(REFF (0.5 0 0.5) ((* 2 PI/4) 0 0) TABLE)")
    assert reff == T.Call("REFF", (T.Triple((T.Num(0.5), T.Num(0), T.Num(0.5))),
                                   T.Triple((T.Call("*", (T.Num(2), T.Num(math.pi / 4))), T.Num(0), T.Num(0))),
                                   T.Var("TABLE")))
    test_malformed_programs_raise_at_the_exact_position("(1 2)", 1, 2, "or a triple (x y z)")
