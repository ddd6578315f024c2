"""What a LLAMA program's text fixes about its values, checked before it runs.

LANGUAGE.md 9: exit 2 when the input is wrong, 1 when the job ran and failed.
A run-time type error (a length where a force is tested) is exit 1 when the
value is only known as the program runs (docs/language.md); but where the text
itself fixes it, the program is wrong before anything moves, and
:func:`check_values` refuses it (a :class:`~lama.llama.errors.LlamaSyntaxError`
at the offending sub-form, exit 2) with the interpreter's own rules and words:
the arithmetic's (:mod:`lama.llama.values`) and the thresholds'
(:mod:`lama.llama.force_options`).

An expression is evaluated abstractly, to one of:

- its value, when the text fixes it (numbers, strings, T/NIL, unit wrappers,
  arithmetic of such, a variable every binding of which gives that value);
- a :class:`Shape`: a number of a known dimension (a plain number, a length,
  an angle, a force, a torque) or a triple of one, its value not known
  (``(GETHF XFORCE)`` is a force; ``(INCH A)`` a length);
- ``None``: nothing known (a call of the program's functions, a COND ...).

Variables are dynamically scoped (thesis appendix 1's MacLisp), so a name is
known only from all its bindings at once: a name that is a DEFUN parameter or
a PROG variable anywhere is not known (its value comes from the run); else its
value is that of every SETQ of it (and of its predefined value), when they
agree; else their common dimension, when they share one.  Whatever the run
does, the name then holds one of those values or none (and reading it unbound
is a run-time error of its own).  A SETQ whose value reads the name itself is
not known.

What is checked, each where the interpreter would refuse it:

- unit wrappers take plain numbers; ``+ - * /`` and comparisons their
  dimension rules (a divisor other than 0 when it is known);
- a motion's amount is a length (X Y Z G VG) or an angle (rotations);
  CONTACT?'s bounds too;
- a force test's threshold is a force, a torque's a torque (or a force);
  :func:`lama.llama.force_options.magnitude_threshold`, ``comply_range``,
  ``intersect_range`` and ``push_target`` on the values known, over the whole
  statement (a SIMULT's complying axes intersect);
- no axis of a statement both moves and complies (docs/semantics.md 3.5);
- EMERGENCY-STOP is set to a positive force, LOCAL-REFF to a reff.

Whether LOCAL-REFF maps the axes elsewhere does not matter to any of these: its
signed permutation keeps a force's dimension, the agreement of one axis's
tests and the set of clashing axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lama.llama import names as N
from lama.llama import tree as T
from lama.llama import values as V
from lama.llama import force_options as F
from lama.llama.errors import LlamaSyntaxError
from lama.llama.printer import expression_text
from lama.units import TORQUE_LEVER, WRAPPERS, Dimension


@dataclass(frozen=True)
class Shape:
    """A value the text fixes in dimension only: a number of ``dim`` (NUMBER: a
    plain number), or a triple of ``dim`` when ``triple``."""

    dim: Dimension
    triple: bool = False

    def text(self) -> str:
        if self.triple:
            return "a plain triple" if self.dim is Dimension.NUMBER else f"a triple of {self.dim.value}s"
        return V.a_dimension(self.dim)


#: How many variables deep a value is followed (A set from B set from C ...);
#: beyond, it is not known (the check stays off Python's stack limit).
MAX_CHAIN = 64
_ARITHMETIC = frozenset(("+", "-", "*", "/"))
_COMPARISONS = frozenset(("<", ">", "=", "<=", ">="))
_KNOWN_PREDEFINED = {"PI": math.pi, "EMERGENCY-STOP": Shape(Dimension.FORCE)}


def _short(node) -> str:
    text = expression_text(node)
    return text if len(text) <= 70 else text[:67] + "..."


def _exact(a) -> bool:
    """Whether an abstract value is a value (not a Shape, not unknown)."""
    return a is not None and not isinstance(a, Shape)


def _dim(a) -> Dimension | None:
    """The number dimension of an abstract value (NUMBER for a plain number),
    None when it is not known to be a number."""
    if isinstance(a, Shape):
        return None if a.triple else a.dim
    if V.is_number(a):
        return Dimension.NUMBER
    if isinstance(a, V.Quantity):
        return a.dim
    return None


def _plain(d: Dimension | None) -> Dimension | None:
    """The values module's convention: None for a plain number."""
    return None if d is Dimension.NUMBER else d


