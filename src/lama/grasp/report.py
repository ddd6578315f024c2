"""What ``lama grasp CELL --part NAME [--json]`` shows: every grasp set of a part at
its initial position, its legal ranges and why the rest is ruled out, and the
chosen grasp (thesis IV.3-IV.6).

Pure functions: :func:`grasp_report` returns a JSON-ready dict and the same
facts as text; it prints nothing.  With the options' ``uncertainty`` on it also
says how uncertain the part's own pose is, how far that puts each grasp off
(``grip_error``; the fingers open by its ``squeeze`` more on each side) and
which other solids were pruned against as their interaction volumes (IV.2).
Lengths are in the cell's unit, areas in its square, angles in radians
(LANGUAGE.md 2: "printing converts back to the file's unit").
"""

from __future__ import annotations


import numpy as np

from lama.geometry.frame import Frame
from lama.grasp.choose import GraspChoice, NoLegalGrasp, choose
from lama.grasp.operation import GraspSetResult, Operation, legal_grasps
from lama.grasp.prune import GraspOptions, pose_uncertainty
from lama.spatial.boxes import BoxSet, union_all
from lama.spatial.world import World
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION

_ANGLE_UNIT = "rad"


def _scales(result: GraspSetResult, k: float) -> np.ndarray:
    """Per parameter: the factor from SI to the report's units (angles stay radians)."""
    s = np.full(2, k)
    if result.gset.angle_axis is not None:
        s[result.gset.angle_axis] = 1.0
    return s


def _boxes(ranges: BoxSet, scale: np.ndarray) -> list[list[list[float]]]:
    return [[[float(lo * s), float(hi * s)] for lo, hi, s in zip(a, b, scale)] for a, b in zip(ranges.lo, ranges.hi)]


def _pose(frame: Frame, k: float) -> dict:
    return {"offset": [float(v * k) for v in frame.translation], "angles": [float(a) for a in frame.angles()]}


def _set_doc(result: GraspSetResult, k: float, unit: str) -> dict:
    g = result.gset
    scale = _scales(result, k)
    units = [_ANGLE_UNIT if i == g.angle_axis else UNIT_ABBREVIATION.get(unit, unit) for i in range(2)]
    reason = None
    if not result.accessible:
        reason = next(r.obstacle for s in result.stages for r in s.rulings if r.reason == "NOT-ACCESSIBLE")
    rulings = []
    by_cause: dict[tuple, list[BoxSet]] = {}
    for s in result.stages:
        for r in s.rulings:
            if r.reason != "NOT-ACCESSIBLE":
                by_cause.setdefault((r.stage, r.reason, r.volume, r.obstacle, r.primitive), []).append(r.ruled_out)
    causes = [{"stage": key[0], "reason": key[1], "volume": key[2], "obstacle": key[3], "primitive": key[4],
               "ruled_out_area": g.area(union_all(sets)) * k * k} for key, sets in by_cause.items()]
    for s in result.stages:
        for r in s.rulings:
            if r.reason == "NOT-ACCESSIBLE":
                continue
            rulings.append({
                "stage": r.stage, "reason": r.reason, "volume": r.volume, "obstacle": r.obstacle,
                "primitive": r.primitive, "ruled_out": _boxes(r.ruled_out, scale),
                "ruled_out_area": g.area(r.ruled_out) * k * k,
            })
    return {
        "name": g.name, "type": g.label, "kind": g.kind.value, "variant": g.variant, "primitive": g.primitive,
        "preference": g.preference, "accessible": result.accessible, "reason": reason,
        "parameters": list(g.parameters), "units": units,
        "surface": _boxes(g.surface, scale), "surface_area": g.area(g.surface) * k * k,
        "legal": _boxes(result.legal, scale), "legal_area": g.area(result.legal) * k * k,
        "usable": result.usable,
        "grip_error": {"parameters": [float(v * k) for v in result.grip.params], "squeeze": result.grip.squeeze * k},
        "stages": [{"stage": s.stage, "legal_area": g.area(s.legal) * k * k,
                    "finger_legal_area": g.area(s.finger_legal) * k * k,
                    "wrist_legal_area": g.area(s.wrist_legal) * k * k} for s in result.stages if result.accessible],
        "rulings": rulings,
        "ruled_out_by": causes,
    }


