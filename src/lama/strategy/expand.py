"""One pass that checks and normalises a strategy before it is used (thesis V.1.3).

:func:`expand` takes a :class:`~lama.strategy.tree.Strategy` and the strategies
it may call, and returns an :class:`Expansion`: its calls of other strategies
expanded as macros (V.1.3: "the code of the strategy must be modified during
instantiation", so no procedure calls), every step named by its path of tags,
each carrying the SUCH-THAT of the calls around it and the REFERENCE its
motions are written in.  It refuses, with the position of the mistake
(:class:`lama.errors.LamaModelError`, "expected ..., found ..."):

- an unknown axis (:data:`~lama.strategy.tree.AXES`), an axis twice in one SIMULT;
- an unknown argument: a constraint, call or PRE-REQ naming something that is
  not an argument of the strategy (nor REFERENCE in its REFERENCE, nor TABLE,
  VISE or HAND, nor a variable an earlier SETQ set);
- a call of a strategy that is not defined, with the wrong number of
  arguments, or with an argument whose TYPE the callee does not admit;
- recursion (a strategy that calls itself, directly or through others);
- a constraint on a feature the argument's TYPE lacks
  (:data:`~lama.strategy.tree.TYPE_FEATURES`), a type that is not one;
- a variable read before a SETQ sets it; a PRE-REQ on the wrong kind of
  argument (HORIZONTAL of a peg).

Normalised: RZ is R; a CHANGE or MOVE without a distance gets an implied
:class:`~lama.strategy.tree.Parameter` (the Feedback Planner fills it, V.3.2);
a bare CLEARANCE or LATERAL-ERROR in PRE-REQS names the strategy's peg and
hole (its first argument of positive TYPE and its first of hole TYPE); the
PRE-REQS of every strategy called are added to the caller's, its arguments
substituted.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping, Union

from lama.constraints.relations import Direction, Ref, Relation
from lama.errors import LamaModelError, SourceSpan
from lama.strategy.tree import (
    AXES, AXIS_ALIASES, CELL_NAMES, HOLE_TYPES, MEASURES, PREDICATES, REFERENCE, REFERENCE_FEATURES,
    TYPE_FEATURES, TYPES, Action, Always, Arith, Call, Compare, Cond, ContactTest, Expr, Fail, Logic,
    Exit, Measure, Motion, Parameter, Predicate, Quantity, Reading, Repeat, Setq, Simult, Step, Strategy, Test, Var,
)


@dataclass(frozen=True)
class ExpandedBranch:
    """A COND branch with its actions expanded."""

    test: Test
    steps: tuple["ExpandedStep", ...]
    span: SourceSpan | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class ExpandedCond:
    """A COND with every branch expanded."""

    branches: tuple[ExpandedBranch, ...]
    span: SourceSpan | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class ExpandedRepeat:
    """A REPEAT with its actions expanded."""

    count: Expr
    steps: tuple["ExpandedStep", ...]
    span: SourceSpan | None = field(default=None, compare=False, repr=False)


ExpandedAction = Union[Motion, Setq, Simult, ExpandedCond, ExpandedRepeat, Exit, Fail]


@dataclass(frozen=True)
class ExpandedStep:
    """One step after expansion.

    ``path``: the tags from the expanded strategy down to this step (an untagged
    step is named by its position, from 1); ``such_that``: what it achieves;
    ``goals``: the SUCH-THAT of each call around it, outermost first;
    ``reference``: the REFERENCE of the nearest strategy around it that has
    one; ``calls``: where each call around it is written; ``strategy``: the
    strategy whose text the step is."""

    path: tuple[str, ...]
    action: ExpandedAction
    such_that: Relation | None
    goals: tuple[Relation, ...]
    reference: Relation | None
    strategy: str
    span: SourceSpan | None = field(default=None, compare=False, repr=False)
    calls: tuple[SourceSpan | None, ...] = field(default=(), compare=False, repr=False)


@dataclass(frozen=True)
class Expansion:
    """A strategy checked and expanded: its own clauses, its PRE-REQS with its
    callees' added, and its steps flattened (:class:`ExpandedStep`)."""

    strategy: Strategy
    prereqs: tuple[Test, ...]
    steps: tuple[ExpandedStep, ...]
    called: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        return self.strategy.name

    @property
    def params(self) -> tuple[str, ...]:
        return self.strategy.params

    def motions(self) -> tuple[ExpandedStep, ...]:
        """Every step whose action is a motion or a SIMULT, in order (COND
        branches included)."""
        out: list[ExpandedStep] = []

        def walk(steps):
            for s in steps:
                if isinstance(s.action, (Motion, Simult)):
                    out.append(s)
                elif isinstance(s.action, ExpandedCond):
                    for b in s.action.branches:
                        walk(b.steps)
                elif isinstance(s.action, ExpandedRepeat):
                    walk(s.action.steps)

        walk(self.steps)
        return tuple(out)


