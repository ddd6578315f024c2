"""The kinematic backend: LLAMA's motions on exact geometry, without dynamics.

DESIGN.md 10: a backend of :class:`lama.sim.protocol.ManipulatorBackend` over a
:class:`lama.spatial.world.World`.  The hand is the thesis's disembodied hand
(IV.5, :meth:`lama.spatial.world.Manipulator.hand`): a wrist and two fingers;
the parts it holds move with it (``World.attach`` / ``World.moved``).  The
vise's jaws (VG) and its rotation about the table's y axis (VRY) move the
vise and the parts it clamps.  Collisions are decided by coal's signed
distance between the convex pieces of :class:`lama.spatial.intersection.Solid`
(true cylinders, circumscribed bores), the project's one collision model.

The model (deterministic; every constant below is documented):

- *Rigid stops.*  A motion moves its solids until one of them first touches
  something it moves toward.  Touching is a gap of at most
  :data:`CONTACT_GAP`; moving along a surface one already touches (a part
  held on the table and slid over it) is not moving toward it.  For a
  translation the first contact is found exactly: for two convex pieces the
  signed distance along a straight translation is a convex function of the
  distance travelled, so Newton's method from the start never passes the
  root, and a pair whose distance is not decreasing at the start never meets
  (:func:`_toi_translation`).  For a rotation the first contact is found by
  conservative advancement on the signed distance, bounded by the fastest
  closing speed along the separating direction (Mirtich's), and located to
  within :data:`PROBE_FRACTION` of the manipulator's RESOLUTION
  (:func:`_toi_general`).
- *Quasi-static force.*  Away from contact every reading is 0 (no gravity,
  no inertia) except the squeeze of a grip (or vise) that holds a part.  At a
  rigid stop the force rises from 0: the hand pushes along the sum of the
  blocking contacts' normals (so a guard on the moving axis reads exactly its
  threshold at a face normal to the motion; an oblique face shares the force
  between axes); a rotation, a grip or the vise pushes about or along its own
  axis.  The wrist's torque is that force's about the hand's origin, applied
  at the mean of coal's witness
  points of the blocking contacts (one point per touching pair of pieces; for
  a face contact, one point of the face).  The motion ends by FORCE at the
  least force at which its WHILE condition fails, its WITH push force is
  reached, or a wrist reading or the moving axis's own reading reaches
  EMERGENCY-STOP (a grip's steady squeeze on a held part does not count); the
  readings reported are those at that force (the threshold).  If none of
  these happens below :data:`MAX_FORCE`, the servo's limit, the motion stalls
  there and ends by TIME after :data:`STALL_TIME` seconds (thesis V.3.2).  A
  motion whose WHILE condition fails at its start does not move: FORCE, no
  displacement, no time.
- *Compliance* (WITH (YFORCE = 0.) while X moves: Y complies).  An axis told to
  hold a force of 0 is free: contacts move it, nothing else does, and it
  carries no force.  When a contact would block the motion, the hand's
  velocity over the complying axes is changed to the least one that keeps
  every touching contact from closing (a small quadratic programme solved
  exactly by active sets), so the hand slides along inclined surfaces and
  chamfers and stays where it was pushed; if no such velocity exists (a face
  square to the motion, a jam) the motion is blocked and the force rises as
  above.  An axis told to hold a non-zero force f presses: before the motion
  and every :data:`PRESS_SEGMENT_RESOLUTIONS` resolutions of travel it moves
  in the direction of f's sign until it touches (at most to its limit), then
  complies as a free axis; it reads f while it touches and 0 when there is
  nothing to press on.  A complying axis stops at its limit as at a wall.
  Compliance is modelled for the hand's X Y Z during hand translations only.
- *Grip.*  Closing G moves the fingers toward each other.  A finger that meets
  a free part (one held by nothing) pushes it along (a centring grasp); when
  the part meets the other finger the grip is squeezing it: the force rises
  as at any stop and, when the motion ends by FORCE or TIME, the part is held
  (attached to the HAND) with that squeeze, which GFORCE then reads.  Closing
  on nothing stops at 0, the minimum, by POSITION.  Opening G releases every
  part the hand holds; a released part stays where it is (no gravity).  The
  vise's VG does the same with its moving jaw against the fixed jaw (parts
  clamped are held by the VISE); VRY turns the jaws and what they clamp about
  the table's y axis through the vise's grip frame, while the base stays on
  the table and is no obstacle to what the jaws turn.  A hand motion does not
  push parts: a part in the way is a rigid stop.  The hand's own pieces (the
  fingers slide under the wrist) and the vise's never collide with each other.
- *Limits.*  A target of X Y Z R or VRY beyond its limit is refused
  (:class:`~lama.sim.protocol.MotionRejected`) before anything moves; G and VG
  targets are clamped to their range (fingers close fully, open fully).  A
  force-driven motion with no distance pushes at most to the axis's limit.
- *Time.*  A motion takes its longest axis's travel over that axis's speed
  (:data:`SPEED_TRANSLATION`, :data:`SPEED_ROTATION`, :data:`SPEED_GRIP`),
  plus :data:`STALL_TIME` when it ends by TIME.
- Not modelled: rotating and gripping at once, moving the hand and the vise
  at once (both refused), rotations other than R and VRY, friction, pushing by
  the hand, the manipulator's ACCURACY (positions are exact; the physics
  backend samples errors).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from itertools import combinations
from typing import Mapping

import coal
import numpy as np

from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_axis, rot_y, rot_z
from lama.geometry.primitives import Cuboid
from lama.sim.protocol import (
    AXIS_FIELD,
    DEFAULT_REACH_Z,
    DEFAULT_START_HEIGHT,
    ManipulatorViews,
    axis_limits,
    default_start,
    FORCE_EQ_TOL,
    FORCE_FIELDS,
    AllOf,
    Condition,
    Forces,
    MotionCommand,
    MotionRejected,
    MotionResult,
    Termination,
    thresholds,
)
from lama.spatial.intersection import Solid
from lama.spatial.world import INCH, Placed, World
from lama.tolerances import LENGTH_EPS, NORMAL_SNAP, OVERLAP_EPS, PROBE_FRACTION, SLOPE_EPS

# --- the model's constants (new tolerances of this package; see the module notes) ---------

#: Two solids at most this far apart (metres) touch: a motion toward the other
#: stops, a motion along it slides.  Equal to the spatial model's touching band.
CONTACT_GAP = OVERLAP_EPS
# SLOPE_EPS, PROBE_FRACTION and NORMAL_SNAP: see lama.tolerances.
#: The servo's largest force (newtons) or torque (newton-metres): a stalled
#: motion whose tests never trip ends by TIME at this reading.
MAX_FORCE = 50.0
#: Seconds without perceptible motion after which a stalled motion is aborted
#: (the thesis's TIME termination, V.3.2).
STALL_TIME = 1.0
#: Speeds: metres a second for X Y Z, radians a second for R and VRY, metres a
#: second for G and VG.
SPEED_TRANSLATION = 1.0 * INCH
SPEED_ROTATION = 0.5
SPEED_GRIP = 1.0 * INCH
#: A pressing axis (WITH (YFORCE = f), f not 0) seeks contact again after this
#: many resolutions of the moving axes' travel.
PRESS_SEGMENT_RESOLUTIONS = 10
#: Contact events a compliant motion may meet before it is taken as jammed.
MAX_EVENTS = 200
#: Newton iterations per pair before the contact is taken where the iteration stands.
MAX_NEWTON = 64
# DEFAULT_START_HEIGHT and DEFAULT_REACH_Z: shared by the backends, in lama.sim.protocol.

_HAND_AXES = ("X", "Y", "Z", "R", "G")
#: Bodies whose pieces slide on each other by design (fingers under the wrist,
#: the vise's jaw on its base): their own pieces are never a contact.
_MECHANISMS = frozenset(("HAND", "VISE"))
_VISE_AXES = ("VRY", "VG")
_FIXED = -1


def _request():
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    req.gjk_tolerance = LENGTH_EPS
    req.epa_tolerance = LENGTH_EPS
    return req


# --- the scene: convex pieces in groups that move together --------------------------------


class _Item:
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
class _GroupMotion:
    """A group's rigid motion per unit of progress: velocity ``v``, angular
    velocity ``w`` (axis times rate) about the point ``c``."""

    v: np.ndarray
    w: np.ndarray
    c: np.ndarray

    @property
    def translating(self) -> bool:
        return not np.any(self.w)

    def delta(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        rate = float(np.linalg.norm(self.w))
        if rate == 0.0 or s == 0.0:
            return np.eye(3), self.v * s
        Rd = rot_axis(self.w / rate, rate * s)
        return Rd, self.c + self.v * s - Rd @ self.c

    def speed_bound(self, item: _Item) -> float:
        """An upper bound on any point of ``item``'s speed."""
        rate = float(np.linalg.norm(self.w))
        if rate == 0.0:
            return float(np.linalg.norm(self.v))
        radius = float(np.max(np.linalg.norm(item.verts - self.c, axis=1)))
        return float(np.linalg.norm(self.v)) + rate * radius


