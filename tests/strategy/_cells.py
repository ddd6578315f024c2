"""Plans over the shipped cells, read from text as if written beside them."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from lama.constraints.placement import build_world
from lama.read.model import load, loads
from lama.read.plan import plan_of

EXAMPLES = Path(__file__).resolve().parents[2] / "src" / "lama" / "examples"


@lru_cache(maxsize=None)
def cell_world(cell: str):
    """The world of examples/<cell>/cell.lama (built once: FINDSPACE is slow)."""
    model = load(EXAMPLES / cell / "cell.lama")
    return build_world(model.cell, dict(model.parts))[0]


def plan_file(cell: str) -> str:
    """The name a test plan over ``cell`` is read under (INCLUDE "cell.lama" finds the cell)."""
    return str(EXAMPLES / cell / "test-plan.lama")


def read_plan(text: str, cell: str = "inoue"):
    """(plan, world) of a plan written as text beside examples/<cell>/cell.lama."""
    model = loads(text, file=plan_file(cell))
    return plan_of(model), cell_world(cell)


def world_of(text: str, file: str = "<cell>"):
    model = loads(text, file=file)
    return model, build_world(model.cell, dict(model.parts))[0]
