"""Building the world from the cell: poses given, poses found (thesis III.3.2).

:func:`build_world` places the fixtures, then every part placed by pose, then
solves each ``(PLACE part SUCH-THAT relation... (NEAR x y))`` in the order
written, against everything placed before it, and finally rejects any initial
state in which two solids overlap (naming both and the overlap).

Solving a placement (FINDSPACE, thesis III.3.2, with orientations as appendix 2
proposes):

1. The *support* relation is the AGAINST that puts a face or the curved side of
   the part on an upward face of something already placed (the table, an
   obstacle's top).  It fixes the part's orientation up to a rotation theta
   about the vertical, and its height.
2. For each theta in :data:`ORIENTATION_STEPS` samples of a turn, the part's
   footprint there is an aligned box; the obstacles are the convex pieces of
   every other solid that reach into the part's height band, as aligned boxes;
   order relations (LEFT-OF, ..., WEAK-...) narrow the region.  FINDSPACE
   (:func:`lama.spatial.findspace.free_positions`) gives the legal positions.
3. The answer is the legal pose nearest to NEAR (the support face's centre when
   NEAR is absent); the relations are then checked on it exactly, and the pose
   is checked free of collision with the exact intersection test.

Failure carries its evidence: :class:`NoPlacement` names the support, the
region and the obstacles that filled it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from lama.constraints.evaluate import evaluate, relation_text
from lama.constraints.relations import ORDER_RELATIONS, WEAK_RELATIONS, Ref, Relation
from lama.errors import LamaModelError, LamaPlanningError
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame, rot_z, rotation_between
from lama.geometry.parts import Part, resolve
from lama.geometry.primitives import CurvedSide, Face
from lama.constraints.cellspec import CellSpec, PlaceSpec
from lama.constraints.start_state import check_start_state
from lama.spatial.boxes import Box, Interval
from lama.spatial.findspace_rotated import convex_hull_2d, nearest_free_point
from lama.spatial.intersection import IntersectionIndex, Solid
from lama.spatial.world import Placed, World
from lama.tolerances import DIRECTION_EPS, OVERLAP_EPS, ROUNDING_LENGTH
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION

#: Orientations about the vertical tried for a part placed by SUCH-THAT.
ORIENTATION_STEPS = 72


class NoPlacement(LamaPlanningError):
    """No legal pose: ``evidence`` says which support, region and obstacles."""

    def __init__(self, message: str, part: str, support: str, region, obstacles: tuple[str, ...], span=None):
        super().__init__(message)
        self.part = part
        self.support = support
        self.region = region
        self.obstacles = obstacles
        self.span = span


class InitialCollision(LamaModelError):
    """Two solids of the initial cell overlap: ``pairs`` lists (a, b, depth, box)."""

    def __init__(self, message: str, span=None, pairs=()):
        super().__init__(message, span)
        self.pairs = tuple(pairs)


@dataclass(frozen=True)
class Support:
    """How a part rests: its orientation before theta, height of its origin, the face under it."""

    base_rotation: np.ndarray
    height: float
    face: Face
    owner: str
    relation: Relation


def _support(world: World, spec: PlaceSpec) -> Support:
    for rel in spec.such_that:
        if rel.kind != "AGAINST":
            continue
        a, b = rel.args
        if not (isinstance(a, Ref) and isinstance(b, Ref)):
            continue
        mine, theirs = (a, b) if a.path[0] == spec.part else (b, a) if b.path[0] == spec.part else (None, None)
        if mine is None:
            continue
        try:
            face = world.world_feature(theirs.path)
        except LamaModelError as e:
            raise e.located(theirs.span) from None
        if not isinstance(face, Face) or face.normal[2] < 1.0 - DIRECTION_EPS:
            continue
        part = world.parts[spec.part].part
        try:
            local = resolve(part, mine.path[1:])
        except LamaModelError as e:
            raise e.located(mine.span) from None
        feat = local.feature
        top = float(face.center[2])
        if isinstance(feat, Face):
            rot = rotation_between(feat.normal, (0.0, 0.0, -1.0))
            height = top - float((rot @ feat.center)[2])
        elif isinstance(feat, CurvedSide):
            rot = rotation_between(feat.axis, (1.0, 0.0, 0.0))
            height = top + feat.radius - float((rot @ feat.frame.translation)[2])
        else:
            raise LamaModelError(f"expected a face or SIDE of {spec.part} to rest on {theirs}, found {mine}", mine.span)
        return Support(rot, height, face, theirs.path[0], rel)
    raise LamaModelError(
        f"expected an AGAINST relation that puts a face or the SIDE of {spec.part} on an upward face "
        "(such as [TABLE TOP]) among its SUCH-THAT relations",
        spec.span,
    )


def _region(support: Support) -> Box:
    f = support.face
    if f.radius > 0:
        hu = hv = f.radius / math.sqrt(2.0)
    else:
        # The face's extent along the world axes (the face frame's z is up).
        r = f.frame.rotation
        hu = abs(r[0, 0]) * f.half_extent[0] + abs(r[0, 1]) * f.half_extent[1]
        hv = abs(r[1, 0]) * f.half_extent[0] + abs(r[1, 1]) * f.half_extent[1]
    c = f.center
    return Box((Interval(c[0] - hu, c[0] + hu), Interval(c[1] - hv, c[1] + hv)))


def _order_limits(spec: PlaceSpec, world: World, region: Box, lo: np.ndarray, hi: np.ndarray) -> Box:
    """Bounds on the part's origin from its order relations (III.4 (10)-(11));
    ``lo``/``hi`` are the part's extents about its origin at this orientation."""
    big = 1e3
    xs = [-big, big]
    ys = [-big, big]
    lims = [xs, ys]
    for rel in spec.such_that:
        if rel.kind not in ORDER_RELATIONS and rel.kind not in WEAK_RELATIONS:
            continue
        a, b = rel.args
        axis, sense = ORDER_RELATIONS.get(rel.kind) or WEAK_RELATIONS[rel.kind]
        if axis > 1:
            continue
        strong = rel.kind in ORDER_RELATIONS
        if a.path[0] == spec.part and b.path[0] != spec.part:
            other = world.placed(b.path[0])
            ob = other.part.bounds(other.pose)
            if sense < 0:  # my max (strong) or my min (weak) <= their min
                bound = ob[0][axis] - (hi[axis] if strong else lo[axis])
                lims[axis][1] = min(lims[axis][1], bound)
            else:
                bound = ob[1][axis] - (lo[axis] if strong else hi[axis])
                lims[axis][0] = max(lims[axis][0], bound)
        elif b.path[0] == spec.part and a.path[0] != spec.part:
            other = world.placed(a.path[0])
            ob = other.part.bounds(other.pose)
            if sense < 0:  # their max (strong) / min (weak) <= my min
                bound = (ob[1][axis] if strong else ob[0][axis]) - lo[axis]
                lims[axis][0] = max(lims[axis][0], bound)
            else:
                bound = (ob[0][axis] if strong else ob[1][axis]) - hi[axis]
                lims[axis][1] = min(lims[axis][1], bound)
    if xs[0] > xs[1] or ys[0] > ys[1]:
        return None
    return Box((Interval(xs[0], xs[1]), Interval(ys[0], ys[1])))


