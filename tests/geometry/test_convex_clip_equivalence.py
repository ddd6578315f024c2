"""The vectorised clip and intersect (lama.geometry.convex) against a reference
copy of the loop they replaced, kept here as it was: the same vertices (in the
same order), the same faces (the same cycles, from the same first vertex), the
same planes, EMPTY where it gave EMPTY and the solid itself where it gave that.

Solids: boxes, prisms over random convex polygons, coarse and fine cylinders
(up to a few hundred faces), boxes already clipped, all placed at random.
Planes: random ones, and the degenerate ones: through a vertex, through an
edge, along a face (both ways), within CLIP_EPS of a vertex, and cuts that
leave a sliver (a corner with less than PIECE_VOLUME_EPS), with and without the
sliver test.  Chains of clips check the faces a clip hands on to the next one;
faces that repeat a vertex check the loop clean-up.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, event, given, settings, strategies as st

from lama.geometry.convex import EMPTY, ConvexPolyhedron, prism
from lama.geometry.frame import Frame
from lama.geometry.primitives import Cuboid, Cylinder
from lama.tolerances import CLIP_EPS, PIECE_VOLUME_EPS

REL = 1e-12
SETTINGS = settings(max_examples=120)


# --- the reference: ConvexPolyhedron.clip and .intersect as they were ------------


def reference_volume(p: ConvexPolyhedron) -> float:
    if p.is_empty:
        return 0.0
    tri = np.array([(f[0], f[i], f[i + 1]) for f in p.faces for i in range(1, len(f) - 1)])
    v = p.vertices - p.vertices.mean(axis=0)
    a, b, c = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
    return float(np.einsum("ij,ij->", a, np.cross(b, c))) / 6.0


def _reference_dedupe_loop(loop: list[int]) -> list[int]:
    out: list[int] = []
    for i in loop:
        if not out or out[-1] != i:
            out.append(i)
    while len(out) > 1 and out[0] == out[-1]:
        out.pop()
    return out


def _reference_perpendicular(n: np.ndarray) -> np.ndarray:
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, a)
    return u / np.linalg.norm(u)


def reference_clip(p: ConvexPolyhedron, normal, offset: float, check_sliver: bool = True) -> ConvexPolyhedron:
    if p.is_empty:
        return p
    n = np.asarray(normal, dtype=float)
    v = p.vertices
    s = v @ n - offset
    if np.all(s <= CLIP_EPS):
        return p
    if np.all(s >= -CLIP_EPS):
        return EMPTY
    keep = s <= CLIP_EPS
    on = np.abs(s) <= CLIP_EPS
    new_vertices: list[np.ndarray] = []
    index: dict[tuple, int] = {}

    def vid(key: tuple, point: np.ndarray) -> int:
        if key not in index:
            index[key] = len(new_vertices)
            new_vertices.append(point)
        return index[key]

    new_faces: list[tuple[int, ...]] = []
    new_planes: list[np.ndarray] = []
    cap: list[int] = []
    for face, plane in zip(p.faces, p.planes):
        loop: list[int] = []
        m = len(face)
        for k in range(m):
            a, b = face[k], face[(k + 1) % m]
            if keep[a]:
                loop.append(vid(("v", a), v[a]))
                if on[a]:
                    cap.append(loop[-1])
            if (s[a] < -CLIP_EPS and s[b] > CLIP_EPS) or (s[a] > CLIP_EPS and s[b] < -CLIP_EPS):
                lo, hi = (a, b) if a < b else (b, a)
                t = s[lo] / (s[lo] - s[hi])
                point = v[lo] + t * (v[hi] - v[lo])
                loop.append(vid(("e", lo, hi), point))
                cap.append(loop[-1])
        loop = _reference_dedupe_loop(loop)
        if len(loop) >= 3:
            new_faces.append(tuple(loop))
            new_planes.append(plane)
    cap_ids = sorted(set(cap))
    if len(cap_ids) >= 3:
        pts = np.array([new_vertices[i] for i in cap_ids])
        centre = pts.mean(axis=0)
        u = _reference_perpendicular(n)
        w = np.cross(n, u)
        ang = np.arctan2((pts - centre) @ w, (pts - centre) @ u)
        order = [cap_ids[i] for i in np.argsort(ang)]
        new_faces.append(tuple(order))
        new_planes.append(np.array([n[0], n[1], n[2], offset]))
    if len(new_faces) < 4:
        return EMPTY
    used = sorted({i for f in new_faces for i in f})
    remap = {old: k for k, old in enumerate(used)}
    verts = np.array([new_vertices[i] for i in used])
    faces = tuple(tuple(remap[i] for i in f) for f in new_faces)
    result = ConvexPolyhedron(verts, faces, np.array(new_planes))
    if check_sliver and reference_volume(result) <= PIECE_VOLUME_EPS:
        return EMPTY
    return result


def _reference_bounds_overlap(a: ConvexPolyhedron, b: ConvexPolyhedron) -> bool:
    ba, bb = a.bounds(), b.bounds()
    return bool(np.all(ba[0] < bb[1] - CLIP_EPS) and np.all(bb[0] < ba[1] - CLIP_EPS))


def reference_intersect(a: ConvexPolyhedron, b: ConvexPolyhedron) -> ConvexPolyhedron:
    if a.is_empty or b.is_empty or not _reference_bounds_overlap(a, b):
        return EMPTY
    p, q = (a, b) if len(a.vertices) <= len(b.vertices) else (b, a)
    normals, offsets = q.planes[:, :3], q.planes[:, 3]
    result = p
    while True:
        s = result.vertices @ normals.T - offsets
        if np.any(s.min(axis=0) >= -CLIP_EPS):
            return EMPTY
        worst = s.max(axis=0)
        k = int(np.argmax(worst))
        if worst[k] <= CLIP_EPS:
            return EMPTY if reference_volume(result) <= PIECE_VOLUME_EPS else result
        result = reference_clip(result, normals[k], float(offsets[k]), check_sliver=False)
        if result.is_empty:
            return EMPTY


# --- comparison ------------------------------------------------------------------------


def assert_same(got: ConvexPolyhedron, want: ConvexPolyhedron, *inputs: ConvexPolyhedron) -> None:
    """Same solid, same topology, same numbers to 1e-12 of the solid's size; the
    same object where the reference handed back one of its inputs."""
    for p in inputs:
        assert (got is p) == (want is p)
    assert got.is_empty == want.is_empty
    if want.is_empty:
        assert got is EMPTY
        return
    assert got.faces == want.faces
    assert got.vertices.shape == want.vertices.shape
    assert got.planes.shape == want.planes.shape
    tol = REL * max(1.0, float(np.abs(want.vertices).max()))
    np.testing.assert_allclose(got.vertices, want.vertices, rtol=REL, atol=tol)
    np.testing.assert_allclose(got.planes[:, :3], want.planes[:, :3], rtol=REL, atol=REL)
    np.testing.assert_allclose(got.planes[:, 3], want.planes[:, 3], rtol=REL, atol=tol)
    assert got.volume() == pytest.approx(reference_volume(want), rel=1e-9, abs=1e-30)


def outcome(result: ConvexPolyhedron, *inputs: ConvexPolyhedron) -> str:
    if result.is_empty:
        return "EMPTY"
    return "an input, whole" if any(result is p for p in inputs) else "a new solid"


# --- solids and planes -------------------------------------------------------------------

sizes = st.floats(0.01, 0.5)
angles = st.floats(-math.pi, math.pi)


@st.composite
def placements(draw) -> Frame:
    offset = draw(st.tuples(*[st.floats(-0.2, 0.2)] * 3))
    return Frame.from_offset_angles(offset, draw(st.tuples(angles, angles, angles)))


@st.composite
def unit_normals(draw) -> np.ndarray:
    if draw(st.integers(0, 9)) == 0:  # now and then along an axis
        n = np.zeros(3)
        n[draw(st.integers(0, 2))] = draw(st.sampled_from([1.0, -1.0]))
        return n
    polar, azimuth = draw(st.floats(0.0, math.pi)), draw(angles)
    return np.array([math.sin(polar) * math.cos(azimuth), math.sin(polar) * math.sin(azimuth), math.cos(polar)])


@st.composite
def convex_polygons(draw) -> np.ndarray:
    """A convex counter-clockwise polygon: points on a circle at sorted angles."""
    k = draw(st.integers(3, 12))
    gaps = np.array(draw(st.lists(st.floats(0.2, 1.0), min_size=k, max_size=k)))
    ang = draw(angles) + np.cumsum(gaps) * (2.0 * math.pi / gaps.sum())
    r = draw(st.floats(0.01, 0.3))
    return r * np.column_stack([np.cos(ang), np.sin(ang)])


@st.composite
def solids(draw, max_sides: int = 300, fine_radius: float = 0.02) -> ConvexPolyhedron:
    """A solid at random; cylinders of up to ``max_sides`` sides, fine ones (within
    1 um of the circle, as collision pieces are) of up to ``fine_radius``."""
    kind = draw(st.sampled_from(["box", "prism", "cylinder", "fine cylinder", "clipped box"]))
    if kind == "box":
        solid = Cuboid(draw(sizes), draw(sizes), draw(sizes)).polyhedron
    elif kind == "prism":
        z0 = draw(st.floats(-0.2, 0.0))
        solid = prism(draw(convex_polygons()), z0, z0 + draw(sizes))
    elif kind == "cylinder":
        solid = Cylinder(draw(st.floats(0.005, 0.3)), draw(sizes), draw(st.integers(3, max_sides))).polyhedron
    elif kind == "fine cylinder":
        solid = Cylinder(draw(st.floats(0.001, fine_radius)), draw(st.floats(0.005, 0.1))).fine_polyhedron()
    else:
        solid = Cuboid(draw(sizes), draw(sizes), draw(sizes)).polyhedron
        for _ in range(draw(st.integers(1, 4))):
            n = draw(unit_normals())
            h = solid.vertices @ n
            cut = solid.clip(n, float(h.min() + draw(st.floats(0.3, 0.9)) * (h.max() - h.min())))
            if not cut.is_empty:
                solid = cut
    return solid.transformed(draw(placements()))


@st.composite
def planes_for(draw, solid: ConvexPolyhedron) -> tuple[np.ndarray, float]:
    """A plane (unit normal, offset) for ``solid``, general or degenerate."""
    v = solid.vertices
    mode = draw(st.sampled_from(["random", "vertex", "near vertex", "edge", "face", "sliver", "shave"]))
    event(f"plane: {mode}")
    if mode == "face":  # along a face: the solid stays whole, or nothing is left
        f = draw(st.integers(0, len(solid.faces) - 1))
        sign = draw(st.sampled_from([1.0, -1.0]))
        return sign * solid.planes[f, :3], float(sign * solid.planes[f, 3])
    if mode == "edge":  # through an edge, at any angle about it
        face = solid.faces[draw(st.integers(0, len(solid.faces) - 1))]
        k = draw(st.integers(0, len(face) - 1))
        a, b = v[face[k]], v[face[(k + 1) % len(face)]]
        n = np.cross(b - a, draw(unit_normals()))
        assume(np.linalg.norm(n) > 1e-3 * np.linalg.norm(b - a))
        n /= np.linalg.norm(n)
        return n, float(n @ a)
    n = draw(unit_normals())
    h = v @ n
    if mode == "vertex":
        return n, float(h[draw(st.integers(0, len(v) - 1))])
    if mode == "near vertex":  # inside and just outside the CLIP_EPS band
        e = draw(st.sampled_from([-2.0, -1.0, -0.5, 0.5, 1.0, 2.0])) * CLIP_EPS
        return n, float(h[draw(st.integers(0, len(v) - 1))] + e)
    if mode == "sliver":  # keeps a corner of about delta**3: on either side of PIECE_VOLUME_EPS
        return n, float(h.min() + 10.0 ** draw(st.floats(-8.0, -5.5)))
    if mode == "shave":  # cuts a tiny corner off
        return n, float(h.max() - 10.0 ** draw(st.floats(-8.0, -5.5)))
    return n, float(h.min() + draw(st.floats(-0.2, 1.2)) * (h.max() - h.min()))


# --- clip ----------------------------------------------------------------------------------


@SETTINGS
@given(st.data())
def test_clip_matches_the_reference(data):
    """With the sliver test and without it."""
    solid = data.draw(solids())
    n, offset = data.draw(planes_for(solid))
    want, unchecked = reference_clip(solid, n, offset), reference_clip(solid, n, offset, check_sliver=False)
    event(f"clip: {outcome(want, solid)}" + (", a sliver" if want.is_empty and not unchecked.is_empty else ""))
    assert_same(solid.clip(n, offset), want, solid)
    assert_same(solid.clip(n, offset, check_sliver=False), unchecked, solid)


@settings(max_examples=60)
@given(st.data())
def test_clip_chains_match_the_reference(data):
    """Each clip's result is clipped again (and moved now and then): what a clip
    hands on to the next one gives the same answers as the faces themselves."""
    got = want = data.draw(solids())
    for _ in range(data.draw(st.integers(2, 6))):
        n, offset = data.draw(planes_for(want))
        got_next, want_next = got.clip(n, offset, False), reference_clip(want, n, offset, False)
        assert_same(got_next, want_next)
        assert (got_next is got) == (want_next is want)
        if want_next.is_empty:
            return
        got, want = got_next, want_next
        if data.draw(st.booleans()):
            frame = data.draw(placements())
            got, want = got.transformed(frame), want.transformed(frame)
    assert_same(got, want)


def test_the_degenerate_planes_of_a_cube():
    """The cases by hand: a plane through four vertices (no edge crossed), along
    a face, touching an edge or a vertex, within CLIP_EPS of a vertex, and a
    sliver."""
    cube = Cuboid(1.0, 1.0, 1.0).polyhedron.transformed(Frame.translation_only((0.5, 0.5, 0.5)))
    r2, r3 = 1.0 / math.sqrt(2.0), 1.0 / math.sqrt(3.0)
    cases = [
        ((r2, r2, 0.0), r2, "cut"),  # x + y <= 1: through four vertices
        ((1.0, 0.0, 0.0), 1.0, "whole"),  # along the x = 1 face
        ((-1.0, 0.0, 0.0), -1.0, "empty"),  # beyond it
        ((r2, r2, 0.0), 2.0 * r2, "whole"),  # touches the edge x = y = 1
        ((r3, r3, r3), 0.0, "empty"),  # touches the vertex at the origin from beyond
        ((r3, r3, r3), 3.0 * r3 - 0.5 * CLIP_EPS, "whole"),  # within CLIP_EPS of (1, 1, 1)
        ((r3, r3, r3), 3.0 * r3 - 2.0 * CLIP_EPS, "cut"),  # just beyond the band
        ((r3, r3, r3), 1e-8, "sliver"),  # a corner of about 1e-24
        ((r3, r3, r3), 1.5 * r3, "cut"),  # the hexagon
    ]
    for n, offset, expect in cases:
        got, want = cube.clip(n, offset), reference_clip(cube, n, offset)
        assert_same(got, want, cube)
        assert expect != "whole" or got is cube
        assert expect not in ("empty", "sliver") or got is EMPTY
        assert expect != "cut" or (not got.is_empty and got is not cube)
        if expect == "sliver":
            kept = cube.clip(n, offset, check_sliver=False)
            assert_same(kept, reference_clip(cube, n, offset, check_sliver=False))
            assert 0.0 < kept.volume() <= PIECE_VOLUME_EPS


def _repeating(solid: ConvexPolyhedron, face: int, at: int, wrap: bool) -> ConvexPolyhedron:
    """``solid`` with one face naming a vertex twice: next to itself, or as its
    loop's last and first."""
    f = list(solid.faces[face])
    f = f + [f[0]] if wrap else f[: at + 1] + [f[at]] + f[at + 1 :]
    faces = solid.faces[:face] + (tuple(f),) + solid.faces[face + 1 :]
    return ConvexPolyhedron(solid.vertices, faces, solid.planes)


