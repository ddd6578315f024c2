"""The values of qualitative simulation: one motion of the hand, its start, and
its contact history (thesis V.2.2; docs/feedback.md).

A :class:`HandMotion` is a single-axis motion of the hand (the thesis's
implementation "is limited to single axis motions", V.2.2): a translation
along a direction of the table by a distance, or a turn about the hand's own
vertical axis (R) by an angle.  A :class:`MotionStart` is where it starts: the
world, the hand's nominal pose and opening, and the range of grasp points
still open along the grasp's free axis.  A :class:`ContactHistory` is what
:func:`lama.feedback.qsim.contact_history` predicts: every
:class:`PotentialContact` -- which moving piece meets which world solid, its
class, and the earliest and latest displacement along the motion at which the
motion can stop on it (V.2.2 (4), (5)).  All frozen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lama.constraints.relations import Relation
from lama.geometry.frame import Frame
from lama.spatial.intersection import AlignedBox
from lama.spatial.world import World

TRANSLATION = "TRANSLATION"
TURN = "TURN"

#: The classes of a potential contact (V.2.2): desired or accidental (exactly
#: one), and possibly ambiguous and unavoidable as well.
DESIRED = "desired"
ACCIDENTAL = "accidental"
AMBIGUOUS = "ambiguous"
UNAVOIDABLE = "unavoidable"


@dataclass(frozen=True)
class HandMotion:
    """One motion of the hand and its load (V.2.2).

    ``kind`` TRANSLATION: ``direction`` a unit vector of the table's frame,
    ``amount`` the distance (metres, > 0).  ``kind`` TURN: about the hand's
    vertical axis through its origin, by ``amount`` radians (signed, the
    LLAMA R sense: counter-clockwise seen from above is positive).
    ``such_that``: the relation the motion is to achieve (its SUCH-THAT); the
    contacts it names are the motion's desired ones.
    """

    kind: str
    amount: float
    direction: tuple[float, float, float] = (0.0, 0.0, 0.0)
    such_that: Relation | None = None

    def __post_init__(self):
        if self.kind not in (TRANSLATION, TURN):
            raise ValueError(f"expected a motion kind {TRANSLATION} or {TURN}, found {self.kind!r}")
        a = float(self.amount)
        if not math.isfinite(a) or a == 0.0 or (self.kind == TRANSLATION and a < 0.0):
            raise ValueError(f"expected a finite non-zero amount (a positive distance), found {self.amount!r}")
        object.__setattr__(self, "amount", a)
        if self.kind == TRANSLATION:
            d = np.asarray(self.direction, dtype=float).reshape(3)
            n = float(np.linalg.norm(d))
            if not math.isfinite(n) or n == 0.0:
                raise ValueError(f"expected a non-zero direction, found {self.direction!r}")
            object.__setattr__(self, "direction", tuple(float(v) for v in d / n))
        else:
            object.__setattr__(self, "direction", (0.0, 0.0, 0.0))

    @classmethod
    def translation(cls, direction, distance: float, such_that: Relation | None = None) -> "HandMotion":
        return cls(TRANSLATION, distance, tuple(direction), such_that)

    @classmethod
    def turn(cls, angle: float, such_that: Relation | None = None) -> "HandMotion":
        return cls(TURN, angle, (0.0, 0.0, 0.0), such_that)

    @property
    def length(self) -> float:
        """The motion's length as a displacement: metres, or radians turned."""
        return abs(self.amount)

    @property
    def unit(self) -> str:
        return "m" if self.kind == TRANSLATION else "rad"


@dataclass(frozen=True)
class MotionStart:
    """Where a motion starts (V.2.2: "the range of initial positions ... and the
    range of grasping points as well as the uncertainty in those positions").

    ``world``: the cell, the parts the hand holds attached to ``HAND`` at
    their nominal poses (each with its declared UNCERTAINTY, taken in the
    hand's frame: V.2.1's cascade).  ``hand``: the hand's nominal frame (between
    the fingertips, z up its fingers' axis).  ``opening``: the fingers' gap
    (None: fully open).  ``grasp_range``: how far the held parts may still lie
    either way along ``grasp_axis`` (a unit vector of the hand's frame; the
    grasp set's free axis, V.2.2 "the range of available grasp points").  The
    hand's positioning error is the manipulator's ACCURACY along each of the
    table's axes.
    """

    world: World
    hand: Frame
    opening: float | None = None
    grasp_range: float = 0.0
    grasp_axis: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        g = float(self.grasp_range)
        if not math.isfinite(g) or g < 0.0:
            raise ValueError(f"expected a finite non-negative grasp range, found {self.grasp_range!r}")
        object.__setattr__(self, "grasp_range", g)
        axis = np.asarray(self.grasp_axis, dtype=float).reshape(3)
        n = float(np.linalg.norm(axis))
        if g > 0.0 and n == 0.0:
            raise ValueError("expected a grasp axis for a non-zero grasp range, found none")
        object.__setattr__(self, "grasp_axis", tuple(float(v) for v in (axis / n if n > 0 else axis)))

    @classmethod
    def at_cell_start(cls, world: World, grasp_range: float = 0.0, grasp_axis=(0.0, 0.0, 0.0)) -> "MotionStart":
        """The hand where the cell's MANIPULATOR START puts it."""
        frame, opening = world.start_hand()
        return cls(world, frame, opening, grasp_range, grasp_axis)


