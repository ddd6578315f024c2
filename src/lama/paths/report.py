"""What ``lama path CELL --part NAME --to POSE [--json]`` reports (thesis IV.7, IV.8).

:func:`path_report` is a pure function: it plans the path of one part from where
the cell puts it to ``goal_pose`` and returns a JSON-ready dict and the same
facts as text.  Lengths are in the cell's unit, R in radians.  A planning
failure is a report too (``"ok": false`` with the failure's evidence: the
command line exits 1 on it); a mistake in the input (an unknown part) raises
:class:`lama.errors.LamaUserError` (exit 2).

The report holds, in order: the grasp -- unless a grip is given, the one pick
and place chooses for carrying the part to ``goal_pose`` (thesis IV.1.3 (1)-(4),
:func:`lama.paths.pick.plan_pick_and_place`), with the grasp sets given up
because the hand could not reach or carry them -- and the hand's approach to it
(IV.1.3 (5)); the straight segment's check of the transfer -- what it hits and
where, the evidence for avoidance; the transfer path (IV.1.3 (6): method,
waypoints, length, each segment's method); the sampling queries, if any; and
the contacts the manipulator's accuracy makes unavoidable near the target, with
their ranges, for the Feedback Planner.
"""

from __future__ import annotations

from lama.errors import LamaModelError
from lama.geometry.frame import Frame
from lama.paths.approach import ApproachContacts, approach_contacts
from lama.paths.depart import LIFT, Departure
from lama.paths.errors import ClampedInVise, PathPlanningError
from lama.grasp import GraspOptions, Operation
from lama.grasp.report import choice_doc
from lama.paths.grip import Grip
from lama.paths.pick import LegPlan, PickAndPlace, TransferPlan, held_grip, plan_carry, plan_pick_and_place
from lama.paths.path import HandPose
from lama.paths.planner import PathOptions, PlannedPath
from lama.paths.scene import HAND
from lama.paths.segment import SegmentCheck
from lama.paths.tolerances import LIFT_MARGIN
from lama.spatial.world import World
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION


def _abbrev(unit: str) -> str:
    return UNIT_ABBREVIATION.get(unit, unit.lower())


def _pose_text(p: HandPose, k: float) -> str:
    return f"({p.x * k:.4g}, {p.y * k:.4g}, {p.z * k:.4g}) R {p.r:.4g}"


def _pose_dict(p: HandPose, k: float) -> dict:
    return {"x": p.x * k, "y": p.y * k, "z": p.z * k, "r": p.r}


def _straight_text(chk: SegmentCheck, u: str, carry: bool = False) -> str:
    what = "the straight carry" if carry else "the straight segment"
    if chk.clear:
        return f"{what} is clear"
    by: dict[tuple[str, str], int] = {}
    for c in chk.collisions:
        by[(c.mover, c.solid)] = by.get((c.mover, c.solid), 0) + 1
    hits = "; ".join(f"{m} into {s} ({n} piece pair{'s' if n != 1 else ''})" for (m, s), n in by.items())
    return f"{what} collides: {hits}"


def _contacts_text(contacts: ApproachContacts, k: float, u: str, desired: bool = False) -> list[str]:
    """The contacts the accuracy makes unavoidable near the target; ``desired``:
    those with the set-down's supports are set apart (reported with it)."""
    if not contacts.potential and not contacts.ranges:
        other = " other than the part on its support" if desired else ""
        return [f"no contact{other} is unavoidable near the target at an accuracy of {contacts.accuracy * k:.4g} {u}"]
    lines = [f"contacts unavoidable near the target (accuracy {contacts.accuracy * k:.4g} {u}):"]
    pairs = dict.fromkeys((r.mover, r.mover_label, r.solid, r.label) for r in contacts.ranges)
    pairs.update(dict.fromkeys((c.mover, c.mover_label, c.solid, c.label) for c in contacts.potential))
    for m, ml, s, sl in pairs:
        spans = []
        for r in contacts.ranges:
            if (r.mover, r.mover_label, r.solid, r.label) != (m, ml, s, sl):
                continue
            if r.axis == "APPROACH":
                spans.append(f"on the approach from {-r.lo * k + 0.0:.4g} to {-r.hi * k + 0.0:.4g} {u} before the goal")
            else:
                spans.append(f"along {r.axis} from {r.lo * k:+.4g} to {r.hi * k:+.4g} {u}")
        lines.append(f"  {m} {ml} against {s} {sl}: " + ("; ".join(spans) if spans else "within the interaction volume only"))
    return lines


