"""Primitives: volumes, polygons, planes, named features, invalid sizes."""

import math

import numpy as np
import pytest

from lama.geometry.frame import Frame
from lama.geometry.primitives import Center, Cuboid, CurvedSide, Cylinder, Face
from lama.tolerances import CYLINDER_SAGITTA

from ._helpers import assert_valid_polyhedron, hull_volume

SIDES = [3, 4, 5, 6, 7, 8, 12, 16, 33]


# --- volumes -------------------------------------------------------------------


def test_cuboid_volumes():
    c = Cuboid(0.2, 0.3, 0.5)
    assert c.true_volume() == pytest.approx(0.03, rel=1e-15)
    assert c.polyhedral_volume() == pytest.approx(0.03, rel=1e-15)
    assert c.polyhedron.volume() == pytest.approx(0.03, rel=1e-14)
    assert hull_volume(c.polyhedron.vertices) == pytest.approx(0.03, rel=1e-12)
    assert c.type_name == "RECT" and Cuboid(1, 1, 1, True).type_name == "RECT-HOLE"
    np.testing.assert_allclose(c.half, [0.1, 0.15, 0.25])
    np.testing.assert_allclose(c.true_bounds(), [[-0.1, -0.15, -0.25], [0.1, 0.15, 0.25]])
    np.testing.assert_allclose(c.polyhedron.bounds(), c.true_bounds())
    assert c.fine_polyhedron() is c.polyhedron


@pytest.mark.parametrize("n", SIDES)
def test_cyl_is_an_inscribed_ngon(n):
    r, length = 0.156, 0.114
    c = Cylinder(r, length, n)
    area = 0.5 * n * r * r * math.sin(2 * math.pi / n)
    assert c.polyhedral_volume() == pytest.approx(area * length, rel=1e-14)
    assert c.polyhedron.volume() == pytest.approx(area * length, rel=1e-12)
    assert hull_volume(c.polyhedron.vertices) == pytest.approx(area * length, rel=1e-10)
    assert c.true_volume() == pytest.approx(math.pi * r * r * length, rel=1e-15)
    assert c.polyhedral_volume() < c.true_volume()
    poly = c.polygon()
    assert poly.shape == (n, 2)
    np.testing.assert_allclose(np.hypot(poly[:, 0], poly[:, 1]), r, rtol=1e-14)
    assert c.polygon_radius == r
    # Side planes: apothem r cos(pi/n).
    sides = c.polyhedron.planes[2:]
    np.testing.assert_allclose(sides[:, 3], r * math.cos(math.pi / n), rtol=1e-12)


@pytest.mark.parametrize("n", SIDES)
def test_cyl_hole_is_a_circumscribed_ngon_with_apothem_radius(n):
    r, length = 0.081, 0.16
    h = Cylinder(r, length, n, negative=True)
    area = n * r * r * math.tan(math.pi / n)
    assert h.polyhedral_volume() == pytest.approx(area * length, rel=1e-14)
    assert h.polyhedron.volume() == pytest.approx(area * length, rel=1e-12)
    assert h.true_volume() == pytest.approx(math.pi * r * r * length, rel=1e-15)
    assert h.polyhedral_volume() > h.true_volume()
    poly = h.polygon()
    np.testing.assert_allclose(np.hypot(poly[:, 0], poly[:, 1]), r / math.cos(math.pi / n), rtol=1e-14)
    sides = h.polyhedron.planes[2:]
    np.testing.assert_allclose(sides[:, 3], r, rtol=1e-12)  # every flat touches the circle
    assert h.type_name == "CYL-HOLE"
    assert h.fine_polyhedron() is h.polyhedron
    assert h.fine_sagitta() == 0.0


