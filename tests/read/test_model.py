"""From .lama forms to the model (LANGUAGE.md 1-3; lama.read.model).

The piston example, the thesis's own rod (II.3), file units, INCLUDE, every
error case of the acceptance with its file, line and column, and feature paths.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from lama.errors import LamaModelError, LamaSyntaxError, LamaUserError
from lama.geometry.primitives import Center, CurvedSide, Cuboid, Cylinder, Face
from lama.read.model import Model, load, loads
from lama.read.sexpr import FeaturePath, parse

INCH = 0.0254
REPO = Path(__file__).resolve().parents[2]
PISTON = REPO / "examples" / "piston" / "parts.lama"

# The thesis's rod, II.3: five OBJECTs, four LINKs, the PART (PI/2 for the OCR's garble).
THESIS_ROD = """\
(OBJECT (TYPE RECT) (X 0.2) (Y 0.2) (Z 0.62) (NAME BAR))
(OBJECT (TYPE CYL) (RADIUS 0.156) (LENGTH 0.114) (NAME SHAFT-END-CYL))
(OBJECT (TYPE CYL-HOLE) (RADIUS 0.089) (LENGTH 0.114) (NAME SHAFT-END-HOLE))
(OBJECT (TYPE CYL) (RADIUS 0.134) (LENGTH 0.16) (NAME PIN-END-CYL))
(OBJECT (TYPE CYL-HOLE) (RADIUS 0.081) (LENGTH 0.16) (NAME PIN-END-HOLE))
(LINK SHAFT-END-HOLE SHAFT-END-CYL)
(LINK PIN-END-HOLE PIN-END-CYL)
(LINK SHAFT-END-CYL BAR (OFFSET 0.0 0.0 0.466) (ANGLES 0.0 PI/2 0.0))
(LINK PIN-END-CYL BAR (OFFSET 0.0 0.0 -0.444) (ANGLES 0.0 PI/2 0.0))
(PART ROD BAR SHAFT-END-CYL SHAFT-END-HOLE PIN-END-CYL PIN-END-HOLE)
"""

# Its volumes, in cubic inches: the bar plus the two rings (true cylinders), and
# the polyhedral model (an inscribed octagon for a CYL, a circumscribed one for a hole).
ROD_TRUE_IN3 = 0.2 * 0.2 * 0.62 + math.pi * 0.114 * (0.156**2 - 0.089**2) + math.pi * 0.16 * (0.134**2 - 0.081**2)
_IN8 = 2 * math.sqrt(2)  # area of the inscribed octagon / r^2
_OUT8 = 8 * math.tan(math.pi / 8)  # area of the circumscribed octagon / r^2
ROD_POLY_IN3 = 0.2 * 0.2 * 0.62 + 0.114 * (_IN8 * 0.156**2 - _OUT8 * 0.089**2) + 0.16 * (_IN8 * 0.134**2 - _OUT8 * 0.081**2)

BOX = "(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (NAME {}))"


def box(name: str) -> str:
    return BOX.format(name)


def where(text: str, token: str, nth: int = 1) -> tuple[int, int]:
    """(line, column), 1-based, of the nth occurrence of ``token`` in ``text``."""
    at = -1
    for _ in range(nth):
        at = text.index(token, at + 1)
    line = text.count("\n", 0, at) + 1
    column = at - (text.rfind("\n", 0, at) + 1) + 1
    return line, column


def write(folder: Path, name: str, text: str) -> Path:
    p = folder / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text, encoding="utf-8")
    return p


def load_error(folder: Path, text: str, name: str = "bad.lama") -> tuple[LamaUserError, Path]:
    p = write(folder, name, text)
    with pytest.raises(LamaUserError) as info:
        load(p)
    return info.value, p


def assert_at(e: LamaUserError, file, line: int, column: int) -> None:
    assert e.span is not None, e.message
    assert (e.span.file, e.span.line, e.span.column) == (str(file), line, column), e.render()
    assert e.render().startswith(f"{file}:{line}:{column}: ")


# --- the piston example ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def piston() -> Model:
    return load(PISTON)


def test_piston_parts_in_order(piston):
    assert piston.top_parts == ("ROD", "PISTON-PIN", "PISTON")
    assert set(piston.parts) == {"ROD", "PISTON-PIN", "PISTON"}
    assert piston.unit == "INCH"
    assert piston.files == (str(PISTON.resolve()),)
    assert len(piston.objects) == 11


def test_piston_parts_roots_members_materials(piston):
    rod, pin, body = (piston.parts[n] for n in piston.top_parts)
    assert rod.root == "BAR"
    assert rod.members == ("BAR", "SHAFT-END-CYL", "SHAFT-END-HOLE", "PIN-END-CYL", "PIN-END-HOLE")
    assert dict(rod.aliases) == {
        "SMALL-END": ("PIN-END-CYL",),
        "SMALL-END-HOLE": ("PIN-END-HOLE",),
        "BIG-END": ("SHAFT-END-CYL",),
        "BIG-END-HOLE": ("SHAFT-END-HOLE",),
    }
    assert (rod.material, rod.density) == ("STEEL", 7850.0)
    assert pin.root == "PIN" and pin.members == ("PIN",)
    assert body.root == "BODY"
    assert (body.material, body.density) == ("ALUMINIUM", 2700.0)
    assert dict(body.aliases) == {"CAVITY": ("CAVITY-MIDDLE",)}


def test_piston_volumes_positive(piston):
    for name in piston.top_parts:
        part = piston.parts[name]
        assert part.polyhedral_volume() > 0, name
    rod = piston.parts["ROD"]
    assert rod.true_volume_exact() == pytest.approx(ROD_TRUE_IN3 * INCH**3, rel=1e-9)
    assert rod.polyhedral_volume() == pytest.approx(ROD_POLY_IN3 * INCH**3, rel=1e-9)
    pin = piston.parts["PISTON-PIN"]
    assert pin.true_volume_exact() == pytest.approx(math.pi * 0.0805**2 * 0.55 * INCH**3, rel=1e-9)
    # The piston's body minus its cavity and pin-hole: less than the solid cylinder.
    body_solid = math.pi * 0.295**2 * 0.6 * INCH**3
    assert 0.5 * body_solid < piston.parts["PISTON"].polyhedral_volume() < body_solid


def test_piston_primitives_in_si(piston):
    pin = piston.parts["PISTON-PIN"].object("PIN").primitive
    assert isinstance(pin, Cylinder) and not pin.negative
    assert (pin.radius, pin.length, pin.sides) == pytest.approx((0.0805 * INCH, 0.55 * INCH, 8))
    cavity = piston.parts["PISTON"].object("CAVITY-MIDDLE")
    assert isinstance(cavity.primitive, Cuboid) and cavity.primitive.negative
    assert cavity.frame.translation == pytest.approx((0, 0, -0.1 * INCH))


def test_smoke_loads_and_loads_agree(piston):
    again = loads(PISTON.read_text(), str(PISTON))
    assert again.top_parts == piston.top_parts
    assert again.parts["ROD"].polyhedral_volume() == pytest.approx(piston.parts["ROD"].polyhedral_volume(), rel=1e-12)


# --- the thesis's rod -----------------------------------------------------------------------
def test_thesis_rod_loads_and_places_its_ends(tmp_path):
    m = load(write(tmp_path, "rod.lama", THESIS_ROD))
    assert m.top_parts == ("ROD",)
    assert m.unit == "INCH"  # the default
    rod = m.part("rod")
    assert rod.root == "BAR"
    shaft = rod.object("SHAFT-END-CYL")
    assert shaft.parent == "BAR"
    assert shaft.frame.translation == pytest.approx((0.0, 0.0, 0.466 * INCH), abs=1e-15)
    assert shaft.frame.translation[2] == pytest.approx(0.0118364, rel=1e-12)
    # ANGLES (0 PI/2 0): the cylinder's axis (local z) lies along the bar's +x.
    assert shaft.frame.axis(2) == pytest.approx((1.0, 0.0, 0.0), abs=1e-12)
    assert shaft.frame.axis(1) == pytest.approx((0.0, 1.0, 0.0), abs=1e-12)
    assert shaft.frame.axis(0) == pytest.approx((0.0, 0.0, -1.0), abs=1e-12)
    hole = rod.object("SHAFT-END-HOLE")
    assert hole.parent == "SHAFT-END-CYL"
    assert np.allclose(hole.frame.matrix(), shaft.frame.matrix())
    pin_end = rod.object("PIN-END-CYL")
    assert pin_end.frame.translation == pytest.approx((0.0, 0.0, -0.444 * INCH), abs=1e-15)
    assert pin_end.frame.axis(2) == pytest.approx((1.0, 0.0, 0.0), abs=1e-12)
    assert rod.object("PIN-END-HOLE").frame.translation == pytest.approx((0, 0, -0.444 * INCH), abs=1e-15)
    assert rod.root_object.frame.translation == pytest.approx((0, 0, 0))
    bar = rod.object("BAR").primitive
    assert (bar.x, bar.y, bar.z) == pytest.approx((0.2 * INCH, 0.2 * INCH, 0.62 * INCH))
    ring = rod.object("SHAFT-END-HOLE").primitive
    assert isinstance(ring, Cylinder) and ring.negative and ring.radius == pytest.approx(0.089 * INCH)
    assert rod.true_volume_exact() == pytest.approx(ROD_TRUE_IN3 * INCH**3, rel=1e-9)
    assert rod.polyhedral_volume() == pytest.approx(ROD_POLY_IN3 * INCH**3, rel=1e-9)
    assert m.links["SHAFT-END-CYL"].parent == "BAR"
    assert (m.links["SHAFT-END-CYL"].span.line, m.links["SHAFT-END-CYL"].span.column) == (8, 1)


def _rod_in(unit: str, per_inch: float) -> str:
    """The thesis's rod with every length written in ``unit``."""
    text = THESIS_ROD
    for number in ("0.2", "0.62", "0.156", "0.114", "0.089", "0.134", "0.16", "0.081", "0.466", "-0.444"):
        # The X marks a rewritten number, so that no later rewrite touches it.
        text = text.replace(f" {number})", f" {float(number) * per_inch!r}X)")
    return f"(UNITS {unit})\n" + text.replace("X)", ")")


