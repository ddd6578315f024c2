"""Geometry: frames (AT arrays), primitives, part trees, meshes, convex pieces.

The lowest modelling layer (DESIGN.md layer 1); it imports nothing above
``lama.errors``, ``lama.tolerances`` and ``lama.units``.
"""

from lama.geometry.frame import Frame
from lama.geometry.primitives import Cylinder, Cuboid, Primitive, Face, CurvedSide, Center, Feature

__all__ = ["Center", "CurvedSide", "Cuboid", "Cylinder", "Face", "Feature", "Frame", "Primitive"]
