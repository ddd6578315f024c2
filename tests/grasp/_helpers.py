"""Shared fixtures of the grasp tests: worlds from cell text, the IV.8 operation,
and an independent collision check on raw coal shapes."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import coal
import numpy as np

from lama.constraints.placement import build_world
from lama.geometry.frame import Frame
from lama.geometry.primitives import Cuboid
from lama.grasp.operation import Operation, Reaction
from lama.read.model import load
from lama.units import INCH as IN
from tests._shared import world_from  # noqa: F401  (the grasp tests' cells)
EXAMPLES = Path(__file__).resolve().parents[2] / "src" / "lama" / "examples"


@lru_cache(maxsize=None)
def example_world(name: str):
    model = load(EXAMPLES / name)
    return build_world(model.cell, dict(model.parts))[0]


#: The rod on the pin (fig. 4.20's insertion): its small end's hole coaxial with
#: the pin, centred in the piston's cavity, its face 0.003 in from the pin's end.
ROD_DESTINATION = Frame.translation_only((1.045 * IN, 0.0, (1.5 + 0.444) * IN))
#: Then the pin is pushed through the small end (I.1): it drags the rod along +x
#: at the small end's hole (a 2 N friction force) while the hand holds it.
ROD_INSERTION = Operation("ROD", (ROD_DESTINATION,),
                          reactions=(Reaction((0.0, 0.0, -0.444 * IN), (2.0, 0.0, 0.0)),), name="INSERT ROD ONTO PIN")


def _coal_shapes(part, pose: Frame):
    """(label, coal shape, transform) of every positive primitive, holes ignored
    (a hand clear of the solid primitives is clear of the part)."""
    out = []
    for o in part.objects:
        if o.negative:
            continue
        f = pose @ o.frame
        p = o.primitive
        shape = coal.Box(p.x, p.y, p.z) if isinstance(p, Cuboid) else coal.Cylinder(p.radius, p.length)
        out.append((o.name, shape, coal.Transform3s(f.rotation, f.translation)))
    return out


def raw_clearance(world, hand_part, hand_frame: Frame, skip=()) -> dict[tuple[str, str], float]:
    """Signed distance (coal, true cylinders) from the hand at ``hand_frame`` to
    every primitive of the cell: {(solid, primitive): distance}."""
    req = coal.DistanceRequest()
    req.enable_signed_distance = True
    res = coal.DistanceResult()
    hand = _coal_shapes(hand_part, hand_frame)
    out = {}
    for name, placed in world.placed_all().items():
        if name in skip:
            continue
        for label, shape, tf in _coal_shapes(placed.part, placed.pose):
            d = np.inf
            for _, hs, htf in hand:
                res.clear()
                d = min(d, coal.distance(hs, htf, shape, tf, req, res))
            out[(name, label)] = d
    return out
