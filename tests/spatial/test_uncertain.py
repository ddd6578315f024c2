"""Where the cell's parts may really be (lama.spatial.uncertain): a part resting on
the table, one clamped in the vise (which the physical backend moves, vise and
all, along every axis), one held by the hand; checked against the physical
backend's own samples."""

import numpy as np
import pytest

from lama.geometry.decompose import decompose
from lama.spatial.uncertain import interaction_solid, pose_uncertainty
from lama.sim.start import draw_start

from tests.grasp._helpers import example_world


def test_a_clamped_part_and_its_vise_are_uncertain_along_every_axis():
    w = example_world("inoue/cell.lama")  # BLOCK clamped, 0.005 in / 0.5 deg; PIN in the hand
    block = pose_uncertainty(w, "BLOCK")
    assert block is not None and block.vertical and block.source == "BLOCK"
    assert block.ranges().position == pytest.approx((0.005 * 0.0254,) * 3)
    vise = pose_uncertainty(w, "VISE")
    assert vise is not None and vise.source == "BLOCK" and vise.centre == block.centre
    assert pose_uncertainty(w, "PIN") is None  # the hand's load: its error is the accuracy
    assert pose_uncertainty(w, "TABLE") is None


def test_a_resting_part_keeps_its_support():
    w = example_world("piston/cell.lama")  # ROD on the table, 0.02 in / 5 deg
    rod = pose_uncertainty(w, "ROD")
    assert rod is not None and not rod.vertical and rod.ranges().position[2] == 0.0


@pytest.mark.parametrize("seed", range(4))
def test_the_physical_backends_samples_lie_in_the_interaction_volumes(seed):
    """The clamped block and the vise, wherever the start sampler (every backend's) draws them,
    lie inside their interaction volumes (every vertex of every convex piece)."""
    w = example_world("inoue/cell.lama")
    start = draw_start(w, seed)  # the one sampler, which every backend starts from
    for name, err in (("BLOCK", start.part_errors["BLOCK"]), ("VISE", start.vise_error)):
        assert np.abs(err.translation).max() > 0.0  # the sample really moves it
        cover = [pc.polyhedron for pc in interaction_solid(w, name).pieces]
        placed = w.placed(name)
        for piece in decompose(placed.part).pieces:
            for v in (err @ placed.pose).apply(piece.polyhedron.vertices):
                assert any(c.contains(v[None], tol=1e-9)[0] for c in cover), (name, v)
