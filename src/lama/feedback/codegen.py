"""Code generation (thesis V.3.2, fig. 5.12): LLAMA statements with their origins.

"Each motion command generates two LLAMA statements: (1) a fully specified
motion command ... and (2) a conditional statement that examines the results
of the motion" (V.3.2).  :class:`Origin` is where a generated statement comes
from -- the plan step and its span, the strategy step and its span, the
constraint it achieves and the :class:`~lama.feedback.parameters.Decision` s
that set its numbers -- and :class:`Emitted` pairs it with the statement.
:func:`program` lays the statements out as fig. 5.12 does: a preamble setting
the named thresholds and the reference frame, one DEFUN per expanded
strategy, and the calls.  Each statement's comment names its plan step and
the constraint it achieves (LANGUAGE.md 8); the origins are kept apart, by
the statement's address in the program (:func:`address_origins`), so the
printed program reads back to the same tree.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lama.errors import SourceSpan
from lama.feedback.parameters import Decision, program_number
from lama.llama import tree as T


@dataclass(frozen=True)
class Origin:
    """Where a generated statement comes from (issue 12.6)."""

    plan_step: str
    plan_span: SourceSpan | None
    strategy: str
    strategy_step: tuple[str, ...]
    strategy_span: SourceSpan | None
    constraint: str
    decisions: tuple[Decision, ...] = ()

    def comment(self, unit: str) -> str:
        path = self.plan_step[:-1] + (" " + " ".join(self.strategy_step) if self.strategy_step else "") + ")"
        text = f"{path} {self.strategy}"
        if self.constraint:
            text += f": achieves {self.constraint}"
        for d in self.decisions:
            text += f"\n  {d.name} = {d.value_text(unit)}: {d.reason}"
        return text

    def to_dict(self, unit: str) -> dict:
        return {"plan_step": self.plan_step, "plan_span": _span(self.plan_span), "strategy": self.strategy,
                "strategy_step": list(self.strategy_step), "strategy_span": _span(self.strategy_span),
                "constraint": self.constraint, "decisions": [d.to_dict(unit) for d in self.decisions]}


def _span(s: SourceSpan | None) -> str | None:
    return None if s is None else str(s)


@dataclass(frozen=True)
class Emitted:
    """One generated statement (a node of a DEFUN's body) and its origin."""

    node: T.Expr
    origin: Origin


# --- node builders -------------------------------------------------------------------


def num(value: float, dimension: str, unit: str) -> T.Num:
    return T.Num(program_number(value, dimension, unit))


def length(value: float, unit: str) -> T.Num:
    return num(value, "length", unit)


def angle(value: float) -> T.Quantity:
    return T.Quantity("RADIAN", T.Num(program_number(value, "angle", "M")))


def signed_var(name: str, sign: float) -> T.Expr:
    return T.Var(name) if sign >= 0 else T.Call("-", (T.Var(name),))


def force_test(force: str, op: str, threshold: T.Expr) -> T.ForceTest:
    return T.ForceTest(force, op, threshold)


def guarded(verb: str, axis: str, amount: T.Expr, force: str, threshold: str) -> T.Motion:
    """``(CHANGE axis BY amount WHILE (force < threshold))`` (V.3.2)."""
    return T.Motion(verb, axis, amount, "WHILE", force_test(force, "<", T.Var(threshold)))


def guarded_all(verb: str, axis: str, amount: T.Expr, threshold: str, axes: tuple[str, ...] = ("X", "Y", "Z")) -> T.Motion:
    """``(CHANGE axis BY amount WHILE (AND (XFORCE < threshold) (YFORCE < threshold)
    (ZFORCE < threshold)))``, the moving axis's test first: a guard on the force
    along every translational axis, for a motion whose contact may push back
    across its own axis (V.3.2; docs/compile.md, "the landing's guard").  WHILE
    reads each force's magnitude, so one threshold bounds both signs."""
    order = (axis,) + tuple(a for a in axes if a != axis)
    return T.Motion(verb, axis, amount, "WHILE",
                    T.ForceAnd(tuple(force_test(a + "FORCE", "<", T.Var(threshold)) for a in order)))


def contact_branch(axis: str, lo: float, hi: float, dimension: str, unit: str, error: str | None) -> T.Clause:
    """``((CONTACT? axis lo hi))`` (a desired contact) or ``((CONTACT? axis lo hi)
    (ERROR "..."))`` (an accidental one), V.3.2's branches (1) and (2)."""
    a, b = (angle(lo), angle(hi)) if dimension == "angle" else (length(lo, unit), length(hi, unit))
    test = T.Contact(axis, a, b)
    return T.Clause(test, () if error is None else (T.Error(T.Str(error)),))


def default_error(message: str) -> T.Clause:
    """``(T (ERROR "..."))``: V.3.2's branch (3), no desired contact."""
    return T.Clause(T.Bool(True), (T.Error(T.Str(message)),))


def with_comment(node: T.Expr, text: str) -> T.Expr:
    return type(node)(**{**{f: getattr(node, f) for f in node.__slots__ if f != "comment"}, "comment": text})


# --- the program ---------------------------------------------------------------------


@dataclass(frozen=True)
class Function:
    """One expanded strategy as a DEFUN (fig. 5.12): its name, a comment, and its
    statements in order."""

    name: str
    comment: str
    body: tuple[Emitted, ...]


@dataclass(frozen=True)
class Generated:
    """The program and, for every generated statement, its address (the index of
    its top-level form, then of each body it is nested in) and origin."""

    program: T.Program
    origins: tuple[tuple[tuple[int, ...], Origin], ...] = field(default=())


def program(unit: str, header: str, preamble: tuple[Emitted, ...], functions: tuple[Function, ...],
            calls: tuple[Emitted, ...], file: str = "<compiled>") -> Generated:
    """The preamble, the DEFUNs, then the calls; every statement commented with
    its origin (:meth:`Origin.comment`)."""
    forms: list[T.Expr] = []
    origins: list[tuple[tuple[int, ...], Origin]] = []
    for i, e in enumerate(preamble):
        text = e.origin.comment(unit)
        if i == 0 and header:
            text = header + "\n" + text
        forms.append(with_comment(e.node, text))
        origins.append(((len(forms) - 1,), e.origin))
    for f in functions:
        body = []
        for j, e in enumerate(f.body):
            body.append(with_comment(e.node, e.origin.comment(unit)))
            origins.append(((len(forms), j), e.origin))
        forms.append(T.Defun(f.name, (), tuple(body), comment=f.comment))
    for e in calls:
        forms.append(with_comment(e.node, e.origin.comment(unit)))
        origins.append(((len(forms) - 1,), e.origin))
    return Generated(T.Program(unit, tuple(forms), file), tuple(origins))


def at(program_: T.Program, address: tuple[int, ...]) -> T.Expr:
    """The statement at an address of :attr:`Generated.origins`."""
    node = program_.forms[address[0]]
    for k in address[1:]:
        node = node.body[k]
    return node


__all__ = ["Emitted", "Function", "Generated", "Origin", "at", "contact_branch", "default_error", "force_test",
           "guarded", "guarded_all", "length", "num", "program", "signed_var", "with_comment"]
