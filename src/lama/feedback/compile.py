"""``lama compile``: from an assembly plan to a checked LLAMA program (thesis V.3, V.4).

:func:`compile_plan` reads a plan (:func:`lama.read.model.load_plan`), checks
it against its cell (:func:`lama.strategy.check.check_plan`), chooses each
step's strategy by its PRE-REQS (:func:`lama.strategy.choose.choose`),
instantiates it (:func:`lama.feedback.instantiate.instantiate_insert`) and
generates the program (:mod:`lama.feedback.codegen`): the preamble sets the
named thresholds and LOCAL-REFF to the strategy's reference frame, each
expanded strategy becomes a DEFUN (fig. 5.12), and the program calls them.
Then it proves what it wrote: the LLAMA check (:func:`lama.llama.check_program`
against the cell's manipulator), :func:`force_bounds` (every motion has a
force bound, below EMERGENCY-STOP) and the printed text read back to the same
tree.  This slice compiles INSERT steps of a held peg by the insertion
strategies; docs/compile.md says what of issue 12 is done.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from dataclasses import dataclass, field

from lama.constraints.placement import build_world
from lama.errors import LamaInternalError, LamaPlanningError
from lama.feedback.codegen import Emitted, Function, Generated, Origin, program
from lama.feedback.decisions import PlanDecisions, PredictedError
from lama.feedback.instantiate import Instance, InstantiationError, instantiate_insert
from lama.feedback.parameters import Decision, quantity_text, thresholds
from lama.llama import check_program, read_program, to_text
from lama.llama import names as N
from lama.llama import tree as T
from lama.read.model import load, load_plan
from lama.strategy.check import check_plan
from lama.strategy.choose import Choice, choose
from lama.strategy.plan import Decision as PlanDecision
from lama.strategy.plan import Insert
from lama.units import LENGTH_UNITS

#: The axes of the Little Robot a compiled program may use (IV.5, appendix 1).
ROBOT_AXES = ("X", "Y", "Z", "R", "G", "VG", "VRY")


@dataclass(frozen=True)
class StepReport:
    """One plan step compiled: its strategy choice and its instance."""

    step: str
    choice: Choice
    instance: Instance


@dataclass(frozen=True)
class Compiled:
    """The result: the program, its text, every statement's origin, each step's
    report and the time each stage took (seconds)."""

    plan: str
    unit: str
    generated: Generated
    text: str
    steps: tuple[StepReport, ...]
    bounds: tuple[tuple[str, float], ...]
    stages: dict = field(default_factory=dict)

    @property
    def program(self) -> T.Program:
        return self.generated.program

    @property
    def errors(self) -> tuple[PredictedError, ...]:
        """Every predicted error of every step, with its decision."""
        return tuple(e for s in self.steps for e in s.instance.errors)

    @property
    def undecided(self) -> tuple[PredictedError, ...]:
        """The predicted errors no DECIDE named (decided by the default)."""
        return tuple(e for e in self.errors if not e.decided)

    def to_dict(self) -> dict:
        u = self.unit
        return {
            "plan": self.plan, "unit": u, "program": self.text,
            "steps": [_step_dict(s, u) for s in self.steps],
            "origins": [{"address": list(a), **o.to_dict(u)} for a, o in self.generated.origins],
            "force_bounds": [{"motion": m, "bound_n": b} for m, b in self.bounds],
            "predicted_errors": [e.to_dict() for e in self.errors],
            "undecided": [e.path for e in self.undecided],
            "stages_s": dict(self.stages),
        }


def _step_dict(s: StepReport, unit: str) -> dict:
    inst = s.instance
    g = inst.geometry
    return {
        "step": s.step, "strategy": s.choice.expansion.name, "named": s.choice.named,
        "considered": [{"strategy": n, "applies": ok, "reasons": list(w)} for n, ok, w in s.choice.considered],
        "reference": {"origin": [quantity_text(v, "length", unit) for v in inst.reference.frame.translation],
                      "yaw_deg": math.degrees(inst.reference.yaw)},
        "geometry": {k: quantity_text(getattr(g, k), "length", unit) for k in g.__dataclass_fields__},
        "thresholds": [d.to_dict(unit) for d in inst.thresholds.decisions],
        "decisions": [{"at": at, **d.to_dict(unit)} for at, d in inst.decisions],
        "contacts": [{"at": at, "motion": f"{h.motion.kind} {h.motion.amount:.6g}",
                      "contacts": [_contact(c, h.motion.kind, unit) for c in h.contacts]} for at, h in inst.histories],
    }


def _contact(c, kind: str, unit: str) -> dict:
    dim = "length" if kind == "TRANSLATION" else "angle"
    return {"moving": f"{c.moving} {c.moving_piece}", "world": f"{c.world} {c.world_piece}",
            "classes": sorted(c.classes), "earliest": quantity_text(c.earliest, dim, unit),
            "latest": quantity_text(c.latest, dim, unit), "features": list(c.features)}


def _threshold_node(d: Decision) -> T.SetQ:
    return T.SetQ(d.name, T.Quantity("NEWTON", T.Num(round(d.value, 6) + 0.0)))


def _unique(name: str, defined: set[str]) -> str:
    """``name``, or ``name-2``, ``name-3`` ... when a DEFUN of it exists already."""
    out, k = name, 1
    while out in defined:
        k += 1
        out = f"{name}-{k}"
    defined.add(out)
    return out


def load_decisions(path) -> tuple[PlanDecision, ...]:
    """The DECIDE forms of a decisions file (``lama compile --decisions FILE``)."""
    return tuple(load(path).decisions)


def compile_plan(path, name: str | None = None, decisions=()) -> Compiled:
    """Compile the plan at ``path`` (the module notes); raises a positioned
    :class:`lama.errors.LamaUserError` for a malformed or inconsistent plan
    (exit 2) and a :class:`lama.errors.LamaPlanningError` naming the step and
    the evidence for a plan that cannot be carried out (exit 1).

    ``decisions``: the DECIDE forms (:class:`lama.strategy.plan.Decision`), or
    the path of a decisions file, besides those of the plan's own files; each
    predicted error is decided by them, or by the documented default
    (:mod:`lama.feedback.decisions`), and :attr:`Compiled.undecided` lists the
    ones no DECIDE named.  The same plan by position alone, the baseline the
    thesis argues against, is :func:`lama.feedback.baseline.compile_baseline`."""
    stages: dict[str, float] = {}
    t = time.perf_counter()
    plan, model = load_plan(path, name)
    if isinstance(decisions, (str, Path)):
        decisions = load_decisions(decisions)
    world, _ = build_world(model.cell, dict(model.parts))
    check_plan(plan, world)
    decided = PlanDecisions(plan, tuple(model.decisions) + tuple(decisions))
    stages["read"] = time.perf_counter() - t
    unit = plan.unit
    reports: list[StepReport] = []
    preamble: list[Emitted] = []
    functions: list[Function] = []
    calls: list[Emitted] = []
    stages["choose"] = stages["instantiate"] = 0.0
    th = thresholds(world)
    defined: set[str] = set()
    for step in plan.steps:
        where = f"({plan.name} {step.tag or step.index})"
        if not isinstance(step, Insert):
            raise LamaPlanningError(f"{where}: expected an INSERT step (this slice of the Feedback Planner compiles "
                                    f"INSERT of a held peg; docs/compile.md), found {step.operator}")
        t = time.perf_counter()
        choice = choose(step, world, plan.strategies, unit)
        stages["choose"] += time.perf_counter() - t
        if not choice.applies:
            raise LamaPlanningError(f"{where}: {choice.expansion.name}'s PRE-REQS fail: "
                                    + "; ".join(choice.considered[-1][2]))
        t = time.perf_counter()
        inst = instantiate_insert(step, plan.name, choice.expansion, world, th, unit,
                                  decided.for_step(step, where, choice.expansion, unit, th))
        stages["instantiate"] += time.perf_counter() - t
        reports.append(StepReport(where, choice, inst))
        plan_origin = Origin(where, step.span, choice.expansion.name, (), choice.expansion.strategy.span,
                             str(step.such_that) if step.such_that is not None else "")
        if not preamble:
            for d in th.decisions:
                preamble.append(Emitted(_threshold_node(d), Origin(where, step.span, "preamble", (), None, "", (d,))))
        f = inst.reference.frame.translation / LENGTH_UNITS[unit]
        reff = T.Call("REFF", (T.QuantityVector(unit, tuple(T.Num(round(float(v), 6) + 0.0) for v in f)),
                               T.QuantityVector("DEGREE", (T.Num(0.0), T.Num(0.0),
                                                           T.Num(round(math.degrees(inst.reference.yaw), 6) + 0.0))),
                               T.Var("TABLE")))
        why = Decision("REFERENCE", 0.0, "length",
                       f"{choice.expansion.strategy.reference}: x along the hole's axis into it through the centre "
                       "of its mouth, z the table's (V.4: free degrees of freedom lined up with the global axes)")
        preamble.append(Emitted(T.SetQ("HOLE-REFF", reff), Origin(where, step.span, choice.expansion.name, (),
                                                                   choice.expansion.strategy.span, "", (why,))))
        t = time.perf_counter()
        names: dict[str, str] = {}
        for fname, fbody in inst.functions:
            names[fname] = _unique(fname, defined)
            functions.append(Function(names[fname], f"{names[fname]}: the expansion of strategy "
                                      f"{fname.rsplit('-', 1)[0] if fname not in choice.expansion.called else fname} "
                                      "(fig. 5.12)", fbody))
        top = _unique(choice.expansion.name, defined)
        body = tuple(Emitted(T.Call(names[e], ()), plan_origin) if isinstance(e, str) else e for e in inst.body)
        functions.append(Function(top, f"{top} for {where} {step.operator} {step.peg} into {step.hole}", body))
        calls.append(Emitted(T.SetQ("LOCAL-REFF", T.Var("HOLE-REFF")), plan_origin))
        calls.append(Emitted(T.Call(top, ()), plan_origin))
        stages["codegen"] = stages.get("codegen", 0.0) + time.perf_counter() - t
    decided.check_used()
    t = time.perf_counter()
    header = (f"Compiled by lama compile from {Path(path).name} ({plan.name}): every distance and threshold below is derived "
              "from the cell's geometry and declared uncertainties; each statement names its plan step, the "
              "constraint it achieves and the reasons for its numbers.")
    gen = program(unit, header, tuple(preamble), tuple(functions), tuple(calls), file=str(path))
    text = to_text(gen.program)
    if read_program(text, str(path)) != gen.program:
        raise LamaInternalError("the printed program does not read back to the same tree")
    check_program(gen.program, axes=ROBOT_AXES, manipulator=world.manipulator.name or "the manipulator")
    bounds = force_bounds(gen.program)
    stages["check"] = time.perf_counter() - t
    return Compiled(plan.name, unit, gen, text, tuple(reports), bounds, stages)


# --- the static force-bound check ------------------------------------------------------


def _preamble_forces(program_: T.Program) -> dict[str, float]:
    out: dict[str, float] = {}
    for f in program_.forms:
        if isinstance(f, T.SetQ) and isinstance(f.value, T.Quantity) and f.value.unit in ("NEWTON", "NEWTONS") \
                and isinstance(f.value.value, T.Num):
            out[f.name] = float(f.value.value.value)
    return out


def _threshold(e: T.Expr, forces: dict[str, float]) -> float | None:
    if isinstance(e, T.Num):
        return abs(float(e.value))
    if isinstance(e, T.Var):
        return forces.get(e.name)
    if isinstance(e, T.Call) and e.name == "-" and len(e.args) == 1:
        return _threshold(e.args[0], forces)
    return None


def force_bounds(program_: T.Program) -> tuple[tuple[str, float], ...]:
    """Prove every motion has a force bound (LANGUAGE.md 8: "No motion is
    unguarded"): EMERGENCY-STOP is set in the preamble to a force, and every
    motion is fully specified (WHILE or WITH) with every force test's
    threshold fixed by the preamble at no more than EMERGENCY-STOP; its bound
    is its own axis's test (WHILE ``<``, WITH's push) where it has one, else
    EMERGENCY-STOP, which bounds every motion (docs/semantics.md 1).
    Returns (motion, bound in N) for each; raises LamaInternalError naming the
    motion otherwise (a generated program that fails is the planner's bug)."""
    from lama.llama.printer import expression_text

    forces = _preamble_forces(program_)
    es = forces.get("EMERGENCY-STOP")
    if es is None or not es > 0:
        raise LamaInternalError("expected the preamble to set EMERGENCY-STOP to a force, found none")
    out = []
    for form in program_.forms:
        for node in T.walk(form):
            if not isinstance(node, T.Motion):
                continue
            own = N.AXIS_FORCE[N.canonical_axis(node.axis)]
            tests = [t for t in T.walk(node.condition) if isinstance(t, T.ForceTest)] if node.condition else []
            mine = [t for t in tests if N.canonical_force(t.force) == N.canonical_force(own)
                    and (t.op in ("<", "<=") if node.mode == "WHILE" else t.op in ("=", ">", ">=", "<", "<="))]
            if node.condition is None:
                raise LamaInternalError(f"expected every generated motion fully specified (WHILE or WITH), found "
                                        f"{expression_text(node)}")
            values = [_threshold(t.threshold, forces) for t in tests]
            if any(v is None or v > es for v in values):
                raise LamaInternalError(f"expected every force test of {expression_text(node)} fixed by the preamble "
                                        f"at no more than EMERGENCY-STOP ({es:g} N), found {values}")
            own_bounds = [v for t, v in zip(tests, values) if t in mine]
            bound = min(own_bounds) if own_bounds else es
            out.append((expression_text(node), bound))
    return tuple(out)


__all__ = ["Compiled", "InstantiationError", "ROBOT_AXES", "StepReport", "compile_plan", "force_bounds",
           "load_decisions"]
