"""INTERSECTION (thesis appendix 2 A2.3, IV.1): solids, pairs of pieces, the index."""

from __future__ import annotations

import math

import coal
import numpy as np
import pytest

from lama.geometry.convex import ConvexPolyhedron
from lama.geometry.frame import Frame, rot_x, rot_y, rot_z
from lama.geometry.parts import Part, PartObject
from lama.geometry.primitives import Cuboid, Cylinder
from lama.cli import example_path
from lama.read.model import load
from lama.spatial.intersection import (
    EMPTY_BOX,
    AlignedBox,
    IntersectionIndex,
    Solid,
    distance,
    intersect,
)
from lama.tolerances import CYLINDER_SAGITTA, OVERLAP_EPS
from lama.units import INCH
from tests._shared import random_rotation


# --- helpers ----------------------------------------------------------------------------


def box_poly(size, centre=(0.0, 0.0, 0.0), rotation=None) -> ConvexPolyhedron:
    return Cuboid(*size).polyhedron.transformed(Frame(rotation, centre))


def box_solid(name, size, centre=(0.0, 0.0, 0.0), rotation=None) -> Solid:
    return Solid.from_polyhedra(name, [(name + "-BOX", box_poly(size, centre, rotation))])


def random_convex(rng, centre, size) -> ConvexPolyhedron:
    """A rotated box of about ``size`` cut by a few random planes near its middle."""
    poly = box_poly(rng.uniform(0.5, 1.0, 3) * size, centre, random_rotation(rng))
    for _ in range(int(rng.integers(0, 5))):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        cut = poly.clip(n, float(n @ np.asarray(centre)) + rng.uniform(0.1, 0.4) * size)
        if not cut.is_empty:
            poly = cut
    return poly


@pytest.fixture(scope="module")
def piston_model():
    return load(example_path("piston", "parts.lama"))


# --- exact references --------------------------------------------------------------------


def test_cube_rotated_45_about_y_penetrates_a_big_cube_by_half_root_two():
    cube = Solid.from_polyhedra("CUBE", [("C", box_poly((1, 1, 1), rotation=rot_y(math.pi / 4)))])
    big = box_solid("BIG", (3, 3, 3), (0, 0, -1.5))  # top face z = 0
    (hit,) = intersect(cube, big)
    h = math.sqrt(2) / 2
    assert hit.depth == pytest.approx(h, abs=1e-8)
    assert distance(cube, big) == pytest.approx(-h, abs=1e-8)
    # The part of the cube below z = 0: a triangular prism of cross-section h * h.
    assert hit.volume == pytest.approx(0.5, rel=1e-12)
    np.testing.assert_allclose(hit.box.lo, (-h, -0.5, -h), atol=1e-12)
    np.testing.assert_allclose(hit.box.hi, (h, 0.5, 0.0), atol=1e-12)
    assert (hit.solid_a, hit.label_a, hit.solid_b, hit.label_b) == ("CUBE", "C", "BIG", "BIG-BOX")


def test_boxes_6x10x2_and_2x2x2_at_25_20_5_are_25_41653005_apart():
    a = box_solid("A", (6, 10, 2))
    b = box_solid("B", (2, 2, 2), (25, 20, 5))
    assert distance(a, b) == pytest.approx(25.41653005, abs=1e-8)
    assert distance(b, a) == pytest.approx(25.41653005, abs=1e-8)
    assert intersect(a, b) == ()


# --- against brute force --------------------------------------------------------------------


