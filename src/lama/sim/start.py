"""A trial's start state: the cell's declared uncertainty drawn once, for every backend.

LANGUAGE.md 4: "UNCERTAINTY bounds the real pose around the nominal one;
planning must work for every pose in the bound, and physical runs sample
inside it".  Thesis I.1 gives the manipulator's positioning error (0.005 in at
best), V.1.1 the errors a strategy must absorb.  :func:`draw_start` is the one
sampler: the kinematic and the physical backend are both built from the
:class:`StartState` it returns (:mod:`lama.sim.registry`), so the two start
from the same sampled world for the same seed, and a trial draws the
uncertainty exactly once.

A :class:`Fault` (``lama verify --fault``, docs/verify.md) is an error
beyond the declared ones, injected into the real world of the start while the
program keeps believing the nominal one: ``missing:PART`` (the part is not
there), ``misplaced:PART`` (off by :data:`MISPLACED_FACTOR` times its declared
UNCERTAINTY, each bound's sign drawn), ``oversize:PART`` (every length of the
part :data:`OVERSIZE_FACTOR` times as long), ``slip`` (the grip's friction
halved: not a pose, so :attr:`StartState.fault` carries it to whoever builds
the backend's options, :func:`fault_options`: the physical backend's pads'
friction, the kinematic backend's squeeze).  A fault's signs come from a generator of their own
(seeded by ``(seed, 1)``), so a start with a fault draws every declared error
exactly as the same seed does without it.

The distribution (every draw uniform, from ``numpy.random.default_rng(seed)``,
in this order):

1. the hand's positioning error: one constant offset along each of X, Y and Z
   within +-ACCURACY (the hand really is at its commanded position plus it, and
   so is what it holds; R, G and the vise have none);
2. the wrist sensor's bias: within +-:data:`SENSOR_BIAS_FORCE` on each force
   and +-:data:`SENSOR_BIAS_TORQUE` on each torque;
3. the parts' poses, in name order, each part that declares an UNCERTAINTY and
   is not held by the hand or carried by another part:

   - a part resting on something (held by nothing) moves by a displacement
     within +-POSITION along the table's x and y and turns within +-ANGLE
     about the vertical through its origin; it keeps its support (no z error,
     no tilt: a tilted part would sink into what carries it);
   - a part clamped in the vise moves by a displacement within +-POSITION along
     x, y and z, turns within +-ANGLE about the vertical and within +-TILT
     about x and y (``Rz Ry Rx``, through its origin); the jaws keep it square,
     so the error moves the whole VISE and everything it clamps: the first
     clamped part (name order) that declares an uncertainty draws the vise's
     error, the others follow it;
   - parts attached to a part follow it, and so does what the hand holds
     (the hand's offset).

Only what is declared is drawn: a zero bound draws nothing, so switching an
error off (:class:`Sampling`) leaves the later draws' stream unchanged in
kind.  The generator's state after these draws seeds the physical backend's
per-tick sensor noise (:meth:`StartState.noise_generator`).

:func:`nominal_start` is the same state with nothing drawn: the cell exactly
as declared.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Mapping

import numpy as np

from lama.errors import LamaModelError, LamaUserError
from lama.geometry.frame import Frame, rot_x, rot_y, rot_z
from lama.geometry.parts import Part
from lama.geometry.primitives import Cuboid, Cylinder
from lama.sim.protocol import axis_limits, default_start
from lama.spatial.world import World
from lama.tolerances import LENGTH_EPS
from lama.units import UNIT_ABBREVIATION, length_from_si

#: The wrist sensor's bias bounds (uniform within +-, drawn once a trial):
#: newtons on each force, newton-metres on each torque.
SENSOR_BIAS_FORCE = 0.02
SENSOR_BIAS_TORQUE = 2e-4

#: The hand's translation axes, which carry the positioning error.
HAND_TRANSLATIONS = ("X", "Y", "Z")

#: The faults a start can inject (:class:`Fault`), and whether each names a part.
FAULT_KINDS = {"missing": True, "misplaced": True, "oversize": True, "slip": False}
#: ``misplaced:PART``: the part is off by this many times each of its declared
#: UNCERTAINTY bounds (issue 13: "off by three times its declared uncertainty").
MISPLACED_FACTOR = 3.0
#: ``oversize:PART``: every length of the part this many times as long (2 % larger).
OVERSIZE_FACTOR = 1.02
#: ``slip``: the grip's friction is this fraction of its own (halved).
SLIP_FRICTION_FACTOR = 0.5


@dataclass(frozen=True)
class Fault:
    """An error beyond the declared ones (the module notes): ``kind`` one of
    :data:`FAULT_KINDS`, ``part`` the part it is about (None for ``slip``)."""

    kind: str
    part: str | None = None

    def __post_init__(self):
        if self.kind not in FAULT_KINDS:
            raise LamaUserError(f"expected a fault ({', '.join(k + (':PART' if v else '') for k, v in FAULT_KINDS.items())}), "
                                f"found {self.kind}")
        if FAULT_KINDS[self.kind] and not self.part:
            raise LamaUserError(f"expected {self.kind}:PART, naming the part, found {self.kind} alone")
        if not FAULT_KINDS[self.kind] and self.part:
            raise LamaUserError(f"expected {self.kind} alone, found {self.kind}:{self.part}")

    @classmethod
    def parse(cls, text: str) -> "Fault":
        """``missing:PIN``, ``misplaced:BLOCK``, ``oversize:PIN``, ``slip`` (part names
        are upper-cased, as the reader does)."""
        kind, _, part = text.strip().partition(":")
        return cls(kind.strip().lower(), part.strip().upper() or None)

    def __str__(self) -> str:
        return self.kind + (f":{self.part}" if self.part else "")


def fault_options(options, fault: "Fault | None"):
    """A backend's ``options`` under ``fault`` (the others are the start's, not
    the options'): ``slip`` multiplies the options' ``grip_friction`` by
    :data:`SLIP_FRICTION_FACTOR` where the backend models friction (the
    physical one: its pads' friction and its slip check's mu), and otherwise
    its ``grip_force`` (the kinematic backend has no friction: halving the
    squeeze halves what the grip holds, ``2 mu squeeze``, as halving mu does,
    but the squeeze is also what the grip reads on G).  ``options`` unchanged
    for no fault or another; a :class:`LamaUserError` for options with
    neither knob (a backend with no grip to slip)."""
    if fault is None or fault.kind != "slip":
        return options
    if hasattr(options, "grip_friction"):
        return replace(options, grip_friction=options.grip_friction * SLIP_FRICTION_FACTOR)
    if hasattr(options, "grip_force"):
        return replace(options, grip_force=options.grip_force * SLIP_FRICTION_FACTOR)
    raise LamaUserError(f"expected a backend with a grip to slip, found options {type(options).__name__} with "
                        "neither grip_friction nor grip_force")


@dataclass(frozen=True)
class Sampling:
    """Which declared errors a start draws (all, by default).

    ``uncertainty``: the parts' UNCERTAINTY (and the vise's with them);
    ``positioning_error``: the hand's ACCURACY; ``sensor_bias``: the wrist
    sensor's bias.  Switch them off for runs on nominal geometry.
    """

    uncertainty: bool = True
    positioning_error: bool = True
    sensor_bias: bool = True

    @classmethod
    def none(cls) -> "Sampling":
        """Nothing drawn: the cell exactly as declared."""
        return cls(False, False, False)


@dataclass(frozen=True)
class StartState:
    """Where a trial starts (see the module notes).

    ``nominal``: the cell as the program believes it; ``world``: the cell as it
    really is (every drawn error applied: parts, the VISE fixture, what the hand
    holds).  ``commanded``: every axis's start as the manipulator believes it
    (its encoders); ``axes``: where the axes really are (X Y Z with the hand's
    offset).  ``hand_error`` (metres, X Y Z), ``sensor_bias`` (fx fy fz tx ty tz),
    ``part_errors`` (a world-to-world frame applied to each drawn part's nominal
    pose) and ``vise_error`` (the same for the VISE and what it clamps) are the
    draws themselves.
    """

    seed: int
    sampling: Sampling
    nominal: World
    world: World
    commanded: Mapping[str, float]
    axes: Mapping[str, float]
    hand_error: tuple[float, float, float]
    sensor_bias: tuple[float, float, float, float, float, float]
    part_errors: Mapping[str, Frame]
    vise_error: Frame
    _noise: Mapping = field(default_factory=dict, repr=False, compare=False)
    #: The fault injected into ``world`` (None: none; see :class:`Fault`).
    fault: Fault | None = None

    def __post_init__(self):
        for name in ("commanded", "axes", "part_errors", "_noise"):
            object.__setattr__(self, name, MappingProxyType(dict(getattr(self, name))))

    def noise_generator(self) -> np.random.Generator:
        """A fresh generator for the run's sensor noise: the seed's stream, just
        after the start's draws (so the noise never repeats a draw)."""
        g = np.random.Generator(np.random.PCG64())
        if self._noise:
            g.bit_generator.state = copy.deepcopy(dict(self._noise))
        else:
            g = np.random.default_rng(self.seed)
        return g

    def to_dict(self, unit: str = "M") -> dict:
        """The draws as plain numbers for reports: lengths in ``unit`` (a file
        unit, :data:`lama.units.FILE_UNITS`), forces in N, torques in N m
        (under every unit, as LLAMA's); a part's rotation error as a matrix."""
        k = length_from_si(1.0, unit)

        def lengths(v) -> list[float]:
            return [float(x) * k for x in v]

        bias = [float(x) for x in self.sensor_bias]
        return {
            "seed": self.seed,
            "unit": UNIT_ABBREVIATION[unit],
            "hand_error": lengths(self.hand_error),
            "sensor_bias": {"force": bias[:3], "torque": bias[3:]},
            "parts": {n: {"displacement": lengths(self.world.parts[n].pose.translation
                                                  - self.nominal.parts[n].pose.translation),
                          "rotation": [[float(v) for v in row] for row in e.rotation]}
                      for n, e in self.part_errors.items() if n in self.world.parts},
            "vise_error": lengths(self.vise_error.translation),
            "fault": str(self.fault) if self.fault is not None else None,
        }


