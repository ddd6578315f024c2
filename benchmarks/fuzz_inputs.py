"""Fuzzing the readers: mutated example files must be accepted or refused with a position.

    python benchmarks/fuzz_inputs.py --inputs 2000 --seed 1 --workers 2 --json fuzz.json --keep fuzz-failures

Each input is a copy of one example file (``src/lama/examples/*/*.lama`` and
``*.llama``) with one to three mutations: token deletions, duplications and
swaps, a duplicated or moved form, a number replaced by an extreme one (0,
-1, 1e308, nan, inf, a huge count...), an unbalanced bracket, a form nested
hundreds deep, odd characters, bytes that are not UTF-8, a truncation.  Input
``i`` is drawn from ``--seed`` and ``i`` alone, so ``--only i`` replays it.

What an input goes through:

- a ``.lama`` file: :func:`lama.read.model.load`, then, when it has a cell,
  :func:`lama.constraints.placement.build_world`; a mutated included file
  (``piston/parts.lama``) is also read through the files that include it;
- a ``.llama`` program: :func:`lama.llama.read_file`, then
  :func:`lama.llama.run_program` (which checks it against the manipulator
  first) on the kinematic backend over the unmutated Inoue cell, with a step
  bound;
- a mutated Inoue cell that builds is run with the unmutated ``peg.llama``.

Outcomes:

- *accepted*: every stage passed, or the program ran and failed at run time
  (a :class:`lama.llama.LlamaRuntimeError`: its ERROR, a limit, a motion
  refused; a :class:`lama.sim.protocol.MotionRejected`);
- *refused*: a :class:`lama.errors.LamaUserError` whose span names a file, a
  line and a column, or a :class:`lama.errors.LamaPlanningError` (FINDSPACE
  found no room) that carries the PLACE's position;
- *unpositioned* (a defect): such a refusal without a position;
- *crash* (a defect): any other exception, :class:`lama.errors.LamaInternalError`
  included;
- *hang* (a defect): an input that takes more than ``--timeout`` seconds
  (10 by default), stopped by an alarm in its worker or, failing that, by
  killing the worker.

Prints the counts, the wall time and every defect with its mutations; exits 1
when there is any defect.  Deterministic for a given ``--seed`` and
``--inputs`` (the counts do not depend on ``--workers``).
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import os
import queue
import random
import re
import resource
import shutil
import signal
import sys
import tempfile
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path

from lama.constraints.placement import build_world
from lama.errors import LamaError, LamaInternalError, LamaPlanningError, LamaUserError
from lama.llama import LlamaRuntimeError, RunOptions, read_file, run_program
from lama.read.model import load
from lama.sim.registry import build_backend
from lama.sim.start import draw_start
from lama.sim.protocol import MotionRejected

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "lama" / "examples"

#: Seconds an input may take before it is a hang.
DEFAULT_TIMEOUT = 10.0
#: Extra seconds the parent waits past the timeout before it kills a worker
#: whose alarm could not interrupt it (a long call in C).
KILL_GRACE = 20.0
#: Step bound of a kinematic run (the interpreter's default is 1,000,000).
RUN_STEPS = 5_000
#: Address space a worker may use, bytes: an input that needs more fails with
#: a MemoryError (a crash) instead of exhausting the machine.
WORKER_MEMORY = 3 * 1024**3
#: Inputs handed to a worker at a time.
CHUNK = 25

#: Numbers an input may get in place of one of its own.
EXTREME_NUMBERS = (
    "0", "-1", "0.0", "-0.0", "1e308", "-1e308", "1e-308", "5e-324", "1e999", "-1e999",
    "nan", "inf", "-inf", "NaN", "100000000", "-100000000", "99999999999999999999", "1e6", "1e-9",
    "3.5", "2", "3", "1", "PI/0", "-PI/0.0", "PI/1e-300", "1e18",
)
#: Characters an input may get inserted.
ODD_CHARACTERS = (
    "\x00", "\x07", "\t", "\r", "\r\n", "\x0b", "\x0c", "\u00a0", "\u200b", "\u202e", "\ufeff", "\u2028",
    "\U0001f600", "\u00e9", "\u0301", "\ufffd", '"', "\\", ";", ":", "::", "'", "`", ",", "#", "|", "{", "}",
    "\uff08", "\uff09", "(\n", ")\n",
)
#: Byte sequences that are not UTF-8.
BAD_BYTES = (b"\xff", b"\xfe\xff", b"\x80", b"\xc3(", b"\xed\xa0\x80", b"\xf8\x88\x80\x80\x80", b"\xc0\xaf", b"\xe2\x82")
#: Depths a form may be wrapped in.
NESTING_DEPTHS = (40, 63, 64, 65, 100, 500, 5000)

_TOKEN = re.compile(r'\s+|;[^\n]*|"(?:\\.|[^"\\])*"?|[()\[\]]|[^\s()\[\]";]+', re.S)
_NUMBER = re.compile(r"[+-]?(\d+\.\d*|\.\d+|\d+)([eE][+-]?\d+)?\Z")


# --- the inputs -----------------------------------------------------------------------------


@dataclass(frozen=True)
class Seed:
    """One example file: its folder (example), name and text."""

    example: str
    name: str
    text: str

    @property
    def kind(self) -> str:
        return "llama" if self.name.endswith(".llama") else "lama"


def seeds() -> tuple[Seed, ...]:
    out = []
    for path in sorted(EXAMPLES.glob("*/*.lama")) + sorted(EXAMPLES.glob("*/*.llama")):
        out.append(Seed(path.parent.name, path.name, path.read_text(encoding="utf-8")))
    return tuple(out)


def _tokens(text: str) -> list[str]:
    return _TOKEN.findall(text)


def _solid(tokens: list[str]) -> list[int]:
    """Indices of the tokens that are not blanks or comments."""
    return [i for i, t in enumerate(tokens) if not t.isspace() and not t.startswith(";")]


def _form_end(tokens: list[str], start: int) -> int:
    """The index after the bracket closing the one at ``start`` (or the end)."""
    depth = 0
    for i in range(start, len(tokens)):
        if tokens[i] in "([":
            depth += 1
        elif tokens[i] in ")]":
            depth -= 1
            if depth == 0:
                return i + 1
    return len(tokens)


def _short(token: str) -> str:
    return ascii(token if len(token) <= 24 else token[:21] + "...")


def mutate(seed: Seed, rng: random.Random, vocabulary: tuple[str, ...]) -> tuple[bytes, tuple[str, ...]]:
    """The seed's text mutated one to three times, as bytes, and what was done."""
    tokens = _tokens(seed.text)
    done: list[str] = []
    bad_bytes: list[tuple[float, bytes]] = []
    for _ in range(rng.choice((1, 1, 1, 2, 2, 3))):
        solid = _solid(tokens)
        if not solid:
            tokens.append("(")
            done.append("append '('")
            continue
        op = rng.choice(("delete", "delete", "duplicate", "swap", "number", "number", "number", "number",
                         "bracket", "form-duplicate", "form-move", "nest", "odd", "bytes", "truncate", "splice"))
        k = rng.choice(solid)
        if op == "delete":
            done.append(f"delete token {k} {_short(tokens[k])}")
            tokens[k] = ""
        elif op == "duplicate":
            done.append(f"duplicate token {k} {_short(tokens[k])}")
            tokens[k] = tokens[k] + " " + tokens[k]
        elif op == "swap":
            j = rng.choice(solid)
            done.append(f"swap tokens {k} {_short(tokens[k])} and {j} {_short(tokens[j])}")
            tokens[k], tokens[j] = tokens[j], tokens[k]
        elif op == "number":
            numbers = [i for i in solid if _NUMBER.match(tokens[i])] or solid
            k = rng.choice(numbers)
            value = rng.choice(EXTREME_NUMBERS)
            done.append(f"number token {k} {_short(tokens[k])} -> {value}")
            tokens[k] = value
        elif op == "bracket":
            ch = rng.choice("()[]")
            done.append(f"bracket {ch!r} before token {k} {_short(tokens[k])}")
            tokens[k] = ch + tokens[k]
        elif op in ("form-duplicate", "form-move"):
            opens = [i for i in solid if tokens[i] == "("] or [k]
            start = rng.choice(opens)
            end = _form_end(tokens, start)
            text = "".join(tokens[start:end])
            where = rng.choice(solid)
            done.append(f"{op} tokens {start}..{end} {_short(text)} to before token {where}")
            if op == "form-move":
                for i in range(start, end):
                    tokens[i] = ""
            tokens[where] = text + " " + tokens[where]
        elif op == "nest":
            depth = rng.choice(NESTING_DEPTHS)
            done.append(f"nest token {k} {_short(tokens[k])} {depth} deep")
            tokens[k] = "(" * depth + tokens[k] + ")" * depth
        elif op == "odd":
            ch = rng.choice(ODD_CHARACTERS)
            done.append(f"insert {ascii(ch)} before token {k} {_short(tokens[k])}")
            tokens[k] = ch + tokens[k]
        elif op == "bytes":
            b = rng.choice(BAD_BYTES)
            where = rng.random()
            done.append(f"insert bytes {b!r} at {where:.3f} of the text")
            bad_bytes.append((where, b))
        elif op == "truncate":
            done.append(f"truncate before token {k} {_short(tokens[k])}")
            del tokens[k:]
        else:
            word = rng.choice(vocabulary)
            done.append(f"splice token {k} {_short(tokens[k])} -> {_short(word)}")
            tokens[k] = word
    data = "".join(tokens).encode("utf-8", "surrogatepass")
    for where, b in bad_bytes:
        at = int(where * len(data))
        data = data[:at] + b + data[at:]
    return data, tuple(done)


