"""Hand poses, the manipulator's reach, and paths (thesis IV.7).

The Little Robot moves its hand along X, Y and Z and turns it about the vertical
(R); it has no other rotation (thesis I.1, appendix 1).  A :class:`HandPose` is
those four numbers; a :class:`Path` is a tuple of them that the hand visits in
order along straight segments (R interpolated linearly with the position), with
its load -- whatever the world attaches to the HAND -- carried along.  Both are
frozen values.

Plain values: checking a path against a world is IV.7.1's computation, the
volume swept by the hand and its load along each segment intersected with the
rest of the cell, in :mod:`lama.paths.segment` (:func:`~lama.paths.segment.check_path`
on a scene, :func:`~lama.paths.segment.check_path_in` on a world).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterator

import numpy as np

from lama.geometry.frame import Frame, rot_z
from lama.paths.tolerances import ANGLE_EPS, POSE_EPS, R_LIMITS
from lama.spatial.world import World
from lama.tolerances import DIRECTION_EPS


@dataclass(frozen=True, slots=True)
class HandPose:
    """The hand's frame: origin ``(x, y, z)`` (metres, the point between the
    fingertips) and rotation ``r`` (radians) about the table's z axis."""

    x: float
    y: float
    z: float
    r: float = 0.0

    def __post_init__(self):
        for name in ("x", "y", "z", "r"):
            v = float(getattr(self, name))
            if not math.isfinite(v):
                raise ValueError(f"expected a finite {name} for a hand pose, got {v}")
            object.__setattr__(self, name, v)

    # --- constructors -------------------------------------------------------
    @classmethod
    def of(cls, frame: Frame) -> "HandPose":
        """The pose of a frame that is a rotation about z and a translation.

        Raises ValueError for a frame that tilts: the Little Robot cannot reach it.
        """
        r = frame.rotation
        if abs(r[2, 2] - 1.0) > DIRECTION_EPS or abs(r[0, 2]) > DIRECTION_EPS or abs(r[1, 2]) > DIRECTION_EPS:
            raise ValueError(
                "expected a hand frame turned only about the vertical (the Little Robot's R), "
                f"found one whose z axis is ({r[0, 2]:.6g}, {r[1, 2]:.6g}, {r[2, 2]:.6g})"
            )
        t = frame.translation
        return cls(float(t[0]), float(t[1]), float(t[2]), math.atan2(r[1, 0], r[0, 0]))

    # --- views ----------------------------------------------------------------
    def frame(self) -> Frame:
        return Frame(rot_z(self.r), (self.x, self.y, self.z), check=False)

    @property
    def position(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z])

    def moved(self, x: float | None = None, y: float | None = None, z: float | None = None, r: float | None = None) -> "HandPose":
        """This pose with the given coordinates replaced."""
        return HandPose(self.x if x is None else x, self.y if y is None else y, self.z if z is None else z, self.r if r is None else r)

    def distance(self, other: "HandPose") -> float:
        """Straight-line distance between the two positions (metres)."""
        return float(np.linalg.norm(self.position - other.position))

    def same(self, other: "HandPose") -> bool:
        """Whether the two are the same pose within :data:`POSE_EPS` and :data:`ANGLE_EPS`."""
        return self.distance(other) <= POSE_EPS and abs(self.r - other.r) <= ANGLE_EPS

    def interpolate(self, other: "HandPose", s: float) -> "HandPose":
        """The pose at fraction ``s`` of the straight segment to ``other`` (R linear)."""
        return HandPose(
            self.x + s * (other.x - self.x),
            self.y + s * (other.y - self.y),
            self.z + s * (other.z - self.z),
            self.r + s * (other.r - self.r),
        )

    def as_tuple(self) -> tuple[float, float, float, float]:
        return (self.x, self.y, self.z, self.r)


