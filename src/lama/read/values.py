"""Numbers, units and angles in ``.lama`` forms (LANGUAGE.md 2).

A *slot* (a place a form expects a quantity) has a dimension.  A bare number in
a length slot is in the file's unit, in an angle slot radians, in a force slot
newtons.  A wrapper (``(INCH 0.5)``, ``(DEGREES 90)``, ``(OUNCE 4)``, singular or
plural) says its own unit and must match the slot's dimension.  ``PI``,
``-PI``, ``PI/k`` and ``-PI/k`` are numbers, and so are ``(+ a b ...)``,
``(- a b ...)``, ``(- a)``, ``(* a b ...)`` and ``(/ a b)``: at most one factor
of a product may carry a unit, a divisor may not, and the terms of a sum carry
the slot's dimension.

:func:`checked` and :func:`checked_vector` read a number and check it against
its slot's legal range (:mod:`lama.read.limits`): a value outside is an error
at the number, with the range in the file's unit.
"""

from __future__ import annotations

import math
import re
from typing import Sequence

from lama.errors import LamaInternalError, LamaModelError
from lama.read.limits import MAX_SIDES, MIN_SIDES, Range
from lama.read.sexpr import Node, Number, SList, Symbol, to_text
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION, WRAPPERS, Dimension

_PI = re.compile(r"([+-]?)PI(?:/(\d+(?:\.\d+)?))?\Z")

#: Slot dimension -> how a bare number converts to SI, given the file's unit.
def _bare_factor(dim: Dimension, unit: str) -> float:
    if dim is Dimension.LENGTH:
        return LENGTH_UNITS[unit]
    return 1.0


def _a(dim: Dimension) -> str:
    return ("an " if dim.value[0] in "aeiou" else "a ") + dim.value


def _describe(node: Node) -> str:
    text = to_text(node)
    return text if len(text) <= 60 else text[:57] + "..."


def _eval(node: Node, slot: Dimension, unit: str) -> tuple[float, Dimension | None]:
    """(value, dimension); a dimension of None means a bare number (no unit yet)."""
    if isinstance(node, Number):
        if isinstance(node.value, bool):
            raise LamaModelError("expected a number", node.span)
        return float(node.value), None
    if isinstance(node, Symbol):
        m = _PI.match(node.name)
        if m:
            if m.group(2) and float(m.group(2)) == 0:
                raise LamaModelError("expected a divisor other than 0 in PI/k", node.span)
            value = math.pi / (float(m.group(2)) if m.group(2) else 1.0)
            return (-value if m.group(1) == "-" else value), None
        raise LamaModelError(f"expected a number, found the name {node.name}", node.span)
    if isinstance(node, SList) and node.head in WRAPPERS:
        dim, factor = WRAPPERS[node.head]
        if len(node.items) != 2:
            raise LamaModelError(f"expected ({node.head} number), found {_describe(node)}", node.span)
        if isinstance(node.items[1], SList) and node.items[1].head not in WRAPPERS and node.items[1].head not in ("+", "-", "*", "/"):
            raise LamaModelError(
                f"expected one number in ({node.head} ...), found a list; a vector is written "
                f"({node.head} (x y z)) where a vector is expected",
                node.items[1].span,
            )
        value, inner = _eval(node.items[1], dim, "M")
        if inner is not None:
            raise LamaModelError(f"expected a plain number inside ({node.head} ...), found a quantity", node.items[1].span)
        return value * factor, dim
    if isinstance(node, SList) and node.head in ("+", "-", "*", "/"):
        op = node.head
        args = [(_eval(a, slot, unit), a) for a in node.items[1:]]
        if not args or (op == "/" and len(args) != 2):
            shape = "(/ a b)" if op == "/" else f"({op} a b ...)"
            raise LamaModelError(f"expected {shape}, found {_describe(node)}", node.span)
        if op in ("+", "-"):
            dims = {d for (_, d), _ in args if d is not None}
            if len(dims) > 1:
                raise LamaModelError(f"expected terms of one dimension in {_describe(node)}", node.span)
            if dims:
                (dim,) = dims
                if dim is not slot:
                    raise LamaModelError(
                        f"expected {_a(slot)}, found {_a(dim)} in {_describe(node)}", node.span
                    )
                vals = [v if d is not None else v * _bare_factor(slot, unit) for (v, d), _ in args]
            else:
                dim = None
                vals = [v for (v, _), _ in args]
            if op == "-" and len(vals) == 1:
                return -vals[0], dim
            total = vals[0]
            for v in vals[1:]:
                total = total + v if op == "+" else total - v
            return total, dim
        if op == "*":
            dims = [d for (_, d), _ in args if d is not None]
            if len(dims) > 1:
                raise LamaModelError(f"expected at most one factor with a unit in {_describe(node)}", node.span)
            value = 1.0
            for (v, _), _ in args:
                value *= v
            return value, (dims[0] if dims else None)
        (num, dn), _ = args[0]
        (den, dd), den_node = args[1]
        if dd is not None:
            raise LamaModelError("expected a plain number as the divisor", den_node.span)
        if den == 0:
            raise LamaModelError("expected a divisor other than 0", den_node.span)
        return num / den, dn
    raise LamaModelError(f"expected {_a(slot)}, found {_describe(node)}", getattr(node, "span", None))


