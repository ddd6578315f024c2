"""Every message and report speaks the unit of the file it is about (LANGUAGE.md 2:
"printing converts back to the file's unit"; issue 9).

The same small cell is written twice, in inches and in millimetres (every length
times 25.4), so both hold the same geometry in SI: each message about it must say
"in" in the one and "mm" in the other, with numbers 25.4 times larger, and never
a bare metre.  The classes: relation verdicts (``lama query``, ``lama run
--goal``), placement failures and overlaps of the initial cell (``lama check``),
the summary (``lama check --json``) and a backend's refusal of a motion
(``lama run``), in the program's unit.
"""

from __future__ import annotations

import json
import math
import re

import pytest

from lama.cli import example_path, main
from lama.constraints.evaluate import evaluate, relation_text
from lama.constraints.placement import InitialCollision, NoPlacement, build_world
from lama.geometry.frame import Frame
from lama.llama import LlamaRuntimeError, read_program, run_program
from lama.read.model import loads
from lama.read.relations import read_relation
from lama.read.sexpr import parse
from lama.sim.registry import build_backend
from lama.sim.start import nominal_start
from lama.summary import cell_summary
from lama.units import INCH
from tests._shared import world_from

SCALE = {"INCH": 1.0, "MM": 25.4}

#: The cell, lengths in inches; ``{name}`` marks each length, scaled per unit.
PARTS = """\
(OBJECT (TYPE RECT) (X {1}) (Y {1}) (Z {1}) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(OBJECT (TYPE RECT) (X {1}) (Y {1}) (Z {1}) (NAME OTHER-BODY))
(PART OTHER OTHER-BODY)
(OBJECT (TYPE CYL) (RADIUS {0.2}) (LENGTH {1}) (NAME PEG-BODY))
(PART PEG PEG-BODY)
(OBJECT (TYPE CYL) (RADIUS {0.4}) (LENGTH {1}) (NAME FAT-BODY))
(PART FAT FAT-BODY)
(OBJECT (TYPE CYL) (RADIUS {0.2}) (LENGTH {1}) (NAME LYING-BODY))
(PART LYING LYING-BODY)
(OBJECT (TYPE RECT) (X {2}) (Y {2}) (Z {1}) (NAME PLATE-BODY))
(OBJECT (TYPE CYL-HOLE) (RADIUS {0.3}) (LENGTH {1}) (NAME PLATE-HOLE))
(LINK PLATE-HOLE PLATE-BODY)
(PART PLATE PLATE-BODY PLATE-HOLE)
(TABLE (X {24}) (Y {24}))
"""
CELL = PARTS + """\
(PLACE BLOCK (AT 0 0 {0.6}))
(PLACE OTHER (AT {3} 0 {0.5}))
(PLACE PLATE (AT 0 {5} {0.5}))
(PLACE PEG (AT 0 {5} {1.25}))
(PLACE FAT (AT {6} 0 {0.5}))
(PLACE LYING (AT 0 {-4} {0.3}) (ANGLES 0 PI/2 0))
"""


def in_unit(template: str, unit: str) -> str:
    """``template`` with each ``{x}`` (inches) written in ``unit``, under (UNITS unit)."""
    k = SCALE[unit]
    return f"(UNITS {unit})\n" + re.sub(r"\{(-?[0-9.]+)\}", lambda m: f"{float(m.group(1)) * k:.10g}", template)


@pytest.fixture(scope="module")
def worlds():
    return {unit: world_from(in_unit(CELL, unit)) for unit in SCALE}


def rel(text: str, unit: str):
    """A relation as a file in ``unit`` writes it (``{x}`` in inches, scaled)."""
    k = SCALE[unit]
    text = re.sub(r"\{(-?[0-9.]+)\}", lambda m: f"{float(m.group(1)) * k:.10g}", text)
    return read_relation(parse(text)[0], unit)


_LENGTH = re.compile(r"(-?[0-9][0-9.e+-]*) (in|mm|m)\b")


def lengths(text: str) -> list[tuple[float, str]]:
    return [(float(v), u) for v, u in _LENGTH.findall(text)]


