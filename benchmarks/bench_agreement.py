"""Agreement of the two backends: the same programs from the same seeds, compared motion by motion.

Issue 10 ("Two executors that agree"), deliverable 6.  The Feedback Planner
checks what it writes on the kinematic backend before anyone spends physics
time on it; that check is worth what the two backends agree.  Each program
below runs on its cell once per seed on each backend, through
:func:`lama.verify.trial.run_trial` (the runner of ``lama run``): the same seed
draws the same start for both (:func:`lama.sim.start.draw_start`: the parts'
UNCERTAINTY, the hand's ACCURACY, the sensor's bias), so seed N of a program
here is ``lama run PROGRAM --cell CELL --backend kinematic|physics --seed N``.

The programs (``--programs``, comma-separated; all by default):

- ``inoue``, ``position-only``: examples/inoue/peg.llama and
  position-only.llama on examples/inoue/cell.lama, judged by FITS-IN as
  benchmarks/campaign_inoue.py judges them;
- ``grasp-lift``, ``clamp-reclamp``, ``hand-to-vise``, ``push-force``,
  ``guarded-stops``, ``ramp-comply``: benchmarks/agreement/NAME.llama, each on
  benchmarks/agreement/NAME.lama (each file says what it does and why).

The comparison, motion by motion: the k-th motion of one backend's trace with
the k-th of the other's (:class:`lama.llama.interpreter.MotionRecord`).  For
each, the termination on each backend, the difference of the axes' positions
after it (physics minus kinematic, every axis, as the manipulator reads them:
``ManipulatorBackend.positions()`` once the motion has ended) and of the
forces it ended on (``MotionResult.forces``).  A motion *ends differently*
when

- its termination differs (POSITION, FORCE, TIME), or
- an axis's position differs by more than the manipulator's ACCURACY plus its
  RESOLUTION, as the cell declares them (rotations: that length over
  :data:`ROTATION_RADIUS`, the radius the physical backend turns its
  rotations' RESOLUTION into a length with), or
- one backend never made it: it refused that motion (or reached a bound
  there), stopped earlier (an ERROR, a refusal, a bound), or went down
  another branch (the k-th motions are different statements).

A motion both backends refuse (the same statement, the same k) ends the same
way on both: it is a row of the table, "refused" on each, listed with both
messages, and not a difference.

A motion whose own displacements agree (within the same tolerances) but whose
positions differ is marked *carried*: the difference came from an earlier
motion.  It still counts.  Forces are reported, not counted: the table gives
the largest difference among the forces the motion names or drives (its
axes', its WHILE and WITH tests'), the JSON every reading.

Motions the semantics says cannot agree (how far a complying axis slides on
a frictional incline, say) are marked in the program, on the statement's own
line (any line of it), by a comment::

    (CHANGE Z BY -0.1 WITH (AND (ZFORCE = 5) (XFORCE = 0)))  ; agreement: may-differ <why>

They are listed apart, with their numbers and the reason, and never counted.
Trials are compared too: the outcome (assembled, error, limit, goal not met)
of each backend.

    python benchmarks/bench_agreement.py                      # seeds 0-4, every program, 2 workers
    python benchmarks/bench_agreement.py --seeds 2 --programs grasp-lift,inoue --json agreement.json
    python benchmarks/bench_agreement.py --strict             # exit 1 when anything unmarked differs

Output: per program a table of its motions (over the seeds), the differing
motions with why, the marked ones, the trials whose outcome differs; then a
summary with the counts and each backend's wall time (the ratio physics /
kinematic).  ``--json FILE`` writes all of it and every motion of every
trial, lengths in the cell's unit, angles in degrees, forces in newtons and
torques in newtons times the unit.  The results are the same for the same
arguments (the runs are seeded); wall times are the machine's.  Exit 0 (it
is a measurement); with ``--strict``, 1 when an unmarked motion ends
differently or a trial's outcome differs.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from lama.constraints.placement import build_world
from lama.constraints.relations import Ref, Relation
from lama.llama import read_program
from lama.read import load
from lama.sim.protocol import AXIS_FIELD, FORCE_FIELDS, ROTATION_AXES, Forces, thresholds
from lama.units import INCH, UNIT_ABBREVIATION, length_from_si
from lama.verify.trial import Goal, Trial, run_trial

ROOT = Path(__file__).resolve().parents[1]
AGREEMENT = Path(__file__).resolve().parent / "agreement"
INOUE = ROOT / "src" / "lama" / "examples" / "inoue"

#: The backends compared, in the order the report names them (the difference
#: is the second's minus the first's).
BACKENDS = ("kinematic", "physics")

#: The radius (metres) that turns a rotation into a length: 1 in, the physical
#: backend's ROTATION_RADIUS (lama.sim.physics.constants; not imported, so a
#: kinematic-only use of this module never loads MuJoCo).  A rotation agrees
#: within (ACCURACY + RESOLUTION) / ROTATION_RADIUS.
ROTATION_RADIUS = 1.0 * INCH

#: The comment that marks a motion the semantics says cannot agree.
MAY_DIFFER = re.compile(r";+\s*agreement:\s*may-differ\b[\s:,-]*(.*)$", re.IGNORECASE)

#: The Inoue programs' goal, as benchmarks/campaign_inoue.py states it: the
#: pin fully in the hole, within one RESOLUTION step of the bottom and the lean
#: a pin fully in can have, the parts' penetration below PENETRATION_LIMIT
#: times the clearance.
FITS = Relation("FITS-IN", (Ref(("PIN", "PIN-BODY")), Ref(("BLOCK", "HOLE"))))
FITS_LENGTH_TOL = 0.001 * INCH
PENETRATION_LIMIT = 0.2


@dataclass(frozen=True)
class Case:
    """One program on its cell; ``fits``: judged by the Inoue cell's FITS-IN."""

    program: Path
    cell: Path
    fits: bool = False