_STILL = _GroupMotion(np.zeros(3), np.zeros(3), np.zeros(3))


@dataclass
class _Contact:
    """A touching pair at the present state: ``normal`` from ``other`` to ``mover``."""

    mover: _Item
    other: _Item
    gap: float
    normal: np.ndarray
    point: np.ndarray


class _Scene:
    """The items of one motion and the groups' motions."""

    def __init__(self, items: list[_Item], motions: dict[int, _GroupMotion], probe: float, rotating: bool):
        self.items = items
        self.motions = motions
        self.probe = probe
        #: The gap within which a pair touches: CONTACT_GAP for translations, the
        #: probe length when something rotates (contacts are located to it).
        self.touch = max(probe, CONTACT_GAP) if rotating else CONTACT_GAP
        self.req = _request()
        self.res = coal.DistanceResult()

    def motion(self, group: int) -> _GroupMotion:
        return self.motions.get(group, _STILL)

    def moving(self) -> list[_Item]:
        out = []
        for item in self.items:
            m = self.motions.get(item.group)
            if m is not None and (m.v.any() or m.w.any()):
                out.append(item)
        return out

    def _pose(self, item: _Item, s: float):
        if s == 0.0 or item.group == _FIXED:
            return item.R, item.t
        Rd, td = self.motion(item.group).delta(s)
        return Rd @ item.R, Rd @ item.t + td

    def distance(self, mover: _Item, other: _Item, s: float):
        """(signed distance, normal from other to mover, point on mover) at progress ``s``."""
        Rm, tm = self._pose(mover, s)
        Ro, to = self._pose(other, s)
        self.res.clear()
        d = coal.distance(
            other.geometry, coal.Transform3s(Ro, to), mover.geometry, coal.Transform3s(Rm, tm), self.req, self.res
        )
        return float(d), np.array(self.res.normal, dtype=float), np.array(self.res.getNearestPoint2(), dtype=float)

    def pairs(self, s_max: float) -> list[tuple[_Item, _Item]]:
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
                end = m.v * s_max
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
            near = np.all((swept_lo[k] - margin <= swept_hi) & (swept_lo <= swept_hi[k] + margin), axis=1)
            for j in np.nonzero(near)[0]:
                other = self.items[j]
                if other.group == item.group or (other.owner == item.owner and other.owner in _MECHANISMS):
                    continue
                key = (min(id(item), id(other)), max(id(item), id(other)))
                if key in seen:
                    continue
                seen.add(key)
                out.append((item, other))
        return out

    def relative(self, mover: _Item, other: _Item) -> _GroupMotion | None:
        """The pair's relative translation velocity, or None when either rotates."""
        a, b = self.motion(mover.group), self.motion(other.group)
        if not (a.translating and b.translating):
            return None
        return _GroupMotion(a.v - b.v, np.zeros(3), np.zeros(3))

    def toi(self, mover: _Item, other: _Item, s_max: float) -> float:
        rel = self.relative(mover, other)
        if rel is not None:
            return _toi_translation(self, mover, other, rel.v, s_max)
        bound = self.motion(mover.group).speed_bound(mover) + self.motion(other.group).speed_bound(other)
        return _toi_general(self, mover, other, bound, s_max)

    def advance(self, s: float) -> None:
        """Move every group by progress ``s``."""
        if s <= 0.0:
            return
        deltas = {g: m.delta(s) for g, m in self.motions.items()}
        for item in self.items:
            if item.group in deltas:
                item.moved(*deltas[item.group])

    def contacts(self, pairs) -> list[_Contact]:
        """Every pair touching now."""
        out = []
        for mover, other in pairs:
            if not _near(mover, other, 2.0 * self.touch):
                continue
            d, n, p = self.distance(mover, other, 0.0)
            if d <= self.touch:
                out.append(_Contact(mover, other, d, _snap(n), p))
        return out

    def approach(self, contact: _Contact) -> float:
        """The rate (per unit progress) at which a touching pair closes (> 0: closing)."""
        rel = self.relative(contact.mover, contact.other)
        if rel is not None:
            return -float(contact.normal @ rel.v)
        a, b = self.motion(contact.mover.group), self.motion(contact.other.group)
        va = a.v + np.cross(a.w, contact.point - a.c)
        vb = b.v + np.cross(b.w, contact.point - b.c)
        return -float(contact.normal @ (va - vb))

    def touching(self, a: list[_Item], b: list[_Item]) -> bool:
        """Whether any piece of ``a`` touches (or overlaps) any piece of ``b``."""
        for i in a:
            for j in b:
                if _near(i, j, 2.0 * self.touch) and self.distance(i, j, 0.0)[0] <= self.touch:
                    return True
        return False


