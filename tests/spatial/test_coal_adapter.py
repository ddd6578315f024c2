"""The coal shapes and distances of lama.spatial.coal_adapter, against references."""

import coal
import numpy as np
import pytest

from lama.geometry.frame import rot_y
from lama.geometry.primitives import Cuboid, Cylinder
from lama.spatial.coal_adapter import (
    SignedDistance,
    box,
    convex,
    convex_hull as coal_hull,
    cylinder,
    distance_request,
    placement,
    placement_parts,
    prism_at,
    prism_template,
)
from lama.spatial.swept import translation_hull
from lama.tolerances import LENGTH_EPS, OVERLAP_EPS
from tests._shared import random_rotation


def distance(a, b, tb=None):
    res = coal.DistanceResult()
    return coal.distance(a, coal.Transform3s(), b, tb or coal.Transform3s(), distance_request(), res)


@pytest.mark.parametrize("poly", [Cuboid(0.02, 0.01, 0.005).polyhedron, Cylinder(0.006, 0.008, sides=177).polyhedron],
                         ids=["cuboid", "fine cylinder"])
def test_the_reusable_prism_is_the_exact_translation_hull(poly):
    """Against the hull of the piece at both ends (lama.spatial.swept.translation_hull,
    exact) on seeded random translations and probes, apart and overlapping."""
    rng = np.random.default_rng(11)
    template = prism_template(poly)
    probe = coal.Box(0.004, 0.003, 0.002)
    worst = 0.0
    for _ in range(60):
        d = rng.normal(size=3) * 0.015
        shape = prism_at(template, poly.vertices, poly.vertices + d)
        reference = translation_hull(poly, d)
        ref = coal_hull(reference.vertices)
        tf = coal.Transform3s(random_rotation(rng), rng.normal(size=3) * 0.012)
        got, want = distance(shape, probe, tf), distance(ref, probe, tf)
        worst = max(worst, abs(got - want))
    assert worst < 1e-9


def test_a_prism_grown_by_a_sphere_is_that_much_nearer():
    poly = Cuboid(0.01, 0.01, 0.01).polyhedron
    template = prism_template(poly)
    probe = coal.Box(0.002, 0.002, 0.002)
    tf = coal.Transform3s(np.eye(3), np.array([0.03, 0.0, 0.0]))
    plain = distance(prism_at(template, poly.vertices, poly.vertices + [0.01, 0, 0]), probe, tf)
    grown = distance(prism_at(template, poly.vertices, poly.vertices + [0.01, 0, 0], 0.001), probe, tf)
    assert plain == pytest.approx(0.03 - 0.001 - 0.015, abs=1e-12)
    assert grown == pytest.approx(plain - 0.001, abs=1e-12)


def test_clones_share_nothing_with_the_template():
    poly = Cuboid(1.0, 1.0, 1.0).polyhedron
    template = prism_template(poly)
    before = template.points().copy()
    moved = prism_at(template, poly.vertices, poly.vertices + 5.0)
    assert np.array_equal(template.points(), before)
    assert np.allclose(moved.points()[len(poly.vertices):], poly.vertices + 5.0)


def test_a_hull_with_a_huge_face_is_accepted_by_coal():
    # A 600-gon prism: Qhull fans its end faces from one vertex, which coal refuses.
    a = np.linspace(0.0, 2.0 * np.pi, 600, endpoint=False)
    ring = np.c_[np.cos(a), np.sin(a)]
    pts = np.vstack([np.c_[ring, np.zeros(600)], np.c_[ring, np.ones(600)]])
    hull = coal_hull(pts)
    ball = coal.Sphere(0.01)
    for z in (1.02, 1.3, 1.5):
        d = distance(hull, ball, coal.Transform3s(np.eye(3), np.array([0.3, 0.2, z])))
        assert d == pytest.approx(z - 1.0 - 0.01, abs=1e-9)
    inside = distance(hull, ball, coal.Transform3s(np.eye(3), np.array([0.3, 0.2, 0.95])))
    assert inside == pytest.approx(-0.06, abs=1e-9)
    assert -inside > OVERLAP_EPS


def test_signed_distance_of_boxes_and_cylinders_apart_and_overlapping():
    """Analytic gaps and depths; the normal runs from the first shape to the second."""
    signed = SignedDistance()
    block, rod = box((0.02, 0.01, 0.01)), cylinder(0.005, 0.04)
    here = placement()
    assert signed(block, here, rod, placement(None, (0.03, 0.0, 0.0))) == pytest.approx(0.03 - 0.01 - 0.005, abs=1e-12)
    assert np.allclose(signed.normal(), (1.0, 0.0, 0.0), atol=1e-9)
    near_a, near_b = signed.nearest_points()
    assert near_a[0] == pytest.approx(0.01, abs=1e-9) and near_b[0] == pytest.approx(0.025, abs=1e-9)
    assert signed(block, here, rod, placement(None, (0.013, 0.0, 0.0))) == pytest.approx(-0.002, abs=1e-9)
    # turned a quarter about y, the rod lies along x: its side is 5 mm from its axis
    lying = placement(rot_y(np.pi / 2), (0.0, 0.0, 0.0131))
    assert signed(block, here, rod, lying) == pytest.approx(0.0131 - 0.005 - 0.005, abs=1e-9)


def test_a_fine_polygon_given_by_its_faces_is_accepted_by_coal():
    """A 600-sided prism from its own faces: a fan over an end face would give one
    vertex 600 neighbours, which coal refuses; the strips keep it exact."""
    poly = Cylinder(0.01, 0.02, sides=600).polyhedron
    shape = convex(poly.vertices, poly.faces)
    signed = SignedDistance()
    ball = coal.Sphere(0.001)
    for z in (0.0105, 0.013):
        assert signed(shape, placement(), ball, placement(None, (0.002, 0.001, z))) == pytest.approx(z - 0.01 - 0.001, abs=1e-9)
    assert signed(shape, placement(), ball, placement(None, (0.0, 0.0, 0.0095))) == pytest.approx(-0.0015, abs=1e-9)


def test_a_distance_request_runs_to_the_given_tolerance():
    assert distance_request().gjk_tolerance == LENGTH_EPS and distance_request().enable_signed_distance
    assert distance_request(1e-7).epa_tolerance == 1e-7


def test_placement_parts_round_trip():
    r = random_rotation(np.random.default_rng(3))
    got_r, got_t = placement_parts(placement(r, (1.0, 2.0, 3.0)))
    assert np.allclose(got_r, r, atol=1e-15) and np.array_equal(got_t, [1.0, 2.0, 3.0])
    assert np.array_equal(placement_parts(placement())[0], np.eye(3))
