"""The cell's start state checked against the manipulator and the vise.

A cell states its start twice: by the PLACEs (HELD-BY HAND, CLAMPED-BY VISE) and
by the MANIPULATOR's START and the VISE's OPENING.  The two must agree, else a
backend would carry a part from afar or clamp air (LANGUAGE.md 3, "The start
state").  :func:`check_start_state` runs after every placement is solved and
raises a positioned :class:`~lama.errors.LamaModelError` naming the numbers.
"""

from __future__ import annotations

import math

import numpy as np

from lama.constraints.cellspec import CellSpec
from lama.errors import LamaModelError
from lama.spatial import coal_adapter
from lama.spatial.intersection import Solid
from lama.spatial.world import World
from lama.tolerances import OVERLAP_EPS
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION


def check_start_state(world: World, cell: CellSpec) -> None:
    """Refuse a start in which a held part is not between the fingers, or the
    hand at START could lie inside a solid."""
    _check_held(world, cell)
    _check_hand_clear(world, cell)


def _check_hand_clear(world: World, cell: CellSpec) -> None:
    """The hand at its START is clear of the cell by its ACCURACY: a trial draws
    the hand's positioning error anywhere within +-ACCURACY along X, Y and Z
    (:mod:`lama.sim.start`), and no draw may start it inside a solid.  A
    translation ``t`` of the hand closes the signed distance ``d`` of two convex
    pieces by ``t . n`` (``n`` coal's unit separating direction), at most
    ACCURACY times ``|n|_1`` within the cube.  Parts the hand carries are its own.
    Only a START the cell declares is checked: a cell without one may be for
    planning alone (each backend refuses to start its default hand in a solid)."""
    m = world.manipulator
    if not m.start:
        return
    frame, g = world.start_hand()
    hand = Solid.from_part(m.hand(g), frame, name="HAND")
    carried = set(world.carried_by("HAND"))
    signed = coal_adapter.SignedDistance()
    reach = m.accuracy * math.sqrt(3.0)
    for name, placed in world.placed_all().items():
        if name in carried:
            continue
        other = Solid.from_part(placed.part, placed.pose, name=name)
        for hp in hand.pieces:
            for op in other.pieces:
                if np.any(hp.lo - op.hi > reach) or np.any(op.lo - hp.hi > reach):
                    continue
                d = signed(hp.geometry, hp.transform, op.geometry, op.transform)
                n = signed.normal()
                norm = float(np.linalg.norm(n))
                closing = m.accuracy * float(np.abs(n).sum()) / norm if norm > 0 else reach
                if d - closing < -OVERLAP_EPS:
                    k = 1.0 / LENGTH_UNITS[cell.unit]
                    u = UNIT_ABBREVIATION[cell.unit]
                    where = f"{-d * k:.4g} {u} into" if d < 0 else f"{d * k:.4g} {u} from"
                    raise LamaModelError(
                        f"expected the hand at its START clear of the cell by its ACCURACY "
                        f"({m.accuracy * k:.4g} {u} along each axis), found its {hp.label} {where} {name}",
                        cell.span,
                    )


def _check_held(world: World, cell: CellSpec) -> None:
    """Every part the cell puts in the hand (HELD-BY HAND) lies between the
    fingers at the MANIPULATOR's START (:meth:`World.start_grip_region`), to
    within the manipulator's ACCURACY: else the hand would carry it from afar."""
    lo, hi = world.start_grip_region()
    k = 1.0 / LENGTH_UNITS[cell.unit]
    u = UNIT_ABBREVIATION[cell.unit]
    for spec in cell.places:
        placed = world.parts.get(spec.part)
        if placed is None or placed.holder != "HAND":
            continue
        plo, phi = (np.asarray(b, dtype=float) for b in placed.part.bounds(placed.pose))
        gap = np.maximum(np.maximum(lo - phi, plo - hi), 0.0)
        far = float(np.linalg.norm(gap))
        if far > world.manipulator.accuracy:
            centre = (lo + hi) / 2.0 * k
            raise LamaModelError(
                f"expected {spec.part}, HELD-BY HAND, between the fingers of the hand at its START "
                f"(around {' '.join(f'{v:.4g}' for v in centre)} {u}), found it {far * k:.4g} {u} from them",
                spec.span,
            )