def commanded_start(world: World, start: Mapping[str, float] | None = None) -> dict[str, float]:
    """Every axis's commanded start: :func:`lama.sim.protocol.default_start`,
    overridden by ``start`` (default: the cell's MANIPULATOR START; ``RZ`` is
    read as ``R``), each within its axis's range."""
    q = default_start(world)
    given = world.manipulator.start if start is None else start
    for k, v in dict(given or {}).items():
        key = "R" if k == "RZ" else k
        if key not in q:
            raise LamaModelError(f"expected a start position of an axis ({' '.join(q)}), found {k}")
        q[key] = float(v)
    for k, (lo, hi) in axis_limits(world).items():
        if not (lo - LENGTH_EPS <= q[k] <= hi + LENGTH_EPS):
            raise LamaModelError(f"expected the start of {k} within {lo:.6g}..{hi:.6g}, found {q[k]:.6g}")
    return q


def _uniform(rng: np.random.Generator, bound: float) -> float:
    return float(rng.uniform(-bound, bound)) if bound > 0 else 0.0


def _drawn_parts(world: World) -> list[str]:
    """The parts whose pose a start draws, in draw order."""
    out = []
    for name in sorted(world.parts):
        placed = world.parts[name]
        u = placed.uncertainty
        if placed.holder not in (None, "VISE") or (u.position == 0.0 and u.angle == 0.0 and u.tilt == 0.0):
            continue
        out.append(name)
    return out


