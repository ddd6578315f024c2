"""The physical backend (lama.sim.physics, lama.sim.mjcf) on MuJoCo.

Short physical runs (seconds of simulated time each) that would fail if the
backend were wrong: a soft-contact false pass (penetration measured on the true
solids, asserted well below the clearance, ../shared/PHYSICS.md), guarded stops,
grip widths, the vise's hold, a jam ending by TIME, one-tick contact detection.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from lama.constraints.evaluate import evaluate  # noqa: E402
from lama.constraints.placement import build_world  # noqa: E402
from lama.constraints.relations import Ref, Relation  # noqa: E402
from lama.geometry.decompose import decompose  # noqa: E402
from lama.read import load, loads  # noqa: E402
from lama.sim import mjcf  # noqa: E402
from lama.sim.physics import (  # noqa: E402
    CONTROL_PERIOD,
    PhysicsBackend,
    PhysicsOptions,
    cylinder_depth,
    polytope_depth,
)
from lama.sim.physics.penetration import _box_shape, _cylinder_overlap  # noqa: E402
from lama.sim.registry import backend_at  # noqa: E402
from lama.sim.start import Sampling  # noqa: E402
from lama.sim.protocol import AxisMotion, ForceTest, ManipulatorBackend, MotionCommand, MotionRejected, Termination  # noqa: E402
from tests._shared import world_from

from lama.units import INCH  # noqa: E402
CELL = Path(__file__).resolve().parents[2] / "src" / "lama" / "examples" / "inoue" / "cell.lama"
PIN_RADIUS = 0.0805 * INCH
HOLE_RADIUS = 0.081 * INCH
CLEARANCE = HOLE_RADIUS - PIN_RADIUS
FACE_X = -0.25 * INCH  # the block's front face
PIN_HALF = 0.275 * INCH
#: Nominal geometry: neither the parts' uncertainty nor the hand's positioning error drawn.
NOMINAL = Sampling(uncertainty=False, positioning_error=False)


def physics(world, seed, start=None, options=None, sampling=Sampling()):
    """The physical backend on ``world``, its errors drawn from ``seed`` (lama.sim.start)."""
    return backend_at("physics", world, seed, start, options, sampling)
FITS = Relation("FITS-IN", (Ref(("PIN", "PIN-BODY")), Ref(("BLOCK", "HOLE"))))


@pytest.fixture(scope="module")
def inoue():
    model = load(CELL)
    world, _ = build_world(model.cell, dict(model.parts))
    # The cell states its start: the PIN in the hand, the BLOCK in the vise, the hand's axes.
    return world, dict(world.manipulator.start)


@pytest.fixture(scope="module")
def post_world():
    text = "(UNITS INCH)(MANIPULATOR LITTLE-ROBOT)(TABLE (X 12) (Y 12))" \
           "(OBSTACLE POST (TYPE RECT) (X 3) (Y 3) (Z 0.5) (AT 0 0 0.25))"
    world, _ = build_world(loads(text).cell, {})
    return world


@pytest.fixture(scope="module")
def pin_on_table():
    return world_from("(UNITS INCH)(OBJECT (TYPE CYL) (RADIUS 0.0805) (LENGTH 0.55) (NAME PIN-BODY))"
                 "(PART PIN PIN-BODY (MATERIAL STEEL))(MANIPULATOR LITTLE-ROBOT)(TABLE (X 12) (Y 12))"
                 "(PLACE PIN (AT 0.01 0 0.0805) (ANGLES (DEGREES 90) 0 0))")


def tip(backend) -> np.ndarray:
    return backend.part_pose("PIN").apply(np.array([0.0, 0.0, PIN_HALF]))


def move(backend, axis, by, stop=40.0, **kw):
    return backend.execute(MotionCommand((AxisMotion(axis, by, **kw),), emergency_stop=stop))


# --- the model ---------------------------------------------------------------------------------


def test_model_has_one_mesh_per_convex_piece_and_the_mechanism(inoue):
    world, start = inoue
    md = mujoco.MjModel.from_xml_string(mjcf.model_xml(world, start))
    for name, placed in world.parts.items():
        n = len(decompose(placed.part).pieces)
        geoms = [i for i in range(md.ngeom) if md.geom(i).name.startswith(name + "/")]
        assert len(geoms) == n
        assert all(md.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH for g in geoms)
        # Mass from the part's density over the exact pieces.
        volume = sum(p.volume() for p in decompose(placed.part).pieces)
        assert md.body_mass[md.body(name).id] == pytest.approx(placed.part.density * volume, rel=1e-6)
    assert md.opt.timestep == 1e-4
    assert md.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert md.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    for axis in ("X", "Y", "Z", "R", "G", "VRY", "VG"):
        md.actuator(axis)
    assert md.sensor(mjcf.SENSOR_FORCE).type == mujoco.mjtSensor.mjSENS_FORCE
    assert md.sensor(mjcf.SENSOR_TORQUE).type == mujoco.mjtSensor.mjSENS_TORQUE
    # The force sensor's site is on a jointless child of the carriage.
    hand = md.body(mjcf.BODY_HAND).id
    assert md.body_jntnum[hand] == 0 and md.body_parentid[hand] == md.body(mjcf.BODY_CARRIAGE).id


def test_backend_is_a_manipulator_backend_and_rejects_unreachable_targets(post_world):
    b = physics(post_world, seed=0, start={"Z": 1.0 * INCH})
    assert isinstance(b, ManipulatorBackend)
    assert b.axes == ("X", "Y", "Z", "R", "G", "VRY", "VG")
    with pytest.raises(MotionRejected):
        move(b, "Z", -2.0 * INCH)
    with pytest.raises(MotionRejected):
        move(b, "RX", 0.1)


# --- penetration on the true solids -----------------------------------------------------------


def test_cylinder_depth_matches_analytic_overlaps():
    box = _box_shape((2.0, 2.0, 2.0))
    # A side 0.25 into a face, a tilted axis, a rim 0.05 past a face, apart.
    assert cylinder_depth([0, 0, 0], [1, 0, 0], 1.0, 2.0, box.vertices + [0, 1.75, 0], box.normals, box.edges) == pytest.approx(0.25)
    a = np.array([1.0, 0.0, 0.1]) / math.hypot(1.0, 0.1)
    # Tilted about y: the deepest point of the side is an end's rim.
    expect = 1.0 + 2.0 * abs(a[2]) + 1.0 * math.sqrt(1 - a[2] ** 2) - 2.9
    got = cylinder_depth([0, 0, 0], a, 1.0, 2.0, box.vertices + [0, 0, 3.9], box.normals, box.edges)
    assert got == pytest.approx(max(expect, 0.0), abs=1e-9)
    assert cylinder_depth([0, 0, 0], [0, 0, 1], 1.0, 2.0, box.vertices + [0.5, 0, 2.95], box.normals, box.edges) == pytest.approx(0.05)
    assert cylinder_depth([0, 0, 0], [1, 0, 0], 1.0, 2.0, box.vertices + [0, 2.01, 0], box.normals, box.edges) == 0.0


def _fibonacci_sphere(n: int) -> np.ndarray:
    """``n`` unit vectors spread evenly over the sphere (a Fibonacci lattice)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = k * math.pi * (3.0 - math.sqrt(5.0))
    rho = np.sqrt(1.0 - z * z)
    return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])