def test_box_and_volume_agree_with_seeded_point_sampling():
    rng = np.random.default_rng(20240601)
    checked = 0
    while checked < 12:
        p = random_convex(rng, rng.uniform(-0.3, 0.3, 3), 1.0)
        q = random_convex(rng, rng.uniform(-0.3, 0.3, 3), 1.0)
        hits = intersect(Solid.from_polyhedra("P", [("p", p)]), Solid.from_polyhedra("Q", [("q", q)]))
        exact = p.intersect(q)
        if exact.is_empty or exact.volume() < 1e-3:
            continue
        (hit,) = hits
        checked += 1
        lo = np.maximum(p.bounds()[0], q.bounds()[0])
        hi = np.minimum(p.bounds()[1], q.bounds()[1])
        n = 40000
        pts = rng.uniform(lo, hi, size=(n, 3))
        both = pts[p.contains(pts) & q.contains(pts)]
        assert len(both) > 100
        # The box holds every sampled common point and no more than the bounds allow.
        assert np.all(hit.box.contains(both, tol=1e-12))
        assert np.all(np.asarray(hit.box.lo) >= lo - 1e-12) and np.all(np.asarray(hit.box.hi) <= hi + 1e-12)
        # ... and it is tight: the samples reach close to each face.
        size = hit.box.size()
        assert np.all(both.min(axis=0) - hit.box.lo <= 0.08 * size)
        assert np.all(hit.box.hi - both.max(axis=0) <= 0.08 * size)
        # The volume matches the sampled fraction (5 sigma) and the library's intersection.
        region = float(np.prod(hi - lo))
        f = len(both) / n
        sigma = math.sqrt(f * (1 - f) / n) * region
        assert abs(hit.volume - f * region) <= 5 * sigma
        assert hit.volume == pytest.approx(exact.volume(), rel=1e-9)


def test_coal_and_the_exact_polyhedra_agree_on_overlap_away_from_touching():
    rng = np.random.default_rng(7)
    overlapping = apart = 0
    for _ in range(300):
        p = random_convex(rng, np.zeros(3), 1.0)
        q = random_convex(rng, rng.uniform(-1.2, 1.2, 3), 1.0)
        a, b = Solid.from_polyhedra("P", [("p", p)]), Solid.from_polyhedra("Q", [("q", q)])
        d = distance(a, b)
        if abs(d) < 1e-3:  # the touching band, where rounding may decide either way
            continue
        exact = not p.intersect(q).is_empty
        assert bool(intersect(a, b)) == exact == (d < 0)
        overlapping += exact
        apart += not exact
    assert overlapping >= 30 and apart >= 30


def test_broad_phase_returns_exactly_the_brute_force_pairs_on_50_boxes():
    rng = np.random.default_rng(50)
    solids = [
        box_solid(f"S{k}", rng.uniform(0.3, 3.0, 3), rng.uniform(0, 10, 3), random_rotation(rng))
        for k in range(50)
    ]
    index = IntersectionIndex(solids)
    brute = [h for i in range(50) for j in range(i + 1, 50) for h in intersect(solids[i], solids[j])]
    got = index.collisions()
    assert len(brute) >= 10
    assert {(h.solid_a, h.solid_b) for h in got} == {(h.solid_a, h.solid_b) for h in brute}
    assert got == tuple(brute)  # same pairs, same order, same boxes, depths, volumes
    for k in range(10):
        probe = box_solid(f"Q{k}", rng.uniform(0.5, 4.0, 3), rng.uniform(0, 10, 3), random_rotation(rng))
        expected = tuple(h for s in solids for h in intersect(probe, s))
        assert index.query(probe) == expected
        # The broad phase alone keeps every solid that is hit and prunes most of the rest.
        near = index.candidates(probe)
        assert {h.solid_b for h in expected} <= set(near)
        assert len(near) < 50


# --- touching and tolerances ----------------------------------------------------------------


def test_touching_solids_do_not_intersect():
    s = 0.01
    a = box_solid("A", (s, s, s))
    on_face = box_solid("B", (s, s, s), (s, 0, 0))
    on_edge = box_solid("C", (s, s, s), (s, s, 0))
    tilted = box_solid("D", (s, s, s), (0, 0, s / 2 + s * math.sqrt(2) / 2), rot_y(math.pi / 4))  # edge on a face
    for b in (on_face, on_edge, tilted):
        assert intersect(a, b) == ()
        assert abs(distance(a, b)) <= OVERLAP_EPS
    # Overlaps within OVERLAP_EPS touch; beyond it they intersect, with that depth.
    assert intersect(a, box_solid("E", (s, s, s), (s - 0.5 * OVERLAP_EPS, 0, 0))) == ()
    (hit,) = intersect(a, box_solid("F", (s, s, s), (s - 10 * OVERLAP_EPS, 0, 0)))
    assert hit.depth == pytest.approx(10 * OVERLAP_EPS, rel=1e-3)
    assert hit.volume == pytest.approx(10 * OVERLAP_EPS * s * s, rel=1e-6)


