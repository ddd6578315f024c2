"""The cell's start state checked against the manipulator and the vise.

A cell states its start twice: by the PLACEs (HELD-BY HAND, CLAMPED-BY VISE) and
by the MANIPULATOR's START and the VISE's OPENING.  The two must agree, else a
backend would carry a part from afar or clamp air (LANGUAGE.md 3, "The start
state"; docs/language.md, "The cell").  :func:`check_start_state` runs after
every placement is solved and raises a positioned
:class:`~lama.errors.LamaModelError` at the part's PLACE naming the numbers, in
the cell's unit.

The Little Robot has "only two sets of parallel fingers available, one set is
the hand, the other the vise" (thesis I.1), and the two are checked alike:

- *between them*: the held (clamped) part lies within the space between the
  fingers (jaws) at the start, to within the manipulator's ACCURACY;
- *the opening matches the part*: the part's width across the fingers (jaws),
  measured on the part where the pads face it (its convex pieces clipped to the
  pads' extent along the other two axes, a cylinder within
  :data:`lama.tolerances.START_WIDTH_SAGITTA` of true, so a rod held by its thin shaft is
  measured there, not at its big end), equals START's G (the VISE's OPENING)
  to within the ACCURACY: wider, the pads would stand inside the part;
  narrower, they would not touch it;
- *centred*: both sets close symmetrically about their axis (docs/semantics.md,
  "The grip", "The vise"), so the part's middle across them lies on that axis
  to within the ACCURACY.

The tolerance is the MANIPULATOR's ACCURACY, a number of the cell rather than a
constant of :mod:`lama.tolerances`: it is how far the manipulator may stand from
where it is told (thesis I.1), the same bound the position check above already
uses, and the error every trial draws for the hand (:mod:`lama.sim.start`); a
start that disagrees with the part by less is one the manipulator could be in.
The RESOLUTION (the smallest step) would refuse starts that the hand's own
error makes indistinguishable.  The vise's VG is one of the manipulator's axes
(thesis appendix 1), so the same bound holds for the jaws.

These checks run before the cell's overlap check
(:func:`lama.constraints.placement.build_world`): a part wider than the jaws'
OPENING, or pushed against one jaw, overlaps the vise, and is refused here by
the number that is wrong (the OPENING, or the part off the vise's centre), as a
part too wide for the hand's G is, rather than as an overlap.  A part that is
not between the jaws at all is refused as such, wherever it is: the distance
reported is from the space between the jaws (fingers) to the part's bounding
box, nearest point to nearest point.
"""

from __future__ import annotations

import math

import numpy as np

from lama.constraints.cellspec import CellSpec, PlaceSpec
from lama.errors import LamaModelError
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame, rot_z
from lama.spatial import coal_adapter
from lama.spatial.intersection import Solid
from lama.spatial.world import World
from lama.tolerances import CYLINDER_SAGITTA, OVERLAP_EPS, PIECE_VOLUME_EPS, START_WIDTH_SAGITTA
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION


def check_start_state(world: World, cell: CellSpec) -> None:
    """Refuse a start in which a held part is not between the fingers, or does
    not fit the grip START gives them; a clamped part is not between the jaws,
    or does not fit their OPENING; or the hand at START could lie inside a solid."""
    _check_held(world, cell)
    _check_clamped(world, cell)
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
    within the manipulator's ACCURACY: else the hand would carry it from afar;
    and the fingers' opening G fits the held parts (module docstring)."""
    specs = [s for s in cell.places if _holder(world, s) == "HAND"]
    if not specs:
        return
    lo, hi = world.start_grip_region()
    k, u = _unit(cell)
    for spec in specs:
        placed = world.parts[spec.part]
        plo, phi = (np.asarray(b, dtype=float) for b in placed.part.bounds(placed.pose))
        gap = np.maximum(np.maximum(lo - phi, plo - hi), 0.0)
        far = float(np.linalg.norm(gap))
        if far > world.manipulator.accuracy:
            raise LamaModelError(
                f"expected {spec.part}, HELD-BY HAND, between the fingers of the hand at its START "
                f"(the space between them: {_span_text(lo, hi, k, u)}), found {spec.part}'s bounding box "
                f"({_span_text(plo, phi, k, u)}) {far * k:.4g} {u} from that space, nearest point to nearest point",
                spec.span,
            )
    frame, g = world.start_hand()
    _fx, fy, fz = world.manipulator.finger
    # The squeeze axis is the hand's x; the pads span y in +-fy/2 and z from the
    # fingertips (the hand's origin) up the fingers' length.
    given = any(a == "G" for a, _ in world.manipulator.start)
    _check_fit(world, cell, specs, frame, (-fy / 2.0, fy / 2.0), (0.0, fz), g,
               "HELD-BY HAND", "fingers' pads",
               "the grip opening G at the MANIPULATOR's START" + ("" if given else " (none given: fully open)"),
               "the hand's axis between the fingers")