def assert_same_in_both(inch_text: str, mm_text: str) -> None:
    """The two texts say the same lengths, the one in inches, the other in mm."""
    a, b = lengths(inch_text), lengths(mm_text)
    assert a and len(a) == len(b), (inch_text, mm_text)
    assert {u for _, u in a} == {"in"} and {u for _, u in b} == {"mm"}, (inch_text, mm_text)
    for (x, _), (y, _) in zip(a, b):
        assert y == pytest.approx(25.4 * x, rel=2e-3, abs=1e-3), (inch_text, mm_text)
    assert re.sub(r"[0-9.e+-]+ (in|mm)\b", "#", inch_text) == re.sub(r"[0-9.e+-]+ (in|mm)\b", "#", mm_text)


def assert_every_number_scaled(inch_text: str, mm_text: str) -> None:
    """Every number of the two texts is a length: the mm text's are 25.4 times the inch text's."""
    a = [float(x) for x in re.findall(r"-?[0-9][0-9.e+-]*", inch_text)]
    b = [float(x) for x in re.findall(r"-?[0-9][0-9.e+-]*", mm_text)]
    assert a and len(a) == len(b), (inch_text, mm_text)
    assert b == pytest.approx([25.4 * x for x in a], rel=2e-3, abs=1e-3), (inch_text, mm_text)
    shape = re.sub(r"(#\)?) in\b", r"\1 mm", re.sub(r"-?[0-9][0-9.e+-]*", "#", inch_text))
    assert shape == re.sub(r"-?[0-9][0-9.e+-]*", "#", mm_text)


# --- relation verdicts ----------------------------------------------------------------------

#: (relation, pose changes in inches applied to both worlds, the INCH cell's message).
VERDICTS = [
    ("(AGAINST [BLOCK BOTTOM] [TABLE TOP])", {}, "off the plane by 0.1 in"),
    ("(OVERLAPS [BLOCK TOP] [OTHER TOP])", {}, "faces apart by 2 in"),
    ("(RIGHT-OF [BLOCK] [OTHER])", {}, "misses by 4 in"),
    ("(WEAK-RIGHT-OF [BLOCK] [OTHER])", {}, "misses by 3 in"),
    ("(BETWEEN [FAT] [BLOCK] [OTHER])", {}, "projects 2.998 in outside the segment"),  # the block stands 0.1 in higher
    ("(ALIGNED&CENTERED [BLOCK TOP] [OTHER BOTTOM])", {},
     "off the plane by 1.1 in; centres 3 in off the normal line"),
    ("(AGAINST [OTHER BOTTOM] [BLOCK TOP])", {},
     "off the plane by 1.1 in; faces do not overlap (apart by 2 in)"),
    ("(AGAINST [LYING SIDE] [TABLE TOP])", {}, "axis 0.1 in from a radius off the face"),
    ("(ALIGNED+ [PEG] [FAT])", {}, "axes 7.81 in apart"),
    ("(FITS-IN [FAT] [PLATE PLATE-HOLE])", {}, "the peg's radius is not below the hole's (by 0.1 in)"),
    ("(FITS-IN [PEG] [PLATE PLATE-HOLE])", {}, "inserted 0.25 in, expected 1 in (the full depth)"),
    ("(PARTLY (FITS-IN [PEG] [PLATE PLATE-HOLE]) 0.5)", {}, "inserted 0.25 in, expected 0.5 in (0.5 of the full 1 in)"),
    ("(FITS-IN [PEG] [PLATE PLATE-HOLE])", {"PEG": (0.15, 5, 0.5)},
     "the peg's axis is 0.15 in towards the bore's wall, beyond the clearance 0.1 in"),
    ("(CONTACT [BLOCK] [OTHER])", {}, "2 in apart"),
    ("(CONTACT [BLOCK] [OTHER])", {"OTHER": (0.75, 0, 0.6)}, "[BLOCK] and [OTHER] interpenetrate by 0.25 in"),
    ("(AND (AGAINST [BLOCK BOTTOM] [TABLE TOP]) (CONTACT [BLOCK] [OTHER]))", {},
     "off the plane by 0.1 in; 2 in apart"),
    ("(OR (AGAINST [BLOCK BOTTOM] [TABLE TOP]) (CONTACT [BLOCK] [OTHER]))", {}, "off the plane by 0.1 in"),
    ("(ALMOST (AGAINST [BLOCK BOTTOM] [TABLE TOP]) {0.05})", {}, "off the plane by 0.1 in"),
]


