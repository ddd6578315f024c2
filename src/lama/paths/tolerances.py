"""Every tolerance, margin and budget of the path layer, in one documented place.

SI units (metres, radians, seconds) unless the name says otherwise.  The
spatial model's own tolerances (:data:`lama.tolerances.OVERLAP_EPS` above all:
touching is not colliding) are used as they are; these are the path layer's
additions.  They belong with :mod:`lama.tolerances` and can move there.
"""

from __future__ import annotations

import math

import lama.spatial.world as _world
import lama.tolerances as _tolerances
from lama.tolerances import LENGTH_EPS
from lama.units import INCH

# --- the values ------------------------------------------------------------------

#: Two waypoints whose positions differ by no more than this (metres) and whose
#: R differ by no more than :data:`ANGLE_EPS` are the same waypoint; a segment
#: whose xy change is below it is vertical.
POSE_EPS = LENGTH_EPS

ANGLE_EPS = _tolerances.PATH_ANGLE_EPS  # see lama.tolerances

#: The range of the hand's rotation R about the vertical.  The thesis gives the
#: Little Robot an R axis without saying how far it turns; LAMA assumes a wrist
#: that turns half a turn either way and does not wrap round, so a path never
#: "spins through" the limit and R is interpolated linearly.
R_LIMITS = (-math.pi, math.pi)

#: The hand's start when the cell gives none (see :mod:`lama.spatial.world`).
DEFAULT_START_HEIGHT = _world.DEFAULT_START_HEIGHT

# --- swept volumes along a segment (IV.7.1) -----------------------------------------

SWEEP_TURN_EXCESS = _tolerances.SWEEP_TURN_EXCESS  # see lama.tolerances

# --- rise-above (IV.7.2) --------------------------------------------------------------

#: The gap (metres) left between the lowest point of the hand and its load and
#: the top of the cuboid holding the obstacles a segment hit, when rising above
#: them.  0.1 in: twenty times the Little Robot's accuracy (0.005 in, thesis I.1)
#: and five times the parts' declared position uncertainty in the piston cell
#: (0.02 in), to "avoid close calls" (IV.7.1).  The blocking solids' declared
#: position uncertainty and the manipulator's accuracy are added to it.
RISE_CLEARANCE = 0.1 * INCH

#: The deepest recursion of rise-above: each level handles the collisions of one
#: new segment; a path that needs more is handed to the sampling planner.
RISE_MAX_DEPTH = 8

# --- the transfer's lift and set-down (IV.1, :mod:`lama.paths.depart`) ------------------

#: Two solids closer than this (metres, coal's signed distance of two convex
#: pieces) touch: the part *rests on* or leans against the other, which is one
#: of its supports, and it must leave it along the contact's normal.  10 um:
#: ten times the true cylinder's polygon sagitta
#: (:data:`lama.tolerances.CYLINDER_SAGITTA`, 1 um), so a cylinder lying on the
#: table is found on it whatever its polygon's turn, and a hundredth of the
#: Little Robot's accuracy (0.005 in = 127 um), so nothing the hand could put
#: apart is taken as touching.  A swept piece of a support pair overlapping the
#: support by no more than this along a lift is the polygon, not a collision.
SUPPORT_GAP = 1e-5

#: The margin (metres) by which a lift ends clear of every support, and a
#: set-down starts, beyond the hand's ACCURACY and the part's own uncertainty
#: (:func:`lama.paths.depart.lift_height`).  0.1 in, the rise-above's margin
#: (:data:`RISE_CLEARANCE`): twenty times the Little Robot's accuracy, so the
#: carry that follows cannot graze the face the part left ("avoid close calls",
#: IV.7.1).
LIFT_MARGIN = RISE_CLEARANCE

# --- the sampling planner (RRT-Connect, used where rise-above fails) --------------------

#: The seed of every random choice of the path layer unless the caller gives one.
DEFAULT_SEED = 0

#: The margin (metres) by which the local box of a sampling query exceeds the
#: bounds of its two end poses (hand and load) and of the solids that blocked
#: them, before it is clipped to the reach.  1 in: the size of the hand.
SAMPLING_MARGIN = 1.0 * INCH

#: How far (radians) the R range of a local sampling query extends beyond the
#: R of its two ends (within the reach's limits).  A quarter turn: room to turn
#: a load round an obstacle, without making every step inside a bore a turn
#: (a random sample over the whole turn pulls each step mostly round R).
SAMPLING_TURN_MARGIN = math.pi / 4.0

#: RRT-Connect's step (OMPL's ``range``) as a fraction of the longest side of
#: the query's box.  Short steps matter more than fast growth in the close-up
#: problems rising cannot solve (a part inside another, IV.7.2): a step that
#: starts inside a bore must stay within the clearance.
RRT_RANGE_FRACTION = 0.02

#: The most motion checks (exact swept-volume tests) one RRT-Connect query may
#: spend before it gives up.  A count, not a time, so that a query's outcome
#: does not depend on the machine.
RRT_MAX_MOTION_CHECKS = 6000

#: Wall-clock backstop (seconds) for one query, far above what the budget of
#: motion checks costs; reaching it is reported as such.
RRT_MAX_TIME = 60.0

#: Random shortcut attempts on a sampled path after the greedy pass.
SHORTCUT_ATTEMPTS = 60

# --- the stand-in grip of the path report ------------------------------------------------

#: Where the fingertips of :func:`lama.paths.grip.simple_top_grip` go, as a
#: fraction of the part's height from its top (0.5: level with the middle of
#: its bounds); a part taller than the fingers is held a finger's length below
#: its top.
GRIP_HEIGHT_FRACTION = 0.5

# --- unavoidable contacts at the target (IV.7.2, V.2.2) -------------------------------

CONTACT_RANGE_EPS = _tolerances.CONTACT_RANGE_EPS  # see lama.tolerances

#: Golden-section and bisection steps allowed when finding a contact range:
#: each cuts the bracket by at least 0.618, so 80 steps resolve any range of
#: the cell's size (metres) to :data:`CONTACT_RANGE_EPS`.
CONTACT_RANGE_STEPS = 80


__all__ = [
    "ANGLE_EPS",
    "CONTACT_RANGE_EPS",
    "CONTACT_RANGE_STEPS",
    "DEFAULT_START_HEIGHT",
    "DEFAULT_SEED",
    "GRIP_HEIGHT_FRACTION",
    "LIFT_MARGIN",
    "POSE_EPS",
    "RISE_CLEARANCE",
    "RISE_MAX_DEPTH",
    "RRT_MAX_MOTION_CHECKS",
    "RRT_MAX_TIME",
    "RRT_RANGE_FRACTION",
    "R_LIMITS",
    "SAMPLING_MARGIN",
    "SAMPLING_TURN_MARGIN",
    "SUPPORT_GAP",
    "SWEEP_TURN_EXCESS",
    "SHORTCUT_ATTEMPTS",
]
