"""`lama run` on programs whose own text is wrong: exit 2, before anything moves, at the sub-form at
fault, in the program's unit; a value only the run knows stays a run-time error (exit 1) at its
sub-form (LANGUAGE.md 9, docs/semantics.md 3)."""

import pytest

from lama.cli import main
from tests._shared import BLOCK_CELL


@pytest.mark.parametrize("statement, column, message", [
    ("(CHANGE Z BY -1 WHILE (ZFORCE < (INCH 2)))", 33, "expected a force for the threshold of ZFORCE, found a length (2 in)"),
    ("(CHANGE X BY (DEGREES 10))", 14, "expected a length for the amount of CHANGE X, found an angle (0.174533 rad)"),
    ("(CHANGE Z WITH (ZFORCE = 0))", 26, "expected a force other than 0 to push Z to, found 0 N"),
    ("(CHANGE Z BY -1 WITH (AND (ZFORCE = 3) (XFORCE < -1)))", 50,
     "expected a bound of at least 0 for (XFORCE < ...) to comply within, found -1 N"),
    ("(CHANGE X BY 1 WITH (XFORCE < -1))", 31, "expected a threshold of at least 0 for (XFORCE < ...), found -1 N"),
    ("(CHANGE X BY 1 WITH (AND (YFORCE > 2) (YFORCE < 1)))", 39,
     "expected forces for Y to hold that agree, found 2..inf N and -1..1 N"),
    ("(SIMULT (CHANGE X BY 1 WITH (YFORCE = 0)) (CHANGE Y BY 1))", 29, "expected an axis to move or to comply, found Y"),
    ("(CHANGE X BY 1.2.3)", 14, "expected a number, found 1.2.3"),
])
def test_a_program_whose_text_is_wrong_exits_2_at_the_sub_form(tmp_path, capsys, statement, column, message):
    (tmp_path / "cell.lama").write_text(BLOCK_CELL)
    program = tmp_path / "bad.llama"
    program.write_text(f"(UNITS INCH)\n{statement}\n")
    assert main(["run", str(program), "--cell", str(tmp_path / "cell.lama"), "--backend", "kinematic"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{program}:2:{column}: {message}"), err
    assert "Traceback" not in err


def test_a_value_only_the_run_knows_fails_the_run_at_its_sub_form(tmp_path, capsys):
    (tmp_path / "cell.lama").write_text(BLOCK_CELL)
    program = tmp_path / "late.llama"
    program.write_text("(UNITS INCH)\n(DEFUN DOWN (LIMIT) (CHANGE Z BY -1 WHILE (ZFORCE < LIMIT)))\n(DOWN (INCH 2))\n")
    assert main(["run", str(program), "--cell", str(tmp_path / "cell.lama"), "--backend", "kinematic"]) == 1
    out = capsys.readouterr().out
    assert f"{program}:2:53: expected a force for the threshold of ZFORCE, found a length (2 in)" in out, out


def test_an_error_of_a_length_speaks_the_programs_unit(tmp_path, capsys):
    (tmp_path / "cell.lama").write_text(BLOCK_CELL)
    program = tmp_path / "error.llama"
    program.write_text("(UNITS MM)\n(ERROR (GETHF ZPOS))\n")
    assert main(["run", str(program), "--cell", str(tmp_path / "cell.lama"), "--backend", "kinematic"]) == 1
    out = capsys.readouterr().out
    assert f"{program}:2:1: ERROR: a length (" in out and " mm)" in out, out
