"""Pruning grasp sets (thesis IV.4): the LGSET rule, PGSET[1] rise-or-turn, PGSET[2],
PGSET[3] both ways, holes, reach, opening, motions -- each checked against the hand
placed at the grasp (lama.grasp.baseline.HandTester) and raw coal."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lama.geometry.frame import Frame
from lama.geometry.parts import Part, PartObject
from lama.geometry.primitives import Cuboid, Cylinder
from lama.grasp import GraspOptions, Operation, legal_grasps, plan_grasp
from lama.grasp.baseline import HandTester, sample_points
from lama.grasp.prune import COLLISION, HOLE_MOUTH, MAX_OPENING, REACH
from lama.spatial.boxes import Box, BoxSet
from lama.spatial.intersection import IntersectionIndex, Solid
from lama.spatial.world import Manipulator, Placed, Table, World, obstacle_part

from tests.grasp._helpers import IN, raw_clearance, world_from

HEMMED = """(UNITS INCH)
; A block hemmed in on three sides: side walls 0.35 in off its x faces (room for
; a 0.25 in finger), a back wall 0.1 in behind it (no room), the front open.
(OBJECT (TYPE RECT) (X 0.8) (Y 0.8) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT (REACH (-12 -12 0) (12 12 12)))
(TABLE (X 24) (Y 24))
(OBSTACLE LEFT-WALL (TYPE RECT) (X 0.2) (Y 1.3) (Z 1.2) (AT -0.85 0.05 0.6))
(OBSTACLE RIGHT-WALL (TYPE RECT) (X 0.2) (Y 1.3) (Z 1.2) (AT 0.85 0.05 0.6))
(OBSTACLE BACK-WALL (TYPE RECT) (X 1.5) (Y 0.2) (Z 1.2) (AT 0 0.6 0.6))
(PLACE BLOCK (AT 0 0 0.4))
"""


def _boxes(*boxes):
    return BoxSet.of([Box.from_bounds(np.array(lo) * IN, np.array(hi) * IN) for lo, hi in boxes], dim=2)


# --- a cell nobody tuned it to: the hemmed-in block --------------------------------------


def test_hemmed_block_keeps_exactly_the_grasps_from_above_between_the_side_walls():
    """The x faces can be gripped from above (the fingers fit between block and side
    walls); the wrist must stay in front of the back wall until it is above it
    (tips 0.05 in over the centre), and above the block (tips 0.35 below it)."""
    w = world_from(HEMMED)
    grasps = legal_grasps(w, Operation("BLOCK"))
    x = grasps.result("BLOCK-BODY LGSET X/+Z")
    expected = _boxes(((-0.4, -0.35), (0.0, 0.4)), ((0.0, 0.05), (0.4, 0.4)))
    assert x.legal.same_set_as(expected)
    assert {(r.obstacle, r.volume) for r in x.rulings()} == {("BACK-WALL", "WRIST"), ("BLOCK", "WRIST")}


def test_hemmed_block_y_faces_are_ruled_out_by_the_back_wall_finger():
    w = world_from(HEMMED)
    y = legal_grasps(w, Operation("BLOCK")).result("BLOCK-BODY LGSET Y/+Z")
    assert y.legal.measure() == 0.0
    full = [r for r in y.rulings() if r.obstacle == "BACK-WALL"]
    assert full and all(r.volume == "FINGER-2" and r.reason == COLLISION for r in full)
    assert full[0].ruled_out.same_set_as(y.gset.surface)  # the whole face pair, by one finger


def test_hemmed_block_chosen_grasp_is_collision_free_on_raw_coal():
    w = world_from(HEMMED)
    choice = plan_grasp(w, Operation("BLOCK"))
    assert choice.chosen.name == "BLOCK-BODY LGSET X/+Z"
    hand = w.manipulator.hand(choice.opening)
    clear = raw_clearance(w, hand, choice.initial_hand_frame)
    assert min(clear.values()) > -1e-9, clear
    assert clear[("BLOCK", "BLOCK-BODY")] > 0.0  # the fingers stand open by the clearance
    # and on LAMA's own intersection
    index = IntersectionIndex(Solid.from_part(p.part, p.pose, name=n) for n, p in w.placed_all().items())
    assert index.query(Solid.from_part(hand, choice.initial_hand_frame, name="HAND")) == ()


def test_hemmed_block_legal_grasps_are_clear_and_the_others_collide_on_raw_coal():
    """The LGSET rule is exact among aligned cuboids: sampled grasps inside the legal
    range are clear, those well outside it collide."""
    w = world_from(HEMMED)
    x = legal_grasps(w, Operation("BLOCK")).result("BLOCK-BODY LGSET X/+Z")
    hand = w.manipulator.hand(x.gset.width + 2 * w.manipulator.accuracy)
    pose = w.parts["BLOCK"].pose
    rng = np.random.default_rng(11)
    b = x.gset.surface.bounds()
    for p in b.lo + rng.random((40, 2)) * (b.hi - b.lo):
        d = min(raw_clearance(w, hand, x.gset.world_hand_frame(p, pose)).values())
        margin = x.legal.distance(p)
        if margin == 0.0:
            assert d > -1e-9, p
        elif margin > 1e-5:
            assert d < -1e-7, p


# --- the rules against the hand placed at the grasp ---------------------------------------


def _aligned_cell(rng, n):
    """A block on the table among ``n`` aligned boxes, none overlapping it."""
    m = Manipulator()
    block = Part("B", (PartObject("B-BODY", Cuboid(0.6 * IN, 0.5 * IN, 0.7 * IN), Frame.identity(), None, Frame.identity()),), "B-BODY", ("B-BODY",))
    fixtures = {"TABLE": Placed(Table().part(), Frame.identity())}
    for i in range(n):
        size = rng.uniform(0.1, 0.6, 3) * IN
        side = rng.integers(4)
        gap = rng.uniform(0.0, 0.5) * IN
        c = rng.uniform(-0.5, 0.5, 2) * IN
        if side < 2:
            c[0] = (1 if side else -1) * (0.3 * IN + gap + size[0] / 2)
        else:
            c[1] = (1 if side == 2 else -1) * (0.25 * IN + gap + size[1] / 2)
        z = rng.uniform(0.0, 0.9) * IN + size[2] / 2
        fixtures[f"OB{i}"] = Placed(obstacle_part(f"OB{i}", Cuboid(*size)), Frame.translation_only((c[0], c[1], z)))
    return World(m, Table(), None, fixtures, {"B": Placed(block, Frame.translation_only((0.0, 0.0, 0.35 * IN)))})


@settings(max_examples=6)
@given(st.integers(0, 10**6), st.integers(1, 5))
def test_lgset_pruning_is_exact_among_aligned_cuboids(seed, n):
    w = _aligned_cell(np.random.default_rng(seed), n)
    op = Operation("B")
    rng = np.random.default_rng(seed + 1)
    for r in legal_grasps(w, op).results:
        if not r.accessible:
            continue
        tester = HandTester(w, op, r.gset.with_ranges(r.gset.surface))
        pts, _ = sample_points(r.gset, 0.06 * IN, None, rng)
        for p in pts:
            legal = tester.test(p).legal
            margin = math.inf if r.legal.is_empty else r.legal.distance(p)
            if margin == 0.0:
                assert legal, (r.gset.name, p)
            elif margin > 1e-7:
                assert not legal, (r.gset.name, p, margin)


def _scatter_cell(rng, n, upright=True):
    """A cylinder (upright or lying) among ``n`` boxes turned about every axis."""
    m = Manipulator()
    r, length = 0.2 * IN, 0.9 * IN
    cyl = Cylinder(r, length)
    frame = Frame.identity() if upright else Frame.from_offset_angles((0, 0, 0), (0, math.pi / 2, 0))
    part = Part("C", (PartObject("C-BODY", cyl, frame, None, frame),), "C-BODY", ("C-BODY",))
    z = length / 2 if upright else r
    pose = Frame.translation_only((0.0, 0.0, z))
    fixtures = {"TABLE": Placed(Table().part(), Frame.identity())}
    k = 0
    while k < n:
        size = rng.uniform(0.1, 0.5, 3) * IN
        ang = rng.uniform(-math.pi, math.pi, 3)
        rad = rng.uniform(0.45, 0.9) * IN
        phi = rng.uniform(0, 2 * math.pi)
        c = (rad * math.cos(phi), rad * math.sin(phi), rng.uniform(0.2, 1.4) * IN)
        ob = Placed(obstacle_part(f"OB{k}", Cuboid(*size)), Frame.from_offset_angles(c, ang))
        probe = IntersectionIndex([Solid.from_part(part, pose, name="C"), Solid.from_part(Table().part(), Frame.identity(), name="T")])
        if probe.query(Solid.from_part(ob.part, ob.pose, name="X")):
            continue
        fixtures[f"OB{k}"] = ob
        k += 1
    return World(m, Table(), None, fixtures, {"C": Placed(part, pose)})


@settings(max_examples=5)
@given(st.integers(0, 10**6), st.integers(1, 4), st.booleans())
def test_every_pruned_grasp_is_collision_free_for_every_type(seed, n, upright):
    """Soundness of every rule (IV.4.1-IV.4.4): PGSET[1] (upright), LGSET[2] and
    LGSET[3] (lying), and, for a hand that turns freely, PGSET[2] and PGSET[3]."""
    w = _scatter_cell(np.random.default_rng(seed), n, upright)
    op = Operation("C")
    rng = np.random.default_rng(seed + 2)
    for options in (GraspOptions(), GraspOptions(z_rotation_only=False)):
        for r in legal_grasps(w, op, options).results:
            if not r.accessible or r.gset.kind.value == "LGSET" and r.gset.variant == "CUBOID":
                continue
            tester = HandTester(w, op, r.gset.with_ranges(r.gset.surface), GraspOptions(reach=False, z_rotation_only=False))
            pts, _ = sample_points(r.gset, 0.12 * IN, None, rng)
            inside = pts[r.legal.contains_points(pts)]
            for p in inside[:25]:
                t = tester.test(p)
                assert t.legal, (r.gset.name, p, t.hits)


def _upright_with_post(distance_in):
    text = f"""(UNITS INCH)
