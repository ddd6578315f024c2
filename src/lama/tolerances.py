"""Every numerical tolerance LAMA uses, in one documented place.

All values are SI (metres, radians, cubic metres) unless the name says otherwise.
An algorithm never writes a literal epsilon: it imports one of these.
"""

from lama.units import INCH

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

# --- rounding and degenerate cases ----------------------------------------------
# What double precision leaves behind, kept apart from the tolerances LAMA
# decides with (LENGTH_EPS, DIRECTION_EPS, OVERLAP_EPS): these only tell a value
# that is exact in principle from its computed neighbour.

#: A length (metres) computed by one route and compared with an exact bound, or
#: with the same length computed by another, is at the bound when within this:
#: an opening at the hand's maximum, a hand origin on its reach box's side, a
#: point of a range's line on a box's face, two FINDSPACE answers at the same
#: distance.  A thousandth of LENGTH_EPS, far above rounding on a cell (~1e-16 m
#: per metre).
ROUNDING_LENGTH = 1e-12

#: An angle (radians) within this of a bound (a full turn, the wrap at 2 pi) is
#: at the bound: the rounding of adding and wrapping angles.
ROUNDING_ANGLE = 1e-12

#: A quantity made of unit vectors -- a sine (the norm of a cross product), a
#: cosine, a component -- closer than this to zero is zero: the vectors are
#: parallel and the axis between them undefined, a direction has no component
#: there, the Euler angles are in gimbal lock.  Far below DIRECTION_EPS, so
#: only true degeneracy takes the special case.
DEGENERATE_EPS = 1e-12

#: ``rotation_between`` turns an opposite direction a half turn about its cross
#: product with x, or with y when that cross product (a sine) is below this:
#: any value far from 0 and 1 keeps the axis well conditioned.
PERPENDICULAR_PICK = 1e-6

#: A planar cross product of two lengths (square metres) within this of zero is
#: zero: FINDSPACE's footprint hull drops a collinear point and two edges are
#: parallel (no crossing).  The rounding of products of lengths near a metre.
ROUNDING_AREA = 1e-18

#: A point of the plane within this (metres) outside FINDSPACE's region is
#: inside: candidates on the region's sides are computed, not copied.
REGION_EDGE_EPS = 1e-15

#: A point within this (square metres, its cross product with a clipping edge)
#: outside a clipping edge of two faces' outlines is inside: LINK's face
#: overlap keeps the points on the edge.
CLIP_EDGE_EPS = 1e-15

#: A fraction of a motion (0 to 1, the kinematic backend's progress along it)
#: within this of 1 is the whole motion: the rounding of summing its steps.
ROUNDING_FRACTION = 1e-12

#: A number ``lama summary`` prints (a length or a volume in the file's unit, a
#: mass, a density, an angle in degrees) whose magnitude is below this prints
#: as 0: what placing and converting leave of a zero, not a value.
PRINT_ZERO = 1e-12

#: A floor under a denominator that may be zero (a segment of no length, a box
#: of no volume as a sampling weight, a grasp set of no extent): not a
#: tolerance, it decides no comparison, it only keeps a quotient finite.
DIVISION_FLOOR = 1e-300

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

# --- executing LLAMA (lama.llama, lama.sim) -------------------------------------

#: Two force readings within this (newtons, or newton-metres for torques) are
#: equal, for LLAMA's ``=`` tests (Inoue's "(?FX)": "the actual force ... is
#: within some global value of the force destination", thesis V.1.1).
FORCE_EQ_TOL = 0.01

#: How far (in each entry of the rotation matrix) LOCAL-REFF's axes may be from
#: the table's axes permuted and signed.
REFF_AXIS_EPS = 1e-6

#: Kinematic backend: a touching pair whose distance changes slower than this
#: fraction of the relative speed is sliding, not approaching.  Coal's normals
#: at touching contacts stray by up to a few 1e-5 (a block resting on the table,
#: pushed along it by a finger: 2.1e-5 along x), so a slide along a face must
#: not count as closing on it; a face inclined by 1e-4 rad (0.006 degree) to
#: the motion is taken as parallel.
SLOPE_EPS = 1e-4

#: Kinematic backend: the size of a motion (metres: its travel, its change of
#: opening, its turn times the turning pieces' reach) of which SLOPE_EPS is a
#: fraction is at least this, so a motion of no size still tells an approaching
#: contact from a sliding one by a threshold above zero.
MOTION_SCALE_FLOOR = 1e-12

#: Kinematic backend: a pressing motion seeks contact again after every
#: PRESS_SEGMENT_RESOLUTIONS resolutions of its travel, but after no less than
#: this fraction of the motion: a long motion seeks at most a million times.
PRESS_SEGMENT_FLOOR = 1e-6

#: Kinematic backend, compliance: a touching contact is not closing when the
#: hand's velocity into it is no more than this times the velocity's size (or
#: this, for a velocity under 1); a velocity solves the contacts' equations
#: when its residual is within the same.
COMPLIANCE_EPS = 1e-9

#: Kinematic backend, stop force: besides each level at which a test or a push
#: trips, the force just past it is tried -- this much more, relative and
#: absolute (newtons) -- so a strict test (``>``) trips there and not one
#: rounding later.
STOP_FORCE_NUDGE = 1e-12

#: Kinematic backend: rotation contacts are located to within this fraction of
#: the manipulator's RESOLUTION (the step of conservative advancement).
PROBE_FRACTION = 0.25

