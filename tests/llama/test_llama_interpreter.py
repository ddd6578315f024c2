"""The LLAMA interpreter: LISP semantics, errors, bounds, and the commands it sends."""

import math

import pytest

from lama.errors import LamaUserError
from lama.llama import (
    LimitExceeded,
    LlamaRuntimeError,
    LlamaSyntaxError,
    ProgramError,
    RunOptions,
    check_program,
    read_program,
    run_program,
)
from lama.llama.interpreter import DEFAULT_EMERGENCY_STOP
from lama.llama.values import Quantity, Reff
from lama.llama import tree as T
from lama.sim.protocol import AllOf, AnyOf, ForceTest, NoneOf, Termination
from lama.units import Dimension

from .fakes import LITTLE_ROBOT, ScriptedBackend, contact

INCH = 0.0254
OUNCE = 0.27801385095378


def run(text, backend=None, **options):
    backend = backend or ScriptedBackend()
    return run_program(read_program(text, "t.llama"), backend, RunOptions(**options)), backend


def value(text, **kw):
    return run(text, **kw)[0].value


# --- LISP -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, expected",
    [
        ("(SETQ A 2) (SETQ B (* A 3)) (+ A B)", 8),
        ("(- 10 1 2)", 7),
        ("(- 4)", -4),
        ("(/ 6 3)", 2),
        ("(/ 1 4)", 0.25),
        ("(* 1.5 2)", 3.0),
        ("(+ PI/2 PI/2)", math.pi),
        ("(< 1 2)", True),
        ("(>= 2 3)", False),
        ("(<= 2 2)", True),
        ("(= 2 2.0)", True),
        ('(= "A" "A")', True),
        ("(NOT NIL)", True),
        ("(NOT 0)", False),  # only NIL is false
        ("(AND 1 2)", 2),
        ("(AND)", True),
        ("(OR NIL 3 (ERROR \"never\"))", 3),
        ("(AND 1 NIL (ERROR))", False),
        ("(OR)", False),
        ("(COND (NIL 1) ((< 2 1) 2) (T 3 4))", 4),
        ("(COND ((+ 1 2)))", 3),
        ("(COND (NIL 1))", False),
        ("()", False),
    ],
)
def test_lisp_forms_evaluate_to_their_values(text, expected):
    v = value(text)
    assert v == expected and type(v) is type(expected)


def test_quantities_carry_units_through_arithmetic_and_comparisons():
    assert value("(+ (INCH 1) 1)") == Quantity(2 * INCH, Dimension.LENGTH)
    assert value("(UNITS MM) (+ (INCH 1) 1)") == Quantity(INCH + 0.001, Dimension.LENGTH)
    assert value("(/ (INCH 2) (INCH 1))") == 2.0
    assert value("(* 2 (OUNCE 1))") == Quantity(2 * OUNCE, Dimension.FORCE)
    assert value("(- (DEGREE 180))") == Quantity(-math.pi, Dimension.ANGLE)
    assert value("(< (INCH 1) 2)") is True
    assert value("(> (DEGREE 90) 1)") is True  # 1 radian < pi/2


# Values the text does not fix (a function's parameter: its value comes from the run) fail as
# the program runs (exit 1), at the sub-form that holds them.
@pytest.mark.parametrize(
    "text, line, column, message",
    [
        ("(DEFUN F (A) (+ (INCH 1) A))\n  (F (DEGREE 1))", 1, 14, "expected terms of one dimension for +, found angle and length"),
        ("(DEFUN F (A) (/ 1 A)) (F 0)", 1, 14, "expected a divisor other than 0"),
        ("(DEFUN F (A) (* (INCH 1) A)) (F (INCH 1))", 1, 14, "at most one factor with a unit"),
        ('(DEFUN F (A) (+ 1 A)) (F "A")', 1, 14, "expected numbers or quantities for +, found the string 'A'"),
        ("(F) (DEFUN F () B) (SETQ B 1)", 1, 17, "expected B to have a value"),
        ("(DEFUN F (A) (CHANGE X BY A)) (F (DEGREE 1))", 1, 27,
         "expected a length for the amount of CHANGE X, found an angle (0.0174533 rad)"),
        ("(DEFUN F (A) (CHANGE X BY 1 WHILE (XFORCE < A)))\n(F (INCH 1))", 1, 45,
         "expected a force for the threshold of XFORCE, found a length (1 in)"),
        ("(UNITS MM) (DEFUN F (A) (CHANGE X BY 1 WHILE (XFORCE < A))) (F (INCH 1))", 1, 56,
         "expected a force for the threshold of XFORCE, found a length (25.4 mm)"),
        ("(DEFUN F (A) (CHANGE X BY 1 WITH (YFORCE < A))) (F -1)", 1, 44,
         "expected a bound of at least 0 for (YFORCE < ...) to comply within, found -1 N"),
        ("(DEFUN F (A) (INCH A)) (F (INCH 1))", 1, 20, "expected a plain number inside (INCH ...), found a length (1 in)"),
        ("(ATTACH TABLE ARM)", 1, 1, "expected a reff made by REFF"),
        ("(DEFUN F (A) (SETQ LOCAL-REFF A)) (F 3) (CHANGE X BY 0.1)", 1, 41, "expected LOCAL-REFF to be a reff"),
    ],
)
def test_runtime_faults_are_located_runtime_errors(text, line, column, message):
    with pytest.raises(LlamaRuntimeError) as info:
        run(text)
    e = info.value
    assert not isinstance(e, LamaUserError)  # exit 1, not 2
    assert message in e.message
    assert (e.span.line, e.span.column) == (line, column), e.render()
    assert e.render().startswith(f"t.llama:{line}:{column}: ")