def solve_placement(world: World, spec: PlaceSpec) -> tuple[Frame, dict]:
    """The legal pose of ``spec.part`` nearest to NEAR, and a report of the search."""
    support = _support(world, spec)
    part = world.parts[spec.part].part
    pieces = decompose(part).pieces
    region = _region(support)
    near = np.array(spec.near if spec.near is not None else support.face.center[:2], dtype=float)
    others = []
    for name, placed in world.placed_all().items():
        if name == spec.part:
            continue
        for piece in decompose(placed.part).pieces:
            v = placed.pose.apply(piece.polyhedron.vertices)
            others.append((name, v[:, 2].min(), v[:, 2].max(), convex_hull_2d(v[:, :2])))
    best = None
    blocking: set[str] = set()
    tried = 0
    for k in range(ORIENTATION_STEPS):
        theta = 2.0 * math.pi * k / ORIENTATION_STEPS
        rot = rot_z(theta) @ support.base_rotation
        frame = Frame(rot, (0.0, 0.0, support.height))
        pts = np.vstack([frame.apply(p.polyhedron.vertices) for p in pieces])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        footprint = convex_hull_2d(pts[:, :2])
        band = [(n, fp) for n, zlo, zhi, fp in others if zhi > lo[2] + OVERLAP_EPS and zlo < hi[2] - OVERLAP_EPS]
        narrowed = _order_limits(spec, world, region, lo, hi)
        if narrowed is None:
            continue
        tried += 1
        fit = nearest_free_point(region, [fp for _, fp in band], footprint, near,
                                 limit=best[0] if best else np.inf, bounds=narrowed)
        if fit is None:
            blocking.update(n for n, _ in band)
            continue
        if best is None or fit.distance < best[0] - ROUNDING_LENGTH:
            best = (fit.distance, theta, fit.point, frame)
        if best[0] == 0.0:
            break  # NEAR itself is legal: nothing can be nearer
    if best is None:
        raise NoPlacement(
            f"no room for {spec.part} on {support.owner}: every orientation tried is blocked"
            + (f" by {', '.join(sorted(blocking))}" if blocking else ""),
            spec.part, support.owner, region, tuple(sorted(blocking)), spec.span,
        )
    dist, theta, point, frame = best
    pose = Frame(frame.rotation, (point[0], point[1], support.height))
    report = {"theta_rad": theta, "distance_to_near_m": dist, "orientations_tried": tried,
              "support": support.owner}
    return pose, report


