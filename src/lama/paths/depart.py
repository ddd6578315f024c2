"""Leaving a support and coming down onto one: the transfer's lift and set-down
(thesis IV.1, IV.7).

The thesis's transfer picks the part up, moves it and puts it down: "the
problem of placing an object ... so that no collisions result" (IV.1) for a
part that *rests* on something at both ends of its way.  Touching is not
colliding (:data:`lama.tolerances.OVERLAP_EPS`), so a collision-free path may
still drag the part along the face it rests on; a robot does not do that.  This
module gives the transfer its two ends:

- the **supports** of a part at a pose (:func:`supports`): every solid of the
  cell (table, vise, obstacles, other parts; not the hand, not what the part
  carries) within :data:`~lama.paths.tolerances.SUPPORT_GAP` of the part or
  of what it carries, each contact with its *normal*: the unit direction, out
  of the support and into the part, of a plane through the contact that
  separates the two convex pieces (a face of the support's piece, else one of
  the part's, else coal's normal of the pair);
- the **departure direction** (:func:`departure_direction`): the unit ``d``
  that moves away from every support fastest, the one maximising the least
  ``d . n`` over the normals (the minimum-norm point ``p`` of their convex
  hull, normalised; ``|p|`` is that least rate).  With one support -- a part
  on the table -- it is the support face's normal: straight up.  A part in a
  corner leaves both faces at once.  When no direction leaves every support
  (``p = 0``: a part pinched between opposed faces, a part clamped in the
  vise's jaws) the part cannot leave without sliding: :class:`NoDeparture`;
- the **lift height** (:func:`lift_height`): how far clear of every support
  the leg ends, :data:`~lama.paths.tolerances.LIFT_MARGIN` plus the hand's
  ACCURACY plus the part's own uncertainty (its declared POSITION, or how much
  further toward the support its interaction volume reaches -- TILT, a clamped
  part's vertical uncertainty -- whichever is more); the leg's length is that
  height over ``|p|``;
- the **legs** (:func:`plan_departure`): the straight segment between the pose
  on the supports and the pose clear of them, checked on the scene of the part
  in the hand (IV.7.1).  A *lift* runs from the grasp out along ``d``; a
  *set-down* runs back along ``-d`` onto the destination's supports.  Along
  either the part moves only away from (or only toward) every support face:
  it never slides on one.  A pair that is a support is dismissed from the
  leg's collisions when it overlaps by no more than ``SUPPORT_GAP`` (a true
  cylinder's swept polygon may dip into its support by the polygon's sagitta;
  moving along a separating plane's normal keeps the true pieces apart); any
  other collision makes the leg a :class:`NoDeparture` with its evidence.

The contacts with the supports at the start of the lift and at the end of the
set-down are the *desired* ones -- the part on its support -- and are reported
as such (:mod:`lama.paths.report`).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np

from lama.paths.errors import NoDeparture
from lama.paths.kernel import overlapping_pairs
from lama.paths.path import HandPose
from lama.paths.scene import PathScene
from lama.paths.segment import Collision, SegmentCheck, check_segment
from lama.paths.tolerances import LIFT_MARGIN, SUPPORT_GAP
from lama.spatial.coal_adapter import SignedDistance
from lama.spatial.intersection import Piece, Solid
from lama.spatial.uncertain import interaction_solid, pose_uncertainty
from lama.spatial.world import World
from lama.tolerances import DIRECTION_EPS
from lama.units import LENGTH_UNITS

#: The two kinds of leg.
LIFT = "LIFT"
SET_DOWN = "SET-DOWN"


@dataclass(frozen=True, slots=True)
class Support:
    """A contact of the moving part (or of a part it carries), ``mover`` /
    ``mover_label``, with the solid ``solid`` / ``label`` it rests on or
    touches: ``normal`` (unit, out of the support into the part) and ``gap``
    (the signed distance of the two pieces, metres; at most
    :data:`~lama.paths.tolerances.SUPPORT_GAP`, negative when they overlap by
    a touching amount)."""

    mover: str
    mover_label: str
    solid: str
    label: str
    normal: tuple[float, float, float]
    gap: float

    def to_dict(self, unit: str = "M") -> dict:
        k = 1.0 / LENGTH_UNITS[unit]
        return {"mover": self.mover, "mover_primitive": self.mover_label, "solid": self.solid,
                "primitive": self.label, "normal": list(self.normal), "gap": self.gap * k}


def _touching_planes(planes: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The outward normals of the faces of ``planes`` (inside ``n.x <= d``) that
    separate ``points`` from the piece and touch them (within SUPPORT_GAP)."""
    s = points @ planes[:, :3].T - planes[:, 3]
    low = s.min(axis=0)
    return planes[(low >= -SUPPORT_GAP) & (low <= SUPPORT_GAP), :3]


