"""Exact convex decomposition of parts with holes (decompose.decompose).

Checked on the piston parts and on hand-made parts: through, blind and corner
holes, crossing holes, overlapping positives, a slotted cylinder.  Every check
is against the part's primitives directly (their planes, scipy's hull, the
analytic CSG volume), not against the decomposition's own bookkeeping.
"""

import functools
import itertools
import math
import zlib

import numpy as np
import pytest

from lama.geometry.convex import csg_volume
from lama.geometry.decompose import decompose
from lama.geometry.primitives import Cylinder
from lama.tolerances import CYLINDER_SAGITTA

from ._helpers import ALL_PARTS, any_part, assert_valid_polyhedron, hull_volume, near_any, plane_distances

FINE = [False, True]
N_SAMPLES = 20000
MARGIN = 1e-10  # metres: sampled points this close to a primitive's plane are not judged


@functools.lru_cache(maxsize=None)
def decomposition(name: str, fine: bool):
    return decompose(any_part(name), fine=fine)


def positives(part, fine: bool):
    out = []
    for o in part.objects:
        if not o.negative:
            solid = o.primitive.fine_polyhedron() if fine else o.primitive.polyhedron
            out.append((o, solid.transformed(o.frame)))
    return out


def negatives(part):
    return [(o, o.polyhedron()) for o in part.objects if o.negative]


def part_box(part):
    b = np.vstack([p.bounds() for _, p in positives(part, False)])
    lo, hi = b.min(axis=0), b.max(axis=0)
    pad = 0.05 * (hi - lo)
    return lo - pad, hi + pad


def samples(part, seed: int, n: int = N_SAMPLES):
    lo, hi = part_box(part)
    rng = np.random.default_rng(seed)
    return lo + (hi - lo) * rng.random((n, 3))


def piece_counts(dec, pts):
    return sum(p.polyhedron.contains(pts).astype(int) for p in dec.pieces)


params = pytest.mark.parametrize("fine", FINE, ids=["polyhedral", "fine"])
parts = pytest.mark.parametrize("name", ALL_PARTS)


@parts
@params
def test_pieces_are_convex(name, fine):
    dec = decomposition(name, fine)
    assert dec.part == name
    assert len(dec.pieces) >= 1
    for piece in dec.pieces:
        poly = piece.polyhedron
        # Every vertex satisfies every one of the piece's own planes.
        assert plane_distances(poly.planes, poly.vertices).max() <= 1e-13
        assert_valid_polyhedron(poly, tol=1e-13, rel_volume=1e-8)
        assert piece.volume() == pytest.approx(hull_volume(poly.vertices), rel=1e-8)


@parts
@params
def test_pieces_lie_in_their_source_and_outside_every_hole(name, fine):
    part = any_part(name)
    dec = decomposition(name, fine)
    pos = {o.name: solid for o, solid in positives(part, fine)}
    for piece in dec.pieces:
        assert piece.source in pos
        v = piece.polyhedron.vertices
        assert plane_distances(pos[piece.source].planes, v).max() <= 1e-13
        for _, hole in negatives(part):
            # Some plane of the hole has every vertex of the piece on its outside.
            d = plane_distances(hole.planes, v)
            assert np.any(np.all(d >= -1e-13, axis=0)), f"a piece of {piece.source} enters a hole"


@parts
@params
def test_pieces_are_pairwise_disjoint(name, fine):
    part = any_part(name)
    dec = decomposition(name, fine)
    total = part.polyhedral_volume()
    for a, b in itertools.combinations(dec.pieces, 2):
        common = a.polyhedron.intersect(b.polyhedron)
        assert common.is_empty or common.volume() < 1e-15 * total


@parts
def test_polyhedral_pieces_sum_to_the_part_volume(name):
    part = any_part(name)
    dec = decomposition(name, False)
    assert dec.surface_error == 0.0
    assert dec.volume() == pytest.approx(part.polyhedral_volume(), rel=1e-9)
    assert sum(p.volume() for p in dec.pieces) == pytest.approx(part.polyhedral_volume(), rel=1e-9)


