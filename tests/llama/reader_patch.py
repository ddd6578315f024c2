"""Whether the LLAMA reader reads what issue 10 asks of it, and a way to test the
interpreter on such programs until it does.

The reader (src/lama/llama/reader.py) refused, before issue 10, a WITH other
than an AND of ``=`` tests and any plain triple ``(x y z)``; the interpreter,
the checker and the backends take them (docs/semantics.md 3, 9).  The cases
that need the reader itself are marked with :data:`NEEDS_BOOLEAN_WITH` or
:data:`NEEDS_TRIPLES`: strict xfails while the reader refuses them, plain
tests once it reads them.  :func:`read_with` reads a program whose WITHs are
boolean combinations either way: directly when the reader takes them, else
read with each WITH written as a WHILE (which takes any boolean combination)
and turned back into the WITH it was, so that the interpreter and the backends
are tested on the same trees in both cases.
"""

from __future__ import annotations

import dataclasses

import pytest

from lama.llama import LlamaSyntaxError, read_program
from lama.llama import tree as T


def _reads(text: str) -> bool:
    try:
        read_program(text)
    except LlamaSyntaxError:
        return False
    return True


READS_BOOLEAN_WITH = _reads("(CHANGE X BY 1 WITH (OR (XFORCE = 1) (ZFORCE < 1)))")
READS_TRIPLES = _reads("(REFF (0.5 0 0.5) (0 0 0) TABLE)")

_WHY = "the reader (src/lama/llama/reader.py) refuses it until the reader half of issue 10 lands"
NEEDS_BOOLEAN_WITH = pytest.mark.xfail(not READS_BOOLEAN_WITH, strict=True, reason=_WHY)
NEEDS_TRIPLES = pytest.mark.xfail(not READS_TRIPLES, strict=True, reason=_WHY)


def _with_again(node):
    """``node`` with every WHILE motion turned into a WITH."""
    if isinstance(node, tuple):
        return tuple(_with_again(n) for n in node)
    if not dataclasses.is_dataclass(node) or isinstance(node, type):
        return node
    changes = {f.name: _with_again(getattr(node, f.name)) for f in dataclasses.fields(node) if f.compare}
    if isinstance(node, T.Motion) and node.mode == "WHILE":
        changes["mode"] = "WITH"
    return dataclasses.replace(node, **changes)


def read_with(text: str, file: str = "<string>") -> T.Program:
    """``text`` as a program, its WITHs any boolean combination of force tests
    (no WHILE among its motions, no WITH without a distance)."""
    if READS_BOOLEAN_WITH:
        return read_program(text, file)
    assert " WHILE " not in text, "read_with turns every WHILE into a WITH"
    # " WHILE" is as long as " WITH ": every position stays where the text has it.
    return _with_again(read_program(text.replace(" WITH ", " WHILE"), file))
