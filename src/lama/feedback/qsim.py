"""Qualitative simulation of one motion: its contact history (thesis V.2.1, V.2.2).

"The analysis of interactions between parts will be based on what I call a
contact history for each manipulator motion" (V.2.2).  For one single-axis
motion of the hand (:class:`lama.feedback.history.HandMotion`: a translation
along a direction, or a turn about the hand's vertical axis) from a
:class:`~lama.feedback.history.MotionStart`, :func:`contact_history` sweeps
the interaction volumes of the hand and its load along the motion, meets them
with the world's, and returns every potential contact with the solids
involved, its class and its earliest and latest displacement (V.2.2 (4), (5)).
docs/feedback.md states the algorithm, the criteria and the tolerances; in
short:

1. *Cascaded uncertainty* (V.2.1, figs. 5.5-5.7).  A held part is uncertain in
   the hand's frame (its declared UNCERTAINTY about its origin along and about
   the hand's axes, and the grasp range along the grasp's free axis); its
   interaction volume there is attached to the hand, and the compound is
   swept over the hand's positioning error (ACCURACY along each table axis):
   :func:`lama.spatial.interaction.interaction_volume` and
   :func:`~lama.spatial.interaction.position_volume`, the steps of
   :func:`~lama.spatial.interaction.cascaded_interaction_volume`.  The world's
   solids are their own interaction volumes (:mod:`lama.spatial.uncertain`'s
   ranges).  For a turn the hand turns about its own, displaced, vertical axis,
   so its positioning error is a translation of the whole turning compound:
   it is applied to the world's side instead (the same relative positions).
2. *Earliest* (V.2.2 (5)).  Every moving piece's interaction volume travels
   along the motion; the first displacement at which it touches a world piece's
   interaction volume bounds from below the displacement at which any pose in
   the ranges can touch (the time of impact of convex pieces,
   :func:`lama.sim.kinematic.contact.toi_translation` exactly for a
   translation, conservative advancement for a turn).
3. *Latest.*  Every piece also has a *core*: the material it has at every pose
   of its ranges (the piece shrunk by its uncertainty, exact for positions, by
   how far each turn can move it, along each plane's normal).  When two cores touch at displacement ``c`` the two
   pieces touch by ``c`` at every pose, so the motion, which stops at its first
   contact, has stopped by then: ``stop`` is the least such ``c``, and no
   contact is later than ``stop``, than its own ``c``, or than the motion's
   length (the cap).  A contact whose earliest lies past ``stop`` cannot
   happen and is dropped.
4. *Classes* (V.2.2).  Desired: the motion's SUCH-THAT names both solids and
   their features (the contact's region meets the named features); accidental
   otherwise.  Ambiguous: its interval overlaps that of a contact with another
   world solid or piece, so the stop position cannot tell them apart (V.2.2
   (4)).  Unavoidable: certain at every start in the ranges -- its cores touch
   within the motion, no later than the earliest of every other contact, so no
   start in the ranges avoids it (sound, not complete: docs/feedback.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lama.constraints.relations import Ref, Relation
from lama.feedback.history import (
    ACCIDENTAL,
    AMBIGUOUS,
    DESIRED,
    TRANSLATION,
    UNAVOIDABLE,
    ContactHistory,
    HandMotion,
    MotionStart,
    PotentialContact,
)
from lama.feedback.tolerances import CORE_MARGIN, FEATURE_REACH, LATEST_SLACK_LENGTH
from lama.geometry.convex import ConvexPolyhedron, box_polyhedron
from lama.geometry.frame import Frame
from lama.geometry.primitives import Center, CurvedSide, Face
from lama.sim.kinematic.contact import CONTACT_GAP, FIXED, GroupMotion, Item, Scene
from lama.spatial import coal_adapter
from lama.spatial.interaction import Uncertainty as Ranges
from lama.spatial.interaction import interaction_volume, position_volume
from lama.spatial.intersection import AlignedBox, Solid, TrueCylinder
from lama.spatial.uncertain import pose_uncertainty
from lama.spatial.world import World
from lama.tolerances import PROBE_FRACTION

#: The relations whose two features are a contact the motion is meant to make.
CONTACT_RELATIONS = ("CONTACT", "AGAINST", "FITS-IN", "OVERLAPS")
#: Relations that pass their arguments' desired contacts through.
_PASS_THROUGH = ("AND", "OR", "PARTLY", "ALMOST")

_MOVING = 0


# --- the pieces and their ranges ------------------------------------------------------


@dataclass(frozen=True)
class _PieceRanges:
    """Where one convex piece may be: its outer polygon's interaction volume
    (``outer``, convex pieces that hold it at every pose) and its core
    (``core``: what it has at every pose; None when nothing)."""

    solid: str
    label: str
    outer: tuple[ConvexPolyhedron, ...]
    core: ConvexPolyhedron | None
    #: How far the interaction volume's bounds reach past the piece's own.
    reach: float = 0.0


def _ranges(solid: str, label: str, piece, outer, core) -> _PieceRanges:
    lo, hi = piece.outer.bounds()
    vs = np.vstack([q.vertices for q in outer]) if outer else piece.outer.vertices
    reach = float(max(np.max(lo - vs.min(axis=0)), np.max(vs.max(axis=0) - hi), 0.0))
    return _PieceRanges(solid, label, tuple(outer), core, reach)


@dataclass(frozen=True)
class _Erosion:
    """How far a piece's planes move in for its core: turns (``turns[k]``: a
    unit axis and the most any point moves turning about it) and boxes of
    half-widths ``boxes[k][1]`` along the axes ``boxes[k][0]`` (the columns of a
    rotation: the positions)."""

    turns: tuple[tuple[np.ndarray, float], ...]
    boxes: tuple[tuple[np.ndarray, tuple[float, float, float]], ...]

    def offset(self, normal: np.ndarray) -> float:
        """How far a plane of outward normal ``normal`` moves in.  A turn about
        ``k`` moves a point perpendicular to ``k``, so along ``normal`` by at
        most its length times ``|normal x k|``; a box moves it by its support
        along ``normal``."""
        out = CORE_MARGIN
        for axis, moved in self.turns:
            out += moved * float(np.linalg.norm(np.cross(normal, axis)))
        for axes, half in self.boxes:
            out += float(np.abs(axes.T @ normal) @ np.asarray(half))
        return out


def _turns(poly: ConvexPolyhedron, centre: np.ndarray, axes: np.ndarray, angles) -> tuple:
    """Each turn of the ranges (about ``axes``' columns through ``centre``, within
    ``angles``) with a bound on how far it moves a point of ``poly``: a turn by
    at most ``a`` moves a point at distance ``r`` from the centre by at most
    ``2 r sin(a/2)``, and the turns compose keeping ``r``."""
    if not any(angles):
        return ()
    r = float(np.max(np.linalg.norm(poly.vertices - centre, axis=1)))
    return tuple((axes[:, k], 2.0 * r * math.sin(min(a, math.pi) / 2.0)) for k, a in enumerate(angles) if a > 0.0)


def _core(poly: ConvexPolyhedron, erosion: _Erosion) -> ConvexPolyhedron | None:
    """``poly`` with every plane moved in by the erosion's offset: inside every
    pose's piece (the module notes, 3).  None when nothing is left."""
    lo, hi = poly.bounds()
    out = box_polyhedron(lo, hi)
    for plane in poly.planes:
        n = plane[:3]
        out = out.clip(n, float(plane[3]) - erosion.offset(n), check_sliver=False)
        if out.is_empty:
            return None
    if out.is_empty or out.volume() <= 0.0:
        return None
    return out


