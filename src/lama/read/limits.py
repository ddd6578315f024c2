"""The legal range of every number the notation reads, in one place (LANGUAGE.md 2-5).

A number is checked where it is read, against the range of its slot; a value
outside it is a :class:`lama.errors.LamaModelError` at the number, saying the
range in the file's unit.  The ranges keep every value finite and of a size
the geometry is built for: LAMA's tolerances are nanometres to micrometres
(:mod:`lama.tolerances`), the thesis's cell is a 24 in table (I.1), so a size
below a micrometre or a cell larger than a room is a typo, not a part.
docs/language.md ("Number ranges") lists them for users.

All bounds are SI (metres, radians; a density in kg/m^3; counts and fractions
plain).  The text limits (nesting, INCLUDE depth) are here too: the
S-expression reader (:mod:`lama.read.sexpr`) is shared by ``.lama`` files and
LLAMA programs, and a Python stack must never be what stops a deep input.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION, Dimension

#: The largest size, and the largest distance from the table's centre, of
#: anything in a cell: 10 m (about 394 in), a room; the thesis's table is 24 in.
MAX_EXTENT = 10.0

#: The smallest size of a primitive, a table, a hand or a manipulator's
#: accuracy: 1 micrometre, ten times :data:`lama.tolerances.OVERLAP_EPS`
#: (below it, touching and overlapping cannot be told apart) and a tenth of
#: the 12.7 um clearances LAMA plans for.
MIN_SIZE = 1e-6

#: The largest angle, either way: two turns (720 degrees).  Any pose is reached
#: within one; more is a slip of the keyboard.
MAX_ANGLE = 4.0 * math.pi

#: The largest uncertainty of an angle (PLACE's UNCERTAINTY ANGLE and TILT,
#: ALMOST's angular tolerance): half a turn, beyond which every orientation is
#: possible anyway.
MAX_ANGLE_UNCERTAINTY = math.pi

#: Densities a PART may have, kg/m^3: from a foam (1) to beyond osmium
#: (22,590), 1e5.
MIN_DENSITY = 1.0
MAX_DENSITY = 1e5

#: The number of SIDES of a cylinder's polyhedral model: at least a triangle,
#: at most 256 (the polygons of :data:`lama.tolerances.TRUE_VOLUME_SIDES`),
#: where the model is within 0.01 % of the true cylinder's radius and the
#: convex pieces of a part are still few enough to decompose in a second.
MIN_SIDES = 3
MAX_SIDES = 256

#: The smallest magnitude a number written in a file may have, other than 0:
#: a double's smallest normal value (about 2.2e-308).  Below it a double is
#: subnormal and the first product turns it into 0 (an emergency stop of
#: 5e-324 N is 0 N-m as a torque): such a number is a typo, never a quantity.
MIN_MAGNITUDE = sys.float_info.min

#: How deep brackets may nest in a ``.lama`` file or a LLAMA program: 64.  The
#: thesis's deepest forms nest about six; the bound keeps every recursive
#: stage of reading, printing and running far inside Python's stack.
MAX_NESTING = 64

#: How deep INCLUDEs may chain (a file including a file including ...).
MAX_INCLUDE_DEPTH = 16


@dataclass(frozen=True)
class Range:
    """The legal values of one kind of number, SI: ``low`` .. ``high``.

    ``low_open``/``high_open`` exclude the bound itself (a fraction is strictly
    between 0 and 1).  ``what`` names the kind in messages ("a size").
    """

    what: str
    dimension: Dimension
    low: float
    high: float
    low_open: bool = False
    high_open: bool = False

    def contains(self, value: float) -> bool:
        if not math.isfinite(value):
            return False
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below

    def describe(self, unit: str) -> str:
        """The range in the file's ``unit`` (lengths) or radians, for messages."""
        lo, hi = self.low, self.high
        suffix = ""
        if self.dimension is Dimension.LENGTH:
            lo, hi = lo / LENGTH_UNITS[unit], hi / LENGTH_UNITS[unit]
            suffix = " " + UNIT_ABBREVIATION.get(unit, unit.lower())
        elif self.dimension is Dimension.ANGLE:
            suffix = " rad"
        left = "above" if self.low_open else "from"
        right = "below" if self.high_open else "to"
        return f"{left} {lo:.6g} {right} {hi:.6g}{suffix}"


#: A size: an edge, a radius, a length, a table's, a vise's, a hand's sizes,
#: an opening, an accuracy or a resolution.
SIZE = Range("a size", Dimension.LENGTH, MIN_SIZE, MAX_EXTENT)
#: A coordinate or an offset: LINK's OFFSET, AT, NEAR, REACH, START X Y Z, the
#: amount of FREE-TO-MOVE.
COORDINATE = Range("a coordinate", Dimension.LENGTH, -MAX_EXTENT, MAX_EXTENT)
#: An angle: LINK's and PLACE's ANGLES, START R and VRY, FREE-TO-ROTATE's amount.
ANGLE = Range("an angle", Dimension.ANGLE, -MAX_ANGLE, MAX_ANGLE)
#: The opening of a hand or a vise at the start (START G and VG): from closed.
OPENING = Range("an opening", Dimension.LENGTH, 0.0, MAX_EXTENT)
#: A position uncertainty (PLACE's UNCERTAINTY POSITION) or a length tolerance (ALMOST).
LENGTH_TOLERANCE = Range("a length tolerance", Dimension.LENGTH, 0.0, MAX_EXTENT)
#: An angle uncertainty (UNCERTAINTY ANGLE and TILT) or an angle tolerance (ALMOST).
ANGLE_TOLERANCE = Range("an angle tolerance", Dimension.ANGLE, 0.0, MAX_ANGLE_UNCERTAINTY)
#: A PART's DENSITY, kg/m^3.
DENSITY = Range("a density (kg/m^3)", Dimension.NUMBER, MIN_DENSITY, MAX_DENSITY)
#: PARTLY's fraction of a FITS-IN.
FRACTION = Range("a fraction", Dimension.NUMBER, 0.0, 1.0, low_open=True, high_open=True)

#: Every range, for the documentation and its test.
RANGES = (SIZE, COORDINATE, ANGLE, OPENING, LENGTH_TOLERANCE, ANGLE_TOLERANCE, DENSITY, FRACTION)