class _Checker:
    def __init__(self, program: T.Program):
        self.unit = program.unit
        self.setqs: dict[str, list[T.Expr]] = {}
        self.opaque: set[str] = set()
        for form in program.forms:
            for node in T.walk(form):
                if isinstance(node, T.SetQ):
                    self.setqs.setdefault(node.name, []).append(node.value)
                elif isinstance(node, T.Defun):
                    self.opaque.update(node.params)
                elif isinstance(node, T.Prog):
                    self.opaque.update(node.variables)
        self._values: dict[int, object] = {}
        self._variables: dict[str, object] = {}
        self._busy: set[str] = set()

    # --- errors --------------------------------------------------------------------------------
    def _fail(self, message: str, node) -> LlamaSyntaxError:
        return LlamaSyntaxError(message, getattr(node, "span", None))

    def _describe(self, a) -> str:
        return a.text() if isinstance(a, Shape) else V.describe(a, self.unit)

    # --- abstract evaluation -------------------------------------------------------------------
    def value(self, node):
        """The abstract value of ``node`` (module notes); raises at a sub-form
        the text makes wrong."""
        key = id(node)
        if key not in self._values:
            self._values[key] = self._evaluate(node)
        return self._values[key]

    def _evaluate(self, node):
        if isinstance(node, (T.Num, T.Str, T.Bool)):
            return node.value
        if isinstance(node, T.Var):
            return self.variable(node.name)
        if isinstance(node, T.Quantity):
            dim, factor = WRAPPERS[node.unit]
            inner = self.value(node.value)
            d = _dim(inner)
            if (_exact(inner) and not V.is_number(inner)) or (isinstance(inner, Shape) and d is not Dimension.NUMBER):
                raise self._fail(f"expected a plain number inside ({node.unit} ...), found {self._describe(inner)}",
                                 node.value)
            if V.is_number(inner):
                return V.Quantity(float(inner) * factor, dim)
            return Shape(dim)
        if isinstance(node, T.QuantityVector):
            dim = WRAPPERS[node.unit][0]
            for item in node.items:
                inner = self.value(item)
                if (_exact(inner) and not V.is_number(inner)) or (isinstance(inner, Shape) and _dim(inner) is not Dimension.NUMBER):
                    raise self._fail(f"expected plain numbers inside ({node.unit} (x y z)), found {self._describe(inner)}", item)
            return Shape(dim, triple=True)
        if isinstance(node, T.Call):
            return self._call(node)
        if isinstance(node, T.SetQ):
            return self.value(node.value)
        if isinstance(node, T.GetHF):
            if node.name in N.POSITION_READINGS:
                axis = N.POSITION_READINGS[node.name]
                return Shape(Dimension.LENGTH if axis in N.LENGTH_AXES else Dimension.ANGLE)
            return Shape(Dimension.TORQUE if N.canonical_force(node.name) in N.TORQUE_FORCES else Dimension.FORCE)
        return None

    def variable(self, name: str):
        """What every binding of ``name`` gives (module notes)."""
        if name in self._variables:
            return self._variables[name]
        if (name in self.opaque or name in self._busy or len(self._busy) >= MAX_CHAIN
                or (name in N.PREDEFINED and name not in _KNOWN_PREDEFINED)):
            return None
        self._busy.add(name)
        try:
            candidates = [_KNOWN_PREDEFINED[name]] if name in _KNOWN_PREDEFINED else []
            candidates += [self.value(e) for e in self.setqs.get(name, ())]
        finally:
            self._busy.discard(name)
        known = _merge(candidates)
        if not self._busy:  # a value found inside a chain cut short may be less than the whole
            self._variables[name] = known
        return known

    def _call(self, node: T.Call):
        args = [self.value(a) for a in node.args]
        if node.name not in _ARITHMETIC and node.name not in _COMPARISONS:
            return None
        try:
            if all(_exact(a) for a in args):
                if node.name in _COMPARISONS:
                    return V.compare(node.name, args[0], args[1], self.unit)
                if node.name == "*":
                    return V.multiply(args, self.unit)
                if node.name == "/":
                    return V.divide(args[0], args[1], self.unit)
                return V.add(args, self.unit, subtract=node.name == "-")
            for a in args:
                if _exact(a) and not (node.name == "=" and not V.is_number(a) and not isinstance(a, V.Quantity)):
                    V.numeric(a, node.name, self.unit)
                if isinstance(a, Shape) and a.triple and node.name != "=":
                    raise V.ValueFault(f"expected numbers or quantities for {node.name}, found {a.text()}")
            dims = [_dim(a) for a in args]
            known = [_plain(d) for d in dims if d is not None]
            if node.name in _COMPARISONS:
                if all(d is not None for d in dims):
                    V.sum_dimension(known, node.name)
                return None
            if node.name in ("+", "-"):
                dim = V.sum_dimension(known, node.name)
                if dim is not None:
                    return Shape(dim)
                return Shape(Dimension.NUMBER) if all(d is not None for d in dims) else None
            if node.name == "*":
                dim = V.product_dimension(known)
                if all(d is not None for d in dims):
                    return Shape(dim or Dimension.NUMBER)
                return None
            a, b = dims
            if a is not None and b is not None:
                dim = V.quotient_dimension(_plain(a), _plain(b), self._describe(args[0]), self._describe(args[1]))
                if _exact(args[1]) and _dim(args[1]) is not None:
                    V.divide(1.0 if _plain(a) is None else V.Quantity(1.0, a), args[1], self.unit)  # 0 divisor
                return Shape(dim or Dimension.NUMBER)
            return None
        except V.ValueFault as e:
            raise self._fail(f"{e} in {_short(node)}", node) from None

    # --- slots ------------------------------------------------------------------------------------
    def si(self, node, dim: Dimension, what: str) -> float | None:
        """``node``'s value as SI of ``dim`` when known; raises when the text
        makes it of another kind."""
        a = self.value(node)
        if a is None:
            return None
        if isinstance(a, Shape):
            if a.triple or a.dim not in (dim, Dimension.NUMBER):
                raise self._fail(f"expected {V.a_dimension(dim)} for {what}, found {a.text()}", node)
            return None
        try:
            return V.as_si(a, dim, self.unit, what)
        except V.ValueFault as e:
            raise self._fail(str(e), node) from None

    def threshold(self, t: T.ForceTest) -> float | None:
        """A test's threshold in SI when known (:func:`lama.llama.force_options.threshold_si`)."""
        a = self.value(t.threshold)
        if a is None:
            return None
        if isinstance(a, Shape):
            allowed = F.threshold_dimensions(t.force)
            if a.triple or a.dim not in allowed:
                want = "a torque" if Dimension.TORQUE in allowed else "a force"
                raise self._fail(f"expected {want} for the threshold of {t.force}, found {a.text()}", t.threshold)
            return None
        try:
            return F.threshold_si(a, t.force, self.unit)
        except V.ValueFault as e:
            raise self._fail(str(e), t.threshold) from None

    # --- forms ------------------------------------------------------------------------------------
    def check(self, node) -> None:
        """Check one node (not its children: the caller walks the tree)."""
        try:
            if isinstance(node, (T.Quantity, T.QuantityVector, T.Call, T.Var)):
                self.value(node)
            elif isinstance(node, T.SetQ):
                self._setq(node)
            elif isinstance(node, T.Motion):
                self._statement((node,))
            elif isinstance(node, T.Simult):
                self._statement(node.motions)
            elif isinstance(node, T.Contact):
                dim = Dimension.LENGTH if N.canonical_axis(node.axis) in N.LENGTH_AXES else Dimension.ANGLE
                self.si(node.low, dim, "the minimum of CONTACT?")
                self.si(node.high, dim, "the maximum of CONTACT?")
        except F.Refusal as e:
            raise LlamaSyntaxError(e.message, e.span) from None

    def _setq(self, node: T.SetQ) -> None:
        a = self.value(node.value)
        if node.name == "EMERGENCY-STOP":
            e = self.si(node.value, Dimension.FORCE, "EMERGENCY-STOP")
            if e is not None and not (e > 0 and e * TORQUE_LEVER > 0 and math.isfinite(e)):
                raise self._fail("expected a positive EMERGENCY-STOP, finite and with a torque bound above 0, "
                                 f"found {e:.6g} N", node.value)
        elif node.name == "LOCAL-REFF" and (_exact(a) or isinstance(a, Shape)):
            raise self._fail(f"expected LOCAL-REFF to be a reff, found {self._describe(a)}", node.value)

    def _statement(self, motions: tuple[T.Motion, ...]) -> None:
        """One motion statement (a motion or a SIMULT), as the interpreter's
        ``_execute`` would take it, on the values the text fixes."""
        ranges: dict[str, tuple[float, float]] = {}
        driven = {N.canonical_axis(m.axis) for m in motions}
        for m in motions:
            if m.mode == "WITH":
                for t in F.complying_forces(m.condition, m.axis):
                    axis = N.FORCE_AXIS[N.canonical_force(t.force)]
                    if axis in driven:
                        raise self._fail(f"expected an axis to move or to comply, found {axis} asked to do both "
                                         f"(it moves in this SIMULT and ({t.force} {t.op} ...) makes it comply)", t)
        for m in motions:
            self._motion(m, ranges)

    def _motion(self, m: T.Motion, ranges: dict[str, tuple[float, float]]) -> None:
        axis = N.canonical_axis(m.axis)
        dim = Dimension.LENGTH if axis in N.LENGTH_AXES else Dimension.ANGLE
        if m.amount is not None:
            self.si(m.amount, dim, f"the amount of {m.verb} {m.axis}")
        if m.mode == "WHILE":
            for t in T.walk(m.condition):
                if isinstance(t, T.ForceTest):
                    value = self.threshold(t)
                    if value is not None:
                        F.magnitude_threshold(t, value)
            return
        if m.mode != "WITH":
            return
        plan = F.plan_with(m.condition, m.axis)
        pushes, bounds = [], []
        for t in plan.own:
            value = self.threshold(t)
            if t.op in F.PUSH_OPS:
                pushes.append((value, t))
            else:
                if value is not None:
                    F.magnitude_threshold(t, value)
                bounds.append((value, t))
        F.push_target(m.axis, pushes, bounds, m.amount is not None, m.condition.span)
        for t in plan.comply:
            value = self.threshold(t)
            if value is None:
                continue
            other = N.FORCE_AXIS[N.canonical_force(t.force)]
            ranges[other] = F.intersect_range(other, ranges.get(other), F.comply_range(t, value), t)
        for clause in plan.stops:
            for t in T.walk(clause):
                if isinstance(t, T.ForceTest):
                    value = self.threshold(t)
                    if value is not None and t.op != "=":
                        F.magnitude_threshold(t, value)


def _merge(candidates: list):
    """One abstract value for all of a variable's bindings: their value when
    they agree, their common Shape when they share a dimension, else None."""
    if not candidates or any(c is None for c in candidates):
        return None
    first = candidates[0]
    if all(_exact(c) and type(c) is type(first) and c == first for c in candidates):
        return first
    shapes = set()
    for c in candidates:
        if isinstance(c, Shape):
            shapes.add(c)
        elif _dim(c) is not None:
            shapes.add(Shape(_dim(c)))
        else:
            return None
    return shapes.pop() if len(shapes) == 1 else None


def check_values(program: T.Program) -> None:
    """Refuse what the text of ``program`` makes wrong before it runs (module
    notes); a :class:`~lama.llama.errors.LlamaSyntaxError` at the sub-form."""
    checker = _Checker(program)
    for form in program.forms:
        for node in T.walk(form):
            checker.check(node)


__all__ = ["MAX_CHAIN", "Shape", "check_values"]
