"""Collision detection along straight segments (thesis IV.7.1).

"To insure that the path between one point and another is clear of obstacles,
we must intersect the volume swept out by the hand and its contents along the
path, with the other objects in the model" (IV.7).  For a segment between two
hand poses each convex piece of the hand and its load (:class:`PathScene`)
sweeps a volume; it is intersected with the obstacles' pieces, and every overlap
deeper than :data:`lama.tolerances.OVERLAP_EPS` (touching is not colliding) is a
:class:`Collision` naming the moving solid, the obstacle, their primitives, the
depth and an aligned box where they meet -- the evidence the avoidance
strategies (IV.7.2) work from.

The swept volumes are the spatial model's (:mod:`lama.spatial.swept`), built
straight into the collision library:

- Pure translation (R the same at both ends): the hull of the piece at both
  ends, which is exactly the swept volume
  (:func:`~lama.spatial.swept.translation_hull`), and better than the thesis's
  cuboid (fig. 4.17), which contains it.  It is handed to coal as a reusable
  two-copy shape (:func:`lama.spatial.coal_adapter.prism_template`) whose points are
  rewritten for each segment, so no hull is computed.
- R turning as well: R is interpolated linearly with the position (the hand's
  rotation is about its own vertical axis while it translates:
  :attr:`~lama.spatial.swept.Motion.LINEAR`).  A part of the segment is swept
  as the piece at the part's middle R translated along the part (the exact
  prism) grown by a sphere (coal's swept-sphere radius) holding every point's
  stray from it; a part whose grown prism touches something is cut in two,
  down to spheres of :data:`~lama.paths.tolerances.SWEEP_TURN_EXCESS`, and
  only an overlap there is a collision (:func:`_segment_hits`).  A
  conservative cover, at most ``SWEEP_TURN_EXCESS`` larger than the true swept
  volume where it matters -- tighter than the annular sections of IV.7.1.2
  and than :func:`lama.spatial.swept.sweep`'s arcs, whose mid-arc points bulge
  out by ``1 / cos(alpha / 2)`` -- and cheap where nothing is near.

A piece's swept volume whose bounds miss every obstacle piece's bounds (by more
than ``OVERLAP_EPS`` on some axis) is clear without being tested.  Pieces at a
single pose are checked on the true solids (true cylinders); swept pieces use
the solid that holds each true piece (a whole cylinder's circumscribed
polygon), so a sweep never misses what a pose would hit.

Distances are coal's signed distance with GJK and EPA run to
:data:`lama.tolerances.LENGTH_EPS`.  The exact boxes of the evidence come from
the exact hull (:func:`lama.spatial.swept.hull_polyhedron`) intersected with the
obstacle's piece.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

import numpy as np

from lama.geometry.frame import rot_z
from lama.paths.kernel import overlapping_pairs
from lama.paths.path import HandPose, Path
from lama.paths.scene import PathScene
from lama.paths.tolerances import ANGLE_EPS, SWEEP_TURN_EXCESS
from lama.spatial.coal_adapter import SignedDistance, placement, prism_at
from lama.spatial.intersection import AlignedBox
from lama.spatial.swept import hull_polyhedron
from lama.spatial.world import World
from lama.tolerances import OVERLAP_EPS
from lama.units import LENGTH_UNITS

# --- values ---------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Collision:
    """A moving piece overlapping an obstacle (thesis A2.3: objects and a box).

    ``mover`` is ``HAND`` or the name of a carried part and ``mover_label`` its
    primitive; ``solid`` and ``label`` the obstacle and its primitive.
    ``depth`` is the penetration depth (metres, above ``OVERLAP_EPS``).
    ``box`` holds the overlap: the aligned box of the exact common part of the
    two convex pieces when the check asked for exact boxes (at a pose or along
    a translation), otherwise -- and along a turn, whose parts are many -- the
    common part of their aligned bounds (which contains it).
    """

    mover: str
    mover_label: str
    solid: str
    label: str
    depth: float
    box: AlignedBox

    def to_dict(self, unit: str = "M") -> dict:
        k = 1.0 / LENGTH_UNITS[unit]
        return {
            "mover": self.mover,
            "mover_primitive": self.mover_label,
            "solid": self.solid,
            "primitive": self.label,
            "depth": self.depth * k,
            "box": {"lo": [v * k for v in self.box.lo], "hi": [v * k for v in self.box.hi]},
        }


@dataclass(frozen=True)
class SegmentCheck:
    """The volume swept along one straight segment against the cell (IV.7.1).

    ``exact`` is True when the swept volume is exact (a pure translation) and
    False when it is a conservative cover (R turns; at most
    :data:`~lama.paths.tolerances.SWEEP_TURN_EXCESS` larger).  An empty ``collisions``
    means the segment is clear.
    """

    start: HandPose
    end: HandPose
    collisions: tuple[Collision, ...]
    exact: bool

    @property
    def clear(self) -> bool:
        return not self.collisions

    @property
    def blocking(self) -> tuple[str, ...]:
        """The obstacles hit, in the order first hit."""
        return tuple(dict.fromkeys(c.solid for c in self.collisions))

    @property
    def movers(self) -> tuple[str, ...]:
        """The moving solids that hit something (``HAND`` or load parts)."""
        return tuple(dict.fromkeys(c.mover for c in self.collisions))

    def to_dict(self, unit: str = "M") -> dict:
        k = 1.0 / LENGTH_UNITS[unit]
        return {
            "start": _pose_dict(self.start, k),
            "end": _pose_dict(self.end, k),
            "clear": self.clear,
            "exact": self.exact,
            "blocking": list(self.blocking),
            "collisions": [c.to_dict(unit) for c in self.collisions],
        }


@dataclass(frozen=True)
class PathCheck:
    """Every segment of a path checked (IV.7.1); clear when all are."""

    path: Path
    segments: tuple[SegmentCheck, ...]

    @property
    def clear(self) -> bool:
        return all(s.clear for s in self.segments)

    @property
    def collisions(self) -> tuple[Collision, ...]:
        return tuple(c for s in self.segments for c in s.collisions)

    @property
    def blocking(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(c.solid for c in self.collisions))

    @property
    def blocked_segments(self) -> tuple[int, ...]:
        """Indices of the segments that collide."""
        return tuple(i for i, s in enumerate(self.segments) if not s.clear)

    def to_dict(self, unit: str = "M") -> dict:
        return {"clear": self.clear, "blocking": list(self.blocking),
                "segments": [s.to_dict(unit) for s in self.segments]}


def _pose_dict(p: HandPose, k: float) -> dict:
    return {"x": p.x * k, "y": p.y * k, "z": p.z * k, "r": p.r}


# --- the kernel -----------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Hit:
    k: int  # mover piece
    j: int  # obstacle piece
    depth: float
    cloud: np.ndarray | None  # the swept piece's points (world), None at a single pose
    grow: float  # the sphere the swept piece was grown by (metres)
    pose: HandPose | None  # the pose, for a single-pose hit


def _piece_bounds(scene: PathScene, sets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per mover piece, the bounds of its points over every set (q, n, 3)."""
    starts = scene.piece_starts
    return np.minimum.reduceat(sets.min(axis=0), starts, axis=0), np.maximum.reduceat(sets.max(axis=0), starts, axis=0)