@dataclass(frozen=True, slots=True)
class Reach:
    """Where the hand can go: a box of positions of the hand's origin and a range of R.

    From the cell's ``(REACH (xmin ymin zmin) (xmax ymax zmax))``, or, when it
    gives none, the table's extent in x and y and 0 to
    :data:`~lama.spatial.world.DEFAULT_REACH_HEIGHT` in z
    (:meth:`lama.spatial.world.World.reach_box`); R in
    :data:`~lama.paths.tolerances.R_LIMITS`.
    """

    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    r: tuple[float, float] = R_LIMITS

    @classmethod
    def of(cls, world: World) -> "Reach":
        """The world's reach box (:meth:`lama.spatial.world.World.reach_box`) and :data:`R_LIMITS`."""
        return cls(*world.reach_box())

    def violations(self, pose: HandPose) -> tuple[str, ...]:
        """Which axes of ``pose`` are out of reach: e.g. ``("Z above 0.3048 m",)``."""
        out = []
        for axis, v, lo, hi in zip("XYZ", pose.as_tuple()[:3], self.lo, self.hi):
            if v < lo - POSE_EPS:
                out.append(f"{axis} below {lo:.6g} m")
            elif v > hi + POSE_EPS:
                out.append(f"{axis} above {hi:.6g} m")
        if pose.r < self.r[0] - ANGLE_EPS:
            out.append(f"R below {self.r[0]:.6g} rad")
        elif pose.r > self.r[1] + ANGLE_EPS:
            out.append(f"R above {self.r[1]:.6g} rad")
        return tuple(out)

    def contains(self, pose: HandPose) -> bool:
        return not self.violations(pose)


@dataclass(frozen=True)
class Path:
    """Hand poses visited in order along straight segments, the load attached.

    ``opening`` is the hand's opening between its fingers (metres; ``None``:
    fully open) along the whole path -- it fixes the fingers' place and so the
    volume the hand sweeps.  A path has at least one waypoint; one waypoint is
    the empty motion.
    """

    waypoints: tuple[HandPose, ...]
    opening: float | None = None

    def __post_init__(self):
        wps = tuple(self.waypoints)
        if not wps:
            raise ValueError("expected at least one waypoint in a path")
        if not all(isinstance(w, HandPose) for w in wps):
            raise ValueError("expected every waypoint of a path to be a HandPose")
        object.__setattr__(self, "waypoints", wps)

    @classmethod
    def straight(cls, start: HandPose, goal: HandPose, opening: float | None = None) -> "Path":
        return cls((start, goal), opening)

    # --- views ----------------------------------------------------------------
    @property
    def start(self) -> HandPose:
        return self.waypoints[0]

    @property
    def goal(self) -> HandPose:
        return self.waypoints[-1]

    def segments(self) -> Iterator[tuple[HandPose, HandPose]]:
        for a, b in zip(self.waypoints, self.waypoints[1:]):
            yield a, b

    def length(self) -> float:
        """The distance the hand's origin travels (metres)."""
        return float(sum(a.distance(b) for a, b in self.segments()))

    def turn(self) -> float:
        """The total rotation of R along the path (radians)."""
        return float(sum(abs(b.r - a.r) for a, b in self.segments()))

    def __len__(self) -> int:
        return len(self.waypoints)

    def simplified(self) -> "Path":
        """The same motion without repeated waypoints and without the inner
        waypoints of straight runs (consecutive segments in one direction with
        no turn of R, whose swept volumes are exactly the run's)."""
        kept: list[HandPose] = []
        for w in self.waypoints:
            if kept and kept[-1].same(w):
                continue
            if len(kept) >= 2 and _continues(kept[-2], kept[-1], w):
                kept[-1] = w
                continue
            kept.append(w)
        return Path(tuple(kept), self.opening)


def _continues(a: HandPose, b: HandPose, c: HandPose) -> bool:
    """Whether b -> c goes on in a -> b's direction with no turn of R."""
    if abs(a.r - b.r) > ANGLE_EPS or abs(b.r - c.r) > ANGLE_EPS:
        return False
    u, v = b.position - a.position, c.position - b.position
    nu, nv = np.linalg.norm(u), np.linalg.norm(v)
    if nu <= POSE_EPS or nv <= POSE_EPS:
        return False
    return bool(np.linalg.norm(np.cross(u / nu, v / nv)) <= DIRECTION_EPS and float(u @ v) > 0.0)


__all__ = ["HandPose", "Path", "Reach"]