(OBJECT (TYPE CYL) (RADIUS 0.2) (LENGTH 1.0) (NAME DRUM-BODY))
(PART DRUM DRUM-BODY)
(MANIPULATOR LITTLE-ROBOT)
(TABLE (X 24) (Y 24))
(OBSTACLE POST (TYPE RECT) (X 0.2) (Y 0.2) (Z 1.2) (AT {distance_in + 0.1} 0 0.6))
(PLACE DRUM (AT 0 0 0.5))
"""
    return world_from(text)


def test_pgset1_wrist_turns_away_from_a_post_outside_its_circle():
    """IV.4.2, figs. 4.10-4.12: a post beyond the wrist's inscribed circle (radius
    0.5 in) is avoided low down by turning the square wrist's flat side to it."""
    w = _upright_with_post(0.55)
    r = legal_grasps(w, Operation("DRUM")).result("DRUM-BODY PGSET[1] TOP")
    z = -0.2 * IN  # the wrist above the drum (0.25 in down at most) but below the post
    assert r.legal.contains((0.0, z)) and r.legal.contains((math.pi / 2, z))
    assert not r.legal.contains((math.pi / 4, z))  # a corner of the wrist points at the post
    assert r.legal.contains((math.pi / 4, 0.5 * IN - 1e-9))  # rising above it clears it
    tester = HandTester(w, Operation("DRUM"), r.gset)
    assert tester.test((0.0, z)).legal and not tester.test((math.pi / 4, z)).legal


