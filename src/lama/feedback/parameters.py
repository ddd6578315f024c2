"""Parameters of a compiled program, each with its reason (thesis V.1.4, V.3.2).

"The Feedback Planner must specify, numerically, both the force and
displacement parameter for all motions" (V.1.3).  A :class:`Decision` is one
such number: its name, its value (SI), its dimension and why it has that
value, in the cell's unit.  :func:`thresholds` derives the named force
thresholds of a program's preamble (DETECT-CONTACT, EMERGENCY-STOP and the
forces of the strategy's force moves) from the wrist sensor's bias, the held
load's weight and what the grip holds before it slips
(:mod:`lama.feedback.policy` states the rules).
"""

from __future__ import annotations

from dataclasses import dataclass

from lama.feedback import policy
from lama.geometry.decompose import decompose
from lama.sim.mjcf import GRIP_FRICTION
from lama.sim.physics.constants import GRIP_FORCE
from lama.sim.start import SENSOR_BIAS_FORCE
from lama.spatial.world import World
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION

#: Standard gravity (m/s^2), for a held load's weight.
GRAVITY = 9.80665


@dataclass(frozen=True)
class Decision:
    """One parameter of a compiled program: ``name`` (``DETECT-CONTACT``,
    ``DROP SHIFT distance``), ``value`` in SI (metres, radians, newtons),
    ``dimension`` (``length``, ``angle``, ``force``) and ``reason``, which names
    its sources with their values in the cell's unit."""

    name: str
    value: float
    dimension: str
    reason: str

    def value_text(self, unit: str) -> str:
        return quantity_text(self.value, self.dimension, unit)

    def to_dict(self, unit: str) -> dict:
        return {"name": self.name, "value": program_number(self.value, self.dimension, unit),
                "unit": {"length": UNIT_ABBREVIATION[unit], "angle": "rad", "force": "N"}.get(self.dimension, ""),
                "text": self.value_text(unit), "reason": self.reason}


def program_number(value: float, dimension: str, unit: str) -> float:
    """``value`` (SI) as the program writes it: lengths in ``unit`` to a
    millionth of it, angles in radians, forces in newtons, to six decimals."""
    if dimension == "length":
        return round(float(value) / LENGTH_UNITS[unit], 6) + 0.0
    return round(float(value), 6) + 0.0


def quantity_text(value: float, dimension: str, unit: str) -> str:
    v = program_number(value, dimension, unit)
    suffix = {"length": " " + UNIT_ABBREVIATION[unit], "angle": " rad", "force": " N"}.get(dimension, "")
    return f"{v:.6g}{suffix}"


def load_weight(world: World, holder: str = "HAND") -> float:
    """The weight (N) of everything ``holder`` carries: density x the exact
    volume of each part's convex pieces x g."""
    total = 0.0
    for name in world.carried_by(holder):
        part = world.placed(name).part
        total += part.density * decompose(part).volume() * GRAVITY
    return total


@dataclass(frozen=True)
class Thresholds:
    """The preamble's named thresholds (V.3.2), each a :class:`Decision`."""

    decisions: tuple[Decision, ...]

    def value(self, name: str) -> float:
        return next(d.value for d in self.decisions if d.name == name)


def thresholds(world: World) -> Thresholds:
    """DETECT-CONTACT, LANDING-FORCE, PROBE-FORCE, CONTACT-FORCE, INSERT-FORCE and
    EMERGENCY-STOP for the hand and its load in ``world`` (the rules of
    :mod:`lama.feedback.policy`)."""
    weight = load_weight(world)
    floor = policy.SENSING_FLOOR_FACTOR * SENSOR_BIAS_FORCE + weight
    floor_why = (f"the sensing floor {floor:.3g} N is {policy.SENSING_FLOOR_FACTOR:g} x the wrist sensor's bias bound "
                 f"({SENSOR_BIAS_FORCE:g} N) above the held load's weight ({weight:.3g} N), which the "
                 "payload-compensated sensor reads only while a support still carries the load")
    hold = GRIP_FRICTION[0] * 2.0 * GRIP_FORCE
    hold_why = (f"the grip holds {hold:.3g} N before it slips (friction {GRIP_FRICTION[0]:g} x 2 pads x "
                f"{GRIP_FORCE:g} N squeeze)")
    es = policy.EMERGENCY_FRACTION_OF_HOLD * hold
    detect = max(policy.DETECT_CONTACT_NOMINAL, floor)
    out = [Decision("EMERGENCY-STOP", es, "force",
                    f"{policy.EMERGENCY_FRACTION_OF_HOLD:g} x what the grip holds: {hold_why} (V.1.4: thresholds "
                    "are lowered where the grip could slip)"),
           Decision("DETECT-CONTACT", detect, "force",
                    f"the thesis's detect-contact, 4 oz (V.3.2), at least the sensing floor: {floor_why}")]

    def frac(name: str, f: float, what: str) -> Decision:
        v = max(f * detect, floor)
        why = f"{f:g} x DETECT-CONTACT ({what})"
        if v > f * detect:
            why += f", raised to the sensing floor: {floor_why}"
        return Decision(name, v, "force", why)

    probe = frac("PROBE-FORCE", policy.PROBE_FRACTION, "fig. 5.2's small edge-finding force: MATE's probes")
    out.append(Decision("LANDING-FORCE", probe.value, "force",
                        "PROBE-FORCE: the landing meets the mouth's edge, the tilted front's rim across it (fig. "
                        "5.11b), and the peg's side on it where the lateral error exceeds the clearance: an edge is "
                        "found with fig. 5.2's small edge-finding force, not DETECT-CONTACT (V.3.2's global "
                        "threshold; docs/compile.md, the shaft's seed 5: 1.11 N on the edge compressed the contact "
                        "past 0.2 x the clearance)"))
    out.append(probe)
    out.append(frac("CONTACT-FORCE", policy.CONTACT_FRACTION,
                    "fig. 5.3's MAINTAIN-CONTACT: a touch kept while the peg turns"))
    ins = frac("INSERT-FORCE", policy.INSERT_FACTOR, "V.1.4: the threshold to insert objects in tight fits")
    if ins.value >= es:
        ins = Decision("INSERT-FORCE", 0.5 * es, "force", ins.reason + "; lowered to half EMERGENCY-STOP")
    out.append(ins)
    return Thresholds(tuple(out))


__all__ = ["Decision", "GRAVITY", "Thresholds", "load_weight", "program_number", "quantity_text", "thresholds"]
