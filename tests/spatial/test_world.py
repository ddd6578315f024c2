"""The world model: fixtures, hand, moves and attachments."""

import numpy as np
import pytest

from lama.errors import LamaModelError
from lama.geometry.frame import Frame
from lama.read import load
from lama.cli import example_path
from lama.spatial.world import Manipulator, Placed, Table, Vise, World
from lama.units import INCH

PARTS = load(example_path("piston", "parts.lama")).parts


def _world():
    fixtures = {"TABLE": Placed(Table().part(), Frame.identity())}
    parts = {
        "PISTON-PIN": Placed(PARTS["PISTON-PIN"], Frame.translation_only((0.1, 0.0, 0.01))),
        "PISTON": Placed(PARTS["PISTON"], Frame.translation_only((0.2, 0.0, 0.3 * INCH))),
    }
    return World(Manipulator(), Table(), None, fixtures, parts)


def test_table_top_is_z_zero_and_its_face_points_up():
    w = _world()
    top = w.world_feature(("TABLE", "TOP"))
    assert top.center[2] == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_allclose(top.normal, [0, 0, 1], atol=1e-15)
    assert top.half_extent == pytest.approx((12 * INCH, 12 * INCH))


def test_moving_a_part_carries_what_is_attached_to_it():
    w = _world().attach("PISTON", "PISTON-PIN")
    w2 = w.moved("PISTON-PIN", Frame.translation_only((0.1, 0.05, 0.01)))
    np.testing.assert_allclose(w2.parts["PISTON"].pose.translation, [0.2, 0.05, 0.3 * INCH], atol=1e-15)
    # The original world is unchanged: moves return a new value.
    np.testing.assert_allclose(w.parts["PISTON"].pose.translation, [0.2, 0.0, 0.3 * INCH], atol=1e-15)
    w3 = w.attach("PISTON", None).moved("PISTON-PIN", Frame.translation_only((0.0, 0.0, 0.01)))
    np.testing.assert_allclose(w3.parts["PISTON"].pose.translation, [0.2, 0.0, 0.3 * INCH], atol=1e-15)


def test_attachment_cycles_and_unknown_names_are_rejected():
    w = _world().attach("PISTON", "PISTON-PIN")
    with pytest.raises(LamaModelError, match="carried"):
        w.attach("PISTON-PIN", "PISTON")
    with pytest.raises(LamaModelError, match="parts: PISTON-PIN, PISTON"):
        w.placed("NOSUCH")


def test_hand_fingers_open_along_x_and_hand_frame_is_at_the_fingertips():
    hand = Manipulator().hand(opening=1.0 * INCH)
    b = hand.bounds()
    # Fingers' inner faces 1.0 in apart, each finger 0.25 in thick: outer x = +-0.75 in... wrist wider.
    f1 = hand.object("FINGER-1").polyhedron().bounds()
    f2 = hand.object("FINGER-2").polyhedron().bounds()
    assert f2[0][0] - f1[1][0] == pytest.approx(1.0 * INCH)
    assert b[0][2] == pytest.approx(0.0)  # fingertips at the hand frame
    assert b[1][2] == pytest.approx((0.75 + 0.8) * INCH)
    with pytest.raises(LamaModelError, match="opening"):
        Manipulator().hand(opening=2.0 * INCH)


def test_vise_jaws_are_apart_by_the_opening():
    v = Vise(opening=0.5 * INCH).part()
    a = v.object("FIXED-JAW").polyhedron().bounds()
    b = v.object("MOVING-JAW").polyhedron().bounds()
    assert b[0][1] - a[1][1] == pytest.approx(0.5 * INCH)


def test_the_hand_with_its_load_sweeps_over_every_intermediate_pose():
    from lama.spatial.swept import pose_at, sweep_all
    from lama.spatial.world import hand_with_load

    hand_pose = Frame.translation_only((0.1, 0.0, 0.01))
    w = _world().attach("PISTON-PIN", "HAND")
    pieces = hand_with_load(w, hand_pose)
    n_hand = len(pieces) - 1
    assert n_hand >= 3  # wrist and two fingers, then the pin
    start = hand_pose
    end = Frame.from_offset_angles((0.15, 0.05, 0.03), (0.0, 0.0, 0.4))
    cover = sweep_all(pieces, start, end)
    rng = np.random.default_rng(5)
    for s in rng.random(25):
        pose = pose_at(start, end, float(s))
        for piece in pieces:
            pts = pose.apply(piece.vertices)
            assert any(np.all(c.contains(pts, tol=1e-12)) for c in cover)


def test_the_reach_box_is_the_declared_reach_else_the_table_up_to_twelve_inches():
    declared = World(Manipulator(reach=((-0.1, -0.2, 0.01), (0.1, 0.2, 0.3))), Table(), None, {}, {})
    assert declared.reach_box() == ((-0.1, -0.2, 0.01), (0.1, 0.2, 0.3))
    default = World(Manipulator(), Table(x=10 * INCH, y=8 * INCH), None, {}, {})
    lo, hi = default.reach_box()
    assert lo == pytest.approx((-5 * INCH, -4 * INCH, 0.0)) and hi == pytest.approx((5 * INCH, 4 * INCH, 12 * INCH))