def draw_start(world: World, seed: int, sampling: Sampling = Sampling(),
               start: Mapping[str, float] | None = None, fault: Fault | None = None) -> StartState:
    """Draw a trial's start from ``world``'s declared errors (the module notes).

    ``start``: the commanded axes (default: the cell's MANIPULATOR START, else
    :func:`lama.sim.protocol.default_start`); ``fault``: an error beyond the
    declared ones, injected into the real world (:class:`Fault`).
    """
    if fault is not None:
        _check_fault(world, fault)
    rng = np.random.default_rng(seed)
    commanded = commanded_start(world, start)
    acc = world.manipulator.accuracy if sampling.positioning_error else 0.0
    hand = tuple(_uniform(rng, acc) for _ in HAND_TRANSLATIONS)
    if sampling.sensor_bias:
        bias = tuple(_uniform(rng, SENSOR_BIAS_FORCE) for _ in range(3)) + tuple(
            _uniform(rng, SENSOR_BIAS_TORQUE) for _ in range(3))
    else:
        bias = (0.0,) * 6
    errors: dict[str, Frame] = {}
    vise: Frame | None = None
    if sampling.uncertainty:
        for name in _drawn_parts(world):
            placed = world.parts[name]
            if placed.holder == "VISE" and vise is not None:
                continue  # the jaws keep every clamped part with the vise
            u = placed.uncertainty
            resting = placed.holder is None
            d = np.array([_uniform(rng, u.position) for _ in range(3)])
            yaw = _uniform(rng, u.angle)
            tx, ty = _uniform(rng, u.tilt), _uniform(rng, u.tilt)
            if resting:
                d[2] = 0.0
                tx = ty = 0.0
            rot = rot_z(yaw) @ rot_y(ty) @ rot_x(tx)
            p = placed.pose.translation
            err = Frame(rot, d + p - rot @ p, check=False)
            if resting:
                errors[name] = err
            else:
                vise = err
    if fault is not None and fault.kind == "misplaced":
        err = _misplaced(world, fault.part, np.random.default_rng((seed, 1)))
        if world.parts[fault.part].holder == "VISE":
            vise = err
        else:
            errors[fault.part] = err
    vise = vise if vise is not None else Frame.identity()
    true = _apply(world, hand, errors, vise)
    if fault is not None and fault.kind == "missing":
        true = _without(true, fault.part)
    elif fault is not None and fault.kind == "oversize":
        true = _oversized(true, fault.part, OVERSIZE_FACTOR)
    axes = dict(commanded)
    for i, axis in enumerate(HAND_TRANSLATIONS):
        axes[axis] = commanded[axis] + hand[i]
    for name in world.parts:
        if world.parts[name].holder == "VISE" and vise != Frame.identity():
            errors[name] = vise
    return StartState(seed, sampling, world, true, commanded, axes, hand, bias, errors, vise,
                      rng.bit_generator.state, fault)


