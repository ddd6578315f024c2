"""Relations compiled to ranges of legal poses (thesis III.2.3-III.2.5, III.5).

The thesis turns each constraint into a *partial AT array* -- the orientation
rows and displacement entries the constraint fixes -- completed arbitrarily into
a base coordinate system, plus min-max ranges of the parameters it leaves free:
rectangular areas on constraint planes, intervals on lines, boxes in volumes,
and angle ranges about the constraint plane's normal.  A :class:`PoseRange` is
exactly that:

    pose = base @ T(p) @ Rz(theta) @ local,   p in positions, theta in angles

``base`` is the completed frame (its z axis the constraint plane's normal or the
constraint line's direction), ``local`` the fixed part of the orientation (for
AGAINST: the object turned so its face points down the base's z, with the face
centre -- the *feature point* -- at the moving frame's origin), ``positions`` a
3-D :class:`~lama.spatial.boxes.BoxSet` of the feature point in base coordinates
(a pinned coordinate is a zero-width interval) and ``angles`` an
:class:`~lama.spatial.boxes.IntervalSet` of theta in [0, 2 pi).  ``free`` marks
a range whose orientation is unconstrained (the order relations).

Every range is *sound*: each pose in it satisfies the relation (tested against
:func:`lama.constraints.evaluate.evaluate`).  Where the exact set is not a box
the range is an inner approximation, and says so:

- AGAINST's OVERLAPS requirement (III.2.4) is met by keeping the feature point
  on the base face (its rectangle, or the square inscribed in a disc);
- FITS-IN's lateral clearance disc is replaced by its inscribed square;
- the order relations bound the object's origin by its bounding radius, which
  holds for every orientation.

Combining (III.5): AND intersects -- the orientation sets first (free rotations
about parallel axes intersect as shifted angle sets; about different axes they
meet in at most one orientation, which both must contain), then the positions,
carried into one base.  When the two bases are axis-aligned (the thesis's
perpendicular constraint planes) the positions intersect as box sets; when they
are not -- a cylinder against two faces that are not perpendicular, which
III.2.3 could not do -- the two constraint planes meet in a line and the result
is a range on that line.  OR is a union (a :class:`RangeSet`); NOT complements
the positions of a volume range within :data:`UNIVERSE`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lama.constraints.relations import ORDER_RELATIONS, WEAK_RELATIONS, Direction, Ref, Relation
from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_x, rot_y, rot_z
from lama.geometry.parts import resolve
from lama.geometry.primitives import CurvedSide, Cylinder, Face
from lama.spatial.boxes import Box, BoxSet, Interval, IntervalSet
from lama.spatial.world import World
from lama.tolerances import (
    DEGENERATE_EPS,
    DIRECTION_EPS,
    DIVISION_FLOOR,
    INTERVAL_EPS,
    LENGTH_EPS,
    RELATION_ANGLE_EPS,
    RELATION_LENGTH_EPS,
    ROUNDING_ANGLE,
    ROUNDING_LENGTH,
)

TWO_PI = 2.0 * math.pi
#: Half size (metres) of the box standing for "anywhere" in a free coordinate.
UNIVERSE_HALF = 100.0
UNIVERSE = Box.from_bounds([-UNIVERSE_HALF] * 3, [UNIVERSE_HALF] * 3)
_FLIP = rot_x(math.pi)  # z -> -z, y -> -y
ALL_ANGLES = IntervalSet.of(Interval(0.0, TWO_PI))


@dataclass(frozen=True)
class PoseRange:
    """Legal poses of ``obj``: ``base @ T(p) @ Rz(theta) @ local`` (module docstring)."""

    obj: str
    base: Frame
    local: Frame
    positions: BoxSet
    angles: IntervalSet
    free: bool = False  # orientation unconstrained (order relations)
    tilt: float = 0.0  # ALMOST: the moving z may tilt this far from the base z
    relation: str = ""
    spin: bool = False  # a cylinder's free spin psi about the moving x (its axis)

    @property
    def is_empty(self) -> bool:
        return self.positions.is_empty or (not self.free and self.angles.is_empty)

    def pose(self, p, theta: float, psi: float = 0.0) -> Frame:
        """The object's pose for feature point ``p`` (base coordinates), ``theta``
        and, for a spin range, the spin ``psi`` about the cylinder's axis."""
        rot = rot_z(theta) @ rot_x(psi) if self.spin else rot_z(theta)
        return self.base @ Frame(rot, p, check=False) @ self.local

    def parameters(self, pose: Frame) -> tuple[np.ndarray, float, float]:
        """(p, theta, tilt) of ``pose`` in this range's coordinates.

        ``tilt`` is how far the pose is from the range's orientations: the angle
        of the moving z off the base z, or for a spin range of the axis (moving
        x) off the base plane."""
        m = self.base.inverse() @ pose @ self.local.inverse()
        r = m.rotation
        if self.spin:
            tilt = abs(math.asin(max(-1.0, min(1.0, float(r[2, 0])))))
            theta = math.atan2(r[1, 0], r[0, 0]) % TWO_PI
        else:
            tilt = math.acos(max(-1.0, min(1.0, float(r[2, 2]))))
            theta = math.atan2(r[1, 0] - r[0, 1], r[0, 0] + r[1, 1]) % TWO_PI
        return m.translation, theta, tilt

    def contains(self, pose: Frame, length_tol: float = RELATION_LENGTH_EPS, angle_tol: float = RELATION_ANGLE_EPS) -> bool:
        if self.is_empty:
            return False
        if self.free:
            p = (self.base.inverse() @ pose @ self.local.inverse()).translation
            return _near_set(self.positions, p, length_tol)
        p, theta, tilt = self.parameters(pose)
        if tilt > self.tilt + angle_tol:
            return False
        if not any(_angle_in(iv, theta, angle_tol) for iv in self.angles):
            return False
        return _near_set(self.positions, p, length_tol)

    def sample(self, rng: np.random.Generator, bound: float = UNIVERSE_HALF) -> Frame:
        """A pose drawn from the range (uniform over its boxes' volumes, then
        angles), its base coordinates kept within ``bound`` of the base origin."""
        clip = BoxSet.from_box(Box.from_bounds([-bound] * 3, [bound] * 3))
        boxes = [b for b in self.positions.intersection(clip).boxes]
        if not boxes:
            raise LamaModelError(f"the range has no pose within {bound} m of its base")
        weights = np.array([max(float(np.prod(np.maximum(b.widths, INTERVAL_EPS))), DIVISION_FLOOR) for b in boxes])
        b = boxes[rng.choice(len(boxes), p=weights / weights.sum())]
        p = b.lo + rng.random(3) * (b.hi - b.lo)
        if self.free:
            rot = _random_rotation(rng)
            return self.base @ Frame(rot, p, check=False) @ self.local
        ivs = list(self.angles)
        iv = ivs[rng.integers(len(ivs))]
        theta = iv.lo + rng.random() * (iv.hi - iv.lo)
        return self.pose(p, theta, rng.random() * TWO_PI)


