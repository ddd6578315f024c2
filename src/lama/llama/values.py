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

from lama.units import LENGTH_UNITS, Dimension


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


def describe(v) -> str:
    """A short description of a value for messages."""
    if v is True:
        return "T"
    if v is False:
        return "NIL"
    if isinstance(v, str):
        return f"the string {v!r}"
    if is_number(v):
        return f"the number {v!r}"
    if isinstance(v, Quantity):
        return f"{_a(v.dim)} ({v.si:.6g} {_SI_NAMES[v.dim]})"
    if isinstance(v, Vector):
        return "a plain triple" if v.dim is Dimension.NUMBER else f"a triple of {v.dim.value}s"
    if isinstance(v, Reff):
        return f"the reff {v.label or v.ident}"
    return repr(v)


#: The SI unit a quantity is held in, for messages.
_SI_NAMES = {Dimension.LENGTH: "m", Dimension.ANGLE: "rad", Dimension.FORCE: "N", Dimension.TORQUE: "N m",
             Dimension.NUMBER: ""}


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
            raise ValueFault(f"expected {_a(dim)} for {what}, found {describe(v)}")
        value = v.si
    else:
        raise ValueFault(f"expected {_a(dim)} for {what}, found {describe(v)}")
    if not math.isfinite(value):
        raise ValueFault(f"expected a finite {dim.value} for {what}, found {value}")
    return value


def _numeric(v, op: str):
    if is_number(v) or isinstance(v, Quantity):
        return v
    raise ValueFault(f"expected numbers or quantities for {op}, found {describe(v)}")


def _common_dim(values, op: str) -> Dimension | None:
    dims = {v.dim for v in values if isinstance(v, Quantity)}
    if len(dims) > 1:
        names = " and ".join(sorted(d.value for d in dims))
        raise ValueFault(f"expected terms of one dimension for {op}, found {names}")
    return dims.pop() if dims else None


def _lift(v, dim: Dimension, unit: str) -> float:
    return v.si if isinstance(v, Quantity) else float(v) * bare_factor(dim, unit)


def _check_finite(x, op: str):
    if isinstance(x, float) and not math.isfinite(x):
        raise ValueFault(f"expected a finite result of {op}, found {x}")
    return x


def add(values, unit: str, subtract: bool = False):
    op = "-" if subtract else "+"
    values = [_numeric(v, op) for v in values]
    dim = _common_dim(values, op)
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


def multiply(values):
    """The product: at most one factor with a unit, or a force and a length (a
    torque; a plain factor is then a plain number)."""
    values = [_numeric(v, "*") for v in values]
    dims = [v.dim for v in values if isinstance(v, Quantity)]
    if len(dims) > 1 and sorted(d.value for d in dims) != ["force", "length"]:
        raise ValueFault("expected at most one factor with a unit in *, or a force and a length (a torque), found "
                         + " and ".join(d.value for d in dims))
    product = 1
    for v in values:
        product = product * (v.si if isinstance(v, Quantity) else v)
    product = _check_finite(product, "*")
    if len(dims) > 1:
        return Quantity(float(product), Dimension.TORQUE)
    return Quantity(float(product), dims[0]) if dims else product


def divide(a, b, unit: str):
    a, b = _numeric(a, "/"), _numeric(b, "/")
    if isinstance(b, Quantity):
        if not isinstance(a, Quantity):
            raise ValueFault(f"expected a plain divisor for a plain dividend, found {describe(b)}")
        if a.dim is Dimension.TORQUE and b.dim in (Dimension.LENGTH, Dimension.FORCE):
            if b.si == 0:
                raise ValueFault("expected a divisor other than 0")
            other = Dimension.FORCE if b.dim is Dimension.LENGTH else Dimension.LENGTH
            return Quantity(_check_finite(a.si / b.si, "/"), other)
        if a.dim is not b.dim:
            raise ValueFault(f"expected a divisor of the dividend's dimension, found {describe(b)} for {describe(a)}")
        if b.si == 0:
            raise ValueFault("expected a divisor other than 0")
        return _check_finite(a.si / b.si, "/")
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
    a, b = _numeric(a, op), _numeric(b, op)
    dim = _common_dim([a, b], op)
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
