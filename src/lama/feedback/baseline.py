"""``lama compile --no-feedback``: the same plan compiled by position alone (thesis I.1, V.1).

The thesis's argument (I.1; V.1: "the positioning error of the manipulator is
larger than the clearance") is that a program which only moves the part to
its nominal position cannot assemble parts whose clearance is smaller than
the robot's error.  :func:`compile_baseline` writes that program for a plan,
so that ``lama verify --baseline`` can measure the argument on the same seeds
(issue 13.2):

- the plan is read and checked exactly as :func:`lama.feedback.compile.compile_plan`
  does (the same cell, the same step checks);
- each INSERT of a held CYL peg into a CYL-HOLE (the step kind the feedback
  compile supports) becomes, in the same hole frame (V.4: x along the hole's
  axis into it, through the centre of its mouth; the same HOLE-REFF and
  LOCAL-REFF), one motion: the peg moved straight along the hole's axis from
  its start to its nominal final depth, its front on the hole's bottom
  (the start's distance of the front to the mouth plus the hole's depth);
- no force strategy (no DROP-INTO, MATE, compliance), no check (no COND, no
  CONTACT?, no ERROR): the program believes its motions;
- every motion is still bounded by EMERGENCY-STOP, and by it alone
  (``WHILE (XFORCE < EMERGENCY-STOP)``): the project's rule that no motion is
  unguarded (LANGUAGE.md 8; :func:`lama.feedback.compile.force_bounds` proves
  it), so a jam stops the arm rather than breaking the part.  EMERGENCY-STOP
  takes the feedback compile's value (:func:`lama.feedback.parameters.thresholds`).

The hand-written ``examples/inoue/position-only.llama`` differs on purpose: it
pushes WITH the insertion force and checks CONTACT? at the bottom, which is a
force strategy and a check; the compiled baseline has neither.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lama.constraints.placement import build_world
from lama.errors import LamaInternalError, LamaPlanningError
from lama.feedback.compile import ROBOT_AXES, force_bounds
from lama.feedback.codegen import Emitted, Generated, Origin, guarded, length, program
from lama.feedback.instantiate import InstantiationError, reference_frame
from lama.feedback.parameters import Decision, quantity_text, thresholds
from lama.geometry.primitives import Cylinder
from lama.llama import check_program, read_program, to_text
from lama.llama import tree as T
from lama.read.model import load_plan
from lama.strategy.check import check_plan
from lama.strategy.choose import mouth, solid
from lama.strategy.plan import Insert
from lama.tolerances import RELATION_ANGLE_EPS, RELATION_LENGTH_EPS
from lama.units import LENGTH_UNITS


@dataclass(frozen=True)
class BaselineStep:
    """One INSERT compiled by position: its name, the hole frame's origin and
    yaw, and the straight travel along the hole's axis (SI)."""

    step: str
    origin: tuple[float, float, float]
    yaw: float
    travel: float
    decisions: tuple[Decision, ...]


@dataclass(frozen=True)
class Baseline:
    """The position-only program: its tree with origins, its text, each
    step and each motion's force bound (every one EMERGENCY-STOP)."""

    plan: str
    unit: str
    generated: Generated
    text: str
    steps: tuple[BaselineStep, ...]
    bounds: tuple[tuple[str, float], ...]
    stages: dict = field(default_factory=dict)

    @property
    def program(self) -> T.Program:
        return self.generated.program

    @property
    def undecided(self) -> tuple:
        """No predicted error: the baseline senses nothing, so it decides nothing."""
        return ()

    def to_dict(self) -> dict:
        u = self.unit
        return {
            "plan": self.plan, "unit": u, "program": self.text, "feedback": False,
            "steps": [{"step": s.step,
                       "reference": {"origin": [quantity_text(v, "length", u) for v in s.origin],
                                     "yaw_deg": math.degrees(s.yaw)},
                       "travel": quantity_text(s.travel, "length", u),
                       "decisions": [d.to_dict(u) for d in s.decisions]} for s in self.steps],
            "origins": [{"address": list(a), **o.to_dict(u)} for a, o in self.generated.origins],
            "force_bounds": [{"motion": m, "bound_n": b} for m, b in self.bounds],
            "predicted_errors": [], "undecided": [],
            "stages_s": dict(self.stages),
        }


