"""The world as a path planner sees it: what moves with the hand, what it must miss
(thesis IV.7).

"To insure that the path between one point and another is clear of obstacles,
we must intersect the volume swept out by the hand and its contents along the
path, with the other objects in the model" (IV.7).  A :class:`PathScene` splits
a :class:`~lama.spatial.world.World` accordingly, once, so that every later
query costs only geometry:

- the *movers*: the hand at its opening and every part the world attaches to
  the HAND (directly or through other parts), as
  :class:`~lama.spatial.intersection.Solid` s in the hand's frame;
- the *obstacles*: every other solid of the cell -- table, vise, fixed
  obstacles and the parts not carried -- in the world.

A part touching the load (the table under the rod it is about to lift) is an
obstacle like any other: touching is not colliding
(:data:`lama.tolerances.OVERLAP_EPS`).  The hand's own fingers never collide
with the load they hold.

Immutable.  The arrays of vertices and bounds the collision kernels of
:mod:`lama.paths.segment` read are exposed read-only.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from lama.errors import LamaModelError
from lama.geometry.convex import ConvexPolyhedron
from lama.geometry.frame import Frame
from lama.paths.path import HandPose, Reach
from lama.spatial.coal_adapter import placement_parts, prism_template
from lama.spatial.intersection import IntersectionIndex, Piece, Solid
from lama.spatial.uncertain import interaction_solid, pose_uncertainty
from lama.spatial.world import World

#: The name of the hand among the movers (the holder name the world uses).
HAND = "HAND"


@dataclass(frozen=True, eq=False)
class MoverPiece:
    """One convex piece of the hand or of its load, in the hand's frame.

    ``polyhedron`` is a convex solid holding the true piece (for a whole true
    cylinder its circumscribed polygon; otherwise the exact piece), used for
    swept volumes; ``geometry`` and ``frame`` are the coal shape of the true
    piece (a true cylinder where there is one) and its frame in the hand's
    frame, used at single poses.
    """

    mover: str
    label: str
    index: int
    polyhedron: ConvexPolyhedron
    geometry: object
    frame: Frame


@dataclass(frozen=True, eq=False)
class ObstaclePiece:
    """One convex piece of an obstacle, in the world (``piece`` is the placed piece)."""

    solid: str
    label: str
    index: int
    piece: Piece


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


class PathScene:
    """The hand and its load against the rest of the cell (thesis IV.7).

    Build one with :meth:`of`.  ``hand_pose`` is where the hand is in the world
    it was built from: the load's poses there fix it in the hand's frame.
    """

    def __init__(self, world: World, hand_pose: HandPose, opening: float | None,
                 movers: tuple[Solid, ...], obstacles: tuple[Solid, ...], reach: Reach):
        """Internal: use :meth:`of`."""
        self._world = world
        self._hand_pose = hand_pose
        self._opening = opening
        self._movers = movers
        self._obstacles = obstacles
        self._by_name = {s.name: s for s in obstacles}
        self._reach = reach
        mp: list[MoverPiece] = []
        for m in movers:
            for k, p in enumerate(m.pieces):
                frame = Frame(*placement_parts(p.transform), check=False)
                mp.append(MoverPiece(m.name, p.label, k, p.outer, p.geometry, frame))
        self._mover_pieces = tuple(mp)
        op: list[ObstaclePiece] = []
        for s in obstacles:
            for k, p in enumerate(s.pieces):
                op.append(ObstaclePiece(s.name, p.label, k, p))
        self._obstacle_pieces = tuple(op)
        verts = [p.polyhedron.vertices for p in mp]
        self._vertices = _readonly(np.vstack(verts))
        sizes = np.array([len(v) for v in verts])
        self._starts = _readonly(np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.intp))
        self._geometry_rotations = _readonly(np.array([p.frame.rotation for p in mp]))
        self._geometry_translations = _readonly(np.array([p.frame.translation for p in mp]))
        if op:
            self._obstacle_lo = _readonly(np.array([p.piece.lo for p in op], dtype=float))
            self._obstacle_hi = _readonly(np.array([p.piece.hi for p in op], dtype=float))
        else:
            self._obstacle_lo = _readonly(np.zeros((0, 3)))
            self._obstacle_hi = _readonly(np.zeros((0, 3)))

    def __setattr__(self, name, value):
        if name.startswith("_") and name not in self.__dict__:
            object.__setattr__(self, name, value)
            return
        raise AttributeError("PathScene is immutable")

    # --- constructor ------------------------------------------------------------
    @classmethod
    def of(cls, world: World, hand_pose: HandPose | Frame, opening: float | None = None,
           interaction: bool = False) -> "PathScene":
        """The scene of ``world`` with the hand at ``hand_pose`` and open by ``opening``
        (metres between the fingers; ``None``: fully open).

        The load is every part attached to the HAND; its pose in the hand's frame
        is its world pose seen from ``hand_pose``.  With ``interaction`` every
        obstacle whose pose the cell declares uncertain is its interaction
        volume (thesis IV.2: "an intersection between two interaction volumes
        means that a contact might occur"; :func:`lama.spatial.uncertain.interaction_solid`).
        """
        pose = hand_pose if isinstance(hand_pose, HandPose) else HandPose.of(hand_pose)
        hand_frame = pose.frame()
        inverse = hand_frame.inverse()
        carried = world.carried_by(HAND)
        movers = [Solid.from_part(world.manipulator.hand(opening), Frame.identity(), name=HAND)]
        for name in carried:
            placed = world.parts[name]
            movers.append(Solid.from_part(placed.part, inverse @ placed.pose, name=name))
        obstacles = tuple(
            interaction_solid(world, n) if interaction and pose_uncertainty(world, n) is not None
            else Solid.from_part(p.part, p.pose, name=n)
            for n, p in world.placed_all().items() if n not in carried
        )
        return cls(world, pose, opening, tuple(movers), obstacles, Reach.of(world))

    # --- views ----------------------------------------------------------------
    @property
    def world(self) -> World:
        return self._world

    @property
    def hand_pose(self) -> HandPose:
        """Where the hand is in :attr:`world`."""
        return self._hand_pose

    @property
    def opening(self) -> float | None:
        return self._opening

    @property
    def reach(self) -> Reach:
        return self._reach

    @property
    def accuracy(self) -> float:
        """The manipulator's positioning accuracy (metres, thesis I.1)."""
        return float(self._world.manipulator.accuracy)

    @property
    def carried(self) -> tuple[str, ...]:
        """The names of the parts the hand carries (its load)."""
        return tuple(m.name for m in self._movers[1:])

    @property
    def movers(self) -> tuple[Solid, ...]:
        """The hand, then each part of its load, in the hand's frame."""
        return self._movers

    @property
    def obstacles(self) -> tuple[Solid, ...]:
        return self._obstacles

    @property
    def mover_pieces(self) -> tuple[MoverPiece, ...]:
        return self._mover_pieces

    @property
    def obstacle_pieces(self) -> tuple[ObstaclePiece, ...]:
        return self._obstacle_pieces

    @property
    def vertices(self) -> np.ndarray:
        """Every mover piece's vertices, concatenated, in the hand's frame (read-only)."""
        return self._vertices

    @property
    def piece_starts(self) -> np.ndarray:
        """Where each mover piece's vertices start in :attr:`vertices`."""
        return self._starts

    @property
    def geometry_rotations(self) -> np.ndarray:
        return self._geometry_rotations

    @property
    def geometry_translations(self) -> np.ndarray:
        return self._geometry_translations

    @property
    def obstacle_lo(self) -> np.ndarray:
        """Lower world bounds of every obstacle piece (n, 3), read-only."""
        return self._obstacle_lo

    @property
    def obstacle_hi(self) -> np.ndarray:
        return self._obstacle_hi

    @cached_property
    def lowest(self) -> float:
        """The lowest point of the hand and its load below the hand's origin (metres,
        negative below); the same at every R, since R turns about the vertical."""
        return float(self._vertices[:, 2].min())

    @cached_property
    def highest(self) -> float:
        return float(self._vertices[:, 2].max())

    @cached_property
    def radius(self) -> float:
        """The largest distance of any point of the hand and its load from the hand's
        vertical axis (metres): turning R by ``a`` moves no point further than
        ``radius * a``."""
        return float(np.hypot(self._vertices[:, 0], self._vertices[:, 1]).max())

    @cached_property
    def piece_radii(self) -> np.ndarray:
        """Per mover piece, its largest distance from the hand's vertical axis."""
        r = np.hypot(self._vertices[:, 0], self._vertices[:, 1])
        return _readonly(np.maximum.reduceat(r, self._starts))

    @cached_property
    def prism_templates(self) -> tuple:
        """Per mover piece, the reusable coal shape of its translation sweeps
        (:func:`lama.spatial.coal_adapter.prism_template`); checks use clones of them."""
        return tuple(prism_template(p.polyhedron) for p in self._mover_pieces)

    @cached_property
    def index(self) -> IntersectionIndex:
        """The obstacles behind a broad phase (for volumes that are not movers)."""
        return IntersectionIndex(self._obstacles)

    def obstacle(self, name: str) -> Solid:
        if name not in self._by_name:
            raise LamaModelError(
                f"expected an obstacle of the scene, found {name}; available: {', '.join(self._by_name) or 'none'}"
            )
        return self._by_name[name]

    def obstacle_top(self, name: str) -> float:
        """The highest point of an obstacle (metres above the table)."""
        return float(self.obstacle(name).bounds().hi[2])

    def position_uncertainty(self, name: str) -> float:
        """The declared position uncertainty of an obstacle (0 for fixtures)."""
        placed = self._world.placed(name)
        return float(placed.uncertainty.position)

    def __repr__(self) -> str:
        return (f"PathScene(movers={[m.name for m in self._movers]}, {len(self._obstacles)} obstacles, "
                f"{len(self._mover_pieces)} moving pieces)")


__all__ = ["HAND", "MoverPiece", "ObstaclePiece", "PathScene"]