def _core_source(piece) -> ConvexPolyhedron:
    """The material the core is cut from: the exact piece (a true cylinder's
    inscribed polygon, inside the true cylinder)."""
    return piece.polyhedron


def _moving_pieces(start: MotionStart, turn: bool) -> list[_PieceRanges]:
    """The hand and its load (V.2.1's cascade; the module notes, 1)."""
    world = start.world
    acc = world.manipulator.accuracy
    hand_error = Ranges(position=(acc, acc, acc)) if not turn else Ranges()
    table_axes = np.eye(3)
    out = []
    hand = Solid.from_part(world.manipulator.hand(start.opening), start.hand, name="HAND")
    for pc in hand.pieces:
        outer = position_volume([pc.outer], hand_error.position)
        erosion = _Erosion((), ((table_axes, hand_error.position),))
        out.append(_ranges("HAND", pc.label, pc, outer, _core(_core_source(pc), erosion)))
    hand_axes = start.hand.rotation
    grasp = np.asarray(start.grasp_axis, dtype=float)
    for name in world.carried_by("HAND"):
        placed = world.parts[name]
        u = placed.uncertainty
        ranges = Ranges(position=(u.position,) * 3, angles=(u.tilt, u.tilt, u.angle))
        frame = Frame(hand_axes, placed.pose.translation, check=False)
        solid = Solid.from_part(placed.part, placed.pose, name=name)
        boxes = [(hand_axes, ranges.position)]
        if start.grasp_range > 0.0:
            gframe = _frame_with_x(hand_axes @ grasp, placed.pose.translation)
            boxes.append((gframe.rotation, (start.grasp_range, 0.0, 0.0)))
        boxes.append((table_axes, hand_error.position))
        for pc in solid.pieces:
            turned = interaction_volume([pc.outer], Ranges(angles=ranges.angles), frame)
            outer = _minkowski_boxes(turned, boxes)
            turns = _turns(pc.polyhedron, placed.pose.translation, hand_axes, ranges.angles)
            core = _core(_core_source(pc), _Erosion(turns, tuple(boxes)))
            out.append(_ranges(name, pc.label, pc, outer, core))
    return out


