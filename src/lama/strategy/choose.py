"""Choosing a strategy for a plan step by its PRE-REQS (thesis V.1.3, V.5.1, I.3).

:func:`applicable` says whether a strategy can carry out a step in a world:
the step's operands bind the strategy's arguments in order (the peg, then the
holes; or the object), each must have a TYPE the argument admits, and every
PRE-REQ must hold, evaluated on the world's geometry (:func:`measure`,
:func:`holds`).  It answers ``(bool, reasons)``, a reason per test, in the
cell's unit.  :func:`choose` takes the step's STRATEGY: when it names one, else
the first applicable strategy that carries out the step's operator, in the
order of the plan's strategies (a user's first, then the library's:
docs/plans.md).

The measures, for a peg and a hole (their true solids, at their nominal poses):

- the hole's *mouth*: the end face of the hole (a CYL-HOLE's TOP or BOTTOM, a
  RECT-HOLE's faces) just beyond which there is no material of its part,
  the one facing the peg when there are several; the hole's axis is the
  mouth's normal;
- CLEARANCE: the narrowest gap between the hole's cross-section (its mouth:
  a disc, a rectangle) and the peg's, centred on one axis -- a cylinder's
  disc, the best of a cuboid's three sections (turned the better way about
  the axis): a radial clearance;
- LATERAL-ERROR: the largest offset of the peg's axis from the hole's the cell
  allows -- the hand's ACCURACY, plus, for the peg's part and the hole's,
  sqrt(2) times its UNCERTAINTY POSITION (per table axis) and its ANGLE and
  TILT times the distance from its origin to the far rim of the mouth (or of
  the peg's leading end): a bound, not an estimate;
- RADIUS: a disc's radius, else the smaller half-width of the section;
- WIDTH: the smallest extent of a part's bounds in its own frame.

HORIZONTAL holds when the mouth's normal lies within
:data:`lama.tolerances.HORIZONTAL_AXIS_EPS` of the table's plane: the Little
Robot tilts only about its vertical R axis (IV.5), which tilts a peg against
a horizontal hole and not against a vertical one.  SURFACE-AROUND probes the
hole's part for material a little under the mouth's plane on two rings
around the rim (:data:`~lama.tolerances.SURFACE_PROBE_DEPTH`,
:data:`~lama.tolerances.SURFACE_PROBE_POINTS`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from lama.constraints.relations import Ref
from lama.errors import LamaModelError, LamaPlanningError
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame
from lama.geometry.primitives import Cuboid, Cylinder
from lama.spatial.world import World
from lama.strategy.expand import Expansion, expand, roles
from lama.strategy.plan import PlanStep
from lama.strategy.tree import (
    HOLE_TYPES, Always, Arith, Compare, ContactTest, Logic, Measure, Parameter, Predicate, Quantity, Reading,
    Strategy, Test, Var,
)
from lama.tolerances import HORIZONTAL_AXIS_EPS, LENGTH_EPS, SURFACE_PROBE_DEPTH, SURFACE_PROBE_POINTS
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION

#: Directions about a hole's axis the rims and the surface around it are measured in.
_CLEARANCE_DIRECTIONS = 64


@dataclass(frozen=True)
class Solid:
    """One primitive of the cell, in the world: a peg's or a hole's."""

    ref: Ref
    part: str
    primitive: Cuboid | Cylinder
    frame: Frame  # the primitive's frame in the world
    part_pose: Frame

    @property
    def centre(self) -> np.ndarray:
        return self.frame.translation

    def support(self, d: np.ndarray) -> float:
        """The true solid's extent along the unit direction ``d`` from its centre."""
        local = self.frame.rotation.T @ d
        p = self.primitive
        if isinstance(p, Cylinder):
            c = abs(local[2])
            return p.radius * math.sqrt(max(0.0, 1.0 - c * c)) + p.length / 2.0 * c
        return float(np.abs(local) @ p.half)


@dataclass(frozen=True)
class Mouth:
    """A hole's entry face in the world: its centre and outward normal (the
    hole's axis, pointing out of the hole), and its cross-section: a disc's
    ``radius``, or a rectangle's ``half`` widths."""

    centre: np.ndarray
    normal: np.ndarray
    radius: float = 0.0
    half: tuple[float, float] = (0.0, 0.0)


#: A cross-section across an axis: ("round", (r, r)) or ("rect", (h1, h2)).
Section = tuple[str, tuple[float, float]]


