"""What a motion's WITH makes true: its force option, read as destinations,
compliances and stop conditions (thesis appendix 1; docs/semantics.md 3).

Appendix 1 (thesis l. 5869-5883): "The force-option is a boolean combination
of force tests.  Each force test specifies a condition {<, >, =} on a force
parameter {xforce, yforce, zforce, rforce} and a threshold ... WITH indicates
that the arm should move in such a way as to make the force condition true.
In that case, the position specification is optional and serves as a maximum
rather than a desired value."  So a WITH may hold AND, OR and NOT of tests
with ``<``, ``>``, ``=`` (and LAMA's ``<=``, ``>=``).  The thesis itself only
writes ANDs of ``=`` tests (figs. 1.10, 5.3, 5.12); the rest is the project's
reading, :func:`plan_with`:

1. NOT is pushed onto the tests (De Morgan), flipping ``<`` to ``>=``, ``<=``
   to ``>``, ``>`` to ``<=`` and ``>=`` to ``<``.  ``(NOT (F = t))`` names no
   force to move to and is refused at its position.
2. The condition is then a conjunction of clauses, tests and ORs.  A test on
   the moving axis's own force is its destination (``own``): ``=``, ``>``,
   ``>=`` t push until the force's magnitude reaches |t|; ``<``, ``<=`` t move
   while it is below t.  A test on another axis's force makes that axis comply
   (``comply``).  An OR is a stop condition (``stops``): the motion ends as
   soon as it holds, and no axis complies for it.

The reader checks a WITH's shape with :func:`check_with` and whether it may
leave out its distance with :func:`pushes_own`; the checker finds the axes it
makes comply with :func:`complying_forces`; the interpreter resolves the plan's
thresholds (:mod:`lama.llama.interpreter`).  Errors are
:class:`~lama.llama.errors.LlamaSyntaxError` at the test or the NOT at fault.

What a threshold's *value* must be is decided here once, for the checker
(:mod:`lama.llama.infer`, when the text fixes the value: exit 2) and the
interpreter (when it does not: exit 1) alike; each rule raises a
:class:`Refusal` at the sub-form at fault:

- :func:`threshold_si`: a force test's threshold is a force, a torque's a
  torque (a force standing for its torque at :data:`lama.units.TORQUE_LEVER`).
- :func:`magnitude_threshold`: a test that reads a force's magnitude (every
  test after WHILE, an own-axis bound ``<``/``<=`` after WITH, a stop
  condition's ``<``, ``<=``, ``>``, ``>=``) has a threshold of at least 0 (a
  negative one is never or always passed, whatever the force: a sign mistake).
- :func:`comply_range` and :func:`intersect_range`: a complying axis's range
  (docs/semantics.md 3: a limit t < 0 and a press to 0 are refused; the tests
  of one axis must agree).
- :func:`push_target`: an own-axis push, its force, its direction when the
  distance is left out (t = 0 refused; the pushes share a sign) and its
  bounds above it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lama.errors import SourceSpan
from lama.llama import names as N
from lama.llama import tree as T
from lama.llama import values as V
from lama.llama.errors import LlamaSyntaxError
from lama.units import TORQUE_LEVER, Dimension

#: A test's operator under NOT (``=`` has none: NOT (F = t) is refused after WITH).
NEGATED_OP: dict[str, str] = {"<": ">=", "<=": ">", ">": "<=", ">=": "<"}
#: The operators that make an own-axis test a push (a force to reach), and the
#: bounds (a force to stay below).
PUSH_OPS: frozenset[str] = frozenset(("=", ">", ">="))
BOUND_OPS: frozenset[str] = frozenset(("<", "<="))


@dataclass(frozen=True)
class WithPlan:
    """A WITH's condition read for a motion of ``axis``: its tests on that axis's
    own force (``own``), on other axes' forces (``comply``) and its OR clauses
    (``stops``), NOT already pushed onto the tests."""

    own: tuple[T.ForceTest, ...]
    comply: tuple[T.ForceTest, ...]
    stops: tuple[T.ForceOr, ...]


def normal_form(cond: T.ForceCondition, negate: bool = False) -> T.ForceCondition:
    """``cond`` (negated when ``negate``) with NOT pushed onto its tests and the
    tests' operators flipped; raises at a NOT of an ``=`` test."""
    if isinstance(cond, T.ForceTest):
        if not negate:
            return cond
        if cond.op == "=":
            raise LlamaSyntaxError(
                f"expected after WITH a condition the arm can move to make true, found NOT of ({cond.force} = ...), "
                f"which names no force to reach; write ({cond.force} < t) or ({cond.force} > t)", cond.span)
        return T.ForceTest(cond.force, NEGATED_OP[cond.op], cond.threshold, cond.span)
    if isinstance(cond, T.ForceNot):
        return normal_form(cond.item, not negate)
    items = tuple(normal_form(i, negate) for i in cond.items)
    conjunction = isinstance(cond, T.ForceAnd) != negate
    return T.ForceAnd(items, cond.span) if conjunction else T.ForceOr(items, cond.span)


