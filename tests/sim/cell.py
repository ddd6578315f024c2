"""The cell the backend suites run in, read with lama.read.loads, and the backends.

A 24 x 24 in table; BLOCK, 1.0 x 0.5 x 0.8 in, standing at the centre; a WALL
to the left; a RAMP to the right (a slab tilted 20 degrees, rising to +x); a
STEP, a fixed 1 x 1 x 0.2 in slab, behind the block at (0, 8); a vise at (0, -6)
with a PIN-BLOCK between its jaws.  Every backend factory takes (world, start
axis positions) and returns a ManipulatorBackend; next to it stand the
:class:`Promises` the behavioural suite holds it to.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import pytest

from lama.constraints.placement import build_world
from lama.read import loads
from lama.sim.kinematic import SPEED_GUARDED
from lama.sim.start import SENSOR_BIAS_FORCE, SENSOR_BIAS_TORQUE, nominal_start

INCH = 0.0254
#: The manipulator's ACCURACY and RESOLUTION as CELL declares them (metres).
ACCURACY = 0.005 * INCH
RESOLUTION = 0.001 * INCH

CELL = """
(UNITS INCH)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME BLOCK-BODY))
(PART BLOCK BLOCK-BODY)
(OBJECT (TYPE RECT) (X 0.6) (Y 0.6) (Z 0.6) (NAME CUBE-BODY))
(PART CUBE CUBE-BODY)
(OBJECT (TYPE RECT) (X 0.5) (Y 0.8) (Z 0.5) (NAME CLAMPED-BODY))
(PART CLAMPED CLAMPED-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001))
(TABLE (X 24) (Y 24))
(VISE (AT 0 -6) (JAW-LENGTH 1.5) (MAX-OPENING 2.0))
(PLACE BLOCK (AT 0 0 0.4))
(PLACE CUBE (AT 0 4 0.3))
(PLACE CLAMPED (AT 0 -6.3 1.25))
(OBSTACLE WALL (TYPE RECT) (X 0.5) (Y 4) (Z 2) (AT -4 0 1))
(OBSTACLE RAMP (TYPE RECT) (X 4) (Y 4) (Z 0.2) (AT 5 0 0.8) (ANGLES 0 (DEGREES -20) 0))
(OBSTACLE STEP (TYPE RECT) (X 1) (Y 1) (Z 0.2) (AT 0 8 0.1))
"""


@lru_cache(maxsize=1)
def world():
    model = loads(CELL, "cell.lama")
    w, _ = build_world(model.cell, dict(model.parts))
    return w


#: A cell whose start holds: HELD (1.0 x 0.5 x 0.8 in) in the hand, its fingers
#: 1.0 in apart, and JAWED (0.5 x 0.75 x 1.0 in) clamped in the vise at (0, -6),
#: its jaws set to its width.
HOLD_CELL = """
(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.5) (Y 0.75) (Z 1.0) (NAME JAWED-BODY))
(PART JAWED JAWED-BODY)
(OBJECT (TYPE RECT) (X 1.0) (Y 0.5) (Z 0.8) (NAME HELD-BODY))
(PART HELD HELD-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001) (START (X 0) (Y 0) (Z 2.8) (R 0) (G 1.0)))
(TABLE (X 24) (Y 24))
(VISE (AT 0 -6) (JAW-LENGTH 1.5) (MAX-OPENING 2.0) (OPENING 0.75))
(PLACE HELD (AT 0 0 3) (HELD-BY HAND))
(PLACE JAWED (AT 0 -6 1.5) (CLAMPED-BY VISE))
"""

#: A cell whose hand holds JAWED (0.5 x 0.75 x 1.0 in) between the open jaws of
#: the vise (1.5 in apart), 0.02 in above the vise's base.
IN_VISE_CELL = """
(UNITS INCH)
(OBJECT (TYPE RECT) (X 0.5) (Y 0.75) (Z 1.0) (NAME JAWED-BODY))
(PART JAWED JAWED-BODY)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001) (START (X 0) (Y -6) (Z 1.32) (R 0) (G 0.5)))
(TABLE (X 24) (Y 24))
(VISE (AT 0 -6) (JAW-LENGTH 1.5) (MAX-OPENING 2.0) (OPENING 1.5))
(PLACE JAWED (AT 0 -6 1.52) (HELD-BY HAND))
"""

#: A cell with a corner: a slab tilted 30 degrees, rising to +x (its top face's
#: low edge at x = -0.4830127, z = 0.3366 in; the face rises tan 30 per unit x),
#: ends on a wall 1 in high whose face is at that edge.
JAM_CELL = """
(UNITS INCH)
(MANIPULATOR LITTLE-ROBOT (ACCURACY 0.005) (RESOLUTION 0.001))
(TABLE (X 24) (Y 24))
(OBSTACLE RAMP (TYPE RECT) (X 1) (Y 2) (Z 0.2) (AT 0 0 0.5) (ANGLES 0 (DEGREES -30) 0))
(OBSTACLE WALL (TYPE RECT) (X 0.5) (Y 2) (Z 1) (AT -0.7330127 0 0.5))
"""


@lru_cache(maxsize=None)
def world_of(text: str):
    """The world of a cell's text (one of the cells above)."""
    model = loads(text, "cell.lama")
    w, _ = build_world(model.cell, dict(model.parts))
    return w