def hole_section(m: Mouth) -> Section:
    return ("round", (m.radius, m.radius)) if m.radius > 0 else ("rect", (float(m.half[0]), float(m.half[1])))


def peg_sections(s: Solid) -> list[Section]:
    """The cross-sections a peg may present to a hole: a cylinder's disc; each
    of a cuboid's three (it may be turned to go in any way)."""
    p = s.primitive
    if isinstance(p, Cylinder):
        return [("round", (p.radius, p.radius))]
    hx, hy, hz = (float(v) for v in p.half)
    return [("rect", (hy, hz)), ("rect", (hx, hz)), ("rect", (hx, hy))]


def fit(peg: Section, hole: Section) -> float:
    """The narrowest gap between a peg's cross-section and a hole's, the two
    centred (and a cuboid turned to the better of its two ways about the axis)."""
    (pk, (p1, p2)), (hk, (h1, h2)) = peg, hole
    if hk == "round":
        return h1 - (p1 if pk == "round" else math.hypot(p1, p2))
    if pk == "round":
        return min(h1, h2) - p1
    return max(min(h1 - p1, h2 - p2), min(h1 - p2, h2 - p1))


def solid(world: World, ref: Ref) -> Solid:
    """The primitive a step's operand names: the object it names, or the root
    object of the part (or nested part) it names."""
    try:
        r, pose = world.resolve(ref.path)
    except LamaModelError as e:
        raise e.located(ref.span) from None
    obj = r.obj
    if obj is None:
        container = r.subpart if r.subpart is not None else r.part
        obj = r.part.object(container.root)
    return Solid(ref, r.part.name, obj.primitive, pose @ obj.frame, pose)


def operand_types(world: World, ref: Ref) -> tuple[str, ...]:
    """The strategy TYPEs an operand has: its primitive's type, and PART for a
    solid (lama.strategy.tree.TYPES)."""
    s = solid(world, ref)
    name = s.primitive.type_name
    return (name,) if name in HOLE_TYPES else (name, "PART")


def in_material(world: World, part: str, points: np.ndarray) -> np.ndarray:
    """Which of ``points`` (table frame, metres) lie in the material of the
    part ``part`` at its pose in ``world`` (its exact convex pieces, within
    :data:`lama.tolerances.LENGTH_EPS`)."""
    placed = world.placed(part)
    local = placed.pose.inverse().apply(points)
    inside = np.zeros(len(local), dtype=bool)
    for piece in decompose(placed.part).pieces:
        inside |= piece.polyhedron.contains(local, LENGTH_EPS)
    return inside


def mouth(world: World, hole: Solid, toward: np.ndarray | None = None) -> Mouth:
    """The hole's open end facing ``toward`` (a point; default: the first open)."""
    names = ("TOP", "BOTTOM") if isinstance(hole.primitive, Cylinder) else ("TOP", "BOTTOM", "LEFT", "RIGHT", "FRONT", "BACK")
    faces = []
    for n in names:
        f = hole.primitive.feature(n).transformed(hole.frame)
        beyond = f.center + f.normal * SURFACE_PROBE_DEPTH
        faces.append((f, not bool(in_material(world, hole.part, beyond[None, :])[0])))
    open_faces = [f for f, is_open in faces if is_open] or [f for f, _ in faces]
    if toward is None or len(open_faces) == 1:
        f = open_faces[0]
    else:
        f = max(open_faces, key=lambda f: float(np.dot(f.normal, toward - f.center)))
    return Mouth(np.asarray(f.center, dtype=float), np.asarray(f.normal, dtype=float), float(f.radius),
                 (float(f.half_extent[0]), float(f.half_extent[1])))


def _lateral(axis: np.ndarray) -> list[np.ndarray]:
    up = np.array([0.0, 0.0, 1.0])
    u = np.cross(up, axis)
    if np.linalg.norm(u) < 1e-9:
        u = np.array([1.0, 0.0, 0.0])
    u = u / np.linalg.norm(u)
    v = np.cross(axis, u)
    return [math.cos(t) * u + math.sin(t) * v for t in np.linspace(0.0, 2 * math.pi, _CLEARANCE_DIRECTIONS, endpoint=False)]


