"""Summaries of a model for people and programs (``lama check``, ``lama demo``).

Pure functions: a :class:`lama.read.model.Model` in, plain dicts (JSON-ready) and
text out.  Lengths are printed in the model's file unit, as LANGUAGE.md 2 asks.
"""

from __future__ import annotations

import math

from lama.geometry.decompose import decompose
from lama.geometry.mesh import true_volume
from lama.geometry.parts import Part
from lama.read.model import Model
from lama.tolerances import PRINT_ZERO
from lama.units import UNIT_ABBREVIATION, length_from_si, volume_from_si


def part_summary(part: Part, unit: str, pieces: bool = True) -> dict:
    """One part: its primitives, volumes (true and polyhedral), bounds, pieces."""
    tv, exact = true_volume(part)
    poly = part.polyhedral_volume()
    bounds = part.bounds()
    out = {
        "name": part.name,
        "root": part.root,
        "members": list(part.members),
        "subparts": list(part.subparts),
        "aliases": {k: list(v) for k, v in part.aliases.items()},
        "material": part.material,
        "density_kg_m3": part.density,
        "primitives": [
            {
                "name": o.name,
                "type": o.primitive.type_name,
                "offset": [length_from_si(x, unit) for x in o.frame.translation],
                "angles_rad": list(o.frame.angles()),
                "true_volume": volume_from_si(
                    o.primitive.true_volume(), unit
                ),
            }
            for o in part.objects
        ],
        "true_volume": volume_from_si(tv, unit),
        "true_volume_exact": exact,
        "polyhedral_volume": volume_from_si(poly, unit),
        "mass_kg": part.density * tv,
        "bounds": [[length_from_si(x, unit) for x in row] for row in bounds],
    }
    if pieces:
        d = decompose(part)
        out["convex_pieces"] = len(d.pieces)
        out["convex_surface_error"] = length_from_si(d.surface_error, unit)
    return out


def model_summary(model: Model, file: str) -> dict:
    """Every part of the model (top-level parts first, then nested ones)."""
    unit = model.unit
    nested = [n for n in model.parts if n not in model.top_parts]
    return {
        "file": file,
        "unit": unit,
        "files_read": len(model.files),
        "parts": [part_summary(model.parts[n], unit) for n in model.top_parts],
        "nested_parts": [part_summary(model.parts[n], unit, pieces=False) for n in nested],
        "objects": len(model.objects),
    }


def cell_summary(world, reports: dict, unit: str) -> dict:
    """Every solid of the world at its resolved pose, in the file's unit.

    A solid's ``offset`` is where its frame is; the VISE's part keeps the
    table's frame (its objects stand at the vise's AT, :class:`lama.spatial.world.Vise`),
    so its offset is where the vise stands: its AT on the table, moved by the
    fixture's pose, with its jaws' ``opening``."""
    out = {"manipulator": world.manipulator.name, "parts": {}, "fixtures": {}}
    for group, items in (("fixtures", world.fixtures), ("parts", world.parts)):
        for name, placed in items.items():
            at = placed.pose.translation
            if group == "fixtures" and name == "VISE" and world.vise is not None:
                at = placed.pose.apply([[world.vise.at[0], world.vise.at[1], 0.0]])[0]
            entry = {
                "offset": [length_from_si(x, unit) for x in at],
                "angles_deg": [math.degrees(a) for a in placed.pose.angles()],
                "bounds": [[length_from_si(x, unit) for x in row] for row in placed.part.bounds(placed.pose)],
            }
            if group == "fixtures" and name == "VISE" and world.vise is not None:
                entry["opening"] = length_from_si(world.vise.gap, unit)
            if group == "parts":
                entry["uncertainty"] = {
                    "position": length_from_si(placed.uncertainty.position, unit),
                    "angle_deg": math.degrees(placed.uncertainty.angle),
                }
                entry["solved"] = _solved(reports.get(name), unit)
            out[group][name] = entry
    return out


def _solved(report: dict | None, unit: str) -> dict | None:
    """A placement's search report (:func:`lama.constraints.placement.solve_placement`,
    SI) in the file's unit: the distance to NEAR in ``unit``, the turn in degrees."""
    if report is None:
        return None
    out = {k: v for k, v in report.items() if k not in ("theta_rad", "distance_to_near_m")}
    if "theta_rad" in report:
        out["theta_deg"] = math.degrees(report["theta_rad"])
    if "distance_to_near_m" in report:
        out["distance_to_near"] = length_from_si(report["distance_to_near_m"], unit)
    return out


def _fmt(x: float) -> str:
    return f"{x + 0.0:.6g}" if abs(x) > PRINT_ZERO else "0"


def format_summary(summary: dict) -> str:
    """The summary as text, one block per part."""
    u = UNIT_ABBREVIATION[summary["unit"]]
    lines = [f"{summary['file']}: {len(summary['parts'])} parts, {summary['objects']} objects (units: {summary['unit']})"]
    for p in summary["parts"] + summary["nested_parts"]:
        lo, hi = p["bounds"]
        exact = "" if p["true_volume_exact"] else " (estimated)"
        lines.append(f"  PART {p['name']}  root {p['root']}  {p.get('material') or 'density ' + _fmt(p['density_kg_m3']) + ' kg/m^3'}")
        lines.append(
            f"    volume {_fmt(p['true_volume'])} {u}^3 true{exact}, {_fmt(p['polyhedral_volume'])} {u}^3 polyhedral;"
            f" mass {_fmt(p['mass_kg'] * 1000)} g"
        )
        lines.append(
            "    bounds (" + " ".join(_fmt(x) for x in lo) + ") .. (" + " ".join(_fmt(x) for x in hi) + f") {u}"
        )
        if "convex_pieces" in p:
            lines.append(f"    convex pieces {p['convex_pieces']} (outer surface within {_fmt(p['convex_surface_error'])} {u})")
        for prim in p["primitives"]:
            off = " ".join(_fmt(x) for x in prim["offset"])
            lines.append(f"      {prim['type']:<9} {prim['name']:<18} at ({off}) {u}")
        for alias, target in p["aliases"].items():
            lines.append(f"      ALIAS {alias} -> {' '.join(target)}")
    cell = summary.get("cell")
    if cell:
        lines.append(f"  CELL  manipulator {cell['manipulator']}")
        for group in ("fixtures", "parts"):
            for name, e in cell[group].items():
                off = " ".join(_fmt(x) for x in e["offset"])
                ang = " ".join(_fmt(x) for x in e["angles_deg"])
                how = " (solved by FINDSPACE)" if e.get("solved") else ""
                if "opening" in e:
                    how += f", jaws open {_fmt(e['opening'])} {u}"
                lines.append(f"    {name:<12} at ({off}) {u}, angles ({ang}) deg{how}")
    for name, steps in summary.get("assemblies", {}).items():
        lines.append(f"  ASSEMBLY {name}: {steps} steps, each able to start after the ones before it")
    return "\n".join(lines)
