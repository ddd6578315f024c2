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
