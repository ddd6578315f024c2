"""The values a running LLAMA program computes with, and their arithmetic.

- Plain numbers: Python ``int`` and ``float``.  A plain number takes its
  meaning where it is used (LANGUAGE.md 2): as a length it is in the program's
  unit (``(UNITS ...)``, default INCH), as an angle in radians, as a force in
  newtons.
- :class:`Quantity`: a number with a dimension, in SI, from a unit wrapper
  (``(INCH 0.5)``, ``(DEGREE 90)``, ``(OUNCE 4)``) or a reading (``GETHF``).
- :class:`Vector`: a triple with a dimension, from ``(INCH (x y z))``, or a
  plain one (dimension NUMBER) from ``(x y z)``, whose numbers take their
  meaning where it is used (REFF, docs/semantics.md 9).
- :class:`Reff`: a reference frame (appendix 1), a handle into the
  interpreter's table of frames.
- Strings; ``True`` (T) and ``False`` (NIL).  Only NIL is false: 0 is true, as
  in LISP.

Arithmetic follows :mod:`lama.read.values`: the terms of a sum share one
dimension (a plain term in a sum with a quantity is taken in that dimension,
in the program's unit), at most one factor of a product has a dimension, a
divisor is plain or of the dividend's dimension (then the ratio is plain), and
comparisons compare like with like the same way.  Torques add one rule each
way: a force times a length is a torque, and a torque over a length is a force
(over a force, a length).  A plain number is a torque in newton-metres
(docs/semantics.md 9).  A mismatch raises :class:`ValueFault`, which the
interpreter reports at the form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION, Dimension


class ValueFault(Exception):
    """A value of the wrong kind; the interpreter turns it into a located runtime error."""


@dataclass(frozen=True, slots=True)
class Quantity:
    """``si`` (metres, radians or newtons) of dimension ``dim``."""

    si: float
    dim: Dimension


@dataclass(frozen=True, slots=True)
class Vector:
    """A triple of ``dim``, in SI."""

    si: tuple[float, float, float]
    dim: Dimension


@dataclass(frozen=True, slots=True)
class Reff:
    """A reference frame: an index into the interpreter's frame table."""

    ident: int
    label: str = ""


def is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def describe(v, unit: str | None = None) -> str:
    """A short description of a value for messages; a length in the program's
    ``unit`` (INCH, MM or M) when given, angles in radians, forces in newtons and
    torques in newton-metres (what a plain number means in each slot), else in SI."""
    if v is True:
        return "T"
    if v is False:
        return "NIL"
    if isinstance(v, str):
        return f"the string {v!r}"
    if is_number(v):
        return f"the number {v!r}"
    if isinstance(v, Quantity):
        return f"{_a(v.dim)} ({quantity_text(v.si, v.dim, unit)})"
    if isinstance(v, Vector):
        return "a plain triple" if v.dim is Dimension.NUMBER else f"a triple of {v.dim.value}s"
    if isinstance(v, Reff):
        return f"the reff {v.label or v.ident}"
    return repr(v)


#: The SI unit a quantity is held in, for messages.
_SI_NAMES = {Dimension.LENGTH: "m", Dimension.ANGLE: "rad", Dimension.FORCE: "N", Dimension.TORQUE: "N m",
             Dimension.NUMBER: ""}


def quantity_text(si: float, dim: Dimension, unit: str | None = None) -> str:
    """``si`` of ``dim`` as a number and its unit: a length in ``unit`` (SI when None)."""
    if dim is Dimension.LENGTH and unit is not None:
        return f"{si / LENGTH_UNITS[unit] + 0.0:.6g} {UNIT_ABBREVIATION[unit]}"
    name = _SI_NAMES[dim]
    return f"{si + 0.0:.6g} {name}" if name else f"{si + 0.0:.6g}"


def a_dimension(dim: Dimension) -> str:
    """``a length``, ``an angle``, ``a plain number``: a dimension in a message."""
    return "a plain number" if dim is Dimension.NUMBER else _a(dim)


def _a(dim: Dimension) -> str:
    return ("an " if dim.value[0] in "aeiou" else "a ") + dim.value


def bare_factor(dim: Dimension, unit: str) -> float:
    """SI per plain number when a plain number stands for ``dim``."""
    return LENGTH_UNITS[unit] if dim is Dimension.LENGTH else 1.0


def as_si(v, dim: Dimension, unit: str, what: str) -> float:
    """``v`` as an SI number of ``dim`` (a plain number in the program's unit)."""
    if is_number(v):
        value = float(v) * bare_factor(dim, unit)
    elif isinstance(v, Quantity):
        if v.dim is not dim:
            raise ValueFault(f"expected {_a(dim)} for {what}, found {describe(v, unit)}")
        value = v.si
    else:
        raise ValueFault(f"expected {_a(dim)} for {what}, found {describe(v, unit)}")
    if not math.isfinite(value):
        raise ValueFault(f"expected a finite {dim.value} for {what}, found {value}")
    return value


def numeric(v, op: str, unit: str | None = None):
    """``v`` when it is a number or a quantity, else the fault of ``op``."""
    if is_number(v) or isinstance(v, Quantity):
        return v
    raise ValueFault(f"expected numbers or quantities for {op}, found {describe(v, unit)}")


