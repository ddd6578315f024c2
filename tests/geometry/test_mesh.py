"""Meshes and export: watertight exact meshes, GLB/OBJ/PLY/STL round trips,
true volumes (exact and estimated)."""

import json
import math
import struct

import manifold3d
import numpy as np
import pytest
import trimesh

from lama.errors import LamaUserError
from lama.geometry.glb import read_glb, write_glb
from lama.geometry.mesh import export_part, mesh_volume, part_manifold, part_mesh, polyhedron_manifold, true_volume
from lama.geometry.primitives import Cuboid, Cylinder
from lama.read.model import loads

from ._helpers import IN, hand_part, piston_model

PISTON_PARTS = ("ROD", "PISTON-PIN", "PISTON")


def part(name):
    return piston_model().part(name)


@pytest.mark.parametrize("name", PISTON_PARTS + ("CROSSING", "TWO-BOXES-HOLE", "CYL-SLOT"))
def test_part_mesh_is_watertight_and_exact(name):
    p = part(name) if name in PISTON_PARTS else hand_part(name)
    mesh = part_mesh(p)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.vertices.dtype == np.float64
    assert mesh_volume(mesh) > 0
    assert mesh_volume(mesh) == pytest.approx(p.polyhedral_volume(), rel=1e-9)
    assert mesh.volume == pytest.approx(p.polyhedral_volume(), rel=1e-9)  # trimesh agrees


def test_rod_mesh_bounds_are_the_polyhedral_model():
    b = part_mesh(part("ROD")).bounds / IN
    # The octagons have a flat facing the bar (local +x is the part's -z), so
    # their far flat is an apothem away.
    c8 = math.cos(math.pi / 8)
    np.testing.assert_allclose(b[0], [-0.1, -0.156 * c8 + 0, -0.444 - 0.134 * c8], atol=1e-12)
    np.testing.assert_allclose(b[1], [0.1, 0.156 * c8, 0.466 + 0.156 * c8], atol=1e-12)


def test_mesh_volume_of_a_unit_cube_and_its_sign():
    m = trimesh.creation.box((1.0, 2.0, 3.0))
    assert mesh_volume(m) == pytest.approx(6.0, rel=1e-14)
    flipped = trimesh.Trimesh(m.vertices, m.faces[:, ::-1], process=False)
    assert mesh_volume(flipped) == pytest.approx(-6.0, rel=1e-14)


def test_polyhedron_manifold():
    for prim in (Cuboid(1, 2, 3), Cylinder(0.5, 2.0, 7), Cylinder(0.5, 2.0, 8, True)):
        m = polyhedron_manifold(prim.polyhedron)
        assert m.volume() == pytest.approx(prim.polyhedral_volume(), rel=1e-12)


def test_part_without_positives_has_no_solid():
    # A part of holes alone has no material: refused where it is defined, at the PART.
    with pytest.raises(LamaUserError) as e:
        part_mesh(loads("(OBJECT (TYPE CYL-HOLE) (RADIUS 1) (LENGTH 1) (NAME H))\n(PART P H)", "p.lama").part("P"))
    assert e.value.span is not None and (e.value.span.file, e.value.span.line) == ("p.lama", 2)


# --- export -----------------------------------------------------------------------------


