"""What every test package shares: a world built from cell text, and coal shapes
made without LAMA's collision decisions (no broad phase, no box detection, no
depth threshold), for the independent checks."""

from __future__ import annotations

from lama.constraints.placement import build_world
from lama.read.model import loads
from lama.spatial.coal_adapter import convex


def world_from(text: str, file: str | None = None):
    """The world of a cell written as text (``file`` names it for INCLUDE and for
    error positions)."""
    model = loads(text) if file is None else loads(text, file=file)
    return build_world(model.cell, dict(model.parts))[0]


def coal_convex(poly):
    """A convex polyhedron as a plain coal.Convex of its own faces
    (:func:`lama.spatial.coal_adapter.convex`, whose strips coal accepts for
    faces of any size; checked against analytic distances in
    tests/spatial/test_coal_adapter.py)."""
    return convex(poly.vertices, poly.faces)