def test_pgset1_wrist_must_rise_over_a_post_inside_its_circle():
    w = _upright_with_post(0.47)
    r = legal_grasps(w, Operation("DRUM")).result("DRUM-BODY PGSET[1] TOP")
    z_lowest = min(b.intervals[1].lo for b in r.legal.boxes)
    # the wrist (0.75 in above the tips) must clear the post's 1.2 in top:
    assert z_lowest == pytest.approx((1.2 - 0.75 - 0.5) * IN)
    assert all(b.intervals[0].lo == 0.0 and b.intervals[0].hi == pytest.approx(math.pi) for b in r.legal.boxes)


def test_pgset3_keeps_an_obstacle_between_the_fingers():
    """IV.4.4, fig. 4.14 (a): a thin rod standing over a lying cylinder's axis fits
    between the fingers approaching from above; turned off it, they would need
    the whole range of angles it covers."""
    text = """(UNITS INCH)
(OBJECT (TYPE CYL) (RADIUS 0.3) (LENGTH 1.0) (NAME DRUM-BODY))
(PART DRUM DRUM-BODY)
(MANIPULATOR LITTLE-ROBOT)
(TABLE (X 24) (Y 24))
(OBSTACLE PEG (TYPE RECT) (X 0.1) (Y 0.1) (Z 0.23) (AT 0 0 0.735))
(PLACE DRUM (AT 0 0 0.3) (ANGLES 0 PI/2 0))
"""
    w = world_from(text)
    op = Operation("DRUM")
    r = legal_grasps(w, op, GraspOptions(z_rotation_only=False)).result("DRUM-BODY PGSET[3]")
    # The drum's local x is the world's -z: the approach from above is theta = pi.
    above = (math.pi, 0.0)  # straddling the peg, the wrist (0.9 in up) above its 0.85 in top
    tester = HandTester(w, op, r.gset, GraspOptions(z_rotation_only=False))
    assert tester.test(above).legal
    assert r.legal.contains(above)
    assert any(rr.obstacle == "PEG" for rr in r.rulings())
    # turned a quarter off the vertical, a finger meets the peg
    assert not r.legal.contains((math.pi - 0.6, 0.0)) and not tester.test((math.pi - 0.6, 0.0)).legal


