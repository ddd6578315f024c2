"""Reading STRATEGY forms (thesis V.1.3, figs. 1.10, 5.3; LANGUAGE.md 7) into
:mod:`lama.strategy.tree` values, and the shipped library.

    (STRATEGY NAME (ARG ...)
      (TYPE (ARG type ...) ...) (OPERATOR op ...) (REFERENCE relation)
      (PRE-REQS test ...) (INITIAL relation)
      (TAG : action SUCH-THAT relation) ... )

The clauses come before the steps, each at most once, all optional.  A step
is ``(TAG : action [SUCH-THAT relation])`` (the thesis's lone ``:``; ``TAG:``
and ``SUCH-THAT:`` are read the same) or a bare action.  Actions:

- ``(CHANGE axis [BY amount] [WITH|WHILE condition])``, ``(MOVE axis [TO
  position] ...)``: an amount on X, Y, Z or G is a length (bare numbers in the
  file's unit), on R, RX, RY, RZ an angle (radians bare);
- ``(SETQ var value)`` (a bare number there is a length), ``(SIMULT motion ...)``,
  ``(COND (test action ...) ...)`` with ``T``, ``(CONTACT? axis min max)``,
  comparisons and AND/OR/NOT as tests and ``(ERROR ["why"])`` as an action;
- ``(REPEAT count action ...)`` and ``(EXIT)``: a loop, for searches (docs/plans.md);
- ``(NAME arg ...)``: a call of a strategy (checked when it is expanded).

Values: numbers and quantities (``(RADIAN 0.1)``, ``(OUNCE 4)``), arithmetic
``(+ a b)``, a quoted ``"name"`` (a :class:`~lama.strategy.tree.Parameter`
the Feedback Planner fills), a named threshold (DETECT-CONTACT, ...), a
reading (``ZPOS``, ``(GETHF ZPOS)``, ``XFORCE``) or a variable set by SETQ.  A
comparison ``(a op b)`` (or ``(op a b)``) gives its bare numbers the
dimension of the other side: a force beside XFORCE (newtons; a torque beside
RFORCE), a length beside ZPOS or a PRE-REQ's length measure.  PRE-REQS hold
comparisons of measures (``(CLEARANCE < 0.01)``, ``((WIDTH OBJ) < MAX-OPENING)``)
and predicates (``(HORIZONTAL HOLE)``, ``(SURFACE-AROUND HOLE d)``).

Names are checked by :func:`lama.strategy.expand.expand`, which every strategy
goes through once the file is read (its calls may name strategies defined
later, and the shipped library).  :func:`library` reads the shipped library
(``lama/strategy/library/library.lama``, which INCLUDEs the rest in the order
a chooser prefers them).
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

from lama.read.builder import _Builder, _err, _symbol
from lama.read.relations import read_relation
from lama.read.sexpr import Keyword, Node, Number, Separator, SList, String, Symbol, to_text
from lama.read.values import scalar
from lama.strategy.expand import expand
from lama.strategy.tree import (
    COMPARISONS, FORCES, MEASURES, TORQUES, OPERATORS, POSITIONS, PREDICATES, READINGS, ROTATIONS, THRESHOLDS,
    Always, Arith, Branch, Call, Compare, Cond, ContactTest, Expr, Fail, Logic, Measure, Motion, Parameter,
    Predicate, Quantity, Reading, Repeat, Exit, Setq, Simult, Step, Strategy, Test, Var,
)
from lama.units import WRAPPERS, Dimension

CLAUSES = ("TYPE", "OPERATOR", "REFERENCE", "PRE-REQS", "INITIAL")
ACTIONS = ("CHANGE", "MOVE", "SETQ", "SIMULT", "COND", "REPEAT", "EXIT", "ERROR")
_ANGLE_AXES = ROTATIONS + ("RZ",)
_LENGTH_MEASURES = tuple(MEASURES)


def _is_marker(node: Node, name: str) -> bool:
    return (isinstance(node, Symbol) and node.name == name) or (isinstance(node, Keyword) and node.name == name)


def _is_number_tree(node: Node) -> bool:
    """A node made only of numbers, PI tokens and unit wrappers (a plain quantity)."""
    if isinstance(node, Number):
        return True
    if isinstance(node, Symbol):
        return node.name.lstrip("+-").startswith("PI")
    if isinstance(node, SList) and node.head in WRAPPERS and len(node.items) == 2:
        return _is_number_tree(node.items[1])
    if isinstance(node, SList) and node.head in ("+", "-", "*", "/"):
        return all(_is_number_tree(i) for i in node.items[1:])
    return False


class _Reader:
    def __init__(self, unit: str, prereq: bool = False):
        self.unit = unit
        self.prereq = prereq

    # --- values --------------------------------------------------------------------
    def expr(self, node: Node, dim: Dimension) -> Expr:
        if _is_number_tree(node):
            return Quantity(scalar(node, dim, self.unit), dim.value, node.span)
        if isinstance(node, String):
            if not node.value.strip():
                raise _err('expected a parameter name in the quotes, found ""', node)
            return Parameter(node.value.strip().upper(), node.span)
        if isinstance(node, Symbol):
            if node.name in READINGS:
                return Reading(node.name, node.span)
            if node.name in THRESHOLDS:
                return Parameter(node.name, node.span)
            if self.prereq and node.name in MEASURES:
                return Measure(node.name, (), node.span)
            return Var(node.name, node.span)
        if isinstance(node, SList) and node.head == "GETHF":
            if len(node.items) != 2 or not isinstance(node.items[1], Symbol) or node.items[1].name not in READINGS:
                raise _err(f"expected (GETHF reading), a reading of {', '.join(READINGS)}, found {to_text(node)}", node)
            return Reading(node.items[1].name, node.items[1].span)
        if isinstance(node, SList) and node.head in ("+", "-", "*", "/"):
            args = node.items[1:]
            if not args or (node.head == "/" and len(args) != 2):
                raise _err(f"expected ({node.head} a b{' ...' if node.head != '/' else ''}), found {to_text(node)}", node)
            if node.head in ("+", "-"):
                return Arith(node.head, tuple(self.expr(a, dim) for a in args), node.span)
            # A product's or quotient's plain numbers are factors; a number with
            # a unit, or a symbolic value, carries the dimension.
            out = []
            for i, a in enumerate(args):
                if _is_number_tree(a):
                    own = WRAPPERS[a.head][0] if isinstance(a, SList) and a.head in WRAPPERS else Dimension.NUMBER
                    out.append(Quantity(scalar(a, own, self.unit), own.value, a.span))
                else:
                    out.append(self.expr(a, dim if (node.head == "*" or i == 0) else Dimension.NUMBER))
            return Arith(node.head, tuple(out), node.span)
        if self.prereq and isinstance(node, SList) and node.head in MEASURES:
            args = tuple(_symbol(a, "an argument name", node) for a in node.items[1:])
            return Measure(node.head, args, node.span)
        if isinstance(node, SList) and node.head in WRAPPERS:
            raise _err(f"expected a number inside ({node.head} ...), found {to_text(node.items[1]) if len(node.items) > 1 else 'nothing'}", node)
        raise _err(
            f"expected a value (a number, a quantity, a quoted \"parameter\", a reading, a named threshold "
            f"or a variable), found {to_text(node)}",
            node,
        )

    @staticmethod
    def _side_dim(node: Node) -> Dimension | None:
        """The dimension a comparison's side gives the numbers across it."""
        name = None
        if isinstance(node, Symbol):
            name = node.name
        elif isinstance(node, SList) and node.head == "GETHF" and len(node.items) == 2 and isinstance(node.items[1], Symbol):
            name = node.items[1].name
        elif isinstance(node, SList) and node.head in MEASURES:
            name = node.head
        if name is None:
            return None
        if name in TORQUES:
            return Dimension.TORQUE
        if name in FORCES.values():
            return Dimension.FORCE
        if name in (POSITIONS[a] for a in ROTATIONS):
            return Dimension.ANGLE
        if name in POSITIONS.values() or name in _LENGTH_MEASURES:
            return Dimension.LENGTH
        return None

    # --- tests ---------------------------------------------------------------------
    def test(self, node: Node) -> Test:
        if isinstance(node, Symbol) and node.name == "T":
            return Always(node.span)
        if not isinstance(node, SList) or not node.items:
            raise _err(f"expected a test, found {to_text(node)}", node)
        head = node.head
        if head in ("AND", "OR", "NOT"):
            args = node.items[1:]
            if not args or (head == "NOT" and len(args) != 1):
                raise _err(f"expected ({head} test{' ...' if head != 'NOT' else ''}), found {to_text(node)}", node)
            return Logic(head, tuple(self.test(a) for a in args), node.span)
        if head == "CONTACT?":
            if len(node.items) != 4:
                raise _err(f"expected (CONTACT? axis min max), found {to_text(node)}", node)
            axis = _symbol(node.items[1], "an axis", node)
            dim = Dimension.ANGLE if axis in _ANGLE_AXES else Dimension.LENGTH
            return ContactTest(axis, self.expr(node.items[2], dim), self.expr(node.items[3], dim), node.span)
        if self.prereq and head in PREDICATES:
            roles, has_amount = PREDICATES[head]
            want = len(roles) + (1 if has_amount else 0)
            if len(node.items) - 1 != want:
                shape = " ".join(["ARG"] * len(roles) + (["distance"] if has_amount else []))
                raise _err(f"expected ({head} {shape}), found {to_text(node)}", node)
            args = tuple(_symbol(a, "an argument name", node) for a in node.items[1:1 + len(roles)])
            amount = self.expr(node.items[-1], Dimension.LENGTH) if has_amount else None
            return Predicate(head, args, amount, node.span)
        items = node.items
        if len(items) == 3 and isinstance(items[1], Symbol) and items[1].name in COMPARISONS:
            left, op, right = items[0], items[1].name, items[2]
        elif len(items) == 3 and isinstance(items[0], Symbol) and items[0].name in COMPARISONS:
            op, left, right = items[0].name, items[1], items[2]
        else:
            what = "a PRE-REQ: (measure op value), (HORIZONTAL ARG), (VERTICAL ARG) or (SURFACE-AROUND ARG distance)" \
                if self.prereq else "a test: (reading op value), (CONTACT? axis min max), T, AND, OR or NOT"
            raise _err(f"expected {what}, found {to_text(node)}", node)
        dim = self._side_dim(left) or self._side_dim(right) or Dimension.NUMBER
        return Compare(op, self.expr(left, dim), self.expr(right, dim), node.span)

    # --- actions -------------------------------------------------------------------
    def motion(self, node: SList) -> Motion:
        verb = node.head
        items = node.items
        if len(items) < 2:
            raise _err(f"expected ({verb} axis {'BY amount' if verb == 'CHANGE' else 'TO position'} ...), found {to_text(node)}", node)
        axis = _symbol(items[1], "an axis", node)
        dim = Dimension.ANGLE if axis in _ANGLE_AXES else Dimension.LENGTH
        amount = None
        mode = None
        cond = None
        i = 2
        word = "BY" if verb == "CHANGE" else "TO"
        if i < len(items) and isinstance(items[i], Symbol) and items[i].name == word:
            if i + 1 >= len(items):
                raise _err(f"expected an amount after {word}, found nothing", items[i])
            amount = self.expr(items[i + 1], dim)
            i += 2
        if i < len(items) and isinstance(items[i], Symbol) and items[i].name in ("WITH", "WHILE"):
            if i + 1 >= len(items):
                raise _err(f"expected a force condition after {items[i].name}, found nothing", items[i])
            mode = items[i].name
            cond = self.test(items[i + 1])
            i += 2
        if i < len(items):
            raise _err(f"expected ({verb} axis [{word} amount] [WITH|WHILE condition]), found {to_text(items[i])}", items[i])
        return Motion(verb, axis, amount, mode, cond, node.span)

    def action(self, node: Node) -> object:
        if not isinstance(node, SList) or node.head is None:
            raise _err(f"expected an action (CHANGE, MOVE, SETQ, SIMULT, COND or a strategy call), found {to_text(node)}", node)
        head = node.head
        if head in ("CHANGE", "MOVE"):
            return self.motion(node)
        if head == "SETQ":
            if len(node.items) != 3:
                raise _err(f"expected (SETQ variable value), found {to_text(node)}", node)
            var = _symbol(node.items[1], "a variable name", node)
            if var in READINGS or var in THRESHOLDS:
                raise _err(f"expected a variable name, found {var}, which is a reading or a named threshold", node.items[1])
            return Setq(var, self.expr(node.items[2], Dimension.LENGTH), node.span)
        if head == "SIMULT":
            ms = []
            for m in node.items[1:]:
                if not isinstance(m, SList) or m.head not in ("CHANGE", "MOVE"):
                    raise _err(f"expected a single-axis motion (CHANGE or MOVE) in SIMULT, found {to_text(m)}", m)
                ms.append(self.motion(m))
            if not ms:
                raise _err("expected (SIMULT motion ...), found no motion", node)
            return Simult(tuple(ms), node.span)
        if head == "COND":
            branches = []
            for b in node.items[1:]:
                if not isinstance(b, SList) or not b.items:
                    raise _err(f"expected a branch (test action ...), found {to_text(b)}", b)
                branches.append(Branch(self.test(b.items[0]), tuple(self.step(a) for a in b.items[1:]), b.span))
            if not branches:
                raise _err("expected (COND (test action ...) ...), found no branch", node)
            return Cond(tuple(branches), node.span)
        if head == "REPEAT":
            if len(node.items) < 3:
                raise _err(f"expected (REPEAT count action ...), found {to_text(node)}", node)
            return Repeat(self.expr(node.items[1], Dimension.NUMBER), tuple(self.step(a) for a in node.items[2:]), node.span)
        if head == "EXIT":
            if len(node.items) != 1:
                raise _err(f"expected (EXIT), found {to_text(node)}", node)
            return Exit(node.span)
        if head == "ERROR":
            if len(node.items) > 2 or (len(node.items) == 2 and not isinstance(node.items[1], String)):
                raise _err(f'expected (ERROR ["why"]), found {to_text(node)}', node)
            return Fail(node.items[1].value if len(node.items) == 2 else "", node.span)
        args = tuple(_symbol(a, "an argument name", node) for a in node.items[1:])
        return Call(head, args, node.span, tuple(a.span for a in node.items[1:]))

    def step(self, node: Node) -> Step:
        if not isinstance(node, SList) or not node.items:
            raise _err(f"expected a step (TAG : action SUCH-THAT relation), found {to_text(node)}", node)
        items = node.items
        if len(items) >= 3 and isinstance(items[0], Symbol) and isinstance(items[1], Separator):
            tag, rest = items[0].name, items[2:]
        elif len(items) >= 2 and isinstance(items[0], Keyword) and items[0].name not in ("SUCH-THAT",):
            tag, rest = items[0].name, items[1:]
        else:
            return Step(None, self.action(node), None, node.span)
        if tag in ACTIONS:
            raise _err(f"expected a tag, found {tag}, which is an action", items[0])
        action = self.action(rest[0])
        such = None
        if len(rest) > 1:
            if not _is_marker(rest[1], "SUCH-THAT") or len(rest) != 3:
                raise _err(f"expected ({tag} : action SUCH-THAT relation), found {to_text(rest[1])}", rest[1])
            such = read_relation(rest[2], self.unit)
        return Step(tag, action, such, node.span)


