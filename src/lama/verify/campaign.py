"""Monte Carlo verification: a program run over many seeds, judged (``lama verify``).

Thesis V.1: a strategy must work "in the presence of position errors", and
position control alone cannot assemble parts whose clearance is below the
manipulator's error (I.1).  A campaign measures both: each trial is one call of
:func:`lama.verify.trial.run_trial` with its own seed (``seed, seed + 1, ...``),
so trial N of a campaign is ``lama run PROGRAM --cell CELL --seed N`` (under a
fault, ``lama verify ... --seed N --trials 1 --fault F``).

A trial's *kind* (:data:`KINDS`) refines the runner's outcome:

- ``assembled``: no ERROR, every goal holds, the penetration between the parts
  stayed within the bound;
- ``detected failure``: the program raised its own ``(ERROR ...)``
  (:class:`lama.llama.errors.ProgramError`);
- ``undetected failure``: the program ended without an ERROR and a goal does
  not hold (or the parts interpenetrated beyond the bound): the worst outcome;
- ``limit``: a step, time or depth bound stopped it;
- ``run error``: the run failed on something the program did not raise (a
  motion the backend refused, a type error in a run-time value).

The campaign is described by a :class:`Campaign`, a plain value that travels to
worker processes (or Ray tasks): the program's text, the file whose cell it
runs in, its goals' texts, the backend, the fault.  Each worker builds the
world, the program and the goals from it once, so a trial's result depends on
its seed alone, never on the worker or the order: the same seeds give the same
rows under any number of workers and under either engine (wall time apart).

Every trial's row (:func:`run_row`) is a plain JSON-ready dict; a
:class:`TrialLog` appends each to ``trials.jsonl`` under the output folder as
soon as it ends, after a header line naming the campaign, so an interrupted
campaign keeps what it did and :func:`run_campaign` with ``done`` skips it.
:func:`summarise` turns rows into the report (:class:`Summary`).
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import statistics
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Callable, Iterable, Iterator

from lama.errors import LamaUserError
from lama.sim.protocol import Forces
from lama.sim.start import Fault, fault_options
from lama.units import UNIT_ABBREVIATION, length_from_si
from lama.verify.stats import newcombe, wilson
from lama.verify.trial import Goal, Outcome, Trial, TrialResult, run_trial

#: A trial's kinds, in the report's order (the module notes).
ASSEMBLED, DETECTED, UNDETECTED, LIMIT, RUN_ERROR = (
    "assembled", "detected failure", "undetected failure", "limit", "run error")
KINDS = (ASSEMBLED, DETECTED, UNDETECTED, LIMIT, RUN_ERROR)

#: The penetration between the parts a trial may reach, as a fraction of the
#: radial clearance of the goal's FITS-IN pair (../shared/PHYSICS.md: a soft
#: contact's false pass sinks a pin tens of micrometres into the walls; issue 13
#: bounds it by 0.2 x clearance).
PENETRATION_FRACTION = 0.2

#: Under a fault, a trial that assembled: a false success where the fault makes
#: the assembly impossible (the part missing, a peg too large for its hole),
#: else the fault absorbed by the strategy (a misplaced part, a slipping grip).
FALSE_SUCCESS, ABSORBED = "false success", "assembled despite the fault"


def fault_forbids_success(fault: str | None) -> bool:
    """Whether no trial can truly assemble under ``fault`` (``missing``,
    ``oversize``): then an assembled trial is a false success."""
    return bool(fault) and Fault.parse(fault).kind in ("missing", "oversize")


#: The version of the rows' format (the header's ``lama_verify``).
LOG_VERSION = 1

#: The engines that run the trials.
ENGINES = ("local", "ray")


@dataclass(frozen=True)
class Subject:
    """A program a campaign runs: ``role`` (``program`` or ``baseline``), its
    ``text`` and the ``path`` its spans name."""

    role: str
    text: str
    path: str

    @property
    def digest(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Campaign:
    """Everything a worker needs to run any trial of the campaign (plain values).

    ``cell``: the file whose cell the programs run in (a cell, or a plan that
    includes one); ``goals``: the goals' texts (relations in the cell's unit);
    ``backend``: the backend's name; ``fault``: ``missing:PART``, ... or None.
    """

    subjects: tuple[Subject, ...]
    cell: str
    goals: tuple[str, ...] = ()
    backend: str = "kinematic"
    fault: str | None = None

    def subject(self, role: str) -> Subject:
        for s in self.subjects:
            if s.role == role:
                return s
        raise KeyError(role)

    def header(self, seeds: range) -> dict:
        """The log's first line: what the campaign is, so a resumed one is checked
        to be the same."""
        return {"lama_verify": LOG_VERSION, "cell": self.cell, "backend": self.backend, "fault": self.fault,
                "goals": list(self.goals),
                "programs": {s.role: {"path": s.path, "sha256": s.digest} for s in self.subjects},
                "first_seed": seeds.start, "trials": len(seeds)}

    def identity(self) -> dict:
        """What must match for a log to be resumed (the seeds may grow)."""
        h = self.header(range(0))
        return {k: v for k, v in h.items() if k not in ("first_seed", "trials")}


# --- one trial in a worker ------------------------------------------------------------------


@dataclass
class _Context:
    unit: str
    world: object
    goals: tuple[Goal, ...]
    programs: dict
    clearance: float | None
    options: object
    fault: Fault | None


_CONTEXTS: dict[Campaign, _Context] = {}


def clearance_of(goals: Iterable[Goal], world) -> float | None:
    """The radial clearance (metres) of the first FITS-IN goal whose peg and hole
    are both round (a CYL in a CYL-HOLE: the hole's radius less the peg's; the
    CYL-HOLE's n-gon has the radius as apothem, design principle 4); None when
    there is no such pair."""
    from lama.geometry.primitives import Cylinder

    for g in goals:
        rel = g.relation
        if rel.kind != "FITS-IN" or len(rel.args) < 2:
            continue
        prims = []
        for ref in rel.args[:2]:
            resolved, _ = world.resolve(tuple(ref.path))
            obj = resolved.obj if resolved.obj is not None else resolved.part.object(
                (resolved.subpart or resolved.part).root)
            prims.append(obj.primitive)
        peg, hole = prims
        if isinstance(peg, Cylinder) and isinstance(hole, Cylinder) and hole.negative and not peg.negative:
            return hole.radius - peg.radius
    return None


def backend_options(backend: str, fault: Fault | None):
    """The backend's options under ``fault``: ``slip`` halves the grip's
    friction (:func:`lama.sim.start.fault_options`: the physical backend's
    ``grip_friction``, the kinematic backend's squeeze, by
    :data:`lama.sim.start.SLIP_FRICTION_FACTOR`); None otherwise (the
    backend's defaults)."""
    if fault is None or fault.kind != "slip":
        return None
    from lama.sim.registry import BACKENDS

    return fault_options(BACKENDS[backend].load("options")(), fault)


def _context(c: Campaign) -> _Context:
    ctx = _CONTEXTS.get(c)
    if ctx is None:
        from lama.constraints.placement import build_world
        from lama.llama import read_program
        from lama.read.model import load
        from lama.read.relations import read_relation
        from lama.read.sexpr import parse

        model = load(c.cell)
        world, _ = build_world(model.cell, dict(model.parts))
        goals = []
        for text in c.goals:
            nodes = parse(text, "<goal>")
            goals.extend(Goal(read_relation(n, model.unit), text if len(nodes) == 1 else "") for n in nodes)
        goals = tuple(goals)
        for g in goals:
            g.judge(world)
        fault = Fault.parse(c.fault) if c.fault else None
        programs = {s.role: read_program(s.text, s.path) for s in c.subjects}
        clearance = clearance_of(goals, world)
        if clearance is not None:  # a state the bound accepts may miss a relation by as much
            bound = PENETRATION_FRACTION * clearance
            goals = tuple(replace(g, length_tol=max(g.length_tol, bound)) for g in goals)
        ctx = _Context(model.unit, world, goals, programs, clearance, backend_options(c.backend, fault), fault)
        _CONTEXTS[c] = ctx
    return ctx


def prepare(c: Campaign) -> None:
    """Build the campaign's world, programs and goals here (a worker does it once);
    a user error (a goal naming what the cell lacks, a fault the cell cannot
    have) is raised before any trial runs."""
    from lama.sim.start import draw_start

    ctx = _context(c)
    if ctx.fault is not None:
        draw_start(ctx.world, 0, fault=ctx.fault)


def trial_of(c: Campaign, role: str, seed: int) -> Trial:
    """The :class:`lama.verify.trial.Trial` of ``role``'s program from ``seed``."""
    ctx = _context(c)
    bound = PENETRATION_FRACTION * ctx.clearance if ctx.clearance is not None else None
    return Trial(ctx.programs[role], ctx.world, ctx.goals, backend=c.backend, seed=seed, options=ctx.options,
                 max_penetration=bound, unit=ctx.unit, fault=ctx.fault)


def kind_of(r: TrialResult) -> str:
    """A trial's kind (the module notes)."""
    if r.outcome is Outcome.ASSEMBLED:
        return ASSEMBLED
    if r.outcome is Outcome.LIMIT:
        return LIMIT
    if r.outcome is Outcome.GOAL_NOT_MET:
        return UNDETECTED
    return DETECTED if r.raised_by_program else RUN_ERROR


def run_row(c: Campaign, role: str, seed: int) -> dict:
    """Run one trial and return its row: the runner's report
    (:meth:`lama.verify.trial.TrialResult.to_dict`, in the cell's unit) with the
    program's role, the trial's kind, the fault and the clearance."""
    ctx = _context(c)
    r = run_trial(trial_of(c, role, seed))
    row = {"program": role, "seed": seed, "kind": kind_of(r), "fault": c.fault, **r.to_dict(ctx.unit)}
    row["clearance"] = length_from_si(ctx.clearance, ctx.unit) if ctx.clearance is not None else None
    return row


def _row_job(args) -> dict:
    c, role, seed = args
    return run_row(c, role, seed)


# --- engines ---------------------------------------------------------------------------------


def _mp_context():
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def _local(c: Campaign, jobs: list[tuple[str, int]], workers: int) -> Iterator[dict]:
    if workers <= 1 or len(jobs) <= 1:
        for role, seed in jobs:
            yield run_row(c, role, seed)
        return
    from concurrent.futures import ProcessPoolExecutor, as_completed

    pool = ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=_mp_context())
    try:
        futures = [pool.submit(_row_job, (c, role, seed)) for role, seed in jobs]
        for f in as_completed(futures):
            yield f.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _ray(c: Campaign, jobs: list[tuple[str, int]], workers: int, address: str | None) -> Iterator[dict]:
    try:
        import ray
    except ImportError:
        raise LamaUserError("expected Ray for --engine ray, found it not installed: pip install 'lama-assembly[cluster]'") from None
    started = False
    if not ray.is_initialized():
        kwargs = {"address": address} if address else {"num_cpus": max(1, workers), "include_dashboard": False}
        ray.init(ignore_reinit_error=True, log_to_driver=False, **kwargs)
        started = True
    try:
        task = ray.remote(num_cpus=1)(_row_job)
        pending = [task.remote((c, role, seed)) for role, seed in jobs]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                yield ray.get(ref)
    finally:
        if started:
            ray.shutdown()


def run_campaign(c: Campaign, seeds: range, workers: int = 1, engine: str = "local", address: str | None = None,
                 done: Iterable[tuple[str, int]] = (), on_row: Callable[[dict], None] | None = None) -> list[dict]:
    """Every (program, seed) of the campaign not in ``done``, each row handed to
    ``on_row`` as its trial ends (in the order they end); returns the new rows in
    (seed, program) order.  ``engine``: ``local`` (a process pool of ``workers``;
    1 runs here) or ``ray`` (tasks on the Ray cluster at ``address``, else a
    local one started with ``workers`` CPUs)."""
    if engine not in ENGINES:
        raise LamaUserError(f"expected an engine ({', '.join(ENGINES)}), found {engine}")
    prepare(c)
    skip = set(done)
    jobs = [(s.role, seed) for seed in seeds for s in c.subjects if (s.role, seed) not in skip]
    rows = []
    it = _local(c, jobs, workers) if engine == "local" else _ray(c, jobs, workers, address)
    for row in it:
        rows.append(row)
        if on_row is not None:
            on_row(row)
    order = {s.role: i for i, s in enumerate(c.subjects)}
    return sorted(rows, key=lambda r: (r["seed"], order.get(r["program"], 0)))


# --- the log ---------------------------------------------------------------------------------

#: The rows' file under the output folder, and the report's.
TRIALS_FILE = "trials.jsonl"
SUMMARY_FILE = "summary.json"


class TrialLog:
    """``DIR/trials.jsonl``: a header line (:meth:`Campaign.header`), then one
    row per trial, each written and flushed as its trial ends.  ``resume``: keep
    an earlier log of the same campaign (its header's identity must match) and
    skip its trials; a torn last line (the process was killed mid-write) is
    dropped.  Without ``resume`` an earlier log is refused."""

    def __init__(self, folder: str | os.PathLike, c: Campaign, seeds: range, resume: bool = False):
        self.folder = Path(folder)
        self.path = self.folder / TRIALS_FILE
        self.rows: list[dict] = []
        header = c.header(seeds)
        if self.path.exists() and self.path.stat().st_size > 0:
            if not resume:
                raise LamaUserError(f"expected a new --out folder, found {self.path} from an earlier campaign "
                                    "(pass --resume to continue it)")
            old, self.rows, good = self._read()
            ident = c.identity()
            mismatch = [k for k in ident if old.get(k) != ident[k]]
            if mismatch:
                raise LamaUserError(f"expected {self.path} to be this campaign's log to resume, found a different "
                                    f"{', '.join(mismatch)}")
            with open(self.path, "r+b") as f:  # drop a torn last line
                f.truncate(good)
            self._file = open(self.path, "a", encoding="utf-8")
        else:
            self.folder.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "w", encoding="utf-8")
            self._write(header)

    def _read(self) -> tuple[dict, list[dict], int]:
        data = self.path.read_bytes()
        rows, good, header = [], 0, None
        for line in data.splitlines(keepends=True):
            try:
                doc = json.loads(line)
            except ValueError:
                break
            if not line.endswith(b"\n"):
                break
            good += len(line)
            if header is None:
                header = doc
            else:
                rows.append(doc)
        if header is None or header.get("lama_verify") != LOG_VERSION:
            raise LamaUserError(f"expected a log of lama verify in {self.path}, found none")
        return header, rows, good

    def done(self) -> set[tuple[str, int]]:
        return {(r["program"], r["seed"]) for r in self.rows}

    def _write(self, doc: dict) -> None:
        self._file.write(json.dumps(doc) + "\n")
        self._file.flush()

    def append(self, row: dict) -> None:
        self.rows.append(row)
        self._write(row)

    def close(self) -> None:
        self._file.close()


