"""Order relations on point, face and solid arguments (thesis III.4 (10)-(11),
LANGUAGE.md 5: "a point feature's ([PEG CENTER]) [extreme] is the point itself").

The cell (tests/data/relations/order.lama), worked by hand, in inches:

    thing          x             y             z
    [CUBE]         -0.5 .. 0.5   -0.5 .. 0.5   0 .. 1
    [CUBE CENTER]  0             0             0.5
    [CUBE TOP]     -0.5 .. 0.5   -0.5 .. 0.5   1
    [CUBE LEFT]    -0.5          -0.5 .. 0.5   0 .. 1
    [DOT]          0.2 .. 0.4    0.1 .. 0.3    1.5 .. 1.7
    [DOT CENTER]   0.3           0.2           1.6
    [DOT BOTTOM]   0.2 .. 0.4    0.1 .. 0.3    1.5

A LEFT-OF B misses by max(0, A's max - B's min); A RIGHT-OF B by max(0, B's
max - A's min); WEAK-LEFT-OF by max(0, A's min - B's min); WEAK-RIGHT-OF by
max(0, B's max - A's max); likewise along y (IN-FRONT-OF / BEHIND) and z
(BELOW / ABOVE).
"""

from pathlib import Path

import numpy as np
import pytest

from lama.constraints.evaluate import evaluate
from lama.constraints.placement import build_world
from lama.constraints.ranges import compile_relation
from lama.geometry.frame import Frame
from lama.read import load
from lama.read.relations import read_relation
from lama.read.sexpr import parse
from lama.units import INCH

DATA = Path(__file__).resolve().parents[1] / "data" / "relations"

#: (relation, holds, miss in inches) -- each worked from the table above.
CASES = [
    ("(LEFT-OF [CUBE CENTER] [DOT CENTER])", True, 0.0),      # 0 <= 0.3
    ("(LEFT-OF [CUBE] [DOT])", False, 0.3),                   # 0.5 - 0.2
    ("(LEFT-OF [CUBE TOP] [DOT CENTER])", False, 0.2),        # 0.5 - 0.3
    ("(LEFT-OF [CUBE LEFT] [DOT CENTER])", True, 0.0),        # -0.5 <= 0.3
    ("(LEFT-OF [CUBE CENTER] [DOT])", True, 0.0),             # 0 <= 0.2
    ("(RIGHT-OF [DOT CENTER] [CUBE CENTER])", True, 0.0),     # 0.3 >= 0
    ("(RIGHT-OF [DOT] [CUBE])", False, 0.3),                  # 0.5 - 0.2
    ("(RIGHT-OF [DOT BOTTOM] [CUBE CENTER])", True, 0.0),     # 0.2 >= 0
    ("(IN-FRONT-OF [CUBE CENTER] [DOT CENTER])", True, 0.0),  # 0 <= 0.2
    ("(IN-FRONT-OF [CUBE] [DOT])", False, 0.4),               # 0.5 - 0.1
    ("(IN-FRONT-OF [CUBE CENTER] [DOT BOTTOM])", True, 0.0),  # 0 <= 0.1
    ("(BEHIND [DOT CENTER] [CUBE CENTER])", True, 0.0),       # 0.2 >= 0
    ("(BEHIND [DOT] [CUBE])", False, 0.4),                    # 0.5 - 0.1
    ("(BEHIND [DOT CENTER] [CUBE TOP])", False, 0.3),         # 0.5 - 0.2
    ("(BELOW [CUBE CENTER] [DOT CENTER])", True, 0.0),        # 0.5 <= 1.6
    ("(BELOW [CUBE TOP] [DOT BOTTOM])", True, 0.0),           # 1 <= 1.5
    ("(BELOW [DOT CENTER] [CUBE TOP])", False, 0.6),          # 1.6 - 1
    ("(ABOVE [DOT CENTER] [CUBE CENTER])", True, 0.0),        # 1.6 >= 0.5
    ("(ABOVE [CUBE CENTER] [DOT])", False, 1.2),              # 1.7 - 0.5
    ("(ABOVE [DOT BOTTOM] [CUBE TOP])", True, 0.0),           # 1.5 >= 1
    ("(WEAK-LEFT-OF [CUBE CENTER] [DOT CENTER])", True, 0.0),  # 0 <= 0.3
    ("(WEAK-LEFT-OF [CUBE] [DOT])", True, 0.0),               # -0.5 <= 0.2
    ("(WEAK-LEFT-OF [DOT] [CUBE CENTER])", False, 0.2),       # 0.2 - 0
    ("(WEAK-LEFT-OF [DOT CENTER] [CUBE])", False, 0.8),       # 0.3 - -0.5
    ("(WEAK-RIGHT-OF [DOT CENTER] [CUBE CENTER])", True, 0.0),  # 0.3 >= 0
    ("(WEAK-RIGHT-OF [CUBE] [DOT])", True, 0.0),              # 0.5 >= 0.4
    ("(WEAK-RIGHT-OF [CUBE CENTER] [DOT])", False, 0.4),      # 0.4 - 0
    ("(WEAK-RIGHT-OF [CUBE TOP] [DOT CENTER])", True, 0.0),   # 0.5 >= 0.3
    ("(WEAK-IN-FRONT-OF [CUBE CENTER] [DOT CENTER])", True, 0.0),
    ("(WEAK-IN-FRONT-OF [DOT] [CUBE])", False, 0.6),          # 0.1 - -0.5
    ("(WEAK-IN-FRONT-OF [CUBE TOP] [DOT BOTTOM])", True, 0.0),  # -0.5 <= 0.1
    ("(WEAK-BEHIND [DOT CENTER] [CUBE CENTER])", True, 0.0),
    ("(WEAK-BEHIND [DOT] [CUBE])", False, 0.2),               # 0.5 - 0.3
    ("(WEAK-BEHIND [DOT CENTER] [CUBE TOP])", False, 0.3),    # 0.5 - 0.2
    ("(WEAK-BELOW [CUBE CENTER] [DOT CENTER])", True, 0.0),
    ("(WEAK-BELOW [DOT] [CUBE])", False, 1.5),                # 1.5 - 0
    ("(WEAK-BELOW [CUBE TOP] [DOT])", True, 0.0),             # 1 <= 1.5
    ("(WEAK-ABOVE [DOT CENTER] [CUBE CENTER])", True, 0.0),
    ("(WEAK-ABOVE [CUBE] [DOT])", False, 0.7),                # 1.7 - 1
    ("(WEAK-ABOVE [CUBE CENTER] [DOT BOTTOM])", False, 1.0),  # 1.5 - 0.5
]