# The same faults where the text fixes the values are refused before anything moves (exit 2), at the
# sub-form, in the program's unit.
@pytest.mark.parametrize(
    "text, line, column, message",
    [
        ("(SETQ A 1)\n  (+ (INCH 1) (DEGREE 1))", 2, 3, "expected terms of one dimension for +, found angle and length"),
        ("(/ 1 0)", 1, 1, "expected a divisor other than 0"),
        ("(/ (GETHF ZPOS) 0)", 1, 1, "expected a divisor other than 0"),
        ("(* (INCH 1) (INCH 1))", 1, 1, "at most one factor with a unit"),
        ("(* (INCH 1) (GETHF XPOS) A) (SETQ A 2)", 1, 1, "at most one factor with a unit"),
        ('(+ 1 "A")', 1, 1, "expected numbers or quantities for +, found the string 'A'"),
        ("(CHANGE X BY (DEGREE 1))", 1, 14, "expected a length for the amount of CHANGE X, found an angle (0.0174533 rad)"),
        ("(CHANGE R BY (GETHF ZPOS))", 1, 14, "expected an angle for the amount of CHANGE R, found a length"),
        ("(CHANGE X BY 1 WHILE (XFORCE < (INCH 1)))", 1, 32, "expected a force for the threshold of XFORCE, found a length (1 in)"),
        ("(UNITS MM)\n(CHANGE X BY 1 WHILE (XFORCE < (INCH 1)))", 2, 32,
         "expected a force for the threshold of XFORCE, found a length (25.4 mm)"),
        ("(CHANGE X BY 1 WHILE (XFORCE < (+ 1 (GETHF ZPOS))))", 1, 32,
         "expected a force for the threshold of XFORCE, found a length"),
        ("(SETQ LIMIT (INCH 1))\n(SETQ LIMIT (MM 2))\n(CHANGE X BY 1 WHILE (XFORCE < LIMIT))", 3, 32,
         "expected a force for the threshold of XFORCE, found a length"),
        ("(SETQ LIMIT (NEWTON 1))\n(CHANGE X BY 1 WHILE (XFORCE < (INCH LIMIT)))", 2, 38,
         "expected a plain number inside (INCH ...), found a force (1 N)"),
        ("(CONTACT? X 0 (DEGREE 3))", 1, 15, "expected a length for the maximum of CONTACT?, found an angle"),
        ("(SETQ LOCAL-REFF 3) (CHANGE X BY 0.1)", 1, 18, "expected LOCAL-REFF to be a reff, found the number 3"),
        ("(SETQ EMERGENCY-STOP (INCH 3))", 1, 22, "expected a force for EMERGENCY-STOP, found a length (3 in)"),
        ("(SETQ EMERGENCY-STOP 0)", 1, 22, "expected a positive EMERGENCY-STOP"),
    ],
)
def test_faults_the_text_fixes_are_refused_before_anything_moves(text, line, column, message):
    b = ScriptedBackend()
    with pytest.raises(LlamaSyntaxError) as info:
        run(text, b)
    e = info.value
    assert message in e.message, e.render()
    assert (e.span.line, e.span.column) == (line, column), e.render()
    assert e.render().startswith(f"t.llama:{line}:{column}: ")
    assert b.commands == []


def test_values_a_run_decides_are_left_to_the_run():
    # A parameter, a PROG variable and a SETQ that disagree in kind are not known before the run.
    run("(DEFUN F (A) (CHANGE X BY 1 WHILE (XFORCE < A))) (F 2)")
    run("(SETQ A (NEWTON 1)) (SETQ A (INCH 1)) (SETQ A (NEWTON 2)) (CHANGE X BY 1 WHILE (XFORCE < A))")
    run("(PROG (A) (SETQ A 2) (CHANGE X BY 1 WHILE (XFORCE < A)))")
    run("(SETQ A 1) (SETQ A (+ A 1)) (CHANGE X BY 1 WHILE (XFORCE < A))")  # A reads itself
    # A variable set twice to forces is a force: its tests are checked as forces.
    run("(SETQ F1 (NEWTON 1)) (SETQ F1 (OUNCE 2)) (CHANGE X BY 1 WHILE (XFORCE < F1))")