def _clauses(cond: T.ForceCondition) -> list[T.ForceTest | T.ForceOr]:
    if isinstance(cond, T.ForceAnd):
        return [c for i in cond.items for c in _clauses(i)]
    if isinstance(cond, T.ForceOr) and len(cond.items) == 1:
        return _clauses(cond.items[0])
    assert isinstance(cond, (T.ForceTest, T.ForceOr))
    return [cond]


def plan_with(cond: T.ForceCondition, axis: str) -> WithPlan:
    """The plan of ``(... axis ... WITH cond)`` (the module notes)."""
    own_force = N.AXIS_FORCE[N.canonical_axis(axis)]
    own, comply, stops = [], [], []
    for c in _clauses(normal_form(cond)):
        if isinstance(c, T.ForceOr):
            stops.append(c)
        elif N.canonical_force(c.force) == own_force:
            own.append(c)
        else:
            comply.append(c)
    return WithPlan(tuple(own), tuple(comply), tuple(stops))


def check_with(cond: T.ForceCondition, axis: str) -> WithPlan:
    """Check a WITH's condition for a motion of ``axis`` (the reader's check):
    any boolean combination of force tests but a NOT of an ``=`` test."""
    return plan_with(cond, axis)


def pushes_own(cond: T.ForceCondition | None, axis: str) -> bool:
    """Whether a WITH gives ``axis`` a force to push to (an ``=``, ``>`` or
    ``>=`` test of its own force among its clauses): then its distance may be
    left out (it pushes at most to the axis's limit)."""
    if cond is None:
        return False
    return any(t.op in PUSH_OPS for t in plan_with(cond, axis).own)


def complying_forces(cond: T.ForceCondition, axis: str) -> tuple[T.ForceTest, ...]:
    """The tests of a WITH that make another axis than ``axis`` comply."""
    return plan_with(cond, axis).comply


# --- what a threshold's value must be -----------------------------------------------------------


class Refusal(Exception):
    """A threshold's value that no motion can be made of, at ``span``: the
    checker raises it as a :class:`~lama.llama.errors.LlamaSyntaxError`, the
    interpreter as a run-time error."""

    def __init__(self, message: str, span: SourceSpan | None):
        super().__init__(message)
        self.message = message
        self.span = span


def unit_of(force: str) -> str:
    """The unit a force's thresholds are said in: N, or N m for a torque."""
    return "N m" if N.canonical_force(force) in N.TORQUE_FORCES else "N"


def threshold_dimensions(force: str) -> frozenset[Dimension]:
    """The dimensions a threshold of ``force`` may have (NUMBER: a plain number)."""
    if N.canonical_force(force) in N.TORQUE_FORCES:
        return frozenset((Dimension.TORQUE, Dimension.FORCE, Dimension.NUMBER))
    return frozenset((Dimension.FORCE, Dimension.NUMBER))


def threshold_si(v, force: str, unit: str) -> float:
    """A force test's threshold in SI: a force in newtons, or for a torque
    (:data:`lama.llama.names.TORQUE_FORCES`) a torque in newton-metres, where a
    force stands for its torque at :data:`lama.units.TORQUE_LEVER`
    (docs/semantics.md 9).  Raises :class:`lama.llama.values.ValueFault`."""
    what = f"the threshold of {force}"
    if N.canonical_force(force) in N.TORQUE_FORCES:
        if isinstance(v, V.Quantity) and v.dim is Dimension.FORCE:
            return V.as_si(v, Dimension.FORCE, unit, what) * TORQUE_LEVER
        return V.as_si(v, Dimension.TORQUE, unit, what)
    return V.as_si(v, Dimension.FORCE, unit, what)


def _at(t: T.ForceTest) -> SourceSpan | None:
    return t.threshold.span or t.span


