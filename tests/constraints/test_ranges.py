"""Relations compiled to ranges of legal poses (thesis III.2.3-III.2.5, III.5).

Every range must be sound: each pose drawn from it satisfies the relation when
checked on the state (lama.constraints.evaluate).  Known poses are in or out.
"""

import math

import numpy as np
import pytest

from lama.cli import example_path
from lama.constraints.evaluate import evaluate
from lama.constraints.placement import build_world
from lama.constraints.ranges import compile_relation
from lama.errors import LamaModelError
from lama.geometry.frame import Frame
from lama.read import load, loads
from lama.read.relations import read_relation
from lama.read.sexpr import parse
from lama.units import INCH

CELL = """(OBJECT (TYPE RECT) (X 1) (Y 2) (Z 0.5) (NAME B-BODY)) (PART BOX B-BODY)
(OBJECT (TYPE CYL) (RADIUS 1.2) (LENGTH 1.5) (NAME C-BODY)) (PART ROLLER C-BODY)
(TABLE (X 24) (Y 24))
(OBSTACLE WALL (TYPE RECT) (X 1) (Y 6) (Z 2) (AT 3 0 1))
(OBSTACLE WEDGE (TYPE RECT) (X 1) (Y 6) (Z 2) (AT -4 0 1.12) (ANGLES 0 (DEGREES 30) 0))
(OBSTACLE POLE (TYPE CYL) (RADIUS 0.3) (LENGTH 2) (AT 0 -8 1))
(PLACE BOX (AT 0 0 0.25))
(PLACE ROLLER (AT 0 8 1.2) (ANGLES 0 PI/2 0))
"""


@pytest.fixture(scope="module")
def world():
    m = loads(CELL, "ranges.lama")
    return build_world(m.cell, dict(m.parts))[0]


def rel(text):
    return read_relation(parse(text)[0], "INCH")


CASES = [
    ("BOX", "(AGAINST [BOX BOTTOM] [TABLE TOP])"),
    ("BOX", "(AGAINST [BOX LEFT] [TABLE TOP])"),
    ("BOX", "(AND (AGAINST [BOX BOTTOM] [TABLE TOP]) (AGAINST [BOX RIGHT] [WALL LEFT]))"),
    ("BOX", "(AND (AGAINST [BOX BOTTOM] [TABLE TOP]) (AGAINST [BOX FRONT] [WALL LEFT]))"),
    ("ROLLER", "(AGAINST [ROLLER SIDE] [TABLE TOP])"),
    ("ROLLER", "(AND (AGAINST [ROLLER SIDE] [TABLE TOP]) (AGAINST [ROLLER SIDE] [WEDGE LEFT]))"),
    ("BOX", "(LEFT-OF [BOX] [WALL])"),
    ("BOX", "(WEAK-RIGHT-OF [BOX] [WALL])"),
    ("BOX", "(ALIGNED- [BOX TOP] [TABLE TOP])"),
    ("BOX", "(ALIGNED+ [BOX TOP] [WALL TOP])"),
    ("BOX", "(ALIGNED&CENTERED [BOX BOTTOM] [WALL TOP])"),
    ("BOX", "(FACING- [BOX BOTTOM] [TABLE TOP])"),
    ("BOX", "(AND (AGAINST [BOX BOTTOM] [TABLE TOP]) (LEFT-OF [BOX] [WALL]))"),
    ("BOX", "(OR (LEFT-OF [BOX] [WALL]) (RIGHT-OF [BOX] [WALL]))"),
    ("BOX", "(NOT (LEFT-OF [BOX] [WALL]))"),
    ("BOX", "(NOT (AND (LEFT-OF [BOX] [WALL]) (WEAK-BEHIND [BOX] [WALL])))"),
    ("BOX", "(NOT (OR (LEFT-OF [BOX] [WALL]) (BEHIND [BOX] [WALL])))"),
    ("BOX", "(BETWEEN [BOX] [WALL] [WEDGE])"),
    ("BOX", "(AND (LEFT-OF [BOX] [WALL]) (OVERLAPS [BOX TOP] [TABLE TOP]))"),
    ("BOX", "(ALMOST (AGAINST [BOX BOTTOM] [TABLE TOP]) 0.01)"),
    # Every relation the repertoire has compiles (issue 11): a second AGAINST,
    # CONTACT, NOT of each kind, ALIGNED of cylinders, the motion relations.
    ("BOX", "(AND (AGAINST [BOX BOTTOM] [TABLE TOP]) (AGAINST [BOX BACK] [WALL FRONT]))"),
    ("BOX", "(CONTACT [BOX] [WALL])"),
    ("BOX", "(AND (AGAINST [BOX BOTTOM] [TABLE TOP]) (CONTACT [BOX] [WALL]))"),
    ("BOX", "(NOT (AGAINST [BOX BOTTOM] [TABLE TOP]))"),
    ("BOX", "(NOT (ALMOST (AGAINST [BOX BOTTOM] [TABLE TOP]) 0.01))"),
    ("BOX", "(NOT (ALIGNED&CENTERED [BOX BOTTOM] [WALL TOP]))"),
    ("BOX", "(NOT (OVERLAPS [BOX TOP] [WALL TOP]))"),
    ("BOX", "(NOT (CONTACT [BOX] [WALL]))"),
    ("BOX", "(NOT (BETWEEN [BOX] [WALL] [WEDGE]))"),
    ("BOX", "(NOT (OR (AGAINST [BOX BOTTOM] [TABLE TOP]) (LEFT-OF [BOX] [WALL])))"),
    ("ROLLER", "(ALIGNED+ [ROLLER] [POLE])"),
    ("ROLLER", "(ALIGNED- [ROLLER SIDE] [POLE SIDE])"),
    ("BOX", "(FREE-TO-MOVE [BOX] Z 1)"),
    ("BOX", "(FREE-TO-ROTATE [BOX] Z)"),
    ("BOX", "(AND (FREE-TO-MOVE [BOX] X) (LEFT-OF [BOX] [WALL]))"),
]


