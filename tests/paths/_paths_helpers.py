"""Shared cells and an independent checker for the path tests.

The checker re-checks a path with raw coal, sharing no code with
``lama.paths``: the hand and every part are decomposed into convex pieces
(``lama.geometry.decompose``), handed to coal as raw ``coal.Convex`` shapes
(their own faces as zig-zag strips), and the hand pose is interpolated here,
linearly in x, y, z and R, at many intermediate poses of every segment.
"""

from __future__ import annotations

import math

import coal
import numpy as np

from lama.cli import example_path
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame, rot_z
from lama.tolerances import OVERLAP_EPS
from lama.units import INCH
from tests._shared import coal_convex, world_from

#: A peg pushed into a blind square bore in a housing, sticking out of it along
#: +x: lifting it straight up is blocked by the bore's roof.
HOLE_CELL = """
(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 1.0) (Z 1.0) (NAME HOUSING-BODY))
(OBJECT (TYPE RECT-HOLE) (X 0.7) (Y 0.35) (Z 0.35) (NAME HOUSING-BORE))
(LINK HOUSING-BORE HOUSING-BODY (OFFSET 0.2 0 0))
(PART HOUSING HOUSING-BODY HOUSING-BORE)
(OBJECT (TYPE RECT) (X 1.2) (Y 0.25) (Z 0.25) (NAME PEG-BAR))
(PART PEG PEG-BAR)
(MANIPULATOR LITTLE-ROBOT (REACH (-6 -6 0) (6 6 6)))
(TABLE (X 12) (Y 12))
(PLACE HOUSING (AT 0 0 0.5))
(PLACE PEG (AT 0.5 0 0.5))
%s
"""

#: A block on the table, a thin wall, a thin post and a small cube to carry.
BLOCK_CELL = """
(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.5) (Y 0.5) (Z 0.5) (NAME CUBE-BODY))
(PART CUBE CUBE-BODY)
(MANIPULATOR LITTLE-ROBOT (REACH (-6 -6 0) (6 6 6)))
(TABLE (X 12) (Y 12))
(OBSTACLE BLOCK (TYPE RECT) (X 1) (Y 1) (Z 2) (AT 0 0 1))
(OBSTACLE WALL (TYPE RECT) (X 0.02) (Y 3) (Z 3) (AT 3 0 1.5))
(OBSTACLE POST (TYPE RECT) (X 0.02) (Y 0.02) (Z 0.9) (AT -1.83 -1.7056 0.45))
(PLACE CUBE (AT -2 0 0.25))
"""


def world_of(text: str, where: str = "piston"):
    """A cell's world from text, INCLUDEs resolved in ``examples/where``."""
    return world_from(text, file=str(example_path(where, "test-cell.lama")))


class RawChecker:
    """Raw-coal overlaps of the hand and its load along sampled poses."""

    def __init__(self, world, start, carried, opening):
        hand0 = Frame(rot_z(start[3]), start[:3])
        inv = hand0.inverse()
        self.moving = []  # (name, local polyhedron in the hand frame)
        for p in decompose(world.manipulator.hand(opening)).pieces:
            self.moving.append(("HAND", p.polyhedron))
        for name in carried:
            placed = world.parts[name]
            for p in decompose(placed.part).pieces:
                self.moving.append((name, p.polyhedron.transformed(inv @ placed.pose)))
        self.obstacles = []
        for name, placed in world.placed_all().items():
            if name in carried:
                continue
            for p in decompose(placed.part).pieces:
                poly = p.polyhedron.transformed(placed.pose)
                self.obstacles.append((name, coal_convex(poly), poly.vertices.min(axis=0), poly.vertices.max(axis=0)))
        self.olo = np.array([o[2] for o in self.obstacles])
        self.ohi = np.array([o[3] for o in self.obstacles])
        self.shapes = [coal_convex(poly) for _, poly in self.moving]
        self.req = coal.DistanceRequest()
        self.req.enable_signed_distance = True

    def overlaps_at(self, pose) -> list[tuple[str, str, float]]:
        x, y, z, r = pose
        rot = rot_z(r)
        t = np.array([x, y, z])
        out = []
        for (name, poly), shape in zip(self.moving, self.shapes):
            w = poly.vertices @ rot.T + t
            lo, hi = w.min(axis=0), w.max(axis=0)
            near = np.flatnonzero(np.all((np.minimum(hi, self.ohi) - np.maximum(lo, self.olo)) > OVERLAP_EPS, axis=1))
            for j in near:
                oname, oshape = self.obstacles[j][:2]
                res = coal.DistanceResult()
                d = coal.distance(shape, coal.Transform3s(rot, t), oshape, coal.Transform3s(), self.req, res)
                if d < -OVERLAP_EPS:
                    out.append((name, oname, -d))
        return out

    def overlaps_along(self, waypoints, step: float = 0.01 * INCH, turn_step: float = 0.01):
        """Every overlap at poses spaced at most ``step`` (and ``turn_step`` in R)
        along the straight segments between ``waypoints`` (tuples x, y, z, r)."""
        out = []
        for a, b in zip(waypoints, waypoints[1:]):
            a, b = np.array(a, dtype=float), np.array(b, dtype=float)
            n = max(1, math.ceil(np.linalg.norm(b[:3] - a[:3]) / step), math.ceil(abs(b[3] - a[3]) / turn_step))
            for i in range(n + 1):
                out.extend(self.overlaps_at(a + (b - a) * (i / n)))
        return out


def raw_checker_for(scene) -> RawChecker:
    return RawChecker(scene.world, scene.hand_pose.as_tuple(), scene.carried, scene.opening)


def as_tuples(path):
    return [w.as_tuple() for w in path.waypoints]


def slides(checker: RawChecker, waypoints, step: float = 0.01 * INCH, tol: float = 0.001 * INCH):
    """Where the carried parts slide along a solid: every stretch between two
    consecutive poses ``step`` apart along the straight segments between
    ``waypoints`` at both of which a carried part is within ``tol`` of the same
    solid (raw coal distances).  A part that leaves or meets a face along its
    normal is within ``tol`` of it over at most ``tol`` of travel (less than a
    step); one dragged along the face stays within it.  Returns ``{solid:
    travel}`` (metres), empty when nothing slides."""
    req = coal.DistanceRequest()
    out: dict[str, float] = {}
    prev: set[str] = set()
    first = True
    for a, b in zip(waypoints, waypoints[1:]):
        a, b = np.array(a, dtype=float), np.array(b, dtype=float)
        n = max(1, math.ceil(np.linalg.norm(b[:3] - a[:3]) / step))
        for i in range(0 if first else 1, n + 1):
            pose = a + (b - a) * (i / n)
            rot, t = rot_z(pose[3]), pose[:3]
            near: set[str] = set()
            for (name, poly), shape in zip(checker.moving, checker.shapes):
                if name == "HAND":
                    continue
                w = poly.vertices @ rot.T + t
                lo, hi = w.min(axis=0) - tol, w.max(axis=0) + tol
                for j in np.flatnonzero(np.all((np.minimum(hi, checker.ohi) - np.maximum(lo, checker.olo)) > 0, axis=1)):
                    oname, oshape = checker.obstacles[j][:2]
                    if oname in near:
                        continue
                    res = coal.DistanceResult()
                    if coal.distance(shape, coal.Transform3s(rot, t), oshape, coal.Transform3s(), req, res) <= tol:
                        near.add(oname)
            for s in near & prev:
                out[s] = out.get(s, 0.0) + float(np.linalg.norm(b[:3] - a[:3])) / n
            prev = near
        first = False
    return out