@dataclass(frozen=True)
class PotentialContact:
    """One potential contact of a motion (V.2.2 (5)).

    ``moving`` / ``moving_piece``: the moving solid (``HAND`` or a held part)
    and the primitive its piece was cut from; ``world`` / ``world_piece``: the
    same for the world solid.  ``earliest`` / ``latest``: the least and the
    greatest displacement along the motion (metres or radians turned, from
    its start, >= 0) at which the motion can stop on this contact; ``latest``
    is capped at the motion's length.  ``classes``: DESIRED or ACCIDENTAL, and
    AMBIGUOUS and UNAVOIDABLE where they apply (docs/feedback.md gives the
    criteria).  ``region``: where it can happen, the table-aligned box of the
    moving interaction volume swept over ``[earliest, latest]`` met with the
    world solid's.  ``features``: the features of the SUCH-THAT it achieves
    (empty for an accidental contact).
    """

    moving: str
    moving_piece: str
    world: str
    world_piece: str
    earliest: float
    latest: float
    classes: frozenset[str]
    region: AlignedBox
    features: tuple[str, ...] = ()

    @property
    def kind(self) -> str:
        return DESIRED if DESIRED in self.classes else ACCIDENTAL

    @property
    def desired(self) -> bool:
        return DESIRED in self.classes

    @property
    def ambiguous(self) -> bool:
        return AMBIGUOUS in self.classes

    @property
    def unavoidable(self) -> bool:
        return UNAVOIDABLE in self.classes

    @property
    def pair(self) -> tuple[str, str, str, str]:
        return (self.moving, self.moving_piece, self.world, self.world_piece)

    def covers(self, displacement: float, tol: float = 0.0) -> bool:
        return self.earliest - tol <= displacement <= self.latest + tol

    def __str__(self) -> str:
        cls = "/".join(c for c in (DESIRED, ACCIDENTAL, AMBIGUOUS, UNAVOIDABLE) if c in self.classes
                       or (c == ACCIDENTAL and not self.desired))
        return (f"{self.moving} {self.moving_piece} with {self.world} {self.world_piece}: {cls}, "
                f"{self.earliest:.6g}..{self.latest:.6g}")


@dataclass(frozen=True)
class ContactHistory:
    """The contact history of one motion (V.2.2): its potential contacts, in
    order of their earliest displacement.

    ``stop``: a displacement by which the motion has certainly met something
    (the least latest of an unavoidable contact), or the motion's length when
    no contact is certain; no contact is predicted past it.
    """

    motion: HandMotion
    contacts: tuple[PotentialContact, ...]
    stop: float
    notes: tuple[str, ...] = field(default=())

    def __post_init__(self):
        object.__setattr__(self, "contacts", tuple(sorted(self.contacts, key=lambda c: (c.earliest, c.pair))))

    def for_pair(self, moving: str, moving_piece: str, world: str, world_piece: str) -> tuple[PotentialContact, ...]:
        return tuple(c for c in self.contacts if c.pair == (moving, moving_piece, world, world_piece))

    def with_world(self, world: str) -> tuple[PotentialContact, ...]:
        return tuple(c for c in self.contacts if c.world == world)

    @property
    def desired(self) -> tuple[PotentialContact, ...]:
        return tuple(c for c in self.contacts if c.desired)

    @property
    def accidental(self) -> tuple[PotentialContact, ...]:
        return tuple(c for c in self.contacts if not c.desired)

    @property
    def unavoidable(self) -> tuple[PotentialContact, ...]:
        return tuple(c for c in self.contacts if c.unavoidable)

    @property
    def ambiguous(self) -> tuple[PotentialContact, ...]:
        return tuple(c for c in self.contacts if c.ambiguous)

    @property
    def free(self) -> bool:
        """Whether no contact is possible: the motion runs its whole length."""
        return not self.contacts


__all__ = [
    "ACCIDENTAL",
    "AMBIGUOUS",
    "DESIRED",
    "TRANSLATION",
    "TURN",
    "UNAVOIDABLE",
    "ContactHistory",
    "HandMotion",
    "MotionStart",
    "PotentialContact",
]