@pytest.mark.parametrize("name", PISTON_PARTS)
def test_export_glb_keeps_double_precision(name, tmp_path):
    p = part(name)
    path = tmp_path / f"{name}.glb"
    mesh = export_part(p, path)
    want = mesh_volume(part_mesh(p))
    v, f = read_glb(path)
    assert v.dtype == np.float64
    np.testing.assert_allclose(v, mesh.vertices, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(f, mesh.faces)
    got = mesh_volume(trimesh.Trimesh(v, f, process=False))
    assert got == pytest.approx(want, rel=1e-9)
    # Any glTF reader sees the float32 positions: still watertight, volume to 1e-6.
    tm = trimesh.load(str(path), force="mesh")
    assert tm.is_watertight
    assert tm.volume == pytest.approx(want, rel=1e-6)
    assert tm.volume != want  # float32 really did move it: the residual matters


@pytest.mark.parametrize("suffix, rel", [(".obj", 1e-9), (".ply", 1e-9), (".stl", 1e-6)])
@pytest.mark.parametrize("name", PISTON_PARTS)
def test_export_obj_ply_stl(name, suffix, rel, tmp_path):
    p = part(name)
    path = tmp_path / f"{name}{suffix}"
    mesh = export_part(p, path)
    assert path.stat().st_size > 0
    want = p.polyhedral_volume()
    tm = trimesh.load(str(path), force="mesh")
    assert tm.is_watertight
    assert tm.volume == pytest.approx(want, rel=rel)
    assert mesh_volume(tm) == pytest.approx(want, rel=rel)
    assert mesh_volume(mesh) == pytest.approx(want, rel=1e-9)


def test_export_obj_text_has_17_digits(tmp_path):
    path = tmp_path / "pin.obj"
    mesh = export_part(part("PISTON-PIN"), path)
    lines = path.read_text().splitlines()
    verts = np.array([[float(x) for x in l.split()[1:]] for l in lines if l.startswith("v ")])
    np.testing.assert_array_equal(verts, mesh.vertices)  # exact round trip of doubles
    faces = [l for l in lines if l.startswith("f ")]
    assert len(faces) == len(mesh.faces)


def test_export_scale(tmp_path):
    p = part("ROD")
    mesh = export_part(p, tmp_path / "rod.obj", scale=1 / IN)
    assert mesh_volume(mesh) == pytest.approx(p.polyhedral_volume() / IN**3, rel=1e-9)
    assert trimesh.load(str(tmp_path / "rod.obj"), force="mesh").bounds[1][2] == pytest.approx(
        0.466 + 0.156 * math.cos(math.pi / 8), rel=1e-12)


def test_export_suffix_is_case_insensitive(tmp_path):
    export_part(part("PISTON-PIN"), tmp_path / "PIN.GLB")
    v, f = read_glb(tmp_path / "PIN.GLB")
    assert len(f) > 0


@pytest.mark.parametrize("bad", ["rod.step", "rod.gltf", "rod", "rod.glb.txt"])
def test_export_unknown_suffix_raises(bad, tmp_path):
    with pytest.raises(LamaUserError) as e:
        export_part(part("ROD"), tmp_path / bad)
    assert ".glb" in str(e.value)
    assert not (tmp_path / bad).exists()


def test_export_to_an_unwritable_place_raises(tmp_path):
    with pytest.raises(LamaUserError):
        export_part(part("ROD"), tmp_path / "no" / "such" / "dir" / "rod.ply")


# --- GLB details -----------------------------------------------------------------------


def test_glb_layout(tmp_path):
    path = tmp_path / "t.glb"
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float) * (1 + 1e-10)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    write_glb(path, v, f, "T")
    data = path.read_bytes()
    magic, version, total = struct.unpack_from("<4sII", data, 0)
    assert (magic, version, total) == (b"glTF", 2, len(data))
    jlen, jtype = struct.unpack_from("<I4s", data, 12)
    assert jtype == b"JSON" and jlen % 4 == 0
    doc = json.loads(data[20:20 + jlen])
    assert doc["asset"]["version"] == "2.0"
    attrs = doc["meshes"][0]["primitives"][0]["attributes"]
    assert set(attrs) == {"POSITION", "_POSITION_LO"}
    pos = doc["accessors"][attrs["POSITION"]]
    assert pos["count"] == 4 and pos["type"] == "VEC3" and "min" in pos and "max" in pos
    blen, btype = struct.unpack_from("<I4s", data, 20 + jlen)
    assert btype == b"BIN\x00" and blen % 4 == 0
    rv, rf = read_glb(path)
    np.testing.assert_allclose(rv, v, rtol=0, atol=1e-16)
    np.testing.assert_array_equal(rf, f)
    # float32 alone would lose the 1e-10.
    assert np.abs(v.astype(np.float32).astype(float) - v).max() > 1e-11