@pytest.mark.parametrize("negative", [False, True])
@pytest.mark.parametrize("n", SIDES)
def test_ngon_has_a_flat_facing_plus_x(n, negative):
    c = Cylinder(1.0, 2.0, n, negative)
    poly = c.polygon()
    ang = np.arctan2(poly[:, 1], poly[:, 0])
    want = (2 * np.arange(n) + 1) * math.pi / n
    np.testing.assert_allclose(np.mod(ang, 2 * math.pi), np.mod(want, 2 * math.pi), atol=1e-12)
    # The first edge is vertical at x = apothem: a flat facing +x.
    apothem = 1.0 if negative else math.cos(math.pi / n)
    sides = c.polyhedron.planes[2:]
    hits = [p for p in sides if np.allclose(p[:3], [1, 0, 0], atol=1e-12)]
    assert len(hits) == 1
    assert hits[0][3] == pytest.approx(apothem, rel=1e-12)
    assert poly[:, 0].max() == pytest.approx(apothem, rel=1e-12)
    # Counter-clockwise.
    x, y = poly[:, 0], poly[:, 1]
    assert 0.5 * (x @ np.roll(y, -1) - y @ np.roll(x, -1)) > 0


@pytest.mark.parametrize(
    "prim",
    [Cuboid(1, 2, 3), Cuboid(0.2, 0.2, 0.62, True), Cylinder(0.156, 0.114), Cylinder(0.081, 0.16, 8, True),
     Cylinder(2.0, 0.5, 5), Cylinder(1.0, 1.0, 64, True)],
    ids=lambda p: f"{p.type_name}",
)
def test_polyhedron_planes_contain_their_faces(prim):
    poly = prim.polyhedron
    assert_valid_polyhedron(poly, tol=1e-14)
    np.testing.assert_allclose(poly.centroid(), 0.0, atol=1e-14)
    assert poly.contains([0.0, 0.0, 0.0]).all()


def test_fine_polygon_meets_the_sagitta_with_fewest_sides():
    c = Cylinder(0.295 * 0.0254, 0.6 * 0.0254)
    n = c.sides_for_sagitta(CYLINDER_SAGITTA)
    assert n % 8 == 0
    sag = lambda k: c.radius * (1 - math.cos(math.pi / k))  # noqa: E731
    assert sag(n) <= CYLINDER_SAGITTA < sag(n - 8)
    assert c.fine_sagitta() == pytest.approx(sag(n), rel=1e-12)
    fine = c.fine_polyhedron()
    assert len(fine.faces) == n + 2
    # Every side plane lies within the sagitta of the true circle, inside it.
    d = fine.planes[2:, 3]
    assert np.all(d <= c.radius) and np.all(c.radius - d <= CYLINDER_SAGITTA)
    assert fine.volume() == pytest.approx(0.5 * n * c.radius**2 * math.sin(2 * math.pi / n) * c.length, rel=1e-12)
    assert Cylinder(1.0, 1.0, 8).sides_for_sagitta(1.0) == 8


# --- features ------------------------------------------------------------------

FACE_NORMALS = {
    "TOP": (0, 0, 1), "BOTTOM": (0, 0, -1), "RIGHT": (1, 0, 0),
    "LEFT": (-1, 0, 0), "BACK": (0, 1, 0), "FRONT": (0, -1, 0),
}


@pytest.mark.parametrize("name", list(FACE_NORMALS))
def test_cuboid_faces(name):
    c = Cuboid(1.0, 2.0, 3.0)
    f = c.feature(name)
    assert isinstance(f, Face) and f.name == name and f.kind == "FACE"
    n = np.array(FACE_NORMALS[name], dtype=float)
    np.testing.assert_allclose(f.normal, n, atol=1e-15)
    np.testing.assert_allclose(f.frame.axis(2), n, atol=1e-15)
    np.testing.assert_allclose(f.center, n * c.half, atol=1e-15)
    r = f.frame.rotation
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0)
    hu, hv = f.half_extent
    assert f.radius == 0.0
    # The face's rectangle is exactly the box's face: its corners are box corners
    # and they lie in the plane of the outward normal.
    corners = f.frame.apply(np.array([[-hu, -hv, 0], [hu, -hv, 0], [hu, hv, 0], [-hu, hv, 0]]))
    np.testing.assert_allclose(np.abs(corners), np.broadcast_to(c.half, (4, 3)), atol=1e-15)
    np.testing.assert_allclose(corners @ n, c.half @ np.abs(n), atol=1e-15)
    assert hu * hv * 4 == pytest.approx(np.prod(c.half[n == 0]) * 4)
    # Outward: the centre of the solid is behind the face.
    assert (np.zeros(3) - f.center) @ f.normal < 0