def test_defun_with_arguments_recursion_and_calls_before_the_definition():
    text = """
    (FACT 10)
    (DEFUN FACT (N) (COND ((< N 2) 1) (T (* N (FACT (- N 1))))))
    (DEFUN ADD3 (A B C) (+ A (+ B C)))
    (SETQ R (LIST2 (FACT 5) (ADD3 1 2 3)))
    (DEFUN LIST2 (A B) (+ (* 1000 A) B))
    R
    """
    assert value(text) == 120006
    assert value("(DEFUN FACT (N) (COND ((< N 2) 1) (T (* N (FACT (- N 1)))))) (FACT 10)") == 3628800


def test_variables_are_dynamically_scoped_and_setq_assigns_the_innermost_binding():
    assert value("(DEFUN G () A) (DEFUN F (A) (G)) (F 5)") == 5
    assert value("(SETQ A 1) (DEFUN F (A) (SETQ A 2) A) (F 0)") == 2
    assert value("(SETQ A 1) (DEFUN F (A) (SETQ A 2) A) (F 0) A") == 1
    assert value("(DEFUN F () (SETQ NEW 7)) (F) NEW") == 7


def test_prog_loops_with_go_and_returns_with_return():
    total = """
    (PROG (I SUM)
      (SETQ I 0) (SETQ SUM 0)
      LOOP
      (COND ((> I 9) (RETURN SUM)))
      (SETQ I (+ I 1))
      (SETQ SUM (+ SUM I))
      (GO LOOP))
    """
    assert value(total) == 55
    assert value("(PROG (A) (SETQ A 1))") is False  # falling off the end
    assert value("(PROG (A) (RETURN A))") is False  # PROG variables start as NIL
    assert value("(SETQ A 5) (PROG (A) (SETQ A 1)) A") == 5  # PROG variables are its own
    nested = "(PROG () (SETQ X (PROG () (RETURN 1))) (RETURN (+ X 1)))"
    assert value(nested) == 2
    skip = "(PROG () (GO END) (ERROR \"skipped\") END (RETURN 9))"
    assert value(skip) == 9


def test_error_stops_the_program_with_its_message_and_position():
    backend = ScriptedBackend()
    text = '(CHANGE X BY 0.1)\n(SETQ A 1)\n  (COND ((= A 1) (ERROR "the pin missed the hole")))\n(CHANGE X BY 0.2)'
    with pytest.raises(ProgramError) as info:
        run(text, backend)
    e = info.value
    assert e.reason == "the pin missed the hole"
    assert "ERROR: the pin missed the hole" in e.render()
    assert (e.span.line, e.span.column) == (3, 18)
    assert len(e.trace) == 1 and len(backend.commands) == 1  # the motion after never ran
    assert not isinstance(e, LamaUserError)
    with pytest.raises(ProgramError, match="ERROR called"):
        run("(ERROR)")
    with pytest.raises(ProgramError, match="the number 3"):
        run("(ERROR (+ 1 2))")


@pytest.mark.parametrize("unit, text, reason", [
    ("INCH", "(ERROR (INCH 0.8))", "a length (0.8 in)"),
    ("INCH", "(ERROR (MM 20.32))", "a length (0.8 in)"),
    ("MM", "(ERROR (INCH 0.8))", "a length (20.32 mm)"),
    ("M", "(ERROR (INCH 0.8))", "a length (0.02032 m)"),
    ("INCH", "(ERROR (DEGREE 180))", "an angle (3.14159 rad)"),
    ("MM", "(ERROR (OUNCE 4))", "a force (1.11206 N)"),
    ("INCH", "(ERROR (GETHF ZPOS))", "a length (1.5 in)"),
])
def test_error_of_a_quantity_speaks_the_programs_unit(unit, text, reason):
    b = ScriptedBackend()
    b.q["Z"] = 1.5 * INCH
    with pytest.raises(ProgramError) as info:
        run(f"(UNITS {unit})\n{text}", b)
    assert info.value.reason == reason
    assert info.value.render().startswith(f"t.llama:2:1: ERROR: {reason}")


def test_the_step_bound_stops_an_infinite_loop_naming_the_statement():
    text = "(SETQ A 1)\n(PROG ()\n  LOOP\n  (SETQ A (+ A 1))\n  (GO LOOP))"
    with pytest.raises(LimitExceeded) as info:
        run(text, max_steps=1000)
    e = info.value
    assert e.limit == "steps" and e.steps == 1001
    assert "stopped after 1000 steps" in e.message
    assert (e.span.line, e.span.column) in {(4, 3), (4, 11), (5, 3)}
    assert e.render().startswith(f"t.llama:{e.span.line}:{e.span.column}: ")
    assert not isinstance(e, LamaUserError)
    # The bound counts compound forms: a program well inside it finishes.
    finite = "(SETQ I 0) (PROG () L (SETQ I (+ I 1)) (COND ((< I 10) (GO L))))"
    assert run(finite, max_steps=1000)[0].steps < 1000


def test_the_depth_bound_stops_infinite_recursion():
    with pytest.raises(LimitExceeded) as info:
        run("(DEFUN F (N) (F (+ N 1)))\n(F 0)", max_depth=50)
    assert info.value.limit == "depth" and info.value.span.line == 1