# --- the report ------------------------------------------------------------------------------


@dataclass(frozen=True)
class ProgramSummary:
    """One program's trials summarised (lengths in the cell's unit, forces in N,
    torques in N m)."""

    role: str
    path: str
    trials: int
    counts: dict
    rate: float
    interval: tuple[float, float]
    seeds: dict  # kind -> the seeds that ended so (every kind but assembled)
    peak_forces: dict  # axis -> the largest peak over the trials
    penetration_deepest: float
    penetration_seed: int | None
    penetration_bound: float | None
    over_bound: int
    wall_s: float  # mean per trial
    simulated_s: float  # mean per trial
    not_caught: dict = field(default_factory=dict)  # under a fault: kind -> seeds not ending in the program's ERROR

    def to_dict(self) -> dict:
        d = asdict(self)
        d["interval"] = list(self.interval)
        d["over_bound_share"] = self.over_bound / self.trials if self.trials else 0.0
        return d


@dataclass(frozen=True)
class Summary:
    """A campaign's report: each program's, and with a baseline the difference of
    the rates with Newcombe's interval."""

    unit: str
    backend: str
    fault: str | None
    clearance: float | None
    programs: tuple[ProgramSummary, ...]
    difference: tuple[float, float, float] | None = None

    def to_dict(self) -> dict:
        return {"unit": UNIT_ABBREVIATION.get(self.unit, self.unit), "backend": self.backend, "fault": self.fault,
                "clearance": self.clearance, "penetration_fraction": PENETRATION_FRACTION,
                "programs": [p.to_dict() for p in self.programs],
                "difference": None if self.difference is None else
                {"rate": self.difference[0], "interval": list(self.difference[1:])}}

    def render(self) -> str:
        u = UNIT_ABBREVIATION.get(self.unit, self.unit)
        lines = []
        for p in self.programs:
            lo, hi = p.interval
            ok = p.counts[ASSEMBLED]
            lines.append(f"{p.role} {p.path} on {self.backend}" + (f" under --fault {self.fault}" if self.fault else "")
                         + f": {ok}/{p.trials} assembled, {100 * p.rate:.1f} % (95 % Wilson {100 * lo:.1f}-{100 * hi:.1f} %)")
            lines.append("  " + ", ".join(f"{k} {p.counts[k]}" for k in KINDS))
            for k in KINDS[1:]:
                if p.seeds.get(k):
                    lines.append(f"  {k}: seeds {_seed_list(p.seeds[k])}")
            for k, seeds in p.not_caught.items():
                what = "not caught" if k != ABSORBED else "absorbed"
                lines.append(f"  {what} under {self.fault}: {k} at seeds {_seed_list(seeds)}")
            pf = p.peak_forces
            lines.append("  peak forces (N): " + " ".join(f"{a} {pf[a]:.3g}" for a in ("x", "y", "z", "g"))
                         + "; torques (N m): " + " ".join(f"{a} {pf[a]:.3g}" for a in ("rx", "ry", "rz")))
            pen = f"  penetration between parts: deepest {p.penetration_deepest:.3g} {u}"
            if p.penetration_seed is not None:
                pen += f" (seed {p.penetration_seed})"
            if p.penetration_bound is not None:
                pen += (f"; over {PENETRATION_FRACTION} x clearance ({p.penetration_bound:.3g} {u}): "
                        f"{p.over_bound}/{p.trials}")
            else:
                pen += "; no FITS-IN pair of round peg and hole among the goals: no clearance to bound it by"
            lines.append(pen)
            lines.append(f"  time per trial: {p.wall_s:.3g} s wall, {p.simulated_s:.3g} s simulated")
        if self.difference is not None:
            d, lo, hi = self.difference
            a, b = self.programs[0], self.programs[1]
            lines.append(f"difference ({a.role} - {b.role}): {100 * d:+.1f} points "
                         f"(95 % Newcombe hybrid score {100 * lo:+.1f} to {100 * hi:+.1f})")
        return "\n".join(lines)


