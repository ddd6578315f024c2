"""Contact histories (thesis V.2.2) against sampled exact motions.

Each case computes the history of one motion and moves the true solids from
poses drawn inside the start's uncertainty (seeded; every other draw at the
ranges' corners) with the kinematic backend's time of impact
(tests/feedback/_cells.py ``check_against_samples``): no sampled contact may
fall outside the history.  Where the geometry is simple (flat faces moving
square onto flat faces) the history must also be tight: its interval no wider
than the sampled spread, which the corner draws reach exactly, by more than
the cores' margins (docs/feedback.md, "Tolerances").
"""

from __future__ import annotations

import math

import pytest

from lama.constraints.relations import Ref, Relation
from lama.feedback.history import HandMotion, MotionStart
from lama.feedback.qsim import contact_history
from lama.feedback.tolerances import CORE_MARGIN, LATEST_SLACK_LENGTH, SAMPLE_TOL_LENGTH
from lama.spatial.world import Uncertainty
from tests.feedback._cells import (
    HELD_BAR,
    HELD_BLOCK,
    IN,
    PLATE,
    WALL,
    check_against_samples,
    inoue_world,
    piston_rod_world,
    world_of,
)

#: How much wider than the exact spread a flat-on-flat interval may be: both
#: cores' margins, Newton's slack and the sampled check's tolerance each side.
FLAT_SLACK = 2.0 * CORE_MARGIN + LATEST_SLACK_LENGTH + 2.0 * SAMPLE_TOL_LENGTH


def _spread(stops) -> float:
    d = [s.displacement for s in stops if math.isfinite(s.displacement)]
    return max(d) - min(d)


def test_block_down_onto_table_is_one_tight_unavoidable_contact():
    start = MotionStart.at_cell_start(world_of(HELD_BLOCK))
    motion = HandMotion.translation((0, 0, -1), 0.8 * IN)
    history, stops = check_against_samples(start, motion, samples=24)
    (c,) = history.contacts
    assert c.pair == ("BLOCK", "BLOCK-BODY", "TABLE", "TABLE-SLAB")
    assert c.unavoidable and not c.ambiguous and not c.desired
    # 0.5 in down, give or take the hand's 0.005 in and the grasp's 0.01 in
    assert c.earliest == pytest.approx(0.485 * IN, abs=SAMPLE_TOL_LENGTH)
    assert c.latest == pytest.approx(0.515 * IN, abs=FLAT_SLACK)
    assert c.latest - c.earliest <= _spread(stops) + FLAT_SLACK
    assert history.stop == pytest.approx(c.latest)
    assert all(s.pairs == (c.pair,) for s in stops)


def test_block_against_wall_is_tight_and_the_wrist_stays_clear():
    start = MotionStart.at_cell_start(world_of(HELD_BLOCK + WALL))
    motion = HandMotion.translation((0, 1, 0), 0.8 * IN)
    history, stops = check_against_samples(start, motion, samples=24)
    (c,) = history.contacts
    assert c.pair == ("BLOCK", "BLOCK-BODY", "WALL", "WALL-BODY") and c.unavoidable
    # 0.5 in, within the hand's 0.005, the grasp's 0.01 and the wall's 0.01
    assert c.earliest == pytest.approx(0.475 * IN, abs=SAMPLE_TOL_LENGTH)
    assert c.latest - c.earliest <= _spread(stops) + FLAT_SLACK
    assert _spread(stops) == pytest.approx(0.05 * IN, abs=1e-7)


def test_a_turned_grasp_widens_the_wall_contact_but_stays_sound():
    world = world_of(HELD_BLOCK + WALL)
    parts = dict(world.parts)
    from dataclasses import replace

    parts["BLOCK"] = replace(parts["BLOCK"], uncertainty=Uncertainty(0.01 * IN, math.radians(3.0), 0.0))
    start = MotionStart.at_cell_start(replace(world, parts=parts))
    history, stops = check_against_samples(start, HandMotion.translation((0, 1, 0), 0.8 * IN), samples=24, seed=4)
    (c,) = history.contacts
    # the block's corner (0.5, 0.25) in from its origin swings ahead by
    # 0.5 sin 3 deg - 0.25 (1 - cos 3 deg)
    a = math.radians(3.0)
    assert c.earliest <= (0.475 - 0.5 * math.sin(a) + 0.25 * (1.0 - math.cos(a))) * IN + SAMPLE_TOL_LENGTH
    assert c.latest >= max(s.displacement for s in stops)


def test_ambiguous_plate_and_table():
    """A plate 0.01 in thick under half of the block: the block lands on the
    plate or on the table (its other half), and the stop cannot say which."""
    start = MotionStart.at_cell_start(world_of(HELD_BLOCK + PLATE))
    history, stops = check_against_samples(start, HandMotion.translation((0, 0, -1), 0.8 * IN), samples=24)
    worlds = {c.world for c in history.contacts}
    assert worlds == {"PLATE", "TABLE"}
    assert all(c.ambiguous and not c.unavoidable for c in history.contacts)
    assert {p[2] for s in stops for p in s.pairs} <= worlds


