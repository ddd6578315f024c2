"""The Feedback Planner's documented constants (thesis V.1.4, V.3.2; docs/compile.md).

Every number a compiled program holds is derived from the cell's geometry and
declared uncertainties by :mod:`lama.feedback.parameters`; the constants here
are the few rules those derivations follow, each with its source.  None is
tuned to an example: where PHYSICS.md measured a rule (a shift of at least the
lateral error, a back-off of a few clearances) it is written as a ratio of the
cell's own quantities.
"""

from __future__ import annotations

from lama.units import OUNCE

#: DETECT-CONTACT, the thesis's global contact threshold ("the global threshold
#: "detect-contact" is used", V.3.2), before it is checked against the sensing
#: floor and the grip's hold: 4 oz (1.11 N), the Little Robot's
#: (docs/semantics.md 9).
DETECT_CONTACT_NOMINAL = 4.0 * OUNCE
#: The sensing floor is this many times the wrist sensor's bias bound above the
#: held load's weight: a threshold under it could trip on the bias (and the
#: hand's inertia in free motion, tens of mN), or on the load's weight, which a
#: payload-compensated sensor reads only while a support still carries the load
#: (at most the weight, along z; the Little Robot turns only about its vertical
#: R, so the weight's reading never grows as the hand turns).  The weight is
#: added once, not multiplied: a floor of 10 x the weight raised a 14 g shaft's
#: thresholds to 1.39 N, past the force at which the soft contact of a landing
#: on the mouth's edge compresses more than 0.2 x a 12.7 um clearance
#: (docs/compile.md, "the shaft's seed 5").
SENSING_FLOOR_FACTOR = 10.0
#: Thresholds as fractions of DETECT-CONTACT, by the nature of the action
#: (V.1.4: "Only a few values are actually used, one to detect contacts,
#: another to insert objects in tight fits"): keeping a contact while the peg
#: turns (fig. 5.3's MAINTAIN-CONTACT) presses least; MATE's probes (fig. 5.2's
#: "small-edge-finding-force") a little more; the push home in a tight fit
#: (fig. 5.2's "inserting-force") most.  Each is raised to the sensing floor
#: where it would fall below it.
CONTACT_FRACTION = 0.25
PROBE_FRACTION = 0.5
INSERT_FACTOR = 3.0
#: EMERGENCY-STOP: this fraction of the largest force the grip holds without
#: slipping (friction x 2 pads x squeeze): "thresholds are lowered where the
#: grip could slip" (issue 12.5, V.1.4's slippage).
EMERGENCY_FRACTION_OF_HOLD = 0.8
#: A hooked peg (PHYSICS.md: "the peg's rim can hook on the mouth edge and
#: block both z probes"): MATE's two probes together travelled less than this
#: many radial clearances.  A peg whose tip is inside the mouth has at least two
#: clearances of room across the hole, so one clearance separates the cases.
HOOK_ROOM_CLEARANCES = 1.0
#: ... and it backs off along the hole's axis by this many clearances before
#: probing again (PHYSICS.md: "backing off ~40 um in x and probing again fixed
#: every such case", about 3 clearances of the 12.7 um pin).
HOOK_BACKOFF_CLEARANCES = 3.0
