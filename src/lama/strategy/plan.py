"""Assembly plans as values (thesis figs. 1.7, 1.8, 6.3; LANGUAGE.md 6).

``(ASSEMBLY NAME step ...)``: each step an operator with its operands --
GRASP, UNGRASP, PLACE, PLACE-IN-VISE, REMOVE-FROM-VISE take ``OBJ:``; INSERT
takes ``OBJ1:`` (the peg) and ``OBJ2:`` (the hole), whichever of the two is
held; PUSH-INTO takes ``OBJ1:``/``OBJ:`` (the peg) and ``OBJ2:``, one hole or an
``(AND hole ...)``, or finds its holes in its ``SUCH-THAT:``'s FITS-IN
relations (fig. 1.8's last PUSH-INTO).  ``SUCH-THAT:`` is a relation the step
achieves (with OBJ, OBJ1, OBJ2 replaced by the paths they name), ``STRATEGY:``
names the strategy that carries it out.  A step is named by its position
(from 1) or by a tag written before it, ``(LAND : (INSERT ...))``; a strategy
step inside it by the path of tags after it (:class:`StepPath`).

The reader (:mod:`lama.read.plan`) fills these values;
:func:`lama.strategy.check.check_plan` checks a plan against its cell.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

from lama.constraints.relations import Ref, Relation
from lama.errors import SourceSpan
from lama.strategy.tree import Step as StrategyStep
from lama.strategy.tree import Strategy


def _span():
    return field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class PlanStep:
    """One step of a plan.  ``index`` is its position (from 1), ``tag`` the name
    written before it, if any; ``strategy`` the STRATEGY: named (None: chosen by
    PRE-REQS), with ``strategy_span`` where it is named."""

    index: int
    tag: str | None
    such_that: Relation | None
    strategy: str | None
    span: SourceSpan | None = _span()
    strategy_span: SourceSpan | None = _span()

    operator = ""

    def operands(self) -> tuple[tuple[Ref, ...], ...]:
        """The step's operands in the order a strategy's arguments bind them
        (the peg, then the holes; or the object)."""
        raise NotImplementedError

    def refs(self) -> tuple[Ref, ...]:
        """Every feature path the step names, its SUCH-THAT's included."""
        out = [r for group in self.operands() for r in group]
        if self.such_that is not None:
            out.extend(self.such_that.refs())
        return tuple(out)

    @property
    def name(self) -> str:
        """How a message names the step: its tag, or its position."""
        return f"{self.operator} step {self.index}" + (f" ({self.tag})" if self.tag else "")


@dataclass(frozen=True)
class _OneObject(PlanStep):
    obj: Ref = None  # type: ignore[assignment]

    def operands(self) -> tuple[tuple[Ref, ...], ...]:
        return ((self.obj,),)


@dataclass(frozen=True)
class Grasp(_OneObject):
    """``(GRASP OBJ: part [SUCH-THAT: relation])``: the empty hand takes the part."""

    operator = "GRASP"


@dataclass(frozen=True)
class Ungrasp(_OneObject):
    """``(UNGRASP OBJ: part)``: the hand lets the part it holds go."""

    operator = "UNGRASP"


@dataclass(frozen=True)
class Place(_OneObject):
    """``(PLACE OBJ: part SUCH-THAT: relation)``: the held part put down where the
    relation holds (it stays in the hand until UNGRASP)."""

    operator = "PLACE"


@dataclass(frozen=True)
class PlaceInVise(_OneObject):
    """``(PLACE-IN-VISE OBJ: part)``: the held part put between the jaws, and
    clamped; the hand still holds it until UNGRASP."""

    operator = "PLACE-IN-VISE"


@dataclass(frozen=True)
class RemoveFromVise(_OneObject):
    """``(REMOVE-FROM-VISE OBJ: part)``: the vise opens and the hand, holding the
    part (or a part assembled with the clamped one, fig. 1.8), takes it out."""

    operator = "REMOVE-FROM-VISE"


@dataclass(frozen=True)
class Insert(PlanStep):
    """``(INSERT OBJ1: peg OBJ2: hole [SUCH-THAT: relation])``: the peg into the
    hole, whichever of the two is held (LANGUAGE.md 6)."""

    peg: Ref = None  # type: ignore[assignment]
    hole: Ref = None  # type: ignore[assignment]

    operator = "INSERT"

    def operands(self) -> tuple[tuple[Ref, ...], ...]:
        return ((self.peg,), (self.hole,))


@dataclass(frozen=True)
class PushInto(PlanStep):
    """``(PUSH-INTO OBJ1: peg OBJ2: hole-or-(AND hole ...) [SUCH-THAT: ...])``:
    the peg pushed home through every hole (fig. 1.7); ``holes`` from OBJ2 or
    from the FITS-IN relations of SUCH-THAT whose peg it is (fig. 1.8)."""

    peg: Ref = None  # type: ignore[assignment]
    holes: tuple[Ref, ...] = ()

    operator = "PUSH-INTO"

    def operands(self) -> tuple[tuple[Ref, ...], ...]:
        return ((self.peg,), self.holes)


#: The step classes by operator.
STEP_TYPES: Mapping[str, type[PlanStep]] = MappingProxyType({
    c.operator: c for c in (Grasp, Ungrasp, Insert, PushInto, Place, PlaceInVise, RemoveFromVise)
})


@dataclass(frozen=True)
class StepPath:
    """A step of a plan, or of a strategy inside one: ``(ROD-ONTO-PIN 2 DROP
    LANDING)`` -- the plan, the step (its position, or its tag) and the tags of
    the strategy steps inside it (LANGUAGE.md 6)."""

    plan: str
    step: int | str
    tags: tuple[str, ...] = ()
    span: SourceSpan | None = _span()

    def __str__(self) -> str:
        return "(" + " ".join([self.plan, str(self.step), *self.tags]) + ")"


@dataclass(frozen=True)
class Decision:
    """``(DECIDE step-path IGNORE|FATAL|(CORRECT action ...))`` (thesis V.3.2,
    V.6): ``correct`` holds the corrective actions, in the strategy language
    (V.3.2: "Corrective actions currently have to be specified in the strategy
    language")."""

    path: StepPath
    kind: str
    correct: tuple[StrategyStep, ...] = ()
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Plan:
    """An ASSEMBLY: its steps in order, and the strategies it may use -- the
    shipped library and every STRATEGY the files read before it define (a
    user's shadows the library's of the same name)."""

    name: str
    steps: tuple[PlanStep, ...]
    strategies: Mapping[str, Strategy] = field(default_factory=dict, compare=False, repr=False)
    span: SourceSpan | None = _span()
    unit: str = "INCH"

    def __post_init__(self):
        object.__setattr__(self, "strategies", MappingProxyType(dict(self.strategies)))

    def step(self, key: int | str) -> PlanStep:
        """The step at a position (from 1) or with a tag."""
        for s in self.steps:
            if s.index == key or (s.tag is not None and s.tag == key):
                return s
        raise KeyError(key)