def make_input(all_seeds: tuple[Seed, ...], vocabulary: tuple[str, ...], seed: int, index: int) -> tuple[Seed, bytes, tuple[str, ...]]:
    """Input ``index`` of the run drawn from ``seed``: the same on every machine."""
    rng = random.Random(f"{seed}:{index}")
    base = rng.choice(all_seeds)
    data, done = mutate(base, rng, vocabulary)
    return base, data, done


def vocabulary_of(all_seeds: tuple[Seed, ...]) -> tuple[str, ...]:
    words = set()
    for s in all_seeds:
        words.update(t for t in _tokens(s.text) if not t.isspace() and not t.startswith(";"))
    return tuple(sorted(words))


# --- the stages --------------------------------------------------------------------------------


def make_backend(world):
    """The kinematic backend over ``world``, started where its cell says.

    The one place the harness builds a backend (how backends are built will
    change; only this function follows).
    """
    return build_backend("kinematic", draw_start(world, 0))


class _Runner:
    """One worker's copies of the examples and the cached unmutated Inoue cell."""

    def __init__(self, all_seeds: tuple[Seed, ...], folder: Path):
        self.seeds = all_seeds
        self.folder = folder
        for s in all_seeds:
            (folder / s.example).mkdir(parents=True, exist_ok=True)
            (folder / s.example / s.name).write_text(s.text, encoding="utf-8")
        self._inoue_world = None
        self._peg = None

    def inoue_world(self):
        if self._inoue_world is None:
            model = load(EXAMPLES / "inoue" / "cell.lama")
            self._inoue_world, _ = build_world(model.cell, dict(model.parts))
        return self._inoue_world

    def peg(self):
        if self._peg is None:
            self._peg = read_file(EXAMPLES / "inoue" / "peg.llama")
        return self._peg

    def run(self, base: Seed, data: bytes) -> str:
        """Feed one input through its stages; the name of the last stage passed."""
        path = self.folder / base.example / base.name
        path.write_bytes(data)
        if base.kind == "llama":
            program = read_file(path)
            return self._run(program, self.inoue_world())
        model = load(path)
        stage = "read"
        if model.cell is not None:
            world, _ = build_world(model.cell, dict(model.parts))
            stage = "built"
            if base.example == "inoue":
                return self._run(self.peg(), world)
        for other in self.seeds:
            if other.example == base.example and other.kind == "lama" and other.name != base.name \
                    and f'"{base.name}"' in other.text:
                including = load(self.folder / other.example / other.name)
                if including.cell is not None:
                    build_world(including.cell, dict(including.parts))
                stage = "built"
        return stage

    def restore(self, base: Seed) -> None:
        """Put the mutated file's original text back."""
        (self.folder / base.example / base.name).write_text(base.text, encoding="utf-8")

    def _run(self, program, world) -> str:
        backend = make_backend(world)
        try:
            run_program(program, backend, RunOptions(max_steps=RUN_STEPS))
        except (LlamaRuntimeError, MotionRejected):
            return "ran (failed at run time)"
        return "ran"


