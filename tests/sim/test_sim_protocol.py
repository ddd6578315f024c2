"""The manipulator interface's values: readings, force conditions, commands, results."""

import pytest

from lama.sim.protocol import (
    FORCE_EQ_TOL,
    AllOf,
    AnyOf,
    AxisMotion,
    Forces,
    ForceTest,
    MotionCommand,
    MotionResult,
    NoneOf,
    Termination,
    little_robot_axes,
    thresholds,
)
from lama.spatial.world import Manipulator


def test_readings_are_named_like_llamas_forces():
    f = Forces(x=1.0, y=-2.0, rz=0.5, g=3.0, vg=4.0)
    assert (f.of("XFORCE"), f.of("YFORCE"), f.of("RFORCE"), f.of("RZFORCE"), f.of("GFORCE"), f.of("VGFORCE")) == (1.0, -2.0, 0.5, 0.5, 3.0, 4.0)
    assert f.of_axis("R") == 0.5 and f.wrist() == (1.0, -2.0, 0.0, 0.0, 0.0, 0.5)
    assert f.largest() == 4.0


def test_force_tests_read_magnitudes_and_equality_has_a_tolerance():
    down = Forces(z=-1.5)
    assert ForceTest("ZFORCE", "<", 2.0).holds(down) and not ForceTest("ZFORCE", "<", 1.5).holds(down)
    assert ForceTest("ZFORCE", ">", 1.0).holds(down) and ForceTest("ZFORCE", ">=", 1.5).holds(down)
    assert ForceTest("ZFORCE", "<=", 1.5).holds(down)
    assert ForceTest("ZFORCE", "=", 1.5 + FORCE_EQ_TOL / 2).holds(down)
    assert not ForceTest("ZFORCE", "=", 1.5 + 2 * FORCE_EQ_TOL).holds(down)
    cond = AllOf((ForceTest("ZFORCE", "<", 2.0), AnyOf((ForceTest("XFORCE", ">", 1.0), NoneOf(ForceTest("YFORCE", "=", 5.0))))))
    assert cond.holds(down) and not cond.holds(Forces(z=-1.5, y=5.0))
    assert [t.force for t in thresholds(cond)] == ["ZFORCE", "XFORCE", "YFORCE"]


def test_commands_are_checked_when_made():
    with pytest.raises(ValueError, match="at least one axis"):
        MotionCommand((), 20.0)
    with pytest.raises(ValueError, match="each axis once"):
        MotionCommand((AxisMotion("X", 1.0), AxisMotion("X", 2.0)), 20.0)
    with pytest.raises(ValueError, match="either moved or complying"):
        MotionCommand((AxisMotion("X", 1.0),), 20.0, {"X": 0.0})
    with pytest.raises(ValueError, match="positive emergency stop"):
        MotionCommand((AxisMotion("X", 1.0),), 0.0)
    with pytest.raises(ValueError, match="displacement, or a force"):
        AxisMotion("X", None)
    with pytest.raises(ValueError, match="direction"):
        AxisMotion("X", None, 0, push=1.0)
    cmd = MotionCommand((AxisMotion("X", 1.0), AxisMotion("G", -0.1)), 20.0, {"Z": 0.0})
    assert cmd.axes == ("X", "G")
    with pytest.raises(TypeError):
        cmd.comply["Y"] = 1.0  # frozen


def test_results_say_how_the_motion_ended():
    r = MotionResult(Termination.TIME, {"Z": -0.01}, Forces(z=-50.0), 2.0)
    assert r.termination.is_contact and Termination.FORCE.is_contact and not Termination.POSITION.is_contact
    assert r.displacement("Z") == -0.01 and r.displacement("X") == 0.0
    with pytest.raises(TypeError):
        r.displacements["X"] = 1.0


def test_the_little_robots_axes_come_from_the_cells_manipulator():
    assert little_robot_axes(Manipulator()) == ("X", "Y", "Z", "R", "G", "VRY", "VG")
    assert little_robot_axes(Manipulator(axes=("X", "Y", "Z", "RZ", "G"))) == ("X", "Y", "Z", "R", "G")


def test_a_kinematic_run_never_loads_mujoco():
    """The registry imports a backend when first built, and the physical model's
    constants (shared by the kinematic backend) load without MuJoCo."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from lama.constraints.placement import build_world\n"
        "from lama.llama import read_file, run_program\n"
        "from lama.read.model import load\n"
        "from lama.sim.registry import build_backend\n"
        "from lama.sim.start import draw_start\n"
        "m = load('examples/inoue/cell.lama')\n"
        "w, _ = build_world(m.cell, dict(m.parts))\n"
        "run_program(read_file('examples/inoue/peg.llama'), build_backend('kinematic', draw_start(w, 0)))\n"
        "print('mujoco' in sys.modules)\n"
    )
    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    r = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "False"
