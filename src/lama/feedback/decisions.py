"""Deciding the predicted errors of a compiled program (thesis V.3.2, V.6; LANGUAGE.md 7).

"Whenever a possible error is detected the user is informed of it and given
three choices: (1) declare the error unlikely and have it be ignored, (2)
declare it fatal and have it generate an error or (3) specify a corrective
action.  Corrective actions currently have to be specified in the strategy
language" (V.3.2).  The user's choices are ``(DECIDE step-path IGNORE)``,
``(DECIDE step-path FATAL)`` and ``(DECIDE step-path (CORRECT statement ...))``
forms (:class:`lama.strategy.plan.Decision`, read by :mod:`lama.read.plan`),
in the plan's files or in a decisions file (``lama compile --decisions FILE``).

A *predicted error* (:class:`PredictedError`) is a branch the Feedback Planner
writes for an outcome it predicts and that the strategy does not want:

- ``accidental contact``: a contact of a motion's contact history that is not
  desired (V.2.2), tested ``((CONTACT? axis lo hi) (ERROR ...))``;
- ``jam``: MATE's turn into line stopping on a contact before it is done;
- ``hooked``: MATE's two probes stopping together, the peg's rim hooked on the
  mouth's edge (../shared/PHYSICS.md).

**Defaults** (where no DECIDE names the error, and the output lists it as
undecided): an accidental contact and a jam are FATAL -- the planner cannot
know that a contact it did not ask for is harmless -- and the hook is CORRECT,
with the planner's own correction (back off along the axis by a few
clearances and probe again, PHYSICS.md).

What each decision writes: FATAL the branch with ``(ERROR "...")``; CORRECT
the branch with the user's statements in place of the ERROR (or, by default
for the hook, the planner's); IGNORE drops the error branch -- where the test
it is in ends with a default ``(T (ERROR ...))`` (a landing's), the branch is
kept with nothing in it, so the ignored contact is let through rather than
caught by the default.

**Step paths** (LANGUAGE.md 6): ``(PLAN step tag ...)``, the step by its
position (from 1) or its tag, then the strategy steps by their tags (an
untagged one by its position, from 1); a step that calls a strategy may also
be named by the strategy's name: ``(PIN-INTO-BLOCK 1 DROP LANDING)`` and
``(PIN-INTO-BLOCK 1 DROP-INTO LANDING)`` name the same step.  A shorter path
decides every predicted error inside it; the longest path that covers an error
decides it.  A path that names no step of the plan's expansion, or under which
no error is predicted, is the user's mistake (exit 2 at the path).

**Corrective statements** are written in the strategy language and run in the
strategy's frame: CHANGE and MOVE with their distances (a corrective action is
not planned: its distance must be given), WITH or WHILE; a motion with neither
is guarded by DETECT-CONTACT (it has no contact history, so a contact is
possible, V.3.2); SETQ, SIMULT, COND with ERROR.  Thresholds are numbers in
newtons or the preamble's named ones, at most EMERGENCY-STOP.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

from lama.errors import LamaModelError, SourceSpan
from lama.feedback.parameters import Thresholds, program_number
from lama.llama import tree as T
from lama.strategy import tree as S
from lama.strategy.expand import Expansion
from lama.strategy.plan import Decision, Plan, PlanStep

#: The decision of each kind of predicted error where no DECIDE gives one.
DEFAULTS = {"accidental contact": "FATAL", "jam": "FATAL", "hooked": "CORRECT"}


@dataclass(frozen=True)
class PredictedError:
    """One predicted error: its step path (``(PIN-INTO-BLOCK 1 DROP SHIFT)``), its
    kind (:data:`DEFAULTS`), what is predicted (in the cell's unit), the
    default decision, the decision applied and the DECIDE that gave it (None:
    the default)."""

    path: str
    kind: str
    what: str
    default: str
    decision: str
    decided_at: SourceSpan | None = field(default=None, compare=False)

    @property
    def decided(self) -> bool:
        return self.decided_at is not None

    def to_dict(self) -> dict:
        return {"path": self.path, "kind": self.kind, "what": self.what, "default": self.default,
                "decision": self.decision, "decided": self.decided,
                "decided_at": None if self.decided_at is None else str(self.decided_at)}


@dataclass(frozen=True)
class Applied:
    """What the code generator writes for one predicted error: ``kind`` (IGNORE,
    FATAL, CORRECT) and, for a user's CORRECT, the LLAMA statements (None: the
    planner's own, the default)."""

    kind: str
    statements: tuple[T.Expr, ...] | None = None


def _callee(expansion: Expansion, prefix: tuple[str, ...]) -> str | None:
    """The strategy the step at ``prefix`` calls (None: it calls none)."""
    inner = [s for s in expansion.steps if s.path[:len(prefix)] == prefix and len(s.path) > len(prefix)]
    direct = [s for s in inner if len(s.path) == len(prefix) + 1]
    return (direct or inner)[0].strategy if inner else None


def _canonical(d: Decision, expansion: Expansion) -> tuple[str, ...]:
    """The DECIDE's strategy-step tags as the expansion's own (a called strategy's
    name read as the tag of the step that calls it)."""
    out: list[str] = []
    for t in d.path.tags:
        prefixes = {s.path[:len(out) + 1] for s in expansion.steps if len(s.path) > len(out) and s.path[:len(out)] == tuple(out)}
        match = next((p for p in prefixes if p[-1] == t), None)
        if match is None:
            match = next((p for p in sorted(prefixes) if _callee(expansion, p) == t), None)
        if match is None:
            known = sorted({" ".join(p[-1:]) for p in prefixes} | {c for p in prefixes if (c := _callee(expansion, p))})
            owner = _callee(expansion, tuple(out)) if out else expansion.name
            raise LamaModelError(
                f"expected a step of {owner} after ({' '.join((d.path.plan, str(d.path.step), *out))}) in {d.path}, "
                f"one of {', '.join(known) or 'none'}, found {t}", d.path.span or d.span)
        out.append(match[-1])
    return tuple(out)


class StepDecisions:
    """The DECIDEs of one plan step, resolved against its expansion, and the
    predicted errors decided so far."""

    def __init__(self, where: str, resolved: Iterable[tuple[tuple[str, ...], Decision]], unit: str,
                 thresholds: Thresholds):
        self.where = where  # "(PLAN step)"
        self.resolved = tuple(resolved)
        self.unit, self.thresholds = unit, thresholds
        self.errors: list[PredictedError] = []
        self.used: set[int] = set()

    def path(self, tags: tuple[str, ...]) -> str:
        return self.where[:-1] + "".join(" " + t for t in tags) + ")"

    def decide(self, tags: tuple[str, ...], kind: str, what: str) -> Applied:
        """The decision for a predicted error at the strategy step ``tags``; records it."""
        best: tuple[int, Decision] | None = None
        for i, (prefix, d) in enumerate(self.resolved):
            if tags[:len(prefix)] == prefix and (best is None or len(prefix) > len(self.resolved[best[0]][0])):
                best = (i, d)
        if best is None:
            applied = Applied(DEFAULTS[kind])
            self.errors.append(PredictedError(self.path(tags), kind, what, DEFAULTS[kind], applied.kind))
            return applied
        i, d = best
        self.used.add(i)
        statements = correct_statements(d.correct, self.unit, self.thresholds) if d.kind == "CORRECT" else None
        self.errors.append(PredictedError(self.path(tags), kind, what, DEFAULTS[kind], d.kind, d.span or d.path.span))
        return Applied(d.kind, statements)

    def unused(self) -> tuple[Decision, ...]:
        return tuple(d for i, (_, d) in enumerate(self.resolved) if i not in self.used)


class PlanDecisions:
    """Every DECIDE given for a plan (the plan's files' and a decisions file's)."""

    def __init__(self, plan: Plan, decisions: Iterable[Decision] = ()):
        self.plan = plan
        self.by_step: dict[int, list[Decision]] = {}
        seen: dict = {}
        for d in decisions:
            if d.path.plan != plan.name:
                raise LamaModelError(f"expected a step path of the plan {plan.name}, found {d.path} (of {d.path.plan})",
                                     d.path.span or d.span)
            try:
                step = plan.step(d.path.step)
            except KeyError:
                keys = ", ".join(str(s.index) + (f" ({s.tag})" if s.tag else "") for s in plan.steps)
                raise LamaModelError(f"expected a step of {plan.name} ({keys}), found {d.path.step} in {d.path}",
                                     d.path.span or d.span) from None
            key = (step.index, d.path.tags)
            if key in seen:
                raise LamaModelError(f"expected one decision for {d.path}, found a second (the first is at "
                                     f"{seen[key]})", d.span)
            seen[key] = d.span
            self.by_step.setdefault(step.index, []).append(d)
        self.steps: list[StepDecisions] = []

    def for_step(self, step: PlanStep, where: str, expansion: Expansion, unit: str,
                 thresholds: Thresholds) -> StepDecisions:
        resolved = []
        canon: dict[tuple[str, ...], Decision] = {}
        for d in self.by_step.get(step.index, ()):
            tags = _canonical(d, expansion)
            if tags in canon:
                raise LamaModelError(f"expected one decision for {where[:-1]}{''.join(' ' + t for t in tags)}), "
                                     f"found a second (the first is at {canon[tags].span})", d.span)
            canon[tags] = d
            resolved.append((tags, d))
        sd = StepDecisions(where, resolved, unit, thresholds)
        self.steps.append(sd)
        return sd

    def check_used(self) -> None:
        """A DECIDE under which no error was predicted is refused, with the paths
        that do have one."""
        errors = [e for s in self.steps for e in s.errors]
        for s in self.steps:
            for d in s.unused():
                paths = ", ".join(dict.fromkeys(e.path for e in errors)) or "none"
                raise LamaModelError(f"expected a step path with a predicted error (the predicted errors are at: "
                                     f"{paths}), found {d.path}, under which none is predicted", d.path.span or d.span)


# --- corrective statements ------------------------------------------------------------

#: What the named thresholds of a strategy are called in the program's preamble.
_THRESHOLD_NAMES = {"MAINTAIN-CONTACT": "CONTACT-FORCE"}


def correct_statements(steps: tuple[S.Step, ...], unit: str, thresholds: Thresholds) -> tuple[T.Expr, ...]:
    """The LLAMA statements of a CORRECT's strategy-language statements (the
    module notes); a statement that cannot be written is a LamaModelError at
    its place."""
    return tuple(_statement(s.action, unit, thresholds) for s in steps)


def _statement(a, unit: str, th: Thresholds) -> T.Expr:
    if isinstance(a, S.Motion):
        return _motion(a, unit, th)
    if isinstance(a, S.Setq):
        return T.SetQ(a.var, _value(a.value, unit, "length", a.span))
    if isinstance(a, S.Simult):
        return T.Simult(tuple(_motion(m, unit, th) for m in a.motions))
    if isinstance(a, S.Cond):
        return T.Cond(tuple(T.Clause(_test(b.test, unit, th), tuple(_statement(x.action, unit, th) for x in b.actions))
                            for b in a.branches))
    if isinstance(a, S.Fail):
        return T.Error(T.Str(a.message) if a.message else None)
    what = {S.Call: "a call of another strategy", S.Repeat: "a REPEAT", S.Exit: "an EXIT"}.get(type(a), repr(a))
    raise LamaModelError(f"expected a motion, SETQ, SIMULT, COND or ERROR in a corrective action, found {what} "
                         "(not written into a corrective action yet)", getattr(a, "span", None))


def _motion(m: S.Motion, unit: str, th: Thresholds) -> T.Motion:
    if m.amount is None or (isinstance(m.amount, S.Parameter) and m.amount.implied):
        raise LamaModelError(f"expected the distance of the corrective {m.verb} {m.axis} (a corrective action is not "
                             "planned: give its BY or TO), found none", m.span)
    dim = "angle" if m.axis in S.ROTATIONS else "length"
    amount = _value(m.amount, unit, dim, m.span)
    if m.mode is None:
        return T.Motion(m.verb, m.axis, amount, "WHILE",
                        T.ForceTest(S.FORCES[m.axis], "<", T.Var("DETECT-CONTACT")))
    return T.Motion(m.verb, m.axis, amount, m.mode, _force_condition(m.condition, unit, th, m.span))


def _force_condition(c, unit: str, th: Thresholds, span) -> T.ForceCondition:
    if isinstance(c, S.Logic):
        parts = tuple(_force_condition(x, unit, th, span) for x in c.args)
        return T.ForceAnd(parts) if c.op == "AND" else T.ForceOr(parts) if c.op == "OR" else T.ForceNot(parts[0])
    if isinstance(c, S.Compare) and isinstance(c.left, S.Reading) and c.left.name in S.FORCES.values():
        return T.ForceTest(c.left.name, c.op, _threshold(c.right, th, c.span or span))
    raise LamaModelError(f"expected a force test (FORCE op threshold) in a corrective motion, found {c!r}",
                         getattr(c, "span", None) or span)


def _threshold(v, th: Thresholds, span) -> T.Expr:
    es = th.value("EMERGENCY-STOP")
    names = {d.name for d in th.decisions}
    if isinstance(v, S.Quantity) and v.dimension in ("force", "torque", "number"):
        if abs(v.value) > es:
            raise LamaModelError(f"expected a threshold of at most EMERGENCY-STOP ({es:.6g} N), found "
                                 f"{v.value:.6g} N", v.span or span)
        return T.Num(round(float(v.value), 6) + 0.0)
    if isinstance(v, S.Parameter) and not v.implied:
        name = _THRESHOLD_NAMES.get(v.name, v.name)
        if name not in names:
            raise LamaModelError(f"expected a threshold the program sets ({', '.join(sorted(names))}), found "
                                 f"{v.name}", v.span or span)
        return T.Var(name)
    if isinstance(v, S.Arith) and v.op == "-" and len(v.args) == 1:
        return T.Call("-", (_threshold(v.args[0], th, span),))
    raise LamaModelError(f"expected a threshold (newtons, or one the program sets), found {v!r}",
                         getattr(v, "span", None) or span)


def _value(v, unit: str, dim: str, span) -> T.Expr:
    if isinstance(v, S.Quantity):
        if v.dimension == "angle":
            return T.Quantity("RADIAN", T.Num(program_number(v.value, "angle", unit)))
        if v.dimension == "length":
            return T.Num(program_number(v.value, "length", unit))
        if v.dimension == "number":
            return T.Num(round(float(v.value), 6) + 0.0)  # a plain factor, as written
        raise LamaModelError(f"expected a {dim}, found a {v.dimension}", v.span or span)
    if isinstance(v, S.Var):
        return T.Var(v.name)
    if isinstance(v, S.Reading):
        return T.GetHF(v.name)
    if isinstance(v, S.Arith):
        return T.Call(v.op, tuple(_value(x, unit, dim, span) for x in v.args))
    raise LamaModelError(f"expected a value a corrective action can compute, found {getattr(v, 'name', v)!r} "
                         "(a parameter is planned only for a strategy's own steps)", getattr(v, "span", None) or span)


def _test(t, unit: str, th: Thresholds) -> T.Expr:
    if isinstance(t, S.Always):
        return T.Bool(True)
    if isinstance(t, S.ContactTest):
        dim = "angle" if t.axis in S.ROTATIONS else "length"
        return T.Contact(t.axis, _value(t.low, unit, dim, t.span), _value(t.high, unit, dim, t.span))
    if isinstance(t, S.Logic):
        parts = tuple(_test(x, unit, th) for x in t.args)
        return T.And(parts) if t.op == "AND" else T.Or(parts) if t.op == "OR" else T.Call("NOT", parts)
    if isinstance(t, S.Compare):
        def side(x):
            if isinstance(x, S.Reading) and x.name in S.FORCES.values():
                return T.GetHF(x.name)
            if isinstance(x, S.Quantity) and x.dimension in ("force", "torque"):
                return T.Num(round(float(x.value), 6) + 0.0)
            if isinstance(x, S.Parameter) and not x.implied:
                return _threshold(x, th, t.span)
            return _value(x, unit, "length", t.span)
        return T.Call(t.op, (side(t.left), side(t.right)))
    raise LamaModelError(f"expected a test, found {t!r}", getattr(t, "span", None))


__all__ = ["Applied", "DEFAULTS", "PlanDecisions", "PredictedError", "StepDecisions", "correct_statements"]