def choice_doc(choice: GraspChoice, k: float) -> dict:
    """The chosen grasp as a JSON-ready dict, lengths times ``k`` (the unit's
    scale: 1 / metres per unit), angles in radians."""
    c = choice.chosen
    g = choice.gset
    scale = _scales(choice.result, k)
    return {
        "grasp_set": c.name, "type": c.label, "primitive": g.primitive,
        "parameters": {name: float(v * s) for name, v, s in zip(g.parameters, c.params, scale)},
        "hand_in_part": _pose(choice.hand_frame, k), "hand": _pose(choice.initial_hand_frame, k),
        "opening": choice.opening * k, "robust": c.robust, "legal_area": c.area * k * k,
        "distance_to_centre_of_gravity": c.distance * k, "slip_torque_Nm": c.slip_torque,
    }


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _text(doc: dict) -> str:
    u = doc["unit_symbol"]
    where = "at its initial position" + (" and at the destination" if doc.get("destination") else "")
    lines = [f"grasps of {doc['part']} {where} ({u}; angles rad)"]
    unc = doc["uncertainty"]
    if unc is not None:
        held = "" if unc["source"] == doc["part"] else f" (it follows {unc['source']})"
        lines.append(f"  uncertain{held}: position +-{_fmt(unc['position'])} {u}, angle +-{_fmt(unc['angle'])} rad, "
                     f"tilt +-{_fmt(unc['tilt'])} rad: the grasp may be off by it, the fingers open wider for it")
    if doc["interaction_volumes"]:
        lines.append(f"  taken over their uncertainty (interaction volumes, IV.2): {', '.join(doc['interaction_volumes'])}")
    accessible = [s for s in doc["grasp_sets"] if s["accessible"]]
    refused = [s for s in doc["grasp_sets"] if not s["accessible"]]
    for s in accessible:
        lines.append(f"  {s['name']} ({s['type']}): legal {_fmt(s['legal_area'])} of {_fmt(s['surface_area'])} {u}^2"
                     + ("" if s["usable"] or not s["legal"] else " (touching only)"))
        for box in s["legal"][:6]:
            lines.append("      " + " x ".join(f"{p} [{_fmt(a)}, {_fmt(b)}]" for p, (a, b) in zip(s["parameters"], box)))
        if len(s["legal"]) > 6:
            lines.append(f"      ... {len(s['legal']) - 6} more boxes")
        for c in s["ruled_out_by"]:
            what = f"{c['obstacle']} {c['primitive']}".strip()
            lines.append(f"      ruled out at {c['stage']}: {c['reason'].lower()}, {c['volume']} with {what} "
                         f"({_fmt(c['ruled_out_area'])} {u}^2)")
    if refused:
        lines.append(f"  not accessible ({len(refused)}):")
        by_reason: dict[str, list[str]] = {}
        for s in refused:
            by_reason.setdefault(s["reason"], []).append(s["name"])
        for reason, names in by_reason.items():
            lines.append(f"      {', '.join(names)}: {reason}")
    c = doc["chosen"]
    if c is None:
        lines.append(f"no legal grasp: {doc['failure']}")
    else:
        params = ", ".join(f"{k} = {_fmt(v)}" for k, v in c["parameters"].items())
        hand = c["hand"]
        lines.append(f"chosen: {c['grasp_set']} ({c['type']}) at {params}"
                     f"{'' if c['robust'] else ' (tight: no room for the positioning error)'}")
        lines.append(f"  hand at ({', '.join(_fmt(v) for v in hand['offset'])}) {u}, "
                     f"angles ({', '.join(_fmt(v) for v in hand['angles'])}) rad, opening {_fmt(c['opening'])} {u}")
        lines.append(f"  grip {_fmt(c['distance_to_centre_of_gravity'])} {u} from the centre of gravity")
    lines.append(f"  {doc['intersections']['queries']} hand volumes intersected, "
                 f"{doc['intersections']['tests']} volume-solid tests")
    return "\n".join(lines)


def grasp_report(world: World, part_name: str, unit: str, options: GraspOptions = GraspOptions(),
                 destination: Frame | None = None) -> tuple[dict, str]:
    """Every grasp set of ``part_name`` at its initial position in ``world`` --
    and, given a ``destination`` (the part's pose there), at the destination
    too, the two intersected (IV.1.3 (1)-(3)) -- with its legal ranges and
    evidence, and the chosen grasp, as (JSON-ready dict, text).  ``unit`` is the
    cell's length unit (INCH, MM, M)."""
    if unit not in LENGTH_UNITS:
        raise ValueError(f"expected a length unit ({', '.join(LENGTH_UNITS)}), got {unit}")
    k = 1.0 / LENGTH_UNITS[unit]
    op = Operation(part_name, () if destination is None else (destination,), name=f"MOVE {part_name}")
    grasps = legal_grasps(world, op, options)
    failure = None
    choice = None
    try:
        choice = choose(grasps, world, options)
    except NoLegalGrasp as e:
        failure = str(e)
    pu = pose_uncertainty(world, part_name) if options.uncertainty else None
    uncertainty = None if pu is None else {
        "source": pu.source, "position": pu.uncertainty.position * k, "angle": float(pu.uncertainty.angle),
        "tilt": float(pu.uncertainty.tilt),
    }
    doc = {
        "part": part_name, "unit": unit, "unit_symbol": UNIT_ABBREVIATION.get(unit, unit), "angle_unit": _ANGLE_UNIT,
        "pose": _pose(grasps.initial_pose, k),
        "destination": None if destination is None else _pose(destination, k),
        "clearance": options.clearance_for(world.manipulator) * k,
        "uncertainty": uncertainty,
        "interaction_volumes": list(grasps.interaction_volumes),
        "grasp_sets": [_set_doc(r, k, unit) for r in grasps.results],
        "chosen": None if choice is None else choice_doc(choice, k),
        "ranking": [] if choice is None else [
            {"grasp_set": c.name, "preference": c.preference, "robust": c.robust, "legal_area": c.area * k * k,
             "area_bucket": c.area_bucket, "distance": c.distance * k, "slip_torque_Nm": c.slip_torque}
            for c in choice.ranking],
        "failure": failure,
        "intersections": {"queries": grasps.queries, "tests": grasps.tests},
    }
    return doc, _text(doc)


__all__ = ["choice_doc", "grasp_report"]