@pytest.mark.parametrize("unit, per_inch", [("MM", 25.4), ("M", 0.0254), ("INCH", 1.0)])
def test_file_units_give_the_same_si_geometry(tmp_path, unit, per_inch):
    inch = load(write(tmp_path, "inch.lama", THESIS_ROD)).part("ROD")
    text = _rod_in(unit, per_inch)
    assert text.count(f"{0.466 * per_inch!r}") == 1  # the rewrite did rewrite
    m = load(write(tmp_path, f"rod-{unit}.lama", text))
    assert m.unit == unit
    other = m.part("ROD")
    assert other.object_names() == inch.object_names()
    for a, b in zip(inch.objects, other.objects):
        assert type(a.primitive) is type(b.primitive)
        assert np.allclose(a.frame.rotation, b.frame.rotation, atol=1e-12)
        assert np.allclose(a.frame.translation, b.frame.translation, rtol=1e-12, atol=1e-15)
        if isinstance(a.primitive, Cuboid):
            assert (b.primitive.x, b.primitive.y, b.primitive.z) == pytest.approx((a.primitive.x, a.primitive.y, a.primitive.z), rel=1e-12)
        else:
            assert (b.primitive.radius, b.primitive.length) == pytest.approx((a.primitive.radius, a.primitive.length), rel=1e-12)
    assert other.polyhedral_volume() == pytest.approx(ROD_POLY_IN3 * INCH**3, rel=1e-9)
    assert other.object("SHAFT-END-CYL").frame.translation[2] == pytest.approx(0.466 * INCH, rel=1e-12)


