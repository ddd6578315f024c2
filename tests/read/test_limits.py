"""The legal ranges of numbers and of text (lama.read.limits), as users meet them.

Each out-of-range number is a LamaModelError at the number's own line and
column; a LLAMA program too deep, not UTF-8 or not a file is a positioned
LlamaSyntaxError, and ``lama run`` on it exits 2 with no traceback.  The ranges
documented in docs/language.md ("Number ranges") are the ones the code checks.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lama.errors import LamaModelError, LamaSyntaxError
from lama.llama import read_file
from lama.llama.errors import LlamaSyntaxError
from lama.read import limits
from lama.read.model import loads
from lama.units import INCH, Dimension

REPO = Path(__file__).resolve().parents[2]
DOCS = REPO / "docs" / "language.md"
INOUE_CELL = REPO / "examples" / "inoue" / "cell.lama"

BODY = "(OBJECT (TYPE {type}) {props} (NAME A))\n(PART P A)\n"


def _position(text: str, token: str) -> tuple[int, int]:
    """(line, column) of the last occurrence of ``token`` in ``text``."""
    at = text.rindex(token)
    return text.count("\n", 0, at) + 1, at - (text.rfind("\n", 0, at) + 1) + 1


def _refused_at(text: str, token: str, error=LamaModelError) -> LamaModelError:
    with pytest.raises(error) as info:
        loads(text, "r.lama")
    e = info.value
    assert e.span is not None, e.render()
    assert (e.span.file, e.span.line, e.span.column) == ("r.lama", *_position(text, token)), e.render()
    return e


# --- numbers out of their slot's range ---------------------------------------------------------

OUT_OF_RANGE = [
    ("a huge size", BODY.format(type="RECT", props="(X 1e308) (Y 1) (Z 1)"), "1e308", "from 3.93701e-05 to 393.701 in"),
    ("a zero size", BODY.format(type="RECT", props="(X 1) (Y 0) (Z 1)"), "0)", "expected a positive Y, found 0"),
    ("a negative size", BODY.format(type="CYL", props="(RADIUS -0.5) (LENGTH 1)"), "-0.5", "expected a positive RADIUS, found -0.5"),
    ("a size below a micrometre", BODY.format(type="RECT", props="(X 1) (Y 1) (Z (MM 0.0001))"), "(MM 0.0001)", "a size"),
    ("SIDES 100000000", BODY.format(type="CYL", props="(RADIUS 1) (LENGTH 1) (SIDES 100000000)"), "100000000", "256"),
    ("SIDES 2", BODY.format(type="CYL", props="(RADIUS 1) (LENGTH 1) (SIDES 2)"), "2)", "3"),
    ("an angle of 1e9 degrees",
     BODY.format(type="RECT", props="(X 1) (Y 1) (Z 1)") + "(TABLE (X 24) (Y 24))\n(PLACE P (AT 0 0 0.5) (ANGLES 0 0 (DEGREES 1e9)))\n",
     "(DEGREES 1e9)", "from -12.5664 to 12.5664 rad"),
    ("a far offset", "(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME A))\n(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME B))\n"
     "(LINK B A (OFFSET 0 1e6 0))\n(PART P A B)\n", "1e6", "a coordinate"),
    ("a density of 0", BODY.format(type="RECT", props="(X 1) (Y 1) (Z 1)").replace("(PART P A)", "(PART P A (DENSITY 0))"),
     "0))", "expected a positive DENSITY, found 0"),
    ("an uncertainty of -1", BODY.format(type="RECT", props="(X 1) (Y 1) (Z 1)")
     + "(TABLE (X 24) (Y 24))\n(PLACE P (AT 0 0 0.5) (UNCERTAINTY (POSITION -1)))\n", "-1)", "a length tolerance"),
    ("a START out of the REACH",
     BODY.format(type="RECT", props="(X 1) (Y 1) (Z 1)")
     + "(MANIPULATOR LITTLE-ROBOT (REACH (-12 -12 0) (12 12 12)) (START (X 20) (Y 0) (Z 6)))\n(TABLE (X 24) (Y 24))\n",
     "20)", "expected START X within the REACH, -12 to 12 in, found 20 in"),
]


@pytest.mark.parametrize("name, text, token, words", OUT_OF_RANGE, ids=[c[0] for c in OUT_OF_RANGE])
def test_a_number_out_of_range_is_refused_at_the_number(name, text, token, words):
    e = _refused_at(text, token)
    assert e.message.startswith("expected "), e.message
    assert words in e.message, e.message


@pytest.mark.parametrize("word", ["nan", "NaN", "inf", "-inf"])
def test_nan_and_infinity_are_not_numbers(word):
    text = BODY.format(type="RECT", props=f"(X 1) (Y {word}) (Z 1)")
    e = _refused_at(text, word)
    assert e.message == f"expected a number, found the name {word.upper()}"


def test_an_overflowing_literal_is_refused_at_the_literal():
    text = BODY.format(type="RECT", props="(X 1) (Y 1) (Z 1e999)")
    e = _refused_at(text, "1e999", LamaSyntaxError)
    assert "expected a finite number" in e.message


def test_numbers_at_the_bounds_are_accepted():
    # 10 m is a size, 3 and 256 sides are legal, an angle of two turns is an angle.
    loads(BODY.format(type="RECT", props="(X (M 10)) (Y (MM 0.001)) (Z 1)"), "ok.lama")
    loads(BODY.format(type="CYL", props="(RADIUS 1) (LENGTH 1) (SIDES 3)"), "ok.lama")
    loads(BODY.format(type="CYL", props="(RADIUS 1) (LENGTH 1) (SIDES 256)"), "ok.lama")
    loads(BODY.format(type="RECT", props="(X 1) (Y 1) (Z 1)")
          + "(TABLE (X 24) (Y 24))\n(PLACE P (AT 0 0 0.5) (ANGLES 0 0 (DEGREES 720)))\n", "ok.lama")


# --- LLAMA programs that cannot be read ----------------------------------------------------------


def _lama_run(program: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lama.cli", "run", str(program), "--cell", str(INOUE_CELL)],
                          capture_output=True, text=True, timeout=120)


def test_a_program_nested_500_deep_is_refused_at_its_65th_bracket(tmp_path):
    p = tmp_path / "deep.llama"
    p.write_text("(MOVE X TO 0)\n" + "(" * 500 + "ERROR" + ")" * 500 + "\n")
    with pytest.raises(LlamaSyntaxError) as info:
        read_file(p)
    e = info.value
    assert (e.span.file, e.span.line, e.span.column) == (str(p), 2, limits.MAX_NESTING + 1)
    assert e.message == f"expected brackets nested at most {limits.MAX_NESTING} deep, found this '(' 65 deep"
    run = _lama_run(p)
    assert run.returncode == 2
    assert run.stderr.splitlines()[0].startswith(f"{p}:2:65: expected brackets nested"), run.stderr
    assert "Traceback" not in run.stderr + run.stdout


def test_a_program_that_is_not_utf8_is_refused_at_the_byte(tmp_path):
    p = tmp_path / "bytes.llama"
    p.write_bytes(b"(MOVE X TO 0)\n(MOVE Y TO \xff1)\n")
    with pytest.raises(LlamaSyntaxError) as info:
        read_file(p)
    e = info.value
    assert (e.span.file, e.span.line, e.span.column) == (str(p), 2, 12)
    assert "expected UTF-8 text, found the bytes b'\\xff'" in e.message
    run = _lama_run(p)
    assert run.returncode == 2
    assert run.stderr.splitlines()[0].startswith(f"{p}:2:12: expected UTF-8 text"), run.stderr
    assert "Traceback" not in run.stderr + run.stdout


def test_a_directory_given_as_the_program_is_refused_naming_it(tmp_path):
    d = tmp_path / "program.llama"
    d.mkdir()
    with pytest.raises(LlamaSyntaxError) as info:
        read_file(d)
    e = info.value
    assert (e.span.file, e.span.line, e.span.column) == (str(d), 1, 1)
    assert e.message == f"expected a file, found the directory {d}"
    run = _lama_run(d)
    assert run.returncode == 2
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and str(d) in lines[0], run.stderr
    assert "Traceback" not in run.stderr + run.stdout


def test_a_missing_cell_file_is_refused_at_the_file(tmp_path):
    from lama.read.model import load

    with pytest.raises(LamaModelError) as info:
        load(tmp_path / "none.lama")
    assert (info.value.span.file, info.value.span.line, info.value.span.column) == (str(tmp_path / "none.lama"), 1, 1)


# --- the documentation says the same ranges ---------------------------------------------------------


def _bound(r: limits.Range, value: float, low: bool) -> str:
    """A bound as docs/language.md writes it: SI, and inches or degrees."""
    word = ("above" if r.low_open else "from") if low else ("below" if r.high_open else "to")
    if r.dimension is Dimension.LENGTH:
        return f"{word} {value:g} m ({value / INCH:.6g} in)"
    if r.dimension is Dimension.ANGLE:
        return f"{word} {value:.6g} rad ({math.degrees(value):.6g} deg)"
    return f"{word} {value:g}"


def _rows() -> dict[str, list[str]]:
    text = DOCS.read_text(encoding="utf-8")
    m = re.search(r"^## Number ranges\n(.*?)(?=^## )", text, re.S | re.M)
    assert m, "docs/language.md has no '## Number ranges' section"
    rows = {}
    for line in m.group(1).splitlines():
        if line.startswith("|") and not line.startswith("|---"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            rows[cells[0].strip("`")] = cells
    return rows


def test_every_range_is_a_row_of_the_docs_with_its_bounds():
    rows = _rows()
    names = {id(v): k for k, v in vars(limits).items() if isinstance(v, limits.Range)}
    # Every range the module defines is in RANGES, so none escapes the docs.
    assert sorted(names.values()) == sorted(names[id(r)] for r in limits.RANGES)
    for r in limits.RANGES:
        name = names[id(r)]
        assert name in rows, f"docs/language.md: no row for {name}"
        _, what, low, high, applies = rows[name]
        assert what == r.what
        assert low == _bound(r, r.low, True), (name, low)
        assert high == _bound(r, r.high, False), (name, high)
        assert applies, name


def test_the_counts_and_depths_are_rows_of_the_docs():
    rows = _rows()
    assert rows["SIDES"][2:4] == [f"from {limits.MIN_SIDES}", f"to {limits.MAX_SIDES}"]
    assert rows["nesting"][3] == f"to {limits.MAX_NESTING}"
    assert rows["INCLUDE depth"][3] == f"to {limits.MAX_INCLUDE_DEPTH}"
    section = re.search(r"^## Number ranges\n(.*?)(?=^## )", DOCS.read_text(encoding="utf-8"), re.S | re.M).group(1)
    assert f"magnitude at least {limits.MIN_MAGNITUDE:.6g} (`MIN_MAGNITUDE`" in " ".join(section.split())
