"""Start states checked (issue 11, deliverable 8; lama.constraints.start_state).

A part HELD-BY HAND sits between the fingers at START with the opening G
matching its width across them; a part CLAMPED-BY VISE sits between the jaws at
the vise's OPENING.  Anything else is an error at the PLACE line naming the
numbers in the cell's unit.  The tolerance is the manipulator's ACCURACY.
Cells: tests/data/start/ (each inconsistent start changes one number of
cell.lama).
"""

from pathlib import Path

import pytest

from lama.constraints.placement import build_world
from lama.errors import LamaModelError
from lama.read import loads

DATA = Path(__file__).resolve().parent / "data" / "start"
ROOT = Path(__file__).resolve().parents[1]
CELL = (DATA / "cell.lama").read_text()
CELL_MM = (DATA / "cell-mm.lama").read_text()
#: The lines of cell.lama's PLACEs (errors point at them).
ROD_LINE = next(i for i, t in enumerate(CELL.splitlines(), 1) if t.startswith("(PLACE ROD"))
BLOCK_LINE = next(i for i, t in enumerate(CELL.splitlines(), 1) if t.startswith("(PLACE BLOCK"))


def build(text: str, name: str = "start.lama"):
    model = loads(text, name)
    return build_world(model.cell, dict(model.parts))[0]


def refused(text: str) -> LamaModelError:
    with pytest.raises(LamaModelError) as e:
        build(text)
    return e.value


def changed(old: str, new: str, text: str = CELL) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


def test_the_consistent_starts_are_accepted():
    world = build(CELL)
    assert world.parts["ROD"].holder == "HAND" and world.parts["BLOCK"].holder == "VISE"
    build(CELL_MM)
    # the peg is measured where the pads face it: its shaft, 0.2 in, not its 0.6 in head
    assert build((DATA / "peg.lama").read_text()).parts["PEG"].holder == "HAND"


def test_a_rod_held_seven_inches_from_the_fingers_is_refused_at_its_place():
    e = refused(changed("(PLACE ROD (AT 3 2 2.3)", "(PLACE ROD (AT 10 2 2.3)"))
    # the fingers' inner faces at x = 3 +- 0.1, the rod's near side at 9.9
    assert e.span.line == ROD_LINE and "ROD, HELD-BY HAND" in e.message
    # measured between the space between the fingers and the rod's bounding box, both named
    assert "(the space between them: x 2.9 to 3.1," in e.message
    assert "found ROD's bounding box (x 9.9 to 10.1," in e.message and "6.8 in from that space" in e.message


def test_a_grip_opening_of_half_an_inch_on_a_rod_of_0_2_in_is_refused():
    e = refused(changed("(G 0.2)", "(G 0.5)"))
    assert e.span.line == ROD_LINE
    assert "expected the grip opening G" in e.message and "width of ROD across the fingers' pads, 0.2 in" in e.message
    assert "within the ACCURACY 0.005 in" in e.message and e.message.endswith("found 0.5 in")
    # narrower than the rod: the pads would stand inside it
    e = refused(changed("(G 0.2)", "(G 0.15)"))
    assert e.message.endswith("found 0.15 in")


def test_the_grip_tolerance_is_the_accuracy():
    # 0.2 +- 0.004 in (the pads 2 um inside the true cylinder) is within the
    # ACCURACY of 0.005 in; 0.2 +- 0.006 in is not.
    build(changed("(G 0.2)", "(G 0.204)"))
    build(changed("(G 0.2)", "(G 0.196)"))
    refused(changed("(G 0.2)", "(G 0.206)"))
    refused(changed("(G 0.2)", "(G 0.194)"))
    # with a coarser ACCURACY the same opening is accepted
    build(changed("(ACCURACY 0.005)", "(ACCURACY 0.01)", changed("(G 0.2)", "(G 0.206)")))


def test_a_held_part_off_centre_between_the_fingers_is_refused():
    # the centring grasp closes symmetrically: the rod 0.05 in to +x would put finger 2 inside it
    e = refused(changed("(PLACE ROD (AT 3 2 2.3)", "(PLACE ROD (AT 3.05 2 2.3)"))
    assert e.span.line == ROD_LINE and "centred on the hand's axis" in e.message
    assert "found its middle 0.05 in off it" in e.message