def _check_fault(world: World, fault: Fault) -> None:
    """Refuse a fault the cell cannot have: an unknown part; a part misplaced
    that declares no UNCERTAINTY, or whose pose no start draws."""
    if fault.part is None:
        return
    if fault.part not in world.parts:
        raise LamaUserError(f"expected a part of the cell in --fault {fault} ({', '.join(sorted(world.parts)) or 'none'}), "
                            f"found {fault.part}")
    placed = world.parts[fault.part]
    if fault.kind == "misplaced":
        u = placed.uncertainty
        if u.position == 0.0 and u.angle == 0.0 and u.tilt == 0.0:
            raise LamaUserError(f"expected misplaced:PART to name a part that declares an UNCERTAINTY, "
                                f"found {fault.part}, which declares none")
        if placed.holder not in (None, "VISE"):
            raise LamaUserError(f"expected misplaced:PART to name a part resting or clamped in the vise, "
                                f"found {fault.part}, held by {placed.holder}")


def _misplaced(world: World, name: str, rng: np.random.Generator) -> Frame:
    """The error of ``misplaced:name``: every declared bound times
    :data:`MISPLACED_FACTOR`, each with a drawn sign (a resting part along x and
    y and about the vertical, a clamped one also along z and tilted), through
    the part's origin, as :func:`draw_start` draws its errors."""
    placed = world.parts[name]
    u, k = placed.uncertainty, MISPLACED_FACTOR

    def signed(bound: float) -> float:
        return float(rng.choice((-1.0, 1.0))) * k * bound

    resting = placed.holder is None
    d = np.array([signed(u.position) for _ in range(3)])
    yaw = signed(u.angle)
    tx, ty = signed(u.tilt), signed(u.tilt)
    if resting:
        d[2] = 0.0
        tx = ty = 0.0
    rot = rot_z(yaw) @ rot_y(ty) @ rot_x(tx)
    p = placed.pose.translation
    return Frame(rot, d + p - rot @ p, check=False)


