"""Input that never crashes: mutated example files are accepted or refused with a position.

The test-suite twin of ``benchmarks/fuzz_inputs.py`` (which runs hundreds of
thousands of inputs; this runs a few hundred, derandomised by the suite's
Hypothesis profile, in well under a minute).  An input is one example file
(``src/lama/examples/*/*.lama`` and ``*.llama``) with one to three token-level
mutations drawn by Hypothesis: a token deleted, duplicated, swapped, replaced
by an extreme number, a word of another example or an odd character; a
bracket added; a token nested deep; bytes that are not UTF-8; a truncation.

It goes through what a user's file goes through: a ``.lama`` file is read
(:func:`lama.read.model.load`) and its cell built
(:func:`lama.constraints.placement.build_world`), and so are the files that
INCLUDE it; a ``.llama`` program is read, checked and run for a few steps on
the kinematic backend over the Inoue cell; a mutated Inoue cell runs
``peg.llama`` for a few steps.  Each input must be accepted (a run may fail at
run time), or refused with a :class:`lama.errors.LamaUserError` whose span has
a file, a line and a column, or a :class:`lama.errors.LamaPlanningError`
carrying its PLACE's position.  Anything else -- another exception, an
internal error, a refusal without a position -- fails the test, and
Hypothesis shrinks the input.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from lama.constraints.placement import build_world
from lama.errors import LamaError, LamaPlanningError, LamaUserError
from lama.llama import LlamaRuntimeError, RunOptions, read_file, run_program
from lama.read.model import load
from lama.sim.protocol import MotionRejected
from lama.sim.registry import build_backend
from lama.sim.start import draw_start

EXAMPLES = Path(__file__).resolve().parents[2] / "src" / "lama" / "examples"
FILES = tuple(sorted(EXAMPLES.glob("*/*.lama")) + sorted(EXAMPLES.glob("*/*.llama")))
TEXTS = {f: f.read_text(encoding="utf-8") for f in FILES}

#: A short run: the first few statements of a program (a complete peg.llama
#: takes seconds on the kinematic backend).
RUN_STEPS = 25

_TOKEN = re.compile(r'\s+|;[^\n]*|"(?:\\.|[^"\\])*"?|[()\[\]]|[^\s()\[\]";]+', re.S)
_NUMBER = re.compile(r"[+-]?(\d+\.\d*|\.\d+|\d+)([eE][+-]?\d+)?\Z")


def _tokens(text: str) -> list[str]:
    return _TOKEN.findall(text)


def _solid(tokens: list[str]) -> list[int]:
    return [i for i, t in enumerate(tokens) if not t.isspace() and not t.startswith(";")]


VOCABULARY = tuple(sorted({t for text in TEXTS.values() for t in _tokens(text) if not t.isspace() and not t.startswith(";")}))

EXTREME = st.sampled_from((
    "0", "-1", "0.0", "-0.0", "1e308", "-1e308", "1e-308", "5e-324", "1e999", "nan", "inf", "-inf",
    "100000000", "99999999999999999999", "1e6", "1e-9", "3.5", "2", "3", "PI/0", "-PI/0.0", "PI/1e-300",
))
ODD = st.sampled_from((
    "\x00", "\x07", "\t", "\r", "\r\n", "\x0b", "\u00a0", "\u200b", "\u202e", "\ufeff", "\u2028", "\U0001f600",
    "\u0301", '"', "\\", ";", ":", "::", "'", "`", ",", "#", "|", "{", "}", "\uff08", "(\n", ")\n",
))
BAD_BYTES = st.sampled_from((b"\xff", b"\xfe\xff", b"\x80", b"\xc3(", b"\xed\xa0\x80", b"\xc0\xaf", b"\xe2\x82"))
OPS = ("delete", "duplicate", "swap", "number", "number", "bracket", "nest", "odd", "bytes", "truncate", "splice")


@st.composite
def mutated(draw, files=FILES):
    """(an example file, its mutated bytes, what was done)."""
    path = draw(st.sampled_from(files))
    tokens = _tokens(TEXTS[path])
    done: list[str] = []
    bad: list[tuple[float, bytes]] = []
    for _ in range(draw(st.integers(1, 3))):
        solid = _solid(tokens)
        if not solid:
            tokens.append("(")
            done.append("append (")
            continue
        op = draw(st.sampled_from(OPS))
        k = draw(st.sampled_from(solid))
        if op == "delete":
            tokens[k] = ""
        elif op == "duplicate":
            tokens[k] = tokens[k] + " " + tokens[k]
        elif op == "swap":
            j = draw(st.sampled_from(solid))
            tokens[k], tokens[j] = tokens[j], tokens[k]
        elif op == "number":
            numbers = [i for i in solid if _NUMBER.match(tokens[i])] or solid
            k = draw(st.sampled_from(numbers))
            tokens[k] = draw(EXTREME | st.floats(allow_nan=False, allow_infinity=False, width=32).map(repr))
        elif op == "bracket":
            tokens[k] = draw(st.sampled_from("()[]")) + tokens[k]
        elif op == "nest":
            depth = draw(st.sampled_from((63, 64, 65, 500)))
            tokens[k] = "(" * depth + tokens[k] + ")" * depth
        elif op == "odd":
            tokens[k] = draw(ODD) + tokens[k]
        elif op == "bytes":
            bad.append((draw(st.floats(0.0, 1.0)), draw(BAD_BYTES)))
        elif op == "truncate":
            del tokens[k:]
        else:
            tokens[k] = draw(st.sampled_from(VOCABULARY))
        done.append(f"{op} at token {k}")
    data = "".join(tokens).encode("utf-8", "surrogatepass")
    for where, b in bad:
        at = int(where * len(data))
        data = data[:at] + b + data[at:]
    return path, data, tuple(done)


class _Cell:
    """A copy of the examples to mutate in place, and the unmutated Inoue cell and peg program."""

    def __init__(self, folder: Path):
        shutil.copytree(EXAMPLES, folder, ignore=shutil.ignore_patterns("__pycache__", "*.py"))
        self.folder = folder
        model = load(EXAMPLES / "inoue" / "cell.lama")
        self.inoue, _ = build_world(model.cell, dict(model.parts))
        self.peg = read_file(EXAMPLES / "inoue" / "peg.llama")

    def copy_of(self, path: Path) -> Path:
        return self.folder / path.parent.name / path.name

    def run(self, program, world) -> None:
        try:
            run_program(program, build_backend("kinematic", draw_start(world, 0)), RunOptions(max_steps=RUN_STEPS))
        except (LlamaRuntimeError, MotionRejected):
            pass  # a run that fails at run time is a run

    def feed(self, path: Path, data: bytes) -> None:
        """Every stage the mutated file goes through (see the module notes)."""
        mine = self.copy_of(path)
        mine.write_bytes(data)
        try:
            if path.suffix == ".llama":
                self.run(read_file(mine), self.inoue)
                return
            model = load(mine)
            if model.cell is not None:
                world, _ = build_world(model.cell, dict(model.parts))
                if path.parent.name == "inoue":
                    self.run(self.peg, world)
            for other in FILES:
                if other.parent == path.parent and other.suffix == ".lama" and other != path \
                        and f'"{path.name}"' in TEXTS[other]:
                    including = load(self.copy_of(other))
                    if including.cell is not None:
                        build_world(including.cell, dict(including.parts))
        finally:
            mine.write_text(TEXTS[path], encoding="utf-8")


@pytest.fixture(scope="module")
def cell(tmp_path_factory):
    return _Cell(tmp_path_factory.mktemp("fuzz") / "examples")


def _check(cell: _Cell, path: Path, data: bytes, done) -> None:
    try:
        cell.feed(path, data)
    except (LamaUserError, LamaPlanningError) as e:
        span = getattr(e, "span", None)
        assert span is not None and span.file and span.line >= 1 and span.column >= 1, \
            f"{path.name} {done}: refused without a position: {type(e).__name__}: {e}"
        event(f"refused: {type(e).__name__}")
    except LamaError as e:
        pytest.fail(f"{path.name} {done}: {type(e).__name__} (not a user's error): {e}")
    else:
        event("accepted")


@settings(max_examples=400)
@given(mutated(tuple(f for f in FILES if f.suffix == ".lama")))
def test_a_mutated_lama_file_is_read_and_built_or_refused_at_a_position(cell, case):
    _check(cell, *case)


@settings(max_examples=200)
@given(mutated(tuple(f for f in FILES if f.suffix == ".llama")))
def test_a_mutated_llama_program_is_read_checked_and_run_or_refused_at_a_position(cell, case):
    _check(cell, *case)


def test_the_suite_runs_hypothesis_derandomised():
    """tests/conftest.py's profile: the same examples on every run and machine."""
    current = settings()
    assert current.derandomize is True and current.deadline is None and current.database is None