def _normals(mover: Piece, obstacle: Piece, signed: SignedDistance) -> list[np.ndarray]:
    """The contact normals of two touching pieces, out of ``obstacle`` into ``mover``."""
    found = _touching_planes(obstacle.outer.planes, mover.polyhedron.vertices)
    if len(found):
        return [n / np.linalg.norm(n) for n in found]
    found = _touching_planes(mover.outer.planes, obstacle.polyhedron.vertices)
    if len(found):
        return [-n / np.linalg.norm(n) for n in found]
    signed(mover.geometry, mover.transform, obstacle.geometry, obstacle.transform)
    n = -signed.normal()  # coal's normal runs from the mover towards the obstacle
    return [n / np.linalg.norm(n)] if np.linalg.norm(n) > DIRECTION_EPS else []


def supports(world: World, part: str) -> tuple[Support, ...]:
    """Every contact of ``part`` and what it carries with the rest of the cell
    at their poses in ``world`` (see the module notes), one per pair of
    primitives and normal, in the order of the pieces."""
    moving = (part,) + tuple(n for n in world.carried_by(part) if n != part)
    movers = [Solid.from_part(world.parts[n].part, world.parts[n].pose, name=n) for n in moving]
    obstacles = [Solid.from_part(p.part, p.pose, name=n) for n, p in world.placed_all().items() if n not in moving]
    mp = [(s.name, p) for s in movers for p in s.pieces]
    op = [(s.name, p) for s in obstacles for p in s.pieces]
    if not mp or not op:
        return ()
    grow = 2.0 * SUPPORT_GAP
    lo = np.array([p.lo for _, p in mp], dtype=float) - grow
    hi = np.array([p.hi for _, p in mp], dtype=float) + grow
    olo = np.array([p.lo for _, p in op], dtype=float)
    ohi = np.array([p.hi for _, p in op], dtype=float)
    signed = SignedDistance()
    out: list[Support] = []
    for k, j in overlapping_pairs(lo, hi, olo, ohi).tolist():
        (mname, m), (oname, o) = mp[k], op[j]
        gap = signed(m.geometry, m.transform, o.geometry, o.transform)
        if gap > SUPPORT_GAP:
            continue
        for n in _normals(m, o, signed):
            key = (mname, m.label, oname, o.label)
            if any((s.mover, s.mover_label, s.solid, s.label) == key and
                   np.linalg.norm(np.subtract(s.normal, n)) <= DIRECTION_EPS for s in out):
                continue  # another piece of the same primitives, the same face
            out.append(Support(mname, m.label, oname, o.label, tuple(float(v) for v in n), float(gap)))
    return tuple(out)


def departure_direction(normals) -> tuple[np.ndarray, float] | None:
    """``(d, rate)``: the unit direction that leaves every plane of ``normals``
    fastest and the least rate ``d . n`` at which it does (the minimum-norm
    point of the normals' convex hull and its norm); None when no direction
    leaves them all (the hull holds the origin)."""
    n = np.array([np.asarray(v, dtype=float) for v in normals]).reshape(-1, 3)
    if len(n) == 0:
        return None
    unique: list[np.ndarray] = []
    for v in n:
        if not any(np.linalg.norm(v - u) <= DIRECTION_EPS for u in unique):
            unique.append(v)
    n = np.array(unique)
    best = None
    for size in range(1, min(3, len(n)) + 1):
        for idx in combinations(range(len(n)), size):
            p_set = n[list(idx)]
            g = p_set @ p_set.T
            a = np.zeros((size + 1, size + 1))
            a[:size, :size] = 2.0 * g
            a[:size, size] = 1.0
            a[size, :size] = 1.0
            b = np.zeros(size + 1)
            b[size] = 1.0
            sol = np.linalg.lstsq(a, b, rcond=None)[0]
            lam = sol[:size]
            if abs(lam.sum() - 1.0) > 1e-9 or lam.min() < -1e-12:
                continue
            p = lam @ p_set
            q = float(p @ p)
            if np.all(n @ p >= q - 1e-12) and (best is None or q < best[1]):
                best = (p, q)
    if best is None:
        return None
    p, q = best
    rate = float(np.sqrt(q))
    if rate <= DIRECTION_EPS:
        return None
    return p / rate, rate


def _toward(solid: Solid, d: np.ndarray) -> float:
    """The least ``v . d`` over a solid's pieces: how far it reaches toward ``-d``."""
    return float(min((p.polyhedron.vertices @ d).min() for p in solid.pieces))


def lift_height(world: World, part: str, direction) -> float:
    """How far clear of its supports a lift takes ``part`` (metres; see the module
    notes): LIFT_MARGIN + the ACCURACY + the part's declared POSITION uncertainty
    or the reach of its interaction volume toward the supports, the larger."""
    d = np.asarray(direction, dtype=float)
    own = 0.0
    pu = pose_uncertainty(world, part)
    if pu is not None:
        placed = world.parts[part]
        nominal = Solid.from_part(placed.part, placed.pose, name=part)
        reach = _toward(nominal, d) - _toward(interaction_solid(world, part), d)
        own = max(float(pu.uncertainty.position), reach, 0.0)
    return float(LIFT_MARGIN + world.manipulator.accuracy + own)


