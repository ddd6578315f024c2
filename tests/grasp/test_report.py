"""grasp_report: the JSON-ready dict and the text a future ``lama grasp`` prints."""

import json

import pytest

from lama.grasp import grasp_report

from tests.grasp._helpers import example_world, world_from
from tests.grasp.test_prune import HEMMED


def test_report_lists_every_grasp_set_and_the_chosen_grasp():
    w = example_world("piston/rod-onto-pin.lama")
    doc, text = grasp_report(w, "ROD", "INCH")
    json.dumps(doc)  # JSON-ready
    assert len(doc["grasp_sets"]) == 36  # 24 on the bar, 6 on each end
    by_name = {s["name"]: s for s in doc["grasp_sets"]}
    bar = by_name["BAR LGSET X/+Z"]
    assert bar["accessible"] and bar["units"] == ["in", "in"]
    assert bar["legal"] == []  # the thesis's hand cannot reach the bar beneath the shaft end
    assert {c["primitive"] for c in bar["ruled_out_by"]} == {"SHAFT-END-CYL", "BAR"}
    assert not by_name["PIN-END-CYL PGSET[1] TOP"]["accessible"]
    assert "not vertical" in by_name["PIN-END-CYL PGSET[1] TOP"]["reason"]
    assert doc["chosen"]["grasp_set"] == "SHAFT-END-CYL LGSET[2]"
    # between the shaft end's faces, over it, beside its hole
    assert doc["chosen"]["hand"]["offset"][0] == pytest.approx(6.0)
    assert abs(doc["chosen"]["hand"]["offset"][1] - 4.0) > 0.089 + 0.05
    assert doc["chosen"]["opening"] == pytest.approx(0.114 + 2 * 0.005)
    assert "chosen: SHAFT-END-CYL LGSET[2]" in text and "not accessible (30)" in text
    assert "ruled out at INITIAL: collision, WRIST with ROD SHAFT-END-CYL" in text


def test_report_converts_lengths_to_the_cells_unit_and_keeps_radians():
    w = example_world("piston/cell.lama")
    inch, _ = grasp_report(w, "PISTON", "INCH")
    mm, text = grasp_report(w, "PISTON", "MM")
    a = {s["name"]: s for s in inch["grasp_sets"]}["BODY PGSET[1] TOP"]
    b = {s["name"]: s for s in mm["grasp_sets"]}["BODY PGSET[1] TOP"]
    assert a["units"] == ["rad", "in"] and b["units"] == ["rad", "mm"]
    assert b["legal"][0][0] == pytest.approx(a["legal"][0][0])  # the angles
    assert b["legal"][0][1] == pytest.approx([25.4 * v for v in a["legal"][0][1]])
    assert b["legal_area"] == pytest.approx(25.4**2 * a["legal_area"])
    assert "mm" in text


def test_report_of_a_part_with_no_legal_grasp_says_why():
    w = world_from(HEMMED + "(OBSTACLE LID (TYPE RECT) (X 1.5) (Y 1.3) (Z 0.1) (AT 0 0.05 1.25))\n")
    doc, text = grasp_report(w, "BLOCK", "INCH")
    assert doc["chosen"] is None and "expected a legal grasp of BLOCK" in doc["failure"]
    assert "no legal grasp" in text