def magnitude_threshold(t: T.ForceTest, value: float) -> None:
    """Refuse a negative threshold of a test that reads its force's magnitude
    (docs/semantics.md 2): ``|F| < t`` is then never true and ``|F| > t``
    always, whatever the force."""
    if value < 0:
        axis = N.FORCE_AXIS[N.canonical_force(t.force)]
        raise Refusal(f"expected a threshold of at least 0 for ({t.force} {t.op} ...), found {value:.6g} "
                      f"{unit_of(t.force)}: the test reads the magnitude of {axis}'s force, so a negative "
                      "threshold is never (or always) passed", _at(t))


def comply_range(t: T.ForceTest, value: float) -> tuple[float, float]:
    """The signed forces a complying axis holds for one WITH test (docs/semantics.md 3)."""
    u = unit_of(t.force)
    if t.op == "=":
        return value, value
    if t.op in BOUND_OPS:
        if value < 0:
            raise Refusal(f"expected a bound of at least 0 for ({t.force} {t.op} ...) to comply within, "
                          f"found {value:.6g} {u}", _at(t))
        return -value, value
    if value == 0:
        raise Refusal(f"expected a force other than 0 for ({t.force} {t.op} ...), found 0 {u}: "
                      "its sign is the direction to press in", _at(t))
    return (value, math.inf) if value > 0 else (-math.inf, value)


def range_text(lo: float, hi: float, unit: str) -> str:
    if lo == hi:
        return f"{lo:.6g} {unit}"
    return f"{lo:.6g}..{hi:.6g} {unit}"


def intersect_range(axis: str, before: tuple[float, float] | None, new: tuple[float, float],
                    t: T.ForceTest) -> tuple[float, float]:
    """``new`` (test ``t``'s range for complying ``axis``) within the range its
    earlier tests left (``before``, None for the first); an empty intersection
    is refused at ``t``."""
    if before is None:
        return new
    (plo, phi), (lo, hi) = before, new
    if max(lo, plo) > min(hi, phi):
        u = unit_of(t.force)
        raise Refusal(f"expected forces for {axis} to hold that agree, found "
                      f"{range_text(plo, phi, u)} and {range_text(lo, hi, u)}", t.span)
    return max(lo, plo), min(hi, phi)


def push_target(axis: str, pushes, bounds, has_distance: bool, condition_span=None) -> tuple[float | None, int | None]:
    """An own-axis WITH's push: ``pushes`` and ``bounds`` are ``(value, test)``
    of its ``=``/``>``/``>=`` and ``<``/``<=`` tests, a value None where it is
    not known (the checker's partial knowledge).  Returns the force to push to
    (the largest magnitude; None when unknown or there are no pushes) and,
    without a distance, the sign of the direction (None when unknown).
    Refuses: no push force but 0 without a distance, pushes of both signs
    without one, and a bound at or below the push (its test reads the same
    force, so the push could never be reached)."""
    known = [(v, t) for v, t in pushes if v is not None]
    push = max((abs(v) for v, _ in known), default=None)
    direction = None
    if pushes and not has_distance:
        signed = [(v, t) for v, t in known if v != 0]
        if signed and any((v > 0) != (signed[0][0] > 0) for v, _ in signed):
            v, t = next((v, t) for v, t in signed if (v > 0) != (signed[0][0] > 0))
            raise Refusal(f"expected the forces {axis} pushes to to share a sign (its direction), found "
                          f"{signed[0][0]:.6g} and {v:.6g} {unit_of(t.force)}", t.span or condition_span)
        if len(known) == len(pushes) and not signed:
            v, t = known[0]
            raise Refusal(f"expected a force other than 0 to push {axis} to, found {v + 0.0:.6g} {unit_of(t.force)}: "
                          "without a distance its sign is the direction to push in", _at(t))
        if signed:
            direction = 1 if signed[0][0] > 0 else -1
    if push is not None:
        for v, t in bounds:
            if v is not None and v <= push:
                raise Refusal(f"expected ({t.force} {t.op} ...) above the {push:.6g} {unit_of(t.force)} "
                              f"{axis} pushes to, found {v:.6g}", t.span)
    if len(known) != len(pushes):
        push = None
    return push, direction


__all__ = [
    "BOUND_OPS",
    "Refusal",
    "comply_range",
    "intersect_range",
    "magnitude_threshold",
    "push_target",
    "range_text",
    "threshold_dimensions",
    "threshold_si",
    "unit_of",
    "NEGATED_OP",
    "PUSH_OPS",
    "WithPlan",
    "check_with",
    "complying_forces",
    "normal_form",
    "plan_with",
    "pushes_own",
]