def test_read_glb_without_residuals_reads_float32(tmp_path):
    mesh = part_mesh(part("PISTON-PIN"))
    path = tmp_path / "plain.glb"
    mesh.export(str(path), file_type="glb")
    v, f = read_glb(path)
    assert mesh_volume(trimesh.Trimesh(v, f, process=False)) == pytest.approx(mesh_volume(mesh), rel=1e-6)


def test_read_glb_rejects_other_files(tmp_path):
    path = tmp_path / "x.glb"
    path.write_bytes(b"solid nothing\nendsolid\n" + b"\0" * 16)
    with pytest.raises(LamaUserError):
        read_glb(path)


# --- true volumes ------------------------------------------------------------------------


def test_true_volume_of_the_rod_is_exact():
    vol, exact = true_volume(part("ROD"))
    assert exact is True
    want = (0.2 * 0.2 * 0.62 + math.pi * (0.156**2 - 0.089**2) * 0.114
            + math.pi * (0.134**2 - 0.081**2) * 0.16) * IN**3
    assert vol == pytest.approx(want, rel=1e-12)


def test_true_volume_of_the_pin_is_exact():
    vol, exact = true_volume(part("PISTON-PIN"))
    assert exact is True
    assert vol == pytest.approx(math.pi * 0.0805**2 * 0.55 * IN**3, rel=1e-12)


def piston_manifold(segments):
    """The piston from manifold3d's own primitives, true cylinders as
    ``segments``-gons (independent of LAMA's polygons and placement code)."""
    cyl = lambda h, r: manifold3d.Manifold.cylinder(h * IN, r * IN, -1.0, segments, True)  # noqa: E731
    body = cyl(0.6, 0.295)
    middle = manifold3d.Manifold.cube([0.2 * IN, 0.24 * IN, 0.5 * IN], True).translate([0, 0, -0.1 * IN])
    front = cyl(0.5, 0.1).translate([0, -0.12 * IN, -0.1 * IN])
    back = cyl(0.5, 0.1).translate([0, 0.12 * IN, -0.1 * IN])
    pin = cyl(0.7, 0.0812).rotate([0, 90, 0])
    return body - middle - front - back - pin


def test_true_volume_of_the_piston_is_estimated():
    vol, exact = true_volume(part("PISTON"))
    assert exact is False
    coarse, fine = piston_manifold(1024).volume(), piston_manifold(2048).volume()
    independent = (4 * fine - coarse) / 3  # polygon error ~ 1/n^2
    assert abs(fine - coarse) / fine > 1e-7  # the extrapolation does something
    assert vol == pytest.approx(independent, rel=1e-6)
    # And the true solid is larger than the polyhedral model (holes are
    # circumscribed, the body is inscribed; the body's loss dominates).
    assert vol > part("PISTON").polyhedral_volume()


def test_true_volume_when_a_cylinder_overlaps_a_box_only_as_a_true_cylinder():
    # The CYL's inscribed octagon clears the bar, its true circle does not.
    p = loads(
        """(OBJECT (TYPE RECT) (X 0.2) (Y 0.2) (Z 0.62) (NAME BAR))
        (OBJECT (TYPE CYL) (RADIUS 0.156) (LENGTH 0.114) (NAME C))
        (LINK C BAR (OFFSET 0 0 0.46) (ANGLES 0 PI/2 0))
        (PART P BAR C)"""
    ).part("P")
    assert p.polyhedral_volume() == pytest.approx(
        (0.2 * 0.2 * 0.62 + 2 * math.sqrt(2) * 0.156**2 * 0.114) * IN**3, rel=1e-12)
    vol, _ = true_volume(p)
    coarse = part_manifold(p, 1024).volume()
    fine = part_manifold(p, 2048).volume()
    assert vol == pytest.approx((4 * fine - coarse) / 3, rel=1e-6)
