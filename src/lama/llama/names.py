"""The fixed vocabulary of LLAMA: axes, forces, readings, special forms, builtins.

Thesis appendix 1: the hand's parameters are ``x, y, z, rx, ry, rz`` ("r
indicates rotation") and ``g`` (the grip distance); the vise has ``vrx, vry,
vrz`` ("vr for vise rotation") and ``vg`` (the vise grip).  LANGUAGE.md 8 adds
``R`` as another name of ``RZ`` (the Little Robot's wrist rotation, thesis I.1).

Forces (appendix 1: "a force parameter {xforce, yforce, zforce, rforce}"):
every axis ``A`` has the force ``AFORCE`` along or about it, except that the
torque about z is ``RFORCE`` (``RZFORCE`` is accepted as another name, as
``RZ`` is for ``R``).  ``RXFORCE`` and ``RYFORCE`` (the wrist's torques about
x and y) and the vise's ``VRXFORCE VRYFORCE VRZFORCE VGFORCE`` are LAMA's
completion of the thesis's list, so that every reading of a six-axis wrist
sensor, the grip and the vise has a name.

``(GETHF name)`` (thesis V.1.1, fig. 5.2: ``(GETHF ZPOS)``) reads a position,
``APOS`` for axis ``A`` (``RPOS`` = ``RZPOS``), or a force by its force name.
"""

from __future__ import annotations

from lama.units import WRAPPERS

#: Every axis the language names, in a fixed order (canonical spellings).
AXES: tuple[str, ...] = ("X", "Y", "Z", "RX", "RY", "R", "G", "VRX", "VRY", "VRZ", "VG")

#: Other spellings of axes: the written name -> the canonical one.
AXIS_ALIASES: dict[str, str] = {"RZ": "R"}

#: Every written axis name (canonical and aliases).
AXIS_NAMES: frozenset[str] = frozenset(AXES) | frozenset(AXIS_ALIASES)

#: The hand's translation axes (table frame) and rotation axes.
TRANSLATIONS: tuple[str, ...] = ("X", "Y", "Z")
ROTATIONS: tuple[str, ...] = ("RX", "RY", "R")
#: The vise's rotations (about the table's axes through the vise's grip frame).
VISE_ROTATIONS: tuple[str, ...] = ("VRX", "VRY", "VRZ")
#: Axes measured as lengths (the rest are angles).
LENGTH_AXES: frozenset[str] = frozenset(("X", "Y", "Z", "G", "VG"))

#: Axis (canonical) -> its force's canonical name.
AXIS_FORCE: dict[str, str] = {
    "X": "XFORCE",
    "Y": "YFORCE",
    "Z": "ZFORCE",
    "RX": "RXFORCE",
    "RY": "RYFORCE",
    "R": "RFORCE",
    "G": "GFORCE",
    "VRX": "VRXFORCE",
    "VRY": "VRYFORCE",
    "VRZ": "VRZFORCE",
    "VG": "VGFORCE",
}
#: Force (canonical) -> its axis.
FORCE_AXIS: dict[str, str] = {f: a for a, f in AXIS_FORCE.items()}
FORCE_ALIASES: dict[str, str] = {"RZFORCE": "RFORCE"}
FORCES: tuple[str, ...] = tuple(AXIS_FORCE.values())
FORCE_NAMES: frozenset[str] = frozenset(FORCES) | frozenset(FORCE_ALIASES)
#: The readings that are torques (about the rotation axes), in newton-metres:
#: their thresholds and readings are torques (lama.units.Dimension.TORQUE).
TORQUE_FORCES: frozenset[str] = frozenset(("RXFORCE", "RYFORCE", "RFORCE", "RZFORCE",
                                           "VRXFORCE", "VRYFORCE", "VRZFORCE"))

#: Position readings for GETHF: ``APOS`` -> axis.
POSITION_READINGS: dict[str, str] = {a + "POS": a for a in AXES}
POSITION_READINGS["RZPOS"] = "R"
#: Everything GETHF may read.
READINGS: frozenset[str] = frozenset(POSITION_READINGS) | FORCE_NAMES

#: The comparison operators of a force test (appendix 1: "{<, >, =}"; LAMA
#: adds <= and >=).
FORCE_OPS: tuple[str, ...] = ("<", ">", "=", "<=", ">=")

#: Forms with their own shape (never function calls).
SPECIAL_FORMS: frozenset[str] = frozenset(
    (
        "SETQ", "DEFUN", "COND", "PROG", "RETURN", "GO", "AND", "OR",
        "CHANGE", "MOVE", "SIMULT", "CONTACT?", "GETHF", "ERROR", "UNITS",
    )
)

#: Builtin functions (arguments evaluated) and their arity: (least, most); most
#: None means any number.
BUILTINS: dict[str, tuple[int, int | None]] = {
    "+": (1, None),
    "-": (1, None),
    "*": (1, None),
    "/": (2, 2),
    "<": (2, 2),
    ">": (2, 2),
    "=": (2, 2),
    "<=": (2, 2),
    ">=": (2, 2),
    "NOT": (1, 1),
    "REFF": (3, 3),
    "ATTACH": (2, 2),
}

#: Constants.
CONSTANTS: frozenset[str] = frozenset(("T", "NIL"))

#: Variables every program starts with (thesis appendix 1: "two global base
#: coordinate systems known as ARM-REFF and TABLE-REFF"; LOCAL-REFF, the frame
#: motions are written in, starts as the table's; EMERGENCY-STOP has a default,
#: see :data:`lama.llama.interpreter.DEFAULT_EMERGENCY_STOP`).  ``ARM`` and
#: ``TABLE`` are the short names the thesis's examples use.
PREDEFINED: frozenset[str] = frozenset(
    ("TABLE", "TABLE-REFF", "ARM", "ARM-REFF", "LOCAL-REFF", "EMERGENCY-STOP", "PI")
)

#: Names a program may not bind (SETQ, parameters, PROG variables).
UNBINDABLE: frozenset[str] = CONSTANTS | frozenset(("TABLE", "TABLE-REFF", "ARM", "ARM-REFF", "PI"))

#: Unit wrappers (lama.units.WRAPPERS) are read as quantities, not calls.
UNIT_WRAPPERS: frozenset[str] = frozenset(WRAPPERS)

#: Length units a program may declare with (UNITS ...): bare lengths are in it.
PROGRAM_UNITS: tuple[str, ...] = ("INCH", "MM", "M")


def canonical_axis(name: str) -> str:
    """``R`` for ``RZ``; every other axis name is its own canonical name."""
    return AXIS_ALIASES.get(name, name)


def canonical_force(name: str) -> str:
    return FORCE_ALIASES.get(name, name)


__all__ = [
    "AXES",
    "AXIS_ALIASES",
    "AXIS_FORCE",
    "AXIS_NAMES",
    "BUILTINS",
    "CONSTANTS",
    "FORCES",
    "FORCE_ALIASES",
    "FORCE_AXIS",
    "FORCE_NAMES",
    "FORCE_OPS",
    "LENGTH_AXES",
    "POSITION_READINGS",
    "PREDEFINED",
    "PROGRAM_UNITS",
    "READINGS",
    "ROTATIONS",
    "SPECIAL_FORMS",
    "TORQUE_FORCES",
    "TRANSLATIONS",
    "UNBINDABLE",
    "UNIT_WRAPPERS",
    "VISE_ROTATIONS",
    "canonical_axis",
    "canonical_force",
]