def _moved(world, moves: dict):
    for name, at in moves.items():
        world = world.moved(name, Frame.translation_only(tuple(x * INCH for x in at)))
    return world


@pytest.mark.parametrize("text, moves, message", VERDICTS, ids=[v[0] + str(v[1]) for v in VERDICTS])
def test_a_verdict_speaks_the_unit_of_its_cell(worlds, text, moves, message):
    said = {}
    for unit in SCALE:
        verdict = evaluate(rel(text, unit), _moved(worlds[unit], moves))
        assert not verdict.holds
        said[unit] = verdict.render(unit)
        doc = verdict.to_dict(unit)
        assert doc["unit"] == unit and doc["detail"] == said[unit]
        assert doc["residual"] == pytest.approx(verdict.residual / (INCH / SCALE[unit]), rel=1e-12)
        assert doc["residual_m"] == verdict.residual
    assert said["INCH"] == message
    assert_same_in_both(said["INCH"], said["MM"])


def test_a_verdict_keeps_its_numbers_in_si_and_renders_them_in_any_unit(worlds):
    v = evaluate(rel("(AGAINST [BLOCK BOTTOM] [TABLE TOP])", "INCH"), worlds["INCH"])
    assert v.residual == pytest.approx(0.1 * INCH, rel=1e-9)
    assert v.render("INCH") == "off the plane by 0.1 in"
    assert v.render("MM") == "off the plane by 2.54 mm"
    assert v.render("M") == v.detail == "off the plane by 0.00254 m"
    holds = evaluate(rel("(AGAINST [OTHER BOTTOM] [TABLE TOP])", "INCH"), worlds["INCH"])
    assert holds.holds and holds.render("INCH") == "" and holds.findings == ()


def test_angles_are_said_in_degrees_whatever_the_unit(worlds):
    for unit in SCALE:
        v = evaluate(rel("(FACING+ [LYING SIDE] UP)", unit), worlds[unit])
        assert v.render(unit) == "orientation off by 90 deg"
        v = evaluate(rel("(AGAINST [BLOCK TOP] [TABLE TOP])", unit), worlds[unit])
        assert v.render(unit).endswith("normals off by 180 deg")


def test_a_relation_is_written_back_in_its_files_unit(worlds):
    """NOT's message names the relation that holds, ALMOST's tolerance as the file wrote it."""
    text = "(NOT (ALMOST (AGAINST [BLOCK BOTTOM] [TABLE TOP]) {0.2}))"
    said = {u: evaluate(rel(text, u), worlds[u]).render(u) for u in SCALE}
    assert said["INCH"] == "(ALMOST (AGAINST [BLOCK BOTTOM] [TABLE TOP]) 0.2) holds"
    assert said["MM"] == "(ALMOST (AGAINST [BLOCK BOTTOM] [TABLE TOP]) 5.08) holds"
    # Angle tolerances and fractions are not lengths: they read back as written.
    assert relation_text(rel("(ALMOST (ALIGNED+ [BLOCK TOP] [OTHER TOP]) 0.1)", "MM"), "MM") == \
        "(ALMOST (ALIGNED+ [BLOCK TOP] [OTHER TOP]) 0.1)"
    assert relation_text(rel("(PARTLY (FITS-IN [PEG] [PLATE PLATE-HOLE]) 0.5)", "MM"), "MM") == \
        "(PARTLY (FITS-IN [PEG] [PLATE PLATE-HOLE]) 0.5)"
    assert relation_text(rel("(FREE-TO-MOVE [PEG] Z {2})", "MM"), "MM") == "(FREE-TO-MOVE [PEG] Z 50.8)"
    assert relation_text(rel("(FREE-TO-ROTATE [PEG] Z 0.5)", "INCH"), "INCH") == "(FREE-TO-ROTATE [PEG] Z 0.5)"


# --- lama check: placements and overlaps ---------------------------------------------------


