"""Cost of ``lama view``: the size of the piston cell's page and the time it
takes to open in headless Chromium on this machine (issue 14: under 5 MB and
2 s), beside the Inoue page.

    python benchmarks/bench_view.py [--repeats 3]

Building each page is timed too.  The opening time is from navigation to the
page's ready flag (``window.lama.ready``), the median of the repeats, in one
browser; a page with nothing but its ready flag is opened first in the same
browser, as the baseline the ratio is taken against (the machines are shared
and noisy: compare the ratios).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from lama.cli import main as lama  # noqa: E402
from lama.view.headless import Browser, find_chromium  # noqa: E402

CELLS = {"piston": ROOT / "src/lama/examples/piston/cell.lama", "inoue": ROOT / "src/lama/examples/inoue/cell.lama"}
#: A page with nothing to draw but its own ready flag: what opening any page costs.
EMPTY = "<!doctype html><html><body><script>window.lama = {ready: true};</script></body></html>"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    if find_chromium() is None:
        sys.exit("bench_view: chromium is not installed (apt-get install chromium)")
    out = Path(tempfile.mkdtemp())
    (out / "empty.html").write_text(EMPTY)
    pages = {}
    for name, cell in CELLS.items():
        t0 = time.perf_counter()
        assert lama(["view", str(cell), "-o", str(out / f"{name}.html")]) == 0
        pages[name] = (out / f"{name}.html", time.perf_counter() - t0)
    with Browser(960, 640) as b:
        base = statistics.median(b.open(str(out / "empty.html")) for _ in range(args.repeats))
        print(f"{'page':<8} {'MB':>6} {'build s':>8} {'open s':>7} {'x empty':>8}")
        for name, (path, build) in pages.items():
            opened = statistics.median(b.open(str(path)) for _ in range(args.repeats))
            print(f"{name:<8} {path.stat().st_size / 1e6:>6.2f} {build:>8.2f} {opened:>7.2f} {opened / base:>8.1f}")
    print(f"(opening: navigation to window.lama.ready, median of {args.repeats}; empty page {base:.3f} s; "
          "issue 14's targets: piston under 5 MB and 2 s)")


if __name__ == "__main__":
    main()