def test_mm_file_reads_bare_numbers_as_mm(tmp_path):
    m = load(write(tmp_path, "mm.lama", "(UNITS MM)\n" + box("A") + "\n(PART P A)\n"))
    a = m.part("P").object("A").primitive
    assert (a.x, a.y, a.z) == pytest.approx((0.001, 0.001, 0.001))


def test_units_symbol_is_case_insensitive(tmp_path):
    m = load(write(tmp_path, "m.lama", "(units m)\n" + box("A") + "\n(PART P A)\n"))
    assert m.unit == "M"
    assert m.part("P").object("A").primitive.x == pytest.approx(1.0)


def test_wrapped_lengths_and_angles_in_a_model(tmp_path):
    text = (
        "(UNITS MM)\n"
        "(OBJECT (TYPE RECT) (X (INCH 1)) (Y 10) (Z (* 2 (MM 5))) (NAME A))\n"
        "(OBJECT (TYPE CYL) (RADIUS (INCH 0.5)) (LENGTH 4) (SIDES 12) (NAME B))\n"
        "(LINK B A (OFFSET (INCH (0.5 0 0.5))) (ANGLES (DEGREE (0 0 90))))\n"
        "(PART P A B)\n"
    )
    p = load(write(tmp_path, "w.lama", text)).part("P")
    a = p.object("A").primitive
    assert (a.x, a.y, a.z) == pytest.approx((INCH, 0.01, 0.01))
    b = p.object("B")
    assert (b.primitive.radius, b.primitive.length, b.primitive.sides) == pytest.approx((0.5 * INCH, 0.004, 12))
    assert b.frame.translation == pytest.approx((0.5 * INCH, 0.0, 0.5 * INCH))
    assert b.frame.axis(0) == pytest.approx((0.0, 1.0, 0.0), abs=1e-12)  # Rz(90) takes x to y


def test_loads_names_its_file():
    with pytest.raises(LamaModelError) as info:
        loads(box("A") + "\n(LINK A NOPE)")
    assert (info.value.span.file, info.value.span.line, info.value.span.column) == ("<string>", 2, 9)


