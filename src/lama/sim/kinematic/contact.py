"""The kinematic backend's contact engine: the scene of one motion, its pieces'
first contact (time of impact), and the contacts touching at a state.

A motion's :class:`Scene` holds every convex piece of the cell and the hand
(:class:`Item`, coal shapes of :class:`lama.spatial.intersection.Solid`,
their signed distances through :mod:`lama.spatial.coal_adapter`),
each in a group that moves rigidly (:class:`GroupMotion`, per unit of the
motion's progress) or stays still (:data:`FIXED`).  :func:`first_contact` is
the least progress at which a moving piece touches something it moves toward:
exact for translations (:func:`toi_translation`: Newton's method on the
convex signed distance), by conservative advancement when something rotates
(:func:`toi_general`, Mirtich's).  Touching is a gap of at most
:data:`CONTACT_GAP` (:mod:`lama.sim.kinematic`, "Rigid stops").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from lama.geometry.frame import rot_axis
from lama.spatial import coal_adapter
from lama.tolerances import NORMAL_SNAP, OVERLAP_EPS, SLOPE_EPS

#: Two solids at most this far apart (metres) touch: a motion toward the other
#: stops, a motion along it slides.  Equal to the spatial model's touching band.
CONTACT_GAP = OVERLAP_EPS
# SLOPE_EPS, PROBE_FRACTION and NORMAL_SNAP: see lama.tolerances.
#: Newton iterations per pair before the contact is taken where the iteration stands.
MAX_NEWTON = 64
#: Bodies whose pieces slide on each other by design (fingers under the wrist,
#: the vise's jaw on its base): their own pieces are never a contact.
MECHANISMS = frozenset(("HAND", "VISE"))
#: The group of the pieces that do not move.
FIXED = -1


class Item:
    """One convex piece: its coal shape at pose (R, t) and its outer vertices."""

    __slots__ = ("owner", "label", "geometry", "R", "t", "verts", "group", "lo", "hi", "reach")

    def __init__(self, owner: str, label: str, geometry, R: np.ndarray, t: np.ndarray, verts: np.ndarray, group: int):
        self.owner = owner
        self.label = label
        self.geometry = geometry
        self.R = R
        self.t = t
        self.verts = verts
        self.group = group
        self.lo = verts.min(axis=0)
        self.hi = verts.max(axis=0)
        self.reach = 0.0

    def moved(self, Rd: np.ndarray, td: np.ndarray) -> None:
        self.R = Rd @ self.R
        self.t = Rd @ self.t + td
        self.verts = self.verts @ Rd.T + td
        self.lo = self.verts.min(axis=0)
        self.hi = self.verts.max(axis=0)


@dataclass
class GroupMotion:
    """A group's rigid motion per unit of progress: velocity ``v``, angular
    velocity ``w`` (axis times rate) about the point ``c``, and a slide ``b``
    carried by the rotation (a finger sliding along the turning hand's x, a jaw
    along the turning vise's y): a point ``p`` goes to
    ``Rd(s) (p - c + b s) + c + v s``."""

    v: np.ndarray
    w: np.ndarray
    c: np.ndarray
    b: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def translating(self) -> bool:
        return not np.any(self.w)

    @property
    def velocity(self) -> np.ndarray:
        """A translating group's velocity."""
        return self.v + self.b

    def delta(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        rate = float(np.linalg.norm(self.w))
        if rate == 0.0 or s == 0.0:
            return np.eye(3), (self.v + self.b) * s
        Rd = rot_axis(self.w / rate, rate * s)
        return Rd, self.c + self.v * s + Rd @ (self.b * s - self.c)

    def speed_bound(self, item: Item) -> float:
        """An upper bound on any point of ``item``'s speed over the rest of the motion."""
        rate = float(np.linalg.norm(self.w))
        slide = float(np.linalg.norm(self.b))
        if rate == 0.0:
            return float(np.linalg.norm(self.v + self.b))
        radius = float(np.max(np.linalg.norm(item.verts - self.c, axis=1))) + slide
        return float(np.linalg.norm(self.v)) + slide + rate * radius

    def point_velocity(self, p: np.ndarray) -> np.ndarray:
        """The velocity of the point ``p`` now."""
        return self.v + self.b + np.cross(self.w, p - self.c)


STILL = GroupMotion(np.zeros(3), np.zeros(3), np.zeros(3))


@dataclass
class Contact:
    """A touching pair at the present state: ``normal`` from ``other`` to ``mover``."""

    mover: Item
    other: Item
    gap: float
    normal: np.ndarray
    point: np.ndarray


class Scene:
    """The items of one motion and the groups' motions."""

    def __init__(self, items: list[Item], motions: dict[int, GroupMotion], probe: float, rotating: bool):
        self.items = items
        self.motions = motions
        self.probe = probe
        #: The gap within which a pair touches: CONTACT_GAP for translations, the
        #: probe length when something rotates (contacts are located to it).
        self.touch = max(probe, CONTACT_GAP) if rotating else CONTACT_GAP
        self._signed = coal_adapter.SignedDistance()

    def motion(self, group: int) -> GroupMotion:
        return self.motions.get(group, STILL)

    def moving(self) -> list[Item]:
        out = []
        for item in self.items:
            m = self.motions.get(item.group)
            if m is not None and (m.v.any() or m.w.any() or m.b.any()):
                out.append(item)
        return out

    def _pose(self, item: Item, s: float):
        if s == 0.0 or item.group == FIXED:
            return item.R, item.t
        Rd, td = self.motion(item.group).delta(s)
        return Rd @ item.R, Rd @ item.t + td

    def distance(self, mover: Item, other: Item, s: float):
        """(signed distance, normal from other to mover, point on mover) at progress ``s``."""
        Rm, tm = self._pose(mover, s)
        Ro, to = self._pose(other, s)
        d = self._signed(other.geometry, coal_adapter.placement(Ro, to), mover.geometry, coal_adapter.placement(Rm, tm))
        return d, self._signed.normal(), self._signed.nearest_points()[1]

    def pairs(self, s_max: float) -> list[tuple[Item, Item]]:
        """Pairs (mover, other) whose bounds swept over [0, s_max] come within CONTACT_GAP."""
        movers = self.moving()
        if not movers:
            return []
        lo = np.array([i.lo for i in self.items])
        hi = np.array([i.hi for i in self.items])
        swept_lo, swept_hi = lo.copy(), hi.copy()
        index = {id(i): k for k, i in enumerate(self.items)}
        for item in movers:
            k = index[id(item)]
            m = self.motion(item.group)
            if m.translating:
                end = m.velocity * s_max
                swept_lo[k] = np.minimum(lo[k], lo[k] + end)
                swept_hi[k] = np.maximum(hi[k], hi[k] + end)
            else:
                grow = m.speed_bound(item) * s_max
                swept_lo[k] = lo[k] - grow
                swept_hi[k] = hi[k] + grow
        margin = 2.0 * self.touch
        out = []
        seen = set()
        for item in movers:
            k = index[id(item)]
            close = np.all((swept_lo[k] - margin <= swept_hi) & (swept_lo <= swept_hi[k] + margin), axis=1)
            for j in np.nonzero(close)[0]:
                other = self.items[j]
                if other.group == item.group or (other.owner == item.owner and other.owner in MECHANISMS):
                    continue
                key = (min(id(item), id(other)), max(id(item), id(other)))
                if key in seen:
                    continue
                seen.add(key)
                out.append((item, other))
        return out

    def relative(self, mover: Item, other: Item) -> GroupMotion | None:
        """The pair's relative translation velocity, or None when either rotates."""
        a, b = self.motion(mover.group), self.motion(other.group)
        if not (a.translating and b.translating):
            return None
        return GroupMotion(a.velocity - b.velocity, np.zeros(3), np.zeros(3))

    def toi(self, mover: Item, other: Item, s_max: float) -> float:
        rel = self.relative(mover, other)
        if rel is not None:
            return toi_translation(self, mover, other, rel.v, s_max)
        bound = self.motion(mover.group).speed_bound(mover) + self.motion(other.group).speed_bound(other)
        return toi_general(self, mover, other, bound, s_max)

    def advance(self, s: float) -> None:
        """Move every group by progress ``s``."""
        if s <= 0.0:
            return
        deltas = {g: m.delta(s) for g, m in self.motions.items()}
        for item in self.items:
            if item.group in deltas:
                item.moved(*deltas[item.group])

    def contacts(self, pairs) -> list[Contact]:
        """Every pair touching now."""
        out = []
        for mover, other in pairs:
            if not near(mover, other, 2.0 * self.touch):
                continue
            d, n, p = self.distance(mover, other, 0.0)
            if d <= self.touch:
                out.append(Contact(mover, other, d, snap(n), p))
        return out

    def approach(self, contact: Contact) -> float:
        """The rate (per unit progress) at which a touching pair closes (> 0: closing)."""
        rel = self.relative(contact.mover, contact.other)
        if rel is not None:
            return -float(contact.normal @ rel.v)
        a, b = self.motion(contact.mover.group), self.motion(contact.other.group)
        return -float(contact.normal @ (a.point_velocity(contact.point) - b.point_velocity(contact.point)))

    def touching(self, a: list[Item], b: list[Item]) -> bool:
        """Whether any piece of ``a`` touches (or overlaps) any piece of ``b``."""
        for i in a:
            for j in b:
                if near(i, j, 2.0 * self.touch) and self.distance(i, j, 0.0)[0] <= self.touch:
                    return True
        return False


def is_finger(item: Item) -> bool:
    return item.owner == "HAND" and item.label.startswith("FINGER")


def near(a: Item, b: Item, margin: float) -> bool:
    return bool(np.all(a.lo - margin <= b.hi) and np.all(b.lo - margin <= a.hi))


def snap(n: np.ndarray) -> np.ndarray:
    n = np.where(np.abs(n) < NORMAL_SNAP, 0.0, n)
    norm = float(np.linalg.norm(n))
    return n / norm if norm > 0 else n


def toi_translation(scene: Scene, mover: Item, other: Item, w: np.ndarray, s_max: float) -> float:
    """First progress in [0, s_max] at which the pair touches while closing; inf if never.

    The signed distance of two convex pieces along a straight relative
    translation is convex in the progress, so its tangent lies below it:
    Newton's steps from the start approach the first root from below and
    never pass it, and a pair not closing at the start never closes.
    """
    speed = float(np.linalg.norm(w))
    if speed == 0.0:
        return math.inf
    s = 0.0
    for _ in range(MAX_NEWTON):
        d, n, _p = scene.distance(mover, other, s)
        slope = float(n @ w)
        if d <= CONTACT_GAP:
            return s if slope < -SLOPE_EPS * speed else math.inf
        if slope >= -SLOPE_EPS * speed:
            return math.inf
        s_next = s + (d - CONTACT_GAP / 2.0) / (-slope)
        if s_next > s_max:
            return math.inf
        s = s_next
    return s


def toi_general(scene: Scene, mover: Item, other: Item, bound: float, s_max: float) -> float:
    """First progress at which a pair, one of them rotating, comes into contact.

    Conservative advancement (Mirtich's): with ``n`` the separating direction of
    the closest points, the slab between the pieces along the fixed ``n``
    separates them while its width, the distance ``d`` at the start, shrinks by
    at most ``mu`` per unit progress (the largest closing speed of any point
    along ``n``), so a step of ``d / mu`` is safe.  A touching pair whose
    ``mu`` cannot close the slab by OVERLAP_EPS over the rest of the motion (a
    face turning in its own plane) never meets; otherwise it is probed by steps
    moving no point further than the probe length, and a probe that penetrates
    by more than OVERLAP_EPS marks the contact (located to the probe length).
    ``bound``: the fastest point's speed, for the probe step.
    """
    if bound <= 0.0:
        return math.inf
    h = scene.probe / bound
    a, b = scene.motion(mover.group), scene.motion(other.group)
    s = 0.0
    while s < s_max:
        d, n, _p = scene.distance(mover, other, s)
        n = snap(n)
        mu = closing_bound(a, mover, n) + closing_bound(b, other, -n)
        if d <= scene.touch:
            if mu * (s_max - s) <= OVERLAP_EPS / 2.0:
                return math.inf
            s_next = min(s + h, s_max)
            if scene.distance(mover, other, s_next)[0] < -OVERLAP_EPS:
                return s
            s = s_next
            continue
        if mu <= 0.0:
            return math.inf
        s += (d - scene.touch / 2.0) / mu
    return math.inf


def closing_bound(m: GroupMotion, item: Item, n: np.ndarray) -> float:
    """The largest speed, per unit progress, at which a point of ``item`` moves
    against ``n`` (toward the other piece) anywhere in the rest of the motion:
    ``|v . n|`` plus ``|n x w|`` times the piece's largest distance from the
    rotation axis (which the rotation does not change), each grown by the
    slide ``|b|`` (at most ``|b|`` over a unit of progress)."""
    rate = float(np.linalg.norm(m.w))
    slide = float(np.linalg.norm(m.b))
    if rate == 0.0:
        return abs(float((m.v + m.b) @ n))
    mu = abs(float(m.v @ n)) + slide
    axis = m.w / rate
    offsets = item.verts - m.c  # the distance from the axis changes by at most the slide
    radial = offsets - np.outer(offsets @ axis, axis)
    return mu + float(np.linalg.norm(np.cross(n, m.w))) * (float(np.max(np.linalg.norm(radial, axis=1))) + slide)


def first_contact(scene: Scene, s_max: float) -> tuple[float, list]:
    pairs = scene.pairs(s_max)
    best = math.inf
    for mover, other in pairs:
        t = scene.toi(mover, other, min(s_max, best))
        if t < best:
            best = t
    return best, pairs