def test_cylinder_depth_lies_between_the_deepest_point_and_a_dense_search():
    """The depth never understates the true one, which is at least the deepest
    point of the cylinder inside the box (a lower bound from sampled points), and
    is no worse than a dense search of directions (an upper bound)."""
    rng = np.random.default_rng(7)
    box = _box_shape((2.0, 2.0, 2.0))
    U = _fibonacci_sphere(100_000)
    for _ in range(30):
        c = rng.uniform(-1.8, 1.8, 3)
        a = rng.normal(size=3)
        a /= np.linalg.norm(a)
        d = cylinder_depth(c, a, 0.5, 1.0, box.vertices, box.normals, box.edges)
        dense = max(float(_cylinder_overlap(U, box.vertices, c, a, 0.5, 1.0).min()), 0.0)
        # Points of the cylinder: along the axis, over its cross-section.
        t1 = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(a, t1)
        s = rng.uniform(-1.0, 1.0, 20_000)
        rho = 0.5 * np.sqrt(rng.uniform(0.0, 1.0, 20_000))
        phi = rng.uniform(0.0, 2 * math.pi, 20_000)
        pts = c + np.outer(s, a) + np.outer(rho * np.cos(phi), t1) + np.outer(rho * np.sin(phi), t2)
        offsets = (box.vertices @ box.normals.T).max(axis=0)
        inside = (offsets[None, :] - pts @ box.normals.T).min(axis=1)
        deepest = max(float(inside.max()), 0.0)
        assert deepest <= d + 1e-8
        assert d <= dense + 0.02 * max(dense, 0.1)