# --- INCLUDE ------------------------------------------------------------------------------
def test_include_relative_to_the_including_file(tmp_path):
    write(tmp_path, "lib/cube.lama", "(UNITS MM)\n" + "(OBJECT (TYPE RECT) (X 10) (Y 10) (Z 10) (NAME A))\n(PART PA A)\n")
    write(tmp_path, "lib/wrap.lama", '(INCLUDE "cube.lama")\n')  # relative to lib/, not to the main file
    main = write(tmp_path, "main.lama", '(INCLUDE "lib/wrap.lama")\n' + box("B") + "\n(PART PB B)\n")
    m = load(main)
    assert m.top_parts == ("PA", "PB")
    # Each file has its own unit; the main file's is the model's.
    assert m.unit == "INCH"
    assert m.part("PA").object("A").primitive.x == pytest.approx(0.01)
    assert m.part("PB").object("B").primitive.x == pytest.approx(INCH)
    assert [Path(f).name for f in m.files] == ["cube.lama", "wrap.lama", "main.lama"]


def test_a_file_included_twice_is_read_once(tmp_path):
    write(tmp_path, "cube.lama", box("A") + "\n(PART PA A)\n")
    write(tmp_path, "sub/again.lama", '(INCLUDE "../cube.lama")\n')
    main = write(tmp_path, "main.lama", '(INCLUDE "cube.lama")\n(INCLUDE "cube.lama")\n(INCLUDE "sub/again.lama")\n')
    m = load(main)  # no "A already defined"
    assert m.top_parts == ("PA",)
    assert len(m.files) == 3
    assert sum(Path(f).name == "cube.lama" for f in m.files) == 1


def test_include_from_loads_is_relative_to_its_file(tmp_path):
    write(tmp_path, "cube.lama", box("A") + "\n(PART PA A)\n")
    m = loads('(INCLUDE "cube.lama")\n', str(tmp_path / "virtual.lama"))
    assert m.top_parts == ("PA",)


def test_include_cycle_is_an_error(tmp_path):
    write(tmp_path, "one.lama", '(INCLUDE "two.lama")\n')
    two_text = "; two\n   (INCLUDE \"one.lama\")\n"
    write(tmp_path, "two.lama", two_text)
    e, _ = load_error(tmp_path, '(INCLUDE "one.lama")\n', "main.lama")
    assert isinstance(e, LamaModelError)
    assert_at(e, tmp_path / "two.lama", 2, 13)
    assert "INCLUDE cycle" in e.message
    assert "one.lama -> two.lama -> one.lama" in e.message


def test_a_file_including_itself_is_a_cycle(tmp_path):
    e, p = load_error(tmp_path, box("A") + '\n(INCLUDE "self.lama")\n', "self.lama")
    assert_at(e, p, 2, 10)
    assert "self.lama -> self.lama" in e.message


def test_missing_include_points_at_the_string(tmp_path):
    text = box("A") + '\n(PART P A)\n  (INCLUDE "nowhere/none.lama")\n'
    e, p = load_error(tmp_path, text)
    assert isinstance(e, LamaModelError)
    assert_at(e, p, 3, 12)
    assert "expected a readable file" in e.message and "none.lama" in e.message
    assert e.render().split("\n")[2] == "    " + " " * 11 + "^" * len('"nowhere/none.lama"')


def test_include_needs_a_string(tmp_path):
    e, p = load_error(tmp_path, "(INCLUDE other.lama)\n")
    assert_at(e, p, 1, 1)
    assert 'expected (INCLUDE "file.lama")' in e.message


def test_errors_in_an_included_file_name_that_file(tmp_path):
    inner = write(tmp_path, "parts/inner.lama", box("A") + "\n\n(LINK A GHOST)\n")
    e, _ = load_error(tmp_path, '(INCLUDE "parts/inner.lama")\n', "main.lama")
    assert_at(e, inner, 3, 9)
    assert "found GHOST; objects: A" in e.message


def test_syntax_error_in_an_included_file(tmp_path):
    inner = write(tmp_path, "inner.lama", "(OBJECT (TYPE RECT)\n")
    e, _ = load_error(tmp_path, '(INCLUDE "inner.lama")\n', "main.lama")
    assert isinstance(e, LamaSyntaxError)
    assert_at(e, inner, 1, 1)


def test_missing_main_file_is_a_user_error(tmp_path):
    with pytest.raises(LamaModelError) as info:
        load(tmp_path / "absent.lama")
    assert "absent.lama" in info.value.message