def test_hole_mouths_rule_out_fingers_over_them():
    """VII.2 (3): a hole through the gripped faces; fingers over its mouth are
    ruled out (evidence HOLE-MOUTH naming the hole), and legal without holes."""
    text = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.6) (Y 1.0) (Z 1.0) (NAME PLATE))
(OBJECT (TYPE CYL-HOLE) (RADIUS 0.1) (LENGTH 0.6) (NAME BORE))
(LINK BORE PLATE (ANGLES 0 PI/2 0))
(PART HOLED PLATE BORE)
(MANIPULATOR LITTLE-ROBOT)
(TABLE (X 24) (Y 24))
(PLACE HOLED (AT 0 0 0.5))
"""
    w = world_from(text)
    op = Operation("HOLED")
    r = legal_grasps(w, op).result("PLATE LGSET X/+Z")
    mouth = [x for x in r.rulings() if x.reason == HOLE_MOUTH]
    assert mouth and mouth[0].primitive == "BORE" and mouth[0].volume == "FINGERS"
    over = (0.0, 0.0)  # the tips at the bore's axis
    assert not r.legal.contains(over)
    assert r.legal.contains((0.0, 0.2 * IN))  # tips above the mouth
    assert not HandTester(w, op, r.gset).test(over).legal
    free = legal_grasps(w, op, GraspOptions(holes=False)).result("PLATE LGSET X/+Z")
    assert free.legal.contains(over)


def test_reach_and_opening_are_limits_with_evidence():
    text = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 2.0) (Y 0.6) (Z 1.0) (NAME SLAB))
(PART WIDE SLAB)
(MANIPULATOR LITTLE-ROBOT (REACH (-12 -12 0.7) (12 12 12)))
(TABLE (X 24) (Y 24))
(PLACE WIDE (AT 0 0 0.5))
"""
    w = world_from(text)
    g = legal_grasps(w, Operation("WIDE"))
    x = g.result("SLAB LGSET X/+Z")
    assert x.legal.is_empty and [r.reason for r in x.rulings()] == [MAX_OPENING]
    y = g.result("SLAB LGSET Y/+Z")
    assert any(r.reason == REACH for r in y.rulings())
    lowest = min(b.intervals[1].lo for b in y.legal.boxes)
    assert lowest == pytest.approx(0.2 * IN)  # the hand's origin (the tips) at 0.7 in and up