def scalar(node: Node, slot: Dimension, unit: str) -> float:
    """The node as an SI value for a slot of dimension ``slot``."""
    value, dim = _eval(node, slot, unit)
    if not math.isfinite(value):
        raise LamaModelError(f"expected a finite number, found {_describe(node)}, which overflows", node.span)
    if dim is None:
        return value * _bare_factor(slot, unit)
    if dim is not slot:
        raise LamaModelError(f"expected {_a(slot)}, found {_a(dim)}: {_describe(node)}", node.span)
    return value


def positive_scalar(node: Node, slot: Dimension, unit: str, what: str) -> float:
    value = scalar(node, slot, unit)
    if not (value > 0 and math.isfinite(value)):
        raise LamaModelError(f"expected a positive {what}, found {_describe(node)}", node.span)
    return value


def vector(nodes: Sequence[Node], slot: Dimension, unit: str, where: Node, n: int = 3) -> tuple[float, ...]:
    """``n`` components: written out, or as one wrapper of a list, ``(INCH (x y z))``."""
    if len(nodes) == 1 and isinstance(nodes[0], SList) and nodes[0].head in WRAPPERS:
        w = nodes[0]
        if len(w.items) == 2 and isinstance(w.items[1], SList) and w.items[1].head not in ("+", "-", "*", "/"):
            dim, factor = WRAPPERS[w.head]
            if dim is not slot:
                raise LamaModelError(f"expected {_a(slot)}, found {_a(dim)}: {_describe(w)}", w.span)
            comps = w.items[1].items
            if len(comps) != n:
                raise LamaModelError(f"expected {n} components, found {len(comps)}", w.items[1].span)
            out = []
            for c in comps:
                value, inner = _eval(c, dim, "M")
                if inner is not None:
                    raise LamaModelError("expected plain numbers inside the unit wrapper", c.span)
                out.append(value * factor)
            return tuple(out)
    if len(nodes) == 1 and isinstance(nodes[0], SList) and nodes[0].head is None:
        nodes = nodes[0].items
    if len(nodes) != n:
        raise LamaModelError(f"expected {n} components, found {len(nodes)}", where.span)
    return tuple(scalar(c, slot, unit) for c in nodes)


def _range_error(node: Node, rng: Range, unit: str, what: str | None, value: float) -> LamaModelError:
    found = _describe(node)
    if not isinstance(node, Number) and math.isfinite(value):
        found += f" (= {_in_unit(value, rng.dimension, unit)})"
    if rng.low > 0 and math.isfinite(value) and value <= 0:
        return LamaModelError(f"expected a positive {what or rng.what}, found {found}", node.span)
    name = f"{what} to be {rng.what}" if what else rng.what
    return LamaModelError(f"expected {name} {rng.describe(unit)}, found {found}", node.span)


def _in_unit(value: float, dimension: Dimension, unit: str) -> str:
    """An SI ``value`` written in the file's ``unit`` (lengths), radians or plain."""
    if dimension is Dimension.LENGTH:
        return f"{value / LENGTH_UNITS[unit]:.6g} {UNIT_ABBREVIATION.get(unit, unit.lower())}"
    if dimension is Dimension.ANGLE:
        return f"{value:.6g} rad"
    return f"{value:.6g}"


def checked(node: Node, rng: Range, unit: str, what: str | None = None) -> float:
    """The node as an SI value of ``rng``'s dimension, within ``rng``.

    ``what`` names the slot in the message ("RADIUS"); the error points at the
    number.
    """
    value = scalar(node, rng.dimension, unit)
    if not rng.contains(value):
        raise _range_error(node, rng, unit, what, value)
    return value


def checked_vector(
    nodes: Sequence[Node], rng: Range, unit: str, where: Node, n: int = 3, what: str | None = None
) -> tuple[float, ...]:
    """:func:`vector`, each component within ``rng`` (an error at the component)."""
    values = vector(nodes, rng.dimension, unit, where, n)
    if all(rng.contains(v) for v in values):
        return values
    comps = _components(nodes, n)
    for i, v in enumerate(values):
        if not rng.contains(v):
            at = comps[i] if comps is not None else where
            raise _range_error(at, rng, unit, what, v)
    raise LamaInternalError("a component out of range was not found again")


def _components(nodes: Sequence[Node], n: int) -> Sequence[Node] | None:
    """The component nodes as :func:`vector` reads them, when one node each."""
    if len(nodes) == 1 and isinstance(nodes[0], SList) and nodes[0].head in WRAPPERS:
        w = nodes[0]
        if len(w.items) == 2 and isinstance(w.items[1], SList) and len(w.items[1].items) == n:
            return w.items[1].items
        return None
    if len(nodes) == 1 and isinstance(nodes[0], SList) and nodes[0].head is None:
        nodes = nodes[0].items
    return nodes if len(nodes) == n else None


def read_sides(node: Node) -> int:
    """A cylinder's SIDES: an integer from :data:`~lama.read.limits.MIN_SIDES`
    to :data:`~lama.read.limits.MAX_SIDES`."""
    if not isinstance(node, Number) or not isinstance(node.value, int) or isinstance(node.value, bool):
        bound = f"from {MIN_SIDES} to {MAX_SIDES}"
    elif node.value < MIN_SIDES:
        bound = f"of at least {MIN_SIDES}"
    elif node.value > MAX_SIDES:
        bound = f"of at most {MAX_SIDES}"
    else:
        return node.value
    raise LamaModelError(f"expected SIDES to be an integer {bound}, found {_describe(node)}", getattr(node, "span", None))