def _check_clamped(world: World, cell: CellSpec) -> None:
    """Every part the cell puts in the vise (CLAMPED-BY VISE) lies between its
    jaws, to within the manipulator's ACCURACY, and the jaws' OPENING fits the
    clamped parts (module docstring).  The jaws close along the table's y about
    the vise's grip frame (:class:`lama.spatial.world.Vise`)."""
    specs = [s for s in cell.places if _holder(world, s) == "VISE"]
    v = world.vise
    if not specs or v is None or "VISE" not in world.fixtures:
        return
    # The vise's frame with its x along the jaws' squeeze (the table's y): the
    # grip frame, placed by the VISE fixture's pose, turned a quarter about z.
    frame = world.fixtures["VISE"].pose @ v.grip_frame() @ Frame(rot_z(math.pi / 2.0), (0.0, 0.0, 0.0))
    g = v.gap
    half_l, half_h = v.jaw_length / 2.0, v.jaw_height / 2.0
    corners = np.array([[sx * g / 2.0, sy * half_l, sz * half_h] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    pts = frame.apply(corners)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    k, u = _unit(cell)
    for spec in specs:
        placed = world.parts[spec.part]
        plo, phi = (np.asarray(b, dtype=float) for b in placed.part.bounds(placed.pose))
        far = float(np.linalg.norm(np.maximum(np.maximum(lo - phi, plo - hi), 0.0)))
        if far > world.manipulator.accuracy:
            raise LamaModelError(
                f"expected {spec.part}, CLAMPED-BY VISE, between the jaws of the vise "
                f"(the space between them: {_span_text(lo, hi, k, u)}), found {spec.part}'s bounding box "
                f"({_span_text(plo, phi, k, u)}) {far * k:.4g} {u} from that space, nearest point to nearest point",
                spec.span,
            )
    _check_fit(world, cell, specs, frame, (-half_l, half_l), (-half_h, half_h), g,
               "CLAMPED-BY VISE", "jaws", "the VISE's OPENING" + ("" if v.opening is not None else " (none given: its MAX-OPENING)"),
               "the vise's centre between the jaws")


def _holder(world: World, spec: PlaceSpec) -> str | None:
    placed = world.parts.get(spec.part)
    return None if placed is None else placed.holder


def _span_text(lo, hi, k: float, u: str) -> str:
    """A box as "x a to b, y c to d, z e to f u" in the cell's unit."""
    return ", ".join(f"{n} {a * k:.4g} to {b * k:.4g}" for n, a, b in zip("xyz", lo, hi)) + f" {u}"


def _unit(cell: CellSpec) -> tuple[float, str]:
    """(metres to the cell's unit, the unit's abbreviation)."""
    return 1.0 / LENGTH_UNITS[cell.unit], UNIT_ABBREVIATION[cell.unit]


def extent_across(world: World, names, frame: Frame, y: tuple[float, float],
                  z: tuple[float, float], sagitta: float = CYLINDER_SAGITTA) -> tuple[float, float] | None:
    """The extent ``(lo, hi)`` along ``frame``'s x axis (metres) of the parts
    ``names`` where they lie within ``y`` and ``z`` of ``frame`` (the pads'
    extent: a pair of pads squeezing along x sees only this of them); None when
    no part of them lies there.  Measured on the parts' convex pieces
    (:func:`lama.geometry.decompose.decompose`, a positive cylinder's outer
    surface within ``sagitta`` inside the true one), holes taken out: by default
    the pieces that collision checks and the physical model use."""
    inverse = frame.inverse()
    lo, hi = math.inf, -math.inf
    for name in names:
        placed = world.parts[name]
        local = inverse @ placed.pose
        for pc in decompose(placed.part, sagitta=sagitta).pieces:
            poly = pc.polyhedron.transformed(local)
            for normal, offset in (((0.0, 1.0, 0.0), y[1]), ((0.0, -1.0, 0.0), -y[0]),
                                   ((0.0, 0.0, 1.0), z[1]), ((0.0, 0.0, -1.0), -z[0])):
                poly = poly.clip(normal, offset, check_sliver=False)
                if poly.is_empty:
                    break
            if poly.is_empty or poly.volume() <= PIECE_VOLUME_EPS:  # touching the pads' extent is not between them
                continue
            xs = poly.vertices[:, 0]
            lo, hi = min(lo, float(xs.min())), max(hi, float(xs.max()))
    return None if lo > hi else (lo, hi)


def _check_fit(world: World, cell: CellSpec, specs, frame: Frame, y, z, opening: float,
               how: str, pads: str, opening_name: str, axis_name: str) -> None:
    """The parts of ``specs``, together, fill the opening between a pair of pads
    squeezing along ``frame``'s x (inner faces at +-``opening``/2, the pads
    within ``y`` and ``z``): their width across the pads is the opening, and
    their middle on the frame's axis, each within the manipulator's ACCURACY."""
    acc = world.manipulator.accuracy
    k, u = _unit(cell)
    first = specs[0]
    for spec in specs:
        if extent_across(world, (spec.part,), frame, y, z, START_WIDTH_SAGITTA) is None:
            raise LamaModelError(
                f"expected {spec.part}, {how}, between the {pads}, found no part of it between them "
                f"(it lies beside them, within the ACCURACY {acc * k:.4g} {u})",
                spec.span,
            )
    names = tuple(s.part for s in specs)
    lo, hi = extent_across(world, names, frame, y, z, START_WIDTH_SAGITTA)
    width, middle = hi - lo, (lo + hi) / 2.0
    what = names[0] if len(names) == 1 else "the parts " + ", ".join(names) + " together"
    if abs(width - opening) > acc:
        raise LamaModelError(
            f"expected {opening_name} to match the width of {what} across the {pads}, "
            f"{width * k:.4g} {u} (within the ACCURACY {acc * k:.4g} {u}), found {opening * k:.4g} {u}",
            first.span,
        )
    if abs(middle) > acc:
        raise LamaModelError(
            f"expected {what}, {how}, centred on {axis_name} (within the ACCURACY {acc * k:.4g} {u}), "
            f"found its middle {abs(middle) * k:.4g} {u} off it",
            first.span,
        )