def _own(name: str) -> Case:
    return Case(AGREEMENT / f"{name}.llama", AGREEMENT / f"{name}.lama")


CASES: dict[str, Case] = {
    "inoue": Case(INOUE / "peg.llama", INOUE / "cell.lama", fits=True),
    "position-only": Case(INOUE / "position-only.llama", INOUE / "cell.lama", fits=True),
    "grasp-lift": _own("grasp-lift"),
    "clamp-reclamp": _own("clamp-reclamp"),
    "hand-to-vise": _own("hand-to-vise"),
    "push-force": _own("push-force"),
    "guarded-stops": _own("guarded-stops"),
    "ramp-comply": _own("ramp-comply"),
}


def _relative(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def may_differ_marks(text: str) -> dict[int, str]:
    """Line (1-based) -> reason of every ``; agreement: may-differ <reason>``
    comment in a program's text (a ``;`` inside a string does not start one)."""
    marks = {}
    for number, line in enumerate(text.splitlines(), 1):
        code, in_string = line, False
        for i, ch in enumerate(line):
            if ch == '"':
                in_string = not in_string
            elif ch == ";" and not in_string:
                code = line[i:]
                break
        else:
            continue
        m = MAY_DIFFER.match(code)
        if m:
            marks[number] = m.group(1).strip() or "marked may-differ"
    return marks


def tolerances(world) -> dict[str, float]:
    """Each axis's agreement tolerance (metres, radians): ACCURACY + RESOLUTION."""
    m = world.manipulator
    length = m.accuracy + m.resolution
    return {a: (length / ROTATION_RADIUS if a in ROTATION_AXES else length) for a in AXIS_FIELD}


# --- one trial on one backend -------------------------------------------------------------


def _forces_dict(f: Forces) -> dict[str, float]:
    return {k: float(getattr(f, k)) for k in Forces.__slots__}


def _named_forces(command) -> list[str]:
    """The forces a motion names or drives (the Forces fields): its axes', its
    WHILE tests', its WITH pushes' and complying axes'."""
    out: list[str] = []
    for m in command.motions:
        out.append(AXIS_FIELD[m.axis])
        if m.guard is not None:
            out.extend(FORCE_FIELDS[t.force] for t in thresholds(m.guard))
    out.extend(AXIS_FIELD[a] for a in command.comply if a in AXIS_FIELD)
    return list(dict.fromkeys(out))


#: A motion statement's head, at the place a run stopped.
_MOTION_FORM = re.compile(r"\(\s*(CHANGE|MOVE|SIMULT)\b", re.IGNORECASE)


def _stopped_at_motion(result, text: str) -> dict | None:
    """When a run stopped at a motion statement (refused, or a bound reached
    there), that statement as a motion of the trace that did not happen: its
    termination ``refused`` (an error) or ``limit``, no positions, no forces."""
    span = result.span
    if result.outcome.value not in ("error", "limit") or span is None:
        return None
    lines = text.splitlines()
    if not 0 < span.line <= len(lines):
        return None
    source = lines[span.line - 1][span.column - 1:]
    if not _MOTION_FORM.match(source):
        return None
    return {"at": str(span), "line": span.line, "end_line": span.end_line or span.line,
            "statement": source.split(";")[0].strip(),
            "termination": "refused" if result.outcome.value == "error" else "limit",
            "displacements": {}, "positions": {}, "forces": {}, "named_forces": [], "duration_s": 0.0,
            "contacts": [], "stop": True, "message": result.message}


def run_one(trial: Trial, text: str = "") -> dict:
    """Run ``trial`` and return it as plain values (SI): the outcome and every
    motion with the axes' positions after it; when it stopped at a motion
    statement (``text``: the program's source), that statement last, marked
    ``stop``.

    The positions are the trace's own (``MotionRecord.positions``: the
    backend's encoders once each motion has ended).
    """
    result = run_trial(trial)
    positions = [rec.positions for rec in result.trace]
    motions = []
    for k, rec in enumerate(result.trace):
        span = rec.span
        motions.append({
            "index": k,
            "at": str(span) if span else None,
            "line": span.line if span else None,
            "end_line": (span.end_line or span.line) if span else None,
            "statement": rec.text,
            "termination": rec.result.termination.value,
            "displacements": {a: float(v) for a, v in rec.result.displacements.items()},
            "positions": {a: float(v) for a, v in positions[k].items()},
            "forces": _forces_dict(rec.result.forces),
            "named_forces": _named_forces(rec.command),
            "duration_s": float(rec.result.duration),
            "contacts": list(rec.result.contacts),
            "stop": False,
        })
    stop = _stopped_at_motion(result, text)
    if stop is not None:
        motions.append({"index": len(motions), **stop})
    return {
        "backend": result.backend, "seed": result.seed, "outcome": result.outcome.value,
        "message": result.message, "at": str(result.span) if result.span else None,
        "line": result.span.line if result.span else None,
        "wall_s": result.wall_s, "simulated_s": result.simulated_s, "motions": motions,
        "result": result.to_dict(trial.unit),
    }


def _trial(case: Case, seed: int, backend: str) -> tuple[Trial, object, str]:
    model = load(case.cell)
    world, _ = build_world(model.cell, dict(model.parts))
    text = case.program.read_text()
    program = read_program(text, _relative(case.program))
    goals, max_penetration = (), None
    if case.fits:
        hole = world.resolve(("BLOCK", "HOLE"))[0].obj.primitive
        pin = world.resolve(("PIN", "PIN-BODY"))[0].obj.primitive
        clearance = hole.radius - pin.radius
        lean = 2.0 * (1.0 + PENETRATION_LIMIT) * clearance / hole.length
        goals = (Goal(FITS, "(FITS-IN [PIN PIN-BODY] [BLOCK HOLE])", length_tol=FITS_LENGTH_TOL, angle_tol=lean),)
        max_penetration = PENETRATION_LIMIT * clearance
    return Trial(program, world, goals, backend=backend, seed=seed, max_penetration=max_penetration,
                 unit=model.unit), world, text


def job(args) -> dict:
    """One program from one seed on each backend (a worker's job): both runs,
    the unit, the tolerances and the program's marks."""
    name, seed, backends = args
    case = CASES[name]
    runs = {}
    for backend in backends:
        trial, world, text = _trial(case, seed, backend)
        runs[backend] = run_one(trial, text)
    return {"program": name, "seed": seed, "file": _relative(case.program), "cell": _relative(case.cell),
            "unit": trial.unit, "tolerance": tolerances(world), "marks": may_differ_marks(case.program.read_text()),
            "runs": runs}


# --- the comparison ---------------------------------------------------------------------------


def _mark(motion: dict, marks: dict[int, str]) -> str | None:
    if motion is None or motion["line"] is None:
        return None
    for line in range(motion["line"], motion["end_line"] + 1):
        if line in marks:
            return marks[line]
    return None


def _missing(run: dict, backend: str) -> str:
    """Why ``run`` lacks a motion the other run made: it stopped before, or its program ended."""
    if run["outcome"] != "assembled" and run["at"] is not None:
        return f"{backend} never reached it (it stopped at {run['at']}: {run['message']})"
    return f"{backend} never reached it (its program ended)"


def compare(a: dict, b: dict, tolerance: dict[str, float], marks: dict[int, str],
            names: tuple[str, str] = BACKENDS) -> list[dict]:
    """The motions of two runs of a program (:func:`run_one`'s), pair by pair
    (module notes): per pair, each run's termination (keyed by ``names``), the
    differences (``b`` minus ``a``, SI) of positions and forces, whether it
    ends differently and why, whether the difference was carried from an
    earlier motion, and its mark."""
    a_name, b_name = names
    out = []
    for k in range(max(len(a["motions"]), len(b["motions"]))):
        ma = a["motions"][k] if k < len(a["motions"]) else None
        mb = b["motions"][k] if k < len(b["motions"]) else None
        first = ma or mb
        row = {"index": k, "at": first["at"], "line": first["line"], "statement": first["statement"],
               "termination": {}, "position_diff": {}, "positions_over": [], "force_diff": {},
               "named_force_diff": None, "differs": False, "carried": False, "why": [], "note": "",
               "may_differ": _mark(ma, marks) or _mark(mb, marks)}
        if ma is None or mb is None:
            absent_name, absent_run = (b_name, b) if mb is None else (a_name, a)
            row["termination"] = {a_name: ma["termination"] if ma else "not reached",
                                  b_name: mb["termination"] if mb else "not reached"}
            row["differs"], row["why"] = True, [_missing(absent_run, absent_name)]
            out.append(row)
            continue
        row["termination"] = {a_name: ma["termination"], b_name: mb["termination"]}
        if ma["stop"] or mb["stop"]:
            if ma["stop"] and mb["stop"] and ma["at"] == mb["at"] and ma["termination"] == mb["termination"]:
                row["note"] = f"both stopped there: {a_name}: {ma['message']}; {b_name}: {mb['message']}"
            else:
                row["differs"] = True
                row["why"] = [f"{name} {m['termination']} it ({m['message']})" if m["stop"] else
                              f"{name} ended it by {m['termination']}"
                              for name, m in ((a_name, ma), (b_name, mb))]
                if ma["at"] != mb["at"]:
                    row["why"].append(f"different statements: {a_name} at {ma['at']}, {b_name} at {mb['at']}")
            out.append(row)
            continue
        if ma["at"] != mb["at"]:
            row["differs"] = True
            row["why"] = [f"different statements: {a_name} at {ma['at']} {ma['statement']}, "
                          f"{b_name} at {mb['at']} {mb['statement']}"]
            out.append(row)
            continue
        why = []
        if ma["termination"] != mb["termination"]:
            why.append(f"ends by {ma['termination']} on {a_name}, by {mb['termination']} on {b_name}")
        axes = [x for x in ma["positions"] if x in mb["positions"]]
        diff = {x: mb["positions"][x] - ma["positions"][x] for x in axes}
        row["position_diff"] = diff
        over = [x for x in axes if abs(diff[x]) > tolerance.get(x, float("inf"))]
        row["positions_over"] = over
        if over:
            why.append("positions differ: " + ", ".join(f"{x} by {diff[x]:+.3g}" for x in over))
        own = set(ma["displacements"]) | set(mb["displacements"])
        own_agree = all(abs(mb["displacements"].get(x, 0.0) - ma["displacements"].get(x, 0.0)) <= tolerance.get(x, float("inf"))
                        for x in own)
        row["carried"] = bool(over) and own_agree and ma["termination"] == mb["termination"]
        fd = {f: mb["forces"][f] - ma["forces"][f] for f in ma["forces"]}
        row["force_diff"] = fd
        named = list(dict.fromkeys(ma["named_forces"] + mb["named_forces"]))
        if named:
            f = max(named, key=lambda n: abs(fd[n]))
            row["named_force_diff"] = [f, fd[f], ma["forces"][f], mb["forces"][f]]
        row["differs"], row["why"] = bool(why), why
        out.append(row)
    return out


def outcome_differs(runs: dict, backends=BACKENDS) -> bool:
    a, b = (runs[x] for x in backends)
    return a["outcome"] != b["outcome"]


# --- the report -------------------------------------------------------------------------------


_TORQUE_FIELDS = frozenset(("rx", "ry", "rz", "vrx", "vry", "vrz"))


def _axis_value(axis: str, v: float, unit: str) -> float:
    """A position or difference on ``axis`` in the report's units (degrees for rotations)."""
    return math.degrees(v) if axis in ROTATION_AXES else length_from_si(v, unit)


def _force_value(field: str, v: float, unit: str) -> float:
    return v * length_from_si(1.0, unit) if field in _TORQUE_FIELDS else v


def _axis_unit(axis: str, unit: str) -> str:
    return "deg" if axis in ROTATION_AXES else UNIT_ABBREVIATION[unit]


def _terms(values: list[str]) -> str:
    counts: dict[str, int] = {}
    for v in values:
        counts[v] = counts.get(v, 0) + 1
    if len(counts) == 1:
        return next(iter(counts))
    return ", ".join(f"{v} {n}" for v, n in counts.items())


def _short(text: str, n: int) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _motion_json(m: dict, unit: str) -> dict:
    return {**{k: v for k, v in m.items() if k not in ("displacements", "positions", "forces")},
            "displacements": {x: _axis_value(x, v, unit) for x, v in m["displacements"].items()},
            "positions": {x: _axis_value(x, v, unit) for x, v in m["positions"].items()},
            "forces": {f: _force_value(f, v, unit) for f, v in m["forces"].items()}}


def _row_json(r: dict, unit: str) -> dict:
    named = r["named_force_diff"]
    return {**{k: v for k, v in r.items() if k not in ("position_diff", "force_diff", "named_force_diff")},
            "position_diff": {x: _axis_value(x, v, unit) for x, v in r["position_diff"].items()},
            "force_diff": {f: _force_value(f, v, unit) for f, v in r["force_diff"].items()},
            "named_force_diff": (None if named is None else
                                 {"force": named[0], "diff": _force_value(named[0], named[1], unit),
                                  "values": [_force_value(named[0], v, unit) for v in named[2:]]})}


def summarize(results: list[dict], backends=BACKENDS) -> dict:
    """Per program and in all: trials, outcomes that differ, motions compared,
    those that end differently (carried among them), the marked ones, wall times."""
    def empty():
        return {"trials": 0, "outcome_differs": 0, "motions": 0, "differ": 0, "carried": 0, "may_differ": 0,
                "may_differ_differ": 0, **{f"{b}_wall_s": 0.0 for b in backends}}

    per: dict[str, dict] = {}
    total = empty()
    for res in results:
        s = per.setdefault(res["program"], empty())
        for acc in (s, total):
            acc["trials"] += 1
            acc["outcome_differs"] += outcome_differs(res["runs"], backends)
            for row in res["comparison"]:
                acc["motions"] += 1
                if row["may_differ"]:
                    acc["may_differ"] += 1
                    acc["may_differ_differ"] += row["differs"]
                elif row["differs"]:
                    acc["differ"] += 1
                    acc["carried"] += row["carried"]
            for b in backends:
                acc[f"{b}_wall_s"] += res["runs"][b]["wall_s"]
    return {"programs": per, "total": total}


def report(results: list[dict], summary: dict, seeds: range, out, backends=BACKENDS) -> None:
    a_name, b_name = backends
    w = out.write
    w(f"Agreement of {a_name} and {b_name}, seeds {seeds.start}-{seeds.stop - 1} "
      f"(difference: {b_name} minus {a_name})\n")
    programs = list(dict.fromkeys(r["program"] for r in results))
    for name in programs:
        rows = [r for r in results if r["program"] == name]
        unit = rows[0]["unit"]
        u = UNIT_ABBREVIATION[unit]
        tol = rows[0]["tolerance"]
        w(f"\n{name}: {rows[0]['file']} on {rows[0]['cell']}; tolerance {length_from_si(tol['X'], unit):.4g} {u}, "
          f"{_axis_value('R', tol['R'], unit):.3g} deg\n")
        # the motions over the seeds, keyed by their place in the trace and their statement
        groups: dict[tuple, list[tuple[int, dict]]] = {}
        for res in rows:
            for row in res["comparison"]:
                groups.setdefault((row["index"], row["at"]), []).append((res["seed"], row))
        w(f"  {'#':>2} {'line':>4}  {'statement':44s} {a_name:>12s} {b_name:>12s}  {'max |dpos|':>17s}  "
          f"{'max |dF| named':>15s}  differ\n")
        for (index, at), items in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1] or "")):
            first = items[0][1]
            ta = _terms([r["termination"][a_name] for _, r in items])
            tb = _terms([r["termination"][b_name] for _, r in items])
            dpos, dforce = "", ""
            best = None
            for _, r in items:
                for x, v in r["position_diff"].items():
                    scaled = abs(v) / tol.get(x, float("inf"))
                    if best is None or scaled > best[0]:
                        best = (scaled, x, v)
            if best is not None:
                dpos = f"{abs(_axis_value(best[1], best[2], unit)):.4f} {_axis_unit(best[1], unit)} {best[1]}"
            fbest = max((r["named_force_diff"] for _, r in items if r["named_force_diff"]),
                        key=lambda nf: abs(nf[1]), default=None)
            if fbest is not None:
                dforce = f"{abs(_force_value(fbest[0], fbest[1], unit)):.3g} {fbest[0]}"
            n = sum(r["differs"] for _, r in items)
            mark = " marked" if first["may_differ"] else (" carried" if any(r["carried"] for _, r in items) else "")
            line = first["line"] if first["line"] is not None else "-"
            w(f"  {index + 1:>2} {line:>4}  {_short(first['statement'], 44):44s} {_short(ta, 12):>12s} "
              f"{_short(tb, 12):>12s}  {dpos:>17s}  {dforce:>15s}  {n}/{len(items)}{mark}\n")
        differing = [(k, items) for k, items in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1] or ""))
                     if any(r["differs"] for _, r in items) and not items[0][1]["may_differ"]]
        if differing:
            w("  ends differently:\n")
            for (index, at), items in differing:
                bad = [(s, r) for s, r in items if r["differs"]]
                seeds_text = " ".join(str(s) for s, _ in bad)
                s0, r0 = bad[0]
                w(f"    #{index + 1} {at}: seeds {seeds_text}: {_why_in_unit(r0, unit)}"
                  f"{' (carried from an earlier motion)' if r0['carried'] else ''}\n")
        noted = [(k, items) for k, items in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1] or ""))
                 if any(r["note"] for _, r in items)]
        if noted:
            w("  stopped there on both backends (the same way, so not a difference):\n")
            for (index, at), items in noted:
                seeds_text = " ".join(str(s) for s, r in items if r["note"])
                note = next(r["note"] for _, r in items if r["note"])
                w(f"    #{index + 1} {at}: seeds {seeds_text}: {_short(note, 240)}\n")
        marked = [(k, items) for k, items in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1] or ""))
                  if items[0][1]["may_differ"]]
        if marked:
            w("  may differ (marked in the program, not counted):\n")
            for (index, at), items in marked:
                n = sum(r["differs"] for _, r in items)
                r0 = next((r for _, r in items if r["differs"]), items[0][1])
                detail = f": {_why_in_unit(r0, unit)}" if r0["differs"] else ""
                w(f"    #{index + 1} {at}: {r0['may_differ']} - {n}/{len(items)} differ{detail}\n")
        for res in rows:
            if outcome_differs(res["runs"], backends):
                ra, rb = res["runs"][a_name], res["runs"][b_name]
                w(f"  seed {res['seed']} outcome: {a_name} {_outcome(ra)}; {b_name} {_outcome(rb)}\n")
    w("\nSummary (motions: compared pairs over the seeds; differ: unmarked ones that end differently)\n")
    head = (f"  {'program':14s} {'trials':>6s} {'outcomes differ':>15s} {'motions':>7s} {'differ':>6s} {'carried':>7s} "
            f"{'marked':>6s} {a_name + ' s':>12s} {b_name + ' s':>10s} {'ratio':>7s}\n")
    w(head)
    for name, s in list(summary["programs"].items()) + [("total", summary["total"])]:
        wa, wb = s[f"{a_name}_wall_s"], s[f"{b_name}_wall_s"]
        ratio = f"{wb / wa:.0f}x" if wa > 0 else "-"
        w(f"  {name:14s} {s['trials']:>6d} {s['outcome_differs']:>15d} {s['motions']:>7d} {s['differ']:>6d} "
          f"{s['carried']:>7d} {s['may_differ']:>6d} {wa:>12.2f} {wb:>10.2f} {ratio:>7s}\n")


