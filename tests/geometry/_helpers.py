"""Shared helpers for the geometry tests: independent checks (scipy), sampling,
the bundled piston model and hand-made parts."""

from __future__ import annotations

import functools

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection

from lama.cli import example_path
from lama.read.model import load, loads
from lama.units import INCH as IN


@functools.lru_cache(maxsize=None)
def piston_model():
    return load(example_path("piston", "parts.lama"))


@functools.lru_cache(maxsize=None)
def model_of(text: str):
    return loads(text)


def hull_volume(points) -> float:
    """Volume of the convex hull of ``points`` (scipy / qhull)."""
    return float(ConvexHull(np.asarray(points, dtype=float)).volume)


def chebyshev(planes) -> tuple[np.ndarray, float]:
    """Centre and radius of the largest ball inside ``n.x <= d`` for every plane
    (a negative radius when the planes have no common point)."""
    planes = np.asarray(planes, dtype=float)
    n, d = planes[:, :3], planes[:, 3]
    norms = np.linalg.norm(n, axis=1)
    a = np.column_stack([n, norms])
    c = np.array([0.0, 0.0, 0.0, -1.0])
    res = linprog(c, A_ub=a, b_ub=d, bounds=[(None, None)] * 4, method="highs")
    assert res.status == 0, res.message
    return res.x[:3], float(res.x[3])


def halfspace_volume(planes, empty_radius: float = 1e-9) -> float:
    """Volume of the solid ``n.x <= d`` over all planes, computed by qhull's
    half-space intersection (independent of lama.geometry.convex); 0 when the
    largest inscribed ball is smaller than ``empty_radius``."""
    planes = np.asarray(planes, dtype=float)
    centre, radius = chebyshev(planes)
    if radius < empty_radius:
        return 0.0
    hs = np.column_stack([planes[:, :3], -planes[:, 3]])
    pts = HalfspaceIntersection(hs, centre).intersections
    return hull_volume(pts)


def plane_distances(planes, points) -> np.ndarray:
    """(n_points, n_planes) signed distances, positive outside."""
    planes = np.asarray(planes, dtype=float)
    p = np.atleast_2d(points)
    return p @ planes[:, :3].T - planes[:, 3]


def inside(planes, points, margin: float = 0.0) -> np.ndarray:
    """Points at least ``margin`` inside every plane."""
    return np.all(plane_distances(planes, points) < -margin, axis=1)


def near_any(planes_list, points, margin: float) -> np.ndarray:
    """Points within ``margin`` of any plane of any of the solids given."""
    near = np.zeros(len(points), dtype=bool)
    for planes in planes_list:
        if len(planes):
            near |= np.any(np.abs(plane_distances(planes, points)) < margin, axis=1)
    return near


def assert_valid_polyhedron(poly, tol: float = 1e-12, rel_volume: float = 1e-9) -> None:
    """Convex, closed, consistent: faces on their planes, planes outward and
    unit, every vertex inside every plane, outward counter-clockwise loops and
    a volume equal to the convex hull's."""
    assert not poly.is_empty
    v, planes = poly.vertices, poly.planes
    assert len(poly.faces) == len(planes)
    scale = max(1.0, float(np.abs(v).max()))
    np.testing.assert_allclose(np.linalg.norm(planes[:, :3], axis=1), 1.0, atol=1e-12)
    dist = plane_distances(planes, v)
    assert dist.max() <= tol * scale, f"a vertex lies {dist.max()} outside a plane"
    for face, plane in zip(poly.faces, planes):
        assert len(face) >= 3
        assert len(set(face)) == len(face)
        pts = v[list(face)]
        np.testing.assert_allclose(pts @ plane[:3] - plane[3], 0.0, atol=tol * scale)
        # Newell's normal: counter-clockwise seen from outside.
        newell = np.zeros(3)
        for i in range(len(face)):
            a, b = pts[i], pts[(i + 1) % len(face)]
            newell += np.cross(a, b)
        assert newell @ plane[:3] > 0, "a face loop is not counter-clockwise from outside"
    vol = poly.volume()
    assert vol > 0
    assert abs(vol - hull_volume(v)) <= rel_volume * vol


def sample_box(rng, lo, hi, n: int) -> np.ndarray:
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    return lo + (hi - lo) * rng.random((n, 3))


# --- hand-made parts (millimetres) -------------------------------------------

BLOCK = "(UNITS MM)\n(OBJECT (TYPE RECT) (X 20) (Y 20) (Z 10) (NAME BLOCK))\n"

