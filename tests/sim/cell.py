"""The cell the backend suites run in, read with lama.read.loads, and the backends.

A 24 x 24 in table; BLOCK, 1.0 x 0.5 x 0.8 in, standing at the centre; a WALL
to the left; a RAMP to the right (a slab tilted 20 degrees, rising to +x); a
vise at (0, -6) with a PIN-BLOCK between its jaws.  Every backend factory takes
(world, start axis positions) and returns a ManipulatorBackend.
"""

from __future__ import annotations

from functools import lru_cache

import pytest

from lama.constraints.placement import build_world
from lama.read import loads
from lama.sim.kinematic import KinematicBackend

INCH = 0.0254

CELL = """
(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(OBJECT (TYPE RECT) (X 0.6) (Y 0.6) (Z 0.6) (NAME CUBE-BODY))
(PART CUBE CUBE-BODY)
(OBJECT (TYPE RECT) (X 0.5) (Y 0.8) (Z 0.5) (NAME CLAMPED-BODY))
(PART CLAMPED CLAMPED-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001))
(TABLE (X 24) (Y 24))
(VISE (AT 0 -6) (JAW-LENGTH 1.5) (MAX-OPENING 2.0))
(PLACE BLOCK (AT 0 0 0.4))
(PLACE CUBE (AT 0 4 0.3))
(PLACE CLAMPED (AT 0 -6.3 1.25))
(OBSTACLE WALL (TYPE RECT) (X 0.5) (Y 4) (Z 2) (AT -4 0 1))
(OBSTACLE RAMP (TYPE RECT) (X 4) (Y 4) (Z 0.2) (AT 5 0 0.8) (ANGLES 0 (DEGREES -20) 0))
"""


@lru_cache(maxsize=1)
def world():
    model = loads(CELL, "cell.lama")
    w, _ = build_world(model.cell, dict(model.parts))
    return w


def kinematic(world, start):
    return KinematicBackend(world, start)


#: Every backend the behavioural suite runs on; a physical one joins this list.
BACKENDS = [pytest.param(kinematic, id="kinematic")]


def inches(**axes):
    """Start positions: lengths given in inches, R in radians."""
    return {k: (v if k in ("R", "VRY") else v * INCH) for k, v in axes.items()}