# --- outcomes ------------------------------------------------------------------------------------


class _Hang(BaseException):
    """Raised by the alarm; a BaseException so that no library handler swallows it."""


def _positioned(e: BaseException) -> bool:
    span = getattr(e, "span", None)
    return span is not None and bool(span.file) and span.line >= 1 and span.column >= 1


def classify(e: BaseException | None) -> str:
    if e is None:
        return "accepted"
    if isinstance(e, _Hang):
        return "hang"
    if isinstance(e, LamaInternalError) or not isinstance(e, LamaError):
        return "crash"
    if isinstance(e, (LamaUserError, LamaPlanningError)):
        return "refused" if _positioned(e) else "unpositioned"
    return "crash"


@dataclass
class Record:
    index: int
    example: str
    file: str
    outcome: str
    mutations: tuple[str, ...]
    stage: str = ""
    error: str = ""
    message: str = ""
    traceback: str = ""
    seconds: float = 0.0
    data: bytes = field(default=b"", repr=False)


def run_one(runner: _Runner, all_seeds, vocabulary, seed: int, index: int, timeout: float) -> Record:
    base, data, done = make_input(all_seeds, vocabulary, seed, index)
    rec = Record(index, base.example, base.name, "", done)
    began = time.perf_counter()
    error: BaseException | None = None

    def alarm(signum, frame):
        raise _Hang()

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    try:
        rec.stage = runner.run(base, data)
    except BaseException as e:  # noqa: BLE001  (every exception is an outcome here)
        if isinstance(e, KeyboardInterrupt):
            raise
        error = e
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
        runner.restore(base)
    rec.seconds = time.perf_counter() - began
    rec.outcome = classify(error)
    if error is not None:
        rec.error = type(error).__name__
        text = str(error) if not isinstance(error, _Hang) else f"still running after {timeout:g} s"
        rec.message = text.splitlines()[0][:300] if text else ""
        if isinstance(error, LamaUserError) and error.span is not None:
            rec.message = f"{error.span}: {error.message}"[:300]
    if rec.outcome not in ("accepted", "refused"):
        rec.traceback = "".join(traceback.format_exception(error))[-4000:] if error is not None else ""
        rec.data = data
    return rec