def _minkowski_boxes(pieces, boxes) -> tuple[ConvexPolyhedron, ...]:
    """``pieces`` swept over the sum of the boxes (each ``(axes, half-widths)``),
    exact (:func:`lama.spatial.interaction.position_volume`, one hull per
    piece for every box whose axes are the table's up to order and sign, which
    add into one table-aligned box)."""
    aligned = np.zeros(3)
    rest = []
    for axes, half in boxes:
        a = np.abs(np.asarray(axes))
        if np.allclose(a @ a.T, np.eye(3)) and np.allclose(np.sort(a, axis=1)[:, :2], 0.0):
            aligned += a @ np.asarray(half)
        else:
            rest.append((axes, half))
    out = tuple(pieces)
    for axes, half in rest:
        if any(half):
            out = position_volume(out, half, Frame(np.asarray(axes), np.zeros(3), check=False))
    if aligned.any():
        out = position_volume(out, tuple(float(v) for v in aligned))
    return out


def _frame_with_x(x: np.ndarray, origin) -> Frame:
    x = x / float(np.linalg.norm(x))
    helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    y = np.cross(helper, x)
    y /= float(np.linalg.norm(y))
    return Frame(np.column_stack([x, y, np.cross(x, y)]), origin, check=False)


def _world_pieces(start: MotionStart, turn: bool) -> list[_PieceRanges]:
    """Every solid of the cell not carried by the hand, over its declared
    uncertainty (:func:`lama.spatial.uncertain.pose_uncertainty`); for a turn,
    also over the hand's positioning error (the module notes, 1)."""
    world = start.world
    carried = set(world.carried_by("HAND"))
    acc = world.manipulator.accuracy
    table_axes = np.eye(3)
    out = []
    for name, placed in world.placed_all().items():
        if name in carried:
            continue
        solid = Solid.from_part(placed.part, placed.pose, name=name)
        pu = pose_uncertainty(world, name)
        ranges = pu.ranges() if pu is not None else Ranges()
        centre = np.asarray(pu.centre if pu is not None else placed.pose.translation, dtype=float)
        frame = Frame.translation_only(centre)
        for pc in solid.pieces:
            outer = interaction_volume([pc.outer], ranges, frame)
            boxes = [(table_axes, ranges.position)]
            if turn:
                outer = position_volume(outer, (acc, acc, acc))
                boxes.append((table_axes, (acc, acc, acc)))
            turns = _turns(pc.polyhedron, centre, table_axes, ranges.angles)
            core = _core(_core_source(pc), _Erosion(turns, tuple(boxes)))
            out.append(_ranges(name, pc.label, pc, outer, core))
    return out