def _types(node: SList) -> tuple[tuple[str, tuple[str, ...]], ...]:
    out = []
    for entry in node.items[1:]:
        if not isinstance(entry, SList) or len(entry.items) < 2 or not all(isinstance(i, Symbol) for i in entry.items):
            raise _err(f"expected (ARG type ...), such as (PEG CYL), found {to_text(entry)}", entry)
        out.append((entry.items[0].name, tuple(i.name for i in entry.items[1:])))
    return tuple(out)


def read_strategy(node: SList, unit: str, source: str = "") -> Strategy:
    """One STRATEGY form as a :class:`~lama.strategy.tree.Strategy` (shape only)."""
    items = node.items
    name = _symbol(items[1] if len(items) > 1 else None, "the strategy's name", node)
    if len(items) < 3 or not isinstance(items[2], SList) or not all(isinstance(a, Symbol) for a in items[2].items):
        found = to_text(items[2]) if len(items) > 2 else "nothing"
        raise _err(f"expected (STRATEGY {name} (ARG ...) ...), its arguments a list of names, found {found}", items[2] if len(items) > 2 else node)
    params = tuple(a.name for a in items[2].items)
    clauses: dict[str, SList] = {}
    steps: list[Step] = []
    reader = _Reader(unit)
    for item in items[3:]:
        if isinstance(item, SList) and item.head in CLAUSES:
            if steps:
                raise _err(f"expected ({item.head} ...) before the first step", item)
            if item.head in clauses:
                raise _err(f"expected one ({item.head} ...), found a second", item)
            clauses[item.head] = item
            continue
        steps.append(reader.step(item))
    types = _types(clauses["TYPE"]) if "TYPE" in clauses else ()
    operators: tuple[str, ...] = ()
    if "OPERATOR" in clauses:
        operators = tuple(_symbol(o, "a plan operator", clauses["OPERATOR"]) for o in clauses["OPERATOR"].items[1:])
        for o, n in zip(operators, clauses["OPERATOR"].items[1:]):
            if o not in OPERATORS:
                raise _err(f"expected a plan operator ({', '.join(OPERATORS)}), found {o}", n)

    def one_relation(key: str):
        if key not in clauses:
            return None
        c = clauses[key]
        if len(c.items) != 2:
            raise _err(f"expected ({key} relation), found {to_text(c)}", c)
        return read_relation(c.items[1], unit)

    prereqs: tuple[Test, ...] = ()
    if "PRE-REQS" in clauses:
        pr = _Reader(unit, prereq=True)
        prereqs = tuple(pr.test(t) for t in clauses["PRE-REQS"].items[1:])
    if not steps:
        raise _err(f"expected at least one step in the STRATEGY {name}", node)
    return Strategy(name, params, types, one_relation("REFERENCE"), prereqs, one_relation("INITIAL"),
                    tuple(steps), operators, node.span, source)


