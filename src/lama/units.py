"""Units of length, angle, force and torque, and their conversion to SI.

LANGUAGE.md section 2: a file's lengths are in its ``(UNITS ...)`` (default
INCH, the thesis's unit); LAMA computes in SI (metres, radians, newtons,
newton-metres) and prints back in the file's unit.

Torques (the wrist's RFORCE, the vise's VRYFORCE, ...) have their own
dimension (docs/semantics.md 9).  A plain number standing for a torque is in
newton-metres under every (UNITS ...), as a plain force is in newtons and a
plain angle in radians: only lengths follow a file's unit.  A force where a
torque is expected is that force at :data:`TORQUE_LEVER`.
"""

from __future__ import annotations

import math
from enum import Enum


class Dimension(Enum):
    """What a quantity measures."""

    LENGTH = "length"
    ANGLE = "angle"
    FORCE = "force"
    TORQUE = "torque"
    NUMBER = "number"


#: Metres per inch: the thesis's unit, defined once (every module that needs an
#: inch imports this).
INCH = 0.0254

#: Newtons per ounce-force and per pound-force.
OUNCE = 0.27801385095378
POUND = 4.4482216152605

#: The lever (metres) at which a force stands for a torque: a force threshold on
#: a torque test (the thesis's ``(CHANGE R BY (RADIAN 0.1) WHILE (RFORCE <
#: "detect-contact"))``, V.4) and EMERGENCY-STOP's bound on the torques.  One
#: inch: the thesis's unit, and the radius the physical backend turns rotations
#: into lengths with (lama.sim.physics.ROTATION_RADIUS); DETECT-CONTACT's 4 oz
#: (1.11 N) is then 0.028 N m (docs/semantics.md 9).
TORQUE_LEVER = INCH

#: Metres per unit of length.
LENGTH_UNITS: dict[str, float] = {"INCH": INCH, "MM": 0.001, "M": 1.0, "CM": 0.01}

#: Length-unit symbols a file may name in (UNITS ...).
FILE_UNITS = ("INCH", "MM", "M")

#: Wrapper symbol -> (dimension, SI factor).  Singular and plural both accepted.
WRAPPERS: dict[str, tuple[Dimension, float]] = {
    "INCH": (Dimension.LENGTH, INCH),
    "INCHES": (Dimension.LENGTH, INCH),
    "MM": (Dimension.LENGTH, 0.001),
    "CM": (Dimension.LENGTH, 0.01),
    "M": (Dimension.LENGTH, 1.0),
    "METRE": (Dimension.LENGTH, 1.0),
    "METRES": (Dimension.LENGTH, 1.0),
    "DEGREE": (Dimension.ANGLE, math.pi / 180.0),
    "DEGREES": (Dimension.ANGLE, math.pi / 180.0),
    "RADIAN": (Dimension.ANGLE, 1.0),
    "RADIANS": (Dimension.ANGLE, 1.0),
    "NEWTON": (Dimension.FORCE, 1.0),
    "NEWTONS": (Dimension.FORCE, 1.0),
    "OUNCE": (Dimension.FORCE, OUNCE),
    "OUNCES": (Dimension.FORCE, OUNCE),
    "POUND": (Dimension.FORCE, POUND),
    "POUNDS": (Dimension.FORCE, POUND),
    "NEWTON-METRE": (Dimension.TORQUE, 1.0),
    "NEWTON-METRES": (Dimension.TORQUE, 1.0),
    "NEWTON-METER": (Dimension.TORQUE, 1.0),
    "NEWTON-METERS": (Dimension.TORQUE, 1.0),
    "N-M": (Dimension.TORQUE, 1.0),
    "NEWTON-MM": (Dimension.TORQUE, 0.001),
    "NEWTON-INCH": (Dimension.TORQUE, INCH),
    "NEWTON-INCHES": (Dimension.TORQUE, INCH),
    "OUNCE-INCH": (Dimension.TORQUE, OUNCE * INCH),
    "OUNCE-INCHES": (Dimension.TORQUE, OUNCE * INCH),
    "POUND-INCH": (Dimension.TORQUE, POUND * INCH),
    "POUND-INCHES": (Dimension.TORQUE, POUND * INCH),
}

#: Short printed names of the file units, for summaries.
UNIT_ABBREVIATION = {"INCH": "in", "MM": "mm", "M": "m"}


def length_from_si(value: float, unit: str) -> float:
    """``value`` metres in ``unit``."""
    return value / LENGTH_UNITS[unit]


def volume_from_si(value: float, unit: str) -> float:
    """``value`` cubic metres in cubic ``unit``."""
    return value / LENGTH_UNITS[unit] ** 3