# --- times of impact ----------------------------------------------------------------


def _item(owner: str, label: str, poly: ConvexPolyhedron, group: int) -> Item:
    geometry = coal_adapter.convex(poly.vertices, poly.faces)
    return Item(owner, label, geometry, np.eye(3), np.zeros(3), np.array(poly.vertices, dtype=float), group)


class _Sweep:
    """The motion as the kinematic contact engine moves it: progress is the
    displacement (metres, or radians turned)."""

    def __init__(self, start: MotionStart, motion: HandMotion):
        self.motion = motion
        self.length = motion.length
        if motion.kind == TRANSLATION:
            self.group = GroupMotion(np.asarray(motion.direction), np.zeros(3), np.zeros(3))
            self.rotating = False
        else:
            sign = 1.0 if motion.amount > 0 else -1.0
            self.group = GroupMotion(np.zeros(3), sign * start.hand.axis(2), start.hand.translation.copy())
            self.rotating = True
        res = start.world.manipulator.resolution
        self.probe = max(res * PROBE_FRACTION, 10.0 * CONTACT_GAP)
        self.scene = Scene([], {_MOVING: self.group}, self.probe, self.rotating)

    def step(self, mover: Item) -> float:
        """The probe step (progress) of a turn for ``mover``: no point moves
        further than the probe length in it; 0 for a translation."""
        if not self.rotating:
            return 0.0
        bound = self.group.speed_bound(mover)
        return self.probe / bound if bound > 0.0 else 0.0

    def first_touch(self, mover: Item, other: Item, s_max: float) -> float:
        """The least progress in ``[0, s_max]`` at which the pair touches (0 when
        it touches at the start); inf when never."""
        if not _boxes_meet(self._swept(mover, s_max), (other.lo, other.hi), 2.0 * self.scene.touch):
            return math.inf
        d, _n, _p = self.scene.distance(mover, other, 0.0)
        if d <= CONTACT_GAP:
            return 0.0
        return self.scene.toi(mover, other, s_max)

    def _swept(self, item: Item, s_max: float):
        if not self.rotating:
            end = self.group.velocity * s_max
            return np.minimum(item.lo, item.lo + end), np.maximum(item.hi, item.hi + end)
        grow = self.group.speed_bound(item) * s_max
        return item.lo - grow, item.hi + grow

    def swept_box(self, poly: ConvexPolyhedron, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
        """Table-aligned bounds of ``poly`` moved over progress ``[a, b]``."""
        return self.points_box(poly.vertices, a, b)

    def points_box(self, v: np.ndarray, a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
        """Table-aligned bounds of the hull of points ``v`` moved over progress ``[a, b]``."""
        if not self.rotating:
            u = self.group.velocity
            pts = np.vstack([v + u * a, v + u * b])
            return pts.min(axis=0), pts.max(axis=0)
        n = max(2, int(math.ceil((b - a) / 0.05)) + 1)
        pts = []
        for s in np.linspace(a, b, n):
            R, t = self.group.delta(float(s))
            pts.append(v @ R.T + t)
        pts = np.vstack(pts)
        # chords between samples lie inside the arc's hull up to the sagitta r (1 - cos(h/2))
        r = float(np.max(np.linalg.norm(v - self.group.c, axis=1)))
        grow = r * (1.0 - math.cos((b - a) / (n - 1) / 2.0)) if n > 1 else 0.0
        return pts.min(axis=0) - grow, pts.max(axis=0) + grow


def _boxes_meet(a, b, margin: float) -> bool:
    return bool(np.all(a[0] - margin <= b[1]) and np.all(b[0] - margin <= a[1]))


# --- desired contacts -------------------------------------------------------------------


def _contact_refs(relation: Relation | None) -> list[tuple[Ref, Ref]]:
    """The feature pairs a SUCH-THAT asks to touch (through AND, OR, PARTLY, ALMOST)."""
    if relation is None:
        return []
    if relation.kind in CONTACT_RELATIONS:
        refs = [a for a in relation.args if isinstance(a, Ref)]
        return [(refs[0], refs[1])] if len(refs) >= 2 else []
    if relation.kind in _PASS_THROUGH:
        return [p for a in relation.args if isinstance(a, Relation) for p in _contact_refs(a)]
    return []


def _feature_box(feature) -> tuple[np.ndarray, np.ndarray]:
    if isinstance(feature, Face):
        f = feature.frame
        if feature.radius > 0.0:
            hu = hv = feature.radius
        else:
            hu, hv = feature.half_extent
        local = np.array([[sx * hu, sy * hv, 0.0] for sx in (-1, 1) for sy in (-1, 1)])
        pts = f.apply(local)
        return pts.min(axis=0), pts.max(axis=0)
    if isinstance(feature, CurvedSide):
        b = TrueCylinder(feature.radius, 2.0 * feature.half_length, feature.frame).bounds()
        return b[0], b[1]
    if isinstance(feature, Center):
        p = feature.frame.translation
        return p, p
    raise ValueError(f"expected a face, a side or a centre, found {feature!r}")


def _ref_covers(world: World, ref: Ref, solid: str, label: str, region: AlignedBox, place) -> bool:
    """Whether a contact of ``solid``'s piece ``label`` within ``region`` is one
    with the feature ``ref`` names: the same solid, the same primitive (for a
    positive one; a hole's host pieces for a negative one), and the region
    within :data:`FEATURE_REACH` of the named primitive or feature where it
    can be (``place``: the table-aligned bounds of a box's corners wherever the
    solid can be over the contact's interval)."""
    if not ref.path or ref.path[0] != solid:
        return False
    resolved, pose = world.resolve(ref.path)
    box = (np.asarray(region.lo), np.asarray(region.hi))
    if resolved.obj is not None:
        obj = resolved.obj
        if not obj.negative and obj.name != label:
            return False
        shape = obj.polyhedron().transformed(pose)
        if not _boxes_meet(box, place(*shape.bounds()), FEATURE_REACH):
            return False
    feature = resolved.world_feature(pose)
    if feature is not None:
        return _boxes_meet(box, place(*_feature_box(feature)), FEATURE_REACH)
    return True


def _corners(lo, hi) -> np.ndarray:
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])


