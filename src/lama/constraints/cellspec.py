"""The work cell as read (LANGUAGE.md 4), before placements are solved.

Plain values in the constraints layer: the reader (:mod:`lama.read.cell`) fills them,
:func:`lama.constraints.placement.build_world`
turns them into a :class:`lama.spatial.world.World` (solving PLACE ...
SUCH-THAT with FINDSPACE).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from lama.constraints.relations import Relation
from lama.errors import SourceSpan
from lama.geometry.frame import Frame
from lama.geometry.parts import Part
from lama.spatial.world import Manipulator, Table, Uncertainty, Vise


@dataclass(frozen=True)
class ObstacleSpec:
    name: str
    part: Part
    pose: Frame
    span: SourceSpan | None = field(default=None, compare=False)


@dataclass(frozen=True)
class PlaceSpec:
    """``(PLACE part (AT ...) (ANGLES ...) ...)`` or ``(PLACE part SUCH-THAT rel... (NEAR x y))``."""

    part: str
    pose: Frame | None
    such_that: tuple[Relation, ...] = ()
    near: tuple[float, float] | None = None
    uncertainty: Uncertainty = Uncertainty()
    span: SourceSpan | None = field(default=None, compare=False)
    holder: str | None = None  # (HELD-BY HAND) or (CLAMPED-BY VISE)


@dataclass(frozen=True)
class CellSpec:
    manipulator: Manipulator
    table: Table
    vise: Vise | None
    obstacles: tuple[ObstacleSpec, ...]
    places: tuple[PlaceSpec, ...]
    unit: str = "INCH"  # the file's length unit, for messages
    #: Where the MANIPULATOR (its START, when given) is written.
    span: SourceSpan | None = field(default=None, compare=False)