#: BLOCK both left of the post and right of it: the two ranges meet nothing.
CONFLICT = PARTS + "(OBSTACLE POST (TYPE RECT) (X {1}) (Y {1}) (Z {2}) (AT {5} 0 {1}))\n" + (
    "(PLACE BLOCK SUCH-THAT (AGAINST [BLOCK BOTTOM] [TABLE TOP]) "
    "(LEFT-OF [BLOCK] [POST]) (RIGHT-OF [BLOCK] [POST]) (NEAR 0 0))\n")


def test_a_placement_the_relations_reject_is_said_in_the_cells_unit():
    """No pose of BLOCK is both left and right of the post: the message names the
    two relations as written and the box each allows, in the file's unit."""
    said = {}
    for unit in SCALE:
        model = loads(in_unit(CONFLICT, unit))
        with pytest.raises(NoPlacement) as info:
            build_world(model.cell, dict(model.parts))
        said[unit] = str(info.value)
    assert "(LEFT-OF [BLOCK] [POST])" in said["INCH"] and "(RIGHT-OF [BLOCK] [POST])" in said["INCH"]
    assert " in" in said["INCH"] and " mm" in said["MM"] and not lengths_in_metres(said["INCH"])
    assert_every_number_scaled(said["INCH"], said["MM"])


def test_an_overlap_in_the_initial_cell_is_said_in_the_cells_unit():
    cell = PARTS + "(PLACE BLOCK (AT 0 0 {0.5}))\n(PLACE OTHER (AT {0.75} 0 {0.5}))\n"
    said = {}
    for unit in SCALE:
        model = loads(in_unit(cell, unit))
        with pytest.raises(InitialCollision) as info:
            build_world(model.cell, dict(model.parts))
        said[unit] = info.value.message
    assert "overlapping by 0.25 in, in a box of 0.25 x 1 x 1 in at (0.375 0 0.5) in" in said["INCH"]
    assert_every_number_scaled(said["INCH"], said["MM"])


def test_lama_check_says_a_failed_placement_in_inches(tmp_path, capsys):
    f = tmp_path / "cell.lama"
    f.write_text(in_unit(CONFLICT, "INCH"))
    assert main(["check", str(f)]) == 1
    err = capsys.readouterr().err
    assert "(RIGHT-OF [BLOCK] [POST])" in err and " in" in err and not lengths_in_metres(err)


def lengths_in_metres(text: str) -> list[str]:
    """Every "<number> m" in ``text`` (a length said in metres)."""
    return re.findall(r"[0-9] m\b", text)


