"""The ``lama`` command (LANGUAGE.md 9).

Exit codes: 0 the job succeeded; 1 the job ran and failed; 2 the input is wrong
(a ``file:line:column`` message on standard error, no traceback).  Every
reporting subcommand takes ``--json`` and then prints one JSON document.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import traceback
from importlib import resources
from pathlib import Path

from lama import __version__
from lama.errors import LamaError, LamaUserError

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # usage errors are input errors: exit 2
        self.print_usage(sys.stderr)
        self.exit(EXIT_INPUT, f"{self.prog}: error: {message}\n")


def example_path(*parts: str) -> Path:
    """A bundled example file (the piston, ...), wherever LAMA is installed."""
    return Path(str(resources.files("lama").joinpath("examples", *parts)))


def _emit(args, document: dict, text: str) -> None:
    if getattr(args, "json", False):
        sys.stdout.write(json.dumps(document, indent=2) + "\n")
    else:
        sys.stdout.write(text + "\n")


def cmd_check(args) -> int:
    from lama.read.model import load
    from lama.summary import cell_summary, format_summary, model_summary

    for f in args.files:
        _readable(f)
    docs = []
    failed = None
    for f in args.files:
        model = load(f)
        doc = model_summary(model, f)
        if model.cell is not None:
            from lama.constraints.placement import build_world

            try:
                world, reports = build_world(model.cell, dict(model.parts))
            except LamaUserError:
                raise
            except LamaError as e:  # the cell was read but cannot be built (no room, ...): exit 1
                if not getattr(args, "json", False):
                    raise
                doc["ok"] = False
                doc["error"] = error_document(e)
                docs.append(doc)
                failed = e
                break
            doc["cell"] = cell_summary(world, reports, model.unit)
            if model.assemblies:  # a plan: every step can start, given the steps before it
                from lama.strategy.check import check_plan

                for plan in model.assemblies.values():
                    check_plan(plan, world)
                doc["assemblies"] = {name: len(plan.steps) for name, plan in model.assemblies.items()}
        doc["ok"] = True
        docs.append(doc)
    document = docs[0] if len(docs) == 1 else {"ok": failed is None, "files": docs}
    if failed is not None:
        _emit(args, document, "")
        sys.stderr.write(failure_text(failed) + "\n")
        return EXIT_FAILED
    _emit(args, document, "\n".join(format_summary(d) for d in docs))
    return EXIT_OK


def failure_text(e: LamaError) -> str:
    """A job's failure (exit 1) for standard error: ``file:line:column:`` and the
    source line with a caret where the failure names its place (a placement's
    relation, a program's statement), else ``lama: message``."""
    span = getattr(e, "span", None)
    if span is None or not getattr(span, "line", None):
        return f"lama: {e}"
    text = f"{span}: {e}"
    context = span.context()
    return text + ("\n" + context if context else "")


def error_document(e: LamaError) -> dict:
    """A failure as JSON: its kind, message, where (``file:line:column``, when
    known) and the evidence it carries (the part, support and obstacles of a
    placement that found no room, ...)."""
    doc = {"kind": type(e).__name__, "message": getattr(e, "message", None) or str(e)}
    span = getattr(e, "span", None)
    if span is not None:
        doc["location"] = str(span)
    for key in ("part", "support", "obstacles"):
        value = getattr(e, key, None)
        if isinstance(value, (str, int, float)) or (isinstance(value, tuple) and all(isinstance(v, str) for v in value)):
            doc[key] = list(value) if isinstance(value, tuple) else value
    return doc


def load_world(path: str):
    """The model of ``path`` and the world of its cell (placements solved)."""
    from lama.constraints.placement import build_world
    from lama.errors import LamaModelError
    from lama.read.model import load

    model = load(_readable(path))
    if model.cell is None:
        raise LamaModelError(f"expected a work cell in {path} (TABLE, PLACE, ...), found only parts")
    world, reports = build_world(model.cell, dict(model.parts))
    return model, world, reports


def cmd_query(args) -> int:
    from lama.constraints.evaluate import evaluate
    from lama.read.relations import read_relation
    from lama.read.sexpr import parse

    model, world, _ = load_world(args.cell)
    nodes = parse(args.relation, "<query>")
    if len(nodes) != 1:
        from lama.errors import LamaModelError

        raise LamaModelError(f"expected one relation, found {len(nodes)} forms", nodes[1].span if len(nodes) > 1 else None)
    relation = read_relation(nodes[0], model.unit)
    verdict = evaluate(relation, world)
    from lama.units import UNIT_ABBREVIATION, length_from_si

    doc = {"relation": str(relation), **verdict.to_dict(model.unit)}
    u = UNIT_ABBREVIATION[model.unit]
    detail = verdict.render(model.unit)
    text = (f"{'holds' if verdict.holds else 'does not hold'}: {args.relation}\n"
            f"  residual {length_from_si(verdict.residual, model.unit):.6g} {u}, angle {verdict.angle:.6g} rad"
            + (f"\n  {detail}" if detail else ""))
    _emit(args, doc, text)
    return EXIT_OK if verdict.holds else EXIT_FAILED


def _readable(path) -> str:
    """``path`` if it is a file this process can read; else an input error naming it."""
    from lama.errors import LamaUserError

    p = Path(path)
    if not p.exists():
        raise LamaUserError(f"expected a readable file, found no such file: {path}")
    if p.is_dir():
        raise LamaUserError(f"expected a readable file, found a directory: {path}")
    try:
        with open(p, "rb"):
            pass
    except OSError as e:
        raise LamaUserError(f"expected a readable file, found {path}: {e.strerror or e}") from None
    return str(path)


def _not_an_input(path, option: str, *inputs) -> None:
    """Refuse an output ``path`` that is one of the run's own ``inputs`` (writing
    it would destroy it)."""
    from lama.errors import LamaUserError

    p = Path(path)
    for given in inputs:
        q = Path(given)
        if p.exists() and q.exists() and p.resolve() == q.resolve():
            raise LamaUserError(f"expected {option} to name a new output file, found {path}, one of the run's inputs")


def _seed(text: str) -> int:
    """A ``--seed``: an integer from 0 (numpy's generators take no negative seed)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer from 0, found {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected an integer from 0, found {value}")
    return value


def _writable(path, folder: bool = False) -> str:
    """``path`` if this process can write it (a file, or with ``folder`` a folder it
    may create); else an input error naming it.  Nothing is created."""
    from lama.errors import LamaUserError

    p = Path(path)
    what = "folder" if folder else "file"
    if p.exists():
        if folder != p.is_dir():
            raise LamaUserError(f"expected a writable {what}, found a {'file' if folder else 'directory'}: {path}")
        if not os.access(p, os.W_OK):
            raise LamaUserError(f"expected a writable {what}, found {path} read-only")
        return str(path)
    parent = p.parent
    while not parent.exists() and folder and parent != parent.parent:
        parent = parent.parent
    if not parent.exists():
        raise LamaUserError(f"expected a writable {what}, found no folder {parent} for {path}")
    if not parent.is_dir():
        raise LamaUserError(f"expected a writable {what}, found {parent} is not a folder (for {path})")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise LamaUserError(f"expected a writable {what}, found the folder {parent} read-only (for {path})")
    return str(path)


class _TraceWriter:
    """The run's trace as JSON lines, written while the run goes (an interrupted run
    keeps what it did).  The first line says the units and frames of the rest:
    lengths in the program's unit, angles in radians, forces in newtons and
    torques in newton-metres (as LLAMA's torque thresholds and GETHF, docs/semantics.md), displacements along the axes each
    statement was written in (its LOCAL-REFF), forces along the table's axes and
    about the hand's origin between the fingertips."""

    def __init__(self, path: str):
        from lama.errors import LamaUserError

        try:
            self._file = open(path, "w", encoding="utf-8")
        except OSError as e:
            raise LamaUserError(f"expected a writable trace file, found {path}: {e.strerror or e}") from None
        self._path = path
        self._unit = "M"
        #: The pose samples of the motion under way, written on its line.
        self._samples: list[dict] = []

    def discard(self) -> None:
        """Remove the (closed) file: the run was refused before anything moved."""
        Path(self._path).unlink(missing_ok=True)

    def header(self, program: str, cell: str, backend: str, seed: int, unit: str) -> None:
        from lama.units import UNIT_ABBREVIATION

        self._unit = unit
        u = UNIT_ABBREVIATION[unit]
        self._write({"lama_trace": 1, "program": program, "cell": cell, "backend": backend, "seed": seed,
                     "units": {"length": u, "angle": "rad", "force": "N", "torque": "N*m", "time": "s"},
                     "frames": {"displacements": "the statement's own axes (its LOCAL-REFF)",
                                "forces": "the table's axes; torques about the hand's origin between the fingertips"}})

    def motion(self, rec) -> None:
        from lama.llama.names import ROTATIONS, VISE_ROTATIONS
        from lama.units import length_from_si

        unit = self._unit
        f = rec.result.forces
        doc = {
            "statement": rec.text, "at": str(rec.span) if rec.span else None,
            "termination": rec.result.termination.value,
            "displacements": {a: (v if a in ROTATIONS + VISE_ROTATIONS else length_from_si(v, unit)) for a, v in rec.displacements.items()},
            "forces": {"x": f.x, "y": f.y, "z": f.z, "rx": f.rx, "ry": f.ry, "rz": f.rz, "g": f.g, "vg": f.vg},
            "duration_s": rec.result.duration,
            "thresholds": self._thresholds(rec.command),
        }
        if self._samples:
            doc["samples"] = [{k: v for k, v in d.items() if k not in ("statement", "at")} for d in self._samples]
            self._samples = []
        self._write(doc)

    @staticmethod
    def _thresholds(command) -> dict:
        """The force and torque limits a motion ran under (N, N*m), by the reading
        they bound (``x y z rx ry rz g vg vry``): the magnitudes its WHILE tests,
        its WITH pushes, force limits and held forces name (a number, or a
        sorted list where one reading has several), and ``emergency``: the
        emergency stop on the forces and on the torques."""
        import math

        from lama.sim.protocol import AXIS_FIELD, FORCE_FIELDS, thresholds

        found: dict[str, set] = {}
        for m in command.motions:
            if m.guard is not None:
                for t in thresholds(m.guard):
                    found.setdefault(FORCE_FIELDS[t.force], set()).add(float(t.threshold))
            if m.push is not None:
                found.setdefault(AXIS_FIELD[m.axis], set()).add(abs(float(m.push)))
        bounds = [(a, f) for a, f in command.comply.items()]
        bounds += [(a, b) for a, r in command.comply_range.items() for b in r]
        for axis, b in bounds:
            if b != 0.0 and math.isfinite(b):
                found.setdefault(AXIS_FIELD[axis], set()).add(abs(float(b)))
        out: dict = {k: (min(v) if len(v) == 1 else sorted(v)) for k, v in sorted(found.items())}
        out["emergency"] = {"force": command.emergency_stop, "torque": command.torque_bound}
        return out

    def sample(self, rec) -> None:
        """One pose sample (lama.llama.interpreter.SampleRecord): the simulated time,
        the statement, every solid's frame in the table's ([x, y, z] in the
        program's unit, then the unit quaternion [qx, qy, qz, qw]), the grip's and
        the vise's openings (the unit), the vise's turn (rad); ``end`` on the
        sample taken once its motion ended.  A motion's samples ride on its
        line (``"samples"``, without the statement the line names); those of a
        motion that never ended (an interrupted run) are lines of their own at
        the close."""
        from lama.units import length_from_si

        unit = self._unit
        s = rec.sample
        poses = {}
        for name in s.poses:
            v = s.vector(name)
            poses[name] = [round(length_from_si(c, unit), 9) for c in v[:3]] + [round(c, 12) for c in v[3:]]
        doc = {"t": rec.time, "statement": rec.text, "at": str(rec.span) if rec.span else None, "poses": poses,
               "g": round(length_from_si(s.g, unit), 9), "vg": round(length_from_si(s.vg, unit), 9), "vry": s.vry}
        if s.end:
            doc["end"] = True
        self._samples.append(doc)

    def _flush_samples(self) -> None:
        """The samples of a motion that never ended, as lines of their own."""
        for doc in self._samples:
            self._file.write(json.dumps(doc) + "\n")
        self._samples = []
        self._file.flush()

    def _write(self, doc: dict) -> None:
        self._file.write(json.dumps(doc) + "\n")
        self._file.flush()

    def close(self) -> None:
        if not self._file.closed:
            self._flush_samples()
        self._file.close()


def cmd_run(args) -> int:
    """Run a LLAMA program on a backend over the cell: one trial (lama.verify.trial)."""
    from lama.llama import read_file
    from lama.read.relations import read_relation
    from lama.read.sexpr import parse
    from lama.verify.trial import Goal, Trial, run_trial

    _readable(args.program)
    _readable(args.cell)
    if args.trace:
        _writable(args.trace)
        _not_an_input(args.trace, "--trace", args.program, args.cell)
    model, world, _ = load_world(args.cell)
    program = read_file(args.program)
    goals = []
    for text in args.goal or ():
        nodes = parse(text, "<goal>")
        goals.extend(Goal(read_relation(n, model.unit), text if len(nodes) == 1 else "") for n in nodes)
    trial = Trial(program, world, tuple(goals), backend=args.backend, seed=args.seed, unit=model.unit)
    writer = _TraceWriter(args.trace) if args.trace else None
    try:
        if writer is not None:
            writer.header(str(args.program), str(args.cell), args.backend, args.seed, program.unit)
        # `lama verify --out` (still to come) is to write the same samples.
        result = run_trial(trial, writer.motion if writer is not None else None,
                           writer.sample if writer is not None else None)
    except LamaUserError:
        if writer is not None:  # refused before anything moved: no trace to keep
            writer.close()
            writer.discard()
            writer = None
        raise
    finally:
        if writer is not None:
            writer.close()
    unit = model.unit
    doc = {"program": str(args.program), "cell": str(args.cell), **result.to_dict(unit)}
    # The same in SI, as before (metres).
    doc["penetration_m"] = result.penetration.deepest
    doc["penetration_between_parts_m"] = result.penetration_between_parts
    if result.penetration.deepest_pair:
        doc["penetration_pair"] = list(result.penetration.deepest_pair)
    text = result.render(unit, what=str(args.program))
    from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION
    from lama.verify.campaign import PENETRATION_FRACTION, clearance_of

    clearance = clearance_of(goals, world)
    if clearance is not None:  # lama verify counts a trial past this bound as not assembled
        bound = PENETRATION_FRACTION * clearance
        doc["penetration_bound_m"] = bound
        doc["penetration_past_bound"] = result.penetration_between_parts > bound
        if doc["penetration_past_bound"]:
            k = 1.0 / LENGTH_UNITS[unit]
            text += (f"\n  note: the penetration between parts, {result.penetration_between_parts * k:.3g} "
                     f"{UNIT_ABBREVIATION[unit]}, is past {PENETRATION_FRACTION} x the clearance "
                     f"({bound * k:.3g} {UNIT_ABBREVIATION[unit]}): lama verify counts this trial as not assembled")
    _emit(args, doc, text)
    return EXIT_OK if result.assembled else EXIT_FAILED


def _pose_argument(to: str, angles: str | None, unit: str):
    """``--to "x y z"`` (file units, or unit wrappers) and ``--angles "ax ay az"``."""
    from lama.geometry.frame import Frame
    from lama.read.sexpr import SList, parse
    from lama.read.values import vector
    from lama.units import Dimension

    nodes = parse(to, "<--to>")
    offset = vector(nodes, Dimension.LENGTH, unit, SList(tuple(nodes)))
    rot = (0.0, 0.0, 0.0)
    if angles:
        anodes = parse(angles, "<--angles>")
        rot = vector(anodes, Dimension.ANGLE, unit, SList(tuple(anodes)))
    return Frame.from_offset_angles(offset, rot)


def cmd_grasp(args) -> int:
    from lama.grasp.report import grasp_report

    model, world, _ = load_world(args.cell)
    destination = None
    if args.to is not None:
        destination = _pose_argument(args.to, args.angles, model.unit)
    elif args.angles is not None:
        from lama.errors import LamaUserError

        raise LamaUserError("expected --to with --angles (the destination's position), found --angles alone")
    doc, text = grasp_report(world, args.part.upper(), model.unit, destination=destination)
    _emit(args, doc, text)
    return EXIT_OK if doc.get("chosen") else EXIT_FAILED


def cmd_path(args) -> int:
    from lama.paths.report import path_report

    model, world, _ = load_world(args.cell)
    goal = _pose_argument(args.to, args.angles, model.unit)
    doc, text = path_report(world, args.part.upper(), goal, model.unit, open_vise=args.open_vise)
    _emit(args, doc, text)
    return EXIT_OK if doc.get("ok", True) else EXIT_FAILED


def cmd_mjcf(args) -> int:
    """Write the cell's physical model, to open in MuJoCo's own viewer."""
    from lama.sim.mjcf import KEY_START, model_xml, start_axes
    from lama.units import UNIT_ABBREVIATION, length_from_si

    _writable(args.output)
    model, world, _ = load_world(args.cell)
    q = start_axes(world)
    xml = model_xml(world, q)
    try:
        Path(args.output).write_text(xml)
    except OSError as e:
        from lama.errors import LamaUserError

        raise LamaUserError(f"expected a writable output file, found {args.output}: {e}") from None
    unit, u = model.unit, UNIT_ABBREVIATION[model.unit]
    axes = {a: (v if a in ("R", "VRY") else length_from_si(v, unit)) for a, v in q.items()}
    held = [n for n, p in world.parts.items() if p.holder == "HAND"]
    clamped = [n for n, p in world.parts.items() if p.holder == "VISE"]
    doc = {"cell": str(args.cell), "output": str(args.output), "bytes": len(xml), "unit": unit,
           "keyframe": {"name": KEY_START, "axes": axes, "held": held, "clamped": clamped}}
    text = (f"wrote {args.output}: the MuJoCo model of {args.cell} ({len(xml)} bytes)\n"
            f"  keyframe {KEY_START} (the start state): the hand at ({' '.join(f'{axes[a]:.6g}' for a in 'XYZ')}) {u},"
            f" R {axes['R']:.6g} rad, G {axes['G']:.6g} {u}" + (f", holding {', '.join(held)}" if held else ""))
    if world.vise is not None:
        text += f"; the vise's jaws {axes['VG']:.6g} {u} apart" + (f", clamping {', '.join(clamped)}" if clamped else "")
    _emit(args, doc, text)
    return EXIT_OK


def cmd_export(args) -> int:
    from lama.geometry.mesh import export_part, mesh_volume
    from lama.read.model import load

    _writable(args.output)
    model = load(_readable(args.file))
    part = model.part(args.part)
    mesh = export_part(part, args.output)
    poly = part.polyhedral_volume()
    vol = mesh_volume(mesh)
    doc = {
        "part": part.name,
        "output": str(args.output),
        "triangles": int(len(mesh.faces)),
        "watertight": bool(mesh.is_watertight),
        "mesh_volume_m3": vol,
        "polyhedral_volume_m3": poly,
        "relative_difference": abs(vol - poly) / poly,
    }
    text = (
        f"wrote {args.output}: {part.name}, {doc['triangles']} triangles, "
        f"{'watertight' if doc['watertight'] else 'NOT watertight'}, volume matches the polyhedral model to "
        f"{doc['relative_difference']:.1e} relative"
    )
    _emit(args, doc, text)
    return EXIT_OK if doc["watertight"] else EXIT_FAILED


#: Where the thesis's IV.8 puts the rod (examples/piston/rod-onto-pin.lama): on
#: the pin's axis in the piston's cavity, inches in the table's frame.
IV8_ROD_DESTINATION = (1.045, 0.0, 1.944)


def _demo_pick_and_place() -> tuple[dict, str]:
    """The thesis's IV.8: the rod picked up from the table and carried onto the pin."""
    from lama.geometry.frame import Frame
    from lama.paths.report import path_report
    from lama.units import LENGTH_UNITS

    _, world, _ = load_world(str(example_path("piston", "rod-onto-pin.lama")))
    inch = LENGTH_UNITS["INCH"]
    goal = Frame.translation_only(tuple(v * inch for v in IV8_ROD_DESTINATION))
    doc, _ = path_report(world, "ROD", goal, "INCH")
    if not doc.get("ok"):
        return doc, f"IV.8, the rod onto the pin: no plan ({doc.get('error', {}).get('message', '')})"
    path = doc["path"]
    text = (f"IV.8, the rod onto the pin (examples/piston/rod-onto-pin.lama): grasp {doc['grasp']['grasp_set']}; "
            f"the hand comes down in {len(doc['approach']['waypoints']) - 1} legs; the straight way to the pin "
            f"hits {', '.join(path['straight']['blocking'])}, so the rod goes {path['method']}, "
            f"{len(path['waypoints'])} waypoints, {path['length']:.3g} in; contacts unavoidable there with "
            f"{', '.join(doc['unavoidable_contacts']['solids']) or 'nothing'}")
    return doc, text


def cmd_demo(args) -> int:
    """The main job on the bundled piston example: read the parts and the cell,
    check them, solve the cell's placements, export every part's mesh, and plan
    the thesis's pick and place of the rod onto the pin (IV.8)."""
    from lama.constraints.placement import build_world
    from lama.geometry.mesh import export_part
    from lama.read.model import load
    from lama.summary import cell_summary, format_summary, model_summary

    _writable(args.out, folder=True)
    model = load(example_path("piston", "cell.lama"))
    summary = model_summary(model, "examples/piston/cell.lama")
    world, reports = build_world(model.cell, dict(model.parts))
    summary["cell"] = cell_summary(world, reports, model.unit)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name in model.top_parts:
        target = out / f"{name.lower()}.glb"
        export_part(model.parts[name], target)
        written.append(str(target))
    summary["exported"] = written
    pick, pick_text = _demo_pick_and_place()
    summary["pick_and_place"] = pick
    text = format_summary(summary) + "\n" + "\n".join(f"  exported {w}" for w in written) + "\n" + pick_text
    _emit(args, summary, text)
    return EXIT_OK if pick.get("ok") else EXIT_FAILED


def cmd_view(args) -> int:
    """One self-contained HTML page of a cell, a plan or a parts file (lama.view)."""
    from lama.constraints.placement import build_world
    from lama.read.model import load
    from lama.view.build import view_page, view_scene
    from lama.view.trace import read_trace

    inputs = [args.file] + [f for f in (args.trace, args.program) if f]
    for f in inputs:
        _readable(f)
    _writable(args.output)
    _not_an_input(args.output, "-o", *inputs)
    model = load(args.file)
    world = None
    if model.cell is not None:
        world, _ = build_world(model.cell, dict(model.parts))
    elif args.grasp or args.path:
        raise LamaUserError(f"expected a work cell in {args.file} for --grasp or --path, found only parts")
    trace = read_trace(args.trace) if args.trace else None
    if args.program:
        from lama.llama import read_file

        read_file(args.program)  # a program that does not read is refused at its place
    paths = ()
    if args.path:
        if args.to is None:
            raise LamaUserError("expected --to with --path (where the part goes), found --path alone")
        paths = ((args.path.upper(), _pose_argument(args.to, args.angles, model.unit)),)
    elif args.to is not None or args.angles is not None:
        raise LamaUserError("expected --path PART with --to and --angles, found no --path")
    scene = view_scene(model, world, str(args.file), trace=trace, program_path=args.program,
                       grasps=tuple(g.upper() for g in args.grasp or ()), paths=paths)
    page = view_page(scene)
    try:
        Path(args.output).write_text(page, encoding="utf-8")
    except OSError as e:
        raise LamaUserError(f"expected a writable output file, found {args.output}: {e.strerror or e}") from None
    doc = {"file": str(args.file), "output": str(args.output), "bytes": len(page.encode("utf-8")),
           "solids": [s["name"] for s in scene["solids"]] + (["HAND"] if scene["hand"] else []),
           "grasps": [{"part": g["part"], "chosen": g["chosen"]} for g in scene["grasps"]],
           "paths": [{"part": p["part"], "ok": p["ok"], "legs": [leg["label"] for leg in p["legs"]]} for p in scene["paths"]],
           "trace": None if trace is None else {"motions": len(trace.motions), "samples": len(trace.samples),
                                                "duration_s": trace.duration}}
    text = (f"wrote {args.output}: {', '.join(doc['solids'])} ({doc['bytes'] / 1e6:.2f} MB)"
            + ("" if trace is None else f"; a replay of {len(trace.motions)} motions, {trace.duration:.3g} s simulated"))
    _emit(args, doc, text)
    return EXIT_OK


def cmd_plot(args) -> int:
    """Forces, torques and displacements over a run's trace (lama.view.plot)."""
    from lama.view.plot import write_forces_plot
    from lama.view.trace import read_trace

    _readable(args.trace)
    _writable(args.output)
    _not_an_input(args.output, "-o", args.trace)
    if Path(args.output).suffix.lower() not in (".svg", ".png", ".pdf"):
        raise LamaUserError(f"expected an output file ending in .svg, .png or .pdf, found {Path(args.output).name}")
    if args.contacts:  # a plan: compiled here, its motions' contact histories drawn
        from lama.feedback.compile import compile_plan
        from lama.view.contacts_plot import write_contacts_plot

        panels = write_contacts_plot(compile_plan(args.trace), args.output)
        doc = {"plan": str(args.trace), "output": str(args.output),
               "motions": [{"at": p.at, "kind": p.kind, "unit": p.unit, "length": p.length,
                            "contacts": [{"moving": b.moving, "world": b.world, "classes": list(b.classes),
                                          "earliest": b.earliest, "latest": b.latest} for b in p.bars],
                            "windows": [list(w) for w in p.windows]} for p in panels]}
        _emit(args, doc, f"wrote {args.output}: {len(panels)} motions, "
                         f"{sum(len(p.bars) for p in panels)} predicted contacts")
        return EXIT_OK
    trace = read_trace(args.trace)
    spans = write_forces_plot(trace, args.output)
    doc = {"trace": str(args.trace), "output": str(args.output), "motions": spans, "duration_s": trace.duration}
    _emit(args, doc, f"wrote {args.output}: {spans} motions over {trace.duration:.3g} s simulated")
    return EXIT_OK


def cmd_compile(args) -> int:
    """Compile an assembly plan into a LLAMA program (the Feedback Planner, thesis V; docs/compile.md)."""
    from lama.feedback.compile import compile_plan
    from lama.feedback.report import explain

    _readable(args.plan)
    if args.decisions:
        _readable(args.decisions)
    for out in (args.output, args.explain):
        if out:
            _writable(out)
            _not_an_input(out, "-o" if out == args.output else "--explain", args.plan, args.plan)
            if args.decisions:
                _not_an_input(out, "-o" if out == args.output else "--explain", args.decisions, args.decisions)
    if not args.feedback and (args.decisions or args.explain):
        from lama.errors import LamaUserError

        raise LamaUserError(f"expected no {'--decisions' if args.decisions else '--explain'} with --no-feedback "
                            "(the position-only program senses nothing: no strategy, no predicted error)")
    if args.feedback:
        result = compile_plan(args.plan, decisions=args.decisions or ())
    else:
        from lama.feedback.baseline import compile_baseline

        result = compile_baseline(args.plan)
    if args.output:
        Path(args.output).write_text(result.text)
    if args.explain:
        Path(args.explain).write_text(explain(result))
    doc = {"ok": True, "command": "compile", "output": args.output, "explain": args.explain, **result.to_dict()}
    if args.output:
        text = f"wrote {args.output}: {len(result.bounds)} motions, every one force-bounded"
        if result.undecided:
            text += (f"; {len(result.undecided)} predicted error(s) left undecided, decided by the defaults: "
                     + ", ".join(f"{e.path} {e.kind} {e.decision}" for e in result.undecided))
    else:
        text = result.text.rstrip("\n")
    _emit(args, doc, text)
    return EXIT_OK


def _verify_subjects(args):
    """(campaign's subjects, the file whose cell they run in, the goals' texts,
    the programs to keep under --out) of ``lama verify``'s input."""
    from lama.errors import LamaUserError
    from lama.verify.campaign import Subject

    path = _readable(args.input)
    goals = list(args.goal or ())
    keep: dict[str, str] = {}
    plan = None
    if not path.endswith(".llama"):
        from lama.read.model import load

        model = load(path)
        if model.assemblies:
            plan = model
        elif model.cell is None:
            raise LamaUserError(f"expected a plan (an ASSEMBLY) or a LLAMA program (.llama), found {path} with neither")
    if plan is not None:
        from lama.constraints.evaluate import relation_text
        from lama.feedback.compile import compile_plan
        from lama.read.model import load_plan

        if args.cell:
            raise LamaUserError(f"expected --cell only with a program, found a plan, {path}, which names its own cell")
        plan_value, model = load_plan(path)
        compiled = compile_plan(path)
        subjects = [Subject("program", compiled.text, path)]
        keep["program.llama"] = compiled.text
        if not goals:  # the last step that says what it achieves (docs/verify.md)
            last = [s for s in plan_value.steps if s.such_that is not None]
            if last:
                goals = [relation_text(last[-1].such_that, model.unit)]
        cell = path
    else:
        if not args.cell:
            raise LamaUserError(f"expected --cell CELL for the program {path}")
        from lama.llama import read_file

        read_file(path)  # a malformed program is refused before anything runs
        subjects = [Subject("program", Path(path).read_text(encoding="utf-8"), path)]
        cell = _readable(args.cell)
    if args.baseline == "" and plan is not None:  # the plan by position alone (lama compile --no-feedback)
        from lama.feedback.baseline import compile_baseline

        base = compile_baseline(path)
        subjects.append(Subject("baseline", base.text, path))
        keep["baseline.llama"] = base.text
    elif args.baseline is not None:
        if args.baseline == "":
            raise LamaUserError(f"expected --baseline PROGRAM with a program ({path}); a plan's baseline is "
                                "compiled by position alone (lama compile --no-feedback)")
        from lama.llama import read_file

        base = _readable(args.baseline)
        read_file(base)
        subjects.append(Subject("baseline", Path(base).read_text(encoding="utf-8"), base))
    return tuple(subjects), cell, tuple(goals), keep


def cmd_verify(args) -> int:
    """Run a plan's compiled program, or a LLAMA program, over many seeds and say how
    often it works (docs/verify.md)."""
    from lama.errors import LamaUserError
    from lama.sim.start import Fault
    from lama.verify.campaign import (ABSORBED, LIMIT, RUN_ERROR, SUMMARY_FILE, UNDETECTED, Campaign, TrialLog,
                                      run_campaign, summarise)

    if args.trials < 1:
        raise LamaUserError(f"expected --trials N with N at least 1, found {args.trials}")
    if args.workers < 1:
        raise LamaUserError(f"expected --workers K with K at least 1, found {args.workers}")
    if args.resume and not args.out:
        raise LamaUserError("expected --out DIR with --resume (the folder of the campaign to continue)")
    if args.out:
        _writable(args.out, folder=True)
    fault = str(Fault.parse(args.fault)) if args.fault else None
    subjects, cell, goals, keep = _verify_subjects(args)
    campaign = Campaign(subjects, cell, goals, args.backend, fault)
    seeds = range(args.seed, args.seed + args.trials)
    from lama.verify.campaign import prepare

    prepare(campaign)  # the cell, the goals and the fault checked before anything is written
    log = TrialLog(args.out, campaign, seeds, resume=args.resume) if args.out else None
    done = log.done() if log is not None else set()
    if log is not None:
        for name, text in keep.items():
            (Path(args.out) / name).write_text(text, encoding="utf-8")
    todo = sum(1 for s in seeds for sub in subjects if (sub.role, s) not in done)
    bar = None
    if not args.json and sys.stderr.isatty() and todo:
        from tqdm import tqdm

        bar = tqdm(total=todo, unit="trial", file=sys.stderr, desc="lama verify")

    def on_row(row: dict) -> None:
        if log is not None:
            log.append(row)
        if bar is not None:
            bar.update(1)

    try:
        new = run_campaign(campaign, seeds, args.workers, args.engine, args.address, done, on_row)
    finally:
        if bar is not None:
            bar.close()
        if log is not None:
            log.close()
    rows = log.rows if log is not None else new
    wanted = {(sub.role, s) for s in seeds for sub in subjects}
    summary = summarise([r for r in rows if (r["program"], r["seed"]) in wanted], campaign)
    doc = {"ok": True, "command": "verify", "input": args.input, "cell": cell, "goals": list(goals),
           "seeds": [seeds.start, seeds.stop - 1], "out": args.out, **summary.to_dict()}
    if args.out:
        doc["plots"] = _verify_plots(args.out, rows, summary)
        (Path(args.out) / SUMMARY_FILE).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    text = summary.render()
    if args.out:
        text += (f"\nplots: {', '.join(doc['plots'])}" if doc["plots"]
                 else "\nplots: none (pip install 'lama-assembly[plots]' for outcomes.svg)")
    prog = summary.programs[0]
    for sub in subjects:
        p = next(p for p in summary.programs if p.role == sub.role)
        failed = sorted(s for k, v in p.seeds.items() for s in v)
        if not failed:
            continue
        goal_args = "".join(f" --goal '{g}'" for g in goals)
        if fault:
            text += (f"\nreplay {sub.role}: lama verify {args.input}" + (f" --cell {args.cell}" if args.cell else "")
                     + f" --backend {args.backend} --fault {fault} --seed {failed[0]} --trials 1")
            continue
        kept = f"{sub.role}.llama"
        if kept in keep:  # a plan: its compiled program, or its position-only baseline
            flag = " --no-feedback" if sub.role == "baseline" else ""
            name_ = f"{sub.role.upper()}.llama"
            path = str(Path(args.out) / kept) if args.out else name_
            prefix = "" if args.out else f"lama compile {args.input}{flag} -o {name_} && "
        else:
            path, prefix = sub.path, ""
        text += (f"\nreplay {sub.role}: {prefix}lama run {path} --cell {args.cell or cell} --backend {args.backend} "
                 f"--seed {failed[0]}{goal_args}")
    _emit(args, doc, text)
    if fault:  # every trial must end in the program's own ERROR, or assemble where the fault allows it
        return EXIT_OK if not any(k != ABSORBED for k in prog.not_caught) and not (
            prog.counts[LIMIT] or prog.counts[RUN_ERROR]) else EXIT_FAILED
    return EXIT_OK if prog.counts[UNDETECTED] == 0 else EXIT_FAILED


def _verify_plots(out: str, rows: list[dict], summary) -> list[str]:
    """``out/outcomes.svg`` (lama.view.verify_plot) where matplotlib is installed."""
    import importlib.util

    if importlib.util.find_spec("matplotlib") is None:
        return []
    from lama.units import LENGTH_UNITS
    from lama.verify.campaign import KINDS
    from lama.view.verify_plot import write_verify_plot

    bound = summary.programs[0].penetration_bound
    path = str(Path(out) / "outcomes.svg")
    write_verify_plot(rows, KINDS, None if bound is None else bound * LENGTH_UNITS[summary.unit], path)
    return [path]


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="lama",
        description="LAMA: task-level programs for a force-sensing manipulator, "
        "after Lozano-Perez's Mechanical Assembly System (MIT, 1976).",
        epilog="Exit codes: 0 success, 1 the job ran and failed, 2 the input is wrong.",
    )
    p.add_argument("--version", action="version", version=f"lama {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    d = sub.add_parser("demo", help="run the main job on the bundled piston example")
    d.add_argument("--out", default="lama-demo", help="folder for the exported meshes (default: lama-demo)")
    d.add_argument("--json", action="store_true", help="print one JSON document")
    d.set_defaults(func=cmd_demo)

    c = sub.add_parser("check", help="read .lama files, summarise their parts and resolve their cell")
    c.add_argument("files", nargs="+", metavar="FILE")
    c.add_argument("--json", action="store_true", help="print one JSON document")
    c.set_defaults(func=cmd_check)

    q = sub.add_parser("query", help="whether a relation holds in a cell, and its residual (exit 1 if not)")
    q.add_argument("cell", metavar="CELL")
    q.add_argument("relation", metavar="RELATION", help="e.g. '(AGAINST [ROD BAR BACK] [TABLE TOP])'")
    q.add_argument("--json", action="store_true", help="print one JSON document")
    q.set_defaults(func=cmd_query)

    r = sub.add_parser("run", help="run a LLAMA program on a backend over a cell (exit 1 if it does not assemble)")
    r.add_argument("program", metavar="PROGRAM")
    r.add_argument("--cell", required=True, help="the .lama cell the program runs in")
    from lama.sim.registry import BACKENDS

    r.add_argument("--backend", choices=tuple(BACKENDS), default="kinematic",
                   help="; ".join(f"{k}: {v.summary}" for k, v in BACKENDS.items()) + " (default: kinematic)")
    r.add_argument("--seed", type=_seed, default=0,
                   help="seed (an integer from 0) for the cell's declared uncertainty and sensor noise (default 0)")
    r.add_argument("--goal", action="append", metavar="RELATION", help="a relation the final state must satisfy (repeatable)")
    r.add_argument("--trace", metavar="FILE", help="write one JSON line per motion")
    r.add_argument("--json", action="store_true", help="print one JSON document")
    r.set_defaults(func=cmd_run)

    gr = sub.add_parser("grasp", help="a part's grasp sets, their legal ranges and the chosen grasp")
    gr.add_argument("cell", metavar="CELL")
    gr.add_argument("--part", required=True, help="the part to grasp")
    gr.add_argument("--to", metavar="'X Y Z'", help="where the part goes: its grasp must be legal there too (the cell's unit)")
    gr.add_argument("--angles", metavar="'AX AY AZ'", help="the destination's angles (radians, or (DEGREES ...))")
    gr.add_argument("--json", action="store_true", help="print one JSON document")
    gr.set_defaults(func=cmd_grasp)

    pa = sub.add_parser("path", help="pick and place: the grasp, the hand's approach and a collision-free path "
                                     "for a part to a pose (exit 1 if none is found)")
    pa.add_argument("cell", metavar="CELL")
    pa.add_argument("--part", required=True, help="the part to move")
    pa.add_argument("--to", required=True, metavar="'X Y Z'", help="the part's goal position, in the cell's unit")
    pa.add_argument("--angles", metavar="'AX AY AZ'", help="the part's goal angles (radians, or (DEGREES ...))")
    pa.add_argument("--open-vise", action="store_true",
                    help="open the vise's jaws before lifting a part it clamps (else that is a planning error)")
    pa.add_argument("--json", action="store_true", help="print one JSON document")
    pa.set_defaults(func=cmd_path)

    mj = sub.add_parser("mjcf", help="write the cell's MuJoCo model (MJCF XML)")
    mj.add_argument("cell", metavar="CELL")
    mj.add_argument("-o", "--output", required=True, help="output .xml file")
    mj.add_argument("--json", action="store_true", help="print one JSON document")
    mj.set_defaults(func=cmd_mjcf)

    e = sub.add_parser("export", help="write a part's exact mesh (.glb, .stl, .obj, .ply)")
    e.add_argument("file", metavar="FILE")
    e.add_argument("--part", required=True, help="the part to export")
    e.add_argument("-o", "--output", required=True, help="output file; the suffix picks the format")
    e.add_argument("--json", action="store_true", help="print one JSON document")
    e.set_defaults(func=cmd_export)

    vw = sub.add_parser("view", help="write one self-contained HTML page of a cell, a plan or a parts file "
                                     "(with a run's trace to replay)")
    vw.add_argument("file", metavar="FILE")
    vw.add_argument("--trace", metavar="RUN.jsonl", help="a trace of lama run --trace to replay on a timeline")
    vw.add_argument("--program", metavar="P.llama", help="the LLAMA program, shown with the statement being run")
    vw.add_argument("--grasp", action="append", metavar="PART", help="show PART's chosen grasp and its legal range (repeatable)")
    vw.add_argument("--path", metavar="PART", help="show PART's planned pick and place (with --to, --angles)")
    vw.add_argument("--to", metavar="'X Y Z'", help="where --path's part goes, in the cell's unit")
    vw.add_argument("--angles", metavar="'AX AY AZ'", help="--path's goal angles (radians, or (DEGREES ...))")
    vw.add_argument("-o", "--output", required=True, help="the .html page to write")
    vw.add_argument("--json", action="store_true", help="print one JSON document")
    vw.set_defaults(func=cmd_view)

    pl = sub.add_parser("plot", help="plot a trace's forces, torques and displacements over time "
                                     "(needs lama-assembly[plots])")
    pl.add_argument("trace", metavar="TRACE", help="a run's trace (lama run --trace), or with --contacts a plan")
    pl.add_argument("--contacts", action="store_true",
                    help="plot each motion's predicted contacts (the plan compiled, thesis V.2.2) and its CONTACT? tests")
    pl.add_argument("-o", "--output", required=True, help="output file (.svg, .png, .pdf)")
    pl.add_argument("--json", action="store_true", help="print one JSON document")
    pl.set_defaults(func=cmd_plot)

    cp = sub.add_parser("compile", help="compile an assembly plan into a LLAMA program (exit 1 if it cannot be done)")
    cp.add_argument("plan", metavar="PLAN")
    cp.add_argument("-o", "--output", metavar="PROGRAM.llama", help="write the program here (else print it)")
    cp.add_argument("--decisions", metavar="FILE",
                    help="(DECIDE step-path IGNORE|FATAL|(CORRECT statement ...)) forms deciding the predicted errors")
    cp.add_argument("--explain", metavar="REPORT.md", help="write the explanation: strategies, contacts, parameters")
    cp.add_argument("--no-feedback", dest="feedback", action="store_false",
                    help="compile by position alone: the baseline the thesis argues against (no force strategy, "
                         "no check; every motion bounded by EMERGENCY-STOP)")
    cp.add_argument("--json", action="store_true", help="print one JSON document")
    cp.set_defaults(func=cmd_compile)

    vf = sub.add_parser("verify", help="run a plan's compiled program or a LLAMA program over many seeds: the success "
                                       "rate and its interval, each outcome's seeds (exit 1 on an undetected failure)")
    vf.add_argument("input", metavar="PLAN-OR-PROGRAM", help="a plan (.lama with an ASSEMBLY: compiled first) or a LLAMA program")
    vf.add_argument("--cell", help="the .lama cell a program runs in (a plan names its own)")
    vf.add_argument("--trials", type=int, required=True, metavar="N", help="how many trials (seeds S .. S+N-1)")
    vf.add_argument("--backend", choices=tuple(BACKENDS), default="kinematic", help="the backend (default: kinematic)")
    vf.add_argument("--workers", type=int, default=1, metavar="K", help="trials run at once (default 1: in this process)")
    vf.add_argument("--engine", choices=("local", "ray"), default="local",
                    help="local: a process pool (default); ray: Ray tasks (needs lama-assembly[cluster])")
    vf.add_argument("--address", metavar="ADDR", help="the Ray cluster's address (--engine ray; default: start a local one)")
    vf.add_argument("--seed", type=_seed, default=0, metavar="S", help="the first trial's seed (default 0)")
    vf.add_argument("--fault", metavar="F", help="inject a fault: missing:PART, misplaced:PART, oversize:PART or slip")
    vf.add_argument("--baseline", nargs="?", const="", metavar="PROGRAM",
                    help="also run a position-only program on the same seeds and compare the rates (with a plan "
                         "and no PROGRAM: the plan compiled by position alone, lama compile --no-feedback)")
    vf.add_argument("--goal", action="append", metavar="RELATION",
                    help="a relation the final state must satisfy (repeatable; default for a plan: its last SUCH-THAT)")
    vf.add_argument("--out", metavar="DIR", help="write every trial as a JSON line to DIR/trials.jsonl as it ends, "
                                                 "and the report to DIR/summary.json")
    vf.add_argument("--resume", action="store_true", help="continue the campaign in --out DIR, skipping the seeds done")
    vf.add_argument("--json", action="store_true", help="print one JSON document")
    vf.set_defaults(func=cmd_verify)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help(sys.stderr)
        return EXIT_INPUT
    try:
        return args.func(args)
    except LamaUserError as e:
        sys.stderr.write(e.render() + "\n")
        return EXIT_INPUT
    except LamaError as e:
        if getattr(args, "json", False):  # a job that failed still answers with one JSON document
            sys.stdout.write(json.dumps({"ok": False, "command": args.command, "error": error_document(e)}, indent=2) + "\n")
        sys.stderr.write(failure_text(e) + "\n")
        return EXIT_FAILED
    except KeyboardInterrupt:
        sys.stderr.write("lama: interrupted\n")
        return 130
    except Exception as e:  # an internal bug: say so plainly
        if os.environ.get("LAMA_DEBUG"):
            traceback.print_exc()
        if getattr(args, "json", False):
            error = {"kind": "internal", "message": f"{type(e).__name__}: {e}"}
            sys.stdout.write(json.dumps({"ok": False, "command": args.command, "error": error}, indent=2) + "\n")
        sys.stderr.write(f"lama: internal error ({type(e).__name__}: {e}); set LAMA_DEBUG=1 for the traceback\n")
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
