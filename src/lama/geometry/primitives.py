"""Primitive solids and their named features (thesis II.2.1, LANGUAGE.md 3).

Two shapes, each positive (material) or negative (a hole or cut-out):

- :class:`Cuboid` -- ``RECT`` / ``RECT-HOLE``; X, Y, Z are full edge lengths.
- :class:`Cylinder` -- ``CYL`` / ``CYL-HOLE``; RADIUS, LENGTH along local z, and
  the number of SIDES of its polyhedral model (default 8, the thesis's octagon).

Every primitive's frame is at its centre.  Constraints treat a cylinder as a
true cylinder of RADIUS (thesis III.2); its polyhedral model is an *inner*
approximation of the material: a ``CYL``'s n-gon is inscribed in its circle, a
``CYL-HOLE``'s n-gon circumscribes it (apothem = RADIUS), so a fit decided on the
polyhedra never passes where the true solids would not.  The n-gon has a flat
facing +x (vertices at odd multiples of pi/n).

Faces (by local axis): TOP +z, BOTTOM -z, RIGHT +x, LEFT -x, BACK +y, FRONT -y;
a cylinder has TOP, BOTTOM and its curved SIDE; CENTER is the frame origin.
A face feature's frame has its origin at the face centre and its z axis along
the outward normal of the primitive's volume.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Union

import numpy as np

from lama.geometry.convex import ConvexPolyhedron, box_polyhedron, prism
from lama.geometry.frame import Frame, rot_x, rot_y
from lama.tolerances import CYLINDER_SAGITTA

# Rotation taking a face frame's z to each face's outward normal.
_FACE_ROTATIONS = {
    "TOP": np.eye(3),
    "BOTTOM": rot_x(math.pi),
    "RIGHT": rot_y(math.pi / 2),
    "LEFT": rot_y(-math.pi / 2),
    "BACK": rot_x(-math.pi / 2),
    "FRONT": rot_x(math.pi / 2),
}
_FACE_AXIS = {"TOP": 2, "BOTTOM": 2, "RIGHT": 0, "LEFT": 0, "BACK": 1, "FRONT": 1}
_FACE_SIGN = {"TOP": 1, "BOTTOM": -1, "RIGHT": 1, "LEFT": -1, "BACK": 1, "FRONT": -1}

CUBOID_FACES = ("TOP", "BOTTOM", "LEFT", "RIGHT", "FRONT", "BACK")
CYLINDER_FACES = ("TOP", "BOTTOM", "SIDE")


@dataclass(frozen=True, slots=True)
class Face:
    """A flat face.  ``frame``: origin at the face centre, z the outward normal.

    ``half_extent`` is (hu, hv), the half sizes along the face frame's x and y for
    a rectangle; for a disc (a cylinder's end) ``radius`` is set instead.
    """

    name: str
    frame: Frame
    half_extent: tuple[float, float] = (0.0, 0.0)
    radius: float = 0.0

    @property
    def normal(self) -> np.ndarray:
        return self.frame.axis(2)

    @property
    def center(self) -> np.ndarray:
        return self.frame.translation

    @property
    def kind(self) -> str:
        return "FACE"

    def transformed(self, frame: Frame) -> "Face":
        return Face(self.name, frame @ self.frame, self.half_extent, self.radius)


@dataclass(frozen=True, slots=True)
class CurvedSide:
    """A cylinder's curved side: the axis is ``frame``'s z, through its origin."""

    name: str
    frame: Frame
    radius: float
    half_length: float

    @property
    def axis(self) -> np.ndarray:
        return self.frame.axis(2)

    @property
    def kind(self) -> str:
        return "SIDE"

    def transformed(self, frame: Frame) -> "CurvedSide":
        return CurvedSide(self.name, frame @ self.frame, self.radius, self.half_length)


@dataclass(frozen=True, slots=True)
class Center:
    """The origin of a primitive's or part's frame."""

    name: str
    frame: Frame

    @property
    def kind(self) -> str:
        return "CENTER"

    def transformed(self, frame: Frame) -> "Center":
        return Center(self.name, frame @ self.frame)


Feature = Union[Face, CurvedSide, Center]


@dataclass(frozen=True)
class Cuboid:
    """A rectangular solid of full edge lengths x, y, z centred on its frame."""

    x: float
    y: float
    z: float
    negative: bool = False

    def __post_init__(self):
        for name, v in (("X", self.x), ("Y", self.y), ("Z", self.z)):
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"expected a positive {name}, found {v}")

    @property
    def type_name(self) -> str:
        return "RECT-HOLE" if self.negative else "RECT"

    @property
    def half(self) -> np.ndarray:
        return np.array([self.x, self.y, self.z]) / 2.0

    def true_volume(self) -> float:
        return self.x * self.y * self.z

    def polyhedral_volume(self) -> float:
        return self.true_volume()

    def true_bounds(self) -> np.ndarray:
        return np.vstack([-self.half, self.half])

    @cached_property
    def polyhedron(self) -> ConvexPolyhedron:
        return box_polyhedron(-self.half, self.half)

    def fine_polyhedron(self, sagitta: float = CYLINDER_SAGITTA) -> ConvexPolyhedron:
        """The solid for collision and physics: a cuboid is exact already."""
        return self.polyhedron

    def face_names(self) -> tuple[str, ...]:
        return CUBOID_FACES

    def feature(self, name: str) -> Feature | None:
        if name == "CENTER":
            return Center(name, Frame.identity())
        if name not in _FACE_AXIS:
            return None
        axis = _FACE_AXIS[name]
        centre = np.zeros(3)
        centre[axis] = _FACE_SIGN[name] * self.half[axis]
        rot = _FACE_ROTATIONS[name]
        frame = Frame(rot, centre, check=False)
        # Half extents along the face frame's x and y, read off the rotated axes.
        hu = float(np.abs(rot[:, 0]) @ self.half)
        hv = float(np.abs(rot[:, 1]) @ self.half)
        return Face(name, frame, (hu, hv))

    def feature_names(self) -> tuple[str, ...]:
        return CUBOID_FACES + ("CENTER",)


@dataclass(frozen=True)
class Cylinder:
    """A cylinder of ``radius`` and ``length`` along local z, centred on its frame."""

    radius: float
    length: float
    sides: int = 8
    negative: bool = False

    def __post_init__(self):
        if not (self.radius > 0 and math.isfinite(self.radius)):
            raise ValueError(f"expected a positive RADIUS, found {self.radius}")
        if not (self.length > 0 and math.isfinite(self.length)):
            raise ValueError(f"expected a positive LENGTH, found {self.length}")
        if not (isinstance(self.sides, int) and self.sides >= 3):
            raise ValueError(f"expected SIDES to be an integer of at least 3, found {self.sides}")

    @property
    def type_name(self) -> str:
        return "CYL-HOLE" if self.negative else "CYL"

    @property
    def polygon_radius(self) -> float:
        """Distance from the axis to the n-gon's vertices."""
        return self.polygon_radius_for(self.sides)

    def polygon_radius_for(self, sides: int) -> float:
        if self.negative:  # circumscribed: apothem = radius
            return self.radius / math.cos(math.pi / sides)
        return self.radius  # inscribed

    def polygon(self, sides: int | None = None) -> np.ndarray:
        """The n-gon's vertices (counter-clockwise), a flat facing +x."""
        n = self.sides if sides is None else sides
        rv = self.polygon_radius_for(n)
        ang = (2.0 * np.arange(n) + 1.0) * math.pi / n
        return np.column_stack([rv * np.cos(ang), rv * np.sin(ang)])

    def true_volume(self) -> float:
        return math.pi * self.radius**2 * self.length

    def polyhedral_volume(self) -> float:
        n = self.sides
        if self.negative:
            area = n * self.radius**2 * math.tan(math.pi / n)
        else:
            area = 0.5 * n * self.radius**2 * math.sin(2.0 * math.pi / n)
        return area * self.length

    def true_bounds(self) -> np.ndarray:
        h = np.array([self.radius, self.radius, self.length / 2.0])
        return np.vstack([-h, h])

    @cached_property
    def polyhedron(self) -> ConvexPolyhedron:
        return self.polyhedron_with(self.sides)

    def polyhedron_with(self, sides: int) -> ConvexPolyhedron:
        return prism(self.polygon(sides), -self.length / 2.0, self.length / 2.0)

    def sides_for_sagitta(self, sagitta: float) -> int:
        """Fewest sides (a multiple of ``self.sides``) whose inscribed polygon
        lies within ``sagitta`` of the true circle."""
        n = self.sides
        while self.radius * (1.0 - math.cos(math.pi / n)) > sagitta:
            n += self.sides
        return n

    def fine_polyhedron(self, sagitta: float = CYLINDER_SAGITTA) -> ConvexPolyhedron:
        """The solid for collision and physics.

        A hole keeps its circumscribed n-gon exactly (LANGUAGE.md 3); a positive
        cylinder becomes an inscribed polygon within ``sagitta`` of the circle.
        """
        if self.negative:
            return self.polyhedron
        return self.polyhedron_with(self.sides_for_sagitta(sagitta))

    def fine_sagitta(self, sagitta: float = CYLINDER_SAGITTA) -> float:
        """The largest distance of :meth:`fine_polyhedron` inside the true solid."""
        if self.negative:
            return 0.0
        n = self.sides_for_sagitta(sagitta)
        return self.radius * (1.0 - math.cos(math.pi / n))

    def face_names(self) -> tuple[str, ...]:
        return CYLINDER_FACES

    def feature(self, name: str) -> Feature | None:
        h = self.length / 2.0
        if name == "CENTER":
            return Center(name, Frame.identity())
        if name == "TOP":
            return Face(name, Frame(None, (0.0, 0.0, h), check=False), radius=self.radius)
        if name == "BOTTOM":
            return Face(name, Frame(_FACE_ROTATIONS["BOTTOM"], (0.0, 0.0, -h), check=False), radius=self.radius)
        if name == "SIDE":
            return CurvedSide(name, Frame.identity(), self.radius, h)
        return None

    def feature_names(self) -> tuple[str, ...]:
        return CYLINDER_FACES + ("CENTER",)


Primitive = Union[Cuboid, Cylinder]