def _piece_rows(scene: PathScene, k: int) -> slice:
    starts = scene.piece_starts
    return slice(int(starts[k]), int(starts[k + 1]) if k + 1 < len(starts) else len(scene.vertices))


def _pose_hits(scene: PathScene, pose: HandPose, first: bool, signed: SignedDistance) -> list[_Hit]:
    """Mover pieces overlapping obstacle pieces with the hand at ``pose`` (true solids)."""
    rz = rot_z(pose.r)
    p = pose.position
    lo, hi = _piece_bounds(scene, (scene.vertices @ rz.T + p)[None, :, :])
    cand = overlapping_pairs(lo, hi, scene.obstacle_lo, scene.obstacle_hi)
    if len(cand) == 0:
        return []
    mp, op = scene.mover_pieces, scene.obstacle_pieces
    rots, trans = scene.geometry_rotations, scene.geometry_translations
    hits = []
    transforms: dict = {}
    for k, j in cand.tolist():
        t = transforms.get(k)
        if t is None:
            t = transforms[k] = placement(rz @ rots[k], rz @ trans[k] + p)
        o = op[j].piece
        d = signed(mp[k].geometry, t, o.geometry, o.transform)
        if -d > OVERLAP_EPS:
            hits.append(_Hit(k, j, -d, None, 0.0, pose))
            if first:
                break
    return hits


