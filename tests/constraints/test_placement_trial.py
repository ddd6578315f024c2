"""The defects a docs-only user trial of placement by constraints found (issue
11's trial; cells under tests/data/placement/trial/, as the trial wrote them).

Each test failed before its fix.  Placements are judged independently of the
solver: every relation re-evaluated on the state, collisions on raw coal.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from lama.constraints.evaluate import evaluate
from lama.constraints.placement import NoPlacement, build_world
from lama.errors import LamaModelError
from lama.read import load, loads
from lama.read.relations import read_relation
from lama.read.sexpr import parse
from lama.tolerances import RANGE_MARGIN, RELATION_LENGTH_EPS
from lama.units import INCH

MM = 0.001
from tests.constraints.test_placement_ranges import assert_legal

DATA = Path(__file__).resolve().parents[1] / "data" / "placement" / "trial"
DOCS = Path(__file__).resolve().parents[2] / "docs"


def world_of_text(text: str, name: str = "trial.lama"):
    model = loads(text, name)
    world, reports = build_world(model.cell, dict(model.parts))
    return model, world, reports


def world_of(name: str):
    return world_of_text((DATA / name).read_text(), name)


def relations_of(reports, part):
    return {r["relation"]: r["used_as"] for r in reports[part]["relations"]}


# --- D1: a top-level NOT of a point order relation ---------------------------------------


@pytest.mark.parametrize("kind, expected", [("IN-FRONT-OF", (1.0, 4.0)), ("LEFT-OF", (4.0, 0.0))])
def test_not_of_a_point_order_relation_is_applied(kind, expected):
    """Before: "the pose found for K does not satisfy (NOT (IN-FRONT-OF ...))":
    NOT's range reached the very bound where the check still holds the
    relation.  Now K stands just beyond M2's centre (by NOT's margin)."""
    text = (DATA / "c07b.lama").read_text().replace("IN-FRONT-OF", kind)
    model, world, _ = world_of_text(text)
    k = world.parts["K"].pose.translation
    margin = 2 * RELATION_LENGTH_EPS + RANGE_MARGIN
    axis = 1 if kind == "IN-FRONT-OF" else 0
    assert k[axis] == pytest.approx(expected[axis] * INCH + margin, abs=1e-9)
    assert k[1 - axis] == pytest.approx(expected[1 - axis] * INCH, abs=1e-9)
    assert_legal(model, world)


# --- D2: ALMOST's range and its check agree at the edge ----------------------------------


def test_almost_against_places_within_its_tolerance():
    """Before: "does not satisfy ... off the plane by 5 mm": the range reached
    the tolerance itself.  Now Q's left face stands RANGE_MARGIN inside it."""
    model, world, _ = world_of("c08_between.lama")
    q = world.parts["Q"].pose.translation
    assert q == pytest.approx([15 * MM - RANGE_MARGIN, -100 * MM, 5 * MM], abs=1e-9)
    assert_legal(model, world)


def test_almost_aligned_keeps_its_turn_inside_the_tolerance():
    """The angular twin: an ALMOST ALIGNED+ of 3 degrees with a wall turned 17
    degrees turns the part at most 3 degrees (less RANGE_ANGLE_MARGIN) off it."""
    text = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME CUBE)) (PART P CUBE)
(TABLE (X 24) (Y 24))
(OBSTACLE WALL (TYPE RECT) (X 4) (Y 0.5) (Z 1) (AT 0 3 0.5) (ANGLES 0 0 (DEGREES 17)))
(PLACE P SUCH-THAT (AGAINST [P BOTTOM] [TABLE TOP]) (ALMOST (ALIGNED+ [P FRONT] [WALL FRONT]) (DEGREES 3)) (NEAR 6 -6))"""
    model, world, reports = world_of_text(text)
    assert_legal(model, world)
    assert abs(math.degrees(reports["P"]["theta_rad"]) - 17.0) <= 3.0


# --- D3: motion relations in PLACE ------------------------------------------------------


@pytest.mark.parametrize("name, expected", [("c15e.lama", (-0.2, -0.2)),      # FREE-TO-ROTATE Z
                                            ("c15_free.lama", (0.11, -0.02)),  # FREE-TO-MOVE X 0.03
                                            ("c15c.lama", (0.11, -0.02))])     # FREE-TO-MOVE UP 0.03
def test_a_part_on_the_table_is_free_to_move_and_turn(name, expected):
    """Before: always refused ("the ranges of (FREE-TO-ROTATE [G] Z) and (the
    support rule ...) meet nothing ... allows origin at any x, any y"): the
    range kept the part off every solid, its own support included.  Touching
    is not colliding: a box on the table slides along X, turns about Z and
    leaves the table moving UP.  Beside the wall (c15_free, c15c) it touches
    the wall's right face, the motion sliding along it or leaving it."""
    model, world, reports = world_of(name)
    g = world.parts["G"].pose.translation
    assert g[:2] == pytest.approx(expected, abs=1e-9)
    assert_legal(model, world)
    used = relations_of(reports, "G")
    assert [u for r, u in used.items() if "FREE-TO" in r] == ["swept"]