HAND_PARTS = {
    # A through hole whose ends lie exactly in the block's faces.
    "THROUGH": BLOCK + """
(OBJECT (TYPE CYL-HOLE) (RADIUS 4) (LENGTH 10) (NAME H))
(LINK H BLOCK)
(PART THROUGH BLOCK H)
""",
    # A through hole longer than the block, off centre, with 12 sides.
    "THROUGH-LONG": BLOCK + """
(OBJECT (TYPE CYL-HOLE) (RADIUS 3) (LENGTH 16) (SIDES 12) (NAME H))
(LINK H BLOCK (OFFSET 2 -3 0))
(PART THROUGH-LONG BLOCK H)
""",
    # A blind hole 6 mm deep from the top face.
    "BLIND": BLOCK + """
(OBJECT (TYPE CYL-HOLE) (RADIUS 4) (LENGTH 6) (NAME H))
(LINK H BLOCK (OFFSET 0 0 2))
(PART BLIND BLOCK H)
""",
    # A hole that only cuts a corner of the block: its axis on the block's edge.
    "CORNER": BLOCK + """
(OBJECT (TYPE CYL-HOLE) (RADIUS 4) (LENGTH 14) (NAME H))
(LINK H BLOCK (OFFSET 10 10 0))
(PART CORNER BLOCK H)
""",
    # A tilted hole cutting a corner, its axis inside the block.
    "CORNER-OFF": BLOCK + """
(OBJECT (TYPE CYL-HOLE) (RADIUS 4) (LENGTH 14) (NAME H))
(LINK H BLOCK (OFFSET 8.5 9 0) (ANGLES 0.1 0 0.2))
(PART CORNER-OFF BLOCK H)
""",
    # Two holes crossing inside the block: one along z, one along x.
    "CROSSING": BLOCK + """
(OBJECT (TYPE CYL-HOLE) (RADIUS 4) (LENGTH 12) (NAME HZ))
(OBJECT (TYPE CYL-HOLE) (RADIUS 3) (LENGTH 24) (NAME HX))
(LINK HZ BLOCK)
(LINK HX BLOCK (ANGLES 0 PI/2 0) (OFFSET 0 1 0))
(PART CROSSING BLOCK HZ HX)
""",
    # Two overlapping positive boxes.
    "TWO-BOXES": BLOCK + """
(OBJECT (TYPE RECT) (X 12) (Y 8) (Z 10) (NAME EXTRA))
(LINK EXTRA BLOCK (OFFSET 12 4 3))
(PART TWO-BOXES BLOCK EXTRA)
""",
    # Two overlapping boxes with a slanted hole through the overlap.
    "TWO-BOXES-HOLE": BLOCK + """
(OBJECT (TYPE RECT) (X 12) (Y 8) (Z 10) (NAME EXTRA))
(OBJECT (TYPE CYL-HOLE) (RADIUS 2.5) (LENGTH 30) (NAME H))
(LINK EXTRA BLOCK (OFFSET 12 4 3) (ANGLES 0 0 0.3))
(LINK H BLOCK (OFFSET 8 3 2) (ANGLES 0.3 0.4 0.5))
(PART TWO-BOXES-HOLE BLOCK EXTRA H)
""",
    # A positive cylinder with a slot (RECT-HOLE) through its curved side and a
    # box hanging on it.
    "CYL-SLOT": """(UNITS MM)
(OBJECT (TYPE CYL) (RADIUS 6) (LENGTH 10) (NAME ROUND))
(OBJECT (TYPE RECT-HOLE) (X 4) (Y 20) (Z 4) (NAME SLOT))
(OBJECT (TYPE RECT) (X 4) (Y 4) (Z 8) (NAME TAB))
(LINK SLOT ROUND (OFFSET 3 0 2))
(LINK TAB ROUND (OFFSET 0 0 8))
(PART CYL-SLOT ROUND SLOT TAB)
""",
    # A hole that only touches the block (sharing its face x = 10) and a
    # positive box swallowed whole by a hole: neither changes the block.
    "EDGE-CASES": BLOCK + """
(OBJECT (TYPE RECT-HOLE) (X 5) (Y 20) (Z 10) (NAME TOUCHING))
(OBJECT (TYPE RECT) (X 2) (Y 2) (Z 2) (NAME LOST))
(OBJECT (TYPE RECT-HOLE) (X 4) (Y 4) (Z 4) (NAME PIT))
(LINK TOUCHING BLOCK (OFFSET 12.5 0 0))
(LINK LOST BLOCK (OFFSET 20 0 0))
(LINK PIT BLOCK (OFFSET 20 0 0))
(PART EDGE-CASES BLOCK TOUCHING LOST PIT)
""",
}


@functools.lru_cache(maxsize=None)
def hand_part(name: str):
    return loads(HAND_PARTS[name]).part(name)


def any_part(name: str):
    if name in HAND_PARTS:
        return hand_part(name)
    return piston_model().part(name)


ALL_PARTS = ("ROD", "PISTON-PIN", "PISTON") + tuple(HAND_PARTS)