@dataclass(frozen=True)
class Departure:
    """A lift off the supports or a set-down onto them (see the module notes).

    ``kind``: ``LIFT`` or ``SET-DOWN``; ``near``: the hand where the part
    touches ``supports`` (the grasp, or the hand at the destination); ``far``:
    the hand ``height`` clear of every support, ``distance`` along
    ``direction`` (unit, out of the supports) from ``near``.  ``check``: the
    leg's swept volume against the nominal cell (the support pairs' touching
    overlaps dismissed); ``possible_contacts``: where it meets the interaction
    volumes of uncertain solids other than the supports (IV.2).
    """

    kind: str
    part: str
    supports: tuple[Support, ...]
    direction: tuple[float, float, float]
    rate: float
    height: float
    distance: float
    near: HandPose
    far: HandPose
    check: SegmentCheck
    possible_contacts: tuple[Collision, ...] = ()

    @property
    def start(self) -> HandPose:
        return self.near if self.kind == LIFT else self.far

    @property
    def end(self) -> HandPose:
        return self.far if self.kind == LIFT else self.near

    @property
    def solids(self) -> tuple[str, ...]:
        """The solids the part rests on or touches at ``near``."""
        return tuple(dict.fromkeys(s.solid for s in self.supports))

    def to_dict(self, unit: str = "M") -> dict:
        k = 1.0 / LENGTH_UNITS[unit]
        return {
            "kind": self.kind,
            "part": self.part,
            "supports": [s.to_dict(unit) for s in self.supports],
            "solids": list(self.solids),
            "direction": list(self.direction),
            "height": self.height * k,
            "distance": self.distance * k,
            "start": _pose_dict(self.start, k),
            "end": _pose_dict(self.end, k),
            "possible_contacts": [c.to_dict(unit) for c in self.possible_contacts],
        }


def _pose_dict(p: HandPose, k: float) -> dict:
    return {"x": p.x * k, "y": p.y * k, "z": p.z * k, "r": p.r}


def _not_support(collisions, found: tuple[Support, ...], depth: float) -> tuple[Collision, ...]:
    keys = {(s.mover, s.mover_label, s.solid, s.label) for s in found}
    return tuple(c for c in collisions
                 if not ((c.mover, c.mover_label, c.solid, c.label) in keys and c.depth <= depth))


def plan_departure(kind: str, world: World, part: str, near: HandPose, scene: PathScene,
                   uncertain: PathScene | None = None) -> Departure | None:
    """The lift (``kind`` LIFT) of ``part`` off what it touches in ``world``, or
    its set-down (SET-DOWN) onto what it touches there, with the hand at ``near``
    and the part in it as ``scene`` holds it; None when the part touches
    nothing.  ``uncertain``: the same scene against the interaction volumes, for
    the possible contacts.  Raises :class:`NoDeparture` with the evidence when
    no direction leaves every support, or the leg is out of reach or blocked."""
    found = supports(world, part)
    if not found:
        return None
    what = "lift" if kind == LIFT else "set-down"
    solids = tuple(dict.fromkeys(s.solid for s in found))
    dirn = departure_direction([s.normal for s in found])
    if dirn is None:
        raise NoDeparture(f"no {what} of {part}: no direction moves it away from every face it touches "
                          f"({', '.join(f'{s.solid} {s.label}' for s in found)}) without sliding on one",
                          kind, part, found, "trapped")
    d, rate = dirn
    height = lift_height(world, part, d)
    distance = height / rate
    step = d * distance
    far = HandPose(near.x + step[0], near.y + step[1], near.z + step[2], near.r)
    bad = scene.reach.violations(far)
    if bad:
        raise NoDeparture(f"no {what} of {part}: {distance:.4g} m along ({d[0]:.3g}, {d[1]:.3g}, {d[2]:.3g}) "
                          f"off {', '.join(solids)} is out of reach ({', '.join(bad)})",
                          kind, part, found, "reach")
    a, b = (near, far) if kind == LIFT else (far, near)
    raw = check_segment(scene, a, b)
    chk = SegmentCheck(raw.start, raw.end, _not_support(raw.collisions, found, SUPPORT_GAP), raw.exact)
    if not chk.clear:
        raise NoDeparture(f"no {what} of {part}: the way {distance:.4g} m along ({d[0]:.3g}, {d[1]:.3g}, "
                          f"{d[2]:.3g}) off {', '.join(solids)} is blocked by {', '.join(chk.blocking)}",
                          kind, part, found, "blocked", chk)
    possible: tuple[Collision, ...] = ()
    if uncertain is not None:
        possible = tuple(c for c in check_segment(uncertain, a, b, exact_boxes=False).collisions
                         if c.solid not in solids)
    return Departure(kind, part, found, tuple(float(v) for v in d), rate, height, distance, near, far, chk, possible)


__all__ = ["LIFT", "SET_DOWN", "Departure", "Support", "departure_direction", "lift_height", "plan_departure",
           "supports"]