# --- error cases ----------------------------------------------------------------------------
ROD_FILE = THESIS_ROD
ERRORS = [
    # id, file text, token the error points at (nth occurrence), pieces of the message
    ("unknown TYPE", "(OBJECT (TYPE SPHERE) (RADIUS 1) (NAME S))\n", ("SPHERE", 1),
     ["expected a TYPE of RECT, CYL, RECT-HOLE, CYL-HOLE, found SPHERE"]),
    ("LINK to an undefined object", box("A") + "\n" + box("B") + "\n(LINK A NOPE)\n", ("NOPE", 1),
     ["expected a defined object, found NOPE", "objects: A, B"]),
    ("LINK of an undefined object", box("A") + "\n(LINK GHOST A)\n", ("GHOST", 1),
     ["found GHOST", "objects: A"]),
    ("LINK to a part", ROD_FILE + box("C") + "\n(LINK C ROD)\n", ("ROD)", 1),
     ["expected an object, found the part ROD", "its root is BAR"]),
    ("bad unit", "(UNITS FURLONG)\n", ("FURLONG", 1), ["expected (UNITS INCH|MM|M), found FURLONG"]),
    ("UNITS with no unit", "(UNITS)\n", ("(UNITS", 1), ["expected (UNITS INCH|MM|M), found nothing"]),
    ("UNITS not at the top", box("A") + "\n  (UNITS MM)\n(PART P A)\n", ("(UNITS", 1),
     ["expected (UNITS ...) at the top of the file"]),
    ("UNITS twice", "(UNITS MM)\n(UNITS INCH)\n", ("(UNITS INCH", 1), ["at the top of the file"]),
    ("ALIAS naming nothing", ROD_FILE + "(ALIAS ROD SMALL-END-HOLE NOSUCH)\n", ("NOSUCH", 1),
     ["found NOSUCH", "members: BAR, PIN-END-CYL, PIN-END-HOLE, SHAFT-END-CYL, SHAFT-END-HOLE",
      "features: BACK, BOTTOM, CENTER, FRONT, LEFT, RIGHT, TOP"]),
    ("ALIAS path naming nothing", ROD_FILE + "(ALIAS ROD X [ROD BAR NOSUCH])\n", ("[ROD BAR", 1),
     ["expected a member or feature of BAR after [ROD BAR], found NOSUCH", "features: BACK, BOTTOM"]),
    ("ALIAS path into another part", ROD_FILE + "(ALIAS ROD X [PISTON TOP])\n", ("[PISTON", 1),
     ["expected a path inside ROD, found one into PISTON"]),
    ("ALIAS of an undefined part", ROD_FILE + "(ALIAS RODD X BAR)\n", ("RODD", 1),
     ["expected a defined part, found RODD; parts: ROD"]),
    ("ALIAS of a name it has", ROD_FILE + "(ALIAS ROD BAR PIN-END-HOLE)\n", ("BAR PIN", 1),
     ["expected a new name in ROD, found BAR"]),
    ("ALIAS twice", ROD_FILE + "(ALIAS ROD EE PIN-END-HOLE)\n(ALIAS ROD EE PIN-END-CYL)\n", ("EE", 2),
     ["found EE, which it already has"]),
    ("duplicate object name", box("A") + "\n" + box("B") + "\n" + box("A") + "\n", ("A)", 2),
     ["expected a new name, found A, already defined at {file}:1:1"]),
    ("duplicate part name", box("A") + "\n(PART P A)\n" + box("B") + "\n(PART P B)\n", ("P B", 1),
     ["expected a new name, found P, already defined at {file}:2:1"]),
    ("part named like an object", box("A") + "\n(PART A A)\n", ("A A", 1), ["found A, already defined at {file}:1:1"]),
    ("object named like a part", box("A") + "\n(PART P A)\n" + box("P") + "\n", ("P)", 1),
     ["found P, already defined at {file}:2:1"]),
    ("object in no PART", box("A") + "\n" + box("B") + "\n(PART P A)\n", ("(OBJECT", 2),
     ["expected every object to be a member of a PART, found B in none"]),
    ("part with two roots", box("A") + "\n" + box("B") + "\n\n(PART P A B)\n", ("(PART", 1),
     ["expected exactly one member of P without a LINK parent inside it (its root), found 2: A, B"]),
    ("link parent outside the part", box("A") + "\n" + box("B") + "\n(LINK B A)\n(PART P B)\n", ("(OBJECT", 1),
     ["expected every object to be a member of a PART, found A in none"]),
    ("member of two parts", box("A") + "\n(PART P A)\n(PART Q A)\n", ("A)", 3),
     ["expected A to be a member of one part, found it already in P"]),
    ("member twice", box("A") + "\n(PART P A A)\n", ("A)", 2), ["found A twice"]),
    ("undefined member", box("A") + "\n(PART P A GHOST)\n", ("GHOST", 1),
     ["expected a defined object or part as a member, found GHOST; objects: A"]),
    ("empty part", "(PART P)\n", ("(PART", 1), ["expected at least one member in the PART P"]),
    ("LINK to itself", box("A") + "\n(LINK A A)\n", ("A)", 2), ["found A linked to itself"]),
    ("LINK cycle", box("A") + "\n" + box("B") + "\n(LINK A B)\n(LINK B A)\n", ("A)", 2),
     ["expected no cycle of links"]),
    ("second LINK", box("A") + "\n" + box("B") + "\n(LINK A B)\n(LINK A B (OFFSET 1 0 0))\n", ("A B (", 1),
     ["expected A to be linked once", "the first is at {file}:3:1"]),
    ("LINK between two top-level parts", box("A") + "\n" + box("B") + "\n(PART P A)\n(LINK B A)\n(PART Q B)\n",
     ("(LINK B", 1), ["expected the PART Q, whose root B is LINKed to A, to be a member of a PART that also has A"]),
    ("LINK with two components", box("A") + "\n" + box("B") + "\n(LINK B A (OFFSET 1 2))\n", ("(OFFSET", 1),
     ["expected 3 components, found 2"]),
    ("LINK with an unknown property", box("A") + "\n" + box("B") + "\n(LINK B A (TWIST 1))\n", ("TWIST", 1),
     ["expected (OFFSET ...) or (ANGLES ...), found (TWIST ...)"]),
    ("angle in a length slot", "(OBJECT (TYPE RECT) (X (DEGREES 1)) (Y 1) (Z 1) (NAME A))\n", ("(DEGREES", 1),
     ["expected a length, found an angle"]),
    ("length in an angle slot", box("A") + "\n" + box("B") + "\n(LINK B A (ANGLES (INCH (0 0 1))))\n", ("(INCH", 1),
     ["expected an angle, found a length"]),
    ("negative size", "(OBJECT (TYPE CYL) (RADIUS -0.1) (LENGTH 1) (NAME A))\n", ("-0.1", 1),
     ["expected a positive RADIUS, found -0.1"]),
    ("missing size", "(OBJECT (TYPE RECT) (X 1) (Y 1) (NAME A))\n", ("(OBJECT", 1),
     ["expected (Z ...) in the RECT OBJECT A"]),
    ("property of another type", "(OBJECT (TYPE RECT) (X 1) (Y 1) (Z 1) (RADIUS 1) (NAME A))\n", ("RADIUS", 1),
     ["expected a property of a RECT (NAME, TYPE, X, Y, Z), found RADIUS"]),
    ("two SIDES", "(OBJECT (TYPE CYL) (RADIUS 1) (LENGTH 1) (SIDES 2) (NAME A))\n", ("2)", 1),
     ["expected SIDES to be an integer of at least 3, found 2"]),
    ("OBJECT without TYPE", "(OBJECT (NAME A))\n", ("(OBJECT", 1), ["expected (TYPE RECT|CYL|RECT-HOLE|CYL-HOLE)"]),
    ("a property twice", "(OBJECT (TYPE RECT) (X 1) (X 2) (Y 1) (Z 1) (NAME A))\n", ("(X 2", 1),
     ["expected one (X ...), found a second"]),
    ("unknown form", box("A") + "\n(PART P A)\n(FROB P)\n", ("FROB", 1),
     ["expected one of the forms", "INCLUDE", "LINK", "OBJECT", "PART", "UNITS", "found (FROB ...)"]),
    ("a bare atom at the top", "BAR\n", ("BAR", 1), ["expected a form (NAME ...), found BAR"]),
    ("bad MATERIAL", box("A") + "\n(PART P A (MATERIAL GOLD))\n", ("GOLD", 1),
     ["expected a MATERIAL of STEEL, ALUMINIUM", "found GOLD"]),
    ("syntax error", box("A") + "\n(PART P A\n", ("(PART", 1), ["expected ')' to close this '('"]),
    # A vector where one length is expected, or an overflowing literal: user
    # errors that point at the value, never an internal crash.
    ("a vector as a size", "(OBJECT (TYPE RECT) (X (INCH (1 2 3))) (Y 1) (Z 1) (NAME A))\n(PART P A)\n", ("(1 2 3)", 1),
     ["found a list"]),
    ("an infinite size", "(OBJECT (TYPE RECT) (X 1e400) (Y 1) (Z 1) (NAME A))\n(PART P A)\n", ("1e400", 1),
     ["expected a finite number, found 1e400"]),
]