def test_without_a_reach_the_table_and_the_default_height_bound_the_hand():
    """No REACH: the hand's origin stays over the table and at most 12 in above it
    (World.reach_box, the path planner's reach too).  A post 12.5 in tall is
    gripped from above with the wrist clear of its top (tips 11.75 in up and
    higher) and no higher than 12 in; the hand at a grasp agrees."""
    text = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.6) (Y 0.6) (Z 12.5) (NAME SHAFT))
(PART POST SHAFT)
(MANIPULATOR LITTLE-ROBOT)
(TABLE (X 24) (Y 24))
(PLACE POST (AT 0 0 6.25))
"""
    w = world_from(text)
    assert w.reach_box() == ((-12 * IN, -12 * IN, 0.0), (12 * IN, 12 * IN, 12 * IN))
    op = Operation("POST")
    x = legal_grasps(w, op).result("SHAFT LGSET X/+Z")
    assert [r.reason for r in x.rulings()] == [COLLISION, REACH]
    # the shaft's frame is 6.25 in up: tips from 11.75 in (the wrist over the top) to 12 in
    assert x.legal.same_set_as(_boxes(((-0.3, 5.5), (0.3, 5.75))))
    tester = HandTester(w, op, x.gset)
    assert tester.test((0.0, 5.7 * IN)).legal
    assert ("INITIAL", "REACH", "") in tester.test((0.0, 5.8 * IN)).hits


def test_a_motion_rules_out_what_the_hand_sweeps_into():
    """IV.2: legal at both ends, ruled out along the straight motion between."""
    text = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.6) (Y 0.6) (Z 0.6) (NAME CUBE))
(PART BOX CUBE)
(MANIPULATOR LITTLE-ROBOT)
(TABLE (X 24) (Y 24))
(OBSTACLE POST (TYPE RECT) (X 0.2) (Y 0.2) (Z 2.0) (AT 1.5 0.7 1.0))
(PLACE BOX (AT 0 0 0.3))
"""
    w = world_from(text)
    op = Operation("BOX", (Frame.translation_only((0.0, 0.0, 0.3 * IN)), Frame.translation_only((3.0 * IN, 0.0, 0.3 * IN))))
    r = legal_grasps(w, op).result("CUBE LGSET X/+Z")
    assert r.stage("INITIAL").legal.same_set_as(r.gset.surface)
    assert r.stage("DESTINATION").legal.same_set_as(r.gset.surface)
    motion = r.stage("MOTION 1")
    assert {x.obstacle for x in motion.rulings} == {"POST"}
    # the wrist (1 in wide, gset x along world y) passes the post at y 0.6 in: x > 0.1 in is out
    assert motion.legal.same_set_as(_boxes(((-0.3, -0.3), (0.1, 0.3))))
    assert r.legal.same_set_as(motion.legal)
    tester = HandTester(w, op, r.gset)
    assert not tester.test((0.2 * IN, 0.0)).legal and tester.test((0.0, 0.0)).legal


def test_reach_on_a_turned_part_keeps_only_reachable_grasps():
    """A block turned 30 degrees about the vertical at the edge of the reach box: its
    LGSETs' x runs askew to the box, so the reachable range is a polygon, kept as
    inner strips -- every grasp kept has the hand's origin inside the box."""
    text = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.6) (Y 0.6) (Z 0.6) (NAME CUBE))
(PART BOX CUBE)
(MANIPULATOR LITTLE-ROBOT (REACH (-12 -12 0) (0.1 12 12)))
(TABLE (X 24) (Y 24))
(PLACE BOX (AT 0 0 0.3) (ANGLES 0 0 (DEGREES 30)))
"""
    w = world_from(text)
    pose = w.parts["BOX"].pose
    hi = np.array(w.manipulator.reach[1])
    rng = np.random.default_rng(5)
    for r in legal_grasps(w, Operation("BOX")).results:
        if not r.accessible:
            continue
        assert any(x.reason == REACH for x in r.rulings()) and r.usable
        pts = r.gset.surface.bounds().lo + rng.random((400, 2)) * (r.gset.surface.bounds().hi - r.gset.surface.bounds().lo)
        kept = pts[r.legal.contains_points(pts)]
        origins = np.array([r.gset.world_hand_frame(p, pose).translation for p in kept])
        assert len(kept) > 50 and np.all(origins[:, 0] <= hi[0] + 1e-12)