def _is_finger(item: _Item) -> bool:
    return item.owner == "HAND" and item.label.startswith("FINGER")


def _near(a: _Item, b: _Item, margin: float) -> bool:
    return bool(np.all(a.lo - margin <= b.hi) and np.all(b.lo - margin <= a.hi))


def _snap(n: np.ndarray) -> np.ndarray:
    n = np.where(np.abs(n) < NORMAL_SNAP, 0.0, n)
    norm = float(np.linalg.norm(n))
    return n / norm if norm > 0 else n


def _toi_translation(scene: _Scene, mover: _Item, other: _Item, w: np.ndarray, s_max: float) -> float:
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


def _toi_general(scene: _Scene, mover: _Item, other: _Item, bound: float, s_max: float) -> float:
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
        n = _snap(n)
        mu = _closing_bound(a, mover, n) + _closing_bound(b, other, -n)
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


def _closing_bound(m: _GroupMotion, item: _Item, n: np.ndarray) -> float:
    """The largest speed, per unit progress, at which a point of ``item`` moves
    against ``n`` (toward the other piece) anywhere in the rest of the motion:
    ``|v . n|`` plus ``|n x w|`` times the piece's largest distance from the
    rotation axis (which the rotation does not change)."""
    rate = float(np.linalg.norm(m.w))
    mu = abs(float(m.v @ n))
    if rate == 0.0:
        return mu
    axis = m.w / rate
    offsets = item.verts - m.c  # the distance from the axis is the same all along the motion
    radial = offsets - np.outer(offsets @ axis, axis)
    return mu + float(np.linalg.norm(np.cross(n, m.w))) * float(np.max(np.linalg.norm(radial, axis=1)))


def _first_contact(scene: _Scene, s_max: float) -> tuple[float, list]:
    pairs = scene.pairs(s_max)
    best = math.inf
    for mover, other in pairs:
        t = scene.toi(mover, other, min(s_max, best))
        if t < best:
            best = t
    return best, pairs


# --- compliance -------------------------------------------------------------------------


def _comply(u: np.ndarray, axes: list[int], walls: list[np.ndarray]) -> np.ndarray | None:
    """The least velocity ``a`` over ``axes`` with ``(u + a) . n >= 0`` for every wall
    normal ``n`` (pointing toward the hand), or None when there is none."""
    tol = 1e-9 * max(1.0, float(np.linalg.norm(u)))
    normals: list[np.ndarray] = []
    for n in walls:
        if not any(float(n @ m) > 1.0 - 1e-9 for m in normals):
            normals.append(n)
    if all(float((u) @ n) >= -tol for n in normals):
        return np.zeros(3)
    if not axes:
        return None
    best = None
    for size in range(1, min(len(axes), len(normals)) + 1):
        for subset in combinations(range(len(normals)), size):
            A = np.array([[normals[k][c] for c in axes] for k in subset])
            b = np.array([-float(u @ normals[k]) for k in subset])
            x, *_ = np.linalg.lstsq(A, b, rcond=None)
            if np.max(np.abs(A @ x - b)) > tol:
                continue
            a = np.zeros(3)
            a[axes] = x
            if all(float((u + a) @ n) >= -tol for n in normals):
                if best is None or float(a @ a) < float(best @ best):
                    best = a
    return best


# --- the guard as the force rises ---------------------------------------------------------


def _readings(base: Forces, coeffs: Mapping[str, float], lam: float) -> Forces:
    return replace(base, **{k: getattr(base, k) + lam * c for k, c in coeffs.items()})