def _direction_text(d: Departure) -> str:
    x, y, z = d.direction
    if abs(x) < 1e-9 and abs(y) < 1e-9:
        return ("straight up" if z > 0 else "straight down") if d.kind == LIFT else (
            "straight down" if z > 0 else "straight up")
    sign = 1.0 if d.kind == LIFT else -1.0
    return f"along ({sign * x + 0.0:.4g}, {sign * y + 0.0:.4g}, {sign * z + 0.0:.4g})"


def _departure_text(d: Departure | None, k: float, u: str, accuracy: float) -> list[str]:
    """The lift or set-down leg, what it leaves or lands on and why that far."""
    if d is None:
        return []
    on = "; ".join(dict.fromkeys(f"{s.mover} {s.mover_label} on {s.solid} {s.label}" for s in d.supports))
    own = d.height - LIFT_MARGIN - accuracy
    why = (f"margin {LIFT_MARGIN * k:.4g} + accuracy {accuracy * k:.4g} + the part's uncertainty "
           f"{max(own, 0.0) * k:.4g} {u}")
    if d.kind == LIFT:
        lines = [f"lift: {d.distance * k:.4g} {u} {_direction_text(d)} off {', '.join(d.solids)}, "
                 f"from {_pose_text(d.start, k)} to {_pose_text(d.end, k)}, clear by {d.height * k:.4g} {u} ({why})",
                 f"  desired contacts at its start (the part on its support): {on}"]
    else:
        lines = [f"set-down: {d.distance * k:.4g} {u} {_direction_text(d)} onto {', '.join(d.solids)}, "
                 f"from {_pose_text(d.start, k)} to {_pose_text(d.end, k)}, starting {d.height * k:.4g} {u} "
                 f"clear ({why})",
                 f"  desired contacts at its end (the part on its support): {on}"]
    if d.possible_contacts:
        met = ", ".join(dict.fromkeys(f"{c.mover} {c.mover_label} / {c.solid} {c.label}" for c in d.possible_contacts))
        lines.append(f"  the uncertain parts' interaction volumes cannot all be avoided; it may touch: {met}")
    return lines


def _grasp_doc(pick: PickAndPlace, k: float) -> dict:
    """The chosen grasp as ``lama grasp`` reports it, with the grasp sets given up."""
    doc = choice_doc(pick.choice, k)
    doc["rejected"] = [r.to_dict() for r in pick.rejected]
    return doc


def _path_lines(planned: PlannedPath, k: float, u: str) -> list[str]:
    lines = [f"path: {planned.method}, {len(planned.path)} waypoints, {planned.path.length() * k:.4g} {u}"
             + (f", R turns {planned.path.turn():.4g}" if planned.path.turn() else "")]
    for i, w in enumerate(planned.path.waypoints):
        how = "" if i == 0 else f"  ({planned.legs[i - 1].method})"
        lines.append(f"  {i + 1:2d} {_pose_text(w, k)}{how}")
    for q in planned.queries:
        lines.append(f"  RRT-Connect query: {q.status}, {q.motions_checked} motions checked, "
                     f"{q.raw_waypoints} waypoints shortcut to {q.waypoints}")
    return lines


def _uncertainty_lines(leg: LegPlan) -> list[str]:
    """What the cell's declared uncertainty does to a leg (IV.2)."""
    if leg.avoids_uncertainty:
        return []
    met = ", ".join(dict.fromkeys(f"{c.mover} {c.mover_label} / {c.solid} {c.label}" for c in leg.possible_contacts))
    return [f"the uncertain parts' interaction volumes cannot all be avoided; it may touch: {met or '-'}"]


