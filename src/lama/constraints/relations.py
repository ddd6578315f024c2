"""Relations as plain values (thesis III.4, III.5; LANGUAGE.md 5).

A :class:`Relation` is a kind and its arguments: feature paths (:class:`Ref`),
directions (:class:`Direction`, ``UP``/``DOWN``) or other relations (for AND,
OR, NOT, PARTLY, ALMOST).  The reader builds them; :mod:`evaluate` checks them
on a world; :mod:`ranges` compiles them to legal poses.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from lama.errors import SourceSpan

#: Geometric relations between two features, thesis III.4 (1)-(9).
PAIR_RELATIONS = (
    "AGAINST", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED", "FACING+", "FACING-",
    "OVERLAPS", "CONTACT", "FITS-IN",
)
#: Order relations, thesis III.4 (10)-(11), by the table axis and sense they compare.
ORDER_RELATIONS = {
    "LEFT-OF": (0, -1), "RIGHT-OF": (0, 1), "IN-FRONT-OF": (1, -1), "BEHIND": (1, 1),
    "BELOW": (2, -1), "ABOVE": (2, 1),
}
WEAK_RELATIONS = {"WEAK-" + k: v for k, v in ORDER_RELATIONS.items()}
MOTION_RELATIONS = ("FREE-TO-MOVE", "FREE-TO-ROTATE")
LOGICAL = ("AND", "OR", "NOT")
MODIFIERS = ("PARTLY", "ALMOST")
ALIASES = {"ALIGNED": "ALIGNED+", "FACING": "FACING+"}

ALL_KINDS = (
    PAIR_RELATIONS + tuple(ORDER_RELATIONS) + tuple(WEAK_RELATIONS) + ("BETWEEN",)
    + MOTION_RELATIONS + LOGICAL + MODIFIERS + tuple(ALIASES)
)


@dataclass(frozen=True)
class Ref:
    """A feature path ``[PART MEMBER FEATURE]`` (or a bare part name)."""

    path: tuple[str, ...]
    span: SourceSpan | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return "[" + " ".join(self.path) + "]"


@dataclass(frozen=True)
class Direction:
    """``UP`` (+z of the table) or ``DOWN`` (-z)."""

    name: str
    span: SourceSpan | None = field(default=None, compare=False)

    @property
    def vector(self) -> tuple[float, float, float]:
        return (0.0, 0.0, 1.0) if self.name == "UP" else (0.0, 0.0, -1.0)

    def __str__(self) -> str:
        return self.name


Arg = Union[Ref, Direction, "Relation"]


@dataclass(frozen=True)
class Relation:
    """``(KIND arg ...)``; ``value`` is PARTLY's fraction, ALMOST's tolerance
    (metres, or radians for ALIGNED/FACING) or FREE-TO-MOVE's distance."""

    kind: str
    args: tuple[Arg, ...]
    value: float | None = None
    axis: str | None = None  # FREE-TO-MOVE / FREE-TO-ROTATE: X, Y or Z
    span: SourceSpan | None = field(default=None, compare=False)

    def __str__(self) -> str:
        inner = " ".join(str(a) for a in self.args)
        extra = "" if self.axis is None else f" {self.axis}"
        val = "" if self.value is None else f" {self.value:g}"
        return f"({self.kind} {inner}{extra}{val})"

    def refs(self) -> tuple[Ref, ...]:
        """Every feature path in the relation, nested ones included."""
        out: list[Ref] = []
        for a in self.args:
            if isinstance(a, Ref):
                out.append(a)
            elif isinstance(a, Relation):
                out.extend(a.refs())
        return tuple(out)
