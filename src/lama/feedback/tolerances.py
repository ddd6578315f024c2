"""Tolerances of the qualitative simulation (thesis V.2; docs/feedback.md).

Every number the contact history (:mod:`lama.feedback.qsim`) and its exact
check (:mod:`lama.feedback.exact`) decide with lives here, documented.
"""

from __future__ import annotations

from lama.tolerances import CYLINDER_SAGITTA, OVERLAP_EPS

#: How much further (metres) than its uncertainty a piece's *core* -- the
#: material common to every pose its ranges allow -- is shrunk: twice the
#: cylinder sagitta (a true cylinder lies up to CYLINDER_SAGITTA outside the
#: polygon the core is cut from, and the backends' touching band is
#: OVERLAP_EPS), so two cores that touch mean true pieces that overlap by more
#: than the touching band at every pose: a contact that has certainly happened.
CORE_MARGIN = 2.0 * CYLINDER_SAGITTA + OVERLAP_EPS

#: A latest displacement found by Newton's method on the cores (translations)
#: is pushed this much further (metres): Newton stops within half the touching
#: band short of the root (:func:`lama.sim.kinematic.contact.toi_translation`).
LATEST_SLACK_LENGTH = OVERLAP_EPS

#: The angle step (radians) at which a turn's cores are probed for the latest
#: displacement is the probe length (the manipulator's resolution times
#: :data:`lama.tolerances.PROBE_FRACTION`) over the fastest point's speed; the
#: latest is the first probe that overlaps, so it is late by at most one step.
#: The same probe length bounds how early the earliest of a turn is placed.

#: How far (metres) a contact's region may lie from a feature named by the
#: motion's SUCH-THAT and still be that feature's contact: the touching band
#: plus a cylinder's sagitta (regions are cut from the pieces' polygons).
FEATURE_REACH = CYLINDER_SAGITTA + OVERLAP_EPS

#: Acceptance of a history against sampled exact motions (tests, benchmark):
#: a sampled first contact of a translation may lie this far (metres) outside
#: its predicted interval -- the exact backend's Newton iteration stops within
#: CONTACT_GAP of the touching pose and touches within CONTACT_GAP.
SAMPLE_TOL_LENGTH = 4.0 * OVERLAP_EPS

__all__ = [
    "CORE_MARGIN",
    "FEATURE_REACH",
    "LATEST_SLACK_LENGTH",
    "SAMPLE_TOL_LENGTH",
]
