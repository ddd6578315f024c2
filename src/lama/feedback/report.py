"""``lama compile --explain``: the compilation explained, per plan step (issue 12.8).

For each step: the strategies considered and the one chosen (with the reason
of every PRE-REQ), the reference frame and the measures of the insertion, the
predicted contacts of each simulated motion with their ranges and classes,
every parameter with the reason for its value, and the predicted errors with
their decisions (:mod:`lama.feedback.decisions`), those left undecided
written as DECIDE forms to copy.  Markdown, in the cell's unit.
"""

from __future__ import annotations

import math

from lama.feedback.parameters import quantity_text


def explain(result) -> str:
    """The report of a :class:`lama.feedback.compile.Compiled`."""
    u = result.unit
    out = [f"# lama compile: {result.plan}", ""]
    for s in result.steps:
        inst = s.instance
        out += [f"## {s.step}: {s.choice.expansion.name}", "", "### Strategies considered", ""]
        for name, ok, why in s.choice.considered:
            out.append(f"- **{name}** ({'applies' if ok else 'does not apply'}): " + "; ".join(why))
        f = inst.reference.frame.translation
        out += ["", "### Reference frame and measures", "",
                f"- origin ({', '.join(quantity_text(v, 'length', u) for v in f)}), turned "
                f"{math.degrees(inst.reference.yaw):g} deg about the table's z (x into the hole, z up; V.4)"]
        g = inst.geometry
        for k in g.__dataclass_fields__:
            out.append(f"- {k.replace('_', ' ')}: {quantity_text(getattr(g, k), 'length', u)}")
        out += ["", "### Thresholds", ""]
        for d in inst.thresholds.decisions:
            out.append(f"- `{d.name}` = {d.value_text(u)}: {d.reason}")
        out += ["", "### Predicted contacts (qualitative simulation, V.2.2)", ""]
        for at, h in inst.histories:
            dim = "length" if h.motion.kind == "TRANSLATION" else "angle"
            head = f"- {at}: {h.motion.kind.lower()} by {quantity_text(h.motion.length, dim, u)}"
            if not h.contacts:
                out.append(head + ": no contact possible")
                continue
            out.append(head + ":")
            for c in h.contacts:
                out.append(f"  - {c.moving} {c.moving_piece} with {c.world} {c.world_piece}: "
                           f"{', '.join(sorted(c.classes))}, {quantity_text(c.earliest, dim, u)} to "
                           f"{quantity_text(c.latest, dim, u)}")
        out += ["", "### Parameters", ""]
        for at, d in inst.decisions:
            out.append(f"- {at}, {d.name} = {d.value_text(u)}: {d.reason}")
        out += ["", "### Predicted errors and their decisions", ""]
        for e in inst.errors:
            how = f"by the DECIDE at {e.decided_at}" if e.decided else f"undecided: the default ({e.default})"
            out.append(f"- `{e.path}` {e.kind}: {e.what}: **{e.decision}**, {how}")
        if not inst.errors:
            out.append("- none: no motion can meet a contact it does not want")
        out.append("- a desired contact not felt: FATAL (`(T (ERROR ...))`), not a predicted error")
        undecided = [e for e in inst.errors if not e.decided]
        if undecided:
            out += ["", "Left undecided, decided by the defaults (an accidental contact and a jam FATAL, the hook "
                    "CORRECT by backing off and probing again); copy a path into a decisions file as "
                    "`(DECIDE path IGNORE)`, `(DECIDE path FATAL)` or `(DECIDE path (CORRECT statement ...))`:", ""]
            out += [f"- `{p}` ({', '.join(dict.fromkeys(e.kind for e in undecided if e.path == p))})"
                    for p in dict.fromkeys(e.path for e in undecided)]
        out.append("")
    out += ["## Force bounds (static check)", ""]
    for m, b in result.bounds:
        out.append(f"- `{m}`: {b:g} N")
    out.append("")
    return "\n".join(out)


__all__ = ["explain"]
