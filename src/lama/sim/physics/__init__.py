"""The physical backend: LLAMA's motions on a MuJoCo simulation of the Little Robot.

DESIGN.md 10 and 11: the judge of every planner.  :class:`PhysicsBackend` is a
:class:`lama.sim.protocol.ManipulatorBackend` over the model of
:mod:`lama.sim.mjcf`: the thesis's Little Robot (I.1; appendix 1: hand axes X Y
Z R G, vise VRY VG) with a wrist force/torque sensor, the parts as rigid bodies
of their exact convex pieces, gravity, friction and contact at the settings
measured in ../shared/PHYSICS.md.

The model, module by module (each module's notes describe its part):

- :mod:`~lama.sim.physics.constants`: the model's documented constants
  (the controller's period, speeds, gains, deadbands; the sensor's errors; the
  start's squeezes; the grip and clamp models' levers).
- :mod:`~lama.sim.physics.controller`: the 1 kHz controller (thesis V.3.2,
  appendix 1): position servos driven along trapezoidal profiles, guarded
  motions, force-driven pushes, compliance by admittance, SIMULT, stall
  detection (TIME); the readings (a tared, payload-compensated wrist sensor with
  bias and noise; the grip's and the vise's squeezes).
- :mod:`~lama.sim.physics.holds`: grasping and clamping (thesis IV.4, IV.6):
  the friction, weld and rigid grasp models, the weld and friction clamp
  models, slipping, the pads' compliant skin.
- :mod:`~lama.sim.physics.penetration`: penetration measured on the true
  solids on every control tick, never from MuJoCo's reported depths.
- :mod:`~lama.sim.physics.backend`: :class:`PhysicsBackend` itself, built from a
  trial's :class:`lama.sim.start.StartState` (the errors its seed drew: the
  manipulator's ACCURACY, thesis I.1, the parts' UNCERTAINTY, LANGUAGE.md 4, the
  sensor's bias; drawn by the one sampler, :func:`lama.sim.start.draw_start`),
  the start's grasps and settling, the encoders' RESOLUTION, and the protocol's
  views, the final state :attr:`PhysicsBackend.world` among them, and the
  pose samples for replay (:meth:`PhysicsBackend.set_sampler`: the state after
  the control tick at each time of the sampler's grid, docs/views.md).

Not modelled: rotations RX, RY, VRX, VRZ (the Little Robot lacks them); errors
of R, G and the vise; the servos' own dynamics beyond a stiff position loop.
"""

from importlib import import_module

from lama.sim.physics.constants import (
    ACCELERATION,
    ADMITTANCE_ROTATION,
    ADMITTANCE_TRANSLATION,
    CLAMP_FORCE,
    CLAMP_TORSION_FRACTION,
    COMPLY_DEADBAND,
    COMPLY_DEADBAND_TORQUE,
    COMPLY_MAX_SPEED,
    CONTROL_PERIOD,
    GRASP_CENTRE_TOL,
    GRIP_FORCE,
    GRIP_SPEED_FREE,
    GRIP_SPEED_GUARDED,
    GRIP_TORSION_RADIUS,
    HOLD_MIN_SQUEEZE,
    MAX_MOTION_TIME,
    POSITION_FRACTION,
    REGRIP_FRACTION,
    REGRIP_TICKS,
    ROTATION_RADIUS,
    ROTATION_SPEED_FREE,
    ROTATION_SPEED_GUARDED,
    SENSOR_NOISE_FORCE,
    SENSOR_NOISE_GRIP,
    SENSOR_NOISE_TORQUE,
    SETTLE_RAMP,
    SETTLE_TIME,
    SPEED_FREE,
    SPEED_GUARDED,
    STALL_ANGLE,
    STALL_DISTANCE,
    STALL_TIME,
    STOP_SETTLE_TIME,
)
from lama.sim.protocol import PenetrationReport

#: The names that need MuJoCo, imported when first used: the model's constants
#: (:mod:`lama.sim.physics.constants`, which the kinematic backend shares) load
#: without it, so a kinematic run never loads MuJoCo.
_LAZY = {
    "PhysicsBackend": "lama.sim.physics.backend",
    "PhysicsOptions": "lama.sim.physics.backend",
    "TickSample": "lama.sim.physics.controller",
    "cylinder_depth": "lama.sim.physics.penetration",
    "polytope_depth": "lama.sim.physics.penetration",
}


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = [
    "ACCELERATION",
    "ADMITTANCE_ROTATION",
    "ADMITTANCE_TRANSLATION",
    "CLAMP_FORCE",
    "CLAMP_TORSION_FRACTION",
    "COMPLY_DEADBAND",
    "COMPLY_DEADBAND_TORQUE",
    "COMPLY_MAX_SPEED",
    "CONTROL_PERIOD",
    "GRASP_CENTRE_TOL",
    "GRIP_FORCE",
    "GRIP_SPEED_FREE",
    "GRIP_SPEED_GUARDED",
    "GRIP_TORSION_RADIUS",
    "HOLD_MIN_SQUEEZE",
    "MAX_MOTION_TIME",
    "PenetrationReport",
    "PhysicsBackend",
    "PhysicsOptions",
    "POSITION_FRACTION",
    "REGRIP_FRACTION",
    "REGRIP_TICKS",
    "ROTATION_RADIUS",
    "ROTATION_SPEED_FREE",
    "ROTATION_SPEED_GUARDED",
    "SENSOR_NOISE_FORCE",
    "SENSOR_NOISE_GRIP",
    "SENSOR_NOISE_TORQUE",
    "SETTLE_RAMP",
    "SETTLE_TIME",
    "SPEED_FREE",
    "SPEED_GUARDED",
    "STALL_ANGLE",
    "STALL_DISTANCE",
    "STALL_TIME",
    "STOP_SETTLE_TIME",
    "TickSample",
    "cylinder_depth",
    "polytope_depth",
]