def _stop_force(
    base: Forces,
    coeffs: Mapping[str, float],
    guard: Condition | None,
    pushes: Mapping[str, float],
    emergency: float,
) -> tuple[float | None, Forces]:
    """The least force (magnitude of the rising contact force) at which the motion
    ends, and the readings there; (None, readings at MAX_FORCE) if it never does."""

    watched = ("x", "y", "z", "rx", "ry", "rz") + tuple(k for k in coeffs if k not in ("x", "y", "z", "rx", "ry", "rz"))

    def stops(f: Forces) -> bool:
        if any(abs(getattr(f, k)) >= emergency for k in watched):
            return True
        if guard is not None and not guard.holds(f):
            return True
        return any(abs(getattr(f, k)) >= p for k, p in pushes.items())

    candidates = {0.0, MAX_FORCE}
    tests = thresholds(guard) if guard is not None else ()
    levels = {k: [emergency] for k in coeffs}
    for t in tests:
        fieldname = FORCE_FIELDS[t.force]
        levels.setdefault(fieldname, [emergency]).extend([t.threshold, t.threshold - FORCE_EQ_TOL, t.threshold + FORCE_EQ_TOL])
    for k, p in pushes.items():
        levels.setdefault(k, [emergency]).append(p)
    for k, c in coeffs.items():
        if c == 0.0:
            continue
        b = getattr(base, k)
        for level in levels.get(k, ()):
            for target in (level, -level):
                lam = (target - b) / c
                if 0.0 <= lam <= MAX_FORCE:
                    candidates.add(lam)
                    candidates.add(min(MAX_FORCE, lam * (1.0 + 1e-12) + 1e-12))
    for lam in sorted(candidates):
        f = _readings(base, coeffs, lam)
        if stops(f):
            return lam, f
    return None, _readings(base, coeffs, MAX_FORCE)


# --- the backend ---------------------------------------------------------------------------


