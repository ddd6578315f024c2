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

The transfer is the thesis's pick, move and put down (IV.1), planned by
:func:`plan_carry` (:class:`TransferPlan`): a *lift* off whatever the part
rests on or touches at its initial pose, along the direction that leaves every
such face (:mod:`lama.paths.depart`: straight up off the table), clear of them
by the lift height; the *carry* to the pose the same height clear of what the
part will rest on at the destination (rise-above, else RRT-Connect); and a
*set-down* straight onto it.  A part that touches nothing at an end has no leg
there (a part already in the hand, a destination in the air next to the pin).
No leg slides the part on a face -- except into a destination that pinches it
between faces no direction leaves (IV.8: the rod's bar goes down into a
cavity exactly as wide): the operation's pose asks for that contact, there is
no set-down, and the transfer records the pinch (``TransferPlan.pinched``) and
reports the contacts as the operation's.  A part pinched so at its *start*
cannot be lifted (:class:`~lama.paths.errors.NoDeparture`, ``trapped``): a
plan step must slide it out.

A part CLAMPED-BY the VISE cannot leave closed jaws: planning its removal
raises :class:`~lama.paths.errors.ClampedInVise`, naming the vise, unless the
caller says the vise opens first (``open_vise=True``: the approach comes down
onto the part in the closed vise; the jaws then open fully, letting go of
what they clamp, and the transfer lifts it off the vise's base).

The approach starts where the cell's MANIPULATOR START puts the hand, else
above the table's centre at :data:`~lama.paths.tolerances.DEFAULT_START_HEIGHT`
(the backends' start, :mod:`lama.sim.protocol`), capped by the reach.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from lama.errors import LamaModelError
from lama.grasp import GraspChoice, GraspOptions, NoLegalGrasp, Operation, OperationGrasps, choose, legal_grasps
from lama.geometry.frame import Frame
from lama.paths.depart import LIFT, SET_DOWN, Departure, plan_departure, supports
from lama.paths.errors import ClampedInVise, NoDeparture, PathPlanningError
from lama.paths.grip import Grip
from lama.paths.path import HandPose, Path, Reach
from lama.paths.planner import PathOptions, PathPlanner, PlannedPath, check_ends
from lama.paths.rise import Leg
from lama.paths.scene import HAND, PathScene
from lama.paths.segment import Collision, PathCheck, check_path
from lama.paths.tolerances import DEFAULT_START_HEIGHT
from lama.spatial.intersection import Intersection, IntersectionIndex, Solid
from lama.spatial.uncertain import VISE, pose_uncertainty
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
    transfer_leg: "LegPlan"  # a TransferPlan when the operation has a pose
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
             options: PathOptions | None = None, at: HandPose | None = None) -> LegPlan:
    """A path from ``start`` to ``goal`` for the hand open by ``opening`` and what
    ``world`` attaches to it, avoiding the interaction volumes where it can (see
    :class:`LegPlan`); raises the nominal planner's error when there is none.
    ``at``: where the hand is in ``world`` (default ``start``)."""
    at = start if at is None else at
    nominal = PathScene.of(world, at, opening)
    uncertain = PathScene.of(world, at, opening, interaction=True) if _uncertain_obstacles(world) else None
    return _plan_in(nominal, uncertain, start, goal, options)


def _plan_in(nominal: PathScene, uncertain: PathScene | None, start: HandPose, goal: HandPose,
             options: PathOptions | None) -> LegPlan:
    if uncertain is None:
        return LegPlan(PathPlanner(nominal, options).plan(start, goal), nominal, True)
    try:
        return LegPlan(PathPlanner(uncertain, options).plan(start, goal), nominal, True)
    except PathPlanningError:
        planned = PathPlanner(nominal, options).plan(start, goal)
    possible = check_path(uncertain, planned.path).collisions
    return LegPlan(planned, nominal, False, possible)


@dataclass(frozen=True)
class TransferPlan(LegPlan):
    """The transfer (IV.1.3 (6)) as the thesis's pick, move and put down: ``lift``
    (off the initial supports, or None), ``carry`` (the planned path between
    the lift's end and the set-down's start) and ``set_down`` (onto the
    destination's supports, or None), each a :class:`~lama.paths.depart.Departure`
    or a :class:`~lama.paths.planner.PlannedPath`.  ``planned`` is the whole
    transfer, grasp to destination, its legs' methods ``"lift"``, the carry's
    and ``"set-down"``; its ``method``, ``straight`` and ``queries`` are the
    carry's.  ``vise_opened``: the vise opened to let the part go first.
    ``pinched``: when the destination pinches the part between faces no
    direction leaves (the insertion's start of IV.8, the rod's bar as wide as
    the piston's cavity), the evidence (a ``trapped``
    :class:`~lama.paths.errors.NoDeparture`): there is no set-down, the carry
    ends at the destination and the contacts there are the operation's, for
    the Feedback Planner (IV.7.2)."""

    lift: Departure | None = None
    carry: PlannedPath | None = None
    set_down: Departure | None = None
    vise_opened: bool = False
    pinched: NoDeparture | None = None

    def to_dict(self, unit: str = "M") -> dict:
        d = super().to_dict(unit)
        d["lift"] = None if self.lift is None else self.lift.to_dict(unit)
        d["set_down"] = None if self.set_down is None else self.set_down.to_dict(unit)
        d["vise_opened"] = self.vise_opened
        d["pinched_at_destination"] = None if self.pinched is None else self.pinched.evidence()
        return d


def opened_vise(world: World) -> World:
    """``world`` with the vise's jaws fully open (its MAX-OPENING) and every part
    it clamped let go where it is (no longer CLAMPED-BY VISE)."""
    if world.vise is None or VISE not in world.fixtures:
        return world
    vise = replace(world.vise, opening=None)
    fixtures = dict(world.fixtures)
    fixtures[VISE] = replace(fixtures[VISE], part=vise.part())
    out = replace(world, vise=vise, fixtures=fixtures)
    for name, placed in world.parts.items():
        if placed.holder == VISE:
            out = out.attach(name, None)
    return out


def clamped_in_vise(world: World, part: str) -> ClampedInVise:
    """The error of a removal of ``part`` from the closed vise, with its contacts
    with the vise as evidence."""
    jaws = tuple(s for s in supports(world, part) if s.solid == VISE)
    where = ", ".join(dict.fromkeys(s.label for s in jaws)) or "its jaws"
    return ClampedInVise(f"expected the {VISE} to open before {part} leaves it, found {part} clamped in it "
                         f"(CLAMPED-BY {VISE}, touching {where}); plan the removal with the vise opening "
                         f"first (lama path --open-vise; open_vise=True in the library)", part, VISE, float(world.vise.gap) if world.vise else 0.0, jaws)


def plan_carry(world: World, part: str, grip: Grip, goal_pose: Frame, options: PathOptions | None = None, *,
               start: HandPose | None = None, open_vise: bool = False) -> TransferPlan:
    """``part`` in the hand by ``grip`` from where ``world`` puts it to
    ``goal_pose``: lift, carry, set-down (see the module notes).  ``start``: the
    hand at the part's initial pose (default: by the grip).  Raises
    :class:`~lama.paths.errors.ClampedInVise` for a clamped part unless
    ``open_vise``, :class:`~lama.paths.errors.NoDeparture` when a lift or a
    set-down cannot be made, and the planner's errors for the carry."""
    placed = world.parts[part]
    opened = False
    if placed.holder == VISE:
        if not open_vise:
            raise clamped_in_vise(world, part)
        world, opened = opened_vise(world), True
        placed = world.parts[part]
    in_hand = placed.holder == HAND
    start = grip.hand_pose(placed.pose) if start is None else start
    goal = grip.goal_pose(goal_pose)
    held = world if in_hand else world.attach(part, HAND)
    nominal = PathScene.of(held, start, grip.opening)
    uncertain = PathScene.of(held, start, grip.opening, interaction=True) if _uncertain_obstacles(held) else None
    check_ends(nominal, start, goal)
    lift = None if in_hand else plan_departure(LIFT, world, part, start, nominal, uncertain)
    pinched = None
    try:
        set_down = plan_departure(SET_DOWN, world.moved(part, goal_pose), part, goal, nominal, uncertain)
    except NoDeparture as e:
        if e.reason != "trapped":
            raise
        set_down, pinched = None, e
    a = start if lift is None else lift.far
    b = goal if set_down is None else set_down.far
    carry = _plan_in(nominal, uncertain, a, b, options)
    planned = carry.planned
    legs: list[Leg] = []
    segments = []
    if lift is not None:
        legs.append(Leg(lift.start, lift.end, "lift"))
        segments.append(lift.check)
    for leg, chk in zip(planned.legs, planned.check.segments):
        if not leg.start.same(leg.end):
            legs.append(leg)
            segments.append(chk)
    if set_down is not None:
        legs.append(Leg(set_down.start, set_down.end, "set-down"))
        segments.append(set_down.check)
    if legs:
        path = Path((start,) + tuple(leg.end for leg in legs), grip.opening)
        planned = PlannedPath(path, planned.method, tuple(legs), planned.straight, planned.queries,
                              PathCheck(path, tuple(segments)), planned.failures)
    possible = carry.possible_contacts + tuple(c for d in (lift, set_down) if d is not None
                                               for c in d.possible_contacts)
    return TransferPlan(planned, nominal, carry.avoids_uncertainty and not possible, possible,
                        lift, carry.planned, set_down, opened, pinched)


def plan_approach(world: World, choice: GraspChoice, start: HandPose, options: PathOptions | None = None) -> LegPlan:
    """IV.1.3 (5): the empty hand, open by the grasp's opening, from ``start`` to
    the chosen grasp with the part where it is (an obstacle)."""
    return plan_leg(world, start, HandPose.of(choice.initial_hand_frame), choice.opening, options)


def plan_transfer(world: World, choice: GraspChoice, options: PathOptions | None = None, *,
                  open_vise: bool = False) -> LegPlan:
    """IV.1.3 (6): the part in the hand, the fingers closed on it, from its initial
    pose to the operation's first pose -- lifted off its supports, carried and
    set down (:func:`plan_carry`) -- or, when the operation has no pose, the
    grasp itself."""
    op = choice.grasps.operation
    grip = grip_of(choice)
    grasp = HandPose.of(choice.initial_hand_frame)
    if not op.poses:
        held = world if world.parts[op.part].holder == HAND else world.attach(op.part, HAND)
        return plan_leg(held, grasp, grasp, grip.opening, options)
    return plan_carry(world, op.part, grip, op.poses[0], options, start=grasp, open_vise=open_vise)


def plan_pick_and_place(world: World, operation: Operation, *, start: HandPose | None = None,
                        grasp_options: GraspOptions = GraspOptions(),
                        path_options: PathOptions | None = None, open_vise: bool = False) -> PickAndPlace:
    """Steps (1)-(6) of IV.1.3 for ``operation``, backtracking over grasp sets
    (see the module notes).  Raises :class:`NoPickAndPlace` with the evidence;
    :class:`~lama.paths.errors.ClampedInVise` for a part clamped in the vise
    unless ``open_vise`` (the vise opens once the hand holds the part)."""
    if operation.part not in world.parts:
        raise LamaModelError(f"expected a movable part of the cell, found {operation.part}; "
                             f"parts: {', '.join(world.parts) or 'none'}")
    if world.parts[operation.part].holder == HAND:
        raise LamaModelError(f"expected {operation.part} to be picked up, found it already in the hand; "
                             f"carry it with the grip it is held by (lama.paths.pick.held_grip)")
    if world.parts[operation.part].holder == VISE and not open_vise and operation.poses:
        raise clamped_in_vise(world, operation.part)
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
            transfer = plan_transfer(world, choice, path_options, open_vise=open_vise)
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


__all__ = ["LegPlan", "NoPickAndPlace", "PartPoseInCollision", "PickAndPlace", "Rejected", "TransferPlan",
           "check_poses", "clamped_in_vise", "grip_of", "hand_start", "held_grip", "opened_vise", "plan_approach",
           "plan_carry", "plan_leg", "plan_pick_and_place", "plan_transfer"]