def _outcome(run: dict) -> str:
    if not run["message"]:
        return run["outcome"]
    where = f"line {run['line']}: " if run["line"] else ""
    return f"{run['outcome']} ({where}{_short(run['message'], 90)})"


def _why_in_unit(row: dict, unit: str) -> str:
    """A row's reasons, its position differences in the report's units."""
    parts = []
    for why in row["why"]:
        if why.startswith("positions differ:"):
            why = "positions differ: " + ", ".join(
                f"{x} by {_axis_value(x, row['position_diff'][x], unit):+.4f} {_axis_unit(x, unit)}"
                for x in row["positions_over"])
        parts.append(why)
    named = row["named_force_diff"]
    if named is not None and parts:
        f, _, va, vb = named
        parts.append(f"{f} {_force_value(f, va, unit):.3g} vs {_force_value(f, vb, unit):.3g}")
    return "; ".join(parts)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5, help="how many seeds (default 5)")
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=2, help="processes over the (program, seed) pairs")
    ap.add_argument("--programs", default=",".join(CASES), help="comma-separated, of: " + ", ".join(CASES))
    ap.add_argument("--json", default=None, metavar="FILE", help="write everything here")
    ap.add_argument("--strict", action="store_true",
                    help="exit 1 when an unmarked motion ends differently or a trial's outcome differs")
    args = ap.parse_args(argv)
    programs = [p.strip() for p in args.programs.split(",") if p.strip()]
    unknown = [p for p in programs if p not in CASES]
    if unknown or not programs:
        ap.error(f"expected programs among {', '.join(CASES)}, found {', '.join(unknown) or 'none'}")
    if args.seeds < 1 or args.workers < 1:
        ap.error("expected at least one seed and one worker")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    jobs = [(p, s, BACKENDS) for p in programs for s in seeds]
    began = time.perf_counter()
    with ProcessPoolExecutor(min(args.workers, len(jobs))) as pool:
        results = list(pool.map(job, jobs))
    wall = time.perf_counter() - began
    for res in results:
        res["comparison"] = compare(res["runs"][BACKENDS[0]], res["runs"][BACKENDS[1]], res["tolerance"], res["marks"])
    summary = summarize(results)
    report(results, summary, seeds, sys.stdout)
    sys.stdout.write(f"wall time {wall:.1f} s on {args.workers} workers\n")
    if args.json:
        doc = {
            "backends": list(BACKENDS), "seeds": list(seeds), "programs": programs,
            "units": "each program's cell unit for lengths, degrees for rotations, N for forces, "
                     "N times the unit for torques; differences are "
                     f"{BACKENDS[1]} minus {BACKENDS[0]}",
            "summary": summary, "wall_s": wall,
            "trials": [{
                "program": r["program"], "seed": r["seed"], "file": r["file"], "cell": r["cell"], "unit": r["unit"],
                "tolerance": {x: _axis_value(x, v, r["unit"]) for x, v in r["tolerance"].items()},
                "marks": {str(k): v for k, v in r["marks"].items()},
                "outcome_differs": outcome_differs(r["runs"]),
                "comparison": [_row_json(row, r["unit"]) for row in r["comparison"]],
                "runs": {b: {**{k: v for k, v in run.items() if k != "motions"},
                             "motions": [_motion_json(m, r["unit"]) for m in run["motions"]]}
                         for b, run in r["runs"].items()},
            } for r in results],
        }
        Path(args.json).write_text(json.dumps(doc, indent=1))
    if args.strict:
        t = summary["total"]
        return 1 if (t["differ"] or t["outcome_differs"]) else 0
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