def test_the_time_bound_stops_a_program_that_moves_forever():
    text = "(PROG ()\n L (CHANGE X BY 0.01)\n   (CHANGE X BY -0.01)\n   (GO L))"
    with pytest.raises(LimitExceeded) as info:
        run(text, ScriptedBackend(duration=1.0), max_time=10.5)
    e = info.value
    assert e.limit == "time" and len(e.trace) == 11 and e.time == 11.0
    assert (e.span.line, e.span.column) == (2, 4)  # the eleventh motion is a CHANGE X BY 0.01


# --- motions as commands ------------------------------------------------------------------------


def test_a_guarded_motion_becomes_one_command_with_its_guard_and_the_emergency_stop():
    result, b = run("(SETQ DETECT-CONTACT (OUNCE 4))\n(CHANGE X BY 0.35 WHILE (XFORCE < DETECT-CONTACT))")
    (cmd,) = b.commands
    (m,) = cmd.motions
    assert m.axis == "X" and m.displacement == pytest.approx(0.35 * INCH, rel=1e-15)
    assert m.guard == ForceTest("XFORCE", "<", 4 * OUNCE)
    assert cmd.emergency_stop == DEFAULT_EMERGENCY_STOP
    assert result.trace[0].text == "(CHANGE X BY 0.35 WHILE (XFORCE < DETECT-CONTACT))"


def test_every_motion_gets_the_emergency_stop_bound():
    _, b = run("(CHANGE Z BY -1)\n(SETQ EMERGENCY-STOP (OUNCE 10))\n(CHANGE Z BY 1)")
    assert [c.emergency_stop for c in b.commands] == [DEFAULT_EMERGENCY_STOP, pytest.approx(10 * OUNCE)]
    assert all(m.guard is None for c in b.commands for m in c.motions)
    with pytest.raises(LlamaRuntimeError, match="positive EMERGENCY-STOP"):
        run("(DEFUN SET-STOP (E) (SETQ EMERGENCY-STOP E)) (SET-STOP 0) (CHANGE Z BY 1)")


def test_with_makes_other_axes_comply_and_the_moving_axis_push():
    _, b = run("(CHANGE X BY 0.2 WITH (AND (YFORCE = 0.) (ZFORCE = 0.)))\n(CHANGE X WITH (XFORCE = (NEWTON -2)))")
    first, second = b.commands
    assert dict(first.comply) == {"Y": 0.0, "Z": 0.0} and first.motions[0].push is None
    (m,) = second.motions
    assert m.displacement is None and m.direction == -1 and m.push == 2.0 and not second.comply

def test_an_axis_that_moves_and_complies_is_refused_at_its_test():
    text = "(UNITS INCH)\n(SIMULT (CHANGE X BY 1 WITH (YFORCE = 0)) (CHANGE Y BY 1))"
    b = ScriptedBackend()
    with pytest.raises(LlamaSyntaxError, match="found Y asked to do both") as info:  # before anything moves
        run(text, b)
    assert (info.value.span.line, info.value.span.column) == (2, 29) and b.commands == []
    # The interpreter's own refusal (unchecked: under a LOCAL-REFF too) points at the same test.
    with pytest.raises(LlamaRuntimeError, match="found Y asked to do both") as info:
        run(text, check=False)
    assert (info.value.span.line, info.value.span.column) == (2, 29)


def test_units_angles_move_and_simult():
    b = ScriptedBackend()
    b.q["X"] = 0.01
    run("(UNITS MM)\n(CHANGE Z BY 2)\n(CHANGE R BY (DEGREE 90))\n(CHANGE R BY 0.5)\n(MOVE X TO (INCH 1))", b)
    z, r1, r2, x = b.commands
    assert z.motions[0].displacement == pytest.approx(0.002)
    assert r1.motions[0].displacement == pytest.approx(math.pi / 2) and r2.motions[0].displacement == 0.5
    assert x.motions[0].displacement == pytest.approx(INCH - 0.01)
    _, b = run("(SIMULT (CHANGE X BY 1) (MOVE G TO 0 WHILE (GFORCE < 5)))")
    (cmd,) = b.commands
    assert cmd.axes == ("X", "G") and cmd.motions[1].guard == ForceTest("GFORCE", "<", 5.0)


def test_contact_tests_the_last_motions_termination_and_displacement():
    script = [contact("X", 0.1 * INCH), contact("Y", -0.1 * INCH, termination=Termination.TIME)]
    text = """
    (SETQ BEFORE (CONTACT? X -1 1))
    (CHANGE X BY 0.35)
    (SETQ IN (CONTACT? X 0.0 0.35))
    (SETQ OUT (CONTACT? X 0.2 0.35))
    (SETQ UNMOVED (CONTACT? Z 0 0.1))
    (CHANGE Y BY -0.3)
    (SETQ REVERSED (CONTACT? Y 0.0 -0.3))
    (CHANGE Z BY 0.1)
    (SETQ AFTER-POSITION (CONTACT? Z -1 1))
    (AND (NOT BEFORE) IN (NOT OUT) UNMOVED REVERSED (NOT AFTER-POSITION))
    """
    assert value(text, backend=ScriptedBackend(script=script)) is True