def path_report(world: World, part_name: str, goal_pose: Frame, unit: str = "INCH", *,
                grip: Grip | None = None, options: PathOptions | None = None,
                grasp_options: GraspOptions = GraspOptions(), open_vise: bool = False) -> tuple[dict, str]:
    """Plan ``part_name``'s path to ``goal_pose`` (the part's frame in the table's)
    and report it as (JSON-ready dict, text); see the module notes.  With
    ``grip`` the part is held that way and no grasp or approach is planned.
    ``open_vise``: a part clamped in the vise is let go by the vise opening
    first (without it, its removal is a ``ClampedInVise`` failure)."""
    if unit not in LENGTH_UNITS:
        raise LamaModelError(f"expected a length unit ({', '.join(LENGTH_UNITS)}), found {unit}")
    if part_name not in world.parts:
        raise LamaModelError(
            f"expected a movable part of the cell, found {part_name}; parts: {', '.join(world.parts) or 'none'}"
        )
    k = 1.0 / LENGTH_UNITS[unit]
    u = _abbrev(unit)
    doc: dict = {"part": part_name, "unit": unit, "angle_unit": "RADIAN"}
    lines = [f"path of {part_name} (lengths in {u}, R in radians)"]
    placed = world.parts[part_name]
    in_hand = grip is None and placed.holder == HAND
    if in_hand:  # already in the hand: carried as the cell holds it, no grasp to choose
        grip = held_grip(world, part_name)
    try:
        if grip is None:
            op = Operation(part_name, (goal_pose,), name=f"MOVE {part_name}")
            pick = plan_pick_and_place(world, op, grasp_options=grasp_options, path_options=options,
                                       open_vise=open_vise)
            g, leg = pick.grip, pick.transfer_leg
            doc["grasp"] = _grasp_doc(pick, k)
            doc["approach"] = pick.approach_leg.to_dict(unit)
            at_grasp = approach_contacts(pick.approach_leg.scene, pick.approach.path)
            doc["approach"]["unavoidable_contacts"] = at_grasp.to_dict(unit)
            lines.append(f"grasp: {pick.choice.chosen.name} ({pick.choice.chosen.label}), "
                         f"hand at {_pose_text(leg.planned.path.start, k)}, open {pick.choice.opening * k:.4g} {u} "
                         f"on the way down")
            for r in pick.rejected:
                lines.append(f"  given up: {r.grasp_set} ({r.leg.lower()}: {r.error.message})")
            lines.append("approach (the hand, empty):")
            lines.extend("  " + line for line in _path_lines(pick.approach, k, u))
            lines.extend("  " + line for line in _uncertainty_lines(pick.approach_leg))
            lines.extend("  " + line for line in _contacts_text(at_grasp, k, u))
        else:
            g = grip
            leg = plan_carry(world, part_name, g, goal_pose, options, open_vise=open_vise)
        planned, scene = leg.planned, leg.scene
        start, goal = planned.path.start, planned.path.goal
        doc["grip"] = {"opening": g.opening * k, "hand_start": _pose_dict(start, k), "hand_goal": _pose_dict(goal, k),
                       "given": grip is not None and not in_hand, "held": in_hand}
        if in_hand:
            lines.append(f"{part_name} is in the hand (HELD-BY HAND): carried as the cell's START holds it")
        lines.append(f"carry: closed on {g.opening * k:.4g} {u}; hand from {_pose_text(start, k)} to {_pose_text(goal, k)}")
    except PathPlanningError as e:
        doc["ok"] = False
        doc["error"] = e.evidence()
        lines.append(f"no path: {e.message}")
        if isinstance(e, ClampedInVise):
            lines.append(f"the {e.vise} holds {e.part} at an opening of {e.opening * k:.4g} {u}")
        if e.blocking:
            lines.append(f"blocked by: {', '.join(e.blocking)}")
        return doc, "\n".join(lines)
    transfer = leg if isinstance(leg, TransferPlan) else None
    lift = None if transfer is None else transfer.lift
    set_down = None if transfer is None else transfer.set_down
    contacts = approach_contacts(scene, planned.path)
    landed = {(s.mover, s.solid) for s in set_down.supports} if set_down is not None else set()
    desired, contacts = contacts.partition(landed)
    doc["ok"] = True
    doc["path"] = leg.to_dict(unit)
    doc["desired_contacts"] = desired.to_dict(unit)
    doc["unavoidable_contacts"] = contacts.to_dict(unit)
    if transfer is not None and transfer.vise_opened:
        lines.append(f"the VISE opens first: its jaws let {part_name} go")
    accuracy = float(world.manipulator.accuracy)
    lines.extend(_departure_text(lift, k, u, accuracy))
    lines.append(_straight_text(planned.straight, u, carry=lift is not None or set_down is not None))
    lines.extend(_path_lines(planned, k, u))
    lines.extend(_uncertainty_lines(leg))
    lines.extend(_departure_text(set_down, k, u, accuracy))
    if transfer is not None and transfer.pinched is not None:
        faces = ", ".join(dict.fromkeys(f"{s.solid} {s.label}" for s in transfer.pinched.supports))
        lines.append(f"no set-down: the destination pinches {part_name} between faces of {faces} that no "
                     f"direction leaves; it goes in along them, and its contacts there are the operation's")
    if set_down is not None:
        lines.extend(_contacts_text(contacts, k, u, desired=True))
    else:
        lines.extend(_contacts_text(contacts, k, u))
    return doc, "\n".join(lines)


__all__ = ["path_report"]