@parts
def test_fine_pieces_sum_to_the_fine_csg_volume(name):
    part = any_part(name)
    dec = decomposition(name, True)
    want = csg_volume([s for _, s in positives(part, True)], [s for _, s in negatives(part)])
    assert dec.volume() == pytest.approx(want, rel=1e-9)
    cylinders = [o.primitive for o in part.objects if not o.negative and isinstance(o.primitive, Cylinder)]
    assert dec.surface_error < CYLINDER_SAGITTA
    if cylinders:
        assert dec.surface_error > 0.0
        assert dec.surface_error == pytest.approx(max(c.fine_sagitta() for c in cylinders), rel=1e-12)
        # The fine model is nearer the true solid than the polyhedral model.
        assert decomposition(name, False).volume() < dec.volume()
    else:
        assert dec.surface_error == 0.0
        assert dec.volume() == pytest.approx(part.polyhedral_volume(), rel=1e-12)


@parts
@params
def test_no_piece_intrudes_into_a_hole(name, fine):
    part = any_part(name)
    dec = decomposition(name, fine)
    rng = np.random.default_rng(11)
    for o, hole in negatives(part):
        lo, hi = hole.bounds()
        pts = lo + (hi - lo) * rng.random((4000, 3))
        pts = pts[np.all(plane_distances(hole.planes, pts) < -MARGIN, axis=1)]
        # And points hugging the hole's walls and edges: 1e-6 of the way in
        # from every vertex and face centre (~10 nm here).
        c = hole.centroid()
        face_centres = np.array([hole.vertices[list(f)].mean(axis=0) for f in hole.faces])
        hug = np.vstack([hole.vertices, face_centres])
        hug = c + (1 - 1e-6) * (hug - c)
        pts = np.vstack([pts, hug])
        assert len(pts) > 500
        hits = piece_counts(dec, pts)
        assert hits.max() == 0, f"{int((hits > 0).sum())} points inside {o.name} lie in a piece"


@parts
@params
def test_every_point_of_the_solid_lies_in_exactly_one_piece(name, fine):
    part = any_part(name)
    dec = decomposition(name, fine)
    pts = samples(part, seed=zlib.crc32(name.encode()) + fine)
    pos = positives(part, fine)
    neg = negatives(part)
    in_pos = np.any([np.all(plane_distances(s.planes, pts) <= 0, axis=1) for _, s in pos], axis=0)
    in_neg = (np.any([np.all(plane_distances(s.planes, pts) <= 0, axis=1) for _, s in neg], axis=0)
              if neg else np.zeros(len(pts), bool))
    solid = in_pos & ~in_neg
    judged = ~near_any([s.planes for _, s in pos + neg], pts, MARGIN)
    counts = piece_counts(dec, pts)
    assert solid[judged].sum() > 1000  # the sample does reach the solid
    assert (~solid[judged]).sum() > 100
    np.testing.assert_array_equal(counts[judged & solid], 1)
    np.testing.assert_array_equal(counts[judged & ~solid], 0)
    # Monte Carlo volume agrees with the pieces' volume (a loose, independent check).
    lo, hi = part_box(part)
    mc = solid.mean() * np.prod(hi - lo)
    assert mc == pytest.approx(dec.volume(), rel=5 * math.sqrt(1.0 / solid.sum()) + 1e-3)