def test_gethf_reads_positions_and_forces_as_quantities():
    text = "(CHANGE Z BY -1)\n(SETQ Z1 (GETHF ZPOS))\n(SETQ F (GETHF ZFORCE))\n(SETQ G (GETHF GPOS))\n(+ Z1 0)"
    result, b = run(text, ScriptedBackend(script=[contact("Z", -0.5 * INCH, force=-1.5)]))
    assert result.value == Quantity(-0.5 * INCH, Dimension.LENGTH)
    assert value("(GETHF RPOS)") == Quantity(0.0, Dimension.ANGLE)


def test_local_reff_maps_axes_positions_and_rejects_what_the_arm_lacks():
    text = """
    (SETQ LOCAL-REFF (REFF (INCH (1 0 0)) (DEGREE (0 0 90)) TABLE))
    (CHANGE X BY 0.5)
    (CHANGE Y BY 0.25)
    (SETQ P (GETHF YPOS))
    """
    result, b = run(text)
    x, y = b.commands
    assert x.motions[0].axis == "Y" and x.motions[0].displacement == pytest.approx(0.5 * INCH)
    assert y.motions[0].axis == "X" and y.motions[0].displacement == pytest.approx(-0.25 * INCH)
    # The hand is at table (-0.25, 0.5) in; in the reff at (1, 0) turned 90 degrees that is local y = 1.25 in.
    assert result.trace[1].displacements == {"Y": pytest.approx(0.25 * INCH)}
    assert value(text + " P") == Quantity(pytest.approx(1.25 * INCH), Dimension.LENGTH)
    # A reff turned about y makes the local RZ the arm's RX, which it lacks: nothing moves.
    tilted = "(SETQ LOCAL-REFF (REFF (INCH (0 0 0)) (DEGREE (0 90 0)) TABLE))\n(CHANGE X BY 1)\n(CHANGE RZ BY 0.1)"
    b = ScriptedBackend()
    with pytest.raises(LlamaRuntimeError, match=r"found RX \(R in LOCAL-REFF is RX") as info:
        run(tilted, b)
    assert info.value.span.line == 3 and len(b.commands) == 1
    with pytest.raises(LlamaRuntimeError, match="multiples of pi/2"):
        run("(SETQ LOCAL-REFF (REFF (INCH (0 0 0)) (DEGREE (0 0 45)) TABLE)) (CHANGE X BY 1)")


def test_attach_keeps_a_reff_with_the_arm():
    text = """
    (SETQ F1 (REFF (INCH (0 0 0)) (DEGREE (0 0 0)) TABLE))
    (SETQ F2 (REFF (INCH (0 0 0)) (DEGREE (0 0 0)) TABLE))
    (ATTACH F1 ARM)
    (CHANGE X BY 1)
    (SETQ LOCAL-REFF F1) (SETQ A (GETHF XPOS))
    (SETQ LOCAL-REFF F2) (SETQ B (GETHF XPOS))
    (LIST2 A B)
    (DEFUN LIST2 (A B) (AND (= A 0) (= B (INCH 1))))
    """
    assert value(text) is True
    assert isinstance(value("(REFF (DEGREE (0 0 90)) (INCH (1 0 0)) ARM)"), Reff)  # either order
    with pytest.raises(LlamaRuntimeError, match="not to be attached"):
        run("(SETQ F (REFF (INCH (0 0 0)) (DEGREE (0 0 0)) TABLE)) (SETQ G (REFF (INCH (0 0 0)) (DEGREE (0 0 0)) F)) (ATTACH F G)")


def test_a_refused_motion_is_a_runtime_error_at_its_statement():
    b = ScriptedBackend(limit=0.01)
    with pytest.raises(LlamaRuntimeError, match="FAKE-ROBOT refused") as info:
        run("(CHANGE X BY 0.1)\n(CHANGE X BY 1)", b)
    assert info.value.span.line == 2 and len(info.value.trace) == 1


# --- the check before running -----------------------------------------------------------------


@pytest.mark.parametrize(
    "text, line, column, message",
    [
        ("(CHANGE Z BY 1)\n(CHANGE RX BY 0.1 WHILE (RXFORCE < 1))", 2, 1, "found RX in a CHANGE: FAKE-ROBOT has no rotation about x"),
        ("(SIMULT (CHANGE X BY 1) (MOVE RY TO 0))", 1, 25, "found RY in a MOVE"),
        ("(CHANGE X BY 1 WITH (RXFORCE = 0))", 1, 1, "found RX (complying to hold RXFORCE)"),
        ("(COND ((CONTACT? VRX 0 1)))", 1, 8, "found VRX in CONTACT?"),
        ("(GETHF RYPOS)", 1, 1, "found RY read by GETHF RYPOS"),
        ("(FOO 1)", 1, 1, "expected a function (a builtin"),
        ("(DEFUN F (A) A) (F 1 2)", 1, 17, "expected 1 argument to F (A), found 2"),
        ("(DEFUN F () 1)\n(DEFUN F () 2)", 2, 1, "expected one DEFUN of F"),
        ("(SETQ A B)", 1, 9, "found B"),
        ("(SETQ A XFORCE)", 1, 9, "read it with (GETHF XFORCE)"),
    ],
)
def test_the_check_rejects_before_anything_moves(text, line, column, message):
    b = ScriptedBackend()
    with pytest.raises(LlamaSyntaxError) as info:
        run(text, b)
    e = info.value
    assert isinstance(e, LamaUserError)  # exit 2
    assert message in e.message, e.message
    assert (e.span.line, e.span.column) == (line, column)
    assert b.commands == []


