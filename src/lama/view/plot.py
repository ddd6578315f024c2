"""``lama plot TRACE``: what the wrist felt over a run (thesis V.1.3, figs. 5.11
and 5.13 plotted forces against the motion), from a trace (lama.view.trace).

Three panels over simulated time: the forces along the table's axes (N), the
torques about the hand's origin (N*m), and each motion's displacement along
its own axes (the trace's unit; radians for rotations).  Each motion is a
shaded span labelled with its termination (POSITION, FORCE or TIME); the
thresholds a motion ran under, where the trace records them, are drawn as
dashed segments over its span.  Where the trace holds pose samples, the
hand's position per axis is drawn too.

The SVG keeps one group per motion span, ``id="motion-span-N"`` (N from 0, in
the trace's order), so the plot can be checked as data.  matplotlib is the
optional extra ``lama-assembly[plots]``.
"""

from __future__ import annotations

from lama.errors import LamaError, LamaUserError
from lama.view.trace import Trace

#: Span colours by termination.
TERMINATION_COLOUR = {"POSITION": "#4f8fd8", "FORCE": "#d8634f", "TIME": "#d8b44f"}
FORCE_AXES = ("x", "y", "z")
TORQUE_AXES = ("rx", "ry", "rz")
AXIS_COLOUR = {"x": "#c0392b", "y": "#27ae60", "z": "#2c6fbb", "rx": "#c0392b", "ry": "#27ae60", "rz": "#2c6fbb"}


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise LamaError("expected matplotlib for lama plot, found it missing: pip install 'lama-assembly[plots]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def forces_figure(trace: Trace):
    """The figure of ``trace`` (a matplotlib Figure)."""
    plt = _pyplot()
    unit = (trace.header.get("units") or {}).get("length", "m")
    samples = [s for s in trace.samples if "HAND" in s["poses"]]
    rows = 4 if samples else 3
    fig, axes = plt.subplots(rows, 1, figsize=(10, 2.4 * rows), sharex=True, constrained_layout=True)
    fax, tax, dax = axes[0], axes[1], axes[2]
    ends = [m["t1"] for m in trace.motions]
    for ax, keys, label in ((fax, FORCE_AXES, "force (N)"), (tax, TORQUE_AXES, "torque (N*m)")):
        for k in keys:
            ax.plot(ends, [float(m["forces"].get(k, 0.0) or 0.0) for m in trace.motions], "o-", ms=3,
                    color=AXIS_COLOUR[k], label=k, gid=f"reading-{k}")
        ax.set_ylabel(label)
        ax.legend(loc="upper right", fontsize=7, ncols=3)
    seen = sorted({a for m in trace.motions for a in m["displacements"]})
    for a in seen:
        ax_points = [(m["t1"], float(m["displacements"][a])) for m in trace.motions if a in m["displacements"]]
        dax.plot([p[0] for p in ax_points], [p[1] for p in ax_points], "s", ms=3, label=a, gid=f"displacement-{a}")
    dax.set_ylabel(f"displacement ({unit}, rad)")
    if seen:
        dax.legend(loc="upper right", fontsize=7, ncols=min(len(seen), 6))
    if samples:
        pax = axes[3]
        for i, k in enumerate(FORCE_AXES):
            pax.plot([s["t"] for s in samples], [s["poses"]["HAND"][i] / _metres(unit) for s in samples],
                     color=AXIS_COLOUR[k], label=f"hand {k}", gid=f"position-{k}")
        pax.set_ylabel(f"hand position ({unit})")
        pax.legend(loc="upper right", fontsize=7, ncols=3)
    for m in trace.motions:
        colour = TERMINATION_COLOUR.get(m["termination"], "#999999")
        for row, ax in enumerate(axes):
            span = ax.axvspan(m["t0"], m["t1"], color=colour, alpha=0.12, lw=0)
            if row == 0:
                span.set_gid(f"motion-span-{m['index']}")
        fax.annotate(m["termination"], xy=((m["t0"] + m["t1"]) / 2.0, 1.0), xycoords=("data", "axes fraction"),
                     ha="center", va="bottom", fontsize=6, rotation=90, gid=f"termination-{m['index']}")
        for key, value in (m.get("thresholds") or {}).items():
            ax = tax if key in TORQUE_AXES else fax
            if isinstance(value, (int, float)):
                ax.hlines([value], m["t0"], m["t1"], colors=AXIS_COLOUR.get(key, "#444444"), linestyles="dashed",
                          lw=1, gid=f"threshold-{m['index']}-{key}")
    axes[-1].set_xlabel("simulated time (s)")
    fig.suptitle(f"{trace.header.get('program', trace.path)} on {trace.header.get('cell', '?')} "
                 f"({trace.header.get('backend', '?')}, seed {trace.header.get('seed', '?')})", fontsize=9)
    return fig


def _metres(symbol: str) -> float:
    from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION

    return LENGTH_UNITS[{s: u for u, s in UNIT_ABBREVIATION.items()}[symbol]]


def save_figure(fig, output: str) -> None:
    """Write ``fig`` to ``output`` (its suffix picks the format: .svg, .png,
    .pdf) and close it; an unwritable file is the user's error."""
    try:
        fig.savefig(output)
    except (OSError, ValueError) as e:
        raise LamaUserError(f"expected a writable .svg, .png or .pdf file, found {output}: {e}") from None
    finally:
        _pyplot().close(fig)


def write_forces_plot(trace: Trace, output: str) -> int:
    """Write the plot of ``trace`` to ``output`` (its suffix picks the format: .svg,
    .png, .pdf); the number of motion spans drawn."""
    fig = forces_figure(trace)
    save_figure(fig, output)
    return len(trace.motions)


__all__ = ["TERMINATION_COLOUR", "forces_figure", "save_figure", "write_forces_plot"]
