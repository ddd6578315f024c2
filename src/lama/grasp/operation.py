"""Legal grasps over an operation: the initial position, the motions, the destination
(thesis IV.1.3, IV.2).

"The generalized grasping problem can be solved by finding the legal position
ranges on each of the object's grasp sets, first in the initial and then in
the target environment, and intersecting these sets" (IV.1.1).  An operation
has more than one target: "there is whole sequence of motions which have to be
considered.  Grasping during these motions is treated very similarly to
grasping at one specified point; the only difference is that the volume the
hand occupies over the grasp set is projected along the path of the motion"
(IV.2).  So an :class:`Operation` is the part, the poses it passes through
after it is picked up (joined by straight motions) and the reaction forces the
operation is expected to put on it (V.2.3, for the choice).

:func:`legal_grasps` prunes every accessible grasp set (IV.5) at each stage
independently -- the initial position, each pose of the operation, each
straight motion -- and intersects the ranges.  Each stage keeps its own
evidence, so a grasp set already empty at the initial position still says
what the destination would have done to it (the thesis's IV.8 narrative needs
both: what the initial position rules out, and what the insertion does).

Uncertainty (IV.2): with ``GraspOptions.uncertainty`` (the default) each
stage's scene is built for the part in the hand, so every other part the cell
declares uncertain is pruned against as its interaction volume, and each
grasp set's opening allows for the part's own uncertainty at the initial
position (:func:`lama.grasp.prune.grip_error`), the same at every stage.

The transfer path from the initial position to the operation's first pose is
not a stage: it is computed after the grasp is chosen (IV.1.3 (5), (6);
``lama.paths``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lama.errors import LamaModelError
from lama.geometry.frame import Frame
from lama.grasp.gsets import GraspSet, aligned, principal_axis, tailor
from lama.grasp.prune import (
    COLLISION,
    HOLE_MOUTH,
    NOT_ACCESSIBLE,
    GraspOptions,
    GraspScene,
    GripError,
    Pruned,
    Ruling,
    grip_error,
    not_accessible,
    prune,
)
from lama.spatial.boxes import BoxSet, intersection_all
from lama.spatial.world import World
from lama.tolerances import DIRECTION_EPS


@dataclass(frozen=True)
class Reaction:
    """A force the operation is expected to put on the part (thesis V.2.3):
    ``force`` (newtons, world frame, at the last pose) acting at ``point``
    (metres, the part's frame)."""

    point: tuple[float, float, float]
    force: tuple[float, float, float]


@dataclass(frozen=True)
class Operation:
    """What happens to the part once it is in the hand.

    ``poses``: the part's poses after the initial one, in order, each reached
    from the one before by a straight motion: the part's origin runs straight
    while the part turns uniformly about the vertical through it (a pose that
    tilts the part is an error: the hand turns about z only); the last is the
    destination.
    None at all: the grasp at the initial position only.  ``reactions``: the
    expected reaction forces (V.2.3).  ``name`` labels reports.
    """

    part: str
    poses: tuple[Frame, ...] = ()
    reactions: tuple[Reaction, ...] = ()
    name: str = ""

    def stage_names(self) -> tuple[str, ...]:
        """INITIAL, then per pose ``POSE i`` (the last ``DESTINATION``) and per
        straight motion ``MOTION i`` (into pose i)."""
        names = ["INITIAL"]
        for i in range(len(self.poses)):
            names.append("DESTINATION" if i == len(self.poses) - 1 else f"POSE {i + 1}")
            if i > 0:
                names.append(f"MOTION {i}")
        return tuple(names)


@dataclass(frozen=True)
class GraspSetResult:
    """One grasp set over an operation: its pruning at every stage and the
    intersection.  ``gset.ranges`` is the range legal over the whole operation.
    ``grip``: the grasped part's own uncertainty the pruning allowed for (the
    opening) and the choice erodes by (:func:`lama.grasp.prune.grip_error`)."""

    gset: GraspSet
    stages: tuple[Pruned, ...]
    grip: GripError = GripError()

    @property
    def legal(self) -> BoxSet:
        return self.gset.ranges

    @property
    def usable(self) -> bool:
        """Whether the legal range has area: the faces where the hand only touches,
        left by the closed-set subtraction, are legal but never chosen."""
        return self.legal.measure() > 0.0

    @property
    def accessible(self) -> bool:
        return not any(r.reason == NOT_ACCESSIBLE for s in self.stages for r in s.rulings)

    def stage(self, name: str) -> Pruned:
        for s in self.stages:
            if s.stage == name:
                return s
        raise KeyError(f"expected a stage of the operation, found {name}; stages: {', '.join(s.stage for s in self.stages)}")

    def rulings(self) -> tuple[Ruling, ...]:
        return tuple(r for s in self.stages for r in s.rulings)

    @property
    def queries(self) -> int:
        return sum(s.queries for s in self.stages)

    @property
    def tests(self) -> int:
        return sum(s.tests for s in self.stages)


@dataclass(frozen=True)
class OperationGrasps:
    """Every grasp set of the part over an operation (accessible or not).
    ``interaction_volumes``: the solids some stage pruned against as their
    interaction volumes (IV.2), sorted."""

    operation: Operation
    initial_pose: Frame
    results: tuple[GraspSetResult, ...]
    interaction_volumes: tuple[str, ...] = ()

    def result(self, name: str) -> GraspSetResult:
        for r in self.results:
            if r.gset.name == name:
                return r
        raise KeyError(f"expected a grasp set of {self.operation.part}, found {name}; available: "
                       + ", ".join(r.gset.name for r in self.results))

    def legal(self) -> tuple[GraspSetResult, ...]:
        """The grasp sets with a legal range of some area left, in the order found."""
        return tuple(r for r in self.results if r.usable)

    @property
    def queries(self) -> int:
        return sum(r.queries for r in self.results)

    @property
    def tests(self) -> int:
        return sum(r.tests for r in self.results)


def turns_about_vertical_only(start: Frame, end: Frame) -> bool:
    """Whether the part's orientation at ``end`` is that at ``start`` turned about
    the vertical (the only turn the Little Robot's R makes, IV.5)."""
    rel = end.rotation @ start.rotation.T
    return bool(np.abs(rel[:, 2] - (0.0, 0.0, 1.0)).max() <= DIRECTION_EPS)


def stages(world: World, op: Operation):
    """(name, world at the stage, part pose, the motion's end pose or None,
    excluded solids): a static stage has no end; a MOTION stage starts at the
    pose and ends at the next one."""
    part = op.part
    placed = world.placed(part)
    moving = (part,) + tuple(world.carried_by(part))
    out = [("INITIAL", world, placed.pose, None, ())]
    previous = None
    names = op.stage_names()[1:]
    k = 0
    for i, pose in enumerate(op.poses):
        at = world.moved(part, pose)
        out.append((names[k], at, pose, None, ()))
        k += 1
        if previous is not None:
            if not turns_about_vertical_only(previous, pose):
                raise LamaModelError(f"expected the motions of {op.name or 'the operation'} to turn {part} about "
                                     f"the vertical at most (the hand turns about z only); pose {i + 1} tilts it")
            before = world.moved(part, previous)
            out.append((names[k], before, previous, pose, moving))
            k += 1
        previous = pose
    return out


def legal_grasps(world: World, operation: Operation, options: GraspOptions = GraspOptions(),
                 gsets: Sequence[GraspSet] | None = None) -> OperationGrasps:
    """Every grasp set of the operation's part pruned at each stage and intersected
    (thesis IV.1.3 (1)-(3), IV.2).

    ``gsets`` overrides the grasp sets tried (default: the part's, tailored to
    the manipulator at the initial pose, IV.5; the inaccessible ones are
    reported with their reason and never pruned).
    """
    placed = world.placed(operation.part)
    if operation.part not in world.parts:
        raise LamaModelError(f"expected a movable part to grasp, found the fixture {operation.part}")
    z_only = options.tailored(world.manipulator)
    if gsets is None:
        t = tailor(placed.part, placed.pose, z_only)
        tried, refused = t.accessible, t.inaccessible
    else:
        tried, refused = tuple(gsets), ()
    steps = stages(world, operation)
    scenes = {}
    results: list[GraspSetResult] = []
    for g in tried:
        pruned: list[Pruned] = []
        own = None
        # the hand opens once, at the initial position: its allowance for the
        # part's own uncertainty holds at every stage
        grip = grip_error(g, world, placed.pose) if options.uncertainty else GripError()
        for name, at, pose, disp, excluded in steps:
            if z_only and disp is None and not still_accessible(g, pose):
                pruned.append(not_accessible(g, f"at {name} the grasp set's principal axis is no longer vertical (IV.5)", name))
                continue
            key = (id(at), excluded)
            if key not in scenes:
                scenes[key] = GraspScene(at, excluded, grasped=operation.part, uncertainty=options.uncertainty)
            p = prune(g, scenes[key], pose, options=options, stage=name, motion_end=disp, own_rulings=own, grip=grip)
            if disp is None and own is None:
                # the part's own rulings hold at every pose of it (it is rigid)
                own = tuple(r for r in p.rulings if r.obstacle == g.part and r.reason in (COLLISION, HOLE_MOUTH))
            pruned.append(p)
        legal = intersection_all([p.legal for p in pruned]) if pruned else g.ranges
        results.append(GraspSetResult(g.with_ranges(legal), tuple(pruned), grip))
    for g, reason in refused:
        results.append(GraspSetResult(g.with_ranges(BoxSet.empty(2)), (not_accessible(g, reason),)))
    uncertain = tuple(sorted({n for scene in scenes.values() for n in scene.uncertain}))
    return OperationGrasps(operation, placed.pose, tuple(results), uncertain)


def still_accessible(gset: GraspSet, pose: Frame) -> bool:
    axis = principal_axis(gset)
    if axis is None:
        return True
    return aligned(pose.rotation @ axis, np.array([0.0, 0.0, 1.0]))


__all__ = ["GraspSetResult", "Operation", "OperationGrasps", "Reaction", "legal_grasps"]
