"""Units of length, angle and force, and their conversion to SI.

LANGUAGE.md section 2: a file's lengths are in its ``(UNITS ...)`` (default
INCH, the thesis's unit); LAMA computes in SI (metres, radians, newtons) and
prints back in the file's unit.
"""

from __future__ import annotations

import math
from enum import Enum


class Dimension(Enum):
    """What a quantity measures."""

    LENGTH = "length"
    ANGLE = "angle"
    FORCE = "force"
    NUMBER = "number"


#: Metres per inch: the thesis's unit, defined once (every module that needs an
#: inch imports this).
INCH = 0.0254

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
    "OUNCE": (Dimension.FORCE, 0.27801385095378),
    "OUNCES": (Dimension.FORCE, 0.27801385095378),
    "POUND": (Dimension.FORCE, 4.4482216152605),
    "POUNDS": (Dimension.FORCE, 4.4482216152605),
}

#: Short printed names of the file units, for summaries.
UNIT_ABBREVIATION = {"INCH": "in", "MM": "mm", "M": "m"}


def length_from_si(value: float, unit: str) -> float:
    """``value`` metres in ``unit``."""
    return value / LENGTH_UNITS[unit]


def volume_from_si(value: float, unit: str) -> float:
    """``value`` cubic metres in cubic ``unit``."""
    return value / LENGTH_UNITS[unit] ** 3