def _insert_by_position(step, where: str, world, unit: str) -> BaselineStep:
    """The hole frame and the nominal travel of an INSERT of a held peg (the module notes)."""
    span = step.span
    peg_ref, hole_ref = step.operands()[0][0], step.operands()[1][0]
    peg, hole = solid(world, peg_ref), solid(world, hole_ref)
    if not isinstance(peg.primitive, Cylinder) or not isinstance(hole.primitive, Cylinder):
        raise InstantiationError(f"expected a CYL peg and a CYL-HOLE (the position-only compile of cuboids is not "
                                 f"done yet), found {peg.primitive.type_name} and {hole.primitive.type_name}",
                                 where, span)
    holder = world.placed(peg.part).holder
    if holder != "HAND":
        raise InstantiationError(f"expected the peg {peg_ref} in the hand (a GRASP first is not compiled yet), "
                                 f"found it held by {holder or 'nothing'}", where, span)
    m = mouth(world, hole, peg.centre)
    ref = reference_frame(m.centre, m.normal, where, span)
    x_ref = ref.axis("X")
    ends = {n: peg.primitive.feature(n).transformed(peg.frame) for n in ("TOP", "BOTTOM")}
    front = min(ends.values(), key=lambda f: float(np.linalg.norm(f.center - m.centre)))
    off = front.center - m.centre
    tip = float(off @ -x_ref)
    lateral = float(np.linalg.norm(off - (off @ x_ref) * x_ref))
    tilt = math.acos(max(-1.0, min(1.0, float(front.normal @ x_ref))))
    if tilt > RELATION_ANGLE_EPS or lateral > RELATION_LENGTH_EPS or tip <= 0.0:
        raise InstantiationError(
            f"expected the peg's front on the hole's axis in front of its mouth at the start, found it "
            f"{math.degrees(tilt):.4g} deg off the axis, {quantity_text(lateral, 'length', unit)} off its centre "
            f"line and {quantity_text(tip, 'length', unit)} in front of the mouth; the path to it is not planned "
            "in this slice", where, span)
    depth = float(hole.primitive.length)
    travel = tip + depth
    why = (Decision("REFERENCE", 0.0, "length",
                    "the feedback compile's hole frame: x along the hole's axis into it through the centre of its "
                    "mouth, z the table's (V.4)"),
           Decision("distance", travel, "length",
                    f"position alone (I.1, V.1): the front's nominal final depth, on the hole's bottom: its start "
                    f"{quantity_text(tip, 'length', unit)} in front of the mouth and the hole's depth "
                    f"{quantity_text(depth, 'length', unit)}; no sensing, no check"))
    return BaselineStep(where, tuple(float(v) for v in ref.frame.translation), ref.yaw, travel, why)


def compile_baseline(path, name: str | None = None) -> Baseline:
    """The plan at ``path`` compiled by position alone (the module notes).
    Raises what :func:`lama.feedback.compile.compile_plan` raises for a
    malformed plan (exit 2) and a :class:`LamaPlanningError` naming the step
    for one this slice cannot compile (exit 1)."""
    stages: dict[str, float] = {}
    t = time.perf_counter()
    plan, model = load_plan(path, name)
    world, _ = build_world(model.cell, dict(model.parts))
    check_plan(plan, world)
    stages["read"] = time.perf_counter() - t
    t = time.perf_counter()
    unit = plan.unit
    th = thresholds(world)
    es = next((d for d in th.decisions if d.name == "EMERGENCY-STOP"), None)
    if es is None:
        raise LamaInternalError("expected the thresholds to decide EMERGENCY-STOP, found none")
    steps: list[BaselineStep] = []
    preamble: list[Emitted] = []
    calls: list[Emitted] = []
    for step in plan.steps:
        where = f"({plan.name} {step.tag or step.index})"
        if not isinstance(step, Insert):
            raise LamaPlanningError(f"{where}: expected an INSERT step (the position-only compile, as the feedback "
                                    f"compile, does INSERT of a held peg; docs/compile.md), found {step.operator}")
        s = _insert_by_position(step, where, world, unit)
        steps.append(s)
        constraint = str(step.such_that) if step.such_that is not None else ""
        if not preamble:
            preamble.append(Emitted(T.SetQ("EMERGENCY-STOP", T.Quantity("NEWTON", T.Num(round(es.value, 6) + 0.0))),
                                    Origin(where, step.span, "preamble", (), None, "", (es,))))
        f = np.asarray(s.origin) / LENGTH_UNITS[unit]
        reff = T.Call("REFF", (T.QuantityVector(unit, tuple(T.Num(round(float(v), 6) + 0.0) for v in f)),
                               T.QuantityVector("DEGREE", (T.Num(0.0), T.Num(0.0),
                                                           T.Num(round(math.degrees(s.yaw), 6) + 0.0))),
                               T.Var("TABLE")))
        origin = Origin(where, step.span, "POSITION-ONLY", (), None, constraint, s.decisions[:1])
        calls.append(Emitted(T.SetQ("LOCAL-REFF", reff), origin))
        motion = guarded("CHANGE", "X", length(s.travel, unit), "XFORCE", "EMERGENCY-STOP")
        calls.append(Emitted(motion, Origin(where, step.span, "POSITION-ONLY", (), None, constraint,
                                            s.decisions[1:])))
    header = (f"Compiled by lama compile --no-feedback from {Path(path).name} ({plan.name}): the baseline the "
              "thesis argues against (I.1, V.1): motions to the nominal positions, no force strategy, no check; "
              "every motion bounded by EMERGENCY-STOP alone (no motion is unguarded).")
    gen = program(unit, header, tuple(preamble), (), tuple(calls), file=str(path))
    text = to_text(gen.program)
    if read_program(text, str(path)) != gen.program:
        raise LamaInternalError("the printed baseline does not read back to the same tree")
    check_program(gen.program, axes=ROBOT_AXES, manipulator=world.manipulator.name or "the manipulator")
    bounds = force_bounds(gen.program)
    stages["codegen"] = time.perf_counter() - t
    return Baseline(plan.name, unit, gen, text, tuple(steps), bounds, stages)


__all__ = ["Baseline", "BaselineStep", "compile_baseline"]