@pytest.fixture(scope="module")
def world():
    m = load(DATA / "order.lama")
    return build_world(m.cell, dict(m.parts))[0]


def rel(text):
    return read_relation(parse(text)[0], "INCH")


@pytest.mark.parametrize("text, holds, miss", CASES, ids=[c[0] for c in CASES])
def test_order_relations_compare_points_faces_and_solids(world, text, holds, miss):
    v = evaluate(rel(text), world)
    assert v.holds is holds, (text, v.detail)
    assert v.residual == pytest.approx(miss * INCH, abs=1e-12)


POINT_RANGES = [
    # (relation compiled for CUBE, the bound on CUBE's centre x or z, the axis, upper bound?)
    ("(LEFT-OF [CUBE CENTER] [DOT CENTER])", 0.3, 0, True),
    ("(RIGHT-OF [CUBE CENTER] [DOT])", 0.4, 0, False),
    ("(BELOW [CUBE CENTER] [DOT BOTTOM])", 1.5, 2, True),
    ("(WEAK-BEHIND [DOT CENTER] [CUBE CENTER])", 0.2, 1, True),  # CUBE second: its centre's y <= 0.2
]


@pytest.mark.parametrize("text, bound, axis, upper", POINT_RANGES, ids=[c[0] for c in POINT_RANGES])
def test_the_range_of_a_point_feature_bounds_the_point_itself(world, text, bound, axis, upper):
    """Exact for a point: the centre just inside the bound is in the range at any
    turn, just outside it is not (the whole cube's extremes would have given a
    bound 0.866 in further in)."""
    ranges = compile_relation(rel(text), world, "CUBE")
    (r,) = ranges.ranges
    assert not r.inner
    inside = np.zeros(3)
    inside[axis] = (bound - 0.001) if upper else (bound + 0.001)
    outside = inside.copy()
    outside[axis] = (bound + 0.001) if upper else (bound - 0.001)
    for angles in ((0, 0, 0), (0.3, 1.1, -2.0)):
        assert ranges.contains(Frame.from_offset_angles(inside * INCH, angles))
        assert not ranges.contains(Frame.from_offset_angles(outside * INCH, angles))
    rng = np.random.default_rng(5)
    relation = rel(text)
    for _ in range(20):
        pose = ranges.sample(rng, bound=0.1)
        assert evaluate(relation, world.moved("CUBE", pose)).holds


def test_not_of_a_point_order_relation_is_its_exact_complement(world):
    ranges = compile_relation(rel("(NOT (LEFT-OF [CUBE CENTER] [DOT CENTER]))"), world, "CUBE")
    assert ranges.contains(Frame.translation_only((0.301 * INCH, 0, 0)))
    assert not ranges.contains(Frame.translation_only((0.299 * INCH, 0, 0)))