@pytest.mark.parametrize("name, text, token, pieces", ERRORS, ids=[c[0] for c in ERRORS])
def test_load_errors(tmp_path, name, text, token, pieces):
    e, p = load_error(tmp_path, text)
    assert isinstance(e, (LamaModelError, LamaSyntaxError))
    line, column = where(text, *token)
    assert_at(e, p, line, column)
    for piece in pieces:
        assert piece.format(file=p) in e.message, e.render()
    # The rendered error shows the offending line and a caret under the column.
    shown = e.render().split("\n")
    assert shown[1] == "    " + text.split("\n")[line - 1]
    assert shown[2].index("^") == 4 + column - 1


def test_an_infinite_offset_is_a_user_error(tmp_path):
    text = box("A") + "\n" + box("B") + "\n(LINK B A (OFFSET 1e400 0 0))\n(PART P A B)\n"
    e, p = load_error(tmp_path, text)
    assert e.span is not None and e.span.file == str(p) and e.span.line == 3


def test_error_leaves_no_model(tmp_path):
    # Nothing half-loaded: a later error loses the whole file, a fixed file loads whole.
    p = write(tmp_path, "m.lama", THESIS_ROD + "(LINK NOPE BAR)\n")
    with pytest.raises(LamaModelError):
        load(p)
    p.write_text(THESIS_ROD)
    assert load(p).top_parts == ("ROD",)


