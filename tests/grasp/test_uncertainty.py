"""Grasping under the cell's declared position uncertainty (thesis IV.2, V.1).

"The volumes used for detecting contacts are not simply the volume of the parts
involved but the interaction volume ... the union of the volume of the part at
all the positions and orientations it might have" (IV.2): an uncertain
obstacle cuts a grasp range by exactly its POSITION (an aligned box's
interaction volume is the box grown by it along x and y, not z), and the
grasped part's own uncertainty opens the fingers wider and erodes the robust
range.  Every claim is checked independently on worlds drawn with
``World.sampled`` and raw coal.
"""

import math

import numpy as np
import pytest

from lama.grasp import GraspOptions, GraspScene, Operation, choose, grasp_report, legal_grasps, plan_grasp, prune
from lama.grasp.gsets import tailor
from lama.grasp.prune import COLLISION, FINGER_2, grip_error, interaction_solid, pose_uncertainty
from lama.spatial.boxes import Box, BoxSet
from lama.spatial.intersection import Solid
from lama.tolerances import OVERLAP_EPS

from tests.grasp._helpers import IN, raw_clearance, world_from

NOMINAL = GraspOptions(uncertainty=False)
X_FACES = "BLOCK-BODY LGSET X/+Z"  # squeeze along the table's x, fingers from above: (x, y) = (table y, height)
SEEDS = range(30)
DEG = math.pi / 180.0


def _cell(block="", post="", post_as_fixture=False, block_size=0.8, with_post=True):
    """A block (``block_size`` in cube, centre 0.4 in up) with a 0.2 x 0.2 x 0.75 in
    post off its +x face: the post's x range (0.45..0.65) lies in FINGER-2's band
    (0.405..0.655 with the 0.005 in clearance), its y range 0.06..0.26 just past
    a finger (0.1 in wide) centred on the block's middle."""
    h = block_size / 2
    post_line = ("(OBSTACLE POST (TYPE RECT) (X 0.2) (Y 0.2) (Z 0.75) (AT 0.55 0.16 0.375))" if post_as_fixture
                 else f"(OBJECT (TYPE RECT) (X 0.2) (Y 0.2) (Z 0.75) (NAME POST-BODY))\n(PART POST POST-BODY)\n"
                      f"(PLACE POST (AT 0.55 0.16 0.375) {post})")
    if not with_post:
        post_line = ""
    return world_from(f"""(UNITS INCH)
(OBJECT (TYPE RECT) (X {block_size}) (Y {block_size}) (Z {block_size}) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT (MAX-OPENING 1.5) (REACH (-12 -12 0) (12 12 12)))
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT 0 0 {h}) {block})
{post_line}
""")


def _boxes(*boxes):
    return BoxSet.of([Box.from_bounds(np.array(lo) * IN, np.array(hi) * IN) for lo, hi in boxes], dim=2)


def _close(a: BoxSet, b: BoxSet, tol=1e-9) -> bool:
    """Each set within the other grown by ``tol`` (metres)."""
    def grown(s):
        return BoxSet.of([x.expand(np.full(2, tol)) for x in s.boxes], dim=2)
    return a.within(grown(b)) and b.within(grown(a))


def _x_faces(w, options=GraspOptions()):
    return legal_grasps(w, Operation("BLOCK"), options).result(X_FACES)


def _only_x_faces(w):
    placed = w.parts["BLOCK"]
    return [g for g in tailor(placed.part, placed.pose).accessible if g.name == X_FACES]


def _expected(p):
    """The X/+Z range with the post's y range grown by ``p`` in: FINGER-2 (0.1 in
    wide) meets it for tips below its top (0.35 in over the block's centre)
    while it lies within 0.05 in of the finger's centre line; the wrist must
    stay over the block (tips at least -0.35)."""
    lo, hi = 0.06 - p - 0.05, 0.26 + p + 0.05
    return _boxes(((-0.4, -0.35), (lo, 0.4)), ((lo, 0.35), (hi, 0.4)), ((hi, -0.35), (0.4, 0.4)))


def _min_clearance(world, hand, frame, skip=()):
    return min(raw_clearance(world, hand, frame, skip).values())


# --- the obstacle's uncertainty: interaction volumes -------------------------------------