def test_lama_check_json_reports_the_solved_placement_in_the_files_unit(capsys):
    assert main(["check", str(example_path("piston", "cell.lama")), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    solved = doc["cell"]["parts"]["PISTON-PIN"]["solved"]
    assert {"support", "orientations_tried", "theta_deg", "distance_to_near", "support_rule", "relations"} <= set(solved)
    assert solved["distance_to_near"] == pytest.approx(0.0, abs=1e-9)


def test_the_cell_summary_says_the_distance_to_near_in_the_files_unit():
    """PLACE ... (NEAR x y) where an obstacle stands: the part is put beside it,
    so far from NEAR, in the file's unit; the turn in degrees."""
    cell = PARTS + ("(OBSTACLE POST (TYPE RECT) (X {1}) (Y {1}) (Z {2}) (AT 0 0 {1}))\n"
                    "(PLACE BLOCK SUCH-THAT (AGAINST [BLOCK BOTTOM] [TABLE TOP]) (NEAR 0 0))\n")
    distance = {}
    for unit in SCALE:
        model = loads(in_unit(cell, unit))
        world, reports = build_world(model.cell, dict(model.parts))
        solved = cell_summary(world, reports, unit)["parts"]["BLOCK"]["solved"]
        distance[unit] = solved["distance_to_near"]
        assert solved["distance_to_near"] == pytest.approx(reports["BLOCK"]["distance_to_near_m"] / (INCH / SCALE[unit]))
        assert solved["theta_deg"] == pytest.approx(math.degrees(reports["BLOCK"]["theta_rad"]))
    assert distance["INCH"] == pytest.approx(1.0, abs=1e-6)  # the block's centre a block's width off the post's
    assert distance["MM"] == pytest.approx(25.4, abs=1e-4)


# --- lama run: a refused motion, in the program's unit --------------------------------------


def _inoue_backend():
    from tests._shared import world_from as _world_from

    world = _world_from(example_path("inoue", "cell.lama").read_text(), str(example_path("inoue", "cell.lama")))
    return build_backend("kinematic", nominal_start(world))


@pytest.mark.parametrize("unit, program, message", [
    ("INCH", "(CHANGE X BY 100)", "expected X to stay within -12..12 in, found a target of 99.15 in"),
    ("MM", "(CHANGE X BY 1000)", "expected X to stay within -304.8..304.8 mm, found a target of 978.41 mm"),
    ("M", "(CHANGE X BY 1)", "expected X to stay within -0.3048..0.3048 m, found a target of 0.97841 m"),
    ("INCH", "(CHANGE R BY 100)", "expected R to stay within -3.14159..3.14159 rad, found a target of 101.571 rad"),
    ("INCH", "(SETQ LOCAL-REFF (REFF (INCH (0 0 0)) (DEGREE (0 0 90)) TABLE))\n(CHANGE X BY 100)",
     "expected Y to stay within -12..12 in, found a target of 100 in (X of LOCAL-REFF is Y of the manipulator)"),
])
def test_a_refused_motion_is_said_in_the_programs_unit(unit, program, message):
    text = f"(UNITS {unit})\n{program}"
    with pytest.raises(LlamaRuntimeError) as info:
        run_program(read_program(text, "far.llama"), _inoue_backend())
    assert info.value.message == f"LITTLE-ROBOT refused {program.splitlines()[-1]}: {message}"
    assert info.value.span.line == text.count("\n") + 1


def test_lama_run_says_a_refused_motion_in_inches(tmp_path, capsys):
    f = tmp_path / "far.llama"
    f.write_text("(UNITS INCH)\n(CHANGE X BY 100)\n")
    assert main(["run", str(f), "--cell", str(example_path("inoue", "cell.lama"))]) == 1
    out = capsys.readouterr().out
    assert "found a target of 99.15 in" in out


# --- lama grasp, lama path: reports in the cell's unit --------------------------------------

#: A block beside a post: grasped from above, carried over the post.
BESIDE_POST = """\
(OBJECT (TYPE RECT) (X {1}) (Y {0.5}) (Z {1}) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(TABLE (X {24}) (Y {24}))
(OBSTACLE POST (TYPE RECT) (X {1}) (Y {1}) (Z {3}) (AT {2} 0 {1.5}))
(PLACE BLOCK (AT 0 0 {0.5}))
"""


def test_the_grasp_and_path_reports_speak_the_cells_unit():
    from lama.grasp.report import grasp_report
    from lama.paths.report import path_report

    grasp, path = {}, {}
    for unit in SCALE:
        world = world_from(in_unit(BESIDE_POST, unit))
        grasp[unit] = grasp_report(world, "BLOCK", unit)
        path[unit] = path_report(world, "BLOCK", Frame.translation_only((4 * INCH, 0.0, 0.5 * INCH)), unit)
    for unit, u in (("INCH", "in"), ("MM", "mm")):
        (gdoc, gtext), (pdoc, ptext) = grasp[unit], path[unit]
        assert gtext.startswith(f"grasps of BLOCK at its initial position ({u}; angles rad)")
        assert f" {u}^2" in gtext and f"opening {gdoc['chosen']['opening']:.4g} {u}" in gtext
        assert ptext.startswith(f"path of BLOCK (lengths in {u}, R in radians)") and pdoc["ok"]
        assert f"{pdoc['path']['length']:.4g} {u}" in ptext
        assert not lengths_in_metres(gtext) and not lengths_in_metres(ptext)
    assert grasp["INCH"][0]["chosen"]["opening"] == pytest.approx(0.51)
    assert grasp["MM"][0]["chosen"]["opening"] == pytest.approx(25.4 * 0.51)
    assert grasp["MM"][0]["chosen"]["legal_area"] == pytest.approx(25.4 ** 2 * grasp["INCH"][0]["chosen"]["legal_area"])
    assert path["MM"][0]["path"]["length"] == pytest.approx(25.4 * path["INCH"][0]["path"]["length"], rel=1e-6)
