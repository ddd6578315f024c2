"""Pick and place: the grasp, the hand's way to it and the part's way to the
operation (thesis IV.1.3).

The thesis solves pick and place in six steps (IV.1.3):

    (1) Compute the ranges of legal grasp positions of the object in the
        initial position.  (2) Do the same for the destination.  (3) Intersect
        the ranges found in (1) and (2).  (4) Find the "best" legal grasp
        position in the intersection.  (5) Compute a collision free trajectory
        to this grasp position at the initial position of the object.
        (6) Calculate a path from the initial to the final position of the
        object.

and adds: "Finding a grasp position in the initial environment and the
trajectory to it are not completely independent operations.  If the position
is not reachable, a new grasp position must be chosen."

Steps (1)-(4) are :func:`lama.grasp.plan_grasp` over an
:class:`~lama.grasp.Operation` (its stages include the operation's own
straight motions, IV.2).  :func:`plan_pick_and_place` adds (5), the *approach*
-- the empty hand, open by the grasp's opening, from its start to the grasp,
the part an obstacle like any other -- and (6), the *transfer* -- the part in
the hand, the fingers closed on it, from its initial pose to the operation's
first pose -- on the planner of :mod:`lama.paths.planner`.  When either cannot
be planned the grasp set is dropped and the next best grasp is chosen from the
same ranges; every grasp set given up keeps the planner's evidence
(:class:`Rejected`).  When none is left, :class:`NoPickAndPlace` carries all of
it.

Each leg is planned first against the interaction volumes of the cell's
uncertain parts (IV.2: "the volumes used for detecting contacts are ... the
interaction volume"), else against the nominal cell with the contacts that
cannot always be avoided listed (:class:`LegPlan`).  A part already in the hand
is not picked up: :func:`held_grip` gives the grip the cell holds it by.

The approach starts where the cell's MANIPULATOR START puts the hand, else
above the table's centre at :data:`~lama.paths.tolerances.DEFAULT_START_HEIGHT`
(the backends' start, :mod:`lama.sim.protocol`), capped by the reach.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from lama.errors import LamaModelError
from lama.grasp import GraspChoice, GraspOptions, NoLegalGrasp, Operation, OperationGrasps, choose, legal_grasps
from lama.paths.errors import PathPlanningError
from lama.paths.grip import Grip
from lama.paths.path import HandPose, Reach
from lama.paths.planner import PathOptions, PathPlanner, PlannedPath
from lama.paths.scene import HAND, PathScene
from lama.paths.segment import Collision, check_path
from lama.paths.tolerances import DEFAULT_START_HEIGHT
from lama.spatial.intersection import Intersection, IntersectionIndex, Solid
from lama.spatial.uncertain import pose_uncertainty
from lama.spatial.world import World


@dataclass(frozen=True)
class Rejected:
    """A grasp set given up because its approach or transfer could not be
    planned: which leg (``APPROACH`` or ``TRANSFER``) and the planner's error."""

    grasp_set: str
    leg: str
    error: PathPlanningError

    def to_dict(self) -> dict:
        return {"grasp_set": self.grasp_set, "leg": self.leg, "error": self.error.evidence()}


class NoPickAndPlace(PathPlanningError):
    """No grasp of the part has both an approach and a transfer: ``rejected``
    holds the evidence of each grasp set tried; ``grasp`` the grasp failure
    when there was no legal grasp at all (:class:`lama.grasp.NoLegalGrasp`)."""

    def __init__(self, message: str, part: str, rejected: tuple[Rejected, ...], grasp: NoLegalGrasp | None = None):
        super().__init__(message)
        self.part = part
        self.rejected = rejected
        self.grasp = grasp

    @property
    def blocking(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(b for r in self.rejected for b in r.error.blocking))

    def evidence(self) -> dict:
        d = super().evidence()
        d.update(part=self.part, rejected=[r.to_dict() for r in self.rejected],
                 no_legal_grasp=None if self.grasp is None else str(self.grasp))
        return d


class PartPoseInCollision(PathPlanningError):
    """A pose of the operation puts the part itself into another solid: no grasp
    can help.  ``stage`` names the pose (``DESTINATION``, ``POSE 1``...);
    ``intersections`` are the overlaps found (part's primitive, solid, its
    primitive, depth, box)."""

    def __init__(self, message: str, part: str, stage: str, intersections: tuple[Intersection, ...]):
        super().__init__(message)
        self.part = part
        self.stage = stage
        self.intersections = tuple(intersections)

    @property
    def blocking(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(i.solid_b for i in self.intersections))

    def evidence(self) -> dict:
        d = super().evidence()
        d.update(part=self.part, stage=self.stage, intersections=[
            {"primitive": i.label_a, "solid": i.solid_b, "solid_primitive": i.label_b, "depth": i.depth,
             "box": [list(map(float, i.box.lo)), list(map(float, i.box.hi))]} for i in self.intersections])
        return d


