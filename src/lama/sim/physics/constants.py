"""The physical model's constants: the controller's period, speeds, gains and
deadbands, stall detection, the sensor's errors, the start's squeezes and
settling, and the grip and clamp models' levers (thesis V.3.2, appendix 1;
measured in ../shared/PHYSICS.md).  The MuJoCo model's own constants (servo
stiffnesses, contact impedances, frictions) are in :mod:`lama.sim.mjcf`.

Each is documented where it is defined; the package notes (:mod:`lama.sim.physics`)
say how they are used.
"""

from __future__ import annotations

from lama.units import INCH

#: The controller's period, seconds (1 kHz); the physics runs TIMESTEP under it.
CONTROL_PERIOD = 1e-3
#: Speeds of a motion bounded only by the emergency stop: X Y Z (m/s), R and VRY
#: (rad/s), G and VG (m/s).
SPEED_FREE = 10e-3
ROTATION_SPEED_FREE = 0.5
GRIP_SPEED_FREE = 10e-3
#: Speeds of a guarded, force-driven or complying motion (PHYSICS.md: 2 mm/s
#: approaches; thresholds and speeds of 2-10 mm/s made little difference).
SPEED_GUARDED = 2e-3
ROTATION_SPEED_GUARDED = 0.1
GRIP_SPEED_GUARDED = 5e-3
#: Acceleration of a set point's profile: m/s^2 (rad/s^2 for rotations, per
#: :data:`ROTATION_RADIUS`).
ACCELERATION = 0.1
#: Admittance gains of complying axes: (m/s)/N and (rad/s)/(N m) (PHYSICS.md:
#: 1e-3 to 5e-3 (m/s)/N made little difference).
ADMITTANCE_TRANSLATION = 2e-3
ADMITTANCE_ROTATION = 50.0
#: The fastest a complying axis moves: m/s (rotations: this over ROTATION_RADIUS).
COMPLY_MAX_SPEED = 5e-3
#: A complying axis whose force is within this of its goal does not move (N,
#: N m): without it the sensor's bias (SENSOR_BIAS_*) drives a complying axis
#: in free space (2e-3 (m/s)/N times 0.02 N is 40 um/s).  The thesis's servo
#: to a force also stops "within some global value of the force destination"
#: (V.1.1).
COMPLY_DEADBAND = 0.1
COMPLY_DEADBAND_TORQUE = 1e-3
#: A motion is stalled when no axis moved more than this in STALL_TIME (metres;
#: the thesis's "without perceptible motion", one RESOLUTION step) ...
STALL_DISTANCE = 0.001 * INCH
#: ... or, for rotations, this (radians).
STALL_ANGLE = 1e-3
#: Seconds without perceptible motion after which a motion is aborted (TIME).
STALL_TIME = 0.25
#: The longest any motion runs, seconds of simulated time (then TIME): longer
#: than any motion within a reach (the 24 in table's diagonal, 34 in, at the
#: guarded 2 mm/s takes 430 s), so that a guarded motion to the limit of its
#: reach ends there by POSITION, as on the kinematic backend (docs/semantics.md 8).
MAX_MOTION_TIME = 600.0
#: After a motion stopped on a contact (FORCE, TIME) the axes hold where they
#: stopped for this long (seconds) at the next motion's start, while the contact
#: force relaxes, so that its tests start from the reading at rest, not from the
#: one that stopped the last motion (which MotionResult.forces and GETHF
#: report); a push that reached its force goes on pushing meanwhile (module
#: notes of lama.sim.physics.controller).
STOP_SETTLE_TIME = 0.02
#: The radius (metres) that turns a rotation into a length: the RESOLUTION of
#: R and VRY is the manipulator's over it, and rotation speeds are per it.
ROTATION_RADIUS = 1.0 * INCH
#: A driven axis has reached its target when within this fraction of the
#: RESOLUTION of it (its encoder cannot tell closer).
POSITION_FRACTION = 0.5
#: Sensor noise (standard deviation, every tick): newtons, newton-metres.  The
#: sensor's bias is drawn with the start (lama.sim.start.SENSOR_BIAS_FORCE,
#: SENSOR_BIAS_TORQUE: uniform within +-, once a trial).
SENSOR_NOISE_FORCE = 0.01
SENSOR_NOISE_TORQUE = 1e-4
SENSOR_NOISE_GRIP = 0.02
#: The squeeze (N) of a grip and of the vise on the parts they hold at the start
#: (the grip's: PHYSICS.md's 15 N).
GRIP_FORCE = 15.0
CLAMP_FORCE = 20.0
#: A part touching both fingers (jaws) is held while the squeeze exceeds this (N).
HOLD_MIN_SQUEEZE = 0.1
#: A held part at the start must be centred between the fingers within this (m).
GRASP_CENTRE_TOL = 1e-5
#: Seconds the start is simulated before the first motion, the grasps welded,
#: so that squeezes build and parts settle; the squeezes ramp up over the first
#: SETTLE_RAMP seconds (a step would slam the pads into the parts).
SETTLE_TIME = 0.04
SETTLE_RAMP = 0.02
#: The weld grasp model: the lever (m) of the fingers' friction about the
#: squeeze axis (half a pad's narrower side would be the most; a quarter is
#: taken), and the fraction of the grip's limit below which a slipped part is
#: welded again.
GRIP_TORSION_RADIUS = 0.25 * 0.1 * INCH
REGRIP_FRACTION = 0.8
#: ... for this many control ticks in a row (a slipping part bounces off what
#: loads it; re-welding on the first light tick would let it slip by a tick at a
#: time).
REGRIP_TICKS = 50
#: The weld clamp model: the lever (m) of the jaws' friction about their
#: squeeze axis, as a fraction of the jaws' smaller side.
CLAMP_TORSION_FRACTION = 0.25


#: The axes by kind: the hand's translations, the rotations (R and the vise's
#: VRY: their RESOLUTION and speeds are per ROTATION_RADIUS), the grips (G and
#: the vise's VG), and every axis of the Little Robot.
TRANSLATIONS = ("X", "Y", "Z")
ROTATIONS = ("R", "VRY")
GRIPS = ("G", "VG")
AXES = ("X", "Y", "Z", "R", "G", "VRY", "VG")