def build_world(cell: CellSpec, parts: dict[str, Part]) -> tuple[World, dict]:
    """The world of the cell, placements solved; raises on collisions or no room."""
    fixtures = {"TABLE": Placed(cell.table.part(), Frame.identity())}
    if cell.vise is not None:
        fixtures["VISE"] = Placed(cell.vise.part(), Frame.identity())
    for ob in cell.obstacles:
        fixtures[ob.name] = Placed(ob.part, ob.pose)
    placed: dict[str, Placed] = {}
    pending = []
    for spec in cell.places:
        if spec.pose is not None:
            placed[spec.part] = Placed(parts[spec.part], spec.pose, spec.uncertainty, spec.holder)
        else:
            pending.append(spec)
    world = World(cell.manipulator, cell.table, cell.vise, fixtures, placed)
    reports = {}
    for spec in pending:
        # The part is present (at a provisional pose) so its features resolve.
        world = replace(world, parts={**world.parts, spec.part: Placed(parts[spec.part], Frame.identity(), spec.uncertainty)})
        try:
            pose, report = solve_placement(world, spec)
        except NoPlacement:
            raise
        world = world.moved(spec.part, pose)
        for rel in spec.such_that:
            verdict = evaluate(rel, world)
            if not verdict.holds:
                raise NoPlacement(
                    f"the pose found for {spec.part} does not satisfy {relation_text(rel, cell.unit)}: "
                    f"{verdict.render(cell.unit)}",
                    spec.part, report["support"], None, (), spec.span,
                )
        reports[spec.part] = report
    _check_collisions(world, cell)
    check_start_state(world, cell)
    return world, reports


def _check_collisions(world: World, cell: CellSpec) -> None:
    solids = [Solid.from_part(p.part, p.pose, name=n) for n, p in world.placed_all().items()]
    index = IntersectionIndex(solids)
    hits = index.collisions()
    if not hits:
        return
    spans = {s.part: s.span for s in cell.places}
    spans.update({o.name: o.span for o in cell.obstacles})
    first = hits[0]
    a, b = first.solid_a, first.solid_b
    k = 1.0 / LENGTH_UNITS[cell.unit]
    u = UNIT_ABBREVIATION[cell.unit]
    lo, hi = np.asarray(first.box.lo) * k, np.asarray(first.box.hi) * k
    size = hi - lo
    raise InitialCollision(
        f"expected the cell's solids not to overlap, found {a} ({first.label_a}) and {b} ({first.label_b}) "
        f"overlapping by {first.depth * k:.4g} {u}, in a box of {size[0]:.4g} x {size[1]:.4g} x {size[2]:.4g} {u} "
        f"at ({' '.join(f'{x:.4g}' for x in (lo + hi) / 2)}) {u}",
        spans.get(b) or spans.get(a),
        pairs=tuple((h.solid_a, h.solid_b, h.depth, (tuple(h.box.lo), tuple(h.box.hi))) for h in hits),
    )
