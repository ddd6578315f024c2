"""The LLAMA syntax tree: frozen values, each with the source span it was read from.

Thesis appendix 1: LLAMA "merely extends LISP with a few primitives for arm
control" of three kinds, reference frames (REFF, ATTACH), single axis motions
(CHANGE, MOVE) and multiple axis motions (SIMULT); V.3.2 adds CONTACT? and
ERROR; V.1.1 (fig. 5.2) GETHF.  The LISP part is the few forms LANGUAGE.md 8
allows: SETQ, DEFUN, COND, PROG (with RETURN and GO), arithmetic, comparisons,
AND, OR, NOT.

Every node is immutable.  ``span`` (where the node was read, a
:class:`lama.errors.SourceSpan`) and ``comment`` (a note the printer writes as
``;`` lines before a statement, e.g. the assembly step a generated motion
serves, LANGUAGE.md 8) are kept but are not part of equality, so a printed and
re-read program equals the original.

A :class:`Program` is what :func:`lama.llama.reader.read_program` returns: the
length unit bare numbers are in and the top-level forms.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from lama.errors import SourceSpan


def _meta():
    return field(default=None, compare=False, repr=False)


def _note():
    return field(default="", compare=False, repr=False)


# --- atoms -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Num:
    """A number literal (int or float), or ``PI`` / ``PI/k`` read as its value."""

    value: int | float
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Str:
    """A string literal (an ERROR's message)."""

    value: str
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Bool:
    """``T`` (True) or ``NIL`` (False; ``()`` reads as NIL too)."""

    value: bool
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Var:
    """A variable reference: a parameter, a PROG or SETQ variable, a named
    threshold (``DETECT-CONTACT``) or a predefined reff (``TABLE``, ``ARM``)."""

    name: str
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Quantity:
    """``(INCH x)``, ``(DEGREE x)``, ``(OUNCE x)``: ``value`` in the wrapper's unit
    (any symbol of :data:`lama.units.WRAPPERS`, kept as written)."""

    unit: str
    value: "Expr"
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class QuantityVector:
    """``(INCH (x y z))``, ``(DEGREE (a b c))``: a triple in the wrapper's unit,
    the arguments of REFF (appendix 1)."""

    unit: str
    items: tuple["Expr", ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Triple:
    """``(x y z)``: a plain triple, whose numbers take their meaning where it is
    used (appendix 1: REFF "takes a list of angles, a list of displacements";
    docs/semantics.md 9).  Read from a list of three items whose first is not a
    symbol (a symbol there names a function)."""

    items: tuple["Expr", ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


# --- LISP forms ------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Call:
    """``(name arg ...)``: a builtin (arithmetic, comparison, NOT, REFF, ATTACH)
    or a function of the program's DEFUNs."""

    name: str
    args: tuple["Expr", ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class And:
    """``(AND e ...)``: NIL at the first NIL, else the last value (T if none)."""

    items: tuple["Expr", ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Or:
    """``(OR e ...)``: the first value that is not NIL, else NIL."""

    items: tuple["Expr", ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class SetQ:
    """``(SETQ name value)``."""

    name: str
    value: "Expr"
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Clause:
    """One branch of a COND: ``(test body ...)``; an empty body yields the test's value."""

    test: "Expr"
    body: tuple["Expr", ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Cond:
    """``(COND (test body ...) ...)``: the first clause whose test is not NIL."""

    clauses: tuple[Clause, ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Tag:
    """A symbol standing as a statement of a PROG body: a target of GO."""

    name: str
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Prog:
    """``(PROG (var ...) statement-or-tag ...)``: variables bound to NIL, then the
    body in order; ``(GO tag)`` jumps, ``(RETURN v)`` leaves with v; falling off
    the end yields NIL."""

    variables: tuple[str, ...]
    body: tuple[Union["Expr", Tag], ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Go:
    """``(GO tag)``, inside a PROG that has the tag."""

    tag: str
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Return:
    """``(RETURN [value])``, inside a PROG."""

    value: "Expr | None"
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Defun:
    """``(DEFUN name (param ...) body ...)``, at the top level of a program."""

    name: str
    params: tuple[str, ...]
    body: tuple["Expr", ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Error:
    """``(ERROR [message])``: stops the program with the message (thesis V.3.2)."""

    message: "Expr | None"
    span: SourceSpan | None = _meta()
    comment: str = _note()


# --- arm control -----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class ForceTest:
    """``(force op threshold)``, e.g. ``(XFORCE < DETECT-CONTACT)`` (appendix 1:
    "a condition {<,>,=} on a force parameter ... and a threshold (an arbitrary
    LISP expression)").  ``force`` is kept as written (``RZFORCE`` or
    ``RFORCE``); the prefix spelling ``(< XFORCE t)`` reads as the same test."""

    force: str
    op: str
    threshold: "Expr"
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class ForceAnd:
    items: tuple["ForceCondition", ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class ForceOr:
    items: tuple["ForceCondition", ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class ForceNot:
    item: "ForceCondition"
    span: SourceSpan | None = _meta()
    comment: str = _note()


ForceCondition = Union[ForceTest, ForceAnd, ForceOr, ForceNot]


@dataclass(frozen=True, slots=True)
class Motion:
    """A single axis motion (appendix 1).

    ``(CHANGE axis BY amount [WHILE|WITH cond])`` (relative: ``verb`` CHANGE) or
    ``(MOVE axis TO position [WHILE|WITH cond])`` (absolute: ``verb`` MOVE).
    ``amount`` is None only in a force-driven (WITH) motion that tests the
    moving axis's own force, whose distance is then the axis's limit in the
    direction of that force.  ``mode`` is ``"WHILE"``, ``"WITH"`` or None (no
    force option: the motion is still bounded by EMERGENCY-STOP).  ``axis`` is
    kept as written (``R`` or ``RZ``).
    """

    verb: str
    axis: str
    amount: "Expr | None"
    mode: str | None
    condition: ForceCondition | None
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Simult:
    """``(SIMULT motion motion ...)``: single axis motions done together (appendix 1)."""

    motions: tuple[Motion, ...]
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class Contact:
    """``(CONTACT? axis min max)``: whether the last motion ended by FORCE or TIME
    with that axis's displacement between min and max (thesis V.3.2)."""

    axis: str
    low: "Expr"
    high: "Expr"
    span: SourceSpan | None = _meta()
    comment: str = _note()


@dataclass(frozen=True, slots=True)
class GetHF:
    """``(GETHF name)``: a position (``ZPOS``) or force (``ZFORCE``) reading (fig. 5.2)."""

    name: str
    span: SourceSpan | None = _meta()
    comment: str = _note()


Expr = Union[
    Num, Str, Bool, Var, Quantity, QuantityVector, Triple, Call, And, Or, SetQ, Cond, Prog, Go, Return,
    Defun, Error, Motion, Simult, Contact, GetHF,
]
Node = Union[Expr, Tag, Clause, ForceTest, ForceAnd, ForceOr, ForceNot]


@dataclass(frozen=True, slots=True)
class Program:
    """A LLAMA program: ``unit`` (INCH, MM or M: the unit of bare lengths) and its forms."""

    unit: str
    forms: tuple[Expr, ...]
    file: str = field(default="<string>", compare=False)

    def defuns(self) -> dict[str, Defun]:
        """The program's functions, by name."""
        return {f.name: f for f in self.forms if isinstance(f, Defun)}


def children(node: Node) -> tuple[Node, ...]:
    """The nodes directly inside ``node``, in source order."""
    if isinstance(node, (Num, Str, Bool, Var, Tag, Go, GetHF)):
        return ()
    if isinstance(node, Quantity):
        return (node.value,)
    if isinstance(node, (QuantityVector, Triple)):
        return node.items
    if isinstance(node, Call):
        return node.args
    if isinstance(node, (And, Or, ForceAnd, ForceOr)):
        return node.items
    if isinstance(node, ForceNot):
        return (node.item,)
    if isinstance(node, SetQ):
        return (node.value,)
    if isinstance(node, Clause):
        return (node.test,) + node.body
    if isinstance(node, Cond):
        return node.clauses
    if isinstance(node, Prog):
        return node.body
    if isinstance(node, (Return, Error)):
        v = node.value if isinstance(node, Return) else node.message
        return () if v is None else (v,)
    if isinstance(node, Defun):
        return node.body
    if isinstance(node, ForceTest):
        return (node.threshold,)
    if isinstance(node, Motion):
        out: tuple[Node, ...] = () if node.amount is None else (node.amount,)
        return out + (() if node.condition is None else (node.condition,))
    if isinstance(node, Simult):
        return node.motions
    if isinstance(node, Contact):
        return (node.low, node.high)
    raise TypeError(f"not a LLAMA node: {node!r}")


def walk(node: Node):
    """``node`` and every node inside it, depth first, in source order."""
    stack = [node]
    while stack:
        n = stack.pop()
        yield n
        stack.extend(reversed(children(n)))


__all__ = [
    "And",
    "Bool",
    "Call",
    "Clause",
    "Cond",
    "Contact",
    "Defun",
    "Error",
    "Expr",
    "ForceAnd",
    "ForceCondition",
    "ForceNot",
    "ForceOr",
    "ForceTest",
    "GetHF",
    "Go",
    "Motion",
    "Node",
    "Num",
    "Or",
    "Program",
    "Prog",
    "Quantity",
    "QuantityVector",
    "Return",
    "SetQ",
    "Simult",
    "Str",
    "Tag",
    "Triple",
    "Var",
    "children",
    "walk",
]