def _err(message: str, span: SourceSpan | None) -> LamaModelError:
    return LamaModelError(message, span)


def _names(xs) -> str:
    return ", ".join(xs) or "none"


def roles(strategy: Strategy) -> tuple[str | None, str | None]:
    """The strategy's peg and hole: its first argument whose TYPEs are all
    solids and its first whose TYPEs are all holes (None where there is none)."""
    peg = next((p for p in strategy.params if not any(t in HOLE_TYPES for t in strategy.type_of(p))), None)
    hole = next((p for p in strategy.params if all(t in HOLE_TYPES for t in strategy.type_of(p))), None)
    return peg, hole


def type_text(kinds: tuple[str, ...]) -> str:
    return " or ".join(kinds)


class _Expander:
    def __init__(self, library: Mapping[str, Strategy]):
        self.library = library
        self.vars: set[str] = set()
        self.prereqs: list[Test] = []
        self.called: list[str] = []
        self.loops = 0  # REPEATs around the step being expanded

    # --- checks on one strategy's own text ------------------------------------------
    def check_clauses(self, s: Strategy) -> None:
        seen = set()
        for name, kinds in s.types:
            if name not in s.params:
                raise _err(f"expected TYPE to name an argument of {s.name} ({_names(s.params)}), found {name}", s.span)
            if name in seen:
                raise _err(f"expected one TYPE entry for {name}, found a second", s.span)
            seen.add(name)
            for k in kinds:
                if k not in TYPES:
                    raise _err(f"expected a TYPE of {', '.join(TYPES)}, found {k} for {name}", s.span)
        if len(set(s.params)) != len(s.params):
            raise _err(f"expected each argument of {s.name} once, found {_names(s.params)}", s.span)
        if s.reference is not None:
            self.check_relation(s, s.reference, reference=True)
        if s.initial is not None:
            self.check_relation(s, s.initial)

    def check_ref(self, s: Strategy, ref: Ref, reference: bool = False) -> None:
        head = ref.path[0]
        if head in s.params:
            if len(ref.path) > 2:
                raise _err(f"expected ({head} FEATURE) naming one feature, found {ref}", ref.span)
            if len(ref.path) == 2:
                feat = ref.path[1]
                for kind in s.type_of(head):
                    if feat not in TYPE_FEATURES[kind]:
                        raise _err(
                            f"expected a feature of {head}, a {kind} ({', '.join(TYPE_FEATURES[kind])}), found {feat}",
                            ref.span,
                        )
            return
        if head == REFERENCE and reference:
            if len(ref.path) != 2 or ref.path[1] not in REFERENCE_FEATURES:
                raise _err(f"expected (REFERENCE {'|'.join(REFERENCE_FEATURES)}), found {ref}", ref.span)
            return
        if head in CELL_NAMES:
            return
        if len(ref.path) == 1 and head in self.vars:
            return
        extra = " or REFERENCE" if reference else ""
        raise _err(f"expected an argument of {s.name} ({_names(s.params)}){extra}, found {head}", ref.span)

    def check_relation(self, s: Strategy, rel: Relation, reference: bool = False) -> None:
        for a in rel.args:
            if isinstance(a, Relation):
                self.check_relation(s, a, reference)
            elif isinstance(a, Ref):
                self.check_ref(s, a, reference)
            elif not isinstance(a, Direction):  # defensive: the reader builds only these
                raise _err(f"expected a feature path, found {a!r}", rel.span)

    def check_expr(self, s: Strategy, e: Expr, prereq: bool = False) -> Expr:
        if prereq and isinstance(e, (Parameter, Reading, Var)):
            raise _err(
                f"expected a PRE-REQ to compare measures of the cell and numbers, found {e.name}, which is known "
                "only when the strategy runs",
                e.span,
            )
        if isinstance(e, (Quantity, Parameter, Reading)):
            return e
        if isinstance(e, Var):
            if e.name not in self.vars:
                raise _err(
                    f"expected a value: a number, a quoted parameter, a variable an earlier SETQ sets, a reading or "
                    f"a named threshold; found {e.name}, which no earlier SETQ of {s.name} sets",
                    e.span,
                )
            return e
        if isinstance(e, Arith):
            return replace(e, args=tuple(self.check_expr(s, a, prereq) for a in e.args))
        if isinstance(e, Measure):
            if not prereq:
                raise _err(f"expected a measure ({e.name}) only in PRE-REQS, found it in a step", e.span)
            want = MEASURES[e.name]
            args = e.args
            if not args and want == ("peg", "hole"):
                peg, hole = roles(s)
                if peg is None or hole is None:
                    raise _err(
                        f"expected ({e.name} peg hole): {s.name} has no argument of solid TYPE and one of hole TYPE "
                        f"to take them from, found {_names(s.params)}",
                        e.span,
                    )
                args = (peg, hole)
            if len(args) != len(want):
                raise _err(f"expected {len(want)} arguments to {e.name}, found {len(args)}", e.span)
            for a, role in zip(args, want):
                self.check_role(s, a, role, e.span)
            return replace(e, args=args)
        raise _err(f"expected a value, found {e!r}", getattr(e, "span", None))  # defensive

    def check_role(self, s: Strategy, arg: str, role: str, span: SourceSpan | None) -> None:
        if arg not in s.params:
            raise _err(f"expected an argument of {s.name} ({_names(s.params)}), found {arg}", span)
        kinds = s.type_of(arg)
        if role == "hole" and not all(k in HOLE_TYPES for k in kinds):
            raise _err(f"expected a hole argument ({type_text(HOLE_TYPES)}), found {arg}, a {type_text(kinds)}", span)
        if role == "peg" and any(k in HOLE_TYPES for k in kinds):
            raise _err(f"expected a solid argument (not a hole), found {arg}, a {type_text(kinds)}", span)

    def check_test(self, s: Strategy, t: Test, prereq: bool = False) -> Test:
        if isinstance(t, Compare):
            return replace(t, left=self.check_expr(s, t.left, prereq), right=self.check_expr(s, t.right, prereq))
        if isinstance(t, Logic):
            return replace(t, args=tuple(self.check_test(s, a, prereq) for a in t.args))
        if isinstance(t, ContactTest):
            axis = self.axis(t.axis, t.span)
            return replace(t, axis=axis, low=self.check_expr(s, t.low), high=self.check_expr(s, t.high))
        if isinstance(t, Always):
            return t
        if isinstance(t, Predicate):
            if not prereq:
                raise _err(f"expected ({t.name} ...) only in PRE-REQS, found it in a step", t.span)
            roles_, has_amount = PREDICATES[t.name]
            if len(t.args) != len(roles_):
                raise _err(f"expected {len(roles_)} argument{'s' if len(roles_) != 1 else ''} to {t.name}, found {len(t.args)}", t.span)
            for a, role in zip(t.args, roles_):
                self.check_role(s, a, role, t.span)
            amount = self.check_expr(s, t.amount, prereq) if t.amount is not None else None
            return replace(t, amount=amount)
        raise _err(f"expected a test, found {t!r}", getattr(t, "span", None))  # defensive

    @staticmethod
    def axis(name: str, span: SourceSpan | None) -> str:
        name = AXIS_ALIASES.get(name, name)
        if name not in AXES:
            raise _err(f"expected an axis of the strategy's frame ({', '.join(AXES)}), found {name}", span)
        return name

    def motion(self, s: Strategy, m: Motion) -> Motion:
        axis = self.axis(m.axis, m.span)
        if m.amount is None:
            amount: Expr = Parameter("DISTANCE" if m.verb == "CHANGE" else "POSITION", m.span, implied=True)
        else:
            amount = self.check_expr(s, m.amount)
        cond = self.check_test(s, m.condition) if m.condition is not None else None
        return replace(m, axis=axis, amount=amount, condition=cond)

    # --- expansion ---------------------------------------------------------------------
    def expand_body(self, s: Strategy, mapping: dict[str, str], prefix: tuple[str, ...], goals: tuple[Relation, ...],
                    reference: Relation | None, stack: tuple[tuple[str, SourceSpan | None], ...],
                    calls: tuple[SourceSpan | None, ...]) -> list[ExpandedStep]:
        reference = _subst(s.reference, mapping) if s.reference is not None else reference
        return self.steps(s, s.steps, mapping, prefix, goals, reference, stack, calls, top=True)

    def steps(self, s, steps, mapping, prefix, goals, reference, stack, calls, top=False) -> list[ExpandedStep]:
        out: list[ExpandedStep] = []
        tags: dict[str, SourceSpan | None] = {}
        for i, step in enumerate(steps, start=1):
            tag = step.tag if step.tag is not None else str(i)
            if step.tag is not None and top:
                if step.tag in tags:
                    raise _err(f"expected each tag of {s.name} once, found {step.tag} again (first at {tags[step.tag]})", step.span)
                tags[step.tag] = step.span
            if step.such_that is not None:
                self.check_relation(s, step.such_that)
            out.extend(self.step(s, step, tag, mapping, prefix, goals, reference, stack, calls))
        return out

    def step(self, s, step: Step, tag, mapping, prefix, goals, reference, stack, calls) -> list[ExpandedStep]:
        act: Action = step.action
        path = prefix + (tag,)
        such = _subst(step.such_that, mapping) if step.such_that is not None else None

        def one(action) -> list[ExpandedStep]:
            return [ExpandedStep(path, action, such, goals, reference, s.name, step.span, calls)]

        if isinstance(act, Motion):
            return one(self.motion(s, act))
        if isinstance(act, Simult):
            seen: dict[str, SourceSpan | None] = {}
            ms = []
            for m in act.motions:
                mm = self.motion(s, m)
                if mm.axis in seen:
                    raise _err(f"expected each axis once in a SIMULT, found {mm.axis} twice", m.span)
                seen[mm.axis] = m.span
                ms.append(mm)
            return one(replace(act, motions=tuple(ms)))
        if isinstance(act, Setq):
            value = self.check_expr(s, act.value)
            self.vars.add(act.var)
            return one(replace(act, value=value))
        if isinstance(act, Fail):
            return one(act)
        if isinstance(act, Exit):
            if not self.loops:
                raise _err("expected (EXIT) inside a REPEAT, found it outside every REPEAT", act.span)
            return one(act)
        if isinstance(act, Repeat):
            count = self.check_expr(s, act.count)
            self.loops += 1
            inner = self.steps(s, act.steps, mapping, path, goals, reference, stack, calls)
            self.loops -= 1
            return one(ExpandedRepeat(count, tuple(inner), act.span))
        if isinstance(act, Cond):
            branches = []
            for b in act.branches:
                test = self.check_test(s, b.test)
                inner = self.steps(s, b.actions, mapping, path, goals, reference, stack, calls)
                branches.append(ExpandedBranch(test, tuple(inner), b.span))
            return one(ExpandedCond(tuple(branches), act.span))
        if isinstance(act, Call):
            return self.call(s, act, path, such, mapping, goals, reference, stack, calls + (act.span,))
        raise _err(f"expected an action, found {act!r}", step.span)  # defensive

    def call(self, s, c: Call, path, such, mapping, goals, reference, stack, calls) -> list[ExpandedStep]:
        callee = self.library.get(c.name)
        if callee is None:
            raise _err(
                f"expected a motion (CHANGE, MOVE), SETQ, SIMULT, COND or a call of a defined strategy, found "
                f"({c.name} ...); strategies: {_names(sorted(self.library))}",
                c.span,
            )
        chain = [n for n, _ in stack] + [c.name]
        if c.name in (n for n, _ in stack):
            raise _err(f"expected no recursion among strategies, found {' -> '.join(chain)}", c.span)
        if len(c.args) != len(callee.params):
            raise _err(
                f"expected {len(callee.params)} argument{'s' if len(callee.params) != 1 else ''} to {c.name} "
                f"({' '.join(callee.params)}), found {len(c.args)}",
                c.span,
            )
        for i, (arg, param) in enumerate(zip(c.args, callee.params)):
            span = c.arg_spans[i] if i < len(c.arg_spans) else c.span
            if arg not in s.params:
                raise _err(f"expected an argument of {s.name} ({_names(s.params)}), found {arg}", span)
            mine, theirs = s.type_of(arg), callee.type_of(param)
            if "PART" not in theirs and not all(k in theirs for k in mine):
                raise _err(
                    f"expected an argument {c.name} admits as {param} ({type_text(theirs)}), found {arg}, "
                    f"a {type_text(mine)}",
                    span,
                )
        inner_map = {param: mapping.get(arg, arg) for arg, param in zip(c.args, callee.params)}
        self.called.append(c.name)
        self.check_clauses(callee)
        for t in callee.prereqs:
            self.prereqs.append(_subst_test(self.check_test(callee, t, prereq=True), inner_map))
        new_goals = goals + ((such,) if such is not None else ())
        return self.expand_body(callee, inner_map, path, new_goals, reference, stack + ((c.name, c.span),), calls)