def test_the_check_knows_bound_names_and_defers_rotations_under_a_local_reff():
    p = read_program("(SETQ LOCAL-REFF (REFF (INCH (0 0 0)) (DEGREE (0 90 0)) TABLE)) (CHANGE RX BY 0.1)")
    checked = check_program(p, ("X", "Y", "Z", "R"), "LITTLE-ROBOT")
    assert checked.binds_local_reff
    with pytest.raises(LlamaSyntaxError, match="no vise grip"):
        check_program(read_program("(SETQ LOCAL-REFF ARM) (CHANGE VG BY 0.1)"), ("X", "Y", "Z", "R"), "LITTLE-ROBOT")
    with pytest.raises(LlamaSyntaxError, match="found DETECT"):
        check_program(read_program("(DEFUN F (A) (PROG (B) (SETQ B A))) (F DETECT)"))
    assert check_program(read_program("(DEFUN F (A) (PROG (B) (SETQ B A))) (F EMERGENCY-STOP)")).defuns.keys() == {"F"}


def test_a_combined_guard_is_sent_as_one_condition():
    _, b = run("(CHANGE Z BY -1 WHILE (AND (ZFORCE < 1) (OR (XFORCE < 2) (NOT (YFORCE > 3)))))")
    guard = b.commands[0].motions[0].guard
    assert isinstance(guard, AllOf) and len(guard.items) == 2
    assert guard.forces() == ("ZFORCE", "XFORCE", "YFORCE")


# --- WITH: any boolean combination of force tests (appendix 1; docs/semantics.md 3) ----------------


def with_run(text, backend=None):
    backend = backend or ScriptedBackend()
    return run_program(read_program(text, "t.llama"), backend), backend


def test_a_with_or_is_a_stop_condition_and_makes_no_axis_comply():
    _, b = with_run("(CHANGE Z BY -1 WITH (OR (ZFORCE = 5) (XFORCE > 2)))")
    (cmd,) = b.commands
    (m,) = cmd.motions
    assert not cmd.comply and not cmd.comply_range and m.push is None and m.force_driven
    # "=" in a stop condition holds once the force reaches it.
    assert m.guard == NoneOf(AnyOf((ForceTest("ZFORCE", ">=", 5.0), ForceTest("XFORCE", ">", 2.0))))


def test_with_comparisons_on_other_axes_make_them_comply_within_ranges():
    _, b = with_run("(CHANGE X BY 1 WITH (AND (ZFORCE < 2) (YFORCE > (NEWTON -1)) (RFORCE = 0) (AND (VRYFORCE >= 0.5))))",
                    ScriptedBackend(axes=LITTLE_ROBOT))
    (cmd,) = b.commands
    assert dict(cmd.comply) == {"R": 0.0}
    assert dict(cmd.comply_range) == {"Z": (-2.0, 2.0), "Y": (-math.inf, -1.0), "VRY": (0.5, math.inf)}
    assert cmd.motions[0].guard is None and cmd.motions[0].push is None and cmd.motions[0].force_driven
    # Two tests of one axis intersect; in a SIMULT too.
    _, b = with_run("(SIMULT (CHANGE X BY 1 WITH (ZFORCE > 1)) (CHANGE Y BY 1 WITH (ZFORCE < 3)))")
    assert dict(b.commands[0].comply_range) == {"Z": (1.0, 3.0)}
    _, b = with_run("(CHANGE X BY 1 WITH (AND (ZFORCE <= 1) (ZFORCE >= 0.5)))\n(CHANGE X BY 1 WITH (AND (ZFORCE <= 1) (ZFORCE = 0.5)))")
    assert dict(b.commands[0].comply_range) == {"Z": (0.5, 1.0)}
    assert dict(b.commands[1].comply) == {"Z": 0.5} and not b.commands[1].comply_range


def test_with_own_axis_tests_push_to_a_force_or_bound_it():
    _, b = with_run("(CHANGE X BY 1 WITH (XFORCE < 4))\n(CHANGE X BY 1 WITH (AND (XFORCE > 2) (XFORCE < 5) (YFORCE = 0)))")
    bound, both = (c.motions[0] for c in b.commands)
    assert bound.push is None and bound.guard == ForceTest("XFORCE", "<", 4.0)
    assert both.push == 2.0 and both.guard == ForceTest("XFORCE", "<", 5.0) and dict(b.commands[1].comply) == {"Y": 0.0}


