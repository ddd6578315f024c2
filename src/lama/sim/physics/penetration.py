"""Penetration measured on the true solids, never from MuJoCo's reported depths.

PHYSICS.md: MuJoCo's depths report points at the far end of a bore box, 12-25
um deep, where the true overlap is below 1.5 um.  So on every control tick
(:attr:`lama.sim.physics.PhysicsOptions.penetration_every`) the pairs MuJoCo
finds in contact are measured on the true solids (:class:`PenetrationMeter`):
a true cylinder against a convex piece (:func:`cylinder_depth`: its planes
first, exact for a face contact and a cheap rejection; then coal's signed
distance of the true cylinder), or two convex pieces (:func:`polytope_depth`:
the separating axis theorem, exact).  MuJoCo meshes a cylinder as its fine
inscribed polygon (within :data:`lama.tolerances.CYLINDER_SAGITTA`), so a true
overlap it does not see as a contact is at most that deep.  The backend
reports the deepest per pair of solids
(:class:`lama.sim.protocol.PenetrationReport`) since the
start settled (or the last reset); when it exceeds a fraction of the
clearance, a "success" is a soft-contact false pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from lama.geometry.frame import Frame, rotation_between
from lama.geometry.primitives import Cuboid
from lama.sim import mjcf
from lama.sim.protocol import PenetrationReport
from lama.spatial import coal_adapter
from lama.spatial.intersection import Solid
from lama.spatial.world import World
from lama.tolerances import DIRECTION_EPS


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products (broadcasting), cheaper than numpy.cross on small arrays."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def _unit_rows(a: np.ndarray) -> np.ndarray:
    n = np.sqrt(np.einsum("ij,ij->i", a, a))
    keep = n > DIRECTION_EPS
    return a[keep] / n[keep, None]


def _cylinder_overlap(U: np.ndarray, V: np.ndarray, c: np.ndarray, a: np.ndarray, r: float, h: float) -> np.ndarray:
    """The overlap along each unit row of U between the polytope of vertices V and
    the cylinder (centre c, unit axis a, radius r, half length h): the polytope's
    greatest extent along u less the cylinder's least (the distance the cylinder
    must move along u to separate).  Each is an upper bound of the penetration depth."""
    hp = (U @ V.T).max(axis=1)
    au = U @ a
    perp = np.sqrt(np.maximum(1.0 - au * au, 0.0))
    return hp - (U @ c - h * np.abs(au) - r * perp)


#: coal's signed distance of two placed shapes (GJK and EPA to
#: lama.tolerances.LENGTH_EPS, as everywhere in LAMA); one request and result,
#: reused.
_SIGNED = coal_adapter.SignedDistance()


def _axis_rotation(a: np.ndarray) -> np.ndarray:
    """A rotation taking z to the unit vector ``a``."""
    return rotation_between((0.0, 0.0, 1.0), a)


def _coal_depth(ga, Ra, ta, gb, Rb, tb) -> tuple[float, np.ndarray]:
    """coal's penetration depth of two shapes at (R, t) (0 if apart) and the
    direction it found (which, in shallow contacts, is sometimes not the one of
    least overlap although the depth is right)."""
    d = _SIGNED(ga, coal_adapter.placement(Ra, ta), gb, coal_adapter.placement(Rb, tb))
    n = _SIGNED.normal()
    norm = float(np.linalg.norm(n))
    return max(-float(d), 0.0), (n / norm if norm > 0 else np.array([1.0, 0.0, 0.0]))


def _cylinder_pair(c, a, r, h, V, N, E, floor, cylinder_shape, cylinder_rotation, polytope_shape) -> float:
    """The cylinder's depth into the polytope: coal's, capped by the least overlap
    over the planes' normals, the axis, the axis across each edge, the radii to
    the vertices and the direction coal found (each an upper bound)."""
    planes = float(_cylinder_overlap(N, V, c, a, r, h).min())
    if planes <= floor:
        return max(planes, 0.0)
    depth, n = _coal_depth(cylinder_shape, cylinder_rotation, c, polytope_shape, np.eye(3), np.zeros(3))
    w = V - c
    radial = _unit_rows(w - np.outer(w @ a, a))
    ex = _unit_rows(_cross(E, a[None, :]))
    cands = np.vstack([n[None, :], -n[None, :], a[None, :], -a[None, :], ex, -ex, radial, -radial])
    return max(min(depth, planes, float(_cylinder_overlap(cands, V, c, a, r, h).min())), 0.0)


def cylinder_depth(c, a, r: float, h: float, vertices: np.ndarray, normals: np.ndarray, edges: np.ndarray,
                   floor: float = 0.0, polytope=None) -> float:
    """How deep the true cylinder (centre ``c``, unit axis ``a``, radius ``r``, half
    length ``h``) penetrates the convex polytope of ``vertices`` with outward face
    ``normals`` (``edges``: its unit edge directions), all in one frame; 0 if apart.

    First the polytope's planes: the overlap along each face normal bounds the
    depth from above (exact for a face contact: a pin against a bore's flat), and
    one that is not positive separates them.  When the planes leave room for more,
    the depth is coal's signed distance of the true cylinder and the polytope
    (:mod:`lama.spatial.coal_adapter`, the project's collision model: the
    least translation that separates them, which a rim against an edge needs; a
    search over directions gets stuck on the ridges of the polytope's support
    function), capped by the overlaps, computed exactly from both solids' support
    functions, along the planes' normals, the axis, the axis across each edge,
    the radii to the vertices and coal's direction: each bounds the depth from
    above (EPA can fail on deep overlaps, far beyond the micrometres measured
    here).  When the
    planes show it cannot exceed ``floor`` an upper bound no greater than
    ``floor`` is returned at once (a caller keeping a running maximum passes it).
    ``polytope``: the polytope's coal shape when the caller has it.
    """
    c = np.asarray(c, dtype=float)
    a = np.asarray(a, dtype=float)
    shape = polytope if polytope is not None else coal_adapter.convex_hull(vertices)
    return _cylinder_pair(c, a, r, h, vertices, normals, edges, floor, coal_adapter.cylinder(r, 2.0 * h),
                          _axis_rotation(a), shape)


def _sat(axes: np.ndarray, va: np.ndarray, vb: np.ndarray) -> float:
    pa = axes @ va.T
    pb = axes @ vb.T
    return float(np.minimum(pa.max(axis=1) - pb.min(axis=1), pb.max(axis=1) - pa.min(axis=1)).min())


def polytope_depth(va: np.ndarray, na: np.ndarray, ea: np.ndarray, vb: np.ndarray, nb: np.ndarray, eb: np.ndarray,
                   floor: float = 0.0) -> float:
    """The penetration depth of two convex polytopes (vertices, outward face normals,
    unit edge directions, one frame) by the separating axis theorem on their face
    normals and edge cross products: exact; 0 if apart.  When it cannot exceed
    ``floor``, an upper bound no greater than ``floor`` is returned at once."""
    first = _sat(np.vstack([na, nb]), va, vb)
    if first <= floor:
        return max(first, 0.0)
    edges = _unit_rows(_cross(ea[:, None, :], eb[None, :, :]).reshape(-1, 3))
    return max(min(first, _sat(edges, va, vb)) if len(edges) else first, 0.0)


@dataclass(frozen=True)
class _Shape:
    """A geom's true solid in its body's frame: a polytope (vertices, normals,
    unit edges, its coal shape) or a true cylinder (centre, axis, radius, half
    length, its coal shape and that shape's rotation)."""

    vertices: np.ndarray
    normals: np.ndarray
    edges: np.ndarray
    coal_shape: object = None
    cylinder: tuple[np.ndarray, np.ndarray, float, float] | None = None
    coal_cylinder: object = None
    cylinder_rotation: np.ndarray | None = None


def _poly_shape(poly, frame: Frame | None = None) -> _Shape:
    if frame is not None:
        poly = poly.transformed(frame)
    V = np.asarray(poly.vertices, dtype=float)
    N = np.asarray(poly.planes[:, :3], dtype=float)
    edges = []
    for f in poly.faces:
        for i in range(len(f)):
            edges.append(V[f[(i + 1) % len(f)]] - V[f[i]])
    E = _unit_rows(np.array(edges))
    # Deduplicate parallel edges (each edge appears twice, reversed).
    keyed = {}
    for e in E:
        s = e if (e[np.argmax(np.abs(e))] > 0) else -e
        keyed[tuple(np.round(s, 9))] = s
    return _Shape(V, N, np.array(list(keyed.values())), coal_adapter.convex(V, poly.faces))


def _box_shape(size) -> _Shape:
    return _poly_shape(Cuboid(*size).polyhedron)


class PenetrationMeter:
    """The deepest penetration of each pair of solids of a MuJoCo model, measured
    on their true solids whenever :meth:`measure` is called.

    ``model`` is the model :func:`lama.sim.mjcf.model_xml` wrote for ``world``;
    ``owners`` names each geom's solid (:func:`lama.sim.mjcf.owner_of`).  The
    parts' and obstacles' pieces are their exact convex pieces (cylinders true,
    holes exact); the hand's, the vise's and the table's are their boxes.
    """

    def __init__(self, model: mujoco.MjModel, world: World, owners: list[str]):
        self._model = model
        self._owners = owners
        self._shapes = self._true_shapes(world)
        self._deepest: dict[tuple[str, str], float] = {}

    def report(self) -> PenetrationReport:
        """The deepest penetration of each pair since the start or the last reset."""
        return PenetrationReport(self._deepest)

    def reset(self) -> None:
        """Forget the penetrations measured so far."""
        self._deepest = {}

    def _true_shapes(self, world: World) -> list[_Shape | None]:
        """Each geom's true solid in its body's frame (cylinders true, holes exact)."""
        md = self._model
        shapes: list[_Shape | None] = [None] * md.ngeom
        for owner, placed in world.placed_all().items():
            if owner in ("TABLE", "VISE"):
                continue
            solid = Solid.from_part(placed.part, Frame.identity(), name=owner)
            for k, piece in enumerate(solid.pieces):
                gid = md.geom(mjcf.piece_name(owner, k)).id
                sh = _poly_shape(piece.polyhedron)
                if piece.cylinder is not None:
                    cf = piece.cylinder.frame
                    sh = _Shape(sh.vertices, sh.normals, sh.edges, sh.coal_shape,
                                (np.array(cf.translation), np.array(cf.axis(2)), piece.cylinder.radius, piece.cylinder.length / 2),
                                coal_adapter.cylinder(piece.cylinder.radius, piece.cylinder.length), np.array(cf.rotation))
                shapes[gid] = sh
        for i in range(md.ngeom):
            if shapes[i] is None and md.geom_type[i] == mujoco.mjtGeom.mjGEOM_BOX:
                shapes[i] = _box_shape(2.0 * md.geom_size[i])
        return shapes

    def measure(self, data: mujoco.MjData) -> None:
        """Measure every pair MuJoCo finds in contact in ``data`` now."""
        seen = set()
        for i in range(data.ncon):
            c = data.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            key = (min(g1, g2), max(g1, g2))
            if key in seen:
                continue
            seen.add(key)
            s1, s2 = self._shapes[g1], self._shapes[g2]
            if s1 is None or s2 is None:
                continue
            o1, o2 = self._owners[g1], self._owners[g2]
            pair = tuple(sorted((o1, o2)))
            known = self._deepest.get(pair, 0.0)
            depth = self._pair_depth(data, g1, s1, g2, s2, known)
            if depth > known:
                self._deepest[pair] = depth

    def _body_frame(self, data: mujoco.MjData, g: int) -> tuple[np.ndarray, np.ndarray]:
        """(R, t) of geom ``g``'s shape frame in the world: its body's frame, or the
        geom's own for the primitive boxes (hand, vise, table)."""
        md = self._model
        if md.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            return data.geom_xmat[g].reshape(3, 3), data.geom_xpos[g]
        b = md.geom_bodyid[g]
        return data.xmat[b].reshape(3, 3), data.xpos[b]

    def _pair_depth(self, data: mujoco.MjData, g1: int, s1: _Shape, g2: int, s2: _Shape, floor: float = 0.0) -> float:
        if s2.cylinder is not None and s1.cylinder is None:
            g1, s1, g2, s2 = g2, s2, g1, s1
        R1, t1 = self._body_frame(data, g1)
        R2, t2 = self._body_frame(data, g2)
        # Shape 1 into shape 2's frame.
        Rr = R2.T @ R1
        tr = R2.T @ (t1 - t2)
        if s1.cylinder is not None and s2.cylinder is None:
            c, a, r, h = s1.cylinder
            return _cylinder_pair(Rr @ c + tr, Rr @ a, r, h, s2.vertices, s2.normals, s2.edges, floor, s1.coal_cylinder,
                                  Rr @ s1.cylinder_rotation, s2.coal_shape)
        return polytope_depth(s1.vertices @ Rr.T + tr, s1.normals @ Rr.T, s1.edges @ Rr.T, s2.vertices, s2.normals,
                              s2.edges, floor)