@dataclass(frozen=True)
class Promises:
    """How close a backend's answers lie to the exact ones (SI units): what the
    behavioural suite allows it, and no more.

    Positions (metres): ``position``, a motion ended by POSITION reads its
    target (and its displacement the commanded one); ``contact``, a translation
    stopped by a contact reads the contact's place; ``inside``, how far inside
    what stopped it such a reading may lie; ``grip``, the opening a grip closed
    on a part reads; ``follow``, how far a complying axis riding a surface
    strays from it; ``compliance``, how far the hand yields per newton of
    contact force (m/N); ``angle``, R's own error at a rotation's stop (radians,
    beyond the hand's translation errors).

    Forces (newtons, newton-metres): ``quiet``, the largest reading in free
    motion; ``noise``, ``grip_noise``, how far a wrist force or GFORCE reading
    at rest strays from the force; ``overshoot_guarded``, ``overshoot_free``,
    ``overshoot_grip``, ``overshoot_torque``, how far past its threshold the
    reading that ended a motion may lie (a hand translation at its guarded and
    at its free speed, a grip, a rotation); ``comply``, how far a complying
    axis's reading at the end of a motion strays from its goal, and
    ``comply_lag``, how much further per metre a second it lags while it moves
    (N s/m) at ``speed``, a guarded hand motion's speed (m/s); ``squeeze``, how
    far a grip's or the vise's squeeze on a part it holds at rest reads from the
    squeeze it was set to; ``comply_torque``, how far R's torque, complying or
    pressing, strays from its goal at the end of a motion (N m).
    """

    position: float
    contact: float
    inside: float
    grip: float
    follow: float
    compliance: float
    angle: float
    quiet: float
    noise: float
    grip_noise: float
    overshoot_guarded: float
    overshoot_free: float
    overshoot_grip: float
    overshoot_torque: float
    comply: float
    comply_lag: float
    speed: float
    squeeze: float = 0.0
    comply_torque: float = 0.0

    @staticmethod
    def near(expected: float, tol: float):
        """``expected`` within ``tol`` (pytest's default relative 1e-6 when ``tol`` is 0)."""
        return pytest.approx(expected, abs=tol) if tol > 0 else pytest.approx(expected)

    @staticmethod
    def tripped(threshold: float, overshoot: float):
        """The magnitude of a reading that ended a motion at ``threshold``: at least
        the threshold (a test fails on the first reading past it) and at most
        ``overshoot`` beyond it."""
        if overshoot <= 0:
            return pytest.approx(threshold)
        return pytest.approx(threshold + overshoot / 2.0, abs=overshoot / 2.0)


@dataclass(frozen=True)
class Backend:
    """A backend factory, ``(world, start) -> ManipulatorBackend``, with its promises."""

    make: Callable
    promises: Promises

    def __call__(self, world, start):
        return self.make(world, start)