#: Kinematic backend: contact-normal components below this are rounded to 0, so
#: a face-on contact reads a force along one axis only, not coal's 1e-6 noise.
NORMAL_SNAP = 1e-5

# --- grasp sets (lama.grasp) -----------------------------------------------

#: A grasp set's principal axis (an LGSET's y, a PGSET[1]'s z) is *aligned*
#: with the hand's z when the angle between them is below this (radians).  The
#: Little Robot reaches a grasp set only so (thesis IV.5); parts placed with
#: ANGLES such as PI/2 are off by rounding (~1e-16), far below it.
ALIGN_ANGLE_EPS = 1e-6

#: How far (metres) below a gripped face a hole must reach for its mouth to be
#: "under" a finger (thesis VII.2 (3): holes as constraining objects).  The
#: slab of this depth under each contact surface is intersected with the holes;
#: 0.1 mm is far above the fine cylinders' 1 um sagitta
#: (:data:`lama.tolerances.CYLINDER_SAGITTA`) and far below any primitive.
MOUTH_DEPTH = 1e-4

#: A legal range narrower than this (metres, or radians times the grasp set's
#: radius) on some axis is a sliver; it is kept (closed sets keep faces) but a
#: chosen grasp must come from a range that is not one.
SLIVER_WIDTH = 1e-9

# --- paths (lama.paths) ----------------------------------------------------

#: Two values of R closer than this (radians) are the same rotation.
PATH_ANGLE_EPS = 1e-9

#: How much larger than the true swept volume the cover of a segment that turns
#: R may be (metres): 0.001 in, the Little Robot's resolution (thesis I.1), a
#: fifth of its accuracy -- "we do not need to know the shape of the volume
#: swept out along a path to an accuracy greater than of the manipulator"
#: (IV.7.1).  A turning segment is swept in parts short enough for it.
SWEEP_TURN_EXCESS = 0.001 * INCH

#: The resolution (metres) to which the ends of a contact range are found:
#: 1 nm, far below the manipulator's resolution (0.001 in).
CONTACT_RANGE_EPS = 1e-9

# --- relations as ranges and motion relations (lama.constraints) -------------

#: How far inside a relation's boundary a compiled range keeps its poses
#: (metres): twice RELATION_LENGTH_EPS, so every pose drawn from a range holds
#: when checked on the state, whatever the rounding of the two routes.
RANGE_MARGIN = 2e-6

#: FREE-TO-MOVE without an amount: the part must be free to move this far
#: (metres) both ways along the axis: 0.01 in, twenty times the clearances LAMA
#: plans for (so a peg held by a fit's clearance is not "free"), far below a
#: part's size.
FREE_MOVE_PROBE = 0.01 * INCH

#: FREE-TO-ROTATE without an amount: the part must be free to turn this far
#: (radians) both ways about the axis: 10 degrees, beyond the slack any fit
#: leaves a cuboid in a cuboid hole (clearance over half-size below 0.17).
FREE_ROTATE_PROBE = 0.17453292519943295

#: FREE-TO-MOVE / FREE-TO-ROTATE are checked at poses along the motion no
#: further apart than this (metres) for any point of the moving part: 0.001 in,
#: the Little Robot's resolution.  A collision shallower than about this, met
#: and left between two checked poses, can go unseen.
FREE_MOTION_STEP = 0.001 * INCH

# --- start states (lama.constraints.start_state) -----------------------------

#: The sagitta (metres) of the polygon a positive cylinder becomes when a start
#: state measures a held or clamped part's width across the fingers or the jaws
#: (cylinders true where it matters, docs/design.md principle 4): 10 nm, so a
#: rod's width is true to 20 nm, far below any ACCURACY the width is compared
#: with and below the digits a message prints (CYLINDER_SAGITTA, 1 um, would
#: report a 5 mm rod as 4.998 mm).  1e-9 costs ~30 s on the piston, 1e-8 ~0.5 s.
START_WIDTH_SAGITTA = 1e-8

# --- choosing strategies (lama.strategy.choose) -------------------------------

#: A hole's axis is *horizontal* for a tilting strategy's PRE-REQ
#: ``(HORIZONTAL HOLE)`` when it is within this angle (radians) of the table's
#: plane: a tenth of DROP-INTO's 0.1 rad tilt (thesis fig. 5.3), so the tilt the
#: Little Robot makes about its vertical R axis (IV.5) still tilts the peg
#: against the hole's axis by at least nine tenths of itself.
HORIZONTAL_AXIS_EPS = 0.01

#: How far (metres) inside a hole's entry face the PRE-REQ ``(SURFACE-AROUND
#: HOLE d)`` probes for material (a point that deep under the face, in the part's
#: solid, is surface to slide on): 10 um, far above the convex pieces'
#: 1 um sagitta (CYLINDER_SAGITTA) and far below any primitive a search slides on.
SURFACE_PROBE_DEPTH = 1e-5

#: The number of points on each ring around a hole's mouth the PRE-REQ
#: ``(SURFACE-AROUND HOLE d)`` probes (at the rim plus d, and halfway): 32, one
#: every 11.25 degrees, so no gap in the surface wider than a sixteenth of the
#: ring's circumference goes unseen.
SURFACE_PROBE_POINTS = 32

#: How far inside an angle bound a compiled range keeps its turns (radians):
#: twice RELATION_ANGLE_EPS, the angular twin of RANGE_MARGIN, so an ALMOST's
#: range of tilts (``lama.constraints.ranges``) holds when checked on the state.
RANGE_ANGLE_MARGIN = 2e-6
