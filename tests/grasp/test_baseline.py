"""Generate and test (thesis IV.1.1's alternative): the hand placed at sampled grasps."""

import numpy as np
import pytest

from lama.grasp import GraspOptions, Operation, legal_grasps
from lama.grasp.baseline import BaselineOptions, generate_and_test

from tests.grasp._helpers import IN, world_from
from tests.grasp.test_prune import HEMMED


def test_baseline_agrees_with_the_grasp_sets_on_the_hemmed_block():
    w = world_from(HEMMED)
    op = Operation("BLOCK")
    exact = legal_grasps(w, op)
    base = generate_and_test(w, op, baseline=BaselineOptions(spacing=0.04 * IN))
    for s in base.sets:
        legal = exact.result(s.gset.name).legal
        inside = legal.contains_points(s.points)
        assert np.array_equal(inside, s.legal)  # exact among aligned cuboids: the same verdicts
        est = s.legal.sum() * np.prod(s.step)
        assert est == pytest.approx(legal.measure(), rel=0.1)
    assert base.queries > 10 * exact.queries  # IV.1.1 (1): many more intersections


def test_random_baseline_is_reproducible_from_its_seed():
    w = world_from(HEMMED)
    op = Operation("BLOCK")
    a = generate_and_test(w, op, baseline=BaselineOptions(samples=30, seed=3))
    b = generate_and_test(w, op, baseline=BaselineOptions(samples=30, seed=3))
    c = generate_and_test(w, op, baseline=BaselineOptions(samples=30, seed=4))
    assert all(np.array_equal(x.points, y.points) and np.array_equal(x.legal, y.legal) for x, y in zip(a.sets, b.sets))
    assert not np.array_equal(a.sets[0].points, c.sets[0].points)
    assert a.sample_count() == 60


def test_baseline_tells_why_a_grasp_fails():
    w = world_from(HEMMED)
    op = Operation("BLOCK")
    from lama.grasp.baseline import HandTester
    g = legal_grasps(w, op).result("BLOCK-BODY LGSET Y/+Z").gset
    t = HandTester(w, op, g).test((0.0, 0.0), explain=True)
    assert not t.legal and ("INITIAL", "BACK-WALL", "BACK-WALL-BODY") in t.hits


def test_baseline_sees_the_uncertain_neighbour_as_the_grasp_sets_do():
    """A box part in front of the block, its position uncertain by 0.15 in: both
    methods keep the fingers off its interaction volume (IV.2), and agree."""
    w = world_from(HEMMED + "(OBJECT (TYPE RECT) (X 0.3) (Y 0.3) (Z 1.0) (NAME CRATE-BODY))\n(PART CRATE CRATE-BODY)\n"
                   "(PLACE CRATE (AT -0.2 -0.8 0.5) (UNCERTAINTY (POSITION 0.15)))\n")
    op = Operation("BLOCK")
    exact = legal_grasps(w, op)
    nominal = legal_grasps(w, op, GraspOptions(uncertainty=False))
    name = "BLOCK-BODY LGSET X/+Z"
    assert exact.result(name).legal.measure() < nominal.result(name).legal.measure() - 1e-9
    base = generate_and_test(w, op, baseline=BaselineOptions(spacing=0.04 * IN))
    (s,) = [s for s in base.sets if s.gset.name == name]
    legal = exact.result(name).legal
    inside = legal.contains_points(s.points)
    near = np.array([legal.distance(p) < 1e-6 and not legal.contains_points(p[None])[0] for p in s.points])
    assert np.array_equal(inside | near, s.legal | near)  # the same verdicts off the boundary
    assert s.legal.sum() < len(s.points)