def _part_sets(scene: PathScene, a: HandPose, b: HandPose, s0: float, s1: float) -> np.ndarray:
    """The pieces' vertices at the middle R of the part ``s0..s1`` of the segment,
    at both ends of the part's stretch of translation: (2, n, 3)."""
    pa, pb = a.position, b.position
    w = scene.vertices @ rot_z(a.r + 0.5 * (s0 + s1) * (b.r - a.r)).T
    return np.stack([w + (pa + s0 * (pb - pa)), w + (pa + s1 * (pb - pa))])


def _segment_hits(scene: PathScene, a: HandPose, b: HandPose, first: bool, signed: SignedDistance) -> list[_Hit]:
    """Mover pieces whose volume swept from ``a`` to ``b`` overlaps obstacle pieces.

    A part ``s0..s1`` of the segment is swept as its pieces at the part's middle
    R, translated along the part (an exact prism), grown by a sphere of radius
    ``rho |phi| (s1 - s0) / 2`` for a piece whose vertices lie within ``rho`` of
    the hand's axis: over the part each vertex ``v`` is at
    ``p(s) + Rz(r(s)) v`` with ``|Rz(r(s)) v - Rz(r_mid) v| <= rho |r(s) - r_mid|``, so
    the grown prism holds the piece throughout.  A part is cut in two, for the
    pieces it finds touching something, until their spheres are no larger than
    :data:`~lama.paths.tolerances.SWEEP_TURN_EXCESS`; only then is an overlap a
    collision.  A pure translation is one part with no sphere: the exact hull.
    """
    if a.same(b):
        return _pose_hits(scene, a, first, signed)
    op = scene.obstacle_pieces
    templates = scene.prism_templates
    turn = abs(b.r - a.r) if abs(b.r - a.r) > ANGLE_EPS else 0.0
    radii = scene.piece_radii
    hits: list[_Hit] = []
    stack: list[tuple[float, float, np.ndarray | None]] = [(0.0, 1.0, None)]
    while stack:
        s0, s1, only = stack.pop()
        sets = _part_sets(scene, a, b, s0, s1)
        grow = radii * (0.5 * turn * (s1 - s0))
        lo, hi = _piece_bounds(scene, sets)
        lo, hi = lo - grow[:, None], hi + grow[:, None]
        cand = overlapping_pairs(lo, hi, scene.obstacle_lo, scene.obstacle_hi)
        if only is not None:
            cand = cand[np.isin(cand[:, 0], only)]
        refine: list[int] = []
        shape = None
        current = -1
        for k, j in cand.tolist():
            if refine and refine[-1] == k:
                continue  # this piece is cut finer anyway
            if k != current:
                rows = _piece_rows(scene, k)
                shape, current = prism_at(templates[k], sets[0, rows], sets[1, rows], float(grow[k])), k
                cloud = sets[:, rows].reshape(-1, 3)  # shared by this piece's hits in this part
            o = op[j].piece
            d = signed(shape, _IDENTITY, o.geometry, o.transform)
            if -d <= OVERLAP_EPS:
                continue
            if grow[k] > SWEEP_TURN_EXCESS:
                refine.append(k)
                continue
            hits.append(_Hit(k, j, -d, cloud, float(grow[k]), None))
            if first:
                return hits
        if refine:
            mid = 0.5 * (s0 + s1)
            pieces = np.array(refine, dtype=np.intp)
            stack.append((mid, s1, pieces))
            stack.append((s0, mid, pieces))
    return hits


_IDENTITY = placement()


def _box(scene: PathScene, hit: _Hit, exact: bool, hulls: dict) -> AlignedBox:
    o = scene.obstacle_pieces[hit.j].piece
    if hit.cloud is not None:
        lo_m, hi_m = hit.cloud.min(axis=0) - hit.grow, hit.cloud.max(axis=0) + hit.grow
    else:
        w = scene.mover_pieces[hit.k].polyhedron.transformed(hit.pose.frame()).vertices
        lo_m, hi_m = w.min(axis=0), w.max(axis=0)
    if exact and hit.grow == 0.0:
        key = id(hit.cloud) if hit.cloud is not None else ("pose", hit.k)
        moving = hulls.get(key)
        if moving is None:
            moving = hulls[key] = hull_polyhedron(hit.cloud) if hit.cloud is not None else \
                scene.mover_pieces[hit.k].polyhedron.transformed(hit.pose.frame())
        common = moving.intersect(o.outer)
        if not common.is_empty:
            return AlignedBox.of_points(common.vertices)
    lo = np.maximum(lo_m, o.lo)
    hi = np.minimum(hi_m, o.hi)
    return AlignedBox(tuple(float(x) for x in lo), tuple(float(x) for x in hi))