def test_slanted_faces_touch_even_where_their_bounds_overlap():
    """The depth rule itself, not the bounds, decides: these bounds overlap widely."""
    s = 0.01
    r = rot_z(0.5) @ rot_x(0.3)
    a = box_solid("A", (s, s, s), rotation=r)
    along = r[:, 0]
    for gap, hits in ((0.0, 0), (0.5 * OVERLAP_EPS, 0), (-0.5 * OVERLAP_EPS, 0), (-10 * OVERLAP_EPS, 1)):
        b = box_solid("B", (s, s, s), (s + gap) * along, r)
        found = intersect(a, b)
        assert len(found) == hits
        if hits:
            assert found[0].depth == pytest.approx(-gap, rel=1e-3)


def test_a_true_cylinder_decides_within_the_sagitta_of_its_polygon(piston_model):
    pin_part = piston_model.parts["PISTON-PIN"]
    pin = Solid.from_part(pin_part)
    (piece,) = pin.pieces
    assert piece.cylinder is not None and piece.label == "PIN"
    prim = pin_part.object("PIN").primitive
    sag = Cylinder(prim.radius, prim.length, prim.sides).fine_sagitta(CYLINDER_SAGITTA)
    dip = sag / 2
    assert 2 * OVERLAP_EPS < dip < sag
    # A box whose face lies `dip` inside the true cylinder, facing a flat of the polygon (+x).
    r = prim.radius
    block = box_solid("BLOCK", (0.002, 0.002, 0.002), (r - dip + 0.001, 0, 0))
    (hit,) = intersect(pin, block)
    assert hit.depth == pytest.approx(dip, rel=1e-4)
    # The box holds the true cap: x from r - dip to r, |y| up to the chord's half length.
    chord = math.sqrt(r**2 - (r - dip) ** 2)
    assert hit.box.lo[0] <= r - dip + 1e-12 and hit.box.hi[0] >= r - 1e-12
    assert hit.box.hi[1] >= chord * (1 - 1e-6) and hit.box.lo[1] <= -chord * (1 - 1e-6)
    assert hit.box.hi[0] <= r + 2 * sag
    # The inscribed polygon alone would have missed it.
    polygon_only = Solid.from_polyhedra("POLY", [("PIN", piece.polyhedron)])
    assert intersect(polygon_only, block) == ()
    # Deeper than the sagitta the polygon meets the box too, but the box still
    # reaches the true surface (it comes from the circumscribed polygon).
    deep = box_solid("DEEP", (0.002, 0.002, 0.002), (r - 4 * sag + 0.001, 0, 0))
    (hit,) = intersect(pin, deep)
    (flat,) = intersect(polygon_only, deep)
    assert hit.depth == pytest.approx(4 * sag, rel=1e-4) and flat.depth < hit.depth
    assert flat.box.hi[0] < r - sag / 2 <= r - 1e-12 <= hit.box.hi[0]
    assert hit.volume == pytest.approx(flat.volume, rel=1e-12)  # from the inscribed polygon


# --- parts with holes ------------------------------------------------------------------------