# --- workers ---------------------------------------------------------------------------------------


def _worker(wid: int, tasks, results, seed: int, timeout: float) -> None:
    try:
        resource.setrlimit(resource.RLIMIT_AS, (WORKER_MEMORY, WORKER_MEMORY))
    except (ValueError, OSError):
        pass
    all_seeds = seeds()
    vocabulary = vocabulary_of(all_seeds)
    with tempfile.TemporaryDirectory(prefix=f"lama-fuzz-{wid}-") as tmp:
        runner = _Runner(all_seeds, Path(tmp))
        while True:
            chunk = tasks.get()
            if chunk is None:
                return
            results.put(("chunk", wid, -1, list(chunk)))
            for index in chunk:
                results.put(("start", wid, index, time.time()))
                rec = run_one(runner, all_seeds, vocabulary, seed, index, timeout)
                results.put(("done", wid, index, rec))


def run_all(n: int, seed: int, workers: int, timeout: float, progress=None) -> list[Record]:
    """Every input's record, in index order."""
    ctx = mp.get_context("fork")
    tasks = ctx.Queue()
    results = ctx.Queue()
    indices = list(range(n))
    for i in range(0, n, CHUNK):
        tasks.put(indices[i : i + CHUNK])
    procs: dict[int, mp.Process] = {}
    current: dict[int, tuple[int, float]] = {}
    next_id = 0

    def spawn():
        nonlocal next_id
        p = ctx.Process(target=_worker, args=(next_id, tasks, results, seed, timeout), daemon=True)
        p.start()
        procs[next_id] = p
        next_id += 1

    for _ in range(max(1, workers)):
        spawn()
    records: dict[int, Record] = {}
    assigned: dict[int, list[int]] = {}
    all_seeds = seeds()
    vocabulary = vocabulary_of(all_seeds)

    def lost(wid: int, outcome: str, error: str, message: str, seconds: float) -> None:
        """Worker ``wid`` is gone: its input is a defect, the rest of its chunk goes back."""
        del procs[wid]
        if wid in current:
            index, _ = current.pop(wid)
            base, data, done = make_input(all_seeds, vocabulary, seed, index)
            records[index] = Record(index, base.example, base.name, outcome, done, error=error,
                                    message=message, seconds=seconds, data=data)
        rest = [i for i in assigned.pop(wid, []) if i not in records]
        if rest:
            tasks.put(rest)
        spawn()

    def handle(msg) -> None:
        kind, wid, index, payload = msg
        if kind == "chunk":
            assigned[wid] = payload
        elif kind == "start":
            if wid in procs:
                current[wid] = (index, payload)
        else:
            if current.get(wid, (None,))[0] == index:
                del current[wid]
            if index not in records or records[index].error == "worker died":
                records[index] = payload
                if progress is not None:
                    progress(len(records), n)

    checked = time.time()
    while len(records) < n:
        try:
            handle(results.get(timeout=1.0))
        except queue.Empty:
            pass
        now = time.time()
        if now - checked < 1.0:
            continue
        checked = now
        for wid, (index, since) in list(current.items()):
            if wid in procs and now - since > timeout + KILL_GRACE:
                procs[wid].kill()
                procs[wid].join()
                lost(wid, "hang", "killed", f"killed after {now - since:.0f} s (the alarm did not stop it)", now - since)
        for wid, p in list(procs.items()):
            if not p.is_alive():
                p.join()
                while True:  # what it sent before it died
                    try:
                        handle(results.get_nowait())
                    except queue.Empty:
                        break
                since = current.get(wid, (0, now))[1]
                lost(wid, "crash", "worker died", f"the worker died with exit code {p.exitcode}", now - since)
    for _ in procs:
        tasks.put(None)
    for p in procs.values():
        p.join(timeout=5)
        if p.is_alive():
            p.kill()
    return [records[i] for i in range(n)]