# --- the kinematic backend: exact geometry, exact first contact, no gravity or noise ------------

#: As tight as the suite asked before it ran on a second backend: exact
#: positions of free motions (1e-12 m: float rounding), contacts to within the
#: RESOLUTION (its first contact is exact; a rotation's is found to a fraction of
#: it), a rigid hand, readings equal to their thresholds (pytest's default
#: relative 1e-6) and exactly 0 in free motion, and a ride up an incline within
#: the 5 RESOLUTION steps the suite has always allowed it.
KINEMATIC = Promises(
    position=1e-12, contact=RESOLUTION, inside=1e-7, grip=RESOLUTION, follow=5 * RESOLUTION,
    compliance=0.0, angle=0.0, quiet=0.0, noise=0.0, grip_noise=0.0,
    overshoot_guarded=0.0, overshoot_free=0.0, overshoot_grip=0.0, overshoot_torque=0.0, comply=0.0,
    comply_lag=0.0, speed=SPEED_GUARDED,
)


def kinematic(world, start):
    return build_backend("kinematic", nominal_start(world, start))


# --- the physical backend: MuJoCo, seeded errors, a 1 kHz controller ----------------------------

from lama.sim.registry import backend_at, build_backend

try:
    from lama.sim import mjcf
    from lama.sim import physics as ph
except ImportError:  # pragma: no cover - mujoco is a dependency; skip rather than fail to collect
    ph = None

#: One fixed seed: every run draws the same offsets, bias and noise.
PHYSICS_SEED = 0