def test_pin_in_the_pin_hole_is_clear_and_shifted_1mm_it_hits_the_body(piston_model):
    piston_part = piston_model.parts["PISTON"]
    pose = Frame.from_offset_angles((0.1, -0.2, 0.05), (0.3, -0.2, 0.7))
    piston = Solid.from_part(piston_part, pose)
    hole = piston_part.object("PIN-HOLE")
    pin = Solid.from_part(piston_model.parts["PISTON-PIN"], pose @ hole.frame)
    assert all(p.label == "BODY" and p.cylinder is None for p in piston.pieces)
    assert all(isinstance(p.geometry, coal.Convex) for p in piston.pieces)
    assert isinstance(pin.pieces[0].geometry, coal.Cylinder)
    assert intersect(pin, piston) == ()
    clearance = (0.0812 - 0.0805) * INCH
    assert distance(pin, piston) == pytest.approx(clearance, rel=1e-6)
    side = pose.apply_direction(hole.frame.axis(1))  # across the hole's axis, towards a flat
    shifted = pin.moved(Frame.translation_only(1e-3 * side))
    hits = intersect(shifted, piston)
    assert hits
    assert {(h.solid_a, h.label_a, h.solid_b, h.label_b) for h in hits} == {("PISTON-PIN", "PIN", "PISTON", "BODY")}
    assert all(OVERLAP_EPS < h.depth <= 1e-3 and h.volume > 0 for h in hits)
    assert len({h.piece_b for h in hits}) == len(hits)
    # The deepest pair is the wall the pin was pushed into: 1 mm less the clearance.
    assert distance(shifted, piston) == pytest.approx(-(1e-3 - clearance), rel=1e-6)
    assert max(h.depth for h in hits) == pytest.approx(1e-3 - clearance, rel=1e-6)
    # distance() prunes pairs by their bounds; it must equal the minimum over all pairs.
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.gjk_tolerance = req.epa_tolerance = 1e-9
    every = []
    for p in shifted.pieces:
        for q in piston.pieces:
            res.clear()
            every.append(coal.distance(p.geometry, p.transform, q.geometry, q.transform, req, res))
    assert distance(shifted, piston) == pytest.approx(min(every), abs=1e-12)


def test_pin_in_the_rods_small_end_is_clear(piston_model):
    rod_part = piston_model.parts["ROD"]
    pose = Frame.from_offset_angles((0.2, 0.1, 0.0), (0.0, 0.4, -0.3))
    rod = Solid.from_part(rod_part, pose)
    pin = Solid.from_part(piston_model.parts["PISTON-PIN"], pose @ rod_part.object("PIN-END-HOLE").frame)
    assert intersect(pin, rod) == ()
    assert distance(pin, rod) == pytest.approx((0.081 - 0.0805) * INCH, rel=1e-6)
    hits = intersect(pin.moved(Frame.translation_only(pose.apply_direction((0.0, 1e-3, 0.0)))), rod)
    assert hits and {h.label_b for h in hits} == {"PIN-END-CYL"}


# --- frames -----------------------------------------------------------------------------------


def test_the_box_in_a_rotated_frame_is_the_polyhedrons_vertices_mapped_there():
    rng = np.random.default_rng(3)
    frame = Frame(random_rotation(rng), (0.3, -1.0, 2.0))
    found = 0
    for _ in range(20):
        a = Solid.from_polyhedra("A", [("a0", random_convex(rng, np.zeros(3), 1.0)),
                                        ("a1", random_convex(rng, (0.6, 0, 0), 1.0))])
        b = Solid.from_polyhedra("B", [("b0", random_convex(rng, rng.uniform(-0.5, 0.5, 3), 1.0))])
        world = {(h.piece_a, h.piece_b): h for h in intersect(a, b)}
        for h in intersect(a, b, frame):
            found += 1
            common = a.pieces[h.piece_a].polyhedron.intersect(b.pieces[h.piece_b].polyhedron)
            mapped = frame.inverse().apply(common.vertices)
            assert np.all(h.box.contains(mapped, tol=1e-12))
            np.testing.assert_allclose(h.box.lo, mapped.min(axis=0), atol=1e-12)
            np.testing.assert_allclose(h.box.hi, mapped.max(axis=0), atol=1e-12)
            same = world[(h.piece_a, h.piece_b)]
            assert (same.depth, same.volume) == (h.depth, h.volume)
    assert found >= 10


# --- values and the index ----------------------------------------------------------------------