@dataclass(frozen=True)
class RangeSet:
    """A union of pose ranges (OR); the empty set is ``RangeSet(())``."""

    ranges: tuple[PoseRange, ...]

    @property
    def is_empty(self) -> bool:
        return all(r.is_empty for r in self.ranges)

    def contains(self, pose: Frame) -> bool:
        return any(r.contains(pose) for r in self.ranges)

    def union(self, other: "RangeSet") -> "RangeSet":
        return RangeSet(self.ranges + other.ranges)

    def intersection(self, other: "RangeSet") -> "RangeSet":
        out = []
        for a in self.ranges:
            for b in other.ranges:
                c = intersect(a, b)
                if not c.is_empty:
                    out.append(c)
        return RangeSet(tuple(out))

    def sample(self, rng: np.random.Generator, bound: float = UNIVERSE_HALF) -> Frame:
        live = [r for r in self.ranges if not r.is_empty]
        if not live:
            raise LamaModelError("the range is empty: there is no pose to draw")
        return live[rng.integers(len(live))].sample(rng, bound)


# --- compiling relations ---------------------------------------------------------------


def compile_relation(relation: Relation, world: World, obj: str) -> RangeSet:
    """The legal poses of the part ``obj`` under ``relation``, others where they are."""
    kind = relation.kind
    if kind == "AND":
        result = compile_relation(relation.args[0], world, obj)
        for a in relation.args[1:]:
            result = result.intersection(compile_relation(a, world, obj))
        return result
    if kind == "OR":
        out = RangeSet(())
        for a in relation.args:
            out = out.union(compile_relation(a, world, obj))
        return out
    if kind == "NOT":
        return _negated(relation.args[0], world, obj, relation)
    if kind == "ALMOST":
        inner = compile_relation(relation.args[0], world, obj)
        return RangeSet(tuple(_almost(r, relation) for r in inner.ranges))
    if kind == "PARTLY":
        return _fits_in(relation.args[0], world, obj, partly=True, fraction=relation.value, text=str(relation))
    if kind == "FITS-IN":
        return _fits_in(relation, world, obj, partly=False, fraction=None, text=str(relation))
    if kind in ORDER_RELATIONS or kind in WEAK_RELATIONS:
        return RangeSet((_order(relation, world, obj),))
    if kind == "BETWEEN":
        return RangeSet((_between(relation, world, obj),))
    if kind in ("AGAINST", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED", "FACING+", "FACING-", "OVERLAPS"):
        return RangeSet((_planar(relation, world, obj),))
    raise LamaModelError(
        f"{kind} does not compile to a range of poses (it depends on the solids' shapes or on motion); "
        "check it on a state with lama query instead",
        relation.span,
    )


def _mine_theirs(relation: Relation, obj: str) -> tuple[Ref, Ref | Direction]:
    a, b = relation.args[0], relation.args[1]
    if isinstance(a, Ref) and a.path[0] == obj:
        return a, b
    if isinstance(b, Ref) and b.path[0] == obj:
        if relation.kind not in ("AGAINST", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED", "FACING+", "FACING-"):
            raise LamaModelError(f"expected {obj} as the first argument of {relation.kind}", b.span)
        return b, a
    raise LamaModelError(f"expected {relation} to involve {obj}", relation.span)


def _local_feature(world: World, ref: Ref):
    placed = world.placed(ref.path[0])
    try:
        return resolve(placed.part, tuple(ref.path[1:]))
    except LamaModelError as e:
        raise e.located(ref.span) from None


def _world_feature(world: World, ref: Ref | Direction):
    if isinstance(ref, Direction):
        return Face(ref.name, Frame(rot_x(math.pi) if ref.name == "DOWN" else None, (0.0, 0.0, 0.0), check=False))
    try:
        return world.world_feature(ref.path)
    except LamaModelError as e:
        raise e.located(ref.span) from None


def _face_region(face: Face) -> Box:
    if face.radius > 0:
        h = face.radius / math.sqrt(2.0)
        return Box.from_bounds([-h, -h, 0.0], [h, h, 0.0])
    hu, hv = face.half_extent
    return Box.from_bounds([-hu, -hv, 0.0], [hu, hv, 0.0])


def _plane(z: float = 0.0) -> BoxSet:
    return BoxSet.from_box(Box.from_bounds([-UNIVERSE_HALF, -UNIVERSE_HALF, z], [UNIVERSE_HALF, UNIVERSE_HALF, z]))


def _planar(relation: Relation, world: World, obj: str) -> PoseRange:
    kind = relation.kind
    mine_ref, theirs_ref = _mine_theirs(relation, obj)
    mine = _local_feature(world, mine_ref).feature
    theirs = _world_feature(world, theirs_ref)
    if mine is None or theirs is None:
        raise LamaModelError(f"expected features (faces or SIDEs) in {relation}, found whole objects", relation.span)
    text = str(relation)
    if isinstance(theirs, CurvedSide):
        raise LamaModelError(f"{relation}: a range relative to a curved side is not supported; put the face first", relation.span)
    base = Frame(theirs.frame.rotation, theirs.frame.translation, check=False)
    if isinstance(mine, CurvedSide):
        if kind != "AGAINST":
            raise LamaModelError(f"expected a face in {relation}, found {mine_ref}, a curved side", mine_ref.span)
        # Moving frame: origin on the axis, x along it; the cylinder frame is M @ Ry(pi/2).
        local = Frame(rot_y(math.pi / 2), None, check=False) @ mine.frame.inverse()
        region = _face_region(theirs)
        positions = BoxSet.from_box(Box.from_bounds([*region.lo[:2], mine.radius], [*region.hi[:2], mine.radius]))
        return PoseRange(obj, base, local, positions, ALL_ANGLES, relation=text, spin=True)
    if not isinstance(mine, Face):
        raise LamaModelError(f"expected a face in {relation}, found {mine_ref}", mine_ref.span)
    opposed = kind in ("AGAINST", "ALIGNED-", "ALIGNED&CENTERED", "FACING-")
    # The moving frame is my face's frame, flipped when my normal must oppose theirs.
    face_frame = Frame(mine.frame.rotation @ (_FLIP if opposed else np.eye(3)), mine.frame.translation, check=False)
    local = face_frame.inverse()
    if kind in ("FACING+", "FACING-"):
        positions = BoxSet.from_box(UNIVERSE)
    elif kind == "OVERLAPS":
        region = _face_region(theirs)
        positions = BoxSet.from_box(Box.from_bounds([*region.lo[:2], -UNIVERSE_HALF], [*region.hi[:2], UNIVERSE_HALF]))
        return PoseRange(obj, base, local, positions, IntervalSet(), free=True, relation=text)
    elif kind == "AGAINST":
        positions = BoxSet.from_box(_face_region(theirs))
    elif kind == "ALIGNED&CENTERED":
        positions = BoxSet.from_box(Box.from_bounds([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]))
    else:
        positions = _plane(0.0)
    return PoseRange(obj, base, local, positions, ALL_ANGLES, relation=text)


def _fits_in(rel: Relation, world: World, obj: str, partly: bool, fraction: float | None, text: str) -> RangeSet:
    if rel.kind != "FITS-IN":
        raise LamaModelError(f"expected PARTLY to modify FITS-IN, found {rel.kind}", rel.span)
    peg_ref, hole_ref = rel.args
    if not isinstance(peg_ref, Ref) or peg_ref.path[0] != obj:
        raise LamaModelError(f"expected {obj} as the peg (first argument) of {rel}", rel.span)
    peg_res = _local_feature(world, peg_ref)
    peg_obj = peg_res.obj if peg_res.obj is not None else peg_res.part.object((peg_res.subpart or peg_res.part).root)
    hole_res, hole_pose = world.resolve(hole_ref.path)
    if not isinstance(peg_obj.primitive, Cylinder) or hole_res.obj is None or not isinstance(hole_res.obj.primitive, Cylinder) \
            or not hole_res.obj.primitive.negative:
        raise LamaModelError(f"expected a cylinder and a cylindrical hole in {rel}", rel.span)
    peg, hole = peg_obj.primitive, hole_res.obj.primitive
    clearance = hole.radius - peg.radius
    if clearance <= 0:
        return RangeSet(())
    c = clearance / math.sqrt(2.0)
    hp, hh = peg.length / 2.0, hole.length / 2.0
    full = min(peg.length, hole.length)
    if not partly:
        spans = [(-abs(hh - hp), abs(hh - hp))]
    else:
        # Axial overlap as a function of the peg centre's offset s from the hole's centre.
        inner = abs(hh - hp)
        outer = hh + hp
        if fraction is None:
            eps = RELATION_LENGTH_EPS * 2
            spans = [(inner + eps, outer - eps), (-outer + eps, -inner - eps)]
        else:
            s = outer - fraction * full
            spans = [(s, s), (-s, -s)]
    base = hole_pose @ hole_res.obj.frame
    out = []
    for flip in (False, True):  # the peg may point either way along the hole
        rot = np.eye(3) if not flip else rot_x(math.pi)
        local = Frame(rot, None, check=False) @ peg_obj.frame.inverse()
        boxes = [Box.from_bounds([-c, -c, lo], [c, c, hi]) for lo, hi in spans if lo <= hi]
        out.append(PoseRange(obj, base, local, BoxSet.of(boxes, dim=3), ALL_ANGLES, relation=text))
    return RangeSet(tuple(out))


def _bounding_radius(world: World, obj: str) -> float:
    part = world.placed(obj).part
    b = part.bounds()
    return float(np.linalg.norm(np.maximum(np.abs(b[0]), np.abs(b[1]))))


def _order(rel: Relation, world: World, obj: str, outer: bool = False) -> PoseRange:
    """An order relation as a box of the object's origin.

    ``outer=False``: every origin in the box satisfies the relation whatever the
    orientation (inner, sound).  ``outer=True``: every origin of a satisfying
    pose is in the box (outer), whose complement is then sound for NOT.
    """
    a, b = rel.args
    axis, sense = ORDER_RELATIONS.get(rel.kind) or WEAK_RELATIONS[rel.kind]
    rho = _bounding_radius(world, obj) * (-1.0 if outer else 1.0)
    lo = np.full(3, -UNIVERSE_HALF)
    hi = np.full(3, UNIVERSE_HALF)
    strong = rel.kind in ORDER_RELATIONS
    # My extent along the axis lies within rho of my origin, whatever the
    # orientation, so bounding the origin by rho beyond the other's extreme is
    # sound for the strong and the weak relation alike.
    if a.path[0] == obj:
        other = world.placed(b.path[0])
        ob = other.part.bounds(other.pose)
        if sense < 0:  # my max (strong) or my min (weak) <= their min
            hi[axis] = ob[0][axis] - rho
        else:  # my min (strong) or my max (weak) >= their max
            lo[axis] = ob[1][axis] + rho
    elif b.path[0] == obj:
        other = world.placed(a.path[0])
        ob = other.part.bounds(other.pose)
        if sense < 0:  # their max (strong) / min (weak) <= my min
            lo[axis] = (ob[1][axis] if strong else ob[0][axis]) + rho
        else:
            hi[axis] = (ob[0][axis] if strong else ob[1][axis]) - rho
    else:
        raise LamaModelError(f"expected {rel} to involve {obj}", rel.span)
    positions = BoxSet.from_box(Box.from_bounds(lo, hi)) if np.all(lo <= hi) else BoxSet.empty(3)
    return PoseRange(obj, Frame.identity(), Frame.identity(), positions, IntervalSet(), free=True, relation=str(rel))


def _between(rel: Relation, world: World, obj: str) -> PoseRange:
    p, a, b = rel.args
    if p.path[0] != obj:
        raise LamaModelError(f"expected {obj} as the first argument of BETWEEN", rel.span)
    pa = world.resolve(a.path)
    pb = world.resolve(b.path)
    ca = pa[0].in_world(pa[1]).translation
    cb = pb[0].in_world(pb[1]).translation
    ab = cb - ca
    length = float(np.linalg.norm(ab))
    if length < RELATION_LENGTH_EPS:
        raise LamaModelError(f"{rel}: the two end positions coincide", rel.span)
    x = ab / length
    helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    y = np.cross(helper, x)
    y /= np.linalg.norm(y)
    z = np.cross(x, y)
    base = Frame(np.column_stack([x, y, z]), ca)
    mine = _local_feature(world, p)
    local = mine.frame.inverse()
    positions = BoxSet.from_box(Box.from_bounds([0.0, -UNIVERSE_HALF, -UNIVERSE_HALF], [length, UNIVERSE_HALF, UNIVERSE_HALF]))
    return PoseRange(obj, base, local, positions, IntervalSet(), free=True, relation=str(rel))


def _almost(r: PoseRange, rel: Relation) -> PoseRange:
    inner = rel.args[0]
    tol = float(rel.value)
    if inner.kind in ("ALIGNED+", "ALIGNED-", "FACING+", "FACING-"):
        return PoseRange(r.obj, r.base, r.local, r.positions, r.angles, r.free, r.tilt + tol, str(rel))
    grown = BoxSet.of([Box.from_bounds(b.lo - [0, 0, tol], b.hi + [0, 0, tol]) for b in r.positions.boxes], dim=3)
    return PoseRange(r.obj, r.base, r.local, grown, r.angles, r.free, r.tilt, str(rel))


def _negated(inner: Relation, world: World, obj: str, rel: Relation) -> RangeSet:
    """NOT pushed down by De Morgan to order relations, whose outer ranges it
    complements within :data:`UNIVERSE` (the complement of an inner range would
    not be sound)."""
    kind = inner.kind
    if kind == "NOT":
        return compile_relation(inner.args[0], world, obj)
    if kind in ("AND", "OR"):
        flipped = Relation("OR" if kind == "AND" else "AND",
                           tuple(Relation("NOT", (a,), span=a.span) for a in inner.args), span=inner.span)
        return compile_relation(flipped, world, obj)
    if kind in ORDER_RELATIONS or kind in WEAK_RELATIONS:
        r = _order(inner, world, obj, outer=True)
        return RangeSet((PoseRange(r.obj, r.base, r.local, r.positions.complement(UNIVERSE), r.angles, True, 0.0, str(rel)),))
    raise LamaModelError(
        f"{rel}: NOT compiles to a range only over order relations (LEFT-OF ... WEAK-BEHIND) and their "
        "AND / OR; check it on a state with lama query",
        rel.span,
    )


# --- AND: intersecting two ranges --------------------------------------------------------


def intersect(a: PoseRange, b: PoseRange) -> PoseRange:
    """The poses in both ranges (see the module docstring for what is exact)."""
    if a.obj != b.obj:
        raise LamaModelError(f"expected ranges of one object, found {a.obj} and {b.obj}")
    text = f"(AND {a.relation} {b.relation})"
    if a.free and b.free:
        return _free_and_free(a, b, text)
    if a.free or b.free:
        fixed, free = (b, a) if a.free else (a, b)
        return _with_free(fixed, free, text)
    if a.spin or b.spin:
        return _spin_and(a, b, text)
    # Orientation: R_a Rz(theta) L_a = R_b Rz(phi) L_b.
    ra, la = a.base.rotation, a.local.rotation
    rb, lb = b.base.rotation, b.local.rotation
    u = la @ lb.T @ np.array([0.0, 0.0, 1.0])
    w = ra.T @ rb @ np.array([0.0, 0.0, 1.0])
    if abs(u[2] - 1.0) < DIRECTION_EPS and abs(w[2] - 1.0) < DIRECTION_EPS:
        # Parallel free axes: theta = phi + delta for a fixed delta.
        m = ra.T @ rb  # a rotation about z by d1
        d1 = math.atan2(m[1, 0], m[0, 0])
        n = lb @ la.T  # a rotation about z by d2
        d2 = math.atan2(n[1, 0], n[0, 0])
        delta = d1 + d2
        angles = a.angles.intersection(_shift(b.angles, delta))
        if angles.is_empty:
            return _empty(a, text)
        return _positions_and(a, b, angles, text)
    if abs(u[2] - w[2]) > DIRECTION_EPS:
        return _empty(a, text)
    # One orientation at most: Rz(theta) u = w.
    theta = (math.atan2(w[1], w[0]) - math.atan2(u[1], u[0])) % TWO_PI
    if not any(_angle_in(iv, theta, RELATION_ANGLE_EPS) for iv in a.angles):
        return _empty(a, text)
    pose = a.pose(np.zeros(3), theta)
    _, phi, tilt = b.parameters(pose)
    if tilt > DIRECTION_EPS or not any(_angle_in(iv, phi, RELATION_ANGLE_EPS) for iv in b.angles):
        return _empty(a, text)
    single = IntervalSet.of(Interval(theta, theta))
    return _positions_and(a, b, single, text)


def _spin_and(a: PoseRange, b: PoseRange, text: str) -> PoseRange:
    """AND of ranges where a cylinder may spin about its axis (side AGAINST face).

    Two spin ranges of one cylinder meet where its axis is parallel to both
    constraint planes: along their planes' common direction when the normals
    differ (either sense), in a band of theta when they are parallel.
    """
    if not (a.spin and b.spin):
        raise LamaModelError(f"{text}: combining a cylinder's side range with a fixed-orientation range "
                             "is not supported; check it on a state")
    if not a.local.is_close(b.local):
        raise LamaModelError(f"{text}: the two ranges constrain different cylinders of the part")
    na = a.base.axis(2)
    nb = b.base.axis(2)
    d = np.cross(na, nb)
    if np.linalg.norm(d) < DIRECTION_EPS:
        m = a.base.rotation.T @ b.base.rotation
        delta = math.atan2(m[1, 0], m[0, 0])
        angles = a.angles.intersection(_shift(b.angles, delta)).union(
            a.angles.intersection(_shift(b.angles, delta + math.pi)))
        if angles.is_empty:
            return _empty(a, text)
        return _positions_and(a, b, angles, text)
    d /= np.linalg.norm(d)
    best = None
    for sense in (1.0, -1.0):
        da = a.base.rotation.T @ (sense * d)
        theta = math.atan2(da[1], da[0]) % TWO_PI
        if not any(_angle_in(iv, theta, RELATION_ANGLE_EPS) for iv in a.angles):
            continue
        _, phi, tilt = b.parameters(a.pose(np.zeros(3), theta))
        if tilt > DIRECTION_EPS or not any(_angle_in(iv, phi, RELATION_ANGLE_EPS) for iv in b.angles):
            continue
        r = _positions_and(a, b, IntervalSet.of(Interval(theta, theta)), text)
        if not r.is_empty:
            best = r
            break
    return best if best is not None else _empty(a, text)


def _positions_and(a: PoseRange, b: PoseRange, angles: IntervalSet, text: str) -> PoseRange:
    """Intersect positions, the two feature points related through one orientation.

    For a pinned theta the map from a's feature point to b's is a fixed affine
    map.  For a band of theta the map turns with theta unless the two feature
    points lie on one line along the free axis; then the band is kept only when
    they do, else it is narrowed to its first orientation (sound, not complete).
    """
    ivs = list(angles)
    theta = ivs[0].lo
    pose0 = a.pose(np.zeros(3), theta)
    pb0, _, _ = b.parameters(pose0)
    banded = len(ivs) > 1 or ivs[0].width > 0
    if banded:
        pb1, _, _ = b.parameters(a.pose(np.zeros(3), theta + 0.5))
        if np.linalg.norm(pb1 - pb0) > LENGTH_EPS:
            angles = IntervalSet.of(Interval(theta, theta))
    # pb = pb0 + m pa, with m = Rb^T Ra.
    m = b.base.rotation.T @ a.base.rotation
    perm = np.round(m)
    if np.abs(m - perm).max() < DIRECTION_EPS:
        # Axis-aligned bases (perpendicular constraint planes): carry b's boxes exactly.
        boxes = []
        for box in b.positions.boxes:
            corners = (np.array([box.lo, box.hi]) - pb0) @ perm  # pa = m^T (pb - pb0)
            boxes.append(Box.from_bounds(corners.min(axis=0), corners.max(axis=0)))
        carried = BoxSet.of(boxes, dim=3)
        return PoseRange(a.obj, a.base, a.local, a.positions.intersection(carried), angles, False,
                         min(a.tilt, b.tilt), text, a.spin and b.spin)
    return _oblique(a, b, angles, pb0, m, text)


def _oblique(a: PoseRange, b: PoseRange, angles: IntervalSet, pb0: np.ndarray, m: np.ndarray, text: str) -> PoseRange:
    """Non-perpendicular constraint planes (beyond thesis III.2.3): both ranges pin
    their base z, so the feature point lies on the line where the planes meet."""
    pin_a = _pinned_z(a.positions)
    pin_b = _pinned_z(b.positions)
    if pin_a is None or pin_b is None:
        raise LamaModelError(f"{text}: combining ranges on oblique bases is supported for two constraint planes only")
    # Plane A: pa_z = za.  Plane B, in a's coordinates: (pb0 + m pa)_z = zb.
    na = np.array([0.0, 0.0, 1.0])
    nb = m[2]
    direction = np.cross(na, nb)
    if np.linalg.norm(direction) < DEGENERATE_EPS:
        return _empty(a, text)
    direction /= np.linalg.norm(direction)
    # A point on both planes: solve [na; nb; direction] x = [za, zb - pb0_z, 0].
    mat = np.vstack([na, nb, direction])
    point = np.linalg.solve(mat, [pin_a, pin_b - pb0[2], 0.0])
    # The line's parameter range inside each range's boxes.
    ta = _line_range(a.positions, point, direction)
    tb = _line_range(b.positions, pb0 + m @ point, m @ direction)
    t = ta.intersection(tb)
    if t.is_empty:
        return _empty(a, text)
    # New base: origin at `point`, x along the line, in a's base; z stays a's z
    # (the orientation is pinned by the two planes, so only theta matters).
    # New base: origin at `point`, x along the line, z still a's z: a rotation
    # about z by alpha, so the same poses have theta' = theta - alpha.
    x = direction
    z = na
    y = np.cross(z, x)
    rot = np.column_stack([x, y, z])
    alpha = math.atan2(x[1], x[0])
    base = a.base @ Frame(rot, point, check=False)
    boxes = [Box.from_bounds([iv.lo, 0.0, 0.0], [iv.hi, 0.0, 0.0]) for iv in t]
    return PoseRange(a.obj, base, a.local, BoxSet.of(boxes, dim=3), _shift(angles, -alpha), False, 0.0, text,
                     a.spin and b.spin)


def _pinned_z(positions: BoxSet) -> float | None:
    zs = {(round(b.lo[2], 12), round(b.hi[2], 12)) for b in positions.boxes}
    if len(zs) == 1:
        lo, hi = next(iter(zs))
        if abs(hi - lo) < INTERVAL_EPS:
            return lo
    return None


def _line_range(positions: BoxSet, point: np.ndarray, direction: np.ndarray) -> IntervalSet:
    out = []
    for box in positions.boxes:
        lo_t, hi_t = -math.inf, math.inf
        ok = True
        for k in range(3):
            d = direction[k]
            if abs(d) < DEGENERATE_EPS:
                if not (box.lo[k] - LENGTH_EPS <= point[k] <= box.hi[k] + LENGTH_EPS):
                    ok = False
                    break
                continue
            t1 = (box.lo[k] - point[k]) / d
            t2 = (box.hi[k] - point[k]) / d
            lo_t, hi_t = max(lo_t, min(t1, t2)), min(hi_t, max(t1, t2))
        if ok and lo_t <= hi_t + ROUNDING_LENGTH:
            out.append(Interval(lo_t, max(lo_t, hi_t)))
    return IntervalSet.of(*out) if out else IntervalSet()


def _free_and_free(a: PoseRange, b: PoseRange, text: str) -> PoseRange:
    """AND of two position-only ranges (orientation free).

    Each bounds one reference point of the object (its origin, or a feature
    point) in its own base.  b's boxes are carried into a's base (exactly, for
    axis-aligned bases) and, when the two reference points differ, shrunk by the
    distance between them: under any orientation a's point lies that close to
    b's, so a's point inside the shrunk box puts b's inside b's (sound).
    """
    m = a.base.rotation.T @ b.base.rotation
    perm = np.round(m)
    if np.abs(m - perm).max() > DIRECTION_EPS:
        raise LamaModelError(f"{text}: the two position ranges are in oblique frames; combine them on a state")
    offset = (a.base.inverse() @ b.base).translation
    gap = float(np.linalg.norm(a.local.inverse().translation - b.local.inverse().translation))
    boxes = []
    for box in b.positions.boxes:
        c = np.array([box.lo, box.hi]) @ perm.T + offset
        lo, hi = c.min(axis=0) + gap, c.max(axis=0) - gap
        if np.all(lo <= hi):
            boxes.append(Box.from_bounds(lo, hi))
    carried = BoxSet.of(boxes, dim=3) if boxes else BoxSet.empty(3)
    return PoseRange(a.obj, a.base, a.local, a.positions.intersection(carried), IntervalSet(), True, 0.0, text)


def _with_free(fixed: PoseRange, free: PoseRange, text: str) -> PoseRange:
    """A fixed-orientation range narrowed by a position-only range (on the object's origin)."""
    # free bounds the point `free.local^-1`-origin in free.base; with fixed's orientation
    # known per theta, that point moves with theta unless it is the feature point.
    theta_ivs = list(fixed.angles)
    theta = theta_ivs[0].lo if theta_ivs else 0.0
    pose0 = fixed.pose(np.zeros(3), theta)
    q0 = (free.base.inverse() @ pose0 @ free.local.inverse()).translation
    m = free.base.rotation.T @ fixed.base.rotation
    perm = np.round(m)
    if np.abs(m - perm).max() > DIRECTION_EPS:
        raise LamaModelError(f"{text}: a position range in a frame oblique to the constraint plane is not supported")
    # q = q0 + m p  =>  p = m^T (q - q0)
    boxes = []
    for box in free.positions.boxes:
        c = (np.array([box.lo, box.hi]) - q0) @ perm
        boxes.append(Box.from_bounds(c.min(axis=0), c.max(axis=0)))
    narrowed = fixed.positions.intersection(BoxSet.of(boxes, dim=3))
    # The origin's offset from the feature point turns with theta: keep theta where it
    # was evaluated unless the offset is on the axis.
    offset = (pose0 @ fixed.local.inverse()).inverse().apply(pose0.translation)
    angles = fixed.angles
    if np.linalg.norm(offset[:2]) > LENGTH_EPS:
        angles = IntervalSet.of(Interval(theta, theta))
    return PoseRange(fixed.obj, fixed.base, fixed.local, narrowed, angles, False, fixed.tilt, text)


def _empty(a: PoseRange, text: str) -> PoseRange:
    return PoseRange(a.obj, a.base, a.local, BoxSet.empty(3), IntervalSet(), a.free, 0.0, text)


# --- small helpers ----------------------------------------------------------------------


def _shift(angles: IntervalSet, delta: float) -> IntervalSet:
    """``angles + delta``, wrapped into [0, 2 pi]."""
    out = []
    for iv in angles:
        lo, hi = iv.lo + delta, iv.hi + delta
        if hi - lo >= TWO_PI - ROUNDING_ANGLE:
            return ALL_ANGLES
        k = math.floor(lo / TWO_PI)
        lo -= k * TWO_PI
        hi -= k * TWO_PI
        if hi <= TWO_PI + ROUNDING_ANGLE:
            out.append(Interval(lo, min(hi, TWO_PI)))
        else:
            out.append(Interval(lo, TWO_PI))
            out.append(Interval(0.0, hi - TWO_PI))
    return IntervalSet.of(*out)


def _angle_in(iv: Interval, theta: float, tol: float) -> bool:
    for t in (theta, theta + TWO_PI, theta - TWO_PI):
        if iv.lo - tol <= t <= iv.hi + tol:
            return True
    return False


def _near_set(s: BoxSet, p, tol: float) -> bool:
    return s.distance(np.asarray(p, dtype=float)) <= tol


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