@pytest.mark.parametrize("obj, text", CASES, ids=[c[1] for c in CASES])
def test_every_pose_drawn_from_the_range_satisfies_the_relation(world, obj, text):
    relation = rel(text)
    ranges = compile_relation(relation, world, obj)
    assert not ranges.is_empty
    rng = np.random.default_rng(7)
    for _ in range(30):
        pose = ranges.sample(rng, bound=0.2)  # near the cell, where the bounds bite
        assert ranges.contains(pose)
        verdict = evaluate(relation, world.moved(obj, pose))
        assert verdict.holds, (text, verdict.detail)


def test_box_in_a_corner_is_a_line_along_the_wall(world):
    r = compile_relation(rel("(AND (AGAINST [BOX BOTTOM] [TABLE TOP]) (AGAINST [BOX RIGHT] [WALL LEFT]))"), world, "BOX")
    assert r.ranges  # the table's bands of turns that hold the wall's one turn
    for only in r.ranges:
        (theta,) = list(only.angles)
        assert theta.width == 0  # the orientation is pinned
        (box,) = only.positions.boxes
        widths = sorted(box.widths)
        assert widths[0] == 0 and widths[1] == 0 and widths[2] > 0  # a segment
        # The box's centre x is the wall's left face minus half the box: 2.5 - 0.5 in.
        pose = only.sample(np.random.default_rng(0))
        assert pose.translation[0] == pytest.approx(2.0 * INCH, abs=1e-12)
        assert pose.translation[2] == pytest.approx(0.25 * INCH, abs=1e-12)


def test_cylinder_against_two_non_perpendicular_faces_is_a_line(world):
    """Beyond thesis III.2.3: constraint planes at 60 degrees to each other."""
    r = compile_relation(rel("(AND (AGAINST [ROLLER SIDE] [TABLE TOP]) (AGAINST [ROLLER SIDE] [WEDGE LEFT]))"), world, "ROLLER")
    (only,) = r.ranges
    pose = only.sample(np.random.default_rng(3))
    axis = pose.axis(2)
    # The roller's axis is along the table's y (parallel to both planes).
    assert abs(axis[0]) < 1e-9 and abs(axis[2]) < 1e-9
    assert pose.translation[2] == pytest.approx(1.2 * INCH, abs=1e-12)
    # Every pose of the range has the same x: the line where the planes meet.
    xs = {round(only.sample(np.random.default_rng(s)).translation[0], 12) for s in range(5)}
    assert len(xs) == 1


def test_known_poses_are_in_or_out(world):
    against = compile_relation(rel("(AGAINST [BOX BOTTOM] [TABLE TOP])"), world, "BOX")
    assert against.contains(Frame.from_offset_angles((0.1, 0.05, 0.25 * INCH), (0, 0, 0.3)))
    assert not against.contains(Frame.from_offset_angles((0.1, 0.05, 0.26 * INCH), (0, 0, 0.3)))
    assert not against.contains(Frame.from_offset_angles((0.1, 0.05, 0.25 * INCH), (0.1, 0, 0)))
    # Off the table (12 in half size): out.
    assert not against.contains(Frame.from_offset_angles((13 * INCH, 0, 0.25 * INCH), (0, 0, 0)))
    left = compile_relation(rel("(LEFT-OF [BOX] [WALL])"), world, "BOX")
    assert left.contains(Frame.translation_only((0, 0, 0)))
    assert not left.contains(Frame.translation_only((2.4 * INCH, 0, 0)))


def test_fits_in_ranges_are_sound_on_the_piston():
    parts = load(example_path("piston", "parts.lama"))
    text = (f'(INCLUDE "{example_path("piston", "parts.lama")}")\n(TABLE (X 24) (Y 24))\n'
            "(PLACE PISTON (AT 0 0 0.3))\n(PLACE PISTON-PIN (AT 3 3 0.0805) (ANGLES 0 PI/2 0))\n")
    m = loads(text, "fits.lama")
    world = build_world(m.cell, dict(m.parts))[0]
    rng = np.random.default_rng(11)
    for text in ("(FITS-IN [PISTON-PIN] [PISTON PIN-HOLE])",
                 "(PARTLY (FITS-IN [PISTON-PIN] [PISTON PIN-HOLE]))",
                 "(PARTLY (FITS-IN [PISTON-PIN] [PISTON PIN-HOLE]) 0.25)"):
        relation = rel(text)
        ranges = compile_relation(relation, world, "PISTON-PIN")
        assert len(ranges.ranges) == 2  # either end first
        for _ in range(20):
            pose = ranges.sample(rng, bound=0.2)
            assert evaluate(relation, world.moved("PISTON-PIN", pose)).holds, text
    _ = parts


def test_relations_that_are_not_ranges_say_so(world):
    with pytest.raises(LamaModelError, match="lama query"):
        compile_relation(rel("(NOT (FACING+ [BOX TOP] UP))"), world, "BOX")
    with pytest.raises(LamaModelError, match="lama query"):
        compile_relation(rel("(FREE-TO-ROTATE [BOX] [WALL LEFT])"), world, "BOX")


def test_incompatible_relations_give_an_empty_range(world):
    r = compile_relation(rel("(AND (AGAINST [BOX BOTTOM] [TABLE TOP]) (AGAINST [BOX TOP] [TABLE TOP]))"), world, "BOX")
    assert r.is_empty
    _ = math
