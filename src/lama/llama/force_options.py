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
"""

from __future__ import annotations

from dataclasses import dataclass

from lama.llama import names as N
from lama.llama import tree as T
from lama.llama.errors import LlamaSyntaxError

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


__all__ = [
    "BOUND_OPS",
    "NEGATED_OP",
    "PUSH_OPS",
    "WithPlan",
    "check_with",
    "complying_forces",
    "normal_form",
    "plan_with",
    "pushes_own",
]