def _collisions(scene: PathScene, hits: Iterable[_Hit], exact_boxes: bool) -> tuple[Collision, ...]:
    """One collision per (mover piece, obstacle piece): the deepest, boxes joined."""
    merged: dict[tuple[int, int], tuple[float, AlignedBox]] = {}
    hits = list(hits)  # keeps every cloud alive while hulls are keyed by id
    hulls: dict = {}
    for h in hits:
        box = _box(scene, h, exact_boxes, hulls)
        key = (h.k, h.j)
        if key in merged:
            depth, old = merged[key]
            box = AlignedBox(tuple(min(x, y) for x, y in zip(old.lo, box.lo)), tuple(max(x, y) for x, y in zip(old.hi, box.hi)))
            merged[key] = (max(depth, h.depth), box)
        else:
            merged[key] = (h.depth, box)
    out = []
    for (k, j) in sorted(merged):
        depth, box = merged[(k, j)]
        m, o = scene.mover_pieces[k], scene.obstacle_pieces[j]
        out.append(Collision(m.mover, m.label, o.solid, o.label, float(depth), box))
    return tuple(out)


# --- the checks -----------------------------------------------------------------------


def check_pose(scene: PathScene, pose: HandPose, exact_boxes: bool = True) -> tuple[Collision, ...]:
    """The collisions of the hand and its load at ``pose`` (true solids); empty when clear."""
    return _collisions(scene, _pose_hits(scene, pose, False, SignedDistance()), exact_boxes)


def check_segment(scene: PathScene, start: HandPose, end: HandPose, exact_boxes: bool = True) -> SegmentCheck:
    """The volume swept by the hand and its load from ``start`` to ``end`` against
    the cell (IV.7.1): every collision, with the volumes that collided and where.

    ``exact_boxes=False`` reports each collision's box as the overlap of the two
    pieces' bounds (cheaper; the planners' inner loops use it).
    """
    hits = _segment_hits(scene, start, end, False, SignedDistance())
    exact = abs(end.r - start.r) <= ANGLE_EPS
    return SegmentCheck(start, end, _collisions(scene, hits, exact_boxes), exact)


def pose_blocker(scene: PathScene, pose: HandPose) -> str | None:
    """The name of an obstacle the hand or its load overlaps at ``pose``, or None
    (stops at the first)."""
    hits = _pose_hits(scene, pose, True, SignedDistance())
    return scene.obstacle_pieces[hits[0].j].solid if hits else None


def segment_blocker(scene: PathScene, start: HandPose, end: HandPose) -> str | None:
    """The name of an obstacle the segment's swept volume overlaps, or None (stops
    at the first: the sampling planner's motion test)."""
    hits = _segment_hits(scene, start, end, True, SignedDistance())
    return scene.obstacle_pieces[hits[0].j].solid if hits else None


def segment_is_clear(scene: PathScene, start: HandPose, end: HandPose) -> bool:
    return segment_blocker(scene, start, end) is None


def check_path(scene: PathScene, path: Path, exact_boxes: bool = True) -> PathCheck:
    """Every segment of ``path`` swept against the cell; a one-waypoint path is
    checked at its pose."""
    if len(path.waypoints) == 1:
        p = path.start
        return PathCheck(path, (SegmentCheck(p, p, check_pose(scene, p, exact_boxes), True),))
    return PathCheck(path, tuple(check_segment(scene, a, b, exact_boxes) for a, b in path.segments()))


def check_path_in(world: World, path: Path) -> PathCheck:
    """Every segment of ``path`` swept against ``world`` (thesis IV.7.1).

    The load is what ``world`` attaches to the HAND, at its poses in ``world``,
    which are taken to be where the hand is at the first waypoint.
    """
    return check_path(PathScene.of(world, path.start, path.opening), path)


__all__ = [
    "Collision",
    "PathCheck",
    "SegmentCheck",
    "check_path",
    "check_path_in",
    "check_pose",
    "check_segment",
    "pose_blocker",
    "segment_blocker",
    "segment_is_clear",
]