def _desired_features(world: World, pairs, key, region: AlignedBox, sweep: "_Sweep", earliest: float,
                      latest: float, reach: tuple[float, float]) -> tuple[str, ...]:
    """The SUCH-THAT's feature pairs this contact makes (the moving side's
    features carried over the contact's interval; each side grown by how far
    its interaction volume reaches past it)."""
    moving, mpiece, other, opiece = key

    def moved(lo, hi):
        pts = _corners(lo, hi)
        a, b = sweep.points_box(pts, earliest, latest)
        return a - reach[0], b + reach[0]

    def still(lo, hi):
        return np.asarray(lo) - reach[1], np.asarray(hi) + reach[1]

    out = []
    for a, b in pairs:
        for m, w in ((a, b), (b, a)):
            if (_ref_covers(world, m, moving, mpiece, region, moved)
                    and _ref_covers(world, w, other, opiece, region, still)):
                out.append(f"{m} {w}")
    return tuple(dict.fromkeys(out))


# --- the history ------------------------------------------------------------------------


@dataclass
class _Hit:
    moving: str
    mpiece: str
    world: str
    wpiece: str
    earliest: float
    core: float  # the cores' first touch (inf: none)
    pieces: tuple[_PieceRanges, _PieceRanges]


def contact_history(start: MotionStart, motion: HandMotion) -> ContactHistory:
    """The contact history of ``motion`` from ``start`` (thesis V.2.2; the module
    notes and docs/feedback.md).

    Every potential contact is a pair (moving solid and primitive, world solid
    and primitive) with the interval of displacements, from the motion's
    start, at which the motion -- guarded, so stopping at its first contact --
    can stop on it; latest displacements are capped at the motion's length.
    """
    sweep = _Sweep(start, motion)
    turn = sweep.rotating
    movers = _moving_pieces(start, turn)
    statics = _world_pieces(start, turn)
    L = sweep.length

    def items(pieces, group):
        outer, core = [], []
        for k, p in enumerate(pieces):
            outer.append([_item(p.solid, p.label, q, group) for q in p.outer])
            core.append(None if p.core is None else _item(p.solid, p.label, p.core, group))
        return outer, core

    m_outer, m_core = items(movers, _MOVING)
    s_outer, s_core = items(statics, FIXED)

    hits: list[_Hit] = []
    for i, mp in enumerate(movers):
        for j, wp in enumerate(statics):
            earliest = math.inf
            for a in m_outer[i]:
                for b in s_outer[j]:
                    t = sweep.first_touch(a, b, min(L, earliest))
                    if t < earliest:
                        earliest = max(0.0, t - sweep.step(a))
            if earliest > L:
                continue
            core = math.inf
            a, b = m_core[i], s_core[j]
            if a is not None and b is not None:
                t = sweep.first_touch(a, b, L)
                if t <= L:
                    core = t + (sweep.step(a) if turn else LATEST_SLACK_LENGTH)
            hits.append(_Hit(mp.solid, mp.label, wp.solid, wp.label, earliest, core, (mp, wp)))

    stop = min([L] + [h.core for h in hits])
    keyed: dict[tuple[str, str, str, str], list[_Hit]] = {}
    for h in hits:
        if h.earliest > stop:
            continue  # everything has certainly stopped the motion before it
        keyed.setdefault((h.moving, h.mpiece, h.world, h.wpiece), []).append(h)

    pairs = _contact_refs(motion.such_that)
    raw = []
    for key, group in keyed.items():
        earliest = min(h.earliest for h in group)
        latest = min(stop, min(h.core for h in group))
        latest = max(latest, earliest)
        lo, hi = np.full(3, math.inf), np.full(3, -math.inf)
        for h in group:
            mp, wp = h.pieces
            late = min(stop, h.core, L)
            for q in mp.outer:
                slo, shi = sweep.swept_box(q, h.earliest, max(late, h.earliest))
                for w in wp.outer:
                    wlo, whi = w.bounds()
                    clo = np.maximum(slo, wlo) - FEATURE_REACH
                    chi = np.minimum(shi, whi) + FEATURE_REACH
                    if np.all(clo <= chi):
                        lo, hi = np.minimum(lo, clo), np.maximum(hi, chi)
        region = AlignedBox(tuple(float(v) for v in lo), tuple(float(v) for v in hi))
        certain = min(h.core for h in group)
        reach = (max(h.pieces[0].reach for h in group), max(h.pieces[1].reach for h in group))
        raw.append((key, earliest, latest, certain, region, reach))

    contacts = []
    for key, earliest, latest, certain, region, reach in raw:
        classes = set()
        features = (_desired_features(start.world, pairs, key, region, sweep, earliest, latest, reach)
                    if pairs else ())
        classes.add(DESIRED if features else ACCIDENTAL)
        for other in raw:
            okey, oe, ol = other[0], other[1], other[2]
            if okey is key or (okey[2], okey[3]) == (key[2], key[3]):
                continue
            if max(earliest, oe) <= min(latest, ol):
                classes.add(AMBIGUOUS)
                break
        others_earliest = min([o[1] for o in raw if o[0] != key], default=math.inf)
        if certain <= L and certain <= others_earliest:
            classes.add(UNAVOIDABLE)
        contacts.append(PotentialContact(key[0], key[1], key[2], key[3], float(earliest), float(latest),
                                         frozenset(classes), region, features))
    notes = ()
    return ContactHistory(motion, tuple(contacts), float(stop), notes)


__all__ = ["CONTACT_RELATIONS", "contact_history"]
