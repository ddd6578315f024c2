"""Reading a run's trace (``lama run --trace``, docs/views.md) for the views.

A trace is JSON lines: a header (``"lama_trace": 1``) naming the units and
frames, then one line per motion (its statement, position in the program,
termination, displacements, forces, duration) with, where the backend records
them, its pose samples (``"samples"``: each ``"t"``, ``"poses"``); samples may
also stand on lines of their own (``"t"``, ``"statement"``, ``"poses"``).  A line that is not
JSON, or a field of the wrong kind, is a user error at its ``file:line:column``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

from lama.errors import LamaUserError, SourceSpan
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION

#: The trace format versions this reader knows.
TRACE_VERSIONS = (1,)
#: Terminations a motion line may name (docs/semantics.md).
TERMINATIONS = ("POSITION", "FORCE", "TIME")

_SYMBOL_UNIT = {symbol: unit for unit, symbol in UNIT_ABBREVIATION.items()}


@dataclass(frozen=True)
class Trace:
    """A trace as read: its header, its motions (each with its start ``t0`` and
    end ``t1`` in simulated seconds, the motions run one after another) and its
    pose samples (metres and quaternions), in file order."""

    path: str
    header: dict
    motions: tuple[dict, ...]
    samples: tuple[dict, ...]

    @property
    def duration(self) -> float:
        ends = [m["t1"] for m in self.motions] + [s["t"] for s in self.samples]
        return max(ends, default=0.0)

    def to_scene(self) -> dict:
        return {"path": self.path, "header": self.header, "motions": list(self.motions),
                "samples": list(self.samples), "duration": self.duration}


def _span(path: str, line: int, text: str, column: int = 1) -> SourceSpan:
    return SourceSpan(path, line, column, line, column + 1, text)


def _field_column(text: str, key: str) -> int:
    i = text.find(json.dumps(key))
    return i + 1 if i >= 0 else 1


def _number(doc: dict, key: str, path: str, n: int, text: str) -> float:
    v = doc.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise LamaUserError(f"expected {key!r} to be a finite number, found {json.dumps(v)}",
                            _span(path, n, text, _field_column(text, key)))
    return float(v)


def read_trace(path: str) -> Trace:
    """The trace in ``path``; a malformed one is a LamaUserError at its place."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise LamaUserError(f"expected a readable trace file, found {path}: {getattr(e, 'strerror', None) or e}") from None
    header = None
    motions: list[dict] = []
    samples: list[dict] = []
    t = 0.0
    scale = 1.0
    for n, text in enumerate(lines, 1):
        if not text.strip():
            continue
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as e:
            raise LamaUserError(f"expected a JSON object on each line of a trace, found {e.msg}",
                                _span(path, n, text, e.colno)) from None
        if not isinstance(doc, dict):
            raise LamaUserError(f"expected a JSON object on each line of a trace, found {type(doc).__name__}",
                                _span(path, n, text))
        if header is None:
            if doc.get("lama_trace") not in TRACE_VERSIONS:
                raise LamaUserError(f"expected a trace header {{\"lama_trace\": 1, ...}} first, found "
                                    f"{json.dumps(doc.get('lama_trace'))} as its version",
                                    _span(path, n, text, _field_column(text, "lama_trace")))
            header = doc
            symbol = (doc.get("units") or {}).get("length", "m")
            unit = _SYMBOL_UNIT.get(symbol)
            if unit is None:
                raise LamaUserError(f"expected a length unit of {', '.join(_SYMBOL_UNIT)}, found {json.dumps(symbol)}",
                                    _span(path, n, text, _field_column(text, "units")))
            scale = LENGTH_UNITS[unit]
            continue
        if "poses" in doc:
            samples.append(_sample(doc, scale, path, n, text))
            continue
        if "termination" not in doc:
            raise LamaUserError("expected a motion line (with \"termination\") or a pose sample (with \"poses\"), "
                                f"found the keys {', '.join(doc) or 'none'}", _span(path, n, text))
        if doc["termination"] not in TERMINATIONS:
            raise LamaUserError(f"expected a termination of {', '.join(TERMINATIONS)}, found "
                                f"{json.dumps(doc['termination'])}", _span(path, n, text, _field_column(text, "termination")))
        d = _number(doc, "duration_s", path, n, text)
        at = doc.get("at")
        line = None
        if isinstance(at, str) and at.count(":") >= 2:
            try:
                line = int(at.rsplit(":", 2)[1])
            except ValueError:
                line = None
        forces = doc.get("forces") or {}
        if not isinstance(forces, dict):
            raise LamaUserError(f"expected \"forces\" to be an object, found {json.dumps(forces)}",
                                _span(path, n, text, _field_column(text, "forces")))
        nested = doc.get("samples", [])
        if not isinstance(nested, list) or not all(isinstance(x, dict) for x in nested):
            raise LamaUserError("expected \"samples\" to be a list of pose samples, found "
                                f"{json.dumps(nested)[:40]}", _span(path, n, text, _field_column(text, "samples")))
        for x in nested:  # a motion's samples ride on its line, its statement theirs
            if "poses" not in x:
                raise LamaUserError(f"expected each of \"samples\" to hold \"poses\", found the keys {', '.join(x) or 'none'}",
                                    _span(path, n, text, _field_column(text, "samples")))
            samples.append(_sample({"statement": doc.get("statement"), "at": at, **x}, scale, path, n, text))
        motions.append({"index": len(motions), "statement": str(doc.get("statement", "")), "at": at, "line": line,
                        "termination": doc["termination"], "t0": t, "t1": t + d, "duration_s": d,
                        "forces": forces, "displacements": doc.get("displacements") or {},
                        "thresholds": doc.get("thresholds") or {}, "source_line": n})
        t += d
    if header is None:
        raise LamaUserError("expected a trace header {\"lama_trace\": 1, ...}, found an empty file",
                            _span(path, 1, ""))
    return Trace(path, header, tuple(motions), tuple(samples))


def _sample(doc: dict, scale: float, path: str, n: int, text: str) -> dict:
    t = _number(doc, "t", path, n, text)
    poses = doc["poses"]
    if not isinstance(poses, dict):
        raise LamaUserError(f"expected \"poses\" to be an object of name: [x, y, z, qx, qy, qz, qw], found "
                            f"{json.dumps(poses)[:40]}", _span(path, n, text, _field_column(text, "poses")))
    out = {}
    for name, p in poses.items():
        if not (isinstance(p, list) and len(p) == 7 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                            and math.isfinite(v) for v in p)):
            raise LamaUserError(f"expected the pose of {name} as [x, y, z, qx, qy, qz, qw], found {json.dumps(p)[:60]}",
                                _span(path, n, text, _field_column(text, name)))
        out[name] = [p[0] * scale, p[1] * scale, p[2] * scale, *map(float, p[3:])]
    sample = {"t": t, "statement": doc.get("statement"), "at": doc.get("at"), "poses": out}
    for key in ("g", "vg"):
        if key in doc:
            sample[key] = _number(doc, key, path, n, text) * scale
    return sample


__all__ = ["TERMINATIONS", "TRACE_VERSIONS", "Trace", "read_trace"]