def test_an_uncertain_post_cuts_the_range_by_exactly_its_position():
    nominal = _x_faces(_cell())
    assert _close(nominal.legal, _expected(0.0))
    uncertain = _x_faces(_cell(post="(UNCERTAINTY (POSITION 0.03))"))
    assert _close(uncertain.legal, _expected(0.03))
    assert not _close(uncertain.legal, _expected(0.0), tol=1e-4 * IN)
    # both boundaries moved by 0.03 in, the height (0.35: the post's top) not at all
    cut = nominal.legal.difference(uncertain.legal)
    assert cut.measure() == pytest.approx(2 * 0.03 * 0.7 * IN * IN, rel=1e-9)


def test_the_ruling_names_the_uncertain_post_and_its_primitive():
    r = _x_faces(_cell(post="(UNCERTAINTY (POSITION 0.03))"))
    post = [x for x in r.rulings() if x.obstacle == "POST"]
    assert post and {(x.reason, x.volume, x.primitive) for x in post} == {(COLLISION, FINGER_2, "POST-BODY")}
    # the intersection box, in the grasp set's frame, spans the grown y range
    assert min(x.box.lo[0] for x in post) == pytest.approx(0.03 * IN, abs=1e-12)
    assert max(x.box.hi[0] for x in post) == pytest.approx(0.29 * IN, abs=1e-12)


def test_with_uncertainty_off_the_nominal_range_comes_back():
    w = _cell(post="(UNCERTAINTY (POSITION 0.03) (ANGLE (DEGREES 10)))")
    off = legal_grasps(w, Operation("BLOCK"), NOMINAL)
    plain = legal_grasps(_cell(), Operation("BLOCK"))
    assert off.interaction_volumes == () and plain.interaction_volumes == ()
    assert legal_grasps(w, Operation("BLOCK")).interaction_volumes == ("POST",)
    for a, b in zip(off.results, plain.results):
        assert a.gset.name == b.gset.name and a.legal.same_set_as(b.legal)
    assert _close(off.result(X_FACES).legal, _expected(0.0))


def test_the_scene_keeps_the_grasped_part_nominal_and_refuses_another_part():
    w = _cell(block="(UNCERTAINTY (POSITION 0.02))", post="(UNCERTAINTY (POSITION 0.03))")
    scene = GraspScene(w, grasped="BLOCK")
    assert scene.uncertain == ("POST",) and scene.grasped == "BLOCK"
    nominal = Solid.from_part(w.parts["BLOCK"].part, w.parts["BLOCK"].pose, name="BLOCK")
    assert np.allclose(scene.index.solid("BLOCK").bounds().lo, nominal.bounds().lo)
    assert np.allclose(scene.index.solid("POST").bounds().lo, np.array([0.42, 0.03, 0.0]) * IN)
    assert GraspScene(w).uncertain == ()  # not told what is in the hand: every solid nominal
    assert GraspScene(w, grasped="BLOCK", uncertainty=False).uncertain == ()
    with pytest.raises(AttributeError):
        scene.index = None
    post_set = tailor(w.parts["POST"].part, w.parts["POST"].pose).accessible[0]
    with pytest.raises(ValueError, match="expected a scene built for POST"):
        prune(post_set, scene)


def test_the_chosen_grasp_misses_every_sampled_post_and_the_nominal_one_does_not():
    w = _cell(post="(UNCERTAINTY (POSITION 0.03))")
    op = Operation("BLOCK")
    choice = plan_grasp(w, op)
    hand = w.manipulator.hand(choice.opening)
    for seed in SEEDS:
        assert _min_clearance(w.sampled(np.random.default_rng(seed)), hand, choice.initial_hand_frame) > -OVERLAP_EPS, seed
    # The same grasp set chosen without uncertainty sits 0.01 in from the nominal
    # post: some drawn post meets its finger -- so the check above has teeth.
    only = _only_x_faces(w)
    mine = choose(legal_grasps(w, op, gsets=only), w)
    naive = choose(legal_grasps(w, op, NOMINAL, gsets=only), w, NOMINAL)
    assert naive.chosen.params[0] == pytest.approx(0.0, abs=1e-12)
    assert mine.chosen.params[0] == pytest.approx(-0.025 * IN, abs=1e-12)  # the cut boundary less the accuracy
    worst = min(_min_clearance(w.sampled(np.random.default_rng(s)), w.manipulator.hand(naive.opening),
                               naive.initial_hand_frame) for s in SEEDS)
    assert worst < -1e-5
    for seed in SEEDS:
        ws = w.sampled(np.random.default_rng(seed))
        assert _min_clearance(ws, w.manipulator.hand(mine.opening), mine.initial_hand_frame) > -OVERLAP_EPS, seed