def _physics_promises() -> Promises:
    dt = ph.CONTROL_PERIOD
    # A test fails on the first tick whose reading passes its threshold; that
    # reading and the one before are two draws of the sensor's noise (the bias is
    # common to both): 4 sigma each.
    trip_noise = 2 * 4 * ph.SENSOR_NOISE_FORCE
    # Against a stiff contact the set point runs on at the speed v while the axis
    # stands, so the servo's force rises by its stiffness times v dt a tick
    # (HAND_KP 2e5 N/m: 0.4 N at SPEED_GUARDED 2 mm/s, 2 N at SPEED_FREE 10 mm/s);
    # half a tick more covers the tail of the jump as the critically damped
    # carriage (0.5 kg) is stopped (seeds 0-29: at most 0.48 N at 2 mm/s, 2.3 N at
    # 10 mm/s past the threshold).  The grip and R likewise, with their own
    # stiffness and speed.
    ticks = 1.5
    return Promises(
        # Targets are rounded to the RESOLUTION, an axis has arrived within
        # POSITION_FRACTION (1/2) of it, and the encoder reads to it.
        position=RESOLUTION,
        # The hand really is at its reading plus an offset drawn within the
        # ACCURACY, which a program cannot know; the encoder rounds by RESOLUTION/2,
        # and the other half covers one tick's travel at SPEED_FREE (10 um) and
        # the contact's compression (micrometres at these solimp settings).
        contact=ACCURACY + RESOLUTION,
        # The same offset and rounding put the reading inside what stopped the
        # hand by as much (the true penetration, micrometres, is test_physics's).
        inside=ACCURACY + RESOLUTION,
        # G has no offset: the encoder rounds by RESOLUTION/2, and the pads sink
        # into the part they squeeze (their compliant skin, mjcf.GRIP_SOLIMP: 1.7 um
        # each at 5 N on the 51 g BLOCK at rest, seeds 0-9): 5 um a pad.
        grip=RESOLUTION / 2 + 2 * 5e-6,
        # A rise is two readings (RESOLUTION/2 each); the guarded stop it is
        # compared with is two more and a tick (2 um), times the slope; the
        # complying servo yields by its force over HAND_KP (0.5 N: 2.5 um).  The
        # offsets cancel (one seed: the same in both runs).
        follow=2 * RESOLUTION,
        # The hand's X, Y, Z servos yield 1 / HAND_KP (5 um per newton).
        compliance=1.0 / mjcf.HAND_KP,
        # R's encoder resolution (RESOLUTION / ROTATION_RADIUS, 1e-3 rad) and one
        # tick of a guarded rotation (1e-4 rad); R has no offset.
        angle=RESOLUTION / ph.ROTATION_RADIUS + ph.ROTATION_SPEED_GUARDED * dt,
        # In free motion a reading is the bias (SENSOR_BIAS_FORCE) and the noise
        # (4 sigma; the grip's SENSOR_NOISE_GRIP is the largest) plus the hand's
        # inertia (its ~45 g at ACCELERATION 0.1 m/s^2: 5 mN).
        quiet=max(SENSOR_BIAS_FORCE + 4 * ph.SENSOR_NOISE_FORCE, 4 * ph.SENSOR_NOISE_GRIP) + 0.005,
        noise=SENSOR_BIAS_FORCE + 4 * ph.SENSOR_NOISE_FORCE,
        grip_noise=4 * ph.SENSOR_NOISE_GRIP,
        overshoot_guarded=ticks * mjcf.HAND_KP * ph.SPEED_GUARDED * dt + trip_noise,
        overshoot_free=ticks * mjcf.HAND_KP * ph.SPEED_FREE * dt + trip_noise,
        # The grip's squeeze rises GRIP_KP (2e4 N/m) times GRIP_SPEED_GUARDED (5 mm/s)
        # a tick (0.1 N); its reading's noise is SENSOR_NOISE_GRIP.
        overshoot_grip=ticks * mjcf.GRIP_KP * ph.GRIP_SPEED_GUARDED * dt + 2 * 4 * ph.SENSOR_NOISE_GRIP,
        # R's torque rises R_KP (200 N m/rad) times ROTATION_SPEED_GUARDED (0.1 rad/s)
        # a tick (0.02 N m) at most (less where the hand yields to the contact).
        overshoot_torque=ticks * mjcf.R_KP * ph.ROTATION_SPEED_GUARDED * dt + 2 * 4 * ph.SENSOR_NOISE_TORQUE,
        # A complying axis stops moving once its force is within COMPLY_DEADBAND of
        # its goal; the reading adds its bias and noise.
        comply=ph.COMPLY_DEADBAND + SENSOR_BIAS_FORCE + 4 * ph.SENSOR_NOISE_FORCE,
        # ... and it moves at ADMITTANCE_TRANSLATION (2e-3 (m/s)/N) times the force
        # beyond that: following a surface at v it lags by v / ADMITTANCE.
        comply_lag=1.0 / ph.ADMITTANCE_TRANSLATION,
        # R complying stops within COMPLY_DEADBAND_TORQUE of its goal, plus the
        # torque's bias and noise.
        comply_torque=ph.COMPLY_DEADBAND_TORQUE + SENSOR_BIAS_TORQUE + 4 * ph.SENSOR_NOISE_TORQUE,
        speed=ph.SPEED_GUARDED,
        # The grip at rest on a part it holds from the start reads 0.03-0.11 N
        # under its GRIP_FORCE (15 N), the vise within 0.04 N of its CLAMP_FORCE
        # (HOLD_CELL, seeds 0-5, the noise included).
        squeeze=0.15,
    )


PHYSICS = _physics_promises() if ph is not None else None

#: Penetration is not measured (penetration_every 0): this suite asserts
#: positions and forces, test_physics.py asserts penetration on the true solids,
#: and measuring it every tick is about a third of the wall time here.
PHYSICS_OPTIONS = ph.PhysicsOptions(penetration_every=0) if ph is not None else None


def physical(world, start):
    return backend_at("physics", world, PHYSICS_SEED, start, PHYSICS_OPTIONS)


#: Every backend the behavioural suite runs on.
BACKENDS = [
    pytest.param(Backend(kinematic, KINEMATIC), id="kinematic"),
    pytest.param(Backend(physical, PHYSICS), id="physics",
                 marks=() if ph is not None else (pytest.mark.skip(reason="mujoco is not installed"),)),
]


def inches(**axes):
    """Start positions: lengths given in inches, R in radians."""
    return {k: (v if k in ("R", "VRY") else v * INCH) for k, v in axes.items()}