def _without(world: World, name: str) -> World:
    """``world`` with the part ``name`` gone; what it carried is carried by nothing."""
    parts = {n: (replace(p, holder=None) if p.holder == name else p) for n, p in world.parts.items() if n != name}
    return replace(world, parts=parts)


def _scaled_frame(f: Frame, k: float) -> Frame:
    return Frame(f.rotation, np.asarray(f.translation) * k, check=False)


def _scaled_part(part: Part, k: float) -> Part:
    """``part`` scaled by ``k`` about its own frame: every primitive's lengths and
    every object's offset (a similarity, so links and nested parts stay true)."""
    def prim(p):
        if isinstance(p, Cuboid):
            return replace(p, x=p.x * k, y=p.y * k, z=p.z * k)
        if isinstance(p, Cylinder):
            return replace(p, radius=p.radius * k, length=p.length * k)
        raise LamaModelError(f"expected a CYL or RECT primitive to scale, found {type(p).__name__}")

    objects = tuple(replace(o, primitive=prim(o.primitive), frame=_scaled_frame(o.frame, k),
                            link=_scaled_frame(o.link, k)) for o in part.objects)
    return replace(part, objects=objects, subparts={n: _scaled_part(s, k) for n, s in part.subparts.items()})


def _oversized(world: World, name: str, k: float) -> World:
    """``world`` with the part ``name`` ``k`` times as large, about its origin; a
    part resting on something is raised so that its lowest point stays where it
    was (it still rests, and sinks into nothing), a part in the vise widens the
    jaws' opening by its growth across them (the jaws still close on it)."""
    placed = world.parts[name]
    big = _scaled_part(placed.part, k)
    lo0, hi0 = placed.part.bounds(placed.pose)
    lo1, hi1 = big.bounds(placed.pose)
    pose = placed.pose
    if placed.holder is None:
        pose = Frame.translation_only((0.0, 0.0, float(lo0[2] - lo1[2]))) @ pose
    parts = dict(world.parts)
    parts[name] = replace(placed, part=big, pose=pose)
    out = replace(world, parts=parts)
    if placed.holder == "VISE" and world.vise is not None and "VISE" in world.fixtures:
        grow = float((hi1[1] - lo1[1]) - (hi0[1] - lo0[1]))
        vise = replace(world.vise, opening=world.vise.gap + grow)
        fixtures = dict(out.fixtures)
        fixtures["VISE"] = replace(fixtures["VISE"], part=vise.part())
        out = replace(out, vise=vise, fixtures=fixtures)
    return out


def nominal_start(world: World, start: Mapping[str, float] | None = None, seed: int = 0) -> StartState:
    """The start with nothing drawn: the cell exactly as declared."""
    return draw_start(world, seed, Sampling.none(), start)


def _apply(world: World, hand: tuple[float, float, float], errors: Mapping[str, Frame], vise: Frame) -> World:
    """``world`` with the drawn errors: what rests moved by its own, what the vise
    clamps and the VISE by the vise's, what the hand holds by the hand's offset;
    what is attached to a part follows it."""
    out = world
    shift = Frame.translation_only(hand)
    for name, placed in world.parts.items():
        if placed.holder == "HAND":
            out = out.moved(name, shift @ out.parts[name].pose)
        elif placed.holder == "VISE":
            out = out.moved(name, vise @ out.parts[name].pose)
        elif name in errors:
            out = out.moved(name, errors[name] @ out.parts[name].pose)
    if "VISE" in out.fixtures:
        fixtures = dict(out.fixtures)
        fixtures["VISE"] = replace(fixtures["VISE"], pose=vise @ fixtures["VISE"].pose)
        out = replace(out, fixtures=fixtures)
    return out


__all__ = [
    "FAULT_KINDS",
    "Fault",
    "HAND_TRANSLATIONS",
    "MISPLACED_FACTOR",
    "OVERSIZE_FACTOR",
    "SLIP_FRICTION_FACTOR",
    "fault_options",
    "SENSOR_BIAS_FORCE",
    "SENSOR_BIAS_TORQUE",
    "Sampling",
    "StartState",
    "commanded_start",
    "draw_start",
    "nominal_start",
]