def _seed_list(seeds: list[int]) -> str:
    return " ".join(str(s) for s in seeds)


def summarise(rows: list[dict], c: Campaign) -> Summary:
    """The report of ``rows`` (:func:`run_row`'s, any order) of campaign ``c``."""
    ctx = _context(c)
    unit = ctx.unit
    clearance = length_from_si(ctx.clearance, unit) if ctx.clearance is not None else None
    bound = PENETRATION_FRACTION * clearance if clearance is not None else None
    out = []
    for s in c.subjects:
        mine = sorted((r for r in rows if r["program"] == s.role), key=lambda r: r["seed"])
        n = len(mine)
        counts = {k: sum(r["kind"] == k for r in mine) for k in KINDS}
        seeds = {k: [r["seed"] for r in mine if r["kind"] == k] for k in KINDS[1:]}
        ok = counts[ASSEMBLED]
        peaks = {a: max((abs(r["peak_forces"][a]) for r in mine), default=0.0) for a in Forces.__slots__}
        pens = [(r["penetration"]["between_parts"], r["seed"]) for r in mine]
        deepest, at = max(pens, default=(0.0, None))
        over = sum(p > bound for p, _ in pens) if bound is not None else 0
        not_caught = {}
        if c.fault:
            for k in (UNDETECTED, ASSEMBLED):
                hit = [r["seed"] for r in mine if r["kind"] == k]
                if hit:
                    not_caught[k if k == UNDETECTED else (FALSE_SUCCESS if fault_forbids_success(c.fault)
                                                          else ABSORBED)] = hit
        out.append(ProgramSummary(
            s.role, s.path, n, counts, ok / n if n else 0.0, wilson(ok, n), seeds, peaks, deepest,
            at if deepest > 0 else None, bound, over,
            statistics.fmean(r["wall_s"] for r in mine) if mine else 0.0,
            statistics.fmean(r["simulated_s"] for r in mine) if mine else 0.0, not_caught))
    diff = None
    if len(out) == 2 and all(p.trials for p in out):
        a, b = out
        diff = newcombe(a.counts[ASSEMBLED], a.trials, b.counts[ASSEMBLED], b.trials)
    return Summary(unit, c.backend, c.fault, clearance, tuple(out), diff)


def same_results(a: list[dict], b: list[dict]) -> bool:
    """Whether two campaigns' rows agree trial by trial, wall time apart."""
    def key(rows):
        return {(r["program"], r["seed"]): {k: v for k, v in r.items() if k != "wall_s"} for r in rows}
    return key(a) == key(b)


__all__ = [
    "ABSORBED", "ASSEMBLED", "Campaign", "FALSE_SUCCESS", "fault_forbids_success", "DETECTED", "ENGINES", "KINDS", "LIMIT", "PENETRATION_FRACTION", "ProgramSummary",
    "RUN_ERROR", "SUMMARY_FILE", "Subject", "Summary", "TRIALS_FILE", "TrialLog", "UNDETECTED", "backend_options",
    "clearance_of", "kind_of", "prepare", "run_campaign", "run_row", "same_results", "summarise", "trial_of",
]