def check_poses(world: World, operation: Operation) -> None:
    """Raise :class:`PartPoseInCollision` when a pose of the operation puts the
    part (and what it carries) into another solid (touching is not colliding)."""
    moving = {operation.part, *world.carried_by(operation.part)}
    index = IntersectionIndex(Solid.from_part(p.part, p.pose, name=n) for n, p in world.placed_all().items()
                              if n not in moving)
    for stage, pose in zip([n for n in operation.stage_names() if not n.startswith("MOTION")][1:], operation.poses):
        at = world.moved(operation.part, pose)
        hits = tuple(h for n in sorted(moving) for h in index.query(Solid.from_part(at.placed(n).part, at.placed(n).pose, name=n)))
        if hits:
            names = ", ".join(dict.fromkeys(f"{h.solid_a} {h.label_a} into {h.solid_b} {h.label_b}" for h in hits))
            raise PartPoseInCollision(f"the {stage.lower()} puts {operation.part} into another solid: {names}",
                                      operation.part, stage, hits)


@dataclass(frozen=True)
class PickAndPlace:
    """A planned pick and place (IV.1.3): the grasp chosen, the grip it gives,
    the approach (the empty hand to the grasp) and the transfer (the part in the
    hand to the operation's first pose), each a :class:`LegPlan`; ``rejected``:
    the better grasp sets given up on the way, with why."""

    operation: Operation
    choice: GraspChoice
    grip: Grip
    approach_leg: "LegPlan"
    transfer_leg: "LegPlan"
    rejected: tuple[Rejected, ...] = ()

    @property
    def approach(self) -> PlannedPath:
        return self.approach_leg.planned

    @property
    def transfer(self) -> PlannedPath:
        return self.transfer_leg.planned

    @property
    def transfer_scene(self) -> PathScene:
        """The nominal scene of the transfer (the rod in the hand against the cell)."""
        return self.transfer_leg.scene

    @property
    def grasp_pose(self) -> HandPose:
        return self.approach.path.goal


def grip_of(choice: GraspChoice) -> Grip:
    """The grip a grasp choice gives: the hand's frame in the part's, the fingers
    closed on the gripped primitive (its width between them)."""
    return Grip(choice.grasps.operation.part, choice.hand_frame, float(choice.gset.width))


def hand_start(world: World) -> HandPose:
    """Where the hand starts: MANIPULATOR START's X Y Z R where given, else x = y = 0,
    z = DEFAULT_START_HEIGHT (at most the reach's top), R = 0."""
    given = dict(world.manipulator.start)
    reach = Reach.of(world)
    z = given.get("Z", min(DEFAULT_START_HEIGHT, reach.hi[2]))
    return HandPose(float(given.get("X", 0.0)), float(given.get("Y", 0.0)), float(z), float(given.get("R", 0.0)))


def _without(grasps: OperationGrasps, name: str) -> OperationGrasps:
    return replace(grasps, results=tuple(r for r in grasps.results if r.gset.name != name))


@dataclass(frozen=True)
class LegPlan:
    """One leg of a pick and place: the path planned, the scene it was planned in
    (the nominal one), and what the cell's declared uncertainty does to it.

    The leg is planned first against the interaction volumes of every uncertain
    obstacle (IV.2); ``avoids_uncertainty`` says whether that succeeded.  When it
    did not -- the goal itself lies within an interaction volume, as next to an
    uncertain part it often does -- the leg is planned against the nominal cell
    and ``possible_contacts`` lists where its path meets interaction volumes:
    contacts that "cannot always be avoided" (IV.8), for the Feedback Planner.
    """

    planned: PlannedPath
    scene: PathScene
    avoids_uncertainty: bool
    possible_contacts: tuple[Collision, ...] = ()

    def to_dict(self, unit: str = "M") -> dict:
        d = self.planned.to_dict(unit)
        d["avoids_uncertainty"] = self.avoids_uncertainty
        d["possible_contacts"] = [c.to_dict(unit) for c in self.possible_contacts]
        return d


def _uncertain_obstacles(world: World) -> bool:
    carried = set(world.carried_by(HAND))
    return any(pose_uncertainty(world, n) is not None for n in world.placed_all() if n not in carried)