def expand(strategy: Strategy, library: Mapping[str, Strategy]) -> Expansion:
    """``strategy`` checked and expanded against the strategies it may call
    (``library``, by name; it may hold ``strategy`` itself)."""
    x = _Expander(library)
    x.check_clauses(strategy)
    own = [x.check_test(strategy, t, prereq=True) for t in strategy.prereqs]
    steps = x.expand_body(strategy, {}, (), (), None, ((strategy.name, strategy.span),), ())
    prereqs: list[Test] = []
    for t in own + x.prereqs:
        if t not in prereqs:
            prereqs.append(t)
    called = tuple(dict.fromkeys(x.called))
    return Expansion(strategy, tuple(prereqs), tuple(steps), called)


# --- substitution of arguments --------------------------------------------------------


def _subst(rel: Relation, mapping: Mapping[str, str]) -> Relation:
    if not mapping:
        return rel
    args = []
    for a in rel.args:
        if isinstance(a, Relation):
            args.append(_subst(a, mapping))
        elif isinstance(a, Ref) and a.path[0] in mapping:
            args.append(replace(a, path=(mapping[a.path[0]],) + a.path[1:]))
        else:
            args.append(a)
    return replace(rel, args=tuple(args))


def _subst_expr(e: Expr, mapping: Mapping[str, str]) -> Expr:
    if isinstance(e, Measure):
        return replace(e, args=tuple(mapping.get(a, a) for a in e.args))
    if isinstance(e, Arith):
        return replace(e, args=tuple(_subst_expr(a, mapping) for a in e.args))
    return e


def _subst_test(t: Test, mapping: Mapping[str, str]) -> Test:
    if not mapping:
        return t
    if isinstance(t, Compare):
        return replace(t, left=_subst_expr(t.left, mapping), right=_subst_expr(t.right, mapping))
    if isinstance(t, Logic):
        return replace(t, args=tuple(_subst_test(a, mapping) for a in t.args))
    if isinstance(t, Predicate):
        amount = _subst_expr(t.amount, mapping) if t.amount is not None else None
        return replace(t, args=tuple(mapping.get(a, a) for a in t.args), amount=amount)
    return t
