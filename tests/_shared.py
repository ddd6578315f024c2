"""What every test package shares: a world built from cell text, a one-block
cell, a random rotation, and coal shapes made without LAMA's collision
decisions (no broad phase, no box detection, no depth threshold), for the
independent checks."""

from __future__ import annotations

import numpy as np

from lama.constraints.placement import build_world
from lama.read.model import loads
from lama.spatial.coal_adapter import convex

#: A cell of one block on the table (1 x 0.5 x 0.8 in, its top at 0.8 in, placed
#: within 0.01 in): the cell the trial's and ``lama run``'s tests run programs on.
BLOCK_CELL = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001))
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT 0 0 0.4) (UNCERTAINTY (POSITION 0.01)))
"""


def world_from(text: str, file: str | None = None):
    """The world of a cell written as text (``file`` names it for INCLUDE and for
    error positions)."""
    model = loads(text) if file is None else loads(text, file=file)
    return build_world(model.cell, dict(model.parts))[0]


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A random proper rotation drawn from ``rng``: the Q of a normal matrix's QR,
    its columns' signs fixed by R's diagonal, a reflection turned into a rotation."""
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] = -q[:, 0]
    return q


def coal_convex(poly):
    """A convex polyhedron as a plain coal.Convex of its own faces
    (:func:`lama.spatial.coal_adapter.convex`, whose strips coal accepts for
    faces of any size; checked against analytic distances in
    tests/spatial/test_coal_adapter.py)."""
    return convex(poly.vertices, poly.faces)