def plan_leg(world: World, start: HandPose, goal: HandPose, opening: float | None,
             options: PathOptions | None = None) -> LegPlan:
    """A path from ``start`` to ``goal`` for the hand open by ``opening`` and what
    ``world`` attaches to it, avoiding the interaction volumes where it can (see
    :class:`LegPlan`); raises the nominal planner's error when there is none."""
    nominal = PathScene.of(world, start, opening)
    if not _uncertain_obstacles(world):
        return LegPlan(PathPlanner(nominal, options).plan(start, goal), nominal, True)
    uncertain = PathScene.of(world, start, opening, interaction=True)
    try:
        return LegPlan(PathPlanner(uncertain, options).plan(start, goal), nominal, True)
    except PathPlanningError:
        planned = PathPlanner(nominal, options).plan(start, goal)
    possible = check_path(uncertain, planned.path).collisions
    return LegPlan(planned, nominal, False, possible)


def plan_approach(world: World, choice: GraspChoice, start: HandPose, options: PathOptions | None = None) -> LegPlan:
    """IV.1.3 (5): the empty hand, open by the grasp's opening, from ``start`` to
    the chosen grasp with the part where it is (an obstacle)."""
    return plan_leg(world, start, HandPose.of(choice.initial_hand_frame), choice.opening, options)


def plan_transfer(world: World, choice: GraspChoice, options: PathOptions | None = None) -> LegPlan:
    """IV.1.3 (6): the part in the hand, the fingers closed on it, from its initial
    pose to the operation's first pose (the grasp itself when there is none)."""
    op = choice.grasps.operation
    grip = grip_of(choice)
    grasp = HandPose.of(choice.initial_hand_frame)
    goal = grip.goal_pose(op.poses[0]) if op.poses else grasp
    held = world if world.parts[op.part].holder == HAND else world.attach(op.part, HAND)
    return plan_leg(held, grasp, goal, grip.opening, options)


def plan_pick_and_place(world: World, operation: Operation, *, start: HandPose | None = None,
                        grasp_options: GraspOptions = GraspOptions(),
                        path_options: PathOptions | None = None) -> PickAndPlace:
    """Steps (1)-(6) of IV.1.3 for ``operation``, backtracking over grasp sets
    (see the module notes).  Raises :class:`NoPickAndPlace` with the evidence."""
    if operation.part not in world.parts:
        raise LamaModelError(f"expected a movable part of the cell, found {operation.part}; "
                             f"parts: {', '.join(world.parts) or 'none'}")
    if world.parts[operation.part].holder == HAND:
        raise LamaModelError(f"expected {operation.part} to be picked up, found it already in the hand; "
                             f"carry it with the grip it is held by (lama.paths.pick.held_grip)")
    start = hand_start(world) if start is None else start
    check_poses(world, operation)
    grasps = legal_grasps(world, operation, grasp_options)
    rejected: list[Rejected] = []
    while True:
        try:
            choice = choose(grasps, world, grasp_options)
        except NoLegalGrasp as e:
            if rejected:
                names = ", ".join(f"{r.grasp_set} ({r.leg.lower()}: {r.error.message})" for r in rejected)
                raise NoPickAndPlace(f"expected a grasp of {operation.part} the hand can reach and carry, "
                                     f"found none: {names}", operation.part, tuple(rejected)) from None
            raise NoPickAndPlace(str(e), operation.part, (), e) from None
        leg = "APPROACH"
        try:
            approach = plan_approach(world, choice, start, path_options)
            leg = "TRANSFER"
            transfer = plan_transfer(world, choice, path_options)
        except PathPlanningError as e:
            rejected.append(Rejected(choice.chosen.name, leg, e))
            grasps = _without(grasps, choice.chosen.name)
            continue
        return PickAndPlace(operation, choice, grip_of(choice), approach, transfer, tuple(rejected))


def held_grip(world: World, part: str) -> Grip:
    """The grip a part the cell puts in the hand, (HELD-BY HAND), is held by: the
    hand where MANIPULATOR START puts it (:func:`hand_start`), open by START's G
    (default: fully open, as the backends start)."""
    placed = world.parts.get(part)
    if placed is None or placed.holder != HAND:
        raise LamaModelError(f"expected a part held by the hand, found {part}")
    hand = hand_start(world)
    opening = float(dict(world.manipulator.start).get("G", world.manipulator.max_opening))
    return Grip(part, placed.pose.inverse() @ hand.frame(), opening)


__all__ = ["LegPlan", "NoPickAndPlace", "PartPoseInCollision", "PickAndPlace", "Rejected", "check_poses", "grip_of",
           "hand_start", "held_grip", "plan_approach", "plan_leg", "plan_pick_and_place",
           "plan_transfer"]