def test_moving_a_solid_reuses_its_shapes_and_moves_its_pieces():
    a = box_solid("A", (1, 2, 3))
    shift = Frame.from_offset_angles((5, 0, 0), (0, 0, 0.5))
    b = a.moved(shift)
    assert b.pieces[0].geometry is a.pieces[0].geometry
    assert isinstance(a.pieces[0].geometry, coal.Box)  # a cuboid piece goes to coal as a box
    np.testing.assert_allclose(b.pieces[0].polyhedron.vertices, shift.apply(a.pieces[0].polyhedron.vertices))
    assert a.at(shift).pose == shift and b.name == "A" and b.named("Z").name == "Z"
    assert intersect(a, b) == () and intersect(a, a.named("A2"))[0].volume == pytest.approx(6.0)


def test_an_empty_solid_is_a_real_value():
    empty = Solid.from_polyhedra("NOTHING", [])
    a = box_solid("A", (1, 1, 1))
    assert empty.is_empty and empty.bounds() == EMPTY_BOX and EMPTY_BOX.is_empty
    assert intersect(a, empty) == () and distance(a, empty) == math.inf
    index = IntersectionIndex([a, empty])
    assert index.collisions() == () and index.query(empty) == ()


def test_the_index_is_immutable_and_its_names_are_unique():
    a, b = box_solid("A", (1, 1, 1)), box_solid("B", (1, 1, 1), (0.5, 0, 0))
    index = IntersectionIndex([a])
    bigger = index.with_solid(b)
    assert len(index) == 1 and len(bigger) == 2 and "B" in bigger and "B" not in index
    assert [(h.solid_a, h.solid_b) for h in bigger.collisions()] == [("A", "B")]
    moved = bigger.with_solid(b.moved(Frame.translation_only((5, 0, 0))))
    assert moved.names == ("A", "B") and moved.collisions() == ()
    assert bigger.without("A").names == ("B",)
    with pytest.raises(ValueError, match="unique"):
        IntersectionIndex([a, a])
    with pytest.raises(KeyError, match="available: A, B"):
        bigger.solid("C")
    probe = box_solid("P", (1, 1, 1), (0.25, 0, 0))
    assert {h.solid_b for h in bigger.query(probe)} == {"A", "B"}
    assert {h.solid_b for h in bigger.query(probe, ignore=("A",))} == {"B"}
    assert bigger.query(b) != () and {h.solid_b for h in bigger.query(b)} == {"A"}  # skips itself


def test_aligned_box_values():
    box = AlignedBox.of_points([[0, 0, 0], [1, 2, 3], [0.5, -1, 1]])
    assert box.lo == (0.0, -1.0, 0.0) and box.hi == (1.0, 2.0, 3.0)
    assert box.volume() == pytest.approx(9.0) and len(box.corners()) == 8
    assert list(box.contains([[0.5, 0, 1], [2, 0, 0]])) == [True, False]
    assert AlignedBox.of_points(np.zeros((0, 3))) == EMPTY_BOX and EMPTY_BOX.volume() == 0.0


def test_a_large_drum_cut_by_a_bore_is_checked_like_any_solid():
    """A 3 in drum with a bore: its pieces' end faces are fine polygons of
    hundreds of sides, which coal refused as fans ("Too many neighbors"); the
    block beside it is the drum's gap away, and overlapping it by 0.1 in
    intersects the drum's material by that depth."""
    drum = Part("WHEEL", (
        PartObject("DRUM", Cylinder(3.0 * INCH, 1.0 * INCH), Frame.identity(), None, Frame.identity()),
        PartObject("BORE", Cylinder(0.25 * INCH, 1.0 * INCH, negative=True), Frame.identity(), "DRUM", Frame.identity()),
    ), "DRUM", ("DRUM", "BORE"))
    wheel = Solid.from_part(drum, Frame.identity(), name="WHEEL")
    assert max(len(f) for p in wheel.pieces for f in p.polyhedron.faces) > 255
    apart = box_solid("BLOCK", (INCH, INCH, INCH), (4.0 * INCH, 0.0, 0.0))
    assert distance(wheel, apart) == pytest.approx(0.5 * INCH, abs=CYLINDER_SAGITTA)
    hits = intersect(wheel, box_solid("BLOCK", (INCH, INCH, INCH), (3.4 * INCH, 0.0, 0.0)))
    assert hits and max(h.depth for h in hits) == pytest.approx(0.1 * INCH, abs=CYLINDER_SAGITTA)