@parts
def test_fine_pieces_cover_the_true_solid_to_the_surface_error(name):
    """Points of the true solid (true cylinders) deeper than surface_error below
    a positive cylinder's surface, and outside every hole, are in a piece."""
    part = any_part(name)
    dec = decomposition(name, True)
    pts = samples(part, seed=5)
    core = np.zeros(len(pts), bool)
    for o in part.objects:
        if o.negative:
            continue
        local = o.frame.inverse().apply(pts)
        prim = o.primitive
        if isinstance(prim, Cylinder):
            r = np.hypot(local[:, 0], local[:, 1])
            core |= (r < prim.radius - dec.surface_error - MARGIN) & (np.abs(local[:, 2]) < prim.length / 2 - MARGIN)
        else:
            core |= np.all(np.abs(local) < prim.half - MARGIN, axis=1)
    neg = negatives(part)
    for _, s in neg:
        core &= np.any(plane_distances(s.planes, pts) > MARGIN, axis=1)
    assert core.sum() > 1000
    np.testing.assert_array_equal(piece_counts(dec, pts)[core], 1)
    # And nothing of a piece lies outside the true solid's positives.
    for piece in dec.pieces:
        o = part.object(piece.source)
        local = o.frame.inverse().apply(piece.polyhedron.vertices)
        if isinstance(o.primitive, Cylinder):
            assert np.hypot(local[:, 0], local[:, 1]).max() <= o.primitive.radius * (1 + 1e-12)


# --- hand values ------------------------------------------------------------------

MM = 1e-3


def octagon_hole_area(r, n=8):
    return n * r * r * math.tan(math.pi / n)


@pytest.mark.parametrize(
    "name, volume_mm3",
    [
        ("THROUGH", 20 * 20 * 10 - octagon_hole_area(4) * 10),
        ("THROUGH-LONG", 20 * 20 * 10 - octagon_hole_area(3, 12) * 10),
        ("BLIND", 20 * 20 * 10 - octagon_hole_area(4) * 6),
        ("CORNER", 20 * 20 * 10 - octagon_hole_area(4) / 4 * 10),
        ("TWO-BOXES", 20 * 20 * 10 + 12 * 8 * 10 - 4 * 8 * 7),
        ("EDGE-CASES", 20 * 20 * 10),
    ],
)
def test_hand_part_volumes(name, volume_mm3):
    part = any_part(name)
    assert part.polyhedral_volume() == pytest.approx(volume_mm3 * MM**3, rel=1e-12)
    assert decomposition(name, False).volume() == pytest.approx(volume_mm3 * MM**3, rel=1e-9)
    assert decomposition(name, True).volume() == pytest.approx(volume_mm3 * MM**3, rel=1e-9)


def test_crossing_holes_volume():
    # The two holes' common part is counted once: compare with an explicit
    # inclusion-exclusion of the three primitives' polyhedra.
    part = any_part("CROSSING")
    block, hz, hx = (part.object(n).polyhedron() for n in ("BLOCK", "HZ", "HX"))
    hz_in, hx_in = block.intersect(hz), block.intersect(hx)
    want = block.volume() - hz_in.volume() - hx_in.volume() + hz_in.intersect(hx_in).volume()
    assert hz_in.intersect(hx_in).volume() > 0
    assert decomposition("CROSSING", False).volume() == pytest.approx(want, rel=1e-9)


def test_piston_parts_piece_counts_are_sane():
    # A solid with no hole is one piece; the rod's rings split around their bores.
    assert len(decomposition("PISTON-PIN", False).pieces) == 1
    assert len(decomposition("PISTON-PIN", True).pieces) == 1
    rod = decomposition("ROD", False)
    assert {p.source for p in rod.pieces} == {"BAR", "SHAFT-END-CYL", "PIN-END-CYL"}
    assert sum(p.source == "BAR" for p in rod.pieces) == 1  # the bar meets no hole


def test_touching_and_swallowing_holes_leave_one_piece():
    for fine in FINE:
        dec = decomposition("EDGE-CASES", fine)
        assert len(dec.pieces) == 1 and dec.pieces[0].source == "BLOCK"
        np.testing.assert_allclose(dec.pieces[0].polyhedron.bounds(), [[-0.01, -0.01, -0.005], [0.01, 0.01, 0.005]],
                                   atol=1e-15)