class Measures:
    """The measures of one binding of a strategy's arguments (the module notes):
    ``binding`` maps each argument to the path it names, ``roles`` names the
    peg's and the hole's argument (:func:`lama.strategy.expand.roles`)."""

    def __init__(self, world: World, binding: Mapping[str, Ref], roles: tuple[str | None, str | None]):
        self.world = world
        self.binding = binding
        self.peg_name, self.hole_name = roles
        self.solids = {k: solid(world, r) for k, r in binding.items()}
        self._mouth: Mouth | None = None

    def mouth_of(self, hole: str) -> Mouth:
        toward = self.solids[self.peg_name].centre if self.peg_name in self.solids else None
        return mouth(self.world, self.solids[hole], toward)

    def axis(self) -> np.ndarray | None:
        if self.hole_name in self.solids:
            return self.mouth_of(self.hole_name).normal
        return None

    def best_section(self, peg: str) -> Section:
        """The peg's cross-section that fits the step's hole best (or its first)."""
        sections = peg_sections(self.solids[peg])
        if self.hole_name not in self.solids:
            return sections[0]
        h = hole_section(self.mouth_of(self.hole_name))
        return max(sections, key=lambda sec: fit(sec, h))

    def radius(self, arg: str) -> float:
        s = self.solids[arg]
        if s.primitive.negative:
            kind, (a, b) = hole_section(self.mouth_of(arg))
        else:
            kind, (a, b) = self.best_section(arg)
        return min(a, b)

    def clearance(self, peg: str, hole: str) -> float:
        h = hole_section(self.mouth_of(hole))
        return max(fit(sec, h) for sec in peg_sections(self.solids[peg]))

    def lateral_error(self, peg: str, hole: str) -> float:
        w = self.world
        m = self.mouth_of(hole)
        p, h = self.solids[peg], self.solids[hole]
        err = w.manipulator.accuracy
        tip = p.centre - m.normal * p.support(-m.normal)  # the peg's end facing the hole
        for s, point, rim in ((h, m.centre, max(h.support(d) for d in _lateral(m.normal))),
                              (p, tip, max(p.support(d) for d in _lateral(m.normal)))):
            u = w.placed(s.part).uncertainty
            lever = float(np.linalg.norm(point - s.part_pose.translation)) + rim
            err += math.sqrt(2.0) * u.position + (u.angle + 2.0 * u.tilt) * lever
        return err

    def width(self, arg: str) -> float:
        placed = self.world.placed(self.solids[arg].part)
        b = placed.part.bounds()
        return float(min(b[1] - b[0]))


def measures(world: World, binding: Mapping[str, Ref], roles: tuple[str | None, str | None] | None = None) -> Measures:
    """The measures (CLEARANCE, LATERAL-ERROR, RADIUS, WIDTH, the mouth) of the
    strategy arguments ``binding`` names in ``world``; ``roles``: the peg's and
    the hole's argument (default: the binding's first two, in order)."""
    if roles is None:
        names = list(binding)
        roles = (names[0] if names else None, names[1] if len(names) > 1 else None)
    return Measures(world, binding, roles)


#: The former private name of :class:`Measures` (tests/strategy import it).
_Context = Measures


def _text(value: float, dim: str, unit: str) -> str:
    if dim == "length":
        return f"{value / LENGTH_UNITS[unit]:.6g} {UNIT_ABBREVIATION[unit]}"
    if dim == "angle":
        return f"{value:.6g} rad"
    return f"{value:.6g}"


def measure(expr, ctx: Measures, unit: str) -> tuple[float, str, str]:
    """(SI value, dimension, how it reads) of a PRE-REQ's value."""
    if isinstance(expr, Quantity):
        return expr.value, expr.dimension, _text(expr.value, expr.dimension, unit)
    if isinstance(expr, Measure):
        n, a = expr.name, expr.args
        if n == "CLEARANCE":
            v = ctx.clearance(*a)
        elif n == "LATERAL-ERROR":
            v = ctx.lateral_error(*a)
        elif n == "RADIUS":
            v = ctx.radius(a[0])
        elif n == "WIDTH":
            v = ctx.width(a[0])
        elif n == "MAX-OPENING":
            v = ctx.world.manipulator.max_opening
        elif n == "VISE-OPENING":
            if ctx.world.vise is None:
                raise _Unmet("the cell has no VISE")
            v = ctx.world.vise.max_opening
        elif n == "ACCURACY":
            v = ctx.world.manipulator.accuracy
        else:  # defensive: expansion admits only MEASURES
            raise LamaModelError(f"expected a measure, found {n}", expr.span)
        label = n if not a else f"({n} {' '.join(a)})"
        return v, "length", f"{label} = {_text(v, 'length', unit)}"
    if isinstance(expr, Arith):
        vals = [measure(x, ctx, unit) for x in expr.args]
        nums = [v for v, _, _ in vals]
        dim = next((d for _, d, _ in vals if d != "number"), "number")
        if expr.op == "+":
            v = sum(nums)
        elif expr.op == "-":
            v = -nums[0] if len(nums) == 1 else nums[0] - sum(nums[1:])
        elif expr.op == "*":
            v = math.prod(nums)
        else:
            v = nums[0] / nums[1] if nums[1] != 0 else math.inf
        return v, dim, _text(v, dim, unit)
    if isinstance(expr, (Parameter, Var, Reading)):
        raise LamaModelError(
            f"expected a PRE-REQ to compare measures of the cell and numbers, found {expr.name}, which is known only "
            "when the strategy runs",
            expr.span,
        )
    raise LamaModelError(f"expected a value, found {expr!r}", getattr(expr, "span", None))  # defensive


