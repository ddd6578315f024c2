"""``lama plot PLAN --contacts``: each motion's predicted contacts (thesis V.2.2,
fig. 5.13), as the Feedback Planner computed them (lama.feedback).

One panel per motion whose contact history was computed, in program order.
Each potential contact is a bar over its displacement along the motion, from
its earliest to its latest (the motion's own axis: the program's length unit
for a translation, degrees for a turn), coloured by its class: desired
(green) or accidental (red), hatched where it is ambiguous, edged black where
it is unavoidable.  The generated ``(CONTACT? axis lo hi)`` tests of the
motion are shaded spans over the same axis, so the plot shows where they fall
against the contacts they tell apart.  A motion with nothing to meet says so.

The SVG keeps the numbers as data: bar ``k``, ``j`` is the group
``id="contact-K-J"`` and window ``i`` of motion ``k`` is ``id="window-K-I"``;
every panel draws two invisible marks at displacement 0 and at the motion's
length, ``id="scale-K-0"`` and ``id="scale-K-1"``, which map the panel's drawn
x back to displacements.  The same numbers come back from
:func:`contacts_data`.  matplotlib is the optional extra
``lama-assembly[plots]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from lama.llama import tree as T
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION
from lama.view.plot import _pyplot, save_figure

#: Bar colours by the contact's base class.
CLASS_COLOUR = {"desired": "#3a9d5d", "accidental": "#d8634f"}


@dataclass(frozen=True)
class Bar:
    """One potential contact of a motion, in the plot's units."""

    moving: str
    world: str
    classes: tuple[str, ...]
    earliest: float
    latest: float


@dataclass(frozen=True)
class MotionPanel:
    """One motion: its step path, kind, length and contacts, and the windows of
    its generated CONTACT? tests (the plot's units)."""

    at: str
    kind: str
    length: float
    unit: str
    bars: tuple[Bar, ...]
    windows: tuple[tuple[float, float], ...]


def contacts_data(compiled) -> tuple[MotionPanel, ...]:
    """The panels of a compiled plan (:class:`lama.feedback.compile.Compiled`)."""
    unit = compiled.unit
    k = 1.0 / LENGTH_UNITS[unit]
    windows = _windows(compiled)
    panels = []
    for step in compiled.steps:
        for at, history in step.instance.histories:
            turn = history.motion.kind != "TRANSLATION"
            scale = (180.0 / math.pi) if turn else k
            bars = tuple(Bar(f"{c.moving} {c.moving_piece}", f"{c.world} {c.world_piece}", tuple(sorted(c.classes)),
                             c.earliest * scale, c.latest * scale) for c in history.contacts)
            # The windows are in the program's numbers: lengths in its unit, angles in radians.
            wscale = (180.0 / math.pi) if turn else 1.0
            panels.append(MotionPanel(at, history.motion.kind, abs(history.motion.amount) * scale,
                                      "deg" if turn else UNIT_ABBREVIATION[unit], bars,
                                      tuple((lo * wscale, hi * wscale) for lo, hi in windows.get(at, ()))))
    return tuple(panels)


def _windows(compiled) -> dict[str, list[tuple[float, float]]]:
    """Each strategy step's CONTACT? windows, from the generated statements (each
    statement's address in the program, with its origin)."""
    out: dict[str, list[tuple[float, float]]] = {}
    program = compiled.generated.program
    for address, origin in compiled.generated.origins:
        at = " ".join(origin.strategy_step)
        for c in _contacts(_node_at(program, address)):
            if isinstance(c.low, T.Num) and isinstance(c.high, T.Num):
                lo, hi = sorted((float(c.low.value), float(c.high.value)))
                out.setdefault(at, []).append((lo, hi))
    return out


def _node_at(program: T.Program, address: tuple[int, ...]):
    """The statement at ``address``: a top-level form, or a statement of a DEFUN's body."""
    node = program.forms[address[0]]
    for i in address[1:]:
        node = node.body[i]
    return node


def _contacts(node):
    """The CONTACT? tests inside ``node``."""
    if isinstance(node, T.Contact):
        yield node
        return
    for name in getattr(node, "__dataclass_fields__", {}):
        value = getattr(node, name)
        for child in (value if isinstance(value, tuple) else (value,)):
            if hasattr(child, "__dataclass_fields__"):
                yield from _contacts(child)


def contacts_figure(panels: tuple[MotionPanel, ...], title: str = ""):
    plt = _pyplot()
    from matplotlib.patches import Patch

    n = max(len(panels), 1)
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.1 + 1.2 * n), squeeze=False)
    for k, (ax, p) in enumerate(zip(axes[:, 0], panels)):
        ax.set_xlim(-0.05 * p.length, p.length * 1.05 if p.length > 0 else 1.0)
        ax.set_ylim(-0.8, max(len(p.bars), 1) - 0.2)
        ax.set_yticks(range(len(p.bars)))
        ax.set_yticklabels([b.world for b in p.bars], fontsize=7)
        ax.set_title(f"{p.at}: {p.kind.lower()} {p.length:.4g} {p.unit}", fontsize=8, loc="left")
        ax.tick_params(axis="x", labelsize=7)
        for mark, x in enumerate((0.0, p.length)):
            ax.plot([x, x], [-0.8, -0.7], alpha=0.0, gid=f"scale-{k}-{mark}")
        for i, (lo, hi) in enumerate(p.windows):
            ax.axvspan(lo, hi, color="#9bb7e0", alpha=0.35, gid=f"window-{k}-{i}")
        for j, b in enumerate(p.bars):
            base = "desired" if "desired" in b.classes else "accidental"
            ax.barh(j, max(b.latest - b.earliest, p.length * 1e-3), left=b.earliest, height=0.5,
                    color=CLASS_COLOUR[base], hatch="//" if "ambiguous" in b.classes else None,
                    edgecolor="black" if "unavoidable" in b.classes else CLASS_COLOUR[base],
                    linewidth=1.5 if "unavoidable" in b.classes else 0.5, gid=f"contact-{k}-{j}")
        if not p.bars:
            ax.text(0.5, 0.5, "no contact possible", transform=ax.transAxes, ha="center", va="center", fontsize=8)
    axes[-1, 0].set_xlabel("displacement along the motion", fontsize=8)
    handles = [Patch(color=CLASS_COLOUR["desired"], label="desired"),
               Patch(color=CLASS_COLOUR["accidental"], label="accidental"),
               Patch(facecolor="white", edgecolor="black", hatch="//", label="ambiguous"),
               Patch(facecolor="white", edgecolor="black", linewidth=1.5, label="unavoidable"),
               Patch(color="#9bb7e0", alpha=0.35, label="CONTACT? window")]
    fig.legend(handles=handles, loc="upper right", fontsize=7, ncol=5)
    if title:
        fig.suptitle(title, fontsize=9, x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    return fig


def write_contacts_plot(compiled, output: str) -> tuple[MotionPanel, ...]:
    """Write the contact-history plot of ``compiled`` to ``output`` (.svg, .png,
    .pdf); the panels drawn."""
    panels = contacts_data(compiled)
    fig = contacts_figure(panels, f"{compiled.plan}: predicted contacts per motion")
    save_figure(fig, output)
    return panels


__all__ = ["Bar", "CLASS_COLOUR", "MotionPanel", "contacts_data", "contacts_figure", "write_contacts_plot"]