class KinematicBackend(ManipulatorViews):
    """The Little Robot on exact geometry (see the module notes).

    ``world`` is the cell (parts with holder "HAND" start held, with "VISE"
    clamped); ``start`` gives axis positions to start from (default: X and Y
    0, Z :data:`DEFAULT_START_HEIGHT`, R 0, G fully open, VRY 0, VG the vise's
    opening).  The hand must start clear of everything.
    """

    def __init__(self, world: World, start: Mapping[str, float] | None = None):
        self._world = world
        m = world.manipulator
        self._manipulator = m
        self._axes = tuple("R" if a == "RZ" else a for a in m.axes)
        vise = world.vise
        self._limits = axis_limits(world)
        q = default_start(world)
        for k, v in dict(start or {}).items():
            key = "R" if k == "RZ" else k
            if key not in q:
                raise LamaModelError(f"expected a start position of an axis ({' '.join(q)}), found {k}")
            q[key] = float(v)
        for k, (lo, hi) in self._limits.items():
            if not (lo - LENGTH_EPS <= q[k] <= hi + LENGTH_EPS):
                raise LamaModelError(f"expected the start of {k} within {lo:.6g}..{hi:.6g}, found {q[k]:.6g}")
        self._q = q
        self._squeeze = 0.0
        self._vise_squeeze = 0.0
        self._forces = Forces()
        self._solids: dict[str, Solid] = {}
        self._fixture_items: dict[str, list[_Item]] = {}
        self._hand_models = self._hand_solids()
        if vise is not None and "VISE" in world.fixtures:
            self._world = self._with_vise(world)
        clash = self._clash()
        if clash is not None:
            raise LamaModelError(f"expected the hand to start clear of the cell, found it {-clash[1]:.3g} m into {clash[0]}")

    # --- the protocol's views -------------------------------------------------------
    @property
    def world(self) -> World:
        """The cell now: parts where the motions left them, held ones attached."""
        return self._world

    def limits(self, axis: str) -> tuple[float, float]:
        if axis not in self._limits or axis not in self._axes:
            raise MotionRejected(f"expected an axis of {self.name} ({' '.join(self._axes)}), found {axis}", axis)
        return self._limits[axis]

    def position(self, axis: str) -> float:
        if axis not in self._q or axis not in self._axes:
            raise MotionRejected(f"expected an axis of {self.name} ({' '.join(self._axes)}), found {axis}", axis)
        return self._q[axis]

    def positions(self) -> Mapping[str, float]:
        return {a: self._q[a] for a in self._axes if a in self._q}

    def forces(self) -> Forces:
        return self._forces

    def hand_pose(self) -> Frame:
        q = self._q
        return Frame(rot_z(q["R"]), (q["X"], q["Y"], q["Z"]), check=False)

    def held(self) -> tuple[str, ...]:
        """The parts the hand holds (directly)."""
        return tuple(n for n, p in self._world.parts.items() if p.holder == "HAND")

    # --- setup -----------------------------------------------------------------------
    def _hand_solids(self) -> dict[str, Solid]:
        m = self._manipulator
        return {
            "WRIST": Solid.from_polyhedra("HAND", [("WRIST", Cuboid(*m.wrist).polyhedron)]),
            "FINGER-1": Solid.from_polyhedra("HAND", [("FINGER-1", Cuboid(*m.finger).polyhedron)]),
            "FINGER-2": Solid.from_polyhedra("HAND", [("FINGER-2", Cuboid(*m.finger).polyhedron)]),
        }

    def _hand_frames(self) -> dict[str, Frame]:
        m = self._manipulator
        fx, _fy, fz = m.finger
        wz = m.wrist[2]
        g = self._q["G"]
        pose = self.hand_pose()
        return {
            "WRIST": pose @ Frame.translation_only((0.0, 0.0, fz + wz / 2.0)),
            "FINGER-1": pose @ Frame.translation_only((-(g + fx) / 2.0, 0.0, fz / 2.0)),
            "FINGER-2": pose @ Frame.translation_only(((g + fx) / 2.0, 0.0, fz / 2.0)),
        }

    def _vise_pose(self) -> Frame:
        """The jaws' displacement by VRY: a rotation about the table's y axis
        through the vise's grip frame (the base stays on the table)."""
        vise = self._world.vise
        c = vise.grip_frame().translation
        return Frame.translation_only(c) @ Frame(rot_y(self._q["VRY"]), None, check=False) @ Frame.translation_only(-c)

    def _with_vise(self, world: World) -> World:
        """``world`` with the VISE fixture at the present VG and VRY."""
        vise = replace(world.vise, opening=self._q["VG"])
        part = vise.part()
        turn = self._vise_pose()
        objects = tuple(o if o.name == "BASE" else replace(o, frame=turn @ o.frame) for o in part.objects)
        fixtures = dict(world.fixtures)
        fixtures["VISE"] = Placed(replace(part, objects=objects), Frame.identity())
        return replace(world, vise=vise, fixtures=fixtures)

    def _solid(self, name: str, placed: Placed) -> Solid:
        if name not in self._solids:
            self._solids[name] = Solid.from_part(placed.part, Frame.identity(), name=name)
        return self._solids[name].at(placed.pose)

    def _items(self, solid: Solid, group: int, label_prefix: str = "") -> list[_Item]:
        out = []
        for piece in solid.pieces:
            tf = piece.transform
            out.append(
                _Item(solid.name, label_prefix + piece.label, piece.geometry, np.array(tf.getRotation(), dtype=float),
                      np.array(tf.getTranslation(), dtype=float), np.array(piece.outer.vertices, dtype=float), group)
            )
        return out

    # --- groups ---------------------------------------------------------------------------
    def _scene_items(self, groups: Mapping[str, int]) -> list[_Item]:
        """Every piece of the cell and the hand, each in the group its body is assigned
        (``groups``: body name -> group; the rest fixed).  Hand bodies are named
        HAND:WRIST, HAND:FINGER-1, HAND:FINGER-2."""
        items: list[_Item] = []
        frames = self._hand_frames()
        for part_name, solid in self._hand_models.items():
            items += self._items(solid.at(frames[part_name]), groups.get("HAND:" + part_name, _FIXED))
        for name, placed in self._world.fixtures.items():
            if name == "VISE" and self._world.vise is not None:
                items += self._vise_items(groups)
            elif name in groups:
                items += self._items(self._solid(name, placed), groups[name])
            else:  # fixtures never move: their pieces are made once and shared
                if name not in self._fixture_items:
                    self._fixture_items[name] = self._items(self._solid(name, placed), _FIXED)
                items += self._fixture_items[name]
        for name, placed in self._world.parts.items():
            items += self._items(self._solid(name, placed), groups.get(name, _FIXED))
        return items

    def _vise_items(self, groups: Mapping[str, int]) -> list[_Item]:
        placed = self._world.fixtures["VISE"]
        part = placed.part
        out = []
        for obj in part.objects:
            name = "VISE:" + obj.name
            poly = obj.primitive.polyhedron.transformed(placed.pose @ obj.frame)
            solid = Solid.from_polyhedra("VISE", [(obj.name, poly)])
            out += self._items(solid, groups.get(name, groups.get("VISE", _FIXED)))
        return out

    def _clash(self) -> tuple[str, float] | None:
        groups = {"HAND:WRIST": 0, "HAND:FINGER-1": 0, "HAND:FINGER-2": 0}
        for n in self._world.carried_by("HAND"):
            groups[n] = 0
        items = self._scene_items(groups)
        scene = _Scene(items, {}, self._probe(), False)
        hand = [i for i in items if i.group == 0]
        for h in hand:
            for o in items:
                if o.group == 0 or not _near(h, o, 0.0):
                    continue
                d = scene.distance(h, o, 0.0)[0]
                if d < -OVERLAP_EPS:
                    return o.owner, d
        return None

    def _probe(self) -> float:
        return max(self._manipulator.resolution * PROBE_FRACTION, 10.0 * CONTACT_GAP)

    # --- executing ------------------------------------------------------------------------
    def execute(self, command: MotionCommand) -> MotionResult:
        targets, pushes, guards = self._plan(command)
        hand = [a for a in targets if a in _HAND_AXES]
        vise = [a for a in targets if a in _VISE_AXES]
        if hand and vise:
            raise MotionRejected("the kinematic backend does not move the hand and the vise at once", vise[0])
        if "R" in targets and "G" in targets:
            raise MotionRejected("the kinematic backend does not rotate and grip at once", "G")
        if len(vise) > 1:
            raise MotionRejected("the kinematic backend does not rotate the vise and move its jaw at once", "VG")
        comply = dict(command.comply)
        for axis in comply:
            if axis not in ("X", "Y", "Z"):
                raise MotionRejected(f"the kinematic backend complies only along X, Y and Z, found {axis}", axis)
        if comply and any(a not in ("X", "Y", "Z") for a in targets):
            raise MotionRejected("the kinematic backend complies only while the hand translates", next(iter(comply)))
        guard = AllOf(tuple(guards)) if guards else None
        base = Forces(g=self._squeeze if self.held() else 0.0, vg=self._vise_squeeze)
        if guard is not None and not guard.holds(base):
            self._forces = base
            return MotionResult(Termination.FORCE, {}, base, 0.0, ())
        if vise:
            return self._vise_motion(vise[0], targets[vise[0]], pushes, guard, command.emergency_stop, base)
        return self._hand_motion(targets, pushes, guard, command.emergency_stop, base, comply)

    def _plan(self, command: MotionCommand):
        targets: dict[str, float] = {}
        pushes: dict[str, float] = {}
        guards = []
        for m in command.motions:
            if m.axis not in self._axes or m.axis not in self._limits:
                raise MotionRejected(f"expected an axis of {self.name} ({' '.join(self._axes)}), found {m.axis}", m.axis)
            lo, hi = self._limits[m.axis]
            q = self._q[m.axis]
            if m.displacement is None:
                d = (hi if m.direction > 0 else lo) - q
            else:
                d = m.displacement
                if not lo - LENGTH_EPS <= q + d <= hi + LENGTH_EPS:
                    if m.axis in ("G", "VG"):
                        d = min(max(q + d, lo), hi) - q
                    else:
                        raise MotionRejected(
                            f"expected {m.axis} to stay within {lo:.6g}..{hi:.6g}, found a target of {q + d:.6g}", m.axis,
                            limits=(lo, hi), target=q + d)
            targets[m.axis] = d
            if m.guard is not None:
                guards.append(m.guard)
            if m.push is not None:
                pushes[m.axis] = m.push
        return targets, pushes, guards

    # --- the hand ---------------------------------------------------------------------------
    def _hand_motion(self, targets, pushes, guard, emergency, base, comply) -> MotionResult:
        q0 = dict(self._q)
        dg = targets.get("G", 0.0)
        if dg > 0.0:  # opening the grip lets go of everything the hand holds
            world = self._world
            for name in self.held():
                world = world.attach(name, None)
            self._world = world
            self._squeeze = 0.0
            base = replace(base, g=0.0)
        world = self._world
        gripping = dg != 0.0
        H, F1, F2 = 0, 1, 2
        groups = {"HAND:WRIST": H, "HAND:FINGER-1": F1 if gripping else H, "HAND:FINGER-2": F2 if gripping else H}
        for name in world.carried_by("HAND"):
            groups[name] = H
        items = self._scene_items(groups)
        origin = np.array([q0["X"], q0["Y"], q0["Z"]])
        u = np.array([targets.get("X", 0.0), targets.get("Y", 0.0), targets.get("Z", 0.0)])
        w = np.array([0.0, 0.0, targets.get("R", 0.0)])
        xh = np.array([math.cos(q0["R"]), math.sin(q0["R"]), 0.0])
        compliant = {"XYZ".index(k): f for k, f in comply.items()}
        pressing = {c: f for c, f in compliant.items() if f != 0.0}
        scene = _Scene(items, {}, self._probe(), bool(w.any()))
        moved = np.zeros(3)  # the hand origin's displacement so far
        state = {"a": np.zeros(3)}

        def set_motions() -> None:
            v = u + state["a"]
            centre = origin + moved
            scene.motions[H] = _GroupMotion(v, w, centre)
            if gripping:
                scene.motions[F1] = _GroupMotion(v - xh * dg / 2.0, np.zeros(3), centre)
                scene.motions[F2] = _GroupMotion(v + xh * dg / 2.0, np.zeros(3), centre)

        set_motions()
        travel = float(np.linalg.norm(u))
        scale = max(travel, abs(dg), abs(w[2]) * self._reach_radius(items, H), 1e-12)
        segment = 1.0
        if pressing and travel > 0:
            segment = max(PRESS_SEGMENT_RESOLUTIONS * self._manipulator.resolution / travel, 1e-6)
        pushed: dict[str, int] = {}
        engaged: dict[int, bool] = {}
        s = 0.0
        blocked = False
        events = 0
        contacts: list[_Contact] = []
        while s < 1.0 - 1e-12:
            if pressing:
                for c, f in pressing.items():
                    step, touching = self._seek(scene, origin + moved, c, f)
                    moved[c] += step
                    engaged[c] = touching
                set_motions()
            chunk = min(segment, 1.0 - s)
            hit, _pairs = _first_contact(scene, chunk)
            step = min(hit, chunk)
            limited_step = self._limit_compliance(step, state["a"], compliant, q0, moved)
            limited = limited_step < step
            step = limited_step
            scene.advance(step)
            moved += (u + state["a"]) * step
            s += step
            set_motions()  # rotation centres follow the hand
            if s >= 1.0 - 1e-12:
                break
            if hit > chunk and not limited:
                continue  # a pressing segment ended; seek again
            contacts = scene.contacts(scene.pairs(0.0))
            closing = [c for c in contacts if scene.approach(c) > SLOPE_EPS * scale]
            events += 1
            if events > MAX_EVENTS:
                blocked = True
                break
            if not closing and not limited:
                continue
            if gripping and closing and self._push(scene, closing, pushed, groups, (F1, F2)):
                continue
            if compliant and not gripping and not w.any():
                walls = [c.normal for c in contacts if c.mover.group == H]
                walls += self._limit_walls(compliant, q0, moved)
                new = _comply(u, list(compliant), walls)
                if new is not None:
                    state["a"] = new
                    set_motions()
                    continue
            blocked = True
            break
        contacts = scene.contacts(scene.pairs(0.0))
        # --- the end: readings, termination ------------------------------------------------
        for c, f in pressing.items():
            if engaged.get(c):
                base = replace(base, **{"xyz"[c]: f})
        termination = Termination.POSITION
        forces = base
        squeezed = self._squeezed(scene, pushed, contacts) if gripping and dg < 0 else []
        if blocked:
            coeffs = self._hand_coefficients(scene, contacts, u + state["a"], w, dg, origin + moved, H, bool(squeezed))
            lam, forces = _stop_force(base, coeffs, guard, {self._field(k): p for k, p in pushes.items()}, emergency)
            termination = Termination.FORCE if lam is not None else Termination.TIME
        # --- the new state --------------------------------------------------------------------
        q = self._q
        for i, axis in enumerate("XYZ"):
            q[axis] = q0[axis] + float(moved[i])
        q["R"] = q0["R"] + float(w[2] * s)
        q["G"] = q0["G"] + float(dg * s)
        hand_delta = (
            Frame.translation_only(origin + moved) @ Frame(rot_z(w[2] * s), None, check=False) @ Frame.translation_only(-origin)
        )
        world = self._world
        for name in self.held():
            world = world.moved(name, hand_delta @ world.parts[name].pose)
        for name, pose in self._pushed_poses(pushed, items).items():
            world = world.moved(name, pose)
        if squeezed and termination is not Termination.POSITION:
            for name in squeezed:
                if world.parts[name].holder is None:
                    world = world.attach(name, "HAND")
            self._squeeze = forces.g
        self._world = world
        self._forces = forces
        displacements = {axis: float(q[axis] - q0[axis]) for axis in _HAND_AXES if q[axis] != q0[axis]}
        duration = self._duration(displacements) + (STALL_TIME if termination is Termination.TIME else 0.0)
        names = tuple(sorted({c.other.owner for c in contacts} - {"HAND"}))
        return MotionResult(termination, displacements, forces, duration, names)

    @staticmethod
    def _reach_radius(items: list[_Item], group: int) -> float:
        pts = [i.verts for i in items if i.group == group]
        return float(np.max(np.linalg.norm(np.vstack(pts)[:, :2] - np.vstack(pts)[:, :2].mean(axis=0), axis=1))) if pts else 0.0

    def _squeezed(self, scene: _Scene, pushed: Mapping[str, int], contacts: list[_Contact]) -> list[str]:
        """The free parts touching both fingers now."""
        fingers = {
            label: [i for i in scene.items if i.owner == "HAND" and i.label == label] for label in ("FINGER-1", "FINGER-2")
        }
        candidates = set(pushed) | {c.other.owner for c in contacts} | {c.mover.owner for c in contacts}
        out = []
        for name in sorted(candidates):
            placed = self._world.parts.get(name)
            if placed is None or placed.holder not in (None, "HAND"):
                continue
            pieces = [i for i in scene.items if i.owner == name]
            if scene.touching(pieces, fingers["FINGER-1"]) and scene.touching(pieces, fingers["FINGER-2"]):
                out.append(name)
        return out

    def _pushed_poses(self, pushed: Mapping[str, int], items: list[_Item]) -> dict[str, Frame]:
        """Where each pushed part ended: pushing translates it, so its first piece's
        displacement is the part's."""
        out = {}
        for name in pushed:
            placed = self._world.parts[name]
            first = self._solid(name, placed).pieces[0]
            now = next(i for i in items if i.owner == name)
            shift = now.t - np.array(first.transform.getTranslation(), dtype=float)
            out[name] = Frame.translation_only(shift) @ placed.pose
        return out

    def _push(self, scene: _Scene, closing: list[_Contact], pushed: dict, groups: dict, pushers: tuple[int, ...]) -> bool:
        """A finger (or jaw) closing on a free part pushes it: the part (and what it
        carries) joins the pusher's group.  False when any closing contact blocks
        instead: a fixture, a held part, or a part already pushed by the other side."""
        joins: dict[str, int] = {}
        for c in closing:
            pairs = ((c.mover, c.other), (c.other, c.mover))
            found = None
            for pusher, part in pairs:
                if pusher.group in pushers and part.owner in self._world.parts and part.group == _FIXED:
                    found = (pusher.group, part.owner)
            if found is None:
                return False
            group, name = found
            if self._world.parts[name].holder is not None or name in pushed or joins.get(name, group) != group:
                return False
            joins[name] = group
        for name, group in joins.items():
            pushed[name] = group
            for n in (name,) + self._world.carried_by(name):
                groups[n] = group
                for item in scene.items:
                    if item.owner == n:
                        item.group = group
        return bool(joins)

    def _seek(self, scene: _Scene, origin: np.ndarray, c: int, f: float) -> tuple[float, bool]:
        """Move the hand along axis ``c`` in the direction of ``f`` until it touches
        (at most to the limit); (the signed distance moved, whether it touches)."""
        axis = "XYZ"[c]
        lo, hi = self._limits[axis]
        room = (hi - origin[c]) if f > 0 else (origin[c] - lo)
        if room <= 0.0:
            return 0.0, False
        saved = dict(scene.motions)
        direction = np.zeros(3)
        direction[c] = room if f > 0 else -room
        for g in list(scene.motions):
            scene.motions[g] = _GroupMotion(direction.copy(), np.zeros(3), saved[g].c)
        hit, _pairs = _first_contact(scene, 1.0)
        step = min(hit, 1.0)
        scene.advance(step)
        scene.motions.clear()
        scene.motions.update(saved)
        return float(direction[c] * step), hit <= 1.0

    def _limit_compliance(self, step: float, a: np.ndarray, compliant: Mapping[int, float], q0, moved) -> float:
        """``step`` shortened so that no complying axis passes its limit."""
        for c in compliant:
            if a[c] == 0.0:
                continue
            axis = "XYZ"[c]
            lo, hi = self._limits[axis]
            pos = q0[axis] + moved[c]
            room = (hi - pos) / a[c] if a[c] > 0 else (lo - pos) / a[c]
            step = min(step, max(room, 0.0))
        return step

    def _limit_walls(self, compliant: Mapping[int, float], q0, moved) -> list[np.ndarray]:
        """A complying axis at its limit meets it as a wall (normals toward the hand)."""
        walls = []
        for c in compliant:
            axis = "XYZ"[c]
            lo, hi = self._limits[axis]
            pos = q0[axis] + moved[c]
            n = np.zeros(3)
            if pos >= hi - LENGTH_EPS:
                n[c] = -1.0
                walls.append(n)
            elif pos <= lo + LENGTH_EPS:
                n[c] = 1.0
                walls.append(n)
        return walls

    def _hand_coefficients(self, scene: _Scene, contacts, v, w, dg, origin, H, squeezing: bool) -> dict[str, float]:
        """How each reading grows per unit of the rising contact force at a stop."""
        blocking = [c for c in contacts if scene.approach(c) > 0.0] or list(contacts)
        coeffs: dict[str, float] = {}
        if dg != 0.0:
            on_fingers = [c for c in blocking if _is_finger(c.mover) or _is_finger(c.other)]
            if squeezing or on_fingers or not v.any():
                coeffs["g"] = 1.0 if dg < 0 else -1.0
                if not v.any():
                    return coeffs
        if w.any() and not v.any():
            coeffs["rz"] = 1.0 if w[2] > 0 else -1.0
            return coeffs
        hand = [c for c in blocking if c.mover.group == H]
        if not hand:
            return coeffs
        total = -np.sum([c.normal for c in hand], axis=0)
        norm = float(np.linalg.norm(total))
        direction = _snap(total / norm) if norm > 0.0 else (v / float(np.linalg.norm(v)))
        point = np.mean([c.point for c in hand], axis=0)
        torque = np.cross(point - origin, direction)
        for k, val in zip(("x", "y", "z"), direction):
            if val:
                coeffs[k] = coeffs.get(k, 0.0) + float(val)
        for k, val in zip(("rx", "ry", "rz"), torque):
            if abs(val) > LENGTH_EPS:
                coeffs[k] = coeffs.get(k, 0.0) + float(val)
        return coeffs

    @staticmethod
    def _field(axis: str) -> str:
        return AXIS_FIELD[axis]

    # --- the vise ---------------------------------------------------------------------------
    def _vise_motion(self, axis, d, pushes, guard, emergency, base) -> MotionResult:
        if self._world.vise is None:
            raise MotionRejected("expected a vise in the cell", axis)
        if axis == "VG" and d > 0.0:  # opening the jaws lets go of what they clamp
            world = self._world
            for name, p in world.parts.items():
                if p.holder == "VISE":
                    world = world.attach(name, None)
            self._world = world
            self._vise_squeeze = 0.0
            base = replace(base, vg=0.0)
        world = self._world
        V, J = 0, 1
        centre = np.array(world.vise.grip_frame().translation, dtype=float)
        if axis == "VRY":
            groups = {"VISE:FIXED-JAW": V, "VISE:MOVING-JAW": V}
            for n in world.carried_by("VISE"):
                groups[n] = V
            motions = {V: _GroupMotion(np.zeros(3), np.array([0.0, d, 0.0]), centre)}
        else:
            groups = {"VISE:MOVING-JAW": J}
            motions = {J: _GroupMotion(np.array([0.0, d, 0.0]), np.zeros(3), centre)}
        items = self._scene_items(groups)
        if axis == "VRY":  # what the jaws turn does not meet the base they turn above
            items = [i for i in items if not (i.owner == "VISE" and i.label == "BASE")]
        scene = _Scene(items, motions, self._probe(), axis == "VRY")
        scale = abs(d) * (self._reach_radius(items, V) if axis == "VRY" else 1.0) or 1e-12
        pushed: dict[str, int] = {}
        s = 0.0
        blocked = False
        events = 0
        while s < 1.0 - 1e-12:
            hit, _pairs = _first_contact(scene, 1.0 - s)
            step = min(hit, 1.0 - s)
            scene.advance(step)
            s += step
            if s >= 1.0 - 1e-12:
                break
            contacts = scene.contacts(scene.pairs(0.0))
            closing = [k for k in contacts if scene.approach(k) > SLOPE_EPS * scale]
            events += 1
            if events > MAX_EVENTS:
                blocked = True
                break
            if not closing:
                continue
            if axis == "VG" and d < 0 and self._push(scene, closing, pushed, groups, (J,)):
                continue
            blocked = True
            break
        contacts = scene.contacts(scene.pairs(0.0))
        termination = Termination.POSITION
        forces = base
        clamped: list[str] = []
        if axis == "VG" and d < 0:
            jaws = {
                label: [i for i in scene.items if i.owner == "VISE" and i.label == label] for label in ("FIXED-JAW", "MOVING-JAW")
            }
            for name in sorted(set(pushed) | {k.other.owner for k in contacts} | {k.mover.owner for k in contacts}):
                placed = world.parts.get(name)
                if placed is None or placed.holder not in (None, "HAND"):
                    continue
                pieces = [i for i in scene.items if i.owner == name]
                if scene.touching(pieces, jaws["FIXED-JAW"]) and scene.touching(pieces, jaws["MOVING-JAW"]):
                    clamped.append(name)
        if blocked:
            fieldname = "vg" if axis == "VG" else "vry"
            sign = (1.0 if d < 0 else -1.0) if axis == "VG" else (1.0 if d > 0 else -1.0)
            lam, forces = _stop_force(base, {fieldname: sign}, guard, {self._field(k): p for k, p in pushes.items()}, emergency)
            termination = Termination.FORCE if lam is not None else Termination.TIME
        old_pose = self._vise_pose()
        moved = float(s * d)
        self._q[axis] = self._q[axis] + moved
        world = self._world
        if axis == "VRY":
            delta = self._vise_pose() @ old_pose.inverse()
            for name, p in world.parts.items():
                if p.holder == "VISE":
                    world = world.moved(name, delta @ p.pose)
        for name, pose in self._pushed_poses(pushed, items).items():
            world = world.moved(name, pose)
        if clamped and termination is not Termination.POSITION:
            for name in clamped:
                world = world.attach(name, "VISE")
            self._vise_squeeze = forces.vg
        self._world = self._with_vise(world)
        self._forces = forces
        displacements = {axis: moved} if moved else {}
        duration = self._duration(displacements) + (STALL_TIME if termination is Termination.TIME else 0.0)
        names = tuple(sorted({k.other.owner for k in contacts} - {"VISE"}))
        return MotionResult(termination, displacements, forces, duration, names)

    @staticmethod
    def _duration(displacements: Mapping[str, float]) -> float:
        t = 0.0
        for axis, d in displacements.items():
            speed = SPEED_ROTATION if axis in ("R", "VRY") else SPEED_GRIP if axis in ("G", "VG") else SPEED_TRANSLATION
            t = max(t, abs(d) / speed)
        return t


__all__ = [
    "CONTACT_GAP",
    "DEFAULT_REACH_Z",
    "DEFAULT_START_HEIGHT",
    "KinematicBackend",
    "MAX_EVENTS",
    "MAX_FORCE",
    "NORMAL_SNAP",
    "PRESS_SEGMENT_RESOLUTIONS",
    "PROBE_FRACTION",
    "SLOPE_EPS",
    "SPEED_GRIP",
    "SPEED_ROTATION",
    "SPEED_TRANSLATION",
    "STALL_TIME",
]
