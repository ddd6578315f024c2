"""Contacts near the target that positioning error makes unavoidable (thesis IV.7.2, V.2.2).

"For any collision avoidance algorithm, some collisions are not always
avoidable when uncertainties are taken into account.  This usually happens near
the target.  The Pick and Place computation merely records this for further
analysis by the Feedback Planner" (IV.7.2).  In the rod-onto-pin example (IV.8)
"the last part of the path brings the interaction volume of the rod in contact
with that of the pin and that of the piston ... the motion to bring the rod next
to the pin must be on the lookout for these contacts."

:func:`approach_contacts` records them for a path's end:

1. The *interaction volume* of the hand and its load at the goal under the
   manipulator's ACCURACY -- each convex piece swept over every displacement
   of at most the accuracy along each table axis
   (:func:`lama.spatial.interaction.position_volume`, exact for convex pieces)
   -- intersected with the cell: the *potential contacts*, each with the
   solids, primitives and a box.
2. For each pair of pieces in potential contact, the *ranges*: along each table
   axis (X, Y, Z), the displacements ``t`` in ``[-accuracy, accuracy]`` of the
   nominal load at the goal over which it overlaps the solid (deeper than
   :data:`lama.tolerances.OVERLAP_EPS`); and along the final approach (the
   last segment of the path, when it is a translation), the stretch of travel
   ``t`` in ``[-L, 0]`` before the goal (L the segment's length) over which the
   interaction volume overlaps it -- its earliest and latest contact (V.2.2).

Each range is one interval per pair of convex pieces: the signed distance
between a convex piece translated along a line and another convex piece is a
convex function of the displacement, so the set where it is below
``-OVERLAP_EPS`` is an interval.  It is found by golden-section search for the
least distance and bisection for the ends, to
:data:`~lama.paths.tolerances.CONTACT_RANGE_EPS`.  Ranges of the same
primitives that overlap are joined.

The obstacles' own declared uncertainty is not added here: the cell's parts
near a target are the ones the Feedback Planner reasons about in their own
frames (V.2.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lama.paths.path import HandPose, Path
from lama.paths.scene import PathScene
from lama.paths.kernel import overlapping_pairs
from lama.paths.segment import Collision
from lama.paths.tolerances import ANGLE_EPS, CONTACT_RANGE_EPS, CONTACT_RANGE_STEPS
from lama.spatial.coal_adapter import SignedDistance, convex_hull, placement
from lama.spatial.intersection import AlignedBox
from lama.spatial.interaction import position_volume
from lama.tolerances import OVERLAP_EPS
from lama.units import LENGTH_UNITS

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True, slots=True)
class ContactRange:
    """A stretch of displacement over which a moving piece meets a solid.

    ``axis``: ``"X"``, ``"Y"`` or ``"Z"`` (a displacement of the nominal load at
    the goal along that table axis, ``lo``..``hi`` within the accuracy) or
    ``"APPROACH"`` (the interaction volume's travel along ``direction``, the
    last segment's, ``lo``..``hi`` in ``[-L, 0]`` before the goal: ``lo`` is the
    earliest contact, ``hi`` the latest).  Metres.
    """

    mover: str
    mover_label: str
    solid: str
    label: str
    axis: str
    direction: tuple[float, float, float]
    lo: float
    hi: float

    def to_dict(self, unit: str = "M") -> dict:
        k = 1.0 / LENGTH_UNITS[unit]
        return {
            "mover": self.mover,
            "mover_primitive": self.mover_label,
            "solid": self.solid,
            "primitive": self.label,
            "axis": self.axis,
            "direction": list(self.direction),
            "range": [self.lo * k, self.hi * k],
        }


@dataclass(frozen=True)
class ApproachContacts:
    """The contacts uncertainty makes unavoidable at a path's end (IV.7.2).

    ``potential``: the interaction volume at the goal against the cell (one per
    pair of pieces, with boxes); ``ranges``: the ranges of displacement over
    which each pair meets; ``approach``: the last segment's start (None for a
    one-pose path or one that turns on its last segment, whose approach ranges
    are not computed).
    """

    goal: HandPose
    accuracy: float
    approach: HandPose | None
    potential: tuple[Collision, ...]
    ranges: tuple[ContactRange, ...]

    @property
    def solids(self) -> tuple[str, ...]:
        """The solids the load may meet near the target."""
        return tuple(dict.fromkeys(c.solid for c in self.potential))

    @property
    def unavoidable(self) -> bool:
        return bool(self.potential)

    def ranges_of(self, solid: str, axis: str | None = None) -> tuple[ContactRange, ...]:
        return tuple(r for r in self.ranges if r.solid == solid and (axis is None or r.axis == axis))

    def partition(self, pairs) -> tuple["ApproachContacts", "ApproachContacts"]:
        """(the contacts between a mover and a solid of ``pairs`` -- (mover,
        solid) tuples, say a set-down's supports, the desired contacts -- and
        the rest)."""
        pairs = set(pairs)
        hit = lambda c: (c.mover, c.solid) in pairs  # noqa: E731
        mine = ApproachContacts(self.goal, self.accuracy, self.approach, tuple(c for c in self.potential if hit(c)),
                                tuple(r for r in self.ranges if hit(r)))
        rest = ApproachContacts(self.goal, self.accuracy, self.approach,
                                tuple(c for c in self.potential if not hit(c)),
                                tuple(r for r in self.ranges if not hit(r)))
        return mine, rest

    def to_dict(self, unit: str = "M") -> dict:
        k = 1.0 / LENGTH_UNITS[unit]
        return {
            "accuracy": self.accuracy * k,
            "solids": list(self.solids),
            "potential": [c.to_dict(unit) for c in self.potential],
            "ranges": [r.to_dict(unit) for r in self.ranges],
        }


def _interval(f, lo: float, hi: float) -> tuple[float, float] | None:
    """Where the convex ``f`` is below ``-OVERLAP_EPS`` on ``[lo, hi]``, or None."""
    level = -OVERLAP_EPS
    a, b = lo, hi
    c, d = b - _GOLDEN * (b - a), a + _GOLDEN * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(CONTACT_RANGE_STEPS):
        if b - a <= CONTACT_RANGE_EPS or min(fc, fd) < level:
            break
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - _GOLDEN * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + _GOLDEN * (b - a)
            fd = f(d)
    t_best, f_best = (c, fc) if fc < fd else (d, fd)
    for t in (lo, hi):  # the minimum may sit at an end of the range
        ft = f(t)
        if ft < f_best:
            t_best, f_best = t, ft
    if f_best >= level:
        return None

    def edge(inside: float, outside: float) -> float:
        if f(outside) < level:
            return outside
        for _ in range(CONTACT_RANGE_STEPS):
            if abs(outside - inside) <= CONTACT_RANGE_EPS:
                break
            mid = 0.5 * (inside + outside)
            if f(mid) < level:
                inside = mid
            else:
                outside = mid
        return inside

    return edge(t_best, lo), edge(t_best, hi)


def _join(ranges: list[ContactRange]) -> list[ContactRange]:
    """Overlapping ranges of the same primitives and axis joined, in order."""
    out: list[ContactRange] = []
    key = lambda r: (r.mover, r.mover_label, r.solid, r.label, r.axis)  # noqa: E731
    for r in sorted(ranges, key=lambda r: (key(r), r.lo)):
        if out and key(out[-1]) == key(r) and r.lo <= out[-1].hi + CONTACT_RANGE_EPS:
            last = out[-1]
            out[-1] = ContactRange(last.mover, last.mover_label, last.solid, last.label, last.axis,
                                   last.direction, last.lo, max(last.hi, r.hi))
        else:
            out.append(r)
    return out


def approach_contacts(scene: PathScene, path: Path | HandPose, accuracy: float | None = None) -> ApproachContacts:
    """The contacts the manipulator's accuracy makes unavoidable at the end of
    ``path`` (or at a pose), with their ranges (see the module notes).

    ``accuracy`` defaults to the manipulator's ACCURACY (metres).
    """
    if isinstance(path, HandPose):
        goal, before = path, None
    else:
        goal = path.goal
        before = path.waypoints[-2] if len(path.waypoints) > 1 else None
    if before is not None and (abs(before.r - goal.r) > ANGLE_EPS or before.same(goal)):
        before = None
    acc = scene.accuracy if accuracy is None else float(accuracy)
    signed = SignedDistance()
    frame = goal.frame()
    rz = frame.rotation
    world_v = scene.vertices @ rz.T + goal.position
    starts = scene.piece_starts
    lo = np.minimum.reduceat(world_v, starts, axis=0) - acc
    hi = np.maximum.reduceat(world_v, starts, axis=0) + acc
    direction = None
    length = 0.0
    if before is not None:
        step = goal.position - before.position
        length = float(np.linalg.norm(step))
        direction = step / length
        lo = np.minimum(lo, lo - step)
        hi = np.maximum(hi, hi - step)
    cand = overlapping_pairs(lo, hi, scene.obstacle_lo, scene.obstacle_hi)
    mp, op = scene.mover_pieces, scene.obstacle_pieces
    potential: list[Collision] = []
    ranges: list[ContactRange] = []
    inflated: dict[int, tuple] = {}
    for k, j in cand.tolist():
        m, o = mp[k], op[j]
        if k not in inflated:
            piece = m.polyhedron.transformed(frame)
            grown = position_volume([piece], (acc, acc, acc))
            poly = grown[0] if grown else piece
            inflated[k] = (poly, convex_hull(poly.vertices))
        poly, hull = inflated[k]
        g_rot = rz @ scene.geometry_rotations[k]
        g_t = rz @ scene.geometry_translations[k] + goal.position

        def nominal(t: float, e: np.ndarray) -> float:
            return signed(m.geometry, placement(g_rot, g_t + t * e), o.piece.geometry, o.piece.transform)

        def grown_at(t: float) -> float:
            return signed(hull, placement(None, t * direction), o.piece.geometry, o.piece.transform)

        here = signed(hull, placement(), o.piece.geometry, o.piece.transform)
        if -here > OVERLAP_EPS:
            common = poly.intersect(o.piece.outer)
            box = AlignedBox.of_points(common.vertices) if not common.is_empty else AlignedBox(
                tuple(float(v) for v in np.maximum(poly.vertices.min(axis=0), o.piece.lo)),
                tuple(float(v) for v in np.minimum(poly.vertices.max(axis=0), o.piece.hi)))
            potential.append(Collision(m.mover, m.label, o.solid, o.label, float(-here), box))
            for name, axis in _AXES.items():
                e = np.array(axis)
                span = _interval(lambda t: nominal(t, e), -acc, acc)
                if span is not None:
                    ranges.append(ContactRange(m.mover, m.label, o.solid, o.label, name, axis, span[0], span[1]))
        if direction is not None:
            span = _interval(grown_at, -length, 0.0)
            if span is not None:
                ranges.append(ContactRange(m.mover, m.label, o.solid, o.label, "APPROACH",
                                           tuple(float(v) for v in direction), span[0], span[1]))
    return ApproachContacts(goal, acc, before, tuple(potential), tuple(_join(ranges)))


__all__ = ["ApproachContacts", "ContactRange", "approach_contacts"]