def test_grasps_on_the_legal_boundary_miss_every_sampled_turned_post():
    """With ANGLE too the interaction volume is a conservative cover: the grasps at
    the very edges of the legal range miss every drawn post."""
    w = _cell(post="(UNCERTAINTY (POSITION 0.02) (ANGLE (DEGREES 10)) (TILT (DEGREES 3)))")
    r = _x_faces(w)
    hand = w.manipulator.hand(w.parts["BLOCK"].part.object("BLOCK-BODY").primitive.x + 2 * w.manipulator.accuracy)
    pose = w.parts["BLOCK"].pose
    corners = {(float(x), float(y)) for b in r.legal.boxes for x in (b.lo[0], b.hi[0]) for y in (b.lo[1], b.hi[1])}
    worlds = [w.sampled(np.random.default_rng(s)) for s in SEEDS]
    for p in sorted(corners):
        frame = r.gset.world_hand_frame(p, pose)
        for ws in worlds:
            assert _min_clearance(ws, hand, frame) > -OVERLAP_EPS, p
    assert r.legal.measure() < _x_faces(w, NOMINAL).legal.measure()


def test_the_interaction_solid_holds_every_sampled_pose_of_the_part_and_of_what_it_carries():
    """The mapping of the world's scalars (POSITION along x and y, ANGLE about the
    vertical, TILT about x and y, about the part's origin) onto the
    interaction volume: every drawn pose of each piece lies in one of its pieces."""
    w = _cell(block="(UNCERTAINTY (POSITION 0.02) (ANGLE (DEGREES 8)) (TILT (DEGREES 4)))")
    w = w.attach("POST", "BLOCK")  # the post now follows the block
    pu = pose_uncertainty(w, "POST")
    assert pu.source == "BLOCK" and pu.centre == pytest.approx((0.0, 0.0, 0.4 * IN))
    assert pose_uncertainty(w, "TABLE") is None
    assert GraspScene(w, grasped="BLOCK").uncertain == ()  # the post moves with the block
    for name in ("BLOCK", "POST"):
        cover = [pc.polyhedron for pc in interaction_solid(w, name).pieces]
        assert {pc.label for pc in interaction_solid(w, name).pieces} == {f"{name}-BODY"}
        for seed in SEEDS:
            ws = w.sampled(np.random.default_rng(seed))
            for pc in Solid.from_part(ws.parts[name].part, ws.parts[name].pose).pieces:
                assert any(c.contains(pc.polyhedron.vertices, tol=1e-12).all() for c in cover), (name, seed)


# --- the grasped part's own uncertainty ----------------------------------------------------


def test_the_parts_own_position_opens_the_fingers_and_erodes_the_robust_range():
    """The block uncertain by 0.02 in along x and y; the post certain.  The fingers
    open by 0.02 in more on each side; the robust range loses 0.02 in along the
    table's y (x parameter) and nothing along the height (y parameter), so the
    chosen grasp moves from 0 to the legal edge (0.01) less accuracy and 0.02."""
    w = _cell(block="(UNCERTAINTY (POSITION 0.02))", post_as_fixture=True)
    op = Operation("BLOCK")
    only = _only_x_faces(w)
    g = only[0]
    e = grip_error(g, w)
    assert e.params == pytest.approx((0.02 * IN, 0.0), abs=1e-15) and e.squeeze == pytest.approx(0.02 * IN, abs=1e-15)
    mine = choose(legal_grasps(w, op, gsets=only), w)
    naive = choose(legal_grasps(w, op, NOMINAL, gsets=only), w, NOMINAL)
    assert mine.opening == pytest.approx((0.8 + 2 * (0.005 + 0.02)) * IN, abs=1e-12)
    assert naive.opening == pytest.approx((0.8 + 2 * 0.005) * IN, abs=1e-12)
    assert mine.result.grip == e and naive.result.grip.is_zero
    assert naive.chosen.params == pytest.approx((0.0, -0.345 * IN), abs=1e-12)
    assert mine.chosen.params == pytest.approx(((0.01 - 0.005 - 0.02) * IN, -0.345 * IN), abs=1e-12)
    # On drawn blocks: the wider fingers come down clear of the block wherever it
    # is, the nominal ones land on it for some.
    for seed in SEEDS:
        ws = w.sampled(np.random.default_rng(seed))
        assert _min_clearance(ws, w.manipulator.hand(mine.opening), mine.initial_hand_frame) > -OVERLAP_EPS, seed
    worst = min(_min_clearance(w.sampled(np.random.default_rng(s)), w.manipulator.hand(naive.opening),
                               naive.initial_hand_frame) for s in SEEDS)
    assert worst < -1e-5


