"""One motion moved exactly from one pose inside the uncertainty: the check of a
contact history (thesis V.2.2; VII.2 "every history checked against sampled
exact contacts"; docs/feedback.md).

:func:`draw_pose` draws a pose of everything a
:class:`~lama.feedback.history.MotionStart` leaves uncertain -- the hand's
positioning error (uniform within +-ACCURACY along each table axis, as
:func:`lama.sim.start.draw_start` draws it), each held part's UNCERTAINTY in the
hand's frame and its grasp offset, and each world solid's declared UNCERTAINTY
(:func:`lama.spatial.uncertain.pose_uncertainty`'s ranges: the vise moves with
what it clamps) -- from a seeded generator, uniformly or at the ranges'
corners (``extreme``).  :func:`exact_contact` moves the true solids at that
pose along the motion with the kinematic backend's time-of-impact machinery
(:mod:`lama.sim.kinematic.contact`: exact for translations, conservative
advancement located to the probe length for turns) and says where the motion
stops and which pieces touch there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import numpy as np

from lama.feedback.history import TRANSLATION, HandMotion, MotionStart
from lama.geometry.frame import Frame, rot_x, rot_y, rot_z
from lama.sim.kinematic.contact import CONTACT_GAP, FIXED, GroupMotion, Item, Scene
from lama.spatial.intersection import Solid
from lama.spatial.uncertain import pose_uncertainty
from lama.feedback.tolerances import SAMPLE_TOL_LENGTH
from lama.tolerances import PROBE_FRACTION

_MOVING = 0


@dataclass(frozen=True)
class SampledPose:
    """One draw: ``hand_error`` (metres, table axes); ``displacements``: a
    world-to-world frame for every solid that moves by a drawn error (held parts
    included, before the hand's error)."""

    hand_error: tuple[float, float, float]
    displacements: Mapping[str, Frame]

    def __post_init__(self):
        object.__setattr__(self, "displacements", MappingProxyType(dict(self.displacements)))


@dataclass(frozen=True)
class ExactStop:
    """Where the exact motion stopped: ``displacement`` (inf: it ran its whole
    length), and the pairs (moving solid, piece, world solid, piece) touching
    there."""

    displacement: float
    pairs: tuple[tuple[str, str, str, str], ...]


def _draw(rng: np.random.Generator, bound: float, extreme: bool) -> float:
    if bound <= 0.0:
        return 0.0
    if extreme:
        return float(bound if rng.random() < 0.5 else -bound)
    return float(rng.uniform(-bound, bound))


def _about(rotation: np.ndarray, offset: np.ndarray, centre: np.ndarray) -> Frame:
    """The displacement ``x -> rotation (x - centre) + centre + offset``."""
    return Frame(rotation, centre + offset - rotation @ centre, check=False)


def draw_pose(start: MotionStart, rng: np.random.Generator, extreme: bool = False) -> SampledPose:
    """A pose of everything uncertain at ``start`` (the module notes)."""
    world = start.world
    acc = world.manipulator.accuracy
    hand_error = tuple(_draw(rng, acc, extreme) for _ in range(3))
    out: dict[str, Frame] = {}
    H = start.hand.rotation
    for name in world.carried_by("HAND"):
        placed = world.parts[name]
        u = placed.uncertainty
        local = np.array([_draw(rng, u.position, extreme) for _ in range(3)])
        ax, ay = _draw(rng, u.tilt, extreme), _draw(rng, u.tilt, extreme)
        az = _draw(rng, u.angle, extreme)
        turn = H @ rot_z(az) @ rot_y(ay) @ rot_x(ax) @ H.T
        offset = H @ local
        if start.grasp_range > 0.0:
            offset = offset + _draw(rng, start.grasp_range, extreme) * (H @ np.asarray(start.grasp_axis))
        out[name] = _about(turn, offset, placed.pose.translation)
    carried = set(world.carried_by("HAND"))
    by_source: dict[str, Frame] = {}
    for name in world.placed_all():
        if name in carried:
            continue
        pu = pose_uncertainty(world, name)
        if pu is None:
            continue
        if pu.source not in by_source:
            r = pu.ranges()
            d = np.array([_draw(rng, b, extreme) for b in r.position])
            ax, ay, az = (_draw(rng, b, extreme) for b in r.angles)
            by_source[pu.source] = _about(rot_z(az) @ rot_y(ay) @ rot_x(ax), d, np.asarray(pu.centre))
        out[name] = by_source[pu.source]
    return SampledPose(hand_error, out)


def _items(solid: Solid, group: int) -> list[Item]:
    out = []
    for piece in solid.pieces:
        tf = piece.transform
        out.append(Item(solid.name, piece.label, piece.geometry, np.array(tf.getRotation(), dtype=float),
                        np.array(tf.getTranslation(), dtype=float), np.array(piece.outer.vertices, dtype=float),
                        group))
    return out


def exact_contact(start: MotionStart, motion: HandMotion, pose: SampledPose) -> ExactStop:
    """Move the true solids at ``pose`` along ``motion`` until the first contact
    (the kinematic backend's rigid stop) and name the pairs touching there."""
    world = start.world
    shift = Frame.translation_only(pose.hand_error)
    hand_pose = shift @ start.hand
    items = _items(Solid.from_part(world.manipulator.hand(start.opening), hand_pose, name="HAND"), _MOVING)
    carried = set(world.carried_by("HAND"))
    for name, placed in world.placed_all().items():
        d = pose.displacements.get(name, Frame.identity())
        if name in carried:
            items += _items(Solid.from_part(placed.part, shift @ d @ placed.pose, name=name), _MOVING)
        else:
            items += _items(Solid.from_part(placed.part, d @ placed.pose, name=name), FIXED)
    if motion.kind == TRANSLATION:
        group = GroupMotion(np.asarray(motion.direction), np.zeros(3), np.zeros(3))
        rotating = False
    else:
        sign = 1.0 if motion.amount > 0 else -1.0
        group = GroupMotion(np.zeros(3), sign * hand_pose.axis(2), hand_pose.translation.copy())
        rotating = True
    probe = max(world.manipulator.resolution * PROBE_FRACTION, 10.0 * CONTACT_GAP)
    scene = Scene(items, {_MOVING: group}, probe, rotating)
    L = motion.length
    best = math.inf
    times = []
    for mover, other in scene.pairs(L):
        t = scene.toi(mover, other, L)
        if t <= L:
            times.append((t, (mover.owner, mover.label, other.owner, other.label), mover))
            best = min(best, t)
    if best > L:
        return ExactStop(math.inf, ())
    touching = []
    for t, key, mover in times:
        slack = (probe / max(group.speed_bound(mover), 1e-300)) if rotating else CONTACT_GAP
        if t <= best + slack:
            touching.append(key)
    return ExactStop(float(best), tuple(dict.fromkeys(touching)))


def displacement_tolerance(start: MotionStart, motion: HandMotion) -> float:
    """How far (the motion's unit) a sampled stop may lie outside its predicted
    interval: :data:`lama.feedback.tolerances.SAMPLE_TOL_LENGTH` for a
    translation; for a turn, two probe steps of the slowest moving piece (both
    the history's and this check's turns are located to one step).
    """
    if motion.kind == TRANSLATION:
        return SAMPLE_TOL_LENGTH
    world = start.world
    probe = max(world.manipulator.resolution * PROBE_FRACTION, 10.0 * CONTACT_GAP)
    c = start.hand.translation
    radii = [float(np.max(np.linalg.norm(p.outer.vertices - c, axis=1)))
             for p in Solid.from_part(world.manipulator.hand(start.opening), start.hand).pieces]
    for name in world.carried_by("HAND"):
        placed = world.parts[name]
        radii += [float(np.max(np.linalg.norm(p.outer.vertices - c, axis=1)))
                  for p in Solid.from_part(placed.part, placed.pose).pieces]
    return 2.0 * probe / max(min(radii), probe)


__all__ = ["ExactStop", "displacement_tolerance", "SampledPose", "draw_pose", "exact_contact"]
