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
from dataclasses import dataclass, replace

import numpy as np

from lama.constraints.evaluate import (
    can_fit, extent, geom_of, hole_walls, hull_2d, motion_of, peg_reach, prism_length, prism_of,
)
from lama.constraints.relations import ORDER_RELATIONS, WEAK_RELATIONS, Direction, Ref, Relation
from lama.errors import LamaModelError
from lama.geometry.frame import Frame, rot_x, rot_y, rot_z
from lama.geometry.parts import resolve
from lama.geometry.primitives import Center, CurvedSide, Cylinder, Face
from lama.spatial.boxes import Box, BoxSet, Interval, IntervalSet
from lama.spatial.world import World
from lama.tolerances import (
    DEGENERATE_EPS,
    DIRECTION_EPS,
    DIVISION_FLOOR,
    INTERVAL_EPS,
    LENGTH_EPS,
    OVERLAP_EPS,
    RANGE_ANGLE_MARGIN,
    RANGE_MARGIN,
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
    #: True when the range is an inner approximation of the relation's legal
    #: poses (every pose in it is legal, some legal poses are not in it);
    #: ``reason`` says where it falls short, for placement's report.
    inner: bool = False
    reason: str = ""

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

    @property
    def inner(self) -> bool:
        """Whether some range of the union is an inner approximation."""
        return any(r.inner for r in self.ranges)

    @property
    def reasons(self) -> tuple[str, ...]:
        """Why the union is inner, each reason once, in order."""
        return tuple(dict.fromkeys(r.reason for r in self.ranges if r.inner and r.reason))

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
        return _planar(relation, world, obj)
    if kind == "CONTACT":
        return _contact(relation, world, obj)
    if kind in ("FREE-TO-MOVE", "FREE-TO-ROTATE"):
        return RangeSet((_free(relation, world, obj),))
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


def _planar(relation: Relation, world: World, obj: str) -> RangeSet:
    kind = relation.kind
    mine_ref, theirs_ref = _mine_theirs(relation, obj)
    mine = _local_feature(world, mine_ref).feature
    theirs = _world_feature(world, theirs_ref)
    if kind in ("ALIGNED+", "ALIGNED-") and not isinstance(mine, Face) and not isinstance(theirs, Face) \
            and isinstance(theirs_ref, Ref):
        return RangeSet((_aligned_cylinders(relation, world, obj, mine_ref, theirs_ref),))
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
        return RangeSet((PoseRange(obj, base, local, positions, ALL_ANGLES, relation=text, spin=True, inner=True,
                                   reason="AGAINST of a SIDE: the contact line's centre on the face"),))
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
        return RangeSet((PoseRange(obj, base, local, positions, IntervalSet(), free=True, relation=text, inner=True,
                                   reason="OVERLAPS: the face's centre over the other face"),))
    elif kind == "AGAINST":
        return _against_faces(obj, base, local, mine, theirs, text)
    elif kind == "ALIGNED&CENTERED":
        positions = BoxSet.from_box(Box.from_bounds([0.0, 0.0, 0.0], [0.0, 0.0, 0.0]))
    else:
        positions = _plane(0.0)
    return RangeSet((PoseRange(obj, base, local, positions, ALL_ANGLES, relation=text),))


#: AGAINST between two faces: the turns about the face normal are taken in
#: bands this wide (radians, 10 degrees; the cardinal turns at their middles),
#: each with the positions where the faces overlap at every turn of the band.
AGAINST_BAND = math.pi / 18.0
#: The staircase of boxes that stands for a convex region of a plane has this
#: many slabs.
STAIR_SLABS = 8
#: Sides of the polygon inscribed in a disc where a region is built from one.
DISC_SIDES = 32


def _disc_polygon(r: float) -> np.ndarray:
    ang = 2.0 * math.pi * np.arange(DISC_SIDES) / DISC_SIDES
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def _outline(face: Face) -> np.ndarray:
    """A face's outline in its own plane (a disc's inscribed polygon)."""
    if face.radius > 0:
        return _disc_polygon(face.radius)
    hu, hv = face.half_extent
    return np.array([[-hu, -hv], [hu, -hv], [hu, hv], [-hu, hv]])


def _clip_halfplane(poly: np.ndarray, n: np.ndarray, h: float) -> np.ndarray:
    """The convex polygon ``poly`` cut to ``n . x <= h``."""
    out = []
    k = len(poly)
    for i in range(k):
        p, q = poly[i], poly[(i + 1) % k]
        fp, fq = float(n @ p) - h, float(n @ q) - h
        if fp <= 0:
            out.append(p)
        if (fp < 0 < fq) or (fq < 0 < fp):
            out.append(p + (q - p) * (fp / (fp - fq)))
    return np.array(out) if out else np.zeros((0, 2))


def eroded_region(points: np.ndarray, erosion: float) -> np.ndarray:
    """The convex hull of ``points`` with every edge moved ``erosion`` inwards
    (the points at least that far inside), as a polygon (maybe empty)."""
    hull = hull_2d(points)
    if len(hull) < 3:
        return np.zeros((0, 2))
    lo, hi = hull.min(axis=0) - 1.0, hull.max(axis=0) + 1.0
    poly = np.array([[lo[0], lo[1]], [hi[0], lo[1]], [hi[0], hi[1]], [lo[0], hi[1]]])
    m = len(hull)
    for i in range(m):
        a, b = hull[i], hull[(i + 1) % m]
        e = b - a
        length = float(np.linalg.norm(e))
        if length <= 0.0:
            continue
        n = np.array([e[1], -e[0]]) / length
        poly = _clip_halfplane(poly, n, float(n @ a) - erosion)
        if len(poly) < 3:
            return np.zeros((0, 2))
    return poly


def _x_range(poly: np.ndarray, y: float) -> tuple[float, float] | None:
    xs = []
    k = len(poly)
    for i in range(k):
        p, q = poly[i], poly[(i + 1) % k]
        if (p[1] - y) * (q[1] - y) <= 0:
            if abs(q[1] - p[1]) <= DIVISION_FLOOR:
                xs.extend([p[0], q[0]])
            else:
                xs.append(p[0] + (q[0] - p[0]) * (y - p[1]) / (q[1] - p[1]))
    return (min(xs), max(xs)) if xs else None


def staircase(poly: np.ndarray, z: float = 0.0) -> list[Box]:
    """Boxes inside the convex polygon ``poly`` (an inner approximation in
    :data:`STAIR_SLABS` slabs along y), at height ``z``."""
    if len(poly) < 3:
        return []
    y0, y1 = float(poly[:, 1].min()), float(poly[:, 1].max())
    ys = np.linspace(y0, y1, STAIR_SLABS + 1)
    out = []
    for a, b in zip(ys[:-1], ys[1:]):
        ra, rb = _x_range(poly, float(a)), _x_range(poly, float(b))
        if ra is None or rb is None:
            continue
        lo, hi = max(ra[0], rb[0]), min(ra[1], rb[1])
        if lo <= hi:
            out.append(Box.from_bounds([lo, a, z], [hi, b, z]))
    return out


def _against_faces(obj: str, base: Frame, local: Frame, mine: Face, theirs: Face, text: str) -> RangeSet:
    """AGAINST between two faces (thesis III.4 (7)): coplanar, opposed and
    overlapping.  The centre of my face may lie wherever my face, turned by
    theta, overlaps theirs by at least the check's depth (the Minkowski sum of
    the two outlines, eroded): one range for a disc of mine (its turn does not
    matter), else a band of turns per :data:`AGAINST_BAND` (eroded further by
    how far a turn within the band moves my corners) and each band's middle
    turn on its own (eroded by the depth only).  Inner: the regions are
    staircases of boxes, discs their inscribed polygons."""
    depth = RELATION_LENGTH_EPS + RANGE_MARGIN
    theirs_2d = _outline(theirs)
    mine_2d = _outline(mine)
    core = [Box.from_bounds(b.lo, b.hi) for b in [_face_region(theirs)]]
    r_in = mine.radius if mine.radius > 0 else min(mine.half_extent)
    reason = "AGAINST: the faces' overlap as boxes"
    if mine.radius > 0:
        region = eroded_region((theirs_2d[:, None, :] + mine_2d[None, :, :]).reshape(-1, 2), depth)
        boxes = staircase(region) + (core if r_in > depth else [])
        return RangeSet((PoseRange(obj, base, local, BoxSet.of(boxes, dim=3), ALL_ANGLES, relation=text, inner=True,
                                   reason=reason),))
    rho = float(np.hypot(*mine.half_extent))
    out = []
    n = round(TWO_PI / AGAINST_BAND)
    for k in range(n):
        tm = k * AGAINST_BAND
        c, s_ = math.cos(tm), math.sin(tm)
        turned = mine_2d @ np.array([[c, s_], [-s_, c]])
        sums = (theirs_2d[:, None, :] + turned[None, :, :]).reshape(-1, 2)
        extra = core if r_in > depth + rho * AGAINST_BAND / 2.0 else []
        band = staircase(eroded_region(sums, depth + rho * AGAINST_BAND / 2.0)) + extra
        if band:
            out.append(PoseRange(obj, base, local, BoxSet.of(band, dim=3),
                                 _shift(IntervalSet.of(Interval(-AGAINST_BAND / 2.0, AGAINST_BAND / 2.0)), tm),
                                 relation=text, inner=True, reason=reason))
        single = staircase(eroded_region(sums, depth)) + (core if r_in > depth else [])
        out.append(PoseRange(obj, base, local, BoxSet.of(single, dim=3), IntervalSet.of(Interval(tm, tm)),
                             relation=text, inner=True, reason=reason))
    return RangeSet(tuple(out))


#: Turns at which the fit of a cuboid in a cuboid hole is sampled to find the
#: bands of turns it allows (each band is then bounded exactly).
FIT_TURN_SAMPLES = 1440
#: Bands a run of allowed turns is cut into, each with its worst turn's box.
FIT_BANDS = 8


def _reach_max(peg, normals: np.ndarray, a: float, b: float) -> np.ndarray:
    """The largest reach of a cuboid's section along each wall normal over the
    turns [a, b]: at the ends or where the reach is stationary."""
    px, py = peg.x / 2.0, peg.y / 2.0
    cands = [a, b]
    for base_angle in (math.atan2(py, px), math.atan2(px, py), 0.0):
        for k in range(-8, 9):
            for sgn in (1.0, -1.0):
                t = sgn * base_angle + k * math.pi / 2.0
                if a < t < b:
                    cands.append(t)
    # the walls' own directions: a wall normal along the turned diagonal
    for nrm in normals:
        phi = math.atan2(nrm[1], nrm[0])
        for off in (math.atan2(py, px), -math.atan2(py, px), math.atan2(px, py), -math.atan2(px, py)):
            for k in range(-4, 5):
                t = phi + off + k * math.pi
                if a < t < b:
                    cands.append(t)
    reach = np.full(len(normals), -math.inf)
    for t in cands:
        reach = np.maximum(reach, peg_reach(peg, normals, np.array([math.cos(t), math.sin(t)])))
    return reach


def _fit_allowance(peg, hole, a: float, b: float) -> tuple[float, float] | None:
    """Half-widths (x, y) of the box of the peg's axis in the hole's section
    that every turn in [a, b] allows, less RANGE_MARGIN; None if none."""
    normals, dist = hole_walls(hole)
    if isinstance(hole, Cylinder):
        # Inner: the true circle for the bore, the disc's inscribed square.
        need = peg.radius if isinstance(peg, Cylinder) else float(np.hypot(peg.x, peg.y)) / 2.0
        c = (hole.radius - need) / math.sqrt(2.0) - RANGE_MARGIN
        return (c, c) if c >= 0 else None
    reach = np.full(4, peg.radius) if isinstance(peg, Cylinder) else _reach_max(peg, normals, a, b)
    slack = dist - reach - RANGE_MARGIN
    hx, hy = min(slack[0], slack[1]), min(slack[2], slack[3])
    return (hx, hy) if hx >= 0 and hy >= 0 else None


def _fit_turns(peg, hole) -> list[tuple[IntervalSet, tuple[float, float], bool]]:
    """The turns of the peg about the hole's axis its fit allows, each with the
    box of the axis those turns leave: (angles, half-widths, exact)."""
    if isinstance(peg, Cylinder) or isinstance(hole, Cylinder):
        allow = _fit_allowance(peg, hole, 0.0, 0.0)
        exact = isinstance(peg, Cylinder) and not isinstance(hole, Cylinder)
        return [] if allow is None else [(ALL_ANGLES, allow, exact)]
    normals, dist = hole_walls(hole)
    ts = np.arange(FIT_TURN_SAMPLES) * TWO_PI / FIT_TURN_SAMPLES
    ok = np.array([bool(np.all(peg_reach(peg, normals, np.array([math.cos(t), math.sin(t)])) < dist)) for t in ts])
    out: list[tuple[IntervalSet, tuple[float, float], bool]] = []
    # Each aligned turn the fit allows, exactly.
    for k in range(4):
        t = k * math.pi / 2.0
        allow = _fit_allowance(peg, hole, t, t)
        if allow is not None:
            out.append((IntervalSet.of(Interval(t, t)), allow, True))
    if ok.all():
        runs = [(0.0, TWO_PI)]
    else:
        runs = []
        start = int(np.argmin(ok))  # a refused turn: runs never wrap past it
        i = 0
        while i < FIT_TURN_SAMPLES:
            j = (start + i) % FIT_TURN_SAMPLES
            if ok[j]:
                k = i
                while k < FIT_TURN_SAMPLES and ok[(start + k) % FIT_TURN_SAMPLES]:
                    k += 1
                step = TWO_PI / FIT_TURN_SAMPLES
                lo = ts[j]
                runs.append((lo, lo + (k - i - 1) * step))
                i = k
            else:
                i += 1
    for lo, hi in runs:
        if hi <= lo:
            continue
        edges = np.linspace(lo, hi, FIT_BANDS + 1)
        for a, b in zip(edges[:-1], edges[1:]):
            allow = _fit_allowance(peg, hole, float(a), float(b))
            if allow is not None:
                out.append((_shift(IntervalSet.of(Interval(float(a), float(b))), 0.0), allow, False))
    return out


def _fits_in(rel: Relation, world: World, obj: str, partly: bool, fraction: float | None, text: str) -> RangeSet:
    """FITS-IN (thesis III.4 (9)) for a CYL or a RECT in a CYL-HOLE or a RECT-HOLE:
    the peg's axis along the hole's, either way, its centre where the depth
    is right, its axis within the box its turn leaves (the turns a cuboid's
    fit allows, in bands, and each aligned turn exactly)."""
    if rel.kind != "FITS-IN":
        raise LamaModelError(f"expected PARTLY to modify FITS-IN, found {rel.kind}", rel.span)
    peg_ref, hole_ref = rel.args
    if not isinstance(peg_ref, Ref) or peg_ref.path[0] != obj:
        raise LamaModelError(f"expected {obj} as the peg (first argument) of {rel}", rel.span)
    peg_res = _local_feature(world, peg_ref)
    peg, peg_frame = prism_of(peg_res, peg_ref)
    hole_g = geom_of(world, hole_ref)
    hole, hole_frame = prism_of(hole_g.resolved, hole_ref)
    if peg.negative or not hole.negative:
        raise LamaModelError(f"expected a CYL or RECT and a CYL-HOLE or RECT-HOLE in {rel}, found a {peg.type_name} "
                             f"and a {hole.type_name}", rel.span)
    if not can_fit(peg, hole):
        return RangeSet(())
    hp, hh = prism_length(peg) / 2.0, prism_length(hole) / 2.0
    full = min(2 * hp, 2 * hh)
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
    base = hole_g.pose @ hole_frame
    out = []
    for angles, (ax, ay), exact in _fit_turns(peg, hole):
        for flip in (False, True):  # the peg may point either way along the hole
            rot = np.eye(3) if not flip else rot_x(math.pi)
            local = Frame(rot, None, check=False) @ peg_frame.inverse()
            boxes = [Box.from_bounds([-ax, -ay, lo], [ax, ay, hi]) for lo, hi in spans if lo <= hi]
            if boxes:
                out.append(PoseRange(obj, base, local, BoxSet.of(boxes, dim=3), angles, relation=text, inner=not exact,
                                     reason="" if exact else "FITS-IN: the axis in a box its turns leave"))
    return RangeSet(tuple(out))


def _bounding_radius(world: World, obj: str) -> float:
    part = world.placed(obj).part
    b = part.bounds()
    return float(np.linalg.norm(np.maximum(np.abs(b[0]), np.abs(b[1]))))


def _reference(world: World, ref: Ref) -> tuple[Frame, float]:
    """The point of ``obj`` an order relation bounds, as the ``local`` of a
    free range (the point is ``pose @ local^-1``'s origin), and how far the
    argument reaches from it under any orientation: 0 for a point feature
    (III.4 (11): "pairs of positions such as objects' centers"), a face's or a
    SIDE's circumradius, else the part's bounding radius about the point."""
    res = _local_feature(world, ref)
    f = res.feature
    if isinstance(f, Center):
        return f.frame.inverse(), 0.0
    if isinstance(f, Face):
        rho = f.radius if f.radius > 0 else float(np.hypot(*f.half_extent))
        return Frame.translation_only(-f.center), rho
    if isinstance(f, CurvedSide):
        return Frame.translation_only(-f.frame.translation), float(np.hypot(f.radius, f.half_length))
    point = res.frame.translation
    b = res.part.bounds()
    corners = np.array([[x, y, z] for x in b[:, 0] for y in b[:, 1] for z in b[:, 2]])
    return Frame.translation_only(-point), float(np.linalg.norm(corners - point, axis=1).max())


def _order(rel: Relation, world: World, obj: str, outer: bool = False, margin: float = 0.0) -> PoseRange:
    """An order relation as a box of a point of the object: a point feature
    itself (exact), else the feature's or the part's reference point with its
    reach (III.4 (10)-(11); LANGUAGE.md 5: a point feature's extreme is the
    point).

    ``outer=False``: every point in the box satisfies the relation whatever the
    orientation (inner, sound).  ``outer=True``: every point of a satisfying
    pose is in the box (outer), grown by ``margin`` beyond its bound: the check
    holds the relation within RELATION_LENGTH_EPS of it, so NOT's complement
    must keep that far off for every pose in it to fail the relation.
    """
    a, b = rel.args
    axis, sense = ORDER_RELATIONS.get(rel.kind) or WEAK_RELATIONS[rel.kind]
    lo = np.full(3, -UNIVERSE_HALF)
    hi = np.full(3, UNIVERSE_HALF)
    strong = rel.kind in ORDER_RELATIONS
    # My extent along the axis lies within rho of my point, whatever the
    # orientation, so bounding the point by rho beyond the other's extreme is
    # sound for the strong and the weak relation alike.
    if a.path[0] == obj:
        local, reach = _reference(world, a)
        rho = -(reach + margin) if outer else reach
        ob = extent(geom_of(world, b))
        if sense < 0:  # my max (strong) or my min (weak) <= their min
            hi[axis] = ob[0][axis] - rho
        else:  # my min (strong) or my max (weak) >= their max
            lo[axis] = ob[1][axis] + rho
    elif b.path[0] == obj:
        local, reach = _reference(world, b)
        rho = -(reach + margin) if outer else reach
        ob = extent(geom_of(world, a))
        if sense < 0:  # their max (strong) / min (weak) <= my min
            lo[axis] = (ob[1][axis] if strong else ob[0][axis]) + rho
        else:
            hi[axis] = (ob[0][axis] if strong else ob[1][axis]) - rho
    else:
        raise LamaModelError(f"expected {rel} to involve {obj}", rel.span)
    positions = BoxSet.from_box(Box.from_bounds(lo, hi)) if np.all(lo <= hi) else BoxSet.empty(3)
    exact = reach == 0.0
    return PoseRange(obj, Frame.identity(), local, positions, IntervalSet(), free=True, relation=str(rel),
                     inner=not exact and not outer,
                     reason="" if exact else "order relation: the argument's reach about its point, at any turn")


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


def _aligned_cylinders(rel: Relation, world: World, obj: str, mine_ref: Ref, theirs_ref: Ref) -> PoseRange:
    """ALIGNED+ / ALIGNED- of two cylinders (III.4 (1)): my axis on theirs, the
    same way or opposed; my centre anywhere along it, my spin free."""
    mine_res = _local_feature(world, mine_ref)
    _, mine_frame = prism_of(mine_res, mine_ref)
    theirs_g = geom_of(world, theirs_ref)
    prim, theirs_frame = prism_of(theirs_g.resolved, theirs_ref)
    if not isinstance(prim, Cylinder) or not isinstance(prism_of(mine_res, mine_ref)[0], Cylinder):
        raise LamaModelError(f"expected faces or cylinders in {rel}", rel.span)
    base = theirs_g.pose @ theirs_frame
    flip = rot_x(math.pi) if rel.kind == "ALIGNED-" else np.eye(3)
    local = Frame(flip, None, check=False) @ mine_frame.inverse()
    positions = BoxSet.from_box(Box.from_bounds([0.0, 0.0, -UNIVERSE_HALF], [0.0, 0.0, UNIVERSE_HALF]))
    return PoseRange(obj, base, local, positions, ALL_ANGLES, relation=str(rel))


def _bounding_faces(world: World, ref: Ref, placed: bool) -> list[Face]:
    """Faces of what ``ref`` names that have the whole part behind them (so a
    face against them leaves the two parts touching, never overlapping): the
    face named, or every face of the part's positive primitives."""
    if placed:
        g = geom_of(world, ref)
        part, pose, feature = g.part, g.pose, g.feature
    else:
        res = _local_feature(world, ref)
        part, pose, feature = res.part, Frame.identity(), res.feature
    if feature is not None and not isinstance(feature, Face):
        return []
    pts = []
    for o in part.objects:
        if o.negative:
            continue
        prim = o.primitive
        poly = Cylinder(prim.radius, prim.length, prim.sides, negative=True).polyhedron if isinstance(prim, Cylinder) \
            else prim.polyhedron
        pts.append((pose @ o.frame).apply(poly.vertices))
    pts = np.vstack(pts)
    if feature is not None:
        candidates = [feature.transformed(pose) if not placed else feature]
    else:
        candidates = []
        for o in part.objects:
            if o.negative:
                continue
            for name in o.primitive.face_names():
                f = o.primitive.feature(name)
                if isinstance(f, Face):
                    candidates.append(f.transformed(pose @ o.frame))
    out = []
    for f in candidates:
        z = f.frame.inverse().apply(pts)[:, 2]
        if z.max() <= OVERLAP_EPS:
            out.append(f)
    return out


def _contact(rel: Relation, world: World, obj: str) -> RangeSet:
    """CONTACT (III.4 (8)) as the union of AGAINSTs of a face of mine against a
    face of theirs, each face with its whole part behind it, my face's centre
    on theirs (inner: touching at edges, corners or curved sides is left out)."""
    a, b = rel.args
    if not (isinstance(a, Ref) and isinstance(b, Ref)):
        raise LamaModelError(f"expected two objects or faces in {rel}", rel.span)
    mine_ref, theirs_ref = (a, b) if a.path[0] == obj else (b, a) if b.path[0] == obj else (None, None)
    if mine_ref is None:
        raise LamaModelError(f"expected {rel} to involve {obj}", rel.span)
    out = []
    for fm in _bounding_faces(world, mine_ref, placed=False):
        face_frame = Frame(fm.frame.rotation @ _FLIP, fm.frame.translation, check=False)
        local = face_frame.inverse()
        for ft in _bounding_faces(world, theirs_ref, placed=True):
            base = Frame(ft.frame.rotation, ft.frame.translation, check=False)
            out.append(PoseRange(obj, base, local, BoxSet.from_box(_face_region(ft)), ALL_ANGLES, relation=str(rel),
                                 inner=True, reason="CONTACT: a face against a face, its centre on it"))
    return RangeSet(tuple(out))


def _free(rel: Relation, world: World, obj: str) -> PoseRange:
    """FREE-TO-MOVE / FREE-TO-ROTATE (III.4) as a box of the object's origin: a
    ball about it that holds the part (and what it carries) at any turn, swept
    by the motion, meets no other solid's bounding box.  Sound and inner (a
    part touching another is never in it).  The axis must move with the part:
    a table axis or a feature of the part itself."""
    if rel.args[0].path[0] != obj:
        raise LamaModelError(f"expected {obj} as the first argument of {rel}", rel.span)
    motion = motion_of(rel, world)
    others = [n for n in world.placed_all() if n not in motion.moving]
    part = world.placed(obj).part
    origin = world.placed(obj).pose.translation
    b = part.bounds()
    corners = np.array([[x, y, z] for x in b[:, 0] for y in b[:, 1] for z in b[:, 2]])
    rho = float(np.linalg.norm(corners, axis=1).max())
    for n in motion.moving[1:]:
        pb = world.placed(n).part.bounds(world.placed(obj).pose.inverse() @ world.placed(n).pose)
        cs = np.array([[x, y, z] for x in pb[:, 0] for y in pb[:, 1] for z in pb[:, 2]])
        rho = max(rho, float(np.linalg.norm(cs, axis=1).max()))
    if motion.rotation:
        about = rel.args[1] if len(rel.args) > 1 else None
        if isinstance(about, Ref) and about.path[0] not in motion.moving:
            raise LamaModelError(f"{rel}: a range of poses free to turn about another part's axis is not supported; "
                                 "check it on a state with lama query", rel.span)
        d = float(np.linalg.norm(motion.point - origin))
        grow = np.full(3, rho + 2.0 * d)
        sweep_lo = sweep_hi = np.zeros(3)
    else:
        grow = np.full(3, rho)
        about = rel.args[1] if len(rel.args) > 1 else None
        if isinstance(about, Ref) and about.path[0] in motion.moving:
            # A direction of the part's own turns with it: any direction.
            far = max(abs(motion.lo), abs(motion.hi))
            sweep_lo, sweep_hi = np.full(3, -far), np.full(3, far)
        else:
            ends = np.array([motion.lo * motion.direction, motion.hi * motion.direction])
            sweep_lo, sweep_hi = ends.min(axis=0), ends.max(axis=0)
    blocked = []
    for n in others:
        p = world.placed(n)
        ob = p.part.bounds(p.pose)
        # My ball at origin q, moved by v in [sweep_lo, sweep_hi], meets the box
        # only if q is in the box grown by the ball and by -v.
        blocked.append(Box.from_bounds(ob[0] - grow - sweep_hi - RANGE_MARGIN, ob[1] + grow - sweep_lo + RANGE_MARGIN))
    positions = BoxSet.from_box(UNIVERSE).difference(BoxSet.of(blocked, dim=3)) if blocked else BoxSet.from_box(UNIVERSE)
    return PoseRange(obj, Frame.identity(), Frame.identity(), positions, IntervalSet(), free=True, relation=str(rel),
                     inner=True, reason=f"{rel.kind}: a ball holding the part at any turn, swept by the motion, clear "
                                        f"of the bounding boxes of {', '.join(others) if others else 'nothing'} (so "
                                        "never touching them, even where the motion would slide along or leave them)")


def _almost(r: PoseRange, rel: Relation) -> PoseRange:
    """ALMOST (III.5) widens the range by its tolerance less a margin, so the
    range stays sound at its edge (the check holds the relation within the
    tolerance itself): a tilt of up to ``tol - RANGE_ANGLE_MARGIN`` for ALIGNED
    and FACING, else the feature up to ``tol - RANGE_MARGIN`` off the
    constraint plane (either side)."""
    inner = rel.args[0]
    tol = float(rel.value)
    if inner.kind in ("ALIGNED+", "ALIGNED-", "FACING+", "FACING-"):
        return replace(r, tilt=r.tilt + max(0.0, tol - RANGE_ANGLE_MARGIN), relation=str(rel))
    w = max(0.0, tol - RANGE_MARGIN)
    grown = BoxSet.of([Box.from_bounds(b.lo - [0, 0, w], b.hi + [0, 0, w]) for b in r.positions.boxes], dim=3)
    return replace(r, positions=grown, relation=str(rel))


def _negated(inner: Relation, world: World, obj: str, rel: Relation) -> RangeSet:
    """NOT (III.5): the complement of an *outer* range, so it stays sound.

    Pushed down by De Morgan through AND and OR.  Order relations complement
    their outer box, grown by ``m`` (2 RELATION_LENGTH_EPS + RANGE_MARGIN, so
    the relation fails beyond its check's tolerance), within :data:`UNIVERSE`
    (exact for a point feature up to that margin).  The
    rest are inner ranges of a point of the object, at any orientation:
    AGAINST, ALIGNED+/-, ALIGNED&CENTERED (and their ALMOST): my feature point
    off the constraint plane by more than the tolerance; OVERLAPS: my face's
    centre beyond their face by more than my face's reach; CONTACT, FITS-IN,
    PARTLY: my part clear of the other's (the hole's) bounding box; BETWEEN:
    my point projecting outside the segment.  FACING and the motion relations
    have no such range."""
    kind = inner.kind
    m = 2.0 * RELATION_LENGTH_EPS + RANGE_MARGIN
    text = str(rel)
    if kind == "NOT":
        return compile_relation(inner.args[0], world, obj)
    if kind in ("AND", "OR"):
        flipped = Relation("OR" if kind == "AND" else "AND",
                           tuple(Relation("NOT", (a,), span=a.span) for a in inner.args), span=inner.span)
        return compile_relation(flipped, world, obj)
    if kind in ORDER_RELATIONS or kind in WEAK_RELATIONS:
        r = _order(inner, world, obj, outer=True, margin=m)
        return RangeSet((replace(r, positions=r.positions.complement(UNIVERSE), free=True, tilt=0.0, relation=text),))
    tol = 0.0
    planar = inner
    if kind == "ALMOST" and inner.args[0].kind in ("AGAINST", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED"):
        planar = inner.args[0]
        tol = float(inner.value)
    if planar.kind in ("AGAINST", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED"):
        mine_ref, theirs_ref = _mine_theirs(planar, obj)
        mine = _local_feature(world, mine_ref).feature
        theirs = _world_feature(world, theirs_ref)
        if not isinstance(theirs, Face) or not isinstance(mine, (Face, CurvedSide)):
            raise LamaModelError(f"{rel}: NOT compiles to a range for faces (or a SIDE against a face) only", rel.span)
        base = Frame(theirs.frame.rotation, theirs.frame.translation, check=False)
        point = mine.center if isinstance(mine, Face) else mine.frame.translation
        local = Frame.translation_only(-point)
        d0 = mine.radius if isinstance(mine, CurvedSide) else 0.0
        gap = m + tol
        U = UNIVERSE_HALF
        zs = [(d0 + gap, U), (-U, -d0 - gap)]
        if d0 - gap > 0:
            zs.append((-(d0 - gap), d0 - gap))
        boxes = [Box.from_bounds([-U, -U, lo], [U, U, hi]) for lo, hi in zs]
        return RangeSet((PoseRange(obj, base, local, BoxSet.of(boxes, dim=3), IntervalSet(), free=True, relation=text,
                                   inner=True, reason="NOT: the feature off the constraint plane"),))
    if kind == "OVERLAPS":
        mine_ref, theirs_ref = _mine_theirs(inner, obj)
        mine = _local_feature(world, mine_ref).feature
        theirs = _world_feature(world, theirs_ref)
        if not isinstance(mine, Face) or not isinstance(theirs, Face):
            raise LamaModelError(f"expected two faces in {inner}", inner.span)
        base = Frame(theirs.frame.rotation, theirs.frame.translation, check=False)
        reach = mine.radius if mine.radius > 0 else float(np.hypot(*mine.half_extent))
        hu, hv = (theirs.radius, theirs.radius) if theirs.radius > 0 else theirs.half_extent
        return RangeSet((PoseRange(obj, base, Frame.translation_only(-mine.center), _outside(hu, hv, None, reach + m),
                                   IntervalSet(), free=True, relation=text, inner=True,
                                   reason="NOT: the face clear of the other's"),))
    if kind in ("CONTACT", "FITS-IN", "PARTLY"):
        pair = inner if kind != "PARTLY" else inner.args[0]
        a, b = pair.args
        if kind == "CONTACT":
            mine_ref, theirs_ref = (a, b) if a.path[0] == obj else (b, a)
            g = geom_of(world, theirs_ref)
            ob = g.part.bounds(g.pose)
        else:
            mine_ref, theirs_ref = a, b
            g = geom_of(world, theirs_ref)
            prim, frame = prism_of(g.resolved, theirs_ref)
            hole = g.pose @ frame
            half = np.array([prim.radius, prim.radius, prim.length / 2.0]) if isinstance(prim, Cylinder) else prim.half
            cs = hole.apply(np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half)
            ob = np.vstack([cs.min(axis=0), cs.max(axis=0)])
        if mine_ref.path[0] != obj:
            raise LamaModelError(f"expected {rel} to involve {obj}", rel.span)
        part = world.placed(obj).part
        b_ = part.bounds()
        corners = np.array([[x, y, z] for x in b_[:, 0] for y in b_[:, 1] for z in b_[:, 2]])
        rho = float(np.linalg.norm(corners, axis=1).max())
        centre = (ob[0] + ob[1]) / 2.0
        half = (ob[1] - ob[0]) / 2.0
        return RangeSet((PoseRange(obj, Frame.translation_only(centre), Frame.identity(),
                                   _outside(half[0], half[1], half[2], rho + m), IntervalSet(), free=True,
                                   relation=text, inner=True, reason="NOT: the part clear of the other's bounding box"),))
    if kind == "BETWEEN":
        r = _between(inner, world, obj)
        (box,) = r.positions.boxes
        length = float(box.hi[0])
        U = UNIVERSE_HALF
        boxes = [Box.from_bounds([-U, -U, -U], [-m, U, U]), Box.from_bounds([length + m, -U, -U], [U, U, U])]
        return RangeSet((replace(r, positions=BoxSet.of(boxes, dim=3), relation=text),))
    raise LamaModelError(
        f"{rel}: NOT compiles to a range over order relations, AGAINST, ALIGNED, ALIGNED&CENTERED, OVERLAPS, CONTACT, "
        "FITS-IN, PARTLY, BETWEEN and their AND / OR; check it on a state with lama query",
        rel.span,
    )


def _outside(hx: float, hy: float, hz: float | None, gap: float) -> BoxSet:
    """Everything farther than ``gap`` beyond the box of half sizes (hx, hy, hz)
    about the origin along some axis (z unbounded when ``hz`` is None)."""
    U = UNIVERSE_HALF
    boxes = [Box.from_bounds([hx + gap, -U, -U], [U, U, U]), Box.from_bounds([-U, -U, -U], [-hx - gap, U, U]),
             Box.from_bounds([-U, hy + gap, -U], [U, U, U]), Box.from_bounds([-U, -U, -U], [U, -hy - gap, U])]
    if hz is not None:
        boxes += [Box.from_bounds([-U, -U, hz + gap], [U, U, U]), Box.from_bounds([-U, -U, -U], [U, U, -hz - gap])]
    return BoxSet.of(boxes, dim=3)


# --- AND: intersecting two ranges --------------------------------------------------------


def intersect(a: PoseRange, b: PoseRange) -> PoseRange:
    """The poses in both ranges (see the module docstring for what is exact);
    inner when either is, or when the intersection itself narrows (a band of
    turns kept at one orientation)."""
    out = _intersect(a, b)
    inner = a.inner or b.inner or out.inner
    reason = "; ".join(dict.fromkeys(r for r in (a.reason if a.inner else "", b.reason if b.inner else "",
                                                 out.reason if out.inner else "") if r))
    return replace(out, inner=inner, reason=reason)


def _intersect(a: PoseRange, b: PoseRange) -> PoseRange:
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
    narrowed = False
    pose0 = a.pose(np.zeros(3), theta)
    pb0, _, _ = b.parameters(pose0)
    banded = len(ivs) > 1 or ivs[0].width > 0
    if banded:
        pb1, _, _ = b.parameters(a.pose(np.zeros(3), theta + 0.5))
        if np.linalg.norm(pb1 - pb0) > LENGTH_EPS:
            angles = IntervalSet.of(Interval(theta, theta))
            narrowed = True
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
                         min(a.tilt, b.tilt), text, a.spin and b.spin, inner=narrowed,
                         reason="AND: a band of turns kept at its first turn" if narrowed else "")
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
    kept = False
    if np.linalg.norm(offset[:2]) > LENGTH_EPS and not (len(theta_ivs) == 1 and theta_ivs[0].width == 0):
        angles = IntervalSet.of(Interval(theta, theta))
        kept = True
    return PoseRange(fixed.obj, fixed.base, fixed.local, narrowed, angles, False, fixed.tilt, text, fixed.spin,
                     inner=kept, reason="AND: a band of turns kept at its first turn" if kept else "")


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
