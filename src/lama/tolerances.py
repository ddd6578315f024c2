"""Every numerical tolerance LAMA uses, in one documented place.

All values are SI (metres, radians, cubic metres) unless the name says otherwise.
An algorithm never writes a literal epsilon: it imports one of these.
"""

#: Two lengths closer than this are the same length (1 nanometre).  The
#: clearances LAMA works at are ~12.7 micrometres, so this is 1e-4 of them.
LENGTH_EPS = 1e-9

#: Two unit vectors whose components differ by less than this are the same
#: direction; a dot product within this of zero is perpendicular.
DIRECTION_EPS = 1e-9

#: A rotation matrix is orthonormal when ``|R^T R - I|`` is below this.
ORTHONORMAL_EPS = 1e-9

#: A plane clips a convex polyhedron only when some vertex lies further than
#: this beyond it; points within it count as on the plane.  Touching is not
#: intersecting: solids that share only a face, an edge or a point are disjoint.
CLIP_EPS = 1e-12

#: A convex piece whose volume is below this (cubic metres; a cube of side
#: 1 micrometre is 1e-18) is discarded by the convex decomposition as a sliver
#: of rounding, not material.
PIECE_VOLUME_EPS = 1e-21

#: The largest distance the outer surface of a positive cylinder may lie inside
#: the true cylinder in the convex pieces given to collision checks and physics
#: (the sagitta of the fine polygon).  Holes are never approximated this way: a
#: bore keeps its circumscribed n-gon exactly.
CYLINDER_SAGITTA = 1e-6

#: Polygon sides used for the true-solid volume of a cylinder overlapping other
#: primitives (Richardson extrapolation of this and twice this many sides).
TRUE_VOLUME_SIDES = 256

#: Relative agreement expected between two exact computations of one volume
#: (a CSG mesh in double precision and the analytic inclusion-exclusion value).
VOLUME_REL_EPS = 1e-9

# --- the spatial model (INTERSECTION, swept volumes, FINDSPACE) ---------------

#: Two solids overlapping by no more than this depth (metres), or apart by no
#: more than it, *touch*; they collide only beyond it.  A part resting on the
#: table touches it; a peg in a hole with clearance touches nothing.  0.1
#: micrometre: far below the 12.7 um clearances LAMA plans for, far above rounding.
OVERLAP_EPS = 1e-7

#: The largest arc (radians) of a rotation bounded by one convex piece of a
#: swept volume; a longer rotation is split into equal arcs no longer than this.
SWEEP_ARC_MAX = 0.2617993877991494  # pi / 12

#: Widths (metres) below which an interval of a box set is treated as a point:
#: it is kept (a zero-width range is a legal, if tight, range), never dropped.
INTERVAL_EPS = 1e-12

# --- checking relations on a state (lama.constraints.evaluate) ---------------

#: A relation's distances hold within this (metres): 1 micrometre, a tenth of
#: the clearances LAMA plans for and far above the solver's rounding.
RELATION_LENGTH_EPS = 1e-6

#: A relation's angles hold within this (radians).
RELATION_ANGLE_EPS = 1e-6