def test_the_parts_own_turn_counts_its_arm_from_the_origin():
    """ANGLE and TILT: the bound ``p S + (r + sqrt(2) p)(a H + 2 t)`` with r the half
    diagonal of the cube (0.4 sqrt(3) in) -- the height moves only by the tilts."""
    p, a, t = 0.02, 5 * DEG, 2 * DEG
    w = _cell(block="(UNCERTAINTY (POSITION 0.02) (ANGLE (DEGREES 5)) (TILT (DEGREES 2)))", post_as_fixture=True)
    g = _only_x_faces(w)[0]
    e = grip_error(g, w)
    arm = 0.4 * math.sqrt(3.0) + math.sqrt(2.0) * p
    horizontal = (p + arm * (a + 2 * t)) * IN
    assert e.params == pytest.approx((horizontal, arm * 2 * t * IN), rel=1e-12)
    assert e.squeeze == pytest.approx(horizontal, rel=1e-12)
    r = legal_grasps(w, Operation("BLOCK"), gsets=[g]).result(X_FACES)
    choice = choose(legal_grasps(w, Operation("BLOCK"), gsets=[g]), w)
    assert choice.opening == pytest.approx(0.8 * IN + 2 * (0.005 * IN + horizontal), rel=1e-12)
    assert r.grip == e
    # the open fingers miss every drawn (turned, tilted, shifted) block
    hand = w.manipulator.hand(choice.opening)
    for seed in SEEDS:
        ws = w.sampled(np.random.default_rng(seed))
        assert _min_clearance(ws, hand, choice.initial_hand_frame, skip=("TABLE",)) > -OVERLAP_EPS, seed


def test_the_opening_is_capped_at_max_opening():
    w = _cell(block="(UNCERTAINTY (POSITION 0.1))", block_size=1.4, with_post=False)
    g = _only_x_faces(w)[0]
    assert grip_error(g, w).squeeze == pytest.approx(0.1 * IN)
    mine = choose(legal_grasps(w, Operation("BLOCK"), gsets=[g]), w)
    naive = choose(legal_grasps(w, Operation("BLOCK"), NOMINAL, gsets=[g]), w, NOMINAL)
    assert mine.opening == pytest.approx(1.5 * IN, abs=1e-12)  # not 1.4 + 2 (0.005 + 0.1)
    assert naive.opening == pytest.approx((1.4 + 0.01) * IN, abs=1e-12)


def test_the_report_says_how_uncertain_the_part_is_and_what_was_grown():
    w = _cell(block="(UNCERTAINTY (POSITION 0.02) (ANGLE (DEGREES 5)))", post="(UNCERTAINTY (POSITION 0.03))")
    doc, text = grasp_report(w, "BLOCK", "INCH")
    assert doc["uncertainty"] == {"source": "BLOCK", "position": pytest.approx(0.02), "angle": pytest.approx(5 * DEG),
                                  "tilt": 0.0}
    assert doc["interaction_volumes"] == ["POST"]
    x = {s["name"]: s for s in doc["grasp_sets"]}[X_FACES]
    assert x["grip_error"]["parameters"][1] == 0.0 and x["grip_error"]["squeeze"] > 0.02
    assert "interaction volumes, IV.2): POST" in text and "position +-0.02 in" in text
    off, _ = grasp_report(w, "BLOCK", "INCH", NOMINAL)
    assert off["uncertainty"] is None and off["interaction_volumes"] == []