def test_cuboid_face_half_extents_by_hand():
    c = Cuboid(1.0, 2.0, 3.0)
    assert c.feature("TOP").half_extent == pytest.approx((0.5, 1.0))
    assert c.feature("BOTTOM").half_extent == pytest.approx((0.5, 1.0))
    assert c.feature("RIGHT").half_extent == pytest.approx((1.5, 1.0))
    assert c.feature("LEFT").half_extent == pytest.approx((1.5, 1.0))
    assert c.feature("FRONT").half_extent == pytest.approx((0.5, 1.5))
    assert c.feature("BACK").half_extent == pytest.approx((0.5, 1.5))


def test_cylinder_features():
    c = Cylinder(0.3, 2.0, 8)
    top, bottom, side, centre = (c.feature(n) for n in ("TOP", "BOTTOM", "SIDE", "CENTER"))
    assert isinstance(top, Face) and isinstance(bottom, Face)
    np.testing.assert_allclose(top.normal, [0, 0, 1])
    np.testing.assert_allclose(top.center, [0, 0, 1.0])
    np.testing.assert_allclose(bottom.normal, [0, 0, -1], atol=1e-15)
    np.testing.assert_allclose(bottom.center, [0, 0, -1.0])
    assert top.radius == 0.3 and bottom.radius == 0.3
    assert np.linalg.det(bottom.frame.rotation) == pytest.approx(1.0)
    assert isinstance(side, CurvedSide) and side.kind == "SIDE"
    assert side.radius == 0.3 and side.half_length == 1.0
    np.testing.assert_allclose(side.axis, [0, 0, 1])
    assert side.frame == Frame.identity()
    assert isinstance(centre, Center) and centre.frame == Frame.identity() and centre.kind == "CENTER"
    assert c.feature("LEFT") is None and c.feature("FRONT") is None and c.feature("NOPE") is None
    assert c.face_names() == ("TOP", "BOTTOM", "SIDE")
    assert set(c.feature_names()) == {"TOP", "BOTTOM", "SIDE", "CENTER"}
    np.testing.assert_allclose(c.true_bounds(), [[-0.3, -0.3, -1.0], [0.3, 0.3, 1.0]])


def test_cuboid_feature_names_and_unknowns():
    c = Cuboid(1, 1, 1)
    assert set(c.feature_names()) == set(FACE_NORMALS) | {"CENTER"}
    assert c.feature("SIDE") is None and c.feature("top") is None
    assert isinstance(c.feature("CENTER"), Center)


def test_features_transform_with_a_frame():
    c = Cylinder(0.3, 2.0)
    frame = Frame.from_offset_angles((1, 2, 3), (0, math.pi / 2, 0))
    top = c.feature("TOP").transformed(frame)
    np.testing.assert_allclose(top.normal, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(top.center, [2, 2, 3], atol=1e-15)
    side = c.feature("SIDE").transformed(frame)
    np.testing.assert_allclose(side.axis, [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(side.frame.translation, [1, 2, 3])
    assert side.radius == 0.3 and side.half_length == 1.0
    ctr = c.feature("CENTER").transformed(frame)
    assert ctr.frame == frame


# --- invalid sizes -------------------------------------------------------------------


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_invalid_cuboid_sizes_raise(bad):
    for args in ((bad, 1, 1), (1, bad, 1), (1, 1, bad)):
        with pytest.raises(ValueError):
            Cuboid(*args)


@pytest.mark.parametrize("bad", [0.0, -0.5, math.nan, math.inf])
def test_invalid_cylinder_sizes_raise(bad):
    with pytest.raises(ValueError):
        Cylinder(bad, 1.0)
    with pytest.raises(ValueError):
        Cylinder(1.0, bad)


@pytest.mark.parametrize("sides", [2, 0, -8, 8.0, 3.5])
def test_invalid_cylinder_sides_raise(sides):
    with pytest.raises(ValueError):
        Cylinder(1.0, 1.0, sides)


def test_primitives_are_frozen():
    c = Cuboid(1, 1, 1)
    with pytest.raises(AttributeError):
        c.x = 2
    y = Cylinder(1, 1)
    with pytest.raises(AttributeError):
        y.radius = 2