def test_the_width_across_a_turned_hand_is_measured_along_its_fingers():
    # the hand turned a quarter: its fingers close along the table's y
    block_in_hand = changed("(START (X 3) (Y 2) (Z 2) (R 0) (G 0.2))", "(START (X 3) (Y 2) (Z 2.2) (R {r}) (G {g}))",
                            changed("(PLACE ROD (AT 3 2 2.3) (HELD-BY HAND))", "(PLACE FLAT (AT 3 2 2.5) (HELD-BY HAND))",
                                    changed("(PART ROD ROD-BODY (MATERIAL STEEL))",
                                            "(PART ROD ROD-BODY (MATERIAL STEEL))\n"
                                            "(OBJECT (TYPE RECT) (X 0.5) (Y 0.3) (Z 0.6) (NAME FLAT-BODY))\n"
                                            "(PART FLAT FLAT-BODY)")))
    build(block_in_hand.format(r=0, g=0.5))
    build(block_in_hand.format(r="PI/2", g=0.3))
    e = refused(block_in_hand.format(r="PI/2", g=0.5))
    assert "width of FLAT across the fingers' pads, 0.3 in" in e.message and e.message.endswith("found 0.5 in")


def test_a_block_clamped_eight_inches_from_the_vise_is_refused_at_its_place():
    e = refused(changed("(PLACE BLOCK (AT -4 0 1.4)", "(PLACE BLOCK (AT 4 0 1.4)"))
    # the jaws from x = -4.75 to -3.25; the block's near side at 3.7
    assert e.span.line == BLOCK_LINE and "BLOCK, CLAMPED-BY VISE, between the jaws of the vise" in e.message
    assert "(the space between them: x -4.75 to -3.25," in e.message
    assert "found BLOCK's bounding box (x 3.7 to" in e.message and "6.95 in from that space" in e.message


def test_jaws_open_one_and_a_half_inches_on_a_one_inch_block_are_refused():
    e = refused(changed("(OPENING 1.0)", "(OPENING 1.5)"))
    assert e.span.line == BLOCK_LINE
    assert "expected the VISE's OPENING to match the width of BLOCK across the jaws, 1 in" in e.message
    assert e.message.endswith("found 1.5 in")
    # jaws closed on the block but 0.02 in off centre: a jaw stands in the block
    e = refused(changed("(PLACE BLOCK (AT -4 0 1.4)", "(PLACE BLOCK (AT -4 0.02 1.4)"))
    assert e.span.line == BLOCK_LINE and "VISE" in e.message and "BLOCK" in e.message


def test_a_block_clamped_above_the_jaws_is_refused():
    # the jaws 1 in tall from the base's top at z = 1; the block lifted 1 in clear of them
    e = refused(changed("(PLACE BLOCK (AT -4 0 1.4)", "(PLACE BLOCK (AT -4 0 2.4)"))
    assert e.span.line == BLOCK_LINE and "between the jaws" in e.message


def test_messages_speak_the_cells_unit():
    e = refused(changed("(G 5)", "(G 12)", CELL_MM))
    assert "width of ROD across the fingers' pads, 5 mm (within the ACCURACY 0.1 mm)" in e.message
    assert e.message.endswith("found 12 mm")
    e = refused(changed("(OPENING 25)", "(OPENING 38)", CELL_MM))
    assert "BLOCK across the jaws, 25 mm" in e.message and e.message.endswith("found 38 mm")
    e = refused(changed("(PLACE BLOCK (AT -100 0 35)", "(PLACE BLOCK (AT 100 0 35)", CELL_MM))
    assert "from that space" in e.message and " mm" in e.message and " in " not in e.message


@pytest.mark.parametrize("path", ["examples/inoue/cell.lama", "benchmarks/agreement/hand-to-vise.lama",
                                  "src/lama/examples/inoue/cell.lama"])
def test_the_bundled_starts_agree(path):
    model = loads((ROOT / path).read_text(), str(ROOT / path))
    build_world(model.cell, dict(model.parts))


def test_an_opening_left_out_is_the_full_one():
    e = refused(changed(" (G 0.2)", ""))
    assert "G at the MANIPULATOR's START (none given: fully open)" in e.message and e.message.endswith("found 1.5 in")
    e = refused(changed(" (OPENING 1.0)", ""))
    assert "the VISE's OPENING (none given: its MAX-OPENING)" in e.message and e.message.endswith("found 2 in")


@pytest.mark.parametrize("backend", ["kinematic", "physics"])
def test_every_backend_starts_from_a_start_lama_check_accepts(backend):
    # The peg held by its shaft (its head wider than the fingers' opening hangs
    # below them), and the cell's rod shifted off the fingers' centre by half the
    # ACCURACY: both backends start there, the fingers on the part and never in it.
    from lama.sim.registry import build_backend
    from lama.sim.start import nominal_start

    off = changed("(PLACE ROD (AT 3 2 2.3)", "(PLACE ROD (AT 3.0025 2 2.3)", CELL)
    for text in ((DATA / "peg.lama").read_text(), off):
        world = build(text)
        held = next(n for n, p in world.parts.items() if p.holder == "HAND")
        b = build_backend(backend, nominal_start(world))
        assert held in b.held()
        if backend == "physics":
            assert b.forces().g > 0.0  # squeezed from the start
