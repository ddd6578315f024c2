"""``lama plot PLAN --contacts`` (lama.view.contacts_plot): the bars are the
contact histories' numbers, and the CONTACT? windows the generated tests'.

The compiled Inoue plan's landing (DROP-INTO's X motion) meets the block's
face around the hole's mouth: one desired, unavoidable contact, whose window
the program tests; its turn and its shift meet nothing.  The SVG is read as
data: each panel's two invisible scale marks (displacement 0 and the motion's
length) map the drawn x back to displacements.
"""

import json
import re
import subprocess
import sys
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest

pytest.importorskip("matplotlib")

from lama.feedback.compile import compile_plan  # noqa: E402
from lama.units import INCH  # noqa: E402
from lama.view.contacts_plot import contacts_data  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PLAN = ROOT / "examples" / "inoue" / "plan.lama"
SVG = "{http://www.w3.org/2000/svg}"


def _xs(group) -> list[float]:
    """The x coordinates of a group's first path."""
    path = next(group.iter(SVG + "path"))
    numbers = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", path.get("d"))]
    return numbers[0::2]


@pytest.fixture(scope="module")
def compiled():
    return compile_plan(PLAN)


def test_the_panels_hold_the_contact_histories_numbers(compiled):
    panels = contacts_data(compiled)
    histories = [(at, h) for s in compiled.steps for at, h in s.instance.histories]
    assert [p.at for p in panels] == [at for at, _ in histories]
    for p, (at, h) in zip(panels, histories):
        assert len(p.bars) == len(h.contacts)
        for b, c in zip(p.bars, h.contacts):
            k = 1.0 / INCH if h.motion.kind == "TRANSLATION" else 180.0 / 3.141592653589793
            assert (b.earliest, b.latest) == pytest.approx((c.earliest * k, c.latest * k))
            assert set(b.classes) == set(c.classes)
    landing = next(p for p in panels if p.at == "DROP LANDING")
    (bar,) = landing.bars
    assert {"desired", "unavoidable"} <= set(bar.classes) and bar.world.startswith("BLOCK")
    (window,) = landing.windows  # the program's (CONTACT? X lo hi) brackets the contact
    assert window[0] <= bar.earliest and bar.latest <= window[1]
    tests = [(float(a), float(b)) for a, b in re.findall(r"\(CONTACT\? X ([-0-9.e]+) ([-0-9.e]+)\)", compiled.text)]
    assert any(t == pytest.approx(window) for t in tests), tests
    assert all(not p.bars for p in panels if p.at != "DROP LANDING")


def test_the_svg_draws_each_bar_and_window_where_its_numbers_say(compiled, tmp_path):
    out = tmp_path / "contacts.svg"
    r = subprocess.run([sys.executable, "-m", "lama.cli", "plot", str(PLAN), "--contacts", "-o", str(out), "--json"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    root = ET.parse(out).getroot()
    groups = {g.get("id"): g for g in root.iter(SVG + "g") if g.get("id")}
    for k, motion in enumerate(doc["motions"]):
        x0, x1 = _xs(groups[f"scale-{k}-0"])[0], _xs(groups[f"scale-{k}-1"])[0]
        to_data = lambda x: (x - x0) / (x1 - x0) * motion["length"]  # noqa: E731
        for j, c in enumerate(motion["contacts"]):
            xs = _xs(groups[f"contact-{k}-{j}"])
            tol = 1e-3 * motion["length"] + 1e-6
            assert to_data(min(xs)) == pytest.approx(c["earliest"], abs=tol)
            assert to_data(max(xs)) == pytest.approx(max(c["latest"], c["earliest"] + 1e-3 * motion["length"]), abs=tol)
        for i, (lo, hi) in enumerate(motion["windows"]):
            xs = _xs(groups[f"window-{k}-{i}"])
            assert (to_data(min(xs)), to_data(max(xs))) == pytest.approx((lo, hi), abs=1e-3 * motion["length"])
    assert sum(len(m["contacts"]) for m in doc["motions"]) == 1


def test_a_missing_plan_is_refused_with_exit_2(tmp_path):
    r = subprocess.run([sys.executable, "-m", "lama.cli", "plot", str(tmp_path / "none.lama"), "--contacts",
                        "-o", str(tmp_path / "c.svg")], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "none.lama" in r.stderr