class _Unmet(Exception):
    """A PRE-REQ that cannot hold in this cell (no VISE, ...)."""


_OPS = {"<": lambda a, b: a < b, ">": lambda a, b: a > b, "<=": lambda a, b: a <= b, ">=": lambda a, b: a >= b,
        "=": lambda a, b: abs(a - b) <= LENGTH_EPS}


def holds(test: Test, ctx: Measures, unit: str) -> tuple[bool, str]:
    """Whether a PRE-REQ holds for one binding, and why."""
    try:
        return _holds(test, ctx, unit)
    except _Unmet as e:
        return False, str(e)


def _holds(test: Test, ctx: Measures, unit: str) -> tuple[bool, str]:
    if isinstance(test, Compare):
        a, _, ta = measure(test.left, ctx, unit)
        b, _, tb = measure(test.right, ctx, unit)
        ok = bool(_OPS[test.op](a, b))
        return ok, f"{ta} {test.op} {tb}: {'holds' if ok else 'fails'}"
    if isinstance(test, Logic):
        parts = [_holds(t, ctx, unit) for t in test.args]
        if test.op == "AND":
            ok = all(p for p, _ in parts)
        elif test.op == "OR":
            ok = any(p for p, _ in parts)
        else:
            ok = not parts[0][0]
        return ok, f"({test.op} " + "; ".join(r for _, r in parts) + ")"
    if isinstance(test, Predicate):
        hole = test.args[0]
        axis = ctx.mouth_of(hole).normal
        ref = ctx.binding[hole]
        if test.name in ("HORIZONTAL", "VERTICAL"):
            tilt = math.asin(min(1.0, abs(float(axis[2]))))  # out of the table's plane
            if test.name == "HORIZONTAL":
                ok = tilt <= HORIZONTAL_AXIS_EPS
                why = "a tilt about the vertical R axis tilts the peg against it" if ok else \
                    "the Little Robot tilts only about its vertical R axis, which turns the peg about this hole's own axis"
            else:
                ok = math.pi / 2 - tilt <= HORIZONTAL_AXIS_EPS
                why = "along the table's z" if ok else "not along the table's z"
            return ok, f"the axis of {ref} is {math.degrees(tilt):.3g} deg out of the table's plane: " \
                       f"{'' if ok else 'not '}{test.name.lower()} ({why})"
        d, _, td = measure(test.amount, ctx, unit)
        ok, gap = _surface_around(ctx, hole, d)
        return ok, (f"material all round the mouth of {ref} out to {td} beyond its rim" if ok else
                    f"no material under the mouth's plane of {ref} {gap}, within {td} of its rim: "
                    "no surface to slide on (a probing search must be used, V.5.1)")
    if isinstance(test, (ContactTest, Always)):  # defensive: expansion admits no such PRE-REQ
        raise LamaModelError("expected a PRE-REQ, found a test of a motion's end", test.span)
    raise LamaModelError(f"expected a PRE-REQ, found {test!r}", getattr(test, "span", None))


