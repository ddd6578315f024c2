"""What every test package shares: a world built from cell text, and raw coal
shapes made without LAMA's own collision code (for the independent checks)."""

from __future__ import annotations

import coal
import numpy as np

from lama.constraints.placement import build_world
from lama.read.model import loads


def world_from(text: str, file: str | None = None):
    """The world of a cell written as text (``file`` names it for INCLUDE and for
    error positions)."""
    model = loads(text) if file is None else loads(text, file=file)
    return build_world(model.cell, dict(model.parts))[0]


def coal_convex(poly) -> coal.Convex:
    """A convex polyhedron as a raw coal.Convex (its own faces, fanned)."""
    points = coal.StdVec_Vec3s()
    points.extend(list(np.ascontiguousarray(poly.vertices, dtype=float)))
    tris = coal.StdVec_Triangle()
    for f in poly.faces:  # a zig-zag strip: coal limits a vertex's neighbours
        left, right = 0, len(f) - 1
        while right - left >= 2:
            tris.append(coal.Triangle(f[left], f[left + 1], f[right]))
            left += 1
            if right - left >= 2:
                tris.append(coal.Triangle(f[left], f[right - 1], f[right]))
                right -= 1
    return coal.Convex(points, tris)