def test_polytope_depth_is_the_separating_axis_overlap():
    box = _box_shape((2.0, 2.0, 2.0))
    assert polytope_depth(box.vertices, box.normals, box.edges, box.vertices + [1.9, 0.5, 0], box.normals, box.edges) == pytest.approx(0.1)
    assert polytope_depth(box.vertices, box.normals, box.edges, box.vertices + [2.1, 0, 0], box.normals, box.edges) == 0.0


# --- motions --------------------------------------------------------------------------------------


def test_guarded_z_stops_at_the_contact_height_within_the_resolution(post_world):
    top = 0.5 * INCH
    b = physics(post_world, seed=1, start={"Z": 0.6 * INCH}, sampling=Sampling(positioning_error=False))
    res = move(b, "Z", -0.3 * INCH, guard=ForceTest("ZFORCE", "<", 1.0))
    assert res.termination is Termination.FORCE
    assert res.forces.z <= -1.0  # pushing down reads negative
    assert res.contacts == ("POST",)
    assert abs(b.true_position("Z") - top) <= b.resolution
    assert abs(b.position("Z") - top) <= b.resolution
    # Penetration of the fingertips into the post, measured on the solids, is tiny.
    assert b.penetration.between("HAND", "POST") < 0.2 * CLEARANCE


def test_positions_read_the_commanded_frame_offset_by_the_sampled_error(post_world):
    b = physics(post_world, seed=4, start={"Z": 0.6 * INCH})
    ex, ey, ez = b.start.hand_error
    acc = post_world.manipulator.accuracy
    assert max(abs(ex), abs(ey), abs(ez)) <= acc and max(abs(ex), abs(ey), abs(ez)) > 0
    assert b.position("Z") == pytest.approx(0.6 * INCH, abs=b.resolution / 2)
    assert b.true_position("Z") == pytest.approx(0.6 * INCH + ez, abs=1e-6)
    move(b, "Z", -0.3 * INCH, guard=ForceTest("ZFORCE", "<", 1.0))
    # It stops where the post really is, which the encoders read shifted by the error.
    assert b.position("Z") == pytest.approx(0.5 * INCH - ez, abs=b.resolution)
    same = physics(post_world, seed=4, start={"Z": 0.6 * INCH})
    other = physics(post_world, seed=5, start={"Z": 0.6 * INCH})
    assert same.start.hand_error == b.start.hand_error and same.start.sensor_bias == b.start.sensor_bias and other.start.hand_error != b.start.hand_error


def test_the_wrist_sensor_detects_contact_within_one_control_tick(post_world):
    b = physics(post_world, seed=2, start={"Z": 0.52 * INCH}, options=PhysicsOptions(record=True))
    res = move(b, "Z", -0.05 * INCH, guard=ForceTest("ZFORCE", "<", 0.3))
    assert res.termination is Termination.FORCE
    trace = b.trace
    first = next(i for i, s in enumerate(trace) if "POST" in s.touching)
    assert len(trace) - 1 - first <= 1  # stopped on the tick of first contact or the next
    # In free motion before it, the tared sensor reads only noise, bias and inertia.
    free = [abs(s.forces.z) for s in trace[: max(first - 1, 0)]]
    assert free and max(free) < 0.1


def test_closing_the_grip_on_a_part_measures_its_width(pin_on_table):
    b = physics(pin_on_table, seed=3, start={"Z": 0.03 * INCH, "G": 0.3 * INCH})
    res = move(b, "G", -0.3 * INCH, guard=ForceTest("GFORCE", "<", 5.0))
    assert res.termination is Termination.FORCE
    assert res.forces.g >= 5.0
    assert b.position("G") == pytest.approx(2 * PIN_RADIUS, abs=b.resolution)
    assert b.held() == ("PIN",)
    lift = move(b, "Z", 0.3 * INCH)
    assert lift.termination is Termination.POSITION
    assert b.part_pose("PIN").translation[2] > 0.25 * INCH  # it came up with the hand
    assert b.world.parts["PIN"].holder == "HAND"


