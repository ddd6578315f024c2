"""Property (issue 11): parts placed by random combinations of relations on
random cells (seeded).  Every placement found satisfies every relation on the
state (``evaluate``) and collides with nothing on raw coal; a placement not
found names its evidence (the relations whose ranges met nothing, or the
obstacles that filled them)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lama.constraints.placement import NoPlacement, build_world
from lama.errors import LamaModelError
from lama.read import loads
from tests.constraints.test_placement_ranges import assert_legal

FACES = ("LEFT", "RIGHT", "FRONT", "BACK")
ORDERS = ("LEFT-OF", "RIGHT-OF", "IN-FRONT-OF", "BEHIND", "WEAK-LEFT-OF", "WEAK-RIGHT-OF", "WEAK-BEHIND",
          "WEAK-IN-FRONT-OF")


def _obstacles(rng):
    """Two to four boxes and a post, apart from each other (their bounding discs)."""
    out = []
    discs = []
    turned = rng.random() < 0.5
    while len(out) < int(rng.integers(3, 6)):
        c = rng.uniform(-4, 4, 2)
        if len(out) == 0:
            r = float(rng.uniform(0.3, 0.8))
            shape = f"(TYPE CYL) (RADIUS {r:.3f}) (LENGTH 2)"
            angle = 0.0
        else:
            x, y = rng.uniform(0.5, 3.0), rng.uniform(0.3, 1.0)
            r = math.hypot(x, y) / 2
            shape = f"(TYPE RECT) (X {x:.3f}) (Y {y:.3f}) (Z {rng.uniform(0.5, 2.0):.3f})"
            angle = float(rng.choice([0.0, 90.0, float(rng.uniform(0, 180))])) if turned else 0.0
        if any(np.linalg.norm(c - d) < r + rd + 0.05 for d, rd in discs):
            continue
        discs.append((c, r))
        z = "2" if "CYL" in shape else shape.split("(Z ")[1].rstrip(")")
        zc = float(z) / 2
        out.append(f"(OBSTACLE O{len(out)} {shape} (AT {c[0]:.3f} {c[1]:.3f} {zc:.4f}) (ANGLES 0 0 (DEGREES {angle:.3f})))")
    return out


def _relation(rng, n: int, depth: int = 0) -> str:
    other = f"O{int(rng.integers(1, n))}"
    any_other = f"O{int(rng.integers(0, n))}"
    kind = int(rng.integers(0, 9 if depth == 0 else 6))
    if kind <= 2:
        return f"({rng.choice(ORDERS)} [P] [{any_other}])"
    if kind == 3:
        return f"(ALIGNED+ [P {rng.choice(FACES)}] [{other} {rng.choice(FACES)}])"
    if kind == 4:
        return f"(AGAINST [P {rng.choice(FACES)}] [{other} {rng.choice(FACES)}])"
    if kind == 5:
        return f"(FACING+ [P {rng.choice(FACES)}] [{other} {rng.choice(FACES)}])"
    if kind == 6:
        return f"(OR {_relation(rng, n, 1)} {_relation(rng, n, 1)})"
    if kind == 7:
        return f"(AND {_relation(rng, n, 1)} {_relation(rng, n, 1)})"
    return f"(NOT ({rng.choice(ORDERS)} [P] [{any_other}]))"


def _cell(rng) -> str:
    obstacles = _obstacles(rng)
    x, y, z = rng.uniform(0.4, 1.5, 3)
    rels = " ".join(_relation(rng, len(obstacles)) for _ in range(int(rng.integers(1, 3))))
    near = rng.uniform(-4, 4, 2)
    return "\n".join([
        "(UNITS INCH)",
        f"(OBJECT (TYPE RECT) (X {x:.3f}) (Y {y:.3f}) (Z {z:.3f}) (NAME P-BODY)) (PART P P-BODY)",
        "(TABLE (X 12) (Y 12))",
        *obstacles,
        f"(PLACE P SUCH-THAT (AGAINST [P BOTTOM] [TABLE TOP]) {rels} (NEAR {near[0]:.3f} {near[1]:.3f}))",
    ])


@pytest.mark.parametrize("seed", range(4))
def test_random_relations_on_random_cells_place_legally_or_say_why(seed):
    rng = np.random.default_rng(7_000 + seed)
    placed = 0
    for trial in range(6):
        text = _cell(rng)
        model = loads(text, f"random-{seed}-{trial}.lama")
        try:
            world, reports = build_world(model.cell, dict(model.parts))
        except NoPlacement as e:
            # Evidence: the relations whose ranges met nothing, or the obstacles.
            assert e.relations or e.obstacles, (text, str(e))
            continue
        except LamaModelError as e:
            # A relation that compiles to no range and cannot be checked either
            # (a face pair ranges do not relate) is refused at its place.
            assert e.span is not None, (text, str(e))
            continue
        assert_legal(model, world)
        placed += 1
    assert placed >= 2, "too few random cells were placeable for the property to say anything"
