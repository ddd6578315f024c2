"""Grasps over a motion that turns the part about the vertical (IV.2: "the volume
the hand occupies over the grasp set is projected along the path of the
motion"), the Little Robot's R: the part's origin runs straight while it turns.

The independent check places the hand at the grasp on the part at many poses
along the motion and measures it with raw coal on true primitives.
"""

import math

import numpy as np
import pytest

from lama.errors import LamaModelError
from lama.geometry.frame import Frame
from lama.grasp import Operation, legal_grasps
from lama.grasp.baseline import HandTester
from lama.grasp.operation import stages
from lama.spatial.swept import Motion, pose_at

from tests.grasp._helpers import IN, raw_clearance, world_from

BLOCK = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.8) (Y 0.8) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT (REACH (-12 -12 0) (12 12 12)))
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT 0 0 0.4))
"""

LIFTED = Frame.translation_only((0.0, 0.0, 2.0 * IN))


def _turned(angle: float, x: float = 0.0) -> Frame:
    return Frame.from_offset_angles((x * IN, 0.0, 2.0 * IN), (0.0, 0.0, angle))


def _post(x: float, y: float, height: float = 4.0) -> str:
    return BLOCK + f"(OBSTACLE POST (TYPE RECT) (X 0.04) (Y 0.04) (Z {height}) (AT {x} {y} {height / 2}))\n"


def _clear_along(world, result, params, start: Frame, end: Frame, steps: int = 40) -> float:
    """The least raw-coal distance from the hand at ``params`` to the post, the part
    at ``steps + 1`` poses of the motion."""
    g = result.gset
    hand = world.manipulator.hand(HandTester(world, Operation("BLOCK"), g).opening)
    worst = math.inf
    for s in np.linspace(0.0, 1.0, steps + 1):
        frame = pose_at(start, end, float(s), Motion.LINEAR) @ g.hand_frame(params)
        worst = min(worst, raw_clearance(world, hand, frame, skip=("BLOCK", "TABLE"))[("POST", "POST-BODY")])
    return worst


def test_a_post_met_only_half_way_through_the_turn_rules_the_grasp_out():
    """At 0.62 in from the axis the post misses the 1 in wrist at 0 and at 90
    degrees, but the wrist's corners sweep 0.71 in out at 45."""
    w = world_from(_post(0.0, 0.62))
    op = Operation("BLOCK", (LIFTED, _turned(math.pi / 2)))
    r = legal_grasps(w, op).result("BLOCK-BODY LGSET X/+Z")
    for static in ("POSE 1", "DESTINATION"):
        assert r.stage(static).legal.measure() > 0.0, static
    motion = r.stage("MOTION 1")
    assert motion.legal.measure() == 0.0 and not r.usable
    assert "POST" in {x.obstacle for x in motion.rulings}
    # an independent look at the middle of the grasp range: the hand does hit it
    mid = r.gset.surface.bounds().centre
    assert _clear_along(w, r, mid, LIFTED, _turned(math.pi / 2)) < 0.0


def test_what_survives_a_turn_past_a_post_is_clear_all_the_way():
    """A post further out and 2.6 in tall, and the block carried 0.5 in along x
    while it turns: the grasps that keep the hand above the post's top survive;
    every one of them misses the post at every pose of the motion (raw coal),
    and the range is narrower than without the turn."""
    w = world_from(_post(0.3, 0.95, 2.6))
    end = _turned(math.pi / 2, x=0.5)
    turn = legal_grasps(w, Operation("BLOCK", (LIFTED, end)))
    slide = legal_grasps(w, Operation("BLOCK", (LIFTED, Frame.translation_only((0.5 * IN, 0.0, 2.0 * IN)))))
    survivors = 0
    rng = np.random.default_rng(5)
    for name in ("BLOCK-BODY LGSET X/+Z", "BLOCK-BODY LGSET Y/+Z"):
        r = turn.result(name)
        legal = r.stage("MOTION 1").legal
        assert 0.0 < legal.measure() < slide.result(name).stage("MOTION 1").legal.measure() - 1e-9
        b = legal.bounds()
        pts = b.lo + rng.random((60, 2)) * (b.hi - b.lo)
        for p in pts[legal.contains_points(pts)][:8]:
            survivors += 1
            assert _clear_along(w, r, p, LIFTED, end) > -1e-9, (name, p)
    assert survivors > 0


def test_the_turn_in_the_baseline_agrees():
    """Generate and test, sweeping the hand along the same motion, finds the middle
    grasp illegal too; a turn in free space rules nothing out."""
    w = world_from(_post(0.0, 0.62))
    op = Operation("BLOCK", (LIFTED, _turned(math.pi / 2)))
    r = legal_grasps(w, op).result("BLOCK-BODY LGSET X/+Z")
    t = HandTester(w, op, r.gset).test(r.gset.surface.bounds().centre, explain=True)
    assert not t.legal and any(stage == "MOTION 1" and solid == "POST" for stage, solid, _ in t.hits)
    clear = world_from(BLOCK)
    r = legal_grasps(clear, op).result("BLOCK-BODY LGSET X/+Z")
    m = r.stage("MOTION 1")
    assert m.rulings == () and m.legal.same_set_as(m.before)  # the turn in free space takes nothing
    assert r.legal.same_set_as(r.stage("POSE 1").legal)


def test_a_motion_that_tilts_the_part_is_refused():
    w = world_from(BLOCK)
    tilted = Frame.from_offset_angles((0.0, 0.0, 2.0 * IN), (0.3, 0.0, 0.0))
    with pytest.raises(LamaModelError, match="tilts it"):
        stages(w, Operation("BLOCK", (LIFTED, tilted)))
