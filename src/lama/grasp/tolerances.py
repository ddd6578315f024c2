"""The knob defaults of the grasp computation; its tolerances live in lama.tolerances.

The project-wide tolerances live in :mod:`lama.tolerances`; these are the ones
only the grasp layer uses (thesis chapter IV).  All values are SI (metres,
radians) unless the name says otherwise.  An algorithm of :mod:`lama.grasp`
never writes a literal epsilon: it imports one of these (or the project's).
"""

import lama.tolerances as _tolerances
from lama.units import INCH


ALIGN_ANGLE_EPS = _tolerances.ALIGN_ANGLE_EPS  # see lama.tolerances

MOUTH_DEPTH = _tolerances.MOUTH_DEPTH  # see lama.tolerances

#: Sectors a curved contact surface (a cylinder's side) is cut into when its
#: hole mouths are found: each sector's slab is convex, so mouths stay convex
#: pieces whose angle ranges are their own (a hole straight through the axis
#: would otherwise span every angle).
MOUTH_SECTORS = 32

#: Strips of the stair-step inner approximation of a disc (an LGSET[2] on a
#: cylinder's end face) and of a tilted reach polygon: every point of the boxes
#: lies inside the disc or polygon, so a grasp in them is on the surface.
DISC_STRIPS = 8

#: Cells a polar grasp set's angle range is cut into when the reach box is
#: applied to it (the hand's origin moves on a circle; each cell's constraint
#: is solved for the worst angle of the cell, so the result is sound).
REACH_ANGLE_CELLS = 64

#: Cells of a turn in which a polar grasp set's rules look for the angles at
#: which the hand meets an obstacle (each cell's test is an interval bound, so
#: the angles ruled out are a superset, by at most one cell, of the exact ones).
POLAR_CELLS = 720

#: Consecutive angle cells a PGSET[2]'s rule joins into one box, its range of
#: radii the hull of theirs (sound; 16 cells of 0.5 degree is 8 degrees): the
#: box sets stay small.
PGSET2_RUN_CELLS = 16

#: Where a PGSET[3]'s fingertips sit along the approach, as a fraction of the
#: radius beyond the axis (thesis IV.3.2 fixes the fingers across the side but
#: not their depth): at half a radius past the axis the contact lines (at the
#: axis's level) lie inside the finger plates, not on their tips' edges.
PGSET3_TIP_DEPTH_FRACTION = 0.5

#: Sides of the circumscribed polygon that stands for the gripped cylinder when
#: the wrist is tested against it (the fingers never are: they straddle it).
#: It contains the true cylinder, so the test stays sound, and it spares the
#: intersection of the wrist's swept cover with the 1 um fine polygon of
#: hundreds of sides; its corners stand at most 1/cos(pi/16) - 1 (2 %) of the
#: radius beyond the cylinder.
OWN_CYLINDER_SIDES = 16

#: Fewest lattice points per axis on which a polar grasp set's best point is
#: sought within each box of its robust range (LGSETs are solved exactly).
CHOICE_LATTICE = 5

#: Legal areas within this factor of each other count as equal when grasps of
#: one preference are compared (thesis IV.6 (2)); the next criteria decide.
#: Areas are bucketed as floor(log(largest / area) / log(AREA_TIE_RATIO)).
AREA_TIE_RATIO = 2.0

#: Distances from the grip to the centre of gravity are compared in steps of
#: this (metres, 0.1 in; thesis IV.6 (4)); within a step the slip torque decides.
DISTANCE_TIE_STEP = 0.1 * INCH

SLIVER_WIDTH = _tolerances.SLIVER_WIDTH  # see lama.tolerances

#: How far (in the grasp set's parameters: metres, or radians) the universe in
#: which a legal range's holes are found reaches beyond the range's bounds and
#: twice the margin: the complement then holds the range's whole outside, so
#: growing the holes by the margin shrinks the range at its outer edges too.
UNIVERSE_MARGIN = 1e-9

#: A convex polygon (a tilted reach polygon in a grasp set's parameters) whose
#: area is within this fraction of its aligned bounding box's is that box: an
#: aligned rectangle, kept exactly instead of as a stair-step.
RECTANGLE_AREA_REL_EPS = 1e-9

__all__ = [
    "ALIGN_ANGLE_EPS",
    "AREA_TIE_RATIO",
    "CHOICE_LATTICE",
    "DISC_STRIPS",
    "DISTANCE_TIE_STEP",
    "MOUTH_DEPTH",
    "MOUTH_SECTORS",
    "OWN_CYLINDER_SIDES",
    "PGSET2_RUN_CELLS",
    "PGSET3_TIP_DEPTH_FRACTION",
    "POLAR_CELLS",
    "REACH_ANGLE_CELLS",
    "RECTANGLE_AREA_REL_EPS",
    "SLIVER_WIDTH",
    "UNIVERSE_MARGIN",
]