MOTIONS = [
    # relation, NEAR, G's x there: the wall's left face at x = 0.08 m, G 0.02 m wide.
    ("(FREE-TO-MOVE [G] X 0.03)", (0.075, -0.02), 0.08 - 0.01 - 0.03),          # stops 0.03 short of the wall
    ("(FREE-TO-ROTATE [G] Z)", (0.075, -0.02), 0.08 - 0.01 * math.sqrt(2) * math.cos(math.radians(35))),
    ("(FREE-TO-ROTATE [G] Z (DEGREES 360))", (0.075, -0.02), 0.08 - 0.01 * math.sqrt(2)),  # its circle
    ("(FREE-TO-MOVE [G] [WALL RIGHT] -0.01)", (0.12, 0.0), 0.12),               # towards the wall, to touch it
    ("(FREE-TO-MOVE [G] X -0.01)", (0.12, 0.0), 0.12),
    ("(FREE-TO-MOVE [G] [G TOP] 0.02)", (0.095, 0.04), 0.11),                   # its own face's normal: up
]


@pytest.mark.parametrize("relation, near, x", MOTIONS, ids=[m[0] for m in MOTIONS])
def test_a_motion_keeps_the_part_where_it_can_make_it(relation, near, x):
    text = (DATA / "c15e.lama").read_text().replace("(FREE-TO-ROTATE [G] Z) (NEAR -0.2 -0.2)",
                                                     f"{relation} (NEAR {near[0]} {near[1]})")
    model, world, reports = world_of_text(text)
    g = world.parts["G"].pose.translation
    # The cover of a turn bounds each corner's arc from outside, within about 1 um.
    assert g[0] == pytest.approx(x, abs=2e-6 if "ROTATE" in relation else 1e-9)
    if "ROTATE" in relation:
        assert g[0] <= x + 1e-9  # never nearer the wall than the true sweep allows
    assert_legal(model, world)


@pytest.mark.parametrize("relation", ["(FREE-TO-MOVE [G] DOWN 0.01)", "(FREE-TO-ROTATE [G] X)"])
def test_a_motion_into_the_support_is_said_to_be_one(relation):
    text = (DATA / "c15e.lama").read_text().replace("(FREE-TO-ROTATE [G] Z)", relation)
    with pytest.raises(NoPlacement) as e:
        world_of_text(text)
    assert "the motion takes it into TABLE below it" in str(e.value)


def test_motions_in_random_cells_are_placed_legally():
    """Seeded: walls at random, a random motion relation, NEAR at random.
    Every placement found satisfies every relation on the state (the motion
    checked along it on exact geometry) and collides with nothing (raw coal)."""
    rng = np.random.default_rng(1115)
    motions = ["(FREE-TO-MOVE [G] X {a})", "(FREE-TO-MOVE [G] Y {a})", "(FREE-TO-MOVE [G] UP {a})",
               "(FREE-TO-ROTATE [G] Z)", "(FREE-TO-ROTATE [G] Z (DEGREES {d}))", "(FREE-TO-MOVE [G] [G LEFT] {a})"]
    placed = 0
    for trial in range(6):
        # Three walls (half diagonals under 1.42 in) about centres 4.3 in apart, jittered: never overlapping.
        walls = "\n".join(
            f"(OBSTACLE W{i} (TYPE RECT) (X {rng.uniform(0.5, 2):.3f}) (Y {rng.uniform(0.5, 2):.3f}) (Z 2) "
            f"(AT {cx + rng.uniform(-0.5, 0.5):.3f} {cy + rng.uniform(-0.5, 0.5):.3f} 1) "
            f"(ANGLES 0 0 (DEGREES {rng.uniform(0, 90):.1f})))"
            for i, (cx, cy) in enumerate([(-3.5, -2.0), (0.0, 2.0), (3.5, -2.0)]))
        a = rng.uniform(-2, 2)
        motion = motions[trial].format(a=f"{abs(a) if 'UP' in motions[trial] else a:.3f}",
                                       d=f"{rng.uniform(-120, 120):.1f}")
        text = f"""(UNITS INCH)
(OBJECT (TYPE RECT) (X 1) (Y 0.6) (Z 1) (NAME G-BODY)) (PART G G-BODY)
(TABLE (X 12) (Y 12))
{walls}
(PLACE G SUCH-THAT (AGAINST [G BOTTOM] [TABLE TOP]) {motion} (NEAR {rng.uniform(-4, 4):.3f} {rng.uniform(-3, 3):.3f}))"""
        try:
            model, world, reports = world_of_text(text, f"motion-{trial}.lama")
        except NoPlacement:
            continue
        assert_legal(model, world)
        placed += 1
    assert placed >= 5