# --- parts and feature paths ---------------------------------------------------------------
def test_model_part_lookup(piston):
    assert piston.part("rod") is piston.parts["ROD"]
    with pytest.raises(LamaModelError) as info:
        piston.part("CRANKSHAFT")
    assert "found CRANKSHAFT; parts: ROD, PISTON-PIN, PISTON" in info.value.message


def test_alias_resolves_to_its_target(piston):
    r = piston.resolve("[ROD SMALL-END-HOLE]")
    assert r.path == ("ROD", "PIN-END-HOLE")
    assert r.obj.name == "PIN-END-HOLE"
    assert r.feature is None
    assert isinstance(r.primitive, Cylinder) and r.primitive.negative
    assert r.frame.translation == pytest.approx((0, 0, -0.444 * INCH), abs=1e-15)
    # ... and through the alias on to a feature.
    top = piston.resolve("[ROD SMALL-END TOP]")
    assert top.path == ("ROD", "PIN-END-CYL", "TOP")
    assert isinstance(top.feature, Face)
    assert top.feature.normal == pytest.approx((1, 0, 0), abs=1e-12)
    assert top.feature.center == pytest.approx((0.08 * INCH, 0, -0.444 * INCH), abs=1e-15)


def test_back_face_of_the_bar_faces_plus_y(piston):
    r = piston.resolve("[rod bar back]")
    assert r.path == ("ROD", "BAR", "BACK")
    assert isinstance(r.feature, Face) and r.feature.name == "BACK"
    assert r.feature.normal == pytest.approx((0, 1, 0), abs=1e-12)
    assert r.feature.center == pytest.approx((0, 0.1 * INCH, 0), abs=1e-15)
    assert r.feature.half_extent == pytest.approx((0.1 * INCH, 0.31 * INCH))


def test_pin_side_is_its_curved_side(piston):
    r = piston.resolve("[PISTON-PIN SIDE]")
    assert r.path == ("PISTON-PIN", "SIDE")
    assert isinstance(r.feature, CurvedSide)
    assert r.feature.kind == "SIDE"
    assert r.feature.radius == pytest.approx(0.0805 * INCH)
    assert r.feature.half_length == pytest.approx(0.275 * INCH)
    assert r.feature.axis == pytest.approx((0, 0, 1))


def test_piston_top_is_its_roots_top(piston):
    r = piston.resolve("[PISTON TOP]")
    assert r.path == ("PISTON", "TOP")
    assert r.obj is None
    assert isinstance(r.feature, Face)
    assert r.feature.normal == pytest.approx((0, 0, 1))
    assert r.feature.center == pytest.approx((0, 0, 0.3 * INCH))
    assert r.feature.radius == pytest.approx(0.295 * INCH)
    center = piston.resolve("[PISTON CENTER]")
    assert isinstance(center.feature, Center)
    whole = piston.resolve("[PISTON]")
    assert (whole.obj, whole.feature, whole.path) == (None, None, ("PISTON",))


def test_resolve_accepts_names_and_nodes(piston):
    assert piston.resolve(("rod", "bar", "top")).path == ("ROD", "BAR", "TOP")
    (fp,) = parse("[ROD BIG-END-HOLE]")
    assert piston.resolve(fp).path == ("ROD", "SHAFT-END-HOLE")