def test_not_is_pushed_onto_the_tests():
    # NOT (OR (ZFORCE > 2) (XFORCE < 3)) is (AND (ZFORCE <= 2) (XFORCE >= 3)): Z complies within 2 N, X pushes to 3 N.
    _, b = with_run("(CHANGE X BY 1 WITH (NOT (OR (ZFORCE > 2) (XFORCE < 3))))")
    (cmd,) = b.commands
    assert cmd.motions[0].push == 3.0 and dict(cmd.comply_range) == {"Z": (-2.0, 2.0)}
    _, b = with_run("(CHANGE X BY 1 WITH (NOT (AND (ZFORCE > 2) (XFORCE < 3))))")
    assert b.commands[0].motions[0].guard == NoneOf(AnyOf((ForceTest("ZFORCE", "<=", 2.0), ForceTest("XFORCE", ">=", 3.0))))


@pytest.mark.parametrize(
    "text, column, message",
    [
        ("(CHANGE X BY 1 WITH (AND (ZFORCE = 1) (ZFORCE = 2)))", 39, "expected forces for Z to hold that agree, found 1 N and 2 N"),
        ("(CHANGE X BY 1 WITH (AND (YFORCE > 2) (YFORCE < 1)))", 39,
         "expected forces for Y to hold that agree, found 2..inf N and -1..1 N"),
        ("(SIMULT (CHANGE X BY 1 WITH (YFORCE > 2)) (CHANGE Z BY 1 WITH (YFORCE < 1)))", 63,
         "expected forces for Y to hold that agree, found 2..inf N and -1..1 N"),
        ("(CHANGE X BY 1 WITH (YFORCE > 0))", 31, "expected a force other than 0 for (YFORCE > ...), found 0 N: "
         "its sign is the direction to press in"),
        ("(CHANGE Z BY -1 WITH (AND (ZFORCE = 3) (XFORCE < -1)))", 50,
         "expected a bound of at least 0 for (XFORCE < ...) to comply within, found -1 N"),
        ("(CHANGE X BY 1 WITH (YFORCE < (NEWTON -1)))", 31,
         "expected a bound of at least 0 for (YFORCE < ...) to comply within, found -1 N"),
        ("(CHANGE X BY 1 WITH (XFORCE < -1))", 31, "expected a threshold of at least 0 for (XFORCE < ...), found -1 N"),
        ("(CHANGE X BY 1 WHILE (XFORCE < -1))", 32, "expected a threshold of at least 0 for (XFORCE < ...), found -1 N"),
        ("(CHANGE X BY 1 WITH (OR (XFORCE > -1) (YFORCE = 1)))", 35,
         "expected a threshold of at least 0 for (XFORCE > ...), found -1 N"),
        ("(CHANGE X BY 1 WITH (AND (XFORCE = 3) (XFORCE < 2)))", 39, "expected (XFORCE < ...) above the 3 N X pushes to"),
        ("(CHANGE Z WITH (ZFORCE = 0))", 26, "expected a force other than 0 to push Z to, found 0 N"),
        ("(CHANGE Z WITH (AND (ZFORCE = 2) (ZFORCE > -3)))", 34, "expected the forces Z pushes to to share a sign"),
        ("(CHANGE R BY 1 WITH (RFORCE < (INCH 1)))", 31, "expected a torque for the threshold of RFORCE, found a length (1 in)"),
        ("(CHANGE Z BY -0.3 WHILE (ZFORCE < (INCH 2)))", 35, "expected a force for the threshold of ZFORCE, found a length (2 in)"),
    ],
)
def test_force_option_faults_are_located_at_their_sub_forms(text, column, message):
    text = "(UNITS INCH)\n" + text
    b = ScriptedBackend()
    with pytest.raises(LlamaSyntaxError) as info:  # the text fixes them: refused before anything moves (exit 2)
        with_run(text, b)
    assert message in info.value.message, info.value.render()
    assert (info.value.span.line, info.value.span.column) == (2, column), info.value.render()
    assert b.commands == []
    with pytest.raises(LlamaRuntimeError) as info:  # the interpreter's own refusal says the same
        run(text, check=False)
    assert message in info.value.message, info.value.render()
    assert (info.value.span.line, info.value.span.column) == (2, column)


def test_a_with_not_of_an_equality_is_refused_before_anything_moves():
    b = ScriptedBackend()
    text = "(CHANGE X BY 0.1)\n(CHANGE X BY 1 WITH (OR (ZFORCE > 1) (NOT (YFORCE = 0))))"
    with pytest.raises(LlamaSyntaxError, match="names no force to reach") as info:  # by the reader or the check
        run_program(read_program(text, "t.llama"), b)
    assert (info.value.span.line, info.value.span.column) == (2, 43) and b.commands == []


# --- torques (docs/semantics.md 9) ---------------------------------------------------------------------


