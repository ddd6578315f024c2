"""One trial: a LLAMA program on a cell with goals, drawn from one seed, judged.

A trial (thesis V.1: a strategy must work "in the presence of position
errors"; LANGUAGE.md 4: "physical runs sample inside" the declared
uncertainty) is:

1. the start, drawn once from the seed by the one sampler,
   :func:`lama.sim.start.draw_start` (the cell's UNCERTAINTY, the vise with
   what it clamps, the hand's positioning error, the sensor's bias);
2. a backend built by name from that start (:mod:`lama.sim.registry`);
3. the program run on it by the LLAMA interpreter, each motion handed to
   ``on_motion`` as it ends (a streamed trace keeps what an interrupted run
   did) and, when asked, the poses of the hand, the fingers, the vise and
   every part handed to ``on_sample`` at a fixed rate of simulated time (a
   trace that can be replayed, docs/views.md);
4. the judgement on the backend's final world: the goals evaluated
   (:func:`lama.constraints.evaluate.evaluate`), and, when the trial bounds
   it, the deepest penetration between two parts.

The outcome (:class:`Outcome`): ``assembled`` when the program ended without
an ERROR or a bound and every goal holds (and the penetration stayed within
its bound); ``error`` when it stopped on an ERROR or a fault (the program's own
``(ERROR ...)``, a motion the backend refused, a type error); ``limit`` when a
step, time or depth bound stopped it; ``goal not met`` otherwise.  A malformed
program or goal is the user's mistake and raises
(:class:`lama.errors.LamaUserError`) before anything is drawn or run.

:class:`TrialResult` is frozen: the outcome and its message, the goals'
verdicts, the penetration report (every pair, the deepest between parts, the
deepest of all), the peak reading of every axis, simulated and wall time, the
trace and the start state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from enum import Enum
from typing import Callable, Mapping

from lama.constraints.evaluate import Finding, Verdict, evaluate
from lama.constraints.relations import Relation
from lama.errors import SourceSpan
from lama.llama.errors import LimitExceeded, LlamaRuntimeError, ProgramError
from lama.llama.interpreter import MotionRecord, RunOptions, SampleRecord, run_program
from lama.llama.tree import Program
from lama.sim.protocol import Forces, PenetrationReport
from lama.sim.registry import build_backend
from lama.sim.start import Fault, Sampling, StartState, draw_start
from lama.spatial.world import World
from lama.tolerances import RELATION_ANGLE_EPS, RELATION_LENGTH_EPS
from lama.units import UNIT_ABBREVIATION, length_from_si


class Outcome(Enum):
    """How a trial ended (the module notes)."""

    ASSEMBLED = "assembled"
    ERROR = "error"
    LIMIT = "limit"
    GOAL_NOT_MET = "goal not met"


@dataclass(frozen=True)
class Goal:
    """A relation the final state must satisfy, within ``length_tol`` (metres)
    and ``angle_tol`` (radians); ``text`` as the user wrote it."""

    relation: Relation
    text: str = ""
    length_tol: float = RELATION_LENGTH_EPS
    angle_tol: float = RELATION_ANGLE_EPS

    def __post_init__(self):
        if not self.text:
            object.__setattr__(self, "text", str(self.relation))

    def judge(self, world: World) -> Verdict:
        return evaluate(self.relation, world, self.length_tol, self.angle_tol)

    def judge_final(self, world: World) -> Verdict:
        """:meth:`judge` on a trial's final world, where a part the goal names may
        be gone (``--fault missing:PART``): then it does not hold."""
        gone = sorted({r.path[0] for r in self.relation.refs()} - set(world.names()))
        if gone:
            return Verdict(False, 0.0, 0.0, (Finding((f"{', '.join(gone)} not in the cell",)),))
        return self.judge(world)


@dataclass(frozen=True)
class GoalVerdict:
    goal: Goal
    verdict: Verdict

    @property
    def holds(self) -> bool:
        return self.verdict.holds


@dataclass(frozen=True)
class Trial:
    """A program on a cell with goals, on a backend, from a seed.

    ``world``: the cell as declared (nominal); ``sampling``: which declared
    errors the seed draws; ``options``: the backend's options (None: its
    defaults); ``run``: the interpreter's bounds; ``max_penetration``: when
    given (metres), a trial whose deepest penetration between two parts passes
    it has not assembled (a soft contact's false pass, ../shared/PHYSICS.md);
    ``start``: the commanded axes (None: the cell's MANIPULATOR START);
    ``unit``: the cell's unit, which the trial's messages speak; ``fault``: an
    error beyond the declared ones, injected into the start
    (:class:`lama.sim.start.Fault`; its ``slip`` is the backend's options',
    which the caller sets).
    """

    program: Program
    world: World
    goals: tuple[Goal, ...] = ()
    backend: str = "kinematic"
    seed: int = 0
    sampling: Sampling = Sampling()
    options: object = None
    run: RunOptions = RunOptions()
    max_penetration: float | None = None
    start: Mapping[str, float] | None = None
    unit: str = "M"
    fault: Fault | None = None


@dataclass(frozen=True)
class TrialResult:
    """What a trial did (the module notes); lengths in metres, forces in newtons."""

    backend: str
    seed: int
    outcome: Outcome
    message: str
    span: SourceSpan | None
    goals: tuple[GoalVerdict, ...]
    penetration: PenetrationReport
    peak_forces: Forces
    simulated_s: float
    wall_s: float
    trace: tuple[MotionRecord, ...]
    start: StartState = field(repr=False)
    final: World = field(repr=False)
    #: The ERROR was the program's own ``(ERROR ...)`` (a detected failure),
    #: not a motion the backend refused or a type error.
    raised_by_program: bool = False

    @property
    def assembled(self) -> bool:
        return self.outcome is Outcome.ASSEMBLED

    @property
    def penetration_between_parts(self) -> float:
        """The deepest penetration between two parts (metres)."""
        return self.penetration.among(self.final.parts)[0]

    @property
    def penetration_parts_pair(self) -> tuple[str, str] | None:
        return self.penetration.among(self.final.parts)[1]

    def to_dict(self, unit: str = "M") -> dict:
        """JSON-ready, lengths in ``unit`` (its name under ``unit``), forces in
        newtons, torques in newton-metres under every unit (as LLAMA's torque
        thresholds and GETHF, docs/semantics.md)."""
        def length(v: float) -> float:
            return length_from_si(v, unit)


        pair = self.penetration.deepest_pair
        return {
            "backend": self.backend, "seed": self.seed, "outcome": self.outcome.value, "message": self.message,
            "at": str(self.span) if self.span else None, "unit": unit,
            "raised_by_program": self.raised_by_program,
            "goals": [{"relation": g.goal.text, **g.verdict.to_dict(unit)} for g in self.goals],
            "penetration": {
                "between_parts": length(self.penetration_between_parts),
                "between_parts_pair": list(self.penetration_parts_pair or ()),
                "deepest": length(self.penetration.deepest), "deepest_pair": list(pair or ()),
                "pairs": {f"{a} {b}": length(v) for (a, b), v in sorted(self.penetration.pairs.items())},
            },
            "peak_forces": {"unit": "N, N*m (table axes, torques about the hand's origin)",
                            **{k: getattr(self.peak_forces, k) for k in Forces.__slots__}},
            "motions": len(self.trace), "simulated_s": self.simulated_s, "wall_s": self.wall_s,
            "start": self.start.to_dict(unit),
        }

    def render(self, unit: str = "M", what: str = "") -> str:
        """A few lines for a person, lengths in ``unit``; ``what``: the program's name."""
        u = UNIT_ABBREVIATION[unit]
        lines = [f"{self.outcome.value}{': ' + what if what else ''} on {self.backend} (seed {self.seed}): {len(self.trace)} motions, "
                 f"{self.simulated_s:.3g} s simulated, {self.wall_s:.3g} s wall"]
        if self.message:
            head = f"{self.span}: {self.message}" if self.span else self.message
            context = self.span.context() if self.span is not None else ""
            lines.append("  " + (head + ("\n" + context if context else "")).replace("\n", "\n  "))
        for g in self.goals:
            v = g.verdict
            lines.append(f"  goal {g.goal.text}: {'holds' if v.holds else 'not met'} "
                         f"(residual {length_from_si(v.residual, unit):.3g} {u})"
                         + (f" - {v.render(unit)}" if not v.holds and v.findings else ""))
        between, pair = self.penetration_between_parts, self.penetration_parts_pair
        if pair:
            lines.append(f"  deepest penetration between parts: {length_from_si(between, unit):.3g} {u} "
                         f"({pair[0]} and {pair[1]})")
        if self.penetration.deepest_pair:
            a, b = self.penetration.deepest_pair
            lines.append(f"  deepest penetration of all: {length_from_si(self.penetration.deepest, unit):.3g} {u} "
                         f"({a} and {b})")
        return "\n".join(lines)


def run_trial(trial: Trial, on_motion: Callable[[MotionRecord], None] | None = None,
              on_sample: Callable[[SampleRecord], None] | None = None) -> TrialResult:
    """Draw ``trial``'s start, run its program and judge it (the module notes).

    ``on_sample``, when given, receives the run's pose samples as the backend
    takes them (``trial.run.sample_rate`` a second of simulated time during each
    motion and once at its end; :func:`lama.llama.interpreter.run_program`),
    for a trace that can be replayed (docs/views.md)."""
    for goal in trial.goals:  # a goal naming what the cell lacks is refused before anything runs
        goal.judge(trial.world)
    start = draw_start(trial.world, trial.seed, trial.sampling, trial.start, trial.fault)
    began = time.perf_counter()
    backend = build_backend(trial.backend, start, trial.options)
    outcome, message, span, own = Outcome.ASSEMBLED, "", None, False
    try:
        result = run_program(trial.program, backend, trial.run, on_motion, on_sample)
        trace, simulated = result.trace, result.time
    except LlamaRuntimeError as e:
        outcome = Outcome.LIMIT if isinstance(e, LimitExceeded) else Outcome.ERROR
        message, span, trace, simulated = e.message, e.span, e.trace, e.time
        own = isinstance(e, ProgramError)
    final = backend.world
    verdicts = tuple(GoalVerdict(g, g.judge_final(final)) for g in trial.goals)
    penetration = backend.penetration
    if outcome is Outcome.ASSEMBLED:
        missed = [g.goal.text for g in verdicts if not g.holds]
        deepest, pair = penetration.among(final.parts)
        if missed:
            outcome, message = Outcome.GOAL_NOT_MET, "not met: " + ", ".join(missed)
        elif trial.max_penetration is not None and deepest > trial.max_penetration:
            outcome = Outcome.GOAL_NOT_MET
            u = UNIT_ABBREVIATION[trial.unit]
            message = (f"{pair[0]} and {pair[1]} interpenetrated by {length_from_si(deepest, trial.unit):.3g} {u}, "
                       f"beyond the trial's bound of {length_from_si(trial.max_penetration, trial.unit):.3g} {u}")
    wall = time.perf_counter() - began
    return TrialResult(trial.backend, trial.seed, outcome, message, span, verdicts, penetration,
                       backend.peak_forces, float(simulated), wall, tuple(trace), start, final, own)


__all__ = ["Goal", "GoalVerdict", "Outcome", "Trial", "TrialResult", "run_trial"]