def _surface_around(ctx: Measures, hole: str, d: float) -> tuple[bool, str]:
    m = ctx.mouth_of(hole)
    h = ctx.solids[hole]
    pts, dirs = [], []
    for u in _lateral(m.normal)[:: max(1, _CLEARANCE_DIRECTIONS // SURFACE_PROBE_POINTS)]:
        # The bore as the solids have it: a CYL-HOLE's circumscribed n-gon (LANGUAGE.md 3).
        rim = h.primitive.polygon_radius if isinstance(h.primitive, Cylinder) else h.support(u)
        for rho in (rim + d / 2.0, rim + d):
            pts.append(m.centre - m.normal * SURFACE_PROBE_DEPTH + u * rho)
            dirs.append(u)
    inside = in_material(ctx.world, h.part, np.array(pts))
    if inside.all():
        return True, ""
    miss = int(np.argmin(inside))
    return False, f"at {np.round(pts[miss], 6).tolist()} m"


def binding(strategy: Strategy, step: PlanStep) -> dict[str, tuple[Ref, ...]] | None:
    """The step's operands bound to the strategy's arguments in order (None
    when their numbers differ)."""
    ops = step.operands()
    if len(ops) != len(strategy.params):
        return None
    return dict(zip(strategy.params, ops))


def applicable(strategy: Strategy | Expansion, step: PlanStep, world: World, library: Mapping[str, Strategy] | None = None,
               unit: str = "INCH") -> tuple[bool, tuple[str, ...]]:
    """Whether ``strategy`` can carry out ``step`` in ``world``, and why: its
    arguments bound to the step's operands, their TYPEs, and its PRE-REQS (its
    callees' included: give an :class:`Expansion`, or the ``library`` to expand
    it against), for every hole when a PUSH-INTO names several."""
    x = strategy if isinstance(strategy, Expansion) else expand(strategy, {**(library or {}), strategy.name: strategy})
    s = x.strategy
    bound = binding(s, step)
    if bound is None:
        return False, (f"{s.name} takes {len(s.params)} argument{'s' if len(s.params) != 1 else ''} "
                       f"({' '.join(s.params)}); {step.operator} gives {len(step.operands())}",)
    reasons: list[str] = []
    ok = True
    for param, refs in bound.items():
        admits = s.type_of(param)
        for r in refs:
            mine = operand_types(world, r)
            if "PART" in admits and "PART" in mine:
                continue
            if not any(t in admits for t in mine):
                ok = False
                reasons.append(f"{param} is {r}, a {mine[0]}; {s.name} takes {' or '.join(admits)}")
    if not ok:
        return False, tuple(reasons)
    rs = roles(s)
    params = list(bound)
    for combo in itertools.product(*(bound[p] for p in params)):
        ctx = Measures(world, dict(zip(params, combo)), rs)
        for t in x.prereqs:
            good, why = holds(t, ctx, unit)
            ok = ok and good
            reasons.append(why)
    return ok, tuple(reasons)


class NoStrategy(LamaPlanningError):
    """No strategy carries out a plan step: ``considered`` is each candidate's
    name with its reasons (the evidence)."""

    def __init__(self, message: str, step: PlanStep, considered: tuple[tuple[str, tuple[str, ...]], ...]):
        super().__init__(message)
        self.step = step
        self.span = step.span
        self.considered = considered


@dataclass(frozen=True)
class Choice:
    """The strategy chosen for a step, expanded, whether its PRE-REQS hold
    (``applies``; a strategy the step names is used even when they do not), and
    every candidate considered with its reasons."""

    expansion: Expansion
    applies: bool
    named: bool
    considered: tuple[tuple[str, bool, tuple[str, ...]], ...]


def choose(step: PlanStep, world: World, strategies: Mapping[str, Strategy], unit: str = "INCH") -> Choice:
    """The step's strategy: the one its STRATEGY: names, else the first of
    ``strategies`` (in order) that carries out its operator and applies."""
    if step.strategy is not None:
        s = strategies[step.strategy]
        x = expand(s, strategies)
        ok, why = applicable(x, step, world, unit=unit)
        return Choice(x, ok, True, ((s.name, ok, why),))
    considered = []
    for s in strategies.values():
        if step.operator not in s.operators:
            continue
        x = expand(s, strategies)
        ok, why = applicable(x, step, world, unit=unit)
        considered.append((s.name, ok, why))
        if ok:
            return Choice(x, True, False, tuple(considered))
    evidence = tuple((n, w) for n, _, w in considered)
    lines = "; ".join(f"{n}: {', '.join(w)}" for n, w in evidence) or "no strategy carries out " + step.operator
    raise NoStrategy(f"expected a strategy whose PRE-REQS hold for {step.name}, found none: {lines}", step, evidence)