@pytest.fixture(scope="module")
def block_on_table():
    return world_from("(UNITS INCH)(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))(PART BLOCK BLOCK-BODY)"
                 "(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001))(TABLE (X 12) (Y 12))"
                 "(PLACE BLOCK (AT 0 0 0.4))")


def test_a_part_gripped_on_its_support_comes_to_rest_reading_minus_its_weight(block_on_table):
    # Seed 0's hand offset (35 um in x) makes the first finger push the block
    # across the table before the second meets it: with pads of a constant 0.9999
    # impedance it then rocked in the grip for ever (lama.sim.physics.holds, "The pads").
    b = physics(block_on_table, seed=0, start={"Z": 0.3 * INCH, "G": 1.02 * INCH},
                       options=PhysicsOptions(sensor_noise=False, penetration_every=0),
                sampling=Sampling(sensor_bias=False))
    res = move(b, "G", -0.1 * INCH, guard=ForceTest("GFORCE", "<", 5.0))
    assert res.termination is Termination.FORCE and b.held() == ("BLOCK",)
    weight = b.model.body_mass[b.model.body("BLOCK").id] * mjcf.GRAVITY
    path, readings = [], []
    for _ in range(100):
        readings.append(b.wait(CONTROL_PERIOD))
        path.append(b.part_pose("BLOCK").translation)
    assert float(np.ptp(np.array(path), axis=0).max()) < 1e-6
    assert max(max(abs(f.x), abs(f.y), abs(f.z)) for f in readings) < 1.0
    assert max(f.z for f in readings) - min(f.z for f in readings) < 0.05
    # Its weight is compensated from the grip on, while the table still carries it.
    assert readings[-1].z == pytest.approx(-weight, abs=0.35)
    assert move(b, "Z", 0.05 * INCH).termination is Termination.POSITION
    assert b.wait(0.02).z == pytest.approx(0.0, abs=0.05)  # lifted: the hand carries it


def test_closing_the_grip_on_nothing_reaches_the_minimum(post_world):
    b = physics(post_world, seed=3, start={"Z": 1.0 * INCH, "G": 0.2 * INCH})
    res = move(b, "G", -0.3 * INCH, guard=ForceTest("GFORCE", "<", 5.0))
    assert res.termination is Termination.POSITION
    assert b.position("G") == 0.0
    assert b.held() == ()


def test_the_vise_holds_a_part_against_a_push_and_a_weak_clamp_lets_it_slip(inoue):
    world, start = inoue
    for clamp_force, holds in ((20.0, True), (1.0, False)):
        b = physics(world, seed=0, start=start,
                           sampling=NOMINAL, options=PhysicsOptions(clamp_force=clamp_force,
                                                  speed_guarded=5e-3))
        assert b.clamped() == ("BLOCK",)
        move(b, "Y", 0.2 * INCH)  # the pin's tip beside the hole, in front of the face
        move(b, "X", 0.09 * INCH)
        before = b.part_pose("BLOCK").translation
        res = move(b, "X", 0.05 * INCH, push=8.0, stop=30.0)
        shift = float(np.linalg.norm(b.part_pose("BLOCK").translation - before))
        if holds:
            assert res.termination is Termination.FORCE and res.forces.x >= 8.0
            assert shift < 2e-6
            assert b.world.parts["BLOCK"].holder == "VISE"
        else:
            assert shift > 100e-6


def test_an_aligned_insertion_penetrates_less_than_a_fifth_of_the_clearance(inoue):
    world, start = inoue
    b = physics(world, seed=11, start=start, sampling=NOMINAL)
    move(b, "X", 0.095 * INCH)  # the tip 0.005 in from the face
    res = b.execute(MotionCommand((AxisMotion("X", 0.5 * INCH, push=3.0),), emergency_stop=30.0,
                                  comply={"Y": 0.0, "Z": 0.0}))
    assert res.termination is Termination.FORCE  # it bottomed out
    assert tip(b)[0] - FACE_X == pytest.approx(0.4 * INCH, abs=5e-6)
    verdict = evaluate(FITS, b.world, length_tol=0.2 * CLEARANCE, angle_tol=2 * CLEARANCE / (0.4 * INCH))
    assert verdict.holds, verdict.detail
    assert b.penetration.between("PIN", "BLOCK") < 0.2 * CLEARANCE