RESOLVE_ERRORS = [
    ("[ROD NOSUCH]",
     ["expected a member or feature of ROD after [ROD], found NOSUCH",
      "members: BAR, PIN-END-CYL, PIN-END-HOLE, SHAFT-END-CYL, SHAFT-END-HOLE",
      "aliases: BIG-END, BIG-END-HOLE, SMALL-END, SMALL-END-HOLE",
      "features: BACK, BOTTOM, CENTER, FRONT, LEFT, RIGHT, TOP"]),
    ("[NOPE X]", ["expected a part at the start of the feature path, found NOPE", "parts: ROD, PISTON-PIN, PISTON"]),
    ("[ROD BAR SIDE]", ["expected a member or feature of BAR after [ROD BAR], found SIDE",
                        "features: BACK, BOTTOM, CENTER, FRONT, LEFT, RIGHT, TOP"]),
    ("[PISTON-PIN PIN FRONT]", ["found FRONT", "features: BOTTOM, CENTER, SIDE, TOP"]),
    ("[ROD SMALL-END NOSUCH]", ["of PIN-END-CYL after [ROD PIN-END-CYL], found NOSUCH"]),
    ("[ROD BAR TOP EDGE]", ["expected the path to end after the feature TOP, found EDGE"]),
    ("(ROD BAR)", ["expected a feature path [PART MEMBER FEATURE]"]),
]


@pytest.mark.parametrize("text, pieces", RESOLVE_ERRORS, ids=[c[0] for c in RESOLVE_ERRORS])
def test_resolve_errors_list_what_is_there(piston, text, pieces):
    with pytest.raises(LamaModelError) as info:
        piston.resolve(text)
    for piece in pieces:
        assert piece in info.value.message


def test_resolve_error_of_a_path_from_a_file_points_at_it(piston):
    text = "(DROP\n   [ROD NOSUCH])"
    (form,) = parse(text, "prog.lama")
    fp = form.items[1]
    assert isinstance(fp, FeaturePath)
    with pytest.raises(LamaModelError) as info:
        piston.resolve(fp)
    assert (info.value.span.file, info.value.span.line, info.value.span.column) == ("prog.lama", 2, 4)
    assert info.value.render().startswith("prog.lama:2:4: expected a member or feature of ROD")
    (bad_part,) = parse("[CRANK X]", "prog.lama")
    with pytest.raises(LamaModelError) as info:
        piston.resolve(bad_part)
    assert (info.value.span.line, info.value.span.column) == (1, 1)


def test_alias_to_a_feature_and_to_an_alias(tmp_path):
    text = THESIS_ROD + "(ALIAS ROD SIDE-FACE BAR BACK)\n(ALIAS ROD FLANK SIDE-FACE)\n(ALIAS ROD HOLE [ROD PIN-END-HOLE])\n"
    m = load(write(tmp_path, "a.lama", text))
    for name in ("SIDE-FACE", "FLANK"):
        r = m.resolve(f"[ROD {name}]")
        assert r.path == ("ROD", "BAR", "BACK")
        assert r.feature.normal == pytest.approx((0, 1, 0), abs=1e-12)
    assert m.resolve("[ROD HOLE]").path == ("ROD", "PIN-END-HOLE")


def test_nested_part(tmp_path):
    text = (
        "(OBJECT (TYPE CYL) (RADIUS 0.0805) (LENGTH 0.55) (NAME PIN))\n(PART PISTON-PIN PIN)\n"
        "(OBJECT (TYPE CYL) (RADIUS 0.1) (LENGTH 0.05) (NAME CLIP))\n"
        "(LINK CLIP PIN (OFFSET 0 0 0.3))\n(PART PIN-ASM PISTON-PIN CLIP)\n"
    )
    m = load(write(tmp_path, "n.lama", text))
    assert m.top_parts == ("PIN-ASM",)
    assert set(m.parts) == {"PISTON-PIN", "PIN-ASM"}
    asm = m.part("PIN-ASM")
    assert asm.root == "PIN"
    assert set(asm.subparts) == {"PISTON-PIN"}
    assert m.resolve("[PIN-ASM PISTON-PIN SIDE]").path == ("PIN-ASM", "PISTON-PIN", "SIDE")
    assert m.resolve("[PIN-ASM CLIP TOP]").feature.center == pytest.approx((0, 0, 0.325 * INCH))


def test_an_alias_may_rename_a_face(piston):
    # "A part's faces are its root's faces, unless aliased" (LANGUAGE.md 3).
    m = loads(PISTON.read_text() + "(ALIAS PISTON TOP PIN-HOLE)\n", str(PISTON))
    assert m.resolve("[PISTON TOP]").path == ("PISTON", "PIN-HOLE")
    assert m.resolve("[PISTON BODY TOP]").path == ("PISTON", "BODY", "TOP")
    assert piston.resolve("[PISTON TOP]").path == ("PISTON", "TOP")
