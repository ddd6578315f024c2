"""The bundled example loads and the CLI answers (fast end-to-end check)."""

from lama.cli import example_path, main
from lama.read.model import load


def test_piston_example_has_its_three_parts():
    model = load(example_path("piston", "parts.lama"))
    assert model.top_parts == ("ROD", "PISTON-PIN", "PISTON")


def test_help_exits_zero(capsys):
    try:
        main(["--help"])
    except SystemExit as e:
        assert e.code == 0
    assert "check" in capsys.readouterr().out


def test_demo_checks_the_cell_and_exports_every_part(tmp_path, capsys):
    import json

    from lama.geometry.glb import read_glb

    assert main(["demo", "--out", str(tmp_path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["cell"]["parts"]) == {"ROD", "PISTON-PIN", "PISTON"}
    assert len(doc["exported"]) == 3
    vertices, faces = read_glb(tmp_path / "rod.glb")
    assert len(faces) > 0 and vertices.shape[1] == 3
    # and the thesis's pick and place of the rod onto the pin (IV.8)
    pick = doc["pick_and_place"]
    assert pick["ok"] and pick["grasp"]["grasp_set"] == "SHAFT-END-CYL LGSET[2]"
    assert pick["path"]["method"] == "rise-above" and "PISTON" in pick["path"]["straight"]["blocking"]