@settings(max_examples=60)
@given(st.data())
def test_faces_that_repeat_a_vertex_match_the_reference(data):
    base = data.draw(solids())
    face = data.draw(st.integers(0, len(base.faces) - 1))
    solid = _repeating(base, face, data.draw(st.integers(0, len(base.faces[face]) - 1)), data.draw(st.booleans()))
    n, offset = data.draw(planes_for(solid))
    assert_same(solid.clip(n, offset), reference_clip(solid, n, offset), solid)


# --- intersect -----------------------------------------------------------------------------


@settings(max_examples=90)
@given(st.data())
def test_intersect_matches_the_reference(data):
    a = data.draw(solids(max_sides=64, fine_radius=0.002))  # up to 104 sides
    b = data.draw(solids(max_sides=64, fine_radius=0.002))
    # Mostly overlapping: b moved near a's centre.
    shift = a.vertices.mean(axis=0) - b.vertices.mean(axis=0)
    shift += np.array(data.draw(st.tuples(*[st.floats(-1.0, 1.0)] * 3))) * (a.bounds()[1] - a.bounds()[0]) / 2
    b = b.transformed(Frame.translation_only(shift))
    want = reference_intersect(a, b)
    event(f"intersect: {outcome(want, a, b)}")
    assert_same(a.intersect(b), want, a, b)


@settings(max_examples=40)
@given(st.data())
def test_touching_and_equal_solids_match_the_reference(data):
    """A solid with itself, and with a copy moved along one of its face
    normals by less than, exactly or more than its depth along it."""
    a = data.draw(solids(max_sides=64, fine_radius=0.002))
    assert_same(a.intersect(a), reference_intersect(a, a), a)
    f = data.draw(st.integers(0, len(a.faces) - 1))
    n = a.planes[f, :3]
    h = a.vertices @ n
    shift = (h.max() - h.min()) * data.draw(st.sampled_from([0.5, 1.0, 1.5]))
    b = a.transformed(Frame.translation_only(shift * n))
    assert_same(a.intersect(b), reference_intersect(a, b), a, b)
    assert_same(b.intersect(a), reference_intersect(b, a), a, b)