# --- the report --------------------------------------------------------------------------------------

OUTCOMES = ("accepted", "refused", "unpositioned", "crash", "hang")


def summarise(records: list[Record], wall: float, args) -> dict:
    counts = {o: 0 for o in OUTCOMES}
    by_file: dict[str, dict[str, int]] = {}
    errors: dict[str, int] = {}
    for r in records:
        counts[r.outcome] += 1
        key = f"{r.example}/{r.file}"
        by_file.setdefault(key, {o: 0 for o in OUTCOMES})[r.outcome] += 1
        if r.error:
            errors[f"{r.outcome}: {r.error}"] = errors.get(f"{r.outcome}: {r.error}", 0) + 1
    slowest = max(records, key=lambda r: r.seconds) if records else None
    defects = [r for r in records if r.outcome not in ("accepted", "refused")]
    return {
        "inputs": len(records),
        "seed": args.seed,
        "workers": args.workers,
        "timeout_s": args.timeout,
        "wall_s": round(wall, 2),
        "inputs_per_s": round(len(records) / wall, 1) if wall > 0 else None,
        "counts": counts,
        "by_file": by_file,
        "errors": dict(sorted(errors.items())),
        "slowest": None if slowest is None else {"index": slowest.index, "seconds": round(slowest.seconds, 3),
                                                 "file": f"{slowest.example}/{slowest.file}", "outcome": slowest.outcome},
        "defects": [
            {k: v for k, v in asdict(r).items() if k != "data"} for r in defects
        ],
    }