def test_a_rigid_peg_pushed_at_a_tilt_jams_and_ends_by_time(inoue):
    world, start = inoue
    theta = 0.02
    b = physics(world, seed=0, start=start,
                       sampling=NOMINAL, options=PhysicsOptions(grasp="rigid",
                                              speed_guarded=5e-3, stall_time=0.15))
    move(b, "R", theta)
    move(b, "Y", -tip(b)[1])  # the tip's centre on the hole's axis
    move(b, "X", FACE_X - 0.008 * INCH - tip(b)[0])
    res = b.execute(MotionCommand((AxisMotion("X", 0.2 * INCH, guard=ForceTest("XFORCE", "<", 45.0)),),
                                  emergency_stop=50.0, comply={"Y": 0.0, "Z": 0.0}))
    assert res.termination is Termination.TIME
    assert res.forces.x > 0.8 * mjcf.HAND_FORCE_LIMIT  # the servo saturated against the wedge
    depth = tip(b)[0] - FACE_X
    tilt = math.atan2(b.part_pose("PIN").rotation[1, 2], b.part_pose("PIN").rotation[0, 2])
    pen = b.penetration.between("PIN", "BLOCK")
    # Wedged where the geometry says: two-point contact at the clearance (widened
    # by the walls' measured penetration) at the tilt it ended with.
    wedge = 2.0 * (CLEARANCE + pen) / tilt + PIN_RADIUS * tilt
    assert 2.0 * CLEARANCE / theta < depth < 0.4 * INCH
    assert depth == pytest.approx(wedge, rel=0.25)
    assert not evaluate(FITS, b.world, length_tol=0.2 * CLEARANCE, angle_tol=1.0).holds


def test_the_world_read_back_is_the_simulated_state(inoue):
    world, start = inoue
    b = physics(world, seed=5, start=start)
    w = b.world
    assert w.parts["PIN"].holder == "HAND" and w.parts["BLOCK"].holder == "VISE"
    assert w.parts["PIN"].pose.is_close(b.part_pose("PIN"), tol=1e-12)
    # The block's sampled error moved it (and the vise) within its declared bounds.
    err = b.start.part_errors["BLOCK"]
    shift = w.parts["BLOCK"].pose.translation - world.parts["BLOCK"].pose.translation
    assert np.all(np.abs(shift) <= 0.005 * INCH + 1e-6) and np.any(np.abs(shift) > 1e-6)
    assert abs(math.atan2(err.rotation[1, 0], err.rotation[0, 0])) <= math.radians(0.5) + 1e-9
    assert w.fixtures["VISE"].pose.is_close(err, tol=1e-6)
    assert CONTROL_PERIOD == pytest.approx(1e-3)


