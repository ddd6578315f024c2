"""A scripted manipulator for interpreter tests: it records every command and
answers with the next scripted result, or else reaches every target by POSITION."""

from __future__ import annotations

from lama.geometry.frame import Frame, rot_z
from lama.sim.protocol import Forces, MotionCommand, MotionRejected, MotionResult, Termination

LITTLE_ROBOT = ("X", "Y", "Z", "R", "G", "VRY", "VG")


class ScriptedBackend:
    """``script``: results to return in order (then POSITION at the target)."""

    def __init__(self, axes=LITTLE_ROBOT, script=(), duration=1.0, limit=10.0):
        self._axes = tuple(axes)
        self.script = list(script)
        self.duration = duration
        self.limit = limit
        self.commands: list[MotionCommand] = []
        self.q = {a: 0.0 for a in self._axes}
        self._forces = Forces()

    name = "FAKE-ROBOT"
    accuracy = 1e-4
    resolution = 2.54e-5

    @property
    def axes(self):
        return self._axes

    @property
    def rotations(self):
        return tuple(a for a in self._axes if a.startswith("R") or a.startswith("VR"))

    def limits(self, axis):
        return (-self.limit, self.limit)

    def position(self, axis):
        return self.q[axis]

    def positions(self):
        return dict(self.q)

    def forces(self):
        return self._forces

    def hand_pose(self):
        return Frame(rot_z(self.q.get("R", 0.0)), (self.q["X"], self.q["Y"], self.q["Z"]), check=False)

    def execute(self, command: MotionCommand) -> MotionResult:
        self.commands.append(command)
        for m in command.motions:
            if m.displacement is not None and abs(self.q[m.axis] + m.displacement) > self.limit:
                raise MotionRejected(f"{m.axis} beyond its limit", m.axis)
        if self.script:
            result = self.script.pop(0)
        else:
            disp = {m.axis: (m.displacement if m.displacement is not None else m.direction * 0.01) for m in command.motions}
            result = MotionResult(Termination.POSITION, disp, Forces(), self.duration)
        for axis, d in result.displacements.items():
            self.q[axis] = self.q.get(axis, 0.0) + d
        self._forces = result.forces
        return result


def contact(axis: str, d: float, force: float = 1.0, termination=Termination.FORCE, duration=1.0) -> MotionResult:
    """A scripted stop at displacement ``d`` on ``axis`` with ``force`` along it."""
    fields = {"X": "x", "Y": "y", "Z": "z", "R": "rz", "G": "g"}
    return MotionResult(termination, {axis: d}, Forces(**{fields[axis]: force}), duration)