def _keep(records: list[Record], folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    for r in records:
        if r.outcome in ("accepted", "refused"):
            continue
        stem = f"{r.index:06d}-{r.outcome}-{r.example}"
        (folder / f"{stem}-{r.file}").write_bytes(r.data)
        (folder / f"{stem}.txt").write_text(
            f"input {r.index} ({r.example}/{r.file}): {r.outcome}, {r.error}\n"
            + "".join(f"  {m}\n" for m in r.mutations) + f"\n{r.message}\n\n{r.traceback}\n",
            encoding="utf-8",
        )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--inputs", type=int, default=2000, help="how many mutated inputs (default 2000)")
    ap.add_argument("--seed", type=int, default=0, help="the seed every input is drawn from (default 0)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, help="seconds before an input is a hang (default 10)")
    ap.add_argument("--json", metavar="FILE", help="write the counts and every defect as JSON")
    ap.add_argument("--keep", metavar="DIR", help="write each failing input and its mutations to DIR")
    ap.add_argument("--only", type=int, metavar="I", help="replay input I alone, in this process, and show it")
    args = ap.parse_args(argv)

    if args.only is not None:
        all_seeds = seeds()
        vocabulary = vocabulary_of(all_seeds)
        with tempfile.TemporaryDirectory(prefix="lama-fuzz-") as tmp:
            rec = run_one(_Runner(all_seeds, Path(tmp)), all_seeds, vocabulary, args.seed, args.only, args.timeout)
        base, data, _ = make_input(all_seeds, vocabulary, args.seed, args.only)
        print(f"input {rec.index}: {rec.example}/{rec.file}: {rec.outcome} ({rec.error or rec.stage}) in {rec.seconds:.3f} s")
        for m in rec.mutations:
            print(f"  {m}")
        if rec.message:
            print(rec.message)
        if rec.traceback:
            print(rec.traceback)
        if args.keep:
            Path(args.keep).mkdir(parents=True, exist_ok=True)
            (Path(args.keep) / f"{rec.index:06d}-{rec.example}-{rec.file}").write_bytes(data)
        return 0 if rec.outcome in ("accepted", "refused") else 1

    began = time.perf_counter()
    step = max(1, args.inputs // 20)

    def progress(done, total):
        if done % step == 0 or done == total:
            print(f"  {done}/{total} inputs, {time.perf_counter() - began:.1f} s", file=sys.stderr, flush=True)

    records = run_all(args.inputs, args.seed, args.workers, args.timeout, progress)
    wall = time.perf_counter() - began
    doc = summarise(records, wall, args)
    c = doc["counts"]
    print(f"{doc['inputs']} inputs (seed {args.seed}, {args.workers} workers) in {wall:.1f} s "
          f"({doc['inputs_per_s']} inputs/s)")
    print(f"  accepted {c['accepted']}, refused with a position {c['refused']}, "
          f"refused without a position {c['unpositioned']}, crashes {c['crash']}, hangs {c['hang']}")
    for key, per in doc["by_file"].items():
        print(f"  {key}: " + ", ".join(f"{o} {per[o]}" for o in OUTCOMES if per[o]))
    if doc["slowest"]:
        s = doc["slowest"]
        print(f"  slowest input: {s['index']} ({s['file']}, {s['outcome']}) {s['seconds']} s")
    for r in records:
        if r.outcome in ("accepted", "refused"):
            continue
        print(f"{r.outcome}: input {r.index} ({r.example}/{r.file}): {r.error}: {r.message}")
        for m in r.mutations:
            print(f"    {m}")
    if args.json:
        Path(args.json).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    if args.keep:
        _keep(records, Path(args.keep))
    defects = c["unpositioned"] + c["crash"] + c["hang"]
    return 1 if defects else 0


if __name__ == "__main__":
    sys.exit(main())
