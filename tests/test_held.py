"""Start states the cell can say: (HELD-BY HAND), (CLAMPED-BY VISE), (START ...)."""

import pytest

from lama.constraints.placement import build_world
from lama.errors import LamaModelError
from lama.llama import read_program, run_program
from lama.read import loads
from lama.sim.physics.constants import CLAMP_FORCE, GRIP_FORCE
from lama.sim.registry import build_backend
from lama.sim.start import nominal_start
from lama.units import INCH

CELL = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(OBJECT (TYPE RECT) (X 0.5) (Y 0.8) (Z 0.5) (NAME JAWED-BODY))
(PART JAWED JAWED-BODY)
(MANIPULATOR LITTLE-ROBOT (START (X 0) (Y 0) (Z 2.8) (R 0) (G 1.0)))
(TABLE (X 24) (Y 24))
(VISE (AT 0 -6) (OPENING 0.8))
(PLACE BLOCK (AT 0 0 3) (HELD-BY HAND))
(PLACE JAWED (AT 0 -6 1.5) (CLAMPED-BY VISE))
"""


def test_a_held_part_moves_with_the_hand_from_the_declared_start():
    model = loads(CELL, "held.lama")
    world, _ = build_world(model.cell, dict(model.parts))
    assert world.parts["BLOCK"].holder == "HAND" and world.parts["JAWED"].holder == "VISE"
    assert dict(world.manipulator.start)["Z"] == pytest.approx(2.8 * INCH)
    backend = build_backend("kinematic", nominal_start(world))
    # The grip and the vise squeeze what they hold from the start, as the physical backend's do.
    assert backend.forces().g == GRIP_FORCE and backend.forces().vg == CLAMP_FORCE
    run_program(read_program("(UNITS INCH)\n(CHANGE Z BY 1)\n", "up.llama"), backend)
    assert backend.world.parts["BLOCK"].pose.translation[2] == pytest.approx(4.0 * INCH, abs=1e-9)
    assert backend.world.parts["JAWED"].pose.translation[2] == pytest.approx(1.5 * INCH, abs=1e-12)


def test_holder_forms_are_checked():
    bad = CELL.replace("(HELD-BY HAND)", "(HELD-BY VISE)")
    with pytest.raises(LamaModelError) as e:
        loads(bad, "bad.lama")
    assert "(HELD-BY HAND)" in e.value.message and e.value.span.line == 9
    bad = CELL.replace("(START (X 0) (Y 0) (Z 2.8) (R 0) (G 1.0))", "(START (Q 1))")
    with pytest.raises(LamaModelError) as e:
        loads(bad, "bad.lama")
    assert "START" in e.value.message