def test_a_complying_axis_presses_with_the_force_it_is_told(inoue):
    world, start = inoue
    b = physics(world, seed=12, start=start,
                       sampling=NOMINAL, options=PhysicsOptions(record=True))
    move(b, "X", 0.1 * INCH + 2e-3)  # 2 mm into the hole, aligned
    assert tip(b)[0] - FACE_X == pytest.approx(2e-3, abs=5e-5)
    y0 = b.true_position("Y")
    res = b.execute(MotionCommand((AxisMotion("X", 1e-3),), emergency_stop=30.0, comply={"Y": 0.3, "Z": 0.0}))
    assert res.termination is Termination.POSITION
    # Y moved toward +y across the clearance until the pin pressed the bore's
    # wall with about 0.3 N (on average: the pin sliding along it chatters).
    late = [s.forces.y for s in b.trace[len(b.trace) // 2:]]
    assert 0.3 - 0.15 <= float(np.mean(late)) <= 0.3 + 0.15
    assert CLEARANCE - 2e-6 <= b.true_position("Y") - y0 <= CLEARANCE + 3e-6
    assert b.penetration.between("PIN", "BLOCK") < 0.2 * CLEARANCE


def test_a_weld_grasp_slips_when_the_load_exceeds_the_grip(inoue):
    world, start = inoue
    slid = {}
    for grip in (15.0, 1.0):
        b = physics(world, seed=0, start=start,
                           sampling=NOMINAL, options=PhysicsOptions(grasp="weld", grip_force=grip,
                                                  speed_guarded=5e-3))
        before = b.true_hand_pose().inverse().apply(b.part_pose("PIN").translation)
        move(b, "Y", 0.2 * INCH)
        move(b, "X", 0.09 * INCH)
        b.execute(MotionCommand((AxisMotion("X", 0.05 * INCH, push=5.0),), emergency_stop=30.0))
        after = b.true_hand_pose().inverse().apply(b.part_pose("PIN").translation)
        slid[grip] = float(np.linalg.norm(after - before))
    # 2 mu 15 N = 24 N holds a 5 N push; 2 mu 1 N = 1.6 N does not.
    assert slid[15.0] < 5e-6
    assert slid[1.0] > 100e-6


def test_the_vise_turns_what_it_clamps_and_opening_it_lets_go(inoue):
    world, start = inoue
    b = physics(world, seed=0, start=start, sampling=NOMINAL)
    move(b, "Z", 0.6 * INCH)  # the hand well above the vise
    before = b.part_pose("BLOCK")
    res = move(b, "VRY", 0.1)
    assert res.termination is Termination.POSITION and b.position("VRY") == pytest.approx(0.1, abs=1e-3)
    turned = b.part_pose("BLOCK").rotation @ before.rotation.T
    assert math.atan2(turned[0, 2], turned[0, 0]) == pytest.approx(0.1, abs=2e-3)
    move(b, "VRY", -0.1)
    res = move(b, "VG", 0.1 * INCH)
    assert res.termination is Termination.POSITION
    assert b.clamped() == () and b.world.parts["BLOCK"].holder is None


def test_simult_axes_move_together_and_a_steady_squeeze_does_not_trip_the_emergency_stop(inoue):
    world, start = inoue
    b = physics(world, seed=6, start=start, sampling=Sampling(uncertainty=False))
    assert b.forces().g > 10.0  # the pin is gripped with 15 N
    x0, y0, z0 = (b.position(a) for a in ("X", "Y", "Z"))
    res = b.execute(MotionCommand((AxisMotion("Z", 0.2 * INCH), AxisMotion("Y", -0.1 * INCH)), emergency_stop=5.0))
    assert res.termination is Termination.POSITION
    assert res.displacement("Z") == pytest.approx(0.2 * INCH, abs=b.resolution / 2)
    assert res.displacement("Y") == pytest.approx(-0.1 * INCH, abs=b.resolution / 2)
    assert b.position("X") == x0 and b.held() == ("PIN",)
    # Closing the grip further watches its own squeeze: the emergency stop ends it.
    res = b.execute(MotionCommand((AxisMotion("G", -0.05 * INCH),), emergency_stop=20.0))
    assert res.termination is Termination.FORCE and res.forces.g >= 20.0


def test_gethf_after_the_pin_bottoms_out_reads_the_force_the_trace_records(inoue):
    # Issue 10: the pin driven to the bottom of its hole by a WITH whose X is
    # plain stops at the 20 N emergency stop; GETHF XFORCE read 0.15 N (the
    # contact relaxed) while the trace recorded 20.3 N.  Both are now the
    # reading the motion ended with; Y and Z, complying, carry about nothing.
    from lama.llama import read_program, run_program

    world, start = inoue
    b = physics(world, seed=3, start=start, sampling=NOMINAL)
    program = ("(CHANGE X BY 0.45 WHILE (XFORCE < 1))\n(CHANGE X BY 0.2 WITH (AND (YFORCE = 0.) (ZFORCE = 0.)))\n"
               "(GETHF XFORCE)")
    r = run_program(read_program(program, "bottom.llama"), b)
    enter, bottom = r.trace
    f = bottom.result.forces
    assert enter.result.termination is Termination.POSITION and bottom.result.termination is Termination.FORCE
    assert tip(b)[0] - FACE_X == pytest.approx(0.4 * INCH, abs=5e-6)  # at the bottom
    assert 20.0 <= f.x < 21.0
    assert r.value.si == f.x and b.forces() == f
    assert abs(f.y) < 0.3 and abs(f.z) < 0.3
    # The next motion starts from the contact at rest: a guard on XFORCE below
    # the stop's 20 N lets the pin back out.
    back = b.execute(MotionCommand((AxisMotion("X", -0.05 * INCH, guard=ForceTest("XFORCE", "<", 5.0)),),
                                   emergency_stop=20.0))
    assert back.termination is Termination.POSITION
