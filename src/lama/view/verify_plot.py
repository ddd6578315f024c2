"""``lama verify --out DIR`` draws its campaign (issue 13's report, issue 14's
plots): ``DIR/outcomes.svg``, one panel of the trials' outcomes per program
(assembled, detected failure, undetected failure, limit, run error: the kinds
of :mod:`lama.verify.campaign`) and one of the penetration between parts, a
histogram over the trials in micrometres with the 0.2 x clearance bound
dashed where the campaign has a clearance.

Checked as data: the outcome bar of a program's kind is the group
``id="outcome-ROLE-KIND"`` (spaces as ``_``); the penetration bars are
``id="penetration-ROLE-I"``; each panel draws two invisible marks at counts 0
and at the number of trials, ``id="scale-outcomes-0"``/``-1`` and
``id="scale-penetration-0"``/``-1``, which map the drawn heights back to
counts.  matplotlib is the optional extra ``lama-assembly[plots]``.
"""

from __future__ import annotations

import numpy as np

from lama.units import LENGTH_UNITS
from lama.view.plot import _pyplot, save_figure

#: Bar colours of the trials' kinds.
KIND_COLOUR = {"assembled": "#3a9d5d", "detected failure": "#d8b44f", "undetected failure": "#c0392b",
               "limit": "#8e7cc3", "run error": "#7f7f7f"}
#: Histogram bins of the penetration.
PENETRATION_BINS = 12
#: Metres to the histogram's micrometres.
MICRO = 1e6


def _gid(text: str) -> str:
    return text.replace(" ", "_")


def verify_figure(rows: list[dict], kinds: tuple[str, ...], bound_m: float | None):
    """The campaign's figure from its trial rows (the JSON lines of trials.jsonl)."""
    plt = _pyplot()
    roles = list(dict.fromkeys(r["program"] for r in rows))
    fig, (ax_o, ax_p) = plt.subplots(1, 2, figsize=(10, 3.6))
    n = max((sum(1 for r in rows if r["program"] == role) for role in roles), default=0)
    width = 0.8 / max(len(roles), 1)
    for i, role in enumerate(roles):
        mine = [r for r in rows if r["program"] == role]
        counts = [sum(r["kind"] == k for r in mine) for k in kinds]
        for j, (k, c) in enumerate(zip(kinds, counts)):
            ax_o.bar(j + (i - (len(roles) - 1) / 2) * width, c, width=width * 0.95, color=KIND_COLOUR.get(k, "#555"),
                     edgecolor="black" if i else KIND_COLOUR.get(k, "#555"), hatch="//" if i else None,
                     gid=f"outcome-{_gid(role)}-{_gid(k)}")
    ax_o.set_xticks(range(len(kinds)))
    ax_o.set_xticklabels(kinds, fontsize=7, rotation=15)
    ax_o.set_ylabel("trials", fontsize=8)
    ax_o.set_title("outcomes", fontsize=9, loc="left")
    for mark, y in enumerate((0, n)):
        ax_o.plot([-0.5, -0.45], [y, y], alpha=0.0, gid=f"scale-outcomes-{mark}")
    if len(roles) > 1:
        from matplotlib.patches import Patch

        ax_o.legend(handles=[Patch(facecolor="#bbbbbb", edgecolor="black" if i else "#bbbbbb", hatch="//" if i else None,
                                   label=role) for i, role in enumerate(roles)], fontsize=7)
    pens = {role: np.array([r["penetration"]["between_parts"] * LENGTH_UNITS[r["unit"]] for r in rows
                            if r["program"] == role]) * MICRO for role in roles}
    top = max([float(p.max()) for p in pens.values() if len(p)] + [(bound_m or 0.0) * MICRO, 1e-3])
    edges = np.linspace(0.0, top * 1.05, PENETRATION_BINS + 1)
    step = (edges[1] - edges[0]) / max(len(roles), 1)
    for r, role in enumerate(roles):
        hist, _ = np.histogram(pens[role], bins=edges)
        for i, h in enumerate(hist):
            ax_p.bar(edges[i] + r * step, h, width=step * 0.95, align="edge", color=f"C{r}",
                     gid=f"penetration-{_gid(role)}-{i}", label=role if i == 0 else None)
    for mark, y in enumerate((0, n)):
        ax_p.plot([0.0, 0.0], [y, y], alpha=0.0, gid=f"scale-penetration-{mark}")
    if bound_m:
        ax_p.axvline(bound_m * MICRO, color="#c0392b", linestyle="--", linewidth=1.0, label="0.2 x clearance")
    ax_p.set_xlabel("deepest penetration between parts (um)", fontsize=8)
    ax_p.set_ylabel("trials", fontsize=8)
    ax_p.set_title("penetration", fontsize=9, loc="left")
    ax_p.legend(fontsize=7)
    fig.tight_layout()
    return fig


def write_verify_plot(rows: list[dict], kinds: tuple[str, ...], bound_m: float | None, output: str) -> None:
    """Write the campaign's figure to ``output`` (.svg, .png, .pdf)."""
    fig = verify_figure(rows, kinds, bound_m)
    save_figure(fig, output)


__all__ = ["KIND_COLOUR", "PENETRATION_BINS", "verify_figure", "write_verify_plot"]
