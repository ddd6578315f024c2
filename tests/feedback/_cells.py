"""Cells and the sampled check shared by the qualitative-simulation tests
(tests/feedback): every contact history is compared with the exact first
contacts of poses drawn inside its uncertainty (docs/feedback.md,
"Acceptance")."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from lama.constraints.placement import build_world
from lama.feedback.exact import displacement_tolerance, draw_pose, exact_contact
from lama.feedback.qsim import contact_history
from lama.geometry.frame import Frame
from lama.read.model import loads
from lama.spatial.world import Uncertainty
from lama.units import INCH

ROOT = Path(__file__).resolve().parents[2]
IN = INCH


def world_of(text: str | None = None, path: Path | None = None):
    if path is not None:
        model = loads(path.read_text(), file=str(path))
    else:
        model = loads(text)
    return build_world(model.cell, dict(model.parts))[0]


#: A block 1 x 0.5 x 0.8 in held by its x faces, the fingertips 0.2 in above its
#: bottom (z 0.5 .. 1.3), the hand at (3, 2, 0.7); its place in the hand is
#: known within 0.01 in.  WALL: a wall whose face stands 0.5 in from the
#: block's +y face, placed within 0.01 in, lower than the wrist.  PLATE: a plate 0.01 in thick under
#: the block's -x half.
HELD_BLOCK = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001)
             (START (X 3) (Y 2) (Z 0.7) (R 0) (G 1.0)))
(TABLE (X 24) (Y 24))
(PLACE BLOCK (AT 3 2 0.9) (HELD-BY HAND) (UNCERTAINTY (POSITION 0.01)))
"""
WALL = """(OBJECT (TYPE RECT) (X 3) (Y 0.5) (Z 1.2) (NAME WALL-BODY))
(PART WALL WALL-BODY)
(PLACE WALL (AT 3 3 0.6) (UNCERTAINTY (POSITION 0.01)))
"""
PLATE = """(OBJECT (TYPE RECT) (X 0.6) (Y 1.0) (Z 0.01) (NAME PLATE-BODY))
(PART PLATE PLATE-BODY)
(PLACE PLATE (AT 2.6 2 0.005))
"""
#: A bar 3 in long along y held at its middle (fingers on its x faces), the
#: hand at (3, 2, 1); a post that the bar's +y end meets when R turns
#: counter-clockwise by about 0.35 rad.
HELD_BAR = """(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.2) (Y 3.0) (Z 0.2) (NAME BAR-BODY))
(PART BAR BAR-BODY)
(OBJECT (TYPE RECT) (X 0.4) (Y 0.4) (Z 2.0) (NAME POST-BODY))
(PART POST POST-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001)
             (START (X 3) (Y 2) (Z 1.0) (R 0) (G 0.2)))
(TABLE (X 24) (Y 24))
(PLACE BAR (AT 3 2 1.1) (HELD-BY HAND) (UNCERTAINTY (POSITION 0.01) (ANGLE (DEGREES 2))))
(PLACE POST (AT 2.2 3.3 1.0) (UNCERTAINTY (POSITION 0.01) (ANGLE (DEGREES 1))))
"""


def inoue_world():
    return world_of(path=ROOT / "examples" / "inoue" / "cell.lama")


def piston_rod_world(uncertainty: Uncertainty = Uncertainty(0.002 * IN, math.radians(1.0), 0.0)):
    """examples/piston/rod-onto-pin.lama with the rod in the hand 0.3 in above
    its place on the pin (tests/grasp/_helpers.py ROD_DESTINATION: the small
    end's axis on the pin's, beside the pin's end): the fingers on the shaft
    end's flat faces (0.114 in apart), their tips 0.1 in below its axis.
    Returns (world, hand frame, opening)."""
    world = world_of(path=ROOT / "examples" / "piston" / "rod-onto-pin.lama")
    centre = np.array([1.045 * IN, 0.0, (1.5 + 0.444 + 0.3) * IN])
    world = world.moved("ROD", Frame.translation_only(centre)).attach("ROD", "HAND")
    parts = dict(world.parts)
    parts["ROD"] = replace(parts["ROD"], uncertainty=uncertainty)
    world = replace(world, parts=parts)
    hand = Frame.translation_only(centre + np.array([0.0, 0.0, (0.466 - 0.1) * IN]))
    return world, hand, 0.114 * IN


def check_against_samples(start, motion, samples: int = 24, seed: int = 0, history=None):
    """The history of ``motion`` and the exact stops of ``samples`` poses drawn
    in its uncertainty (every other one at the ranges' corners), each checked:
    its pairs are predicted, its displacement within one of the predicted
    intervals of its pair (within the documented tolerance), no later than the
    history's certain stop; every unavoidable contact is among its pairs; a
    motion that meets nothing has no certain contact.  ``history``: the one to
    check (default: :func:`contact_history` of ``start`` and ``motion``)."""
    history = contact_history(start, motion) if history is None else history
    tol = displacement_tolerance(start, motion)
    rng = np.random.default_rng(seed)
    stops = []
    for k in range(samples):
        stop = exact_contact(start, motion, draw_pose(start, rng, extreme=k % 2 == 1))
        stops.append(stop)
        if math.isinf(stop.displacement):
            assert history.stop >= motion.length - tol and not history.unavoidable, (k, history)
            continue
        assert stop.displacement <= history.stop + tol, (k, stop, history.stop)
        for pair in stop.pairs:
            predicted = history.for_pair(*pair)
            assert predicted, f"sample {k}: {pair} at {stop.displacement} not predicted: {history.contacts}"
            assert any(c.covers(stop.displacement, tol) for c in predicted), (k, stop, predicted)
        for c in history.unavoidable:
            assert c.pair in stop.pairs, (k, c, stop)
    return history, stops