# The dimension rules of the arithmetic, on dimensions alone (None: a plain
# number), so that the checker (lama.llama.infer) applies the interpreter's
# rules, with its messages, to values the text fixes only in dimension.


def sum_dimension(dims, op: str) -> Dimension | None:
    """The dimension of a sum (or a comparison) of terms of ``dims`` (None for a
    plain term): the one dimension its quantities share."""
    kinds = {d for d in dims if d is not None}
    if len(kinds) > 1:
        names = " and ".join(sorted(d.value for d in kinds))
        raise ValueFault(f"expected terms of one dimension for {op}, found {names}")
    return kinds.pop() if kinds else None


def product_dimension(dims) -> Dimension | None:
    """The dimension of a product of factors of ``dims`` (None for a plain one):
    at most one with a unit, or a force and a length (a torque)."""
    kinds = [d for d in dims if d is not None]
    if len(kinds) > 1 and sorted(d.value for d in kinds) != ["force", "length"]:
        raise ValueFault("expected at most one factor with a unit in *, or a force and a length (a torque), found "
                         + " and ".join(d.value for d in kinds))
    if len(kinds) > 1:
        return Dimension.TORQUE
    return kinds[0] if kinds else None


def quotient_dimension(a: Dimension | None, b: Dimension | None, a_text: str, b_text: str) -> Dimension | None:
    """The dimension of ``a / b`` (None for plain); ``a_text`` and ``b_text``
    describe the operands for the messages."""
    if b is None:
        return a
    if a is None:
        raise ValueFault(f"expected a plain divisor for a plain dividend, found {b_text}")
    if a is Dimension.TORQUE and b in (Dimension.LENGTH, Dimension.FORCE):
        return Dimension.FORCE if b is Dimension.LENGTH else Dimension.LENGTH
    if a is not b:
        raise ValueFault(f"expected a divisor of the dividend's dimension, found {b_text} for {a_text}")
    return None


def _dim(v) -> Dimension | None:
    return v.dim if isinstance(v, Quantity) else None


def _lift(v, dim: Dimension, unit: str) -> float:
    return v.si if isinstance(v, Quantity) else float(v) * bare_factor(dim, unit)


def _check_finite(x, op: str):
    if isinstance(x, float) and not math.isfinite(x):
        raise ValueFault(f"expected a finite result of {op}, found {x}")
    return x


def add(values, unit: str, subtract: bool = False):
    op = "-" if subtract else "+"
    values = [numeric(v, op, unit) for v in values]
    dim = sum_dimension([_dim(v) for v in values], op)
    if dim is None:
        if subtract and len(values) == 1:
            return -values[0]
        total = values[0]
        for v in values[1:]:
            total = total - v if subtract else total + v
        return _check_finite(total, op)
    nums = [_lift(v, dim, unit) for v in values]
    if subtract and len(nums) == 1:
        return Quantity(-nums[0], dim)
    total = nums[0]
    for v in nums[1:]:
        total = total - v if subtract else total + v
    return Quantity(_check_finite(total, op), dim)


def multiply(values, unit: str | None = None):
    """The product: at most one factor with a unit, or a force and a length (a
    torque; a plain factor is then a plain number)."""
    values = [numeric(v, "*", unit) for v in values]
    dim = product_dimension([_dim(v) for v in values])
    product = 1
    for v in values:
        product = product * (v.si if isinstance(v, Quantity) else v)
    product = _check_finite(product, "*")
    return product if dim is None else Quantity(float(product), dim)


def divide(a, b, unit: str):
    a, b = numeric(a, "/", unit), numeric(b, "/", unit)
    dim = quotient_dimension(_dim(a), _dim(b), describe(a, unit), describe(b, unit))
    if isinstance(b, Quantity):
        if b.si == 0:
            raise ValueFault("expected a divisor other than 0")
        ratio = _check_finite(a.si / b.si, "/")
        return ratio if dim is None else Quantity(ratio, dim)
    if b == 0:
        raise ValueFault("expected a divisor other than 0")
    if isinstance(a, Quantity):
        return Quantity(_check_finite(a.si / b, "/"), a.dim)
    if isinstance(a, int) and isinstance(b, int) and a % b == 0:
        return a // b
    return _check_finite(a / b, "/")


def compare(op: str, a, b, unit: str) -> bool:
    if op == "=" and not (is_number(a) or isinstance(a, Quantity)) and not (is_number(b) or isinstance(b, Quantity)):
        if isinstance(a, (str, bool, Reff)) or isinstance(b, (str, bool, Reff)):
            return type(a) is type(b) and a == b
    a, b = numeric(a, op, unit), numeric(b, op, unit)
    dim = sum_dimension([_dim(a), _dim(b)], op)
    x = _lift(a, dim, unit) if dim else a
    y = _lift(b, dim, unit) if dim else b
    if op == "<":
        return x < y
    if op == ">":
        return x > y
    if op == "<=":
        return x <= y
    if op == ">=":
        return x >= y
    return x == y


__all__ = [
    "Quantity",
    "a_dimension",
    "numeric",
    "product_dimension",
    "quantity_text",
    "quotient_dimension",
    "sum_dimension",
    "Reff",
    "ValueFault",
    "Vector",
    "add",
    "as_si",
    "bare_factor",
    "compare",
    "describe",
    "divide",
    "is_number",
    "multiply",
]