def test_inoue_pin_meets_the_block_face_around_the_hole():
    world = inoue_world()
    start = MotionStart.at_cell_start(world)
    face = Relation("AGAINST", (Ref(("PIN", "PIN-BODY", "TOP")), Ref(("BLOCK", "BLOCK-BODY", "LEFT"))))
    motion = HandMotion.translation((1, 0, 0), 0.3 * IN, such_that=face)
    history, stops = check_against_samples(start, motion, samples=24)
    (c,) = history.contacts
    assert c.pair == ("PIN", "PIN-BODY", "BLOCK", "BLOCK-BODY")
    assert c.desired and not c.ambiguous
    # the tip 0.1 in from the face, the hand within 0.005 in, the block 0.005 in and 0.5 deg
    assert 0.08 * IN <= c.earliest <= 0.09 * IN
    # The pin can slip into the hole (lateral errors below the clearance), so
    # no contact is certain: the latest is the motion's length (the cap).
    assert not c.unavoidable and c.latest == pytest.approx(0.3 * IN)
    assert min(s.displacement for s in stops) >= c.earliest
    hole = Relation("CONTACT", (Ref(("PIN", "PIN-BODY")), Ref(("BLOCK", "HOLE"))))
    assert contact_history(start, HandMotion.translation((1, 0, 0), 0.3 * IN, such_that=hole)).contacts[0].desired
    back = Relation("AGAINST", (Ref(("PIN", "PIN-BODY", "TOP")), Ref(("BLOCK", "BLOCK-BODY", "RIGHT"))))
    other = contact_history(start, HandMotion.translation((1, 0, 0), 0.3 * IN, such_that=back))
    assert not other.contacts[0].desired


def test_turn_brings_the_bar_into_the_post():
    start = MotionStart.at_cell_start(world_of(HELD_BAR))
    motion = HandMotion.turn(0.8)
    history, stops = check_against_samples(start, motion, samples=16)
    (c,) = history.contacts
    assert c.pair == ("BAR", "BAR-BODY", "POST", "POST-BODY") and c.unavoidable
    d = [s.displacement for s in stops]
    assert c.earliest <= min(d) and max(d) <= c.latest < 0.8
    assert motion.unit == "rad"
    # The other way the bar meets nothing.
    free = contact_history(start, HandMotion.turn(-0.8))
    assert free.free and free.stop == pytest.approx(0.8)
    check_against_samples(start, HandMotion.turn(-0.8), samples=4, history=free)


def test_piston_rod_down_onto_the_pin():
    world, hand, opening = piston_rod_world()
    start = MotionStart(world, hand, opening)
    motion = HandMotion.translation((0, 0, -1), 0.4 * IN)
    history, stops = check_against_samples(start, motion, samples=16)
    pairs = {c.pair for c in history.contacts}
    assert ("ROD", "PIN-END-CYL", "PISTON-PIN", "PIN") in pairs  # the small end on the pin's end
    assert ("ROD", "BAR", "PISTON", "BODY") in pairs  # the bar, as wide as the cavity, on its rim
    assert all(c.ambiguous for c in history.contacts)
    met = {p for s in stops for p in s.pairs}
    assert met <= pairs and len(met) >= 2


def test_grasp_range_widens_the_landing():
    world = world_of(HELD_BLOCK)
    motion = HandMotion.translation((0, 0, -1), 0.8 * IN)
    fixed = contact_history(MotionStart.at_cell_start(world), motion).contacts[0]
    start = MotionStart.at_cell_start(world, grasp_range=0.05 * IN, grasp_axis=(0, 0, 1))
    history, _ = check_against_samples(start, motion, samples=12)
    c = history.contacts[0]
    assert c.earliest == pytest.approx(fixed.earliest - 0.05 * IN, abs=SAMPLE_TOL_LENGTH)
    assert c.latest == pytest.approx(fixed.latest + 0.05 * IN, abs=SAMPLE_TOL_LENGTH)


def test_the_check_catches_a_history_that_ignores_the_uncertainty():
    """The sampled check can fail: the history of the certain cell (no errors)
    does not hold the uncertain cell's stops."""
    world = world_of(HELD_BLOCK)
    from dataclasses import replace

    certain = replace(world, manipulator=replace(world.manipulator, accuracy=0.0),
                      parts={n: replace(p, uncertainty=Uncertainty()) for n, p in world.parts.items()})
    motion = HandMotion.translation((0, 0, -1), 0.8 * IN)
    wrong = contact_history(MotionStart.at_cell_start(certain), motion)
    assert wrong.contacts[0].latest - wrong.contacts[0].earliest <= FLAT_SLACK
    with pytest.raises(AssertionError):
        check_against_samples(MotionStart.at_cell_start(world), motion, samples=8, history=wrong)


def test_motion_values_are_checked():
    with pytest.raises(ValueError):
        HandMotion.translation((0, 0, 0), 1.0)
    with pytest.raises(ValueError):
        HandMotion.translation((1, 0, 0), -1.0)
    with pytest.raises(ValueError):
        HandMotion.turn(0.0)
    assert HandMotion.translation((0, 0, -2), 1.0).direction == (0.0, 0.0, -1.0)
    with pytest.raises(ValueError):
        MotionStart(world_of(HELD_BLOCK), MotionStart.at_cell_start(world_of(HELD_BLOCK)).hand, grasp_range=0.1)