def _expand_all(b: _Builder) -> None:
    """Every STRATEGY the load read, expanded against the library and the rest."""
    known = {**library(), **b.strategies}
    for s in b.strategies.values():
        expand(s, known)


def read_strategy_form(b: _Builder, node: SList) -> None:
    """The STRATEGY form's handler (:data:`lama.read.model.FORMS`)."""
    s = read_strategy(node, b.unit, node.span.file if node.span else "")
    if s.name in b.strategies:
        raise _err(f"expected a new strategy name, found {s.name}, already defined at {b.strategies[s.name].span}", node.items[1])
    b.strategies[s.name] = s
    if _expand_all not in b.finishers:
        b.finishers.append(_expand_all)


#: The shipped library's index, which INCLUDEs its files in the chooser's order.
LIBRARY_INDEX = ("strategy", "library", "library.lama")


def library_path() -> Path:
    return Path(str(resources.files("lama").joinpath(*LIBRARY_INDEX)))


@lru_cache(maxsize=1)
def library() -> Mapping[str, Strategy]:
    """The shipped strategies, by name, in the order the chooser prefers them;
    each read and expanded once (an error in them is LAMA's, but is reported at
    its place in the library's file all the same)."""
    b = _Builder(MappingProxyType({"STRATEGY": read_strategy_form}))
    b.read_file(library_path(), None)
    strategies = dict(b.strategies)
    for s in strategies.values():
        expand(s, strategies)
    return MappingProxyType(strategies)


def strategies_with_library(user: Mapping[str, Strategy]) -> dict[str, Strategy]:
    """The library and ``user``'s strategies: the user's first (a chooser
    prefers them), a user's shadowing the library's of the same name."""
    lib = library()
    return {**dict(user), **{k: v for k, v in lib.items() if k not in user}}


__all__ = ["library", "library_path", "read_strategy", "read_strategy_form", "strategies_with_library"]