def test_torque_thresholds_are_torques_and_a_force_stands_at_the_one_inch_lever():
    _, b = run("(SETQ DETECT-CONTACT (OUNCE 4))\n"
               "(CHANGE R BY 0.1 WHILE (RFORCE < DETECT-CONTACT))\n(CHANGE R BY 0.1 WHILE (RFORCE < 0.05))\n"
               "(CHANGE R BY 0.1 WHILE (RFORCE < (OUNCE-INCH 2)))\n(UNITS-NOTE)\n(DEFUN UNITS-NOTE () T)")
    thresholds = [c.motions[0].guard.threshold for c in b.commands]
    assert thresholds == [pytest.approx(4 * OUNCE * INCH), 0.05, pytest.approx(2 * OUNCE * INCH)]
    # A plain torque is N m whatever the program's unit.
    _, b = run("(UNITS MM)\n(CHANGE R BY 0.1 WHILE (RFORCE < 0.05))")
    assert b.commands[0].motions[0].guard.threshold == 0.05
    # The emergency stop bounds the torques at the same lever.
    assert b.commands[0].emergency_torque == pytest.approx(DEFAULT_EMERGENCY_STOP * INCH)


def test_gethf_reads_torques_as_torques_and_arithmetic_keeps_them_apart():
    from lama.sim.protocol import Forces, MotionResult

    script = [MotionResult(Termination.FORCE, {"R": 0.01}, Forces(rz=0.03, x=1.0), 1.0)]
    result, _ = run("(CHANGE R BY 0.1 WHILE (RFORCE < 0.02))\n(GETHF RFORCE)", ScriptedBackend(script=script))
    assert result.value == Quantity(0.03, Dimension.TORQUE)
    assert value("(* (NEWTON 2) (INCH 1))") == Quantity(pytest.approx(2 * INCH), Dimension.TORQUE)
    assert value("(/ (NEWTON-METRE 1) (INCH 1))") == Quantity(pytest.approx(1 / INCH), Dimension.FORCE)
    assert value("(< (NEWTON-MM 10) 0.02)") is True  # 0.01 N m
    with pytest.raises(LlamaSyntaxError, match="one dimension for <, found force and torque"):
        run("(< (NEWTON 1) (NEWTON-METRE 1))")
    with pytest.raises(LlamaRuntimeError, match="one dimension for <, found force and torque"):
        run("(DEFUN F (A) (< (NEWTON 1) A)) (F (NEWTON-METRE 1))")


# --- REFF (appendix 1; docs/semantics.md 9) ------------------------------------------------------------


def _reff_program(first, second, unit="INCH"):
    """(SETQ LOCAL-REFF (REFF first second TABLE)) (CHANGE X BY 0.5) (GETHF XPOS), as a tree."""
    reff = T.Call("REFF", (first, second, T.Var("TABLE")))
    forms = (T.SetQ("LOCAL-REFF", reff), T.Motion("CHANGE", "X", T.Num(0.5), None, None), T.GetHF("YPOS"))
    return T.Program(unit, forms)


def _triple(*xs):
    return T.Triple(tuple(T.Num(x) for x in xs))


@pytest.mark.parametrize(
    "first, second",
    [
        (_triple(1, 0, 0), _triple(0, 0, math.pi / 2)),  # plain: the displacement, then the angles
        (T.QuantityVector("INCH", (T.Num(1), T.Num(0), T.Num(0))), _triple(0, 0, math.pi / 2)),
        (T.QuantityVector("DEGREE", (T.Num(0), T.Num(0), T.Num(90))), _triple(1, 0, 0)),  # angles first
        (_triple(1, 0, 0), T.QuantityVector("DEGREE", (T.Num(0), T.Num(0), T.Num(90)))),
    ],
)
def test_reff_takes_plain_triples(first, second):
    b = ScriptedBackend()
    result = run_program(_reff_program(first, second), b)
    (cmd,) = b.commands
    # The reff at (1, 0, 0) in turned 90 degrees about z: its x is the table's y.
    assert cmd.motions[0].axis == "Y" and cmd.motions[0].displacement == pytest.approx(0.5 * INCH)
    assert result.value.si == pytest.approx(1.0 * INCH)  # the hand at table (0, 0.5): local y = +1 in


def test_reff_plain_triples_take_the_programs_unit_and_refuse_two_of_a_kind():
    b = ScriptedBackend()
    run_program(_reff_program(_triple(25.4, 0, 0), _triple(0, 0, math.pi / 2), unit="MM"), b)
    assert b.commands[0].motions[0].axis == "Y"
    two = _reff_program(T.QuantityVector("INCH", (T.Num(1), T.Num(0), T.Num(0))), T.QuantityVector("MM", (T.Num(1), T.Num(0), T.Num(0))))
    with pytest.raises(LlamaRuntimeError, match="found two length triples"):
        run_program(two, ScriptedBackend())
    forces = _reff_program(T.QuantityVector("NEWTON", (T.Num(1), T.Num(0), T.Num(0))), _triple(0, 0, 0))
    with pytest.raises(LlamaRuntimeError, match="found a triple of forces"):
        run_program(forces, ScriptedBackend())
