"""The strategy language as values (thesis V.1.3, figs. 1.10, 5.3; LANGUAGE.md 7).

A :class:`Strategy` is what ``(STRATEGY NAME (ARG ...) (TYPE ...) (REFERENCE
...) (PRE-REQS ...) (INITIAL ...) step ...)`` says: the types of its arguments,
the reference frame its motions are written in, the prerequisites a chooser
tests, the constraints on the initial positions and its tagged steps ``(TAG :
action SUCH-THAT constraint)``.  An action is a motion of one axis
(:class:`Motion`, CHANGE/MOVE with WITH or WHILE), :class:`Setq`,
:class:`Simult`, :class:`Cond` or a :class:`Call` of another strategy (a macro,
V.1.3: "Calls to other assembly strategies are handled as macro expansions").

Every number is SI (metres, radians, newtons, newton-metres) as the reader
converted it.  What the thesis leaves to the Feedback Planner stays symbolic:
a :class:`Parameter` (fig. 5.3's ``"MAINTAIN-CONTACT"``, fig. 5.12's ``"y"``,
the named thresholds DETECT-CONTACT and EMERGENCY-STOP) is filled later
(V.1.4, V.3.2).  Constraints are :mod:`lama.constraints.relations` values
whose first path name is a strategy argument.

The reader (:mod:`lama.read.strategy`) fills these values;
:mod:`lama.strategy.expand` checks and normalises them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from lama.constraints.relations import Relation
from lama.errors import SourceSpan

#: Axes a strategy's motion may move (thesis V.1.3: "the axis is specified
#: relative to the coordinate frame indicated for the assembly strategy"):
#: the hand's translations X Y Z, rotations RX RY and R (= RZ, about the
#: frame's z) and grip G, and the vise's VRX VRY VRZ and VG (appendix 1; the
#: same names as LLAMA's, lama.llama.names).  Whether the manipulator has a
#: rotation is a PRE-REQ (the Little Robot turns only about its vertical R
#: axis, IV.5).
AXES = ("X", "Y", "Z", "RX", "RY", "R", "G", "VRX", "VRY", "VRZ", "VG")
#: The spellings of an axis that name another: RZ is R.
AXIS_ALIASES = {"RZ": "R"}
#: The rotations among :data:`AXES`.
ROTATIONS = ("RX", "RY", "R", "VRX", "VRY", "VRZ")
#: The force (or torque) reading on each axis, as LLAMA names them (appendix 1).
FORCES = {a: ("RFORCE" if a == "R" else a + "FORCE") for a in AXES}
#: The torques among :data:`FORCES`.
TORQUES = tuple(FORCES[a] for a in ROTATIONS)
#: The position reading of each axis (fig. 5.3's ``(SETQ Z1 ZPOS)``).
POSITIONS = {a: a + "POS" for a in AXES}
#: Every reading a strategy may name.
READINGS = tuple(FORCES.values()) + tuple(POSITIONS.values())
#: The thresholds a strategy may name bare (unquoted): the thesis's global
#: thresholds (V.3.2) and the named forces of LANGUAGE.md 8.  Any other
#: symbolic value is quoted (``"shift"``).
THRESHOLDS = (
    "DETECT-CONTACT", "EMERGENCY-STOP", "GRIP-FORCE", "CONTACT-FORCE", "LANDING-FORCE",
    "PROBE-FORCE", "INSERT-FORCE", "INSERTING-FORCE", "MAINTAIN-CONTACT", "SURFACE-FORCE", "CLAMP-FORCE",
)
#: Comparisons in force conditions, tests and PRE-REQS.
COMPARISONS = ("<", ">", "=", "<=", ">=")

#: The primitive types a strategy argument may have (TYPE), and PART: any part.
TYPES = ("CYL", "CYL-HOLE", "RECT", "RECT-HOLE", "PART")
HOLE_TYPES = ("CYL-HOLE", "RECT-HOLE")
#: The features a strategy may name on an argument of each type (LANGUAGE.md 3,
#: 7).  Inside a strategy FRONT names the end that faces the other argument (a
#: hole's entry, a peg's leading end) and BACK the other end, for every type;
#: SIDE is a cylinder's curved side and a cuboid's faces along its axis (its
#: walls).  A PART may be anything, so it has only what every type has.
TYPE_FEATURES = {
    "CYL": ("TOP", "BOTTOM", "SIDE", "CENTER", "FRONT", "BACK"),
    "CYL-HOLE": ("TOP", "BOTTOM", "SIDE", "CENTER", "FRONT", "BACK"),
    "RECT": ("TOP", "BOTTOM", "LEFT", "RIGHT", "FRONT", "BACK", "SIDE", "CENTER"),
    "RECT-HOLE": ("TOP", "BOTTOM", "LEFT", "RIGHT", "FRONT", "BACK", "SIDE", "CENTER"),
    "PART": ("TOP", "BOTTOM", "FRONT", "BACK", "SIDE", "CENTER"),
}
#: The pseudo-argument REFERENCE (the strategy's frame) and its features.
REFERENCE = "REFERENCE"
REFERENCE_FEATURES = ("X", "Y", "Z", "CENTER")
#: Names of the cell a strategy may use in its constraints besides its arguments.
CELL_NAMES = ("TABLE", "VISE", "HAND")

#: The plan operators (LANGUAGE.md 6) a strategy may carry out (OPERATOR).
OPERATORS = ("GRASP", "UNGRASP", "INSERT", "PUSH-INTO", "PLACE", "PLACE-IN-VISE", "REMOVE-FROM-VISE")

#: Measures a PRE-REQ may compare: name -> the roles of its arguments.
#: CLEARANCE: the hole's cross-section less the peg's (radial, metres);
#: LATERAL-ERROR: the largest offset of the peg's axis from the hole's at the
#: start (the hand's ACCURACY and the parts' UNCERTAINTY); RADIUS: a cylinder's
#: radius, a cuboid's smaller half-width across its axis; WIDTH: the smallest
#: width of a part's bounds (what the fingers close across); MAX-OPENING and
#: ACCURACY: the manipulator's; VISE-OPENING: the vise's MAX-OPENING.
MEASURES = {
    "CLEARANCE": ("peg", "hole"),
    "LATERAL-ERROR": ("peg", "hole"),
    "RADIUS": ("any",),
    "WIDTH": ("any",),
    "MAX-OPENING": (),
    "VISE-OPENING": (),
    "ACCURACY": (),
}
#: Predicates a PRE-REQ may state: name -> (roles, whether a length follows).
#: (HORIZONTAL HOLE): the hole's axis lies in the table's plane (a tilt about
#: the vertical R axis tilts the peg against it); (VERTICAL HOLE): along the
#: table's z; (SURFACE-AROUND HOLE d): material all round the hole's mouth out
#: to d beyond its rim (a sliding search has a surface to slide on, V.5.1).
PREDICATES = {"HORIZONTAL": (("hole",), False), "VERTICAL": (("hole",), False), "SURFACE-AROUND": (("hole",), True)}


def _span():
    return field(default=None, compare=False, repr=False)


# --- expressions ------------------------------------------------------------------


@dataclass(frozen=True)
class Quantity:
    """A number in SI; ``dimension`` is ``length``, ``angle``, ``force``, ``torque``
    or ``number`` (a plain factor)."""

    value: float
    dimension: str
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Parameter:
    """A value the Feedback Planner fills (V.1.4, V.3.2): a quoted name
    (``"shift"``), a named threshold (DETECT-CONTACT) or, ``implied``, the
    distance of a motion written without one (``(CHANGE Y)``)."""

    name: str
    span: SourceSpan | None = _span()
    implied: bool = False


@dataclass(frozen=True)
class Var:
    """A variable a SETQ of the strategy sets (fig. 5.3's Z1)."""

    name: str
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Reading:
    """A reading of the manipulator: ``ZPOS``, ``XFORCE`` ... (fig. 5.3; GETHF)."""

    name: str
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Measure:
    """A PRE-REQ's measure of the cell (:data:`MEASURES`) over strategy
    arguments: ``(CLEARANCE PEG HOLE)``, ``(WIDTH OBJ)``, ``MAX-OPENING``."""

    name: str
    args: tuple[str, ...] = ()
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Arith:
    """``(+ a b ...)``, ``(- a ...)``, ``(* a b ...)``, ``(/ a b)``."""

    op: str
    args: tuple["Expr", ...]
    span: SourceSpan | None = _span()


Expr = Union[Quantity, Parameter, Var, Reading, Measure, Arith]


# --- tests --------------------------------------------------------------------------


@dataclass(frozen=True)
class Compare:
    """``(left op right)``: a force test (``(YFORCE = 0)``), a comparison of
    values, or a PRE-REQ's ``(CLEARANCE < 0.01)``."""

    op: str
    left: Expr
    right: Expr
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Logic:
    """``(AND test ...)``, ``(OR test ...)``, ``(NOT test)``."""

    op: str
    args: tuple["Test", ...]
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class ContactTest:
    """``(CONTACT? axis min max)`` (V.3.2); min and max may be symbolic."""

    axis: str
    low: Expr
    high: Expr
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Always:
    """``T``: the branch taken when no earlier one was."""

    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Predicate:
    """A PRE-REQ predicate (:data:`PREDICATES`) on strategy arguments:
    ``(HORIZONTAL HOLE)``, ``(SURFACE-AROUND HOLE (* 2 LATERAL-ERROR))``."""

    name: str
    args: tuple[str, ...]
    amount: Expr | None = None
    span: SourceSpan | None = _span()


Test = Union[Compare, Logic, ContactTest, Always, Predicate]


# --- actions ------------------------------------------------------------------------


@dataclass(frozen=True)
class Motion:
    """``(CHANGE axis [BY amount] [WITH|WHILE condition])`` or ``(MOVE axis [TO
    position] ...)`` in the strategy's frame (V.1.3).  ``amount`` None: the
    Feedback Planner chooses it (expansion makes it an implied
    :class:`Parameter`); ``mode`` is ``WITH`` (move so as to make the condition
    hold), ``WHILE`` (move while it holds) or None (the planner guards it)."""

    verb: str
    axis: str
    amount: Expr | None = None
    mode: str | None = None
    condition: Test | None = None
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Setq:
    """``(SETQ var expr)``."""

    var: str
    value: Expr
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Simult:
    """``(SIMULT motion ...)``: single-axis motions run together, each axis once."""

    motions: tuple[Motion, ...]
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Fail:
    """``(ERROR ["why"])`` inside a COND branch."""

    message: str = ""
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Repeat:
    """``(REPEAT count action ...)``: the actions again and again, at most
    ``count`` times, until an ``(EXIT)`` inside them -- the loop a search needs
    (V.5.1's square spiral; beyond the thesis, VII.2: "loops").  The Feedback
    Planner simulates it as one uncertain position (docs/plans.md)."""

    count: "Expr"
    steps: tuple["Step", ...]
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Exit:
    """``(EXIT)``: leave the innermost REPEAT."""

    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Call:
    """``(NAME arg ...)``: a call of another strategy, its arguments the
    caller's argument names (V.1.3: expanded as a macro)."""

    name: str
    args: tuple[str, ...]
    span: SourceSpan | None = _span()
    arg_spans: tuple[SourceSpan | None, ...] = field(default=(), compare=False, repr=False)


@dataclass(frozen=True)
class Branch:
    """One ``(test action ...)`` of a COND."""

    test: Test
    actions: tuple["Step", ...]
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Cond:
    """``(COND (test action ...) ...)`` (V.1.3)."""

    branches: tuple[Branch, ...]
    span: SourceSpan | None = _span()


Action = Union[Motion, Setq, Simult, Cond, Repeat, Exit, Call, Fail]


@dataclass(frozen=True)
class Step:
    """``(TAG : action SUCH-THAT constraint)``, or an untagged action (``tag``
    None: it is named by its position, from 1)."""

    tag: str | None
    action: Action
    such_that: Relation | None = None
    span: SourceSpan | None = _span()


@dataclass(frozen=True)
class Strategy:
    """One STRATEGY form (thesis fig. 5.3; LANGUAGE.md 7).

    ``types`` maps each argument to the types it admits (none listed: any,
    ``("PART",)``); ``operators`` are the plan operators it carries out (the
    ``(OPERATOR ...)`` clause, docs/plans.md); ``prereqs`` what the chooser
    tests; ``source`` the file it was read from."""

    name: str
    params: tuple[str, ...]
    types: tuple[tuple[str, tuple[str, ...]], ...]
    reference: Relation | None
    prereqs: tuple[Test, ...]
    initial: Relation | None
    steps: tuple[Step, ...]
    operators: tuple[str, ...] = ()
    span: SourceSpan | None = _span()
    source: str = ""

    def type_of(self, param: str) -> tuple[str, ...]:
        for name, kinds in self.types:
            if name == param:
                return kinds
        return ("PART",)