# --- D5: the residual of coplanar faces apart ---------------------------------------------


def test_the_residual_of_faces_apart_is_the_gap_plus_2_um_as_documented():
    model = load(DATA / "c15b.lama")
    world, _ = build_world(model.cell, dict(model.parts))
    v = evaluate(read_relation(parse("(AGAINST [H LEFT] [WALL RIGHT])")[0], "M"), world)
    assert not v.holds and v.residual == pytest.approx(0.01 + 2 * RELATION_LENGTH_EPS, abs=1e-12)
    doc = (DOCS / "language.md").read_text()
    assert "d + 2 um (`lama query`: 0.010002 m" in doc


# --- D6: ALIGNED&CENTERED, and what ALMOST modifies -------------------------------------------


def test_aligned_and_centered_is_aligned_minus_with_the_centres_together():
    """Thesis III.4 (3): ALIGNED- (normals opposed) and the centres on one normal
    line.  The box turns to face the wall's front with its own front, centred."""
    model, world, reports = world_of("c03b.lama")
    assert_legal(model, world)
    box = world.parts["BOX"].pose
    assert math.degrees(reports["BOX"]["theta_rad"]) == pytest.approx(180.0, abs=1e-6)
    assert box.translation == pytest.approx([0.0, 80 * MM, 10 * MM], abs=1e-9)
    # The same faces with their normals the same way (the box unturned) fail.
    unturned = world.moved("BOX", type(box)(np.eye(3), (0.0, 80 * MM, 10 * MM)))
    rel = read_relation(parse("(ALIGNED&CENTERED [BOX FRONT] [WALL FRONT])")[0], "MM")
    v = evaluate(rel, unturned)
    assert not v.holds and "normals off by 180 deg" in v.render("MM")
    doc = (DOCS / "language.md").read_text()
    assert "ALIGNED&CENTERED (faces only): ALIGNED-, so the normals are *opposed*" in doc


@pytest.mark.parametrize("inner", ["(ALIGNED&CENTERED [BOX FRONT] [WALL FRONT])", "(LEFT-OF [BOX] [WALL])"])
def test_almost_of_a_relation_the_thesis_does_not_name_is_refused_as_documented(inner):
    with pytest.raises(LamaModelError, match="expected ALMOST to modify one of"):
        read_relation(parse(f"(ALMOST {inner} 5)")[0], "MM")
    doc = (DOCS / "language.md").read_text()
    assert "(ALIGNED&CENTERED, LEFT-OF ..., BETWEEN, FITS-IN) is refused when the file" in doc


def test_one_relation_whose_range_meets_nothing_is_said_in_the_singular():
    with pytest.raises(NoPlacement) as e:
        world_of("c03_alcent.lama")
    said = str(e.value)
    assert "the range of (ALIGNED&CENTERED [BOX FRONT] [WALL FRONT]) meets nothing" in said
    assert "allows no pose resting on TABLE at any turn" in said


# --- D9: start-state messages ---------------------------------------------------------------


def test_a_held_part_far_from_the_fingers_says_what_the_distance_is_between():
    with pytest.raises(LamaModelError) as e:
        world_of("c12c_far.lama")
    said = e.value.message
    assert "(the space between them: x 1.5 to 2.5, y 0.95 to 1.05, z 3 to 3.75 in)" in said
    assert "found HB's bounding box (x 4.5 to 5.5, y 4.75 to 5.25, z 3.05 to 3.55 in) 4.206 in from that space" in said


def test_a_vise_opening_too_tight_is_said_as_the_opening():
    """Before: "VISE (FIXED-JAW) and VB (VB-BODY) overlapping by 0.05 in"; the
    hand's G too tight already had the opening message."""
    with pytest.raises(LamaModelError) as e:
        world_of("c13d_tight.lama")
    assert e.value.message == ("expected the VISE's OPENING to match the width of VB across the jaws, 0.8 in "
                               "(within the ACCURACY 0.005 in), found 0.7 in")
    assert e.value.span.line == 8


def test_a_cylinder_turns_about_its_own_axis_in_place():
    """A true cylinder turned about its own axis stays where it is: a can free
    to turn about Z may touch the wall beside it, and a roll lying on the table
    is free to roll in place about its SIDE's axis (its sweep never goes into
    the table)."""
    model, world, reports = world_of("turn_in_place.lama")
    assert world.parts["CAN"].pose.translation[:2] == pytest.approx([1.0 * INCH, 0.0], abs=1e-9)
    assert world.parts["ROLL"].pose.translation == pytest.approx([-3 * INCH, 0.0, 0.5 * INCH], abs=1e-9)
    assert_legal(model, world)
