"""The MuJoCo model of a work cell: a pure function from a World to MJCF text.

DESIGN.md 10: "model built from the world: exact convex decomposition of parts
with holes, the Little Robot as an actuated mechanism with a wrist force/torque
sensor and a vise".  :func:`model_xml` writes it; :mod:`lama.sim.physics` runs it.

What the model holds (every number is a documented constant below):

- *Parts* (thesis II.2): one free body per movable part, its frame the part's
  frame, at its pose in the World; one mesh geom per convex piece of
  :func:`lama.geometry.decompose.decompose` (MuJoCo replaces a mesh by its
  convex hull, so a part with a hole must be given as convex pieces, and these
  are: a bore keeps its circumscribed n-gon exactly, a positive cylinder becomes
  the fine inscribed polygon within :data:`lama.tolerances.CYLINDER_SAGITTA`).
  Each geom's density is the Part's ``density``, so MuJoCo's inertia is the
  pieces' (exact for convex meshes).
- *Fixtures*: the table (its top is z = 0, thesis fig. 1.3) and the obstacles
  as static geoms; the vise (thesis fig. 1.2) as a body hinged about the table's
  y axis through its grip frame (VRY), carrying the base and two jaws on slides
  along y (VG, the opening).  The jaws close symmetrically about the grip frame,
  exactly as :class:`lama.spatial.world.Vise` draws them at every opening, so the
  World read back from a run is the model's geometry.  The World's VISE fixture
  pose (the identity, or a sampled error of the whole vise) places it.
- *The hand* (thesis IV.4, IV.5: the disembodied hand): a carriage on x, y and z
  slides and a z hinge (R), without geoms; below it a jointless body HAND whose
  frame is the hand's origin between the fingertips, holding the wrist cuboid,
  the wrist's force/torque sensor (a ``force``/``torque`` pair at the site
  HAND:ORIGIN, ../shared/PHYSICS.md) and two finger cuboids on slides along the
  hand's x.  The fingers are coupled to move symmetrically (a parallel gripper:
  the G opening is the sum of the two slides), driven by one actuator.
- *Servos*: a position actuator on every axis (MuJoCo integrates them every
  timestep, the servo amplifiers; the 1 kHz controller of lama.sim.physics
  moves their set points).  Gravity is compensated on the mechanism's bodies
  (``gravcomp``), as the Little Robot's servos hold their positions.
- *Grasps*: an inactive weld per movable part to the HAND and to the vise, which
  lama.sim.physics switches on for its weld grasp and clamp models (see there);
  collision bits (:data:`CONTYPE` ...) let it switch off a welded part's
  contacts with the vise.
- *Contact* (../shared/PHYSICS.md, measured at these clearances): timestep 1e-4
  s, implicitfast, elliptic cones, impratio 10, 100 solver iterations, CCD
  tolerance 1e-6 with 35 iterations, multi-CCD on (MuJoCo's default), solref
  "0.002 1", margin 0.  solimp "0.9999 0.9999 1e-6" on every geom: PHYSICS.md
  measured it on the fingers (a gripped pin sinks ~200 um at dmax 0.99, ~2 um
  at 0.9999) and 0.99 in the bore; here 0.99 let the 1.4 g pin, bottoming in
  its blind hole at 3 N, sink 18 um into the bottom (more than the 12.7 um
  clearance) and 0.9999 1.5 um, with no other change seen.  MuJoCo's contact
  stiffness scales with the bodies' masses, which is why a light pin needs the
  harder impedance.  The fingers and the jaws (higher ``priority``, so their
  parameters govern their contacts) have friction 0.8 and torsional friction,
  and :data:`GRIP_SOLIMP`: a 2 um compliant skin, so that a heavy part's load
  spreads over a pad's face instead of flickering between its edges.

- *The start* (LANGUAGE.md 4, "The start state"): the model's reference
  configuration (``qpos0``) is the start the caller gives, by default the
  cell's own (:func:`start_axes`: the MANIPULATOR's START, the VISE's OPENING,
  the fingers and the jaws on what they hold), and the keyframe ``START``
  (:data:`KEY_START`) holds it: every joint there (MuJoCo's default key
  ``qpos`` is ``qpos0``) and every servo's set point on it, the grip's and the
  vise's inside what they hold by the squeeze of
  :data:`lama.sim.physics.constants.GRIP_FORCE` and ``CLAMP_FORCE``, as the
  physical backend squeezes them.  ``mj_resetDataKeyframe(model, data,
  model.key("START").id)`` (or the viewer's key 0) starts the cell with the
  pin held and the block clamped (tests/sim/test_mjcf_keyframe.py measures
  that they stay put).  Without the key MuJoCo's ``ctrl`` is 0, which drives
  every servo to 0: the hand flies to the table's centre and the fingers open
  wide enough to drop what they hold.

Names (the backend finds everything by them): bodies ``HAND:CARRIAGE``,
``HAND``, ``HAND:FINGER-1``, ``HAND:FINGER-2``, ``VISE``, ``VISE:FIXED-JAW``,
``VISE:MOVING-JAW`` and one per part (its name); geoms ``HAND:WRIST``,
``HAND:FINGER-1``, ``HAND:FINGER-2``, ``VISE:BASE``, ``VISE:FIXED-JAW``,
``VISE:MOVING-JAW``, ``TABLE`` and ``NAME/k`` for piece k of a part or obstacle;
joints and actuators ``X Y Z R G1 G2 VRY VG1 VG2`` (actuators ``X Y Z R G VRY
VG``) and ``NAME:FREE``; welds ``GRASP:NAME`` (to HAND) and ``CLAMP:NAME`` (to
VISE); the joint couplings ``G-COUPLING`` and ``VG-COUPLING``; sensors
``WRIST-FORCE`` and ``WRIST-TORQUE``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Mapping

import numpy as np

from lama.constraints.start_state import extent_across
from lama.errors import LamaModelError
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame, rot_y, rot_z
from lama.geometry.parts import MATERIAL_DENSITY
from lama.spatial.world import World
from lama.sim.physics.constants import CLAMP_FORCE, GRIP_FORCE
from lama.sim.protocol import axis_limits, default_start  # re-exported: shared by the backends
from lama.sim.start import commanded_start
from lama.tolerances import LENGTH_EPS

# --- the solver and contact settings (../shared/PHYSICS.md; new tolerances) -----------------

#: Physics timestep, seconds: 10 steps per 1 kHz control tick.
TIMESTEP = 1e-4
#: MuJoCo's integrator: implicit in the velocity-dependent forces (servo damping).
INTEGRATOR = "implicitfast"
#: Friction cones: elliptic (pyramidal ones let a gripped part creep).
CONE = "elliptic"
#: Ratio of frictional to normal constraint impedance: 10 cut the creep of a pin
#: in a friction grip from ~40 um to ~12 um (PHYSICS.md).
IMPRATIO = 10.0
#: Constraint solver iterations.
SOLVER_ITERATIONS = 100
#: Convex collision (CCD) tolerance, metres, and its iteration cap.
CCD_TOLERANCE = 1e-6
CCD_ITERATIONS = 35
#: Contact reference: time constant (s, at least twice the timestep) and damping ratio.
CONTACT_SOLREF = (0.002, 1.0)
#: Contact impedance (dmin, dmax, width): the width (metres) far below the
#: 12.7 um clearance.  PHYSICS.md measured 0.99 in the bore (1-2 um); at 0.99 the
#: 1.4 g pin bottoming at 3 N sank 18 um, at 0.9999 1.5 um (module notes).
CONTACT_SOLIMP = (0.9999, 0.9999, 1e-6)
#: Impedance of the fingers' and the jaws' contacts (the pads): a compliant skin
#: on a hard pad, from 0.9 at first touch to 0.9999 at 2 um of penetration.  A
#: gripped 1.6 g pin sinks ~200 um into the fingers at dmax 0.99 and ~2 um at
#: 0.9999 (PHYSICS.md); a constant 0.9999 let a pad pressing on something heavy
#: sink only nanometres, so its flat contacts flickered and a block gripped on
#: the table never came to rest (lama.sim.physics.holds, "The pads").
GRIP_SOLIMP = (0.9, 0.9999, 2e-6)
#: Contact margin, metres: contacts only where solids touch.
CONTACT_MARGIN = 0.0
#: Sliding, torsional and rolling friction between parts (lubricated steel).
PART_FRICTION = (0.3, 0.005, 0.0001)
#: Friction of the fingers' and the jaws' pads: mu 0.8 with 15 N held a pin
#: through Inoue's insertion (PHYSICS.md).
GRIP_FRICTION = (0.8, 0.005, 0.0001)
#: Friction of the table top.
TABLE_FRICTION = (0.5, 0.005, 0.0001)
#: Contact dimensionality: 3 (normal and sliding friction).  The grip pads use 4
#: (adding torsional friction) so a part gripped on a narrow strip resists
#: turning about the squeeze axis.
CONDIM = 3
GRIP_CONDIM = 4
#: Weld constraints (grasp models): MuJoCo scales a constraint's stiffness with
#: the inertia it acts on, so a weld on a 1.4 g pin (rotational inertia ~2e-8
#: kg m^2) is soft in rotation at the contacts' 2 ms; the time constant is the
#: least MuJoCo accepts (twice the timestep), 100 times stiffer.
WELD_SOLREF = (2e-4, 1.0)
WELD_SOLIMP = (0.9999, 0.9999, 1e-6)
#: Joint couplings (fingers, jaws): stiff.
COUPLING_SOLREF = (0.002, 1.0)
COUPLING_SOLIMP = (0.9999, 0.9999, 1e-6)
#: Arena memory for MuJoCo's constraint data.
MEMORY = "64M"
#: Gravity, m/s^2.
GRAVITY = 9.81
#: Collision bits.  Everything collides with everything (contype 1, conaffinity
#: 1 | 4) except that the vise (contype 2, conaffinity 1) does not collide with
#: a part whose geoms lama.sim.physics switches to CLAMPED_CONTYPE /
#: CLAMPED_CONAFFINITY while the vise holds it by a weld.
CONTYPE = 1
CONAFFINITY = 1 | 4
VISE_CONTYPE = 2
VISE_CONAFFINITY = 1
CLAMPED_CONTYPE = 4
CLAMPED_CONAFFINITY = 1

# --- the mechanism -------------------------------------------------------------------------------

#: The hand's cuboids are aluminium (kg/m^3).
HAND_DENSITY = MATERIAL_DENSITY["ALUMINIUM"]
#: The vise is steel.
VISE_DENSITY = MATERIAL_DENSITY["STEEL"]
#: The carriage's moving mass (kg) and rotational inertia (kg m^2): the arm
#: behind the wrist, felt by the servos but not by the wrist sensor.
CARRIAGE_MASS = 0.5
CARRIAGE_INERTIA = 1e-3
#: A jaw's or finger's slide carries at least this much (kg) so its servo's
#: time constants stay well above the timestep.
MIN_SLIDE_MASS = 5e-3
#: ... with this rotational inertia (kg m^2) when its own is replaced.
SLIDE_INERTIA = 1e-8
#: The sensor site's drawn size (metres; it has no physics).
SITE_SIZE = 1e-3

# --- the servos (position actuators; their set points move at 1 kHz) ---------------------------

#: Stiffness of the hand's X, Y, Z servos, N/m: 1 N deflects them 5 um.
HAND_KP = 2e5
#: The most force an X, Y or Z servo exerts, N (its amplifier saturates here:
#: a jammed motion stalls at this force and ends by TIME).
HAND_FORCE_LIMIT = 30.0
#: Stiffness of the R servo, N m/rad, and its torque limit, N m.
R_KP = 200.0
R_TORQUE_LIMIT = 3.0
#: Stiffness of the grip servo, N/m: the squeeze per metre by which the
#: opening's set point lies inside the fingers' position; and the most squeeze
#: it exerts, N.
GRIP_KP = 2e4
GRIP_SQUEEZE_LIMIT = 40.0
#: The vise's rotation servo (N m/rad, N m) and its jaws' servo (squeeze per
#: metre of opening, N/m; the most squeeze, N).
VRY_KP = 2000.0
VRY_TORQUE_LIMIT = 50.0
VG_KP = 4e4
VG_SQUEEZE_LIMIT = 200.0
#: Damping ratio of every servo (MuJoCo sets kv from the joint's inertia).
SERVO_DAMPRATIO = 1.0


BODY_CARRIAGE = "HAND:CARRIAGE"
BODY_HAND = "HAND"
FINGERS = ("HAND:FINGER-1", "HAND:FINGER-2")
GEOM_WRIST = "HAND:WRIST"
BODY_VISE = "VISE"
JAWS = ("VISE:FIXED-JAW", "VISE:MOVING-JAW")
GEOM_VISE_BASE = "VISE:BASE"
GEOM_TABLE = "TABLE"
SITE_ORIGIN = "HAND:ORIGIN"
SENSOR_FORCE = "WRIST-FORCE"
SENSOR_TORQUE = "WRIST-TORQUE"
#: The keyframe of the start state.
KEY_START = "START"


def piece_name(owner: str, k: int) -> str:
    """The mesh and geom name of piece ``k`` of part or obstacle ``owner``."""
    return f"{owner}/{k}"


def owner_of(geom_name: str) -> str:
    """The solid a geom belongs to: a part's or obstacle's name, HAND, VISE or TABLE."""
    if geom_name.startswith("HAND:"):
        return "HAND"
    if geom_name.startswith("VISE:"):
        return "VISE"
    return geom_name.split("/", 1)[0]


def grasp_weld(part: str) -> str:
    return f"GRASP:{part}"


def clamp_weld(part: str) -> str:
    return f"CLAMP:{part}"


def free_joint(part: str) -> str:
    return f"{part}:FREE"


# --- writing ---------------------------------------------------------------------------------------


def _f(x: float) -> str:
    return format(float(x), ".17g")


def _v(values) -> str:
    return " ".join(_f(x) for x in np.ravel(values))


def _quat(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    r = np.asarray(rotation, dtype=float)
    t = np.trace(r)
    if t > 0.0:
        s = math.sqrt(t + 1.0) * 2.0
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2.0
        q = [(r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s]
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2.0
        q = [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s]
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2.0
        q = [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q / np.linalg.norm(q)


def _pose_attrs(el: ET.Element, frame: Frame) -> None:
    el.set("pos", _v(frame.translation))
    el.set("quat", _v(_quat(frame.rotation)))


def _grip_geom(el: ET.Element, friction: float = 1.0) -> None:
    """A pad: priority over what it touches (its own friction and solimp rule
    the contact), :data:`GRIP_FRICTION` scaled by ``friction``."""
    el.set("priority", "1")
    el.set("solimp", _v(GRIP_SOLIMP))
    el.set("friction", _v(np.asarray(GRIP_FRICTION) * friction))
    el.set("condim", str(GRIP_CONDIM))


def start_axes(world: World) -> dict[str, float]:
    """The cell's own start, every axis: the MANIPULATOR's START
    (:func:`lama.sim.start.commanded_start`), with the grip G opened just enough
    to clear what the hand holds there (HELD-BY HAND) and the vise's VG just
    enough to clear what it clamps (CLAMPED-BY VISE): the fingers (jaws) close
    symmetrically, so the opening is twice the farther of the held parts' faces
    across them, measured where the pads face them
    (:func:`lama.constraints.start_state.extent_across`).
    :func:`lama.constraints.start_state.check_start_state` has already found it
    within the ACCURACY of what the cell says; the model must not start a pad
    inside a part (MuJoCo would throw it out)."""
    q = commanded_start(world)
    held = [n for n, p in world.parts.items() if p.holder == "HAND"]
    if held:
        _fx, fy, fz = world.manipulator.finger
        hand = Frame(rot_z(q["R"]), (q["X"], q["Y"], q["Z"]))
        ext = extent_across(world, held, hand, (-fy / 2.0, fy / 2.0), (0.0, fz))
        if ext is not None:
            q["G"] = min(2.0 * max(-ext[0], ext[1]), world.manipulator.max_opening)
    clamped = [n for n, p in world.parts.items() if p.holder == "VISE"]
    v = world.vise
    if clamped and v is not None and "VISE" in world.fixtures:
        frame = world.fixtures["VISE"].pose @ v.grip_frame() @ Frame(rot_z(math.pi / 2.0), (0.0, 0.0, 0.0))
        ext = extent_across(world, clamped, frame, (-v.jaw_length / 2.0, v.jaw_length / 2.0),
                            (-v.jaw_height / 2.0, v.jaw_height / 2.0))
        if ext is not None:
            q["VG"] = min(2.0 * max(-ext[0], ext[1]), v.max_opening)
    return q


def model_xml(world: World, start: Mapping[str, float] | None = None, grip_friction: float = 1.0) -> str:
    """The MJCF of ``world`` with the axes at ``start``: :func:`default_start`
    overridden by the axes ``start`` names; None: the cell's own start
    (:func:`start_axes`).  The keyframe :data:`KEY_START` holds the start
    (module docstring).  ``grip_friction`` scales the fingers' pads'
    :data:`GRIP_FRICTION` (sliding, torsional and rolling alike; the vise's
    jaws keep theirs): ``lama verify --fault slip`` halves it."""
    if not grip_friction > 0.0:
        raise LamaModelError(f"expected a grip friction factor above 0, found {grip_friction:g}")
    q = default_start(world)
    if start is None:
        start = start_axes(world)
    for k, v in dict(start).items():
        key = "R" if k == "RZ" else k
        if key not in q:
            raise LamaModelError(f"expected a start position of an axis ({' '.join(q)}), found {k}")
        q[key] = float(v)
    limits = axis_limits(world)
    for k, (lo, hi) in limits.items():
        if not (lo - LENGTH_EPS <= q[k] <= hi + LENGTH_EPS):
            raise LamaModelError(f"expected the start of {k} within {lo:.6g}..{hi:.6g}, found {q[k]:.6g}")

    root = ET.Element("mujoco", model="LAMA-CELL")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        root, "option", timestep=_f(TIMESTEP), integrator=INTEGRATOR, cone=CONE, impratio=_f(IMPRATIO),
        iterations=str(SOLVER_ITERATIONS), ccd_tolerance=_f(CCD_TOLERANCE), ccd_iterations=str(CCD_ITERATIONS),
        gravity=_v((0.0, 0.0, -GRAVITY)),
    )
    ET.SubElement(root, "size", memory=MEMORY)
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", solref=_v(CONTACT_SOLREF), solimp=_v(CONTACT_SOLIMP), margin=_f(CONTACT_MARGIN),
                  friction=_v(PART_FRICTION), condim=str(CONDIM), contype=str(CONTYPE), conaffinity=str(CONAFFINITY))
    asset = ET.SubElement(root, "asset")
    worldbody = ET.SubElement(root, "worldbody")
    equality = ET.SubElement(root, "equality")
    actuator = ET.SubElement(root, "actuator")
    contact = ET.SubElement(root, "contact")
    sensor = ET.SubElement(root, "sensor")

    # The table: its top at z = 0.
    t = world.table
    ET.SubElement(worldbody, "geom", name=GEOM_TABLE, type="box", size=_v((t.x / 2, t.y / 2, t.thickness / 2)),
                  pos=_v((0.0, 0.0, -t.thickness / 2)), friction=_v(TABLE_FRICTION))

    def meshes(owner: str, part) -> list[str]:
        names = []
        for k, pc in enumerate(decompose(part).pieces):
            name = piece_name(owner, k)
            ET.SubElement(asset, "mesh", name=name, vertex=_v(pc.polyhedron.vertices), inertia="exact")
            names.append(name)
        return names

    for name, placed in world.fixtures.items():
        if name in ("TABLE", "VISE"):
            continue
        body = ET.SubElement(worldbody, "body", name=name)
        _pose_attrs(body, placed.pose)
        for mesh in meshes(name, placed.part):
            ET.SubElement(body, "geom", name=mesh, type="mesh", mesh=mesh, density=_f(placed.part.density))

    # The vise: hinged about y through its grip frame, jaws on coupled slides.
    has_vise = world.vise is not None and "VISE" in world.fixtures
    if has_vise:
        _vise(world, q, worldbody, actuator, equality, contact)

    # The parts: free bodies of convex mesh pieces.
    for name, placed in world.parts.items():
        body = ET.SubElement(worldbody, "body", name=name)
        _pose_attrs(body, placed.pose)
        ET.SubElement(body, "freejoint", name=free_joint(name))
        for mesh in meshes(name, placed.part):
            ET.SubElement(body, "geom", name=mesh, type="mesh", mesh=mesh, density=_f(placed.part.density))

    _hand(world, q, limits, worldbody, actuator, equality, contact, sensor, grip_friction)

    for name in world.parts:
        ET.SubElement(equality, "weld", name=grasp_weld(name), body1=name, body2=BODY_HAND, active="false",
                      solref=_v(WELD_SOLREF), solimp=_v(WELD_SOLIMP))
        if has_vise:
            ET.SubElement(equality, "weld", name=clamp_weld(name), body1=name, body2=BODY_VISE, active="false",
                          solref=_v(WELD_SOLREF), solimp=_v(WELD_SOLIMP))
    _key_start(world, q, root, actuator, has_vise)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode")


def _key_start(world: World, q, root: ET.Element, actuator: ET.Element, has_vise: bool) -> None:
    """The keyframe :data:`KEY_START`: the joints at ``qpos0`` (the start the
    model is built at) and every servo's set point there, in the actuators'
    order.  The grip (the vise) squeezes what it holds (clamps) with
    GRIP_FORCE (CLAMP_FORCE): its set point lies inside the opening by the
    squeeze over its stiffness, as the physical backend sets it.  A servo on
    G1 (VG1) drives half the opening."""
    held = any(p.holder == "HAND" for p in world.parts.values())
    clamped = has_vise and any(p.holder == "VISE" for p in world.parts.values())
    target = {a: q[a] for a in ("X", "Y", "Z", "R", "VRY")}
    target["G"] = (q["G"] - (GRIP_FORCE / GRIP_KP if held else 0.0)) / 2.0
    target["VG"] = (q["VG"] - (CLAMP_FORCE / VG_KP if clamped else 0.0)) / 2.0
    ctrl = [target[el.get("name")] for el in actuator]
    keyframe = ET.SubElement(root, "keyframe")
    ET.SubElement(keyframe, "key", name=KEY_START, time="0", ctrl=_v(ctrl))


def _servo(actuator: ET.Element, name: str, joint: str, kp: float, limit: float) -> None:
    ET.SubElement(actuator, "position", name=name, joint=joint, kp=_f(kp), dampratio=_f(SERVO_DAMPRATIO),
                  forcerange=_v((-limit, limit)))


def _slide_mass(size, density: float) -> float:
    return max(float(np.prod(size)) * density, MIN_SLIDE_MASS)


def _vise(world: World, q, worldbody, actuator, equality, contact) -> None:
    v = world.vise
    error = world.fixtures["VISE"].pose
    grip = v.grip_frame()
    pivot = error @ grip
    body = ET.SubElement(worldbody, "body", name=BODY_VISE, gravcomp="1")
    body.set("pos", _v(pivot.translation))
    body.set("quat", _v(_quat(pivot.rotation @ rot_y(q["VRY"]))))
    ET.SubElement(body, "joint", name="VRY", type="hinge", axis="0 1 0", ref=_f(q["VRY"]),
                  range=_v((-math.pi / 2, math.pi / 2)))
    zc = grip.translation[2]
    base_y = v.max_opening + 2.0 * v.jaw_thickness
    base = (v.jaw_length, base_y, v.base_height)
    ET.SubElement(body, "geom", name=GEOM_VISE_BASE, type="box", size=_v(np.array(base) / 2),
                  pos=_v((0.0, 0.0, v.base_height / 2.0 - zc)), density=_f(VISE_DENSITY),
                  contype=str(VISE_CONTYPE), conaffinity=str(VISE_CONAFFINITY))
    jaw = (v.jaw_length, v.jaw_thickness, v.jaw_height)
    g0 = q["VG"]
    half0 = g0 / 2.0
    for k, (name, sign) in enumerate(((JAWS[0], -1.0), (JAWS[1], 1.0))):
        jb = ET.SubElement(body, "body", name=name, gravcomp="1",
                           pos=_v((0.0, sign * (half0 + v.jaw_thickness / 2.0), 0.0)))
        ET.SubElement(jb, "joint", name=f"VG{k + 1}", type="slide", axis=_v((0.0, sign, 0.0)), ref=_f(half0),
                      range=_v((0.0, v.max_opening / 2.0)))
        g = ET.SubElement(jb, "geom", name=name, type="box", size=_v(np.array(jaw) / 2), density=_f(VISE_DENSITY),
                          contype=str(VISE_CONTYPE), conaffinity=str(VISE_CONAFFINITY))
        _grip_geom(g)
    ET.SubElement(equality, "joint", name="VG-COUPLING", joint1="VG2", joint2="VG1", polycoef="0 1 0 0 0",
                  solref=_v(COUPLING_SOLREF), solimp=_v(COUPLING_SOLIMP))
    # One servo drives the opening, on VG1 (half of it; the coupling moves VG2
    # with it): a force f on VG1 squeezes with f / 2, and the opening is 2 VG1.
    _servo(actuator, "VG", "VG1", 4.0 * VG_KP, 2.0 * VG_SQUEEZE_LIMIT)
    _servo(actuator, "VRY", "VRY", VRY_KP, VRY_TORQUE_LIMIT)
    ET.SubElement(contact, "exclude", body1="world", body2=BODY_VISE)
    ET.SubElement(contact, "exclude", body1=JAWS[0], body2=JAWS[1])


def _hand(world: World, q, limits, worldbody, actuator, equality, contact, sensor, grip_friction: float = 1.0) -> None:
    m = world.manipulator
    fx, fy, fz = m.finger
    wx, wy, wz = m.wrist
    carriage = ET.SubElement(worldbody, "body", name=BODY_CARRIAGE, gravcomp="1")
    carriage.set("pos", _v((q["X"], q["Y"], q["Z"])))
    carriage.set("quat", _v(_quat(rot_z(q["R"]))))
    ET.SubElement(carriage, "inertial", pos="0 0 0", mass=_f(CARRIAGE_MASS),
                  diaginertia=_v((CARRIAGE_INERTIA,) * 3))
    # Joints of one body compose in order: the slides along the table's axes
    # (the body's axes at R = ref), then the hinge about z.
    r0 = rot_z(q["R"])
    for axis, k in (("X", 0), ("Y", 1), ("Z", 2)):
        direction = r0.T[:, k]  # the table's axis k in the carriage's start frame
        ET.SubElement(carriage, "joint", name=axis, type="slide", axis=_v(direction), ref=_f(q[axis]),
                      range=_v(limits[axis]))
    ET.SubElement(carriage, "joint", name="R", type="hinge", axis="0 0 1", ref=_f(q["R"]), range=_v(limits["R"]))
    hand = ET.SubElement(carriage, "body", name=BODY_HAND, pos="0 0 0", gravcomp="1")
    ET.SubElement(hand, "site", name=SITE_ORIGIN, pos="0 0 0", size=_f(SITE_SIZE))
    ET.SubElement(hand, "geom", name=GEOM_WRIST, type="box", size=_v((wx / 2, wy / 2, wz / 2)),
                  pos=_v((0.0, 0.0, fz + wz / 2.0)), density=_f(HAND_DENSITY))
    half0 = q["G"] / 2.0
    for k, (name, sign) in enumerate(((FINGERS[0], -1.0), (FINGERS[1], 1.0))):
        fb = ET.SubElement(hand, "body", name=name, gravcomp="1", pos=_v((sign * (half0 + fx / 2.0), 0.0, fz / 2.0)))
        ET.SubElement(fb, "joint", name=f"G{k + 1}", type="slide", axis=_v((sign, 0.0, 0.0)), ref=_f(half0),
                      range=_v((0.0, m.max_opening / 2.0)))
        g = ET.SubElement(fb, "geom", name=name, type="box", size=_v((fx / 2, fy / 2, fz / 2)), density=_f(HAND_DENSITY))
        _grip_geom(g, grip_friction)
        if _slide_mass(m.finger, HAND_DENSITY) > float(np.prod(m.finger)) * HAND_DENSITY:
            ET.SubElement(fb, "inertial", pos="0 0 0", mass=_f(MIN_SLIDE_MASS), diaginertia=_v((SLIDE_INERTIA,) * 3))
    ET.SubElement(equality, "joint", name="G-COUPLING", joint1="G2", joint2="G1", polycoef="0 1 0 0 0",
                  solref=_v(COUPLING_SOLREF), solimp=_v(COUPLING_SOLIMP))
    ET.SubElement(contact, "exclude", body1=FINGERS[0], body2=FINGERS[1])
    for axis in ("X", "Y", "Z"):
        _servo(actuator, axis, axis, HAND_KP, HAND_FORCE_LIMIT)
    _servo(actuator, "R", "R", R_KP, R_TORQUE_LIMIT)
    # The grip servo acts on G1 (half the opening; the coupling moves G2 with
    # it): a force f on G1 squeezes with f / 2, and the opening is 2 G1.
    _servo(actuator, "G", "G1", 4.0 * GRIP_KP, 2.0 * GRIP_SQUEEZE_LIMIT)
    ET.SubElement(sensor, "force", name=SENSOR_FORCE, site=SITE_ORIGIN)
    ET.SubElement(sensor, "torque", name=SENSOR_TORQUE, site=SITE_ORIGIN)


__all__ = [
    "CCD_ITERATIONS",
    "CCD_TOLERANCE",
    "CONE",
    "CONTACT_MARGIN",
    "CONTACT_SOLIMP",
    "CONTACT_SOLREF",
    "GRIP_FRICTION",
    "GRIP_SOLIMP",
    "IMPRATIO",
    "INTEGRATOR",
    "KEY_START",
    "PART_FRICTION",
    "SOLVER_ITERATIONS",
    "TIMESTEP",
    "axis_limits",
    "default_start",
    "model_xml",
    "owner_of",
    "piece_name",
    "start_axes",
]
