"""Instantiating an insertion strategy (thesis V.3, V.4; issue 12.4-12.6).

For an INSERT of a held peg into a hole, with its chosen strategy expanded
(:class:`lama.strategy.expand.Expansion`), :func:`instantiate_insert`:

1. sets up the strategy's reference frame (V.4): its x along the hole's axis,
   into the hole, through the centre of the mouth (REFERENCE
   ``(ALIGNED&CENTERED (REFERENCE X) (HOLE FRONT))``); the free rotation about
   x is lined up with the table's axes ("the reference's z is aligned to the
   global z").  LLAMA's LOCAL-REFF must be the table's axes permuted (appendix
   1), so a hole whose axis is not along a table axis is refused;
2. checks the start against INITIAL (the peg ALIGNED&CENTERED in front of the
   hole) -- the path to it is not planned in this slice -- and that FITS-IN
   can hold at all (a peg larger than its hole: the clearance is negative);
3. walks the expanded steps with the nominal pose of the hand, and gives each
   motion its numbers and its test (V.3.2): the contact histories of the
   DROP-INTO motions (:func:`lama.feedback.qsim.contact_history`) decide the
   threshold (DETECT-CONTACT where a contact is possible, EMERGENCY-STOP
   elsewhere), the distance (past the last possible desired contact; the
   midpoint of the legal shift, fig. 5.11b) and the branches (desired,
   accidental, none felt); MATE's and PUSH-INTO's, made from uncertain poses
   after a contact, take theirs from the hole's geometry and the lateral
   error, each with its reason.

Every number is a :class:`~lama.feedback.parameters.Decision`.  A step this
slice cannot instantiate, or a plan that asks for the impossible, raises
:class:`InstantiationError` naming the step and the evidence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from lama.constraints.relations import Ref, Relation
from lama.errors import LamaPlanningError, SourceSpan
from lama.feedback import policy
from lama.feedback.decisions import PredictedError, StepDecisions
from lama.feedback.codegen import (
    Emitted, Origin, angle, contact_branch, default_error, force_test, guarded, guarded_all, length, signed_var,
)
from lama.feedback.history import ContactHistory, HandMotion, MotionStart
from lama.feedback.parameters import Decision, Thresholds, quantity_text
from lama.feedback.qsim import contact_history
from lama.geometry.frame import Frame
from lama.geometry.primitives import Cylinder
from lama.llama import tree as T
from lama.spatial.world import World
from lama.strategy.choose import in_material, measures, mouth, solid
from lama.strategy.expand import Expansion, ExpandedStep, roles
from lama.strategy.plan import PlanStep
from lama.strategy import tree as S
from lama.tolerances import HORIZONTAL_AXIS_EPS, REFF_AXIS_EPS, RELATION_ANGLE_EPS, RELATION_LENGTH_EPS, SURFACE_PROBE_DEPTH


class InstantiationError(LamaPlanningError):
    """A strategy that cannot be instantiated for a plan step: ``step`` names it
    (``(PIN-INTO-BLOCK 1 DROP SHIFT)``), ``evidence`` the facts (the ranges that
    went empty, the contacts met)."""

    def __init__(self, message: str, step: str, span: SourceSpan | None = None, evidence: tuple[str, ...] = ()):
        super().__init__(f"{step}: {message}" + "".join(f"\n  evidence: {e}" for e in evidence))
        self.step = step
        self.span = span
        self.evidence = tuple(evidence)


@dataclass(frozen=True)
class Reference:
    """The strategy's frame in the table's: ``frame`` (x into the hole, z up),
    ``yaw`` (its turn about the table's z, a multiple of pi/2)."""

    frame: Frame
    yaw: float

    def axis(self, name: str) -> np.ndarray:
        return self.frame.rotation[:, "XYZ".index(name)]


@dataclass(frozen=True)
class Geometry:
    """The measures of the insertion, SI: hole radius, peg radius, radial
    clearance, lateral error (LATERAL-ERROR of the PRE-REQS), hole depth, the
    tip's distance to the mouth at the start and the hand's lever from its R
    axis to the peg's tip."""

    hole_radius: float
    peg_radius: float
    clearance: float
    lateral_error: float
    depth: float
    tip_distance: float
    lever: float


@dataclass(frozen=True)
class Instance:
    """An instantiated insertion: the reference frame, the measures, the
    thresholds, the DEFUN bodies by strategy (in order) and every decision."""

    reference: Reference
    geometry: Geometry
    thresholds: Thresholds
    functions: tuple[tuple[str, tuple[Emitted, ...]], ...]
    #: The top strategy's own body, in order: its own statements (Emitted) and,
    #: by name, the calls of the DEFUNs of :attr:`functions` (a callee's run).
    body: tuple["Emitted | str", ...]
    histories: tuple[tuple[str, ContactHistory], ...]
    decisions: tuple[tuple[str, Decision], ...]
    #: Every predicted error with its decision (:mod:`lama.feedback.decisions`).
    errors: tuple[PredictedError, ...] = ()


def _text(v: float, unit: str) -> str:
    return quantity_text(v, "length", unit)


def reference_frame(mouth_centre: np.ndarray, normal: np.ndarray, step: str, span) -> Reference:
    """V.4's frame for a horizontal hole's axis ``-normal``, its z the table's."""
    x = -np.asarray(normal, dtype=float)
    if abs(x[2]) > HORIZONTAL_AXIS_EPS:
        raise InstantiationError("expected the hole's axis in the table's plane (the Little Robot tilts only about "
                                 f"its vertical R axis), found it {math.degrees(math.asin(min(1.0, abs(x[2])))):.3g} "
                                 "deg out of it", step, span)
    yaw = math.atan2(x[1], x[0])
    quarter = round(yaw / (math.pi / 2))
    if abs(yaw - quarter * math.pi / 2) > REFF_AXIS_EPS:
        raise InstantiationError(
            "expected the hole's axis along an axis of the table (LOCAL-REFF is the table's axes permuted, appendix "
            f"1; V.1.3), found it turned {math.degrees(yaw):.4g} deg about the vertical", step, span)
    yaw = quarter * math.pi / 2
    rot = Frame.from_offset_angles((0.0, 0.0, 0.0), (0.0, 0.0, yaw)).rotation
    return Reference(Frame(rot, np.asarray(mouth_centre, dtype=float)), yaw)


def _bind(rel: Relation | None, names: dict[str, tuple[str, ...]], front: dict[str, str]) -> Relation | None:
    """A strategy relation with its arguments' paths substituted and FRONT / BACK
    read as the cell's end faces (docs/plans.md: FRONT names the end facing the
    other argument)."""
    if rel is None:
        return None
    args = []
    for a in rel.args:
        if isinstance(a, Relation):
            args.append(_bind(a, names, front))
        elif isinstance(a, Ref) and a.path and a.path[0] in names:
            rest = list(a.path[1:])
            if rest and rest[0] in ("FRONT", "BACK"):
                f = front[a.path[0]]
                rest[0] = f if rest[0] == "FRONT" else ("BOTTOM" if f == "TOP" else "TOP")
            args.append(Ref(names[a.path[0]] + tuple(rest), a.span))
        else:
            args.append(a)
    return replace(rel, args=tuple(args))


class _Walk:
    """The nominal state as the steps go: the world, the hand's frame, the tilt so far."""

    def __init__(self, world: World, hand: Frame, opening: float, peg_part: str):
        self.world, self.hand, self.opening, self.peg_part = world, hand, opening, peg_part
        self.tilt = 0.0

    def start(self) -> MotionStart:
        return MotionStart(self.world, self.hand, self.opening)

    def move(self, delta: Frame) -> None:
        self.world = self.world.moved(self.peg_part, delta @ self.world.parts[self.peg_part].pose)
        self.hand = delta @ self.hand

    def turn(self, a: float) -> None:
        c = self.hand.translation
        r = Frame.from_offset_angles((0.0, 0.0, 0.0), (0.0, 0.0, a)).rotation
        self.move(Frame(r, c - r @ c))
        self.tilt += a

    def translate(self, v: np.ndarray) -> None:
        self.move(Frame(np.eye(3), np.asarray(v, dtype=float)))


def instantiate_insert(step: PlanStep, plan_name: str, expansion: Expansion, world: World,
                       thresholds: Thresholds, unit: str, decisions: StepDecisions | None = None) -> Instance:
    """The insertion ``step`` carried out by ``expansion`` in ``world`` (the module notes);
    ``decisions``: how its predicted errors are decided (default: every one by
    :data:`lama.feedback.decisions.DEFAULTS`)."""
    step_name = f"({plan_name} {step.tag or step.index})"
    if decisions is None:
        decisions = StepDecisions(step_name, (), unit, thresholds)
    span = step.span
    peg_ref, hole_ref = step.operands()[0][0], step.operands()[1][0]
    peg, hole = solid(world, peg_ref), solid(world, hole_ref)
    if not isinstance(peg.primitive, Cylinder) or not isinstance(hole.primitive, Cylinder):
        raise InstantiationError(f"expected a CYL peg and a CYL-HOLE ({expansion.name} for cuboids is not "
                                 "instantiated yet), found "
                                 f"{peg.primitive.type_name} and {hole.primitive.type_name}", step_name, span)
    holder = world.placed(peg.part).holder
    if holder != "HAND":
        raise InstantiationError(f"expected the peg {peg_ref} in the hand (a held hole, or a GRASP first, is not "
                                 f"instantiated yet), found it held by {holder or 'nothing'}", step_name, span)
    peg_name, hole_name = roles(expansion.strategy)
    ctx = measures(world, {peg_name: peg_ref, hole_name: hole_ref}, (peg_name, hole_name))
    m = mouth(world, hole, peg.centre)
    r_h, r_p = m.radius, float(peg.primitive.radius)
    clearance = ctx.clearance(peg_name, hole_name)
    # FITS-IN's range: the peg's disc within the hole's, so empty when the peg is the larger.
    if clearance <= 0.0:
        raise InstantiationError(
            f"(FITS-IN {peg_ref} {hole_ref}) cannot hold: expected the peg's cross-section within the hole's, found "
            f"the peg's radius {_text(r_p, unit)} against the hole's {_text(r_h, unit)} (clearance "
            f"{_text(clearance, unit)}): the range of poses where the peg fits in the hole is empty",
            step_name, span,
            (f"{peg_ref}: CYL radius {_text(r_p, unit)}", f"{hole_ref}: CYL-HOLE radius {_text(r_h, unit)}",
             f"clearance {_text(clearance, unit)}"))
    err = ctx.lateral_error(peg_name, hole_name)
    ref = reference_frame(m.centre, m.normal, step_name, span)
    x_ref = ref.axis("X")
    # the peg's front: the end face nearer the mouth
    ends = {n: peg.primitive.feature(n).transformed(peg.frame) for n in ("TOP", "BOTTOM")}
    front_name = min(ends, key=lambda n: float(np.linalg.norm(ends[n].center - m.centre)))
    front = ends[front_name]
    hole_ends = {n: hole.primitive.feature(n).transformed(hole.frame) for n in ("TOP", "BOTTOM")}
    mouth_name = min(hole_ends, key=lambda n: float(np.linalg.norm(hole_ends[n].center - m.centre)))
    far = hole_ends["BOTTOM" if mouth_name == "TOP" else "TOP"]
    if not bool(in_material(world, hole.part, (far.center + far.normal * SURFACE_PROBE_DEPTH)[None, :])[0]):
        raise InstantiationError(f"expected a blind hole (PUSH-INTO stops on its bottom), found {hole_ref} open at "
                                 "both ends: through holes are not instantiated yet", step_name, span)
    depth = float(hole.primitive.length)
    # INITIAL: ALIGNED&CENTERED (PEG FRONT) (HOLE FRONT), IN-FRONT-OF PEG HOLE, at the start
    off = front.center - m.centre
    tip = float(off @ -x_ref)
    lateral = float(np.linalg.norm(off - (off @ x_ref) * x_ref))
    tilt0 = math.acos(max(-1.0, min(1.0, float(front.normal @ x_ref))))
    initial = expansion.strategy.initial
    if tilt0 > RELATION_ANGLE_EPS or lateral > RELATION_LENGTH_EPS or tip <= 0.0:
        raise InstantiationError(
            f"expected the start to satisfy {expansion.name}'s INITIAL {initial}, found the peg's front "
            f"{math.degrees(tilt0):.4g} deg off the hole's axis, {_text(lateral, unit)} off its centre line and "
            f"{_text(tip, unit)} in front of its mouth; the path to the strategy's start is not planned in this "
            "slice", step_name, span)
    hand, opening = world.start_hand()
    lever = float(np.linalg.norm((front.center - hand.translation)[:2]))
    geo = Geometry(r_h, r_p, clearance, err, depth, tip, lever)
    names = {peg_name: peg_ref.path, hole_name: hole_ref.path}
    fronts = {peg_name: front_name, hole_name: mouth_name}
    gen = _Generator(step, step_name, expansion, world, hand, opening, peg.part, ref, geo, thresholds, unit,
                     names, fronts, peg_ref, hole_ref, decisions)
    gen.run()
    return Instance(ref, geo, thresholds, tuple(gen.functions), tuple(gen.body), tuple(gen.histories),
                    tuple(gen.all_decisions), tuple(decisions.errors))


class _Generator:
    def __init__(self, step, step_name, expansion, world, hand, opening, peg_part, ref, geo, thresholds, unit,
                 names, fronts, peg_ref, hole_ref, decisions):
        self.step, self.step_name, self.x = step, step_name, expansion
        self.decisions = decisions
        self.walk = _Walk(world, hand, opening, peg_part)
        self.ref, self.geo, self.th, self.unit = ref, geo, thresholds, unit
        self.names, self.fronts = names, fronts
        self.peg_ref, self.hole_ref = peg_ref, hole_ref
        self.functions: list[tuple[str, tuple[Emitted, ...]]] = []
        self.body: list = []
        self.histories: list[tuple[str, ContactHistory]] = []
        self.all_decisions: list[tuple[str, Decision]] = []
        self.shift_sign = 0.0
        self.contact_sign = 0.0
        self.probes: list[str] = []
        self.entered = 0.0  # how far the front is nominally inside the mouth after a straight entry
        self.res = world.manipulator.resolution
        self.acc = world.manipulator.accuracy

    # --- helpers --------------------------------------------------------------------------
    def origin(self, s: ExpandedStep, decisions=()) -> Origin:
        rel = _bind(s.such_that, self.names, self.fronts)
        for d in decisions:
            self.all_decisions.append((" ".join(s.path), d))
        return Origin(f"({self.step_name[1:-1]})", self.step.span, s.strategy, s.path, s.span,
                      "" if rel is None else str(rel), tuple(decisions))

    def where(self, s: ExpandedStep) -> str:
        return f"({self.step_name[1:-1]} {' '.join(s.path)})"

    def fail(self, s: ExpandedStep, message: str, evidence=()) -> InstantiationError:
        return InstantiationError(message, self.where(s), s.span or self.step.span, evidence)

    def L(self, v: float) -> str:
        return _text(v, self.unit)

    def history(self, s: ExpandedStep, motion: HandMotion) -> ContactHistory:
        h = contact_history(self.walk.start(), motion)
        self.histories.append((" ".join(s.path), h))
        return h

    def accidental_branches(self, s: ExpandedStep, axis: str, h: ContactHistory, dimension: str, sign: float,
                            desired=(), default_follows: bool = False) -> list:
        """A branch for each accidental contact that no desired one overlaps (an
        ambiguous one cannot be told by position, V.4), as its predicted error is
        decided (:mod:`lama.feedback.decisions`): FATAL ``((CONTACT? axis lo hi)
        (ERROR ...))``, CORRECT with the user's statements, IGNORE none -- or an
        empty branch where a default ``(T (ERROR ...))`` follows
        (``default_follows``)."""
        out = []
        for c in h.accidental:
            if any(c.earliest <= d.latest and d.earliest <= c.latest for d in desired):
                continue
            tol = self.res if dimension == "length" else 0.0
            lo, hi = max(0.0, c.earliest - tol), c.latest + tol
            dim_text = (lambda v: self.L(v)) if dimension == "length" else (lambda v: f"{v:.6g} rad")
            what = (f"{c.moving} {c.moving_piece} meets {c.world} {c.world_piece} between {dim_text(c.earliest)} and "
                    f"{dim_text(c.latest)} ({', '.join(sorted(c.classes))})")
            applied = self.decisions.decide(s.path, "accidental contact", what)
            branch = contact_branch(axis, sign * lo, sign * hi, dimension, self.unit,
                                    f"{self.where(s)[1:-1]}: unexpected contact of {c.moving} with {c.world} "
                                    f"{c.world_piece}")
            if applied.kind == "IGNORE":
                if default_follows:
                    out.append(T.Clause(branch.test, ()))
            elif applied.kind == "CORRECT":
                out.append(T.Clause(branch.test, applied.statements or ()))
            else:
                out.append(branch)
        return out

    def threshold_for(self, h: ContactHistory) -> tuple[str, str]:
        if h.contacts:
            return "DETECT-CONTACT", f"a contact is possible ({len(h.contacts)} in its contact history): V.3.2"
        return "EMERGENCY-STOP", "its contact history is empty: no contact is possible (V.3.2)"

    # --- the walk ---------------------------------------------------------------------------
    def run(self) -> None:
        """Each run of consecutive steps of one callee becomes a DEFUN (fig. 5.12),
        named after the callee (``NAME-2`` for its second run); the top
        strategy's own steps stay in its body, between the calls."""
        top = self.x.name
        runs: list[tuple[str, list[Emitted]]] = []
        for s in self.x.steps:
            emitted = self.emit(s)
            if runs and runs[-1][0] == s.strategy:
                runs[-1][1].extend(emitted)
            else:
                runs.append((s.strategy, list(emitted)))
        seen: dict[str, int] = {}
        body: list = []
        for name, emitted in runs:
            if name == top:
                body.extend(emitted)
                continue
            seen[name] = seen.get(name, 0) + 1
            fname = name if seen[name] == 1 else f"{name}-{seen[name]}"
            self.functions.append((fname, tuple(emitted)))
            body.append(fname)
        self.body = body

    def emit(self, s: ExpandedStep) -> list[Emitted]:
        a = s.action
        rel = s.such_that
        kind = rel.kind if rel is not None else ""
        if isinstance(a, S.Setq):
            if not isinstance(a.value, S.Reading):
                raise self.fail(s, f"expected a SETQ of a reading, found {a.value!r}")
            out = [Emitted(T.SetQ(a.var, T.GetHF(a.value.name)), self.origin(s))]
            if len(self.probes) == 2 and self.probes[-1] == a.var:
                out.extend(self.hook_check(s))
            return out
        if not isinstance(a, S.Motion):
            raise self.fail(s, f"expected a single-axis motion or a SETQ (this slice instantiates no "
                               f"{type(a).__name__}), found one")
        if a.axis == "R" and a.mode is None and kind == "ALMOST":
            return self.tilt(s, a)
        if a.axis in ("Y", "Z") and a.mode is None and kind in ("LEFT-OF", "RIGHT-OF", "ABOVE", "BELOW") \
                and self.walk.tilt != 0.0 and not self.probes and self.shift_sign == 0.0:
            return self.shift(s, a)
        if a.axis == "X" and a.mode is None and kind == "CONTACT":
            return self.landing(s, a)
        if a.axis == "X" and a.mode is None and kind == "PARTLY" and self.walk.tilt == 0.0:
            return self.enter(s, a)
        if a.axis == "Z" and a.mode is None and kind == "AND":
            return self.probe(s, a)
        if a.verb == "MOVE" and kind == "BETWEEN":
            return self.centre(s, a)
        if a.axis in ("Y", "Z") and a.mode is None and kind == "CONTACT":
            return self.touch(s, a)
        if a.axis == "R" and a.mode == "WITH":
            return self.turn_back(s, a)
        if a.axis == "X" and a.mode == "WITH" and kind == "FITS-IN":
            return self.push(s, a)
        raise self.fail(s, f"expected a motion this slice instantiates (STRAIGHT-INSERT's, DROP-INTO's, MATE's, PUSH-INTO's), found "
                           f"{a.verb} {a.axis} SUCH-THAT {rel}")

    # --- DROP-INTO ----------------------------------------------------------------------------
    def tilt(self, s, a) -> list[Emitted]:
        if not isinstance(a.amount, S.Quantity):
            raise self.fail(s, "expected the tilt's angle in the strategy's text, found none")
        th = a.amount.value
        h = self.history(s, HandMotion.turn(th))
        name, why = self.threshold_for(h)
        d = [Decision("angle", th, "angle", "the strategy's own tilt (figs. 5.3, 5.12; PHYSICS.md: 0.1 rad or more)"),
             Decision("threshold", self.th.value(name), "force", f"{name}: {why}")]
        motion = guarded("CHANGE", "R", angle(th), "RFORCE", name)
        out = [Emitted(motion, self.origin(s, d))]
        branches = self.accidental_branches(s, "R", h, "angle", 1.0 if th > 0 else -1.0)
        if branches:
            out.append(Emitted(T.Cond(tuple(branches)), self.origin(s)))
        self.walk.turn(th)
        return out

    def _tip_after(self) -> tuple[float, float]:
        """The peg's front centre and leading corner, across the reference's y, now."""
        peg = solid(self.walk.world, self.peg_ref)
        ends = {n: peg.primitive.feature(n).transformed(peg.frame) for n in ("TOP", "BOTTOM")}
        f = ends[self.fronts[roles(self.x.strategy)[0]]]
        x_ref, y_ref = self.ref.axis("X"), self.ref.axis("Y")
        n = f.normal
        u = x_ref - (x_ref @ n) * n
        u = u / np.linalg.norm(u)
        corner = f.center + self.geo.peg_radius * u
        o = self.ref.frame.translation
        return float((f.center - o) @ y_ref), float((corner - o) @ y_ref)

    def shift(self, s, a) -> list[Emitted]:
        g, e = self.geo, self.geo.lateral_error
        y_tip, y_corner = self._tip_after()
        if abs(y_tip) <= RELATION_LENGTH_EPS:
            raise self.fail(s, "expected the tilt to have moved the peg's front off the hole's axis, found it on it")
        sg = 1.0 if y_tip > 0 else -1.0
        # s is the shift along the reference's y (signed)
        lo_a = e - sg * y_tip  # (a) LEFT-OF under the error: sg*(y_tip+s) >= e
        hi_c = -e  # (c) PHYSICS.md: |s| >= e, toward the leading corner: sg*s <= -e
        b_lo, b_hi = -(g.hole_radius - e) - y_corner, (g.hole_radius - e) - y_corner  # (b) corner over the mouth
        lo_s, hi_s = sg * lo_a, sg * hi_c
        lo_s, hi_s = min(lo_s, hi_s), max(lo_s, hi_s)
        lo, hi = max(lo_s, b_lo), min(hi_s, b_hi)
        ev = (f"(a) {s.such_that} under the lateral error {self.L(e)}: the front's centre, now "
              f"{self.L(y_tip)} across, stays at least that far on its side",
              f"(b) fig. 5.11b: the leading corner, now {self.L(y_corner)} across, stays over the mouth of radius "
              f"{self.L(g.hole_radius)} by the lateral error: the shift within [{self.L(b_lo)}, {self.L(b_hi)}]",
              f"(c) PHYSICS.md: the shift is at least the lateral error {self.L(e)}, toward the corner")
        if lo > hi:
            raise self.fail(s, f"expected a legal shift, found the range empty: [{self.L(lo)}, {self.L(hi)}]", ev)
        shift = 0.5 * (lo + hi)
        self.shift_sign = 1.0 if shift > 0 else -1.0
        h = self.history(s, HandMotion.translation(self.shift_sign * self.ref.axis("Y"), abs(shift)))
        name, why = self.threshold_for(h)
        d = [Decision("distance", shift, "length",
                      f"the midpoint (V.4) of the legal shift [{self.L(lo)}, {self.L(hi)}]: " + "; ".join(ev)),
             Decision("threshold", self.th.value(name), "force", f"{name}: {why}")]
        out = [Emitted(guarded("CHANGE", a.axis, length(shift, self.unit), a.axis + "FORCE", name), self.origin(s, d))]
        branches = self.accidental_branches(s, a.axis, h, "length", self.shift_sign)
        if branches:
            out.append(Emitted(T.Cond(tuple(branches)), self.origin(s)))
        self.walk.translate(shift * self.ref.axis("Y"))
        return out

    def landing(self, s, a) -> list[Emitted]:
        g = self.geo
        rel = _bind(s.such_that, self.names, self.fronts)
        reach = g.tip_distance + g.depth
        h = contact_history(self.walk.start(), HandMotion.translation(self.ref.axis("X"), reach, such_that=rel))
        self.histories.append((" ".join(s.path), h))
        desired = h.desired
        if not desired:
            raise self.fail(s, f"expected the landing to be able to achieve {rel}, found no desired contact in its "
                               "contact history", tuple(str(c) for c in h.contacts) or ("no contact at all",))
        earliest = min(c.earliest for c in desired)
        latest = max(c.latest for c in desired)
        distance = latest + self.acc
        name = "LANDING-FORCE"
        d = [Decision("distance", distance, "length",
                      f"past the last possible desired contact ({self.L(latest)}, its contact history: "
                      f"{self.L(earliest)} to {self.L(latest)}) by the positioning error {self.L(self.acc)} (V.3.2)"),
             Decision("threshold", self.th.value(name), "force",
                      "LANDING-FORCE on X, Y and Z: the desired contact is detected; it is the tilted front's rim on "
                      "the mouth's edge, an edge on an edge whose normal may lie across the axis (the rim wedged "
                      "on the edge pushes back mostly across it), so the force is bounded on every translational "
                      "axis, not on X alone")]
        lo, hi = max(0.0, earliest - self.res), latest + self.res
        branches = self.accidental_branches(s, "X", h, "length", 1.0, desired, default_follows=True)
        branches.append(contact_branch("X", lo, hi, "length", self.unit, None))
        branches.append(default_error(f"{self.where(s)[1:-1]}: the peg did not land on the hole's front"))
        window = Decision("contact window", hi, "length",
                          f"the desired contact's range {self.L(earliest)} to {self.L(latest)}, widened by one "
                          f"RESOLUTION ({self.L(self.res)}) each side")
        out = [Emitted(guarded_all("CHANGE", "X", length(distance, self.unit), name), self.origin(s, d)),
               Emitted(T.Cond(tuple(branches)), self.origin(s, (window,)))]
        self.walk.translate(0.5 * (earliest + latest) * self.ref.axis("X"))
        return out

    # --- STRAIGHT-INSERT ------------------------------------------------------------------------
    def enter(self, s, a) -> list[Emitted]:
        """The guarded straight entry (STRAIGHT-INSERT's ENTER, SUCH-THAT (PARTLY
        (FITS-IN PEG HOLE))): along the hole's axis to the midpoint (V.4) of the
        legal range of PARTLY -- the front past the mouth by the lateral error
        and short of the bottom by it; the contact history of that translation
        decides the threshold and the branches (V.3.2: any accidental contact, at
        the face around the mouth, is an ERROR)."""
        g, e = self.geo, self.geo.lateral_error
        lo, hi = g.tip_distance + e, g.tip_distance + g.depth - e
        ev = (f"the front starts {self.L(g.tip_distance)} in front of the mouth",
              f"it must pass the mouth by the lateral error {self.L(e)} and stop short of the bottom, "
              f"{self.L(g.depth)} deep, by it")
        if lo > hi:
            raise self.fail(s, f"expected a legal entry, found the range empty: [{self.L(lo)}, {self.L(hi)}]", ev)
        dist = 0.5 * (lo + hi)
        rel = _bind(s.such_that, self.names, self.fronts)
        h = contact_history(self.walk.start(), HandMotion.translation(self.ref.axis("X"), dist, such_that=rel))
        self.histories.append((" ".join(s.path), h))
        name, why = self.threshold_for(h)
        d = [Decision("distance", dist, "length",
                      f"the midpoint (V.4) of the legal entry [{self.L(lo)}, {self.L(hi)}]: " + "; ".join(ev)),
             Decision("threshold", self.th.value(name), "force", f"{name}: {why}")]
        out = [Emitted(guarded("CHANGE", "X", length(dist, self.unit), "XFORCE", name), self.origin(s, d))]
        branches = self.accidental_branches(s, "X", h, "length", 1.0, h.desired)
        if branches:
            out.append(Emitted(T.Cond(tuple(branches)), self.origin(s)))
        self.entered = dist - g.tip_distance
        self.walk.translate(dist * self.ref.axis("X"))
        return out

    # --- MATE ----------------------------------------------------------------------------------
    def _probe_span(self) -> float:
        return self.geo.hole_radius + self.geo.lateral_error

    def probe(self, s, a) -> list[Emitted]:
        kinds = {r.kind for r in s.such_that.args if isinstance(r, Relation)}
        up = "ABOVE" in kinds
        g = self.geo
        span = self._probe_span() * (1.0 if up else -2.0)
        why = (f"no point of the mouth lies farther than its radius {self.L(g.hole_radius)} from the axis, and the "
               f"front's centre lies within the lateral error {self.L(g.lateral_error)} of it: the wall is met by "
               f"{self.L(self._probe_span())}" + ("" if up else "; from the upper wall, twice that across the mouth"))
        d = [Decision("distance", span, "length", why),
             Decision("threshold", self.th.value("PROBE-FORCE"), "force",
                      "PROBE-FORCE: the desired contact with the hole's side is detected (fig. 5.2)")]
        motion = guarded("CHANGE", "Z", length(span, self.unit), "ZFORCE", "PROBE-FORCE")
        test = T.Cond((contact_branch("Z", 0.0, span, "length", self.unit, None),
                       default_error(f"{self.where(s)[1:-1]}: the probe met no wall of the hole")))
        nxt = self.x.steps[self.x.steps.index(s) + 1] if s in self.x.steps[:-1] else None
        if nxt is not None and isinstance(nxt.action, S.Setq):
            self.probes.append(nxt.action.var)
        self.last_probe = (s, motion, test)
        return [Emitted(motion, self.origin(s, d)), Emitted(test, self.origin(s))]

    def hook_check(self, s) -> list[Emitted]:
        """PHYSICS.md: both probes stopping together means the peg's rim hooked on
        the mouth's edge: back off along the axis and probe again (a predicted
        error decided CORRECT by default, V.3.2)."""
        g = self.geo
        z1, z2 = self.probes
        room = policy.HOOK_ROOM_CLEARANCES * g.clearance
        back = policy.HOOK_BACKOFF_CLEARANCES * g.clearance
        span = self._probe_span()
        again = (guarded("CHANGE", "X", length(-back, self.unit), "XFORCE", "EMERGENCY-STOP"),
                 guarded("CHANGE", "Z", length(span, self.unit), "ZFORCE", "PROBE-FORCE"),
                 T.SetQ(z1, T.GetHF("ZPOS")),
                 guarded("CHANGE", "Z", length(-2.0 * span, self.unit), "ZFORCE", "PROBE-FORCE"),
                 T.SetQ(z2, T.GetHF("ZPOS")))
        test = T.Call("<", (T.Call("-", (T.Var(z1), T.Var(z2))), length(room, self.unit)))
        probe = self.last_probe[0] if self.last_probe else s
        applied = self.decisions.decide(
            probe.path, "hooked", f"both probes stopping together, less than {self.L(room)} apart: the peg's rim "
                                  "hooked on the mouth's edge (PHYSICS.md)")
        d = [Decision("hooked room", room, "length",
                      f"{policy.HOOK_ROOM_CLEARANCES:g} radial clearance ({self.L(g.clearance)}): a front inside the "
                      "mouth has at least two of room across it, a hooked one none (PHYSICS.md)")]
        if applied.kind == "IGNORE":
            return []
        if applied.kind == "FATAL":
            body: tuple = (T.Error(T.Str(f"{self.where(probe)[1:-1]}: the peg hooked on the mouth's edge")),)
        elif applied.statements is not None:
            body = applied.statements
        else:
            body = again
            d.append(Decision("back-off", back, "length",
                              f"{policy.HOOK_BACKOFF_CLEARANCES:g} radial clearances (PHYSICS.md: ~40 um freed every "
                              "hook)"))
        how = "decided CORRECT" if applied.kind == "CORRECT" and applied.statements is None else \
            f"decided {applied.kind} by the user"
        return [Emitted(T.Cond((T.Clause(test, body),)), replace(self.origin(s, d),
                        constraint=f"the peg free of the mouth's edge (predicted error: hooked; {how})"))]

    def centre(self, s, a) -> list[Emitted]:
        expr = self._expr(s, a.amount)
        d = [Decision("threshold", self.th.value("EMERGENCY-STOP"), "force",
                      "EMERGENCY-STOP: the centre lies between the two walls just found, so no contact is possible")]
        return [Emitted(T.Motion("MOVE", a.axis, expr, "WHILE", force_test(a.axis + "FORCE", "<", T.Var("EMERGENCY-STOP"))),
                        self.origin(s, d))]

    def _expr(self, s, e) -> T.Expr:
        if isinstance(e, S.Var):
            return T.Var(e.name)
        if isinstance(e, S.Quantity) and e.dimension in ("number",):
            return T.Num(e.value)
        if isinstance(e, S.Quantity) and e.dimension == "length":
            return length(e.value, self.unit)
        if isinstance(e, S.Arith):
            return T.Call(e.op, tuple(self._expr(s, x) for x in e.args))
        if isinstance(e, S.Reading):
            return T.GetHF(e.name)
        raise self.fail(s, f"expected a value the program can compute, found {e!r}")

    def touch(self, s, a) -> list[Emitted]:
        sign = self.shift_sign if a.axis == "Y" and self.shift_sign else 1.0
        self.contact_sign = sign
        dist = sign * self._probe_span()
        d = [Decision("distance", dist, "length",
                      f"toward the side the shift moved the leading corner to; the wall is met by "
                      f"{self.L(self._probe_span())} (the mouth's radius and the lateral error)"),
             Decision("threshold", self.th.value("CONTACT-FORCE"), "force",
                      "CONTACT-FORCE: the contact MATE's turn keeps (fig. 5.3's MAINTAIN-CONTACT)")]
        motion = guarded("CHANGE", a.axis, length(dist, self.unit), a.axis + "FORCE", "CONTACT-FORCE")
        test = T.Cond((contact_branch(a.axis, 0.0, dist, "length", self.unit, None),
                       default_error(f"{self.where(s)[1:-1]}: the peg met no side of the hole")))
        return [Emitted(motion, self.origin(s, d)), Emitted(test, self.origin(s))]

    def _condition(self, s, cond, extra=()) -> T.ForceCondition:
        tests = []
        items = cond.args if isinstance(cond, S.Logic) and cond.op == "AND" else (cond,)
        for t in items:
            if not isinstance(t, S.Compare) or not isinstance(t.left, S.Reading):
                raise self.fail(s, f"expected force tests (FORCE = value), found {t!r}")
            r = t.right
            if isinstance(r, S.Quantity):
                thr: T.Expr = T.Num(r.value)
            elif isinstance(r, S.Parameter):
                name = "CONTACT-FORCE" if r.name == "MAINTAIN-CONTACT" else r.name
                sign = self.contact_sign if (r.name == "MAINTAIN-CONTACT" and t.left.name[0] in "YZ") else 1.0
                thr = signed_var(name, sign or 1.0)
            else:
                raise self.fail(s, f"expected a threshold, found {r!r}")
            tests.append(force_test(t.left.name, t.op, thr))
        return T.ForceAnd(tuple(extra) + tuple(tests))

    def turn_back(self, s, a) -> list[Emitted]:
        back = -self.walk.tilt
        g = self.geo
        sweep = g.lever * (1.0 - math.cos(self.walk.tilt))
        extra = (force_test("XFORCE", "=", T.Var("CONTACT-FORCE")),)
        d = [Decision("angle", back, "angle", "undoes the tilt so far: ALIGNED- is met when the turn is back to 0"),
             Decision("X complies", self.th.value("CONTACT-FORCE"), "force",
                      f"X presses CONTACT-FORCE into the hole: the turn about the hand's axis, {self.L(g.lever)} "
                      f"behind the front, moves the front along the axis by up to {self.L(sweep)}, more than the "
                      f"clearance {self.L(g.clearance)}")]
        motion = T.Motion("CHANGE", "R", angle(back), "WITH", self._condition(s, a.condition, extra))
        jam = contact_branch("R", 0.0, back, "angle", self.unit, f"{self.where(s)[1:-1]}: the peg jammed turning into line")
        applied = self.decisions.decide(s.path, "jam", "the turn into line stopping on a contact before it is done")
        out = [Emitted(motion, self.origin(s, d))]
        if applied.kind == "CORRECT":
            out.append(Emitted(T.Cond((T.Clause(jam.test, applied.statements or ()),)), self.origin(s)))
        elif applied.kind == "FATAL":
            out.append(Emitted(T.Cond((jam,)), self.origin(s)))
        return out

    def push(self, s, a) -> list[Emitted]:
        g = self.geo
        out_max = g.peg_radius * math.sin(abs(self.walk.tilt)) + g.lever * (1.0 - math.cos(self.walk.tilt))
        dist = g.depth - self.entered + out_max + g.lateral_error
        if self.entered:
            why = (f"past the hole's bottom: its depth {self.L(g.depth)} less the {self.L(self.entered)} the entry "
                   f"put the front in, and the lateral error {self.L(g.lateral_error)} along the axis")
        else:
            why = (f"past the hole's bottom: its depth {self.L(g.depth)}, the most the front can stand out of "
                   f"the mouth after MATE ({self.L(out_max)}: the tilted rim and the turn's sweep) and the "
                   f"lateral error {self.L(g.lateral_error)} along the axis")
        d = [Decision("distance", dist, "length", why),
             Decision("INSERT-FORCE", self.th.value("INSERT-FORCE"), "force",
                      "the push ends on the bottom at INSERT-FORCE; Y, Z and R comply (PHYSICS.md)")]
        motion = T.Motion("CHANGE", "X", length(dist, self.unit), "WITH", self._condition(s, a.condition))
        test = T.Cond((contact_branch("X", 0.0, dist, "length", self.unit, None),
                       default_error(f"{self.where(s)[1:-1]}: the peg did not reach the bottom")))
        return [Emitted(motion, self.origin(s, d)), Emitted(test, self.origin(s))]


__all__ = ["Geometry", "Instance", "InstantiationError", "Reference", "instantiate_insert", "reference_frame"]
