"""The LLAMA interpreter: the project's own evaluator, never a host ``eval``.

Thesis appendix 1 defines LLAMA as LISP plus arm control; LANGUAGE.md 8
restricts the LISP to SETQ, DEFUN, COND, PROG (RETURN, GO), arithmetic,
comparisons and AND/OR/NOT.  :func:`run_program` checks the program against
the backend's manipulator (:func:`lama.llama.check.check_program`: nothing
moves when that fails) and then evaluates its forms in order over a
:class:`lama.sim.protocol.ManipulatorBackend`.

Semantics, where the thesis leaves a choice:

- Values: :mod:`lama.llama.values`.  Only NIL is false.  A DEFUN, SETQ,
  motion or ATTACH form yields T, its new value, T and T respectively.
- Functions: every DEFUN of the program is defined before the first form runs
  (a program may call a function written after the call).  A call binds the
  parameters; variables are *dynamically* scoped, as in the thesis's MacLisp,
  so a function sees its callers' bindings ("LOCAL-REFF, defined either in
  the procedure definition or through the argument list", appendix 1).  SETQ
  assigns the innermost binding of the name, or a global.
- PROG binds its variables to NIL, runs its body in order, ``(GO tag)`` jumps
  to a tag of the innermost PROG, ``(RETURN v)`` leaves it with v (NIL when
  omitted); falling off the end yields NIL.
- Motions (appendix 1, V.3.2): the amount is a length for X Y Z G VG and an
  angle for the rotations; plain numbers are in the program's unit (radians
  for angles).  ``MOVE axis TO p`` moves by ``p`` minus the present position.
  Positions, displacements and forces of the hand's X Y Z RX RY RZ are in the
  frame LOCAL-REFF names (initially the table's), which must be the table's
  axes permuted and signed ("the LOCAL-REFF can only be composed by
  translations and rotations by angles multiples of pi/2 radians"); G, VG and
  the vise's rotations are not affected by it.  A hand rotation that maps to
  one the manipulator lacks is an error at the motion before it starts.
- WHILE: the motion continues while the condition holds (each test reads its
  force's magnitude).  WITH (docs/semantics.md 3;
  :mod:`lama.llama.force_options` reads its condition): a test of the moved
  axis's own force is its destination (``=``, ``>``, ``>=``: the axis pushes
  until that force's magnitude is reached; the distance, when given, is a
  maximum; when not, the axis pushes in the direction of the force's sign, at
  most to its limit; ``<``, ``<=``: it moves while the force stays below); a
  test of another axis's force makes that axis comply (``=``: holding that
  signed force; ``<``: yielding only past it; ``>``: pressing with at least
  it, toward its sign), the tests of one axis intersecting over the
  statement; an OR clause ends the motion as soon as it holds.  A WITH
  motion's distance is a maximum (``AxisMotion.force_driven``), as a WHILE's
  is: past the reach it stops at the limit (docs/semantics.md 8).
- Thresholds: a force test's threshold is a force in newtons, a torque's
  (RFORCE and the other :data:`lama.llama.names.TORQUE_FORCES`) a torque in
  newton-metres (a plain number: N m under every UNITS), where a force stands
  for its torque at :data:`lama.units.TORQUE_LEVER`; GETHF of a torque yields
  a torque (docs/semantics.md 9).  A test that reads a magnitude (WHILE's, a
  WITH's bound on its own axis, a stop condition's but ``=``) takes a
  threshold of at least 0.  The rules on thresholds are
  :mod:`lama.llama.force_options`'s; the checker applies them before the run
  where the text fixes the values (:mod:`lama.llama.infer`, exit 2), the
  interpreter to the rest (exit 1), at the amount or threshold at fault.
- Messages give values in the program's unit (lengths), radians, newtons and
  newton-metres (:func:`lama.llama.values.describe`).
- Every motion is bounded by EMERGENCY-STOP: the value of that variable when
  the motion starts (a force; :data:`DEFAULT_EMERGENCY_STOP` unless the
  program sets it), applied to the magnitude of every force reading, and at
  :data:`lama.units.TORQUE_LEVER` to every torque's
  (``MotionCommand.emergency_torque``), in addition to the motion's own WHILE
  or WITH, so a motion with no force option is guarded too.
- ``(REFF displacement angles base)``: triples wrapped in their units, in
  either order, or plain ``(x y z)``: a plain triple beside a wrapped one is
  the other kind, two plain ones the displacement (the program's unit) then
  the angles (radians), as appendix 1's example writes them.
- ``(CONTACT? axis min max)``: T when the last motion ended by FORCE or TIME
  and the axis's displacement in that motion (0 for an axis it did not move)
  lies between min and max inclusive, in either order, so ``(CONTACT? Y 0.0
  "y")`` works for a negative "y" (V.4).  NIL before any motion.
- ``(GETHF XPOS)`` yields a quantity: a length, an angle or a force.
- ``(ERROR [message])`` raises :class:`~lama.llama.errors.ProgramError`.
- Bounds (:class:`RunOptions`): every evaluation of a compound form is one
  *step*; passing ``max_steps`` raises
  :class:`~lama.llama.errors.LimitExceeded` at the form being evaluated, so a
  program that loops forever stops with the position of the statement it was
  executing.  The simulated time (the sum of the motions' durations) is
  bounded by ``max_time`` and the depth of nested calls by ``max_depth``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Callable, Mapping

import numpy as np

from lama.errors import SourceSpan
from lama.geometry.frame import Frame
from lama.tolerances import REFF_AXIS_EPS
from lama.llama import names as N
from lama.llama import tree as T
from lama.llama import values as V
from lama.llama.check import check_program
from lama.llama.errors import LimitExceeded, LlamaRuntimeError, ProgramError
from lama.llama.printer import expression_text
from lama.sim.protocol import (
    AllOf,
    AnyOf,
    AxisMotion,
    ForceTest,
    ManipulatorBackend,
    MotionCommand,
    MotionRejected,
    MotionResult,
    NoneOf,
    PoseSample,
    SAMPLE_RATE,
    sample_period,
)
from lama.llama import force_options as F
from lama.llama.force_options import PUSH_OPS, complying_forces, plan_with
from lama.units import LENGTH_UNITS, TORQUE_LEVER, UNIT_ABBREVIATION, WRAPPERS, Dimension

#: Steps (evaluations of compound forms) a run may take by default.
DEFAULT_MAX_STEPS = 1_000_000
#: Simulated seconds a run may take by default (the sum of motion durations).
DEFAULT_MAX_TIME = 3600.0
#: Depth of nested function calls a run may reach by default.
DEFAULT_MAX_DEPTH = 100
#: EMERGENCY-STOP when the program does not set it, newtons (about 4.5 lbf):
#: the bound every motion has (LANGUAGE.md 8).
DEFAULT_EMERGENCY_STOP = 20.0
# REFF_AXIS_EPS (how far LOCAL-REFF may be from a signed permutation) lives in
# lama.tolerances.

_TABLE, _ARM = 0, 1


@dataclass(frozen=True)
class RunOptions:
    """Every knob of a run, in one place."""

    max_steps: int = DEFAULT_MAX_STEPS
    max_time: float = DEFAULT_MAX_TIME
    max_depth: int = DEFAULT_MAX_DEPTH
    #: Check the program against the backend's axes before running.
    check: bool = True
    #: Pose samples a second of simulated time, when the run records them
    #: (:func:`run_program`'s ``on_sample``; docs/views.md).
    sample_rate: float = SAMPLE_RATE

    def __post_init__(self):
        sample_period(self.sample_rate)  # a rate that is not positive and finite is refused here


@dataclass(frozen=True)
class MotionRecord:
    """One motion statement as run: where it is, what was asked, how it ended.

    ``displacements`` are in the axes the statement was written in (LOCAL-REFF);
    ``positions`` every axis's position (the backend's encoders, SI) once the
    motion has ended.
    """

    span: SourceSpan | None
    text: str
    command: MotionCommand
    result: MotionResult
    displacements: Mapping[str, float] = field(default_factory=dict)
    positions: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "displacements", MappingProxyType(dict(self.displacements)))
        object.__setattr__(self, "positions", MappingProxyType(dict(self.positions)))


@dataclass(frozen=True)
class SampleRecord:
    """One pose sample of a run (docs/views.md): ``time``, simulated seconds since
    the run's start (the motions' durations before it, plus the sample's time
    into its motion); the statement being executed (``text``, ``span``); the
    backend's :class:`~lama.sim.protocol.PoseSample` (SI, the table's frame)."""

    time: float
    text: str
    span: SourceSpan | None
    sample: PoseSample


@dataclass(frozen=True)
class RunResult:
    """A finished run: the last form's value, the counts and every motion made."""

    value: object
    steps: int
    time: float
    trace: tuple[MotionRecord, ...]


class _Go(Exception):
    def __init__(self, tag: str):
        self.tag = tag


class _Return(Exception):
    def __init__(self, value):
        self.value = value


@dataclass
class _Reff:
    parent: int
    local: Frame
    label: str


@dataclass(frozen=True)
class _Local:
    """LOCAL-REFF as a signed permutation of the table's axes."""

    frame: Frame
    # local axis -> (manipulator axis, sign), for X Y Z RX RY R.
    axes: Mapping[str, tuple[str, int]]
    yaw: float  # the reff's own rotation about z, when its z is vertical

    def to_manipulator(self, axis: str) -> tuple[str, int]:
        return self.axes.get(axis, (axis, 1))


_IDENTITY_AXES = MappingProxyType({a: (a, 1) for a in ("X", "Y", "Z", "RX", "RY", "R")})
_TRANSLATION_INDEX = {"X": 0, "Y": 1, "Z": 2}
_ROTATION_BY_INDEX = ("RX", "RY", "R")


class Interpreter:
    """Runs one program on one backend.  Use :func:`run_program`."""

    def __init__(self, program: T.Program, backend: ManipulatorBackend, options: RunOptions = RunOptions(),
                 on_motion: Callable[[MotionRecord], None] | None = None,
                 on_sample: Callable[[SampleRecord], None] | None = None):
        self.program = program
        self.backend = backend
        self.options = options
        self._on_motion = on_motion
        self._on_sample = on_sample
        #: The motion statement being executed (its text and place), for the samples.
        self._statement: tuple[str, SourceSpan | None] = ("", None)
        self.unit = program.unit
        self.steps = 0
        self.time = 0.0
        self.trace: list[MotionRecord] = []
        self._last: MotionRecord | None = None
        self._functions = program.defuns()
        self._reffs: list[_Reff] = [_Reff(-1, Frame.identity(), "TABLE"), _Reff(-1, Frame.identity(), "ARM")]
        table, arm = V.Reff(_TABLE, "TABLE"), V.Reff(_ARM, "ARM")
        self._globals: dict[str, object] = {
            "TABLE": table,
            "TABLE-REFF": table,
            "ARM": arm,
            "ARM-REFF": arm,
            "LOCAL-REFF": table,
            "EMERGENCY-STOP": V.Quantity(DEFAULT_EMERGENCY_STOP, Dimension.FORCE),
            "PI": math.pi,
        }
        self._frames: list[dict[str, object]] = []
        self._calls: list[SourceSpan | None] = []
        # The compound form evaluated last: where a run that exhausts Python's
        # stack stops (the frames, and _calls, are gone by the time it is caught).
        self._at = None
        self._handlers = {
            T.Num: self._num,
            T.Str: self._str,
            T.Bool: self._bool,
            T.Var: self._var,
            T.Quantity: self._quantity,
            T.QuantityVector: self._vector,
            T.Triple: self._triple,
            T.Call: self._call,
            T.And: self._and,
            T.Or: self._or,
            T.SetQ: self._setq,
            T.Cond: self._cond,
            T.Prog: self._prog,
            T.Go: self._go,
            T.Return: self._return,
            T.Defun: self._defun,
            T.Error: self._error,
            T.Motion: self._motion,
            T.Simult: self._simult,
            T.Contact: self._contact,
            T.GetHF: self._gethf,
        }
        self._builtins = {
            "+": self._add,
            "-": self._sub,
            "*": self._mul,
            "/": self._div,
            "<": self._cmp,
            ">": self._cmp,
            "=": self._cmp,
            "<=": self._cmp,
            ">=": self._cmp,
            "NOT": self._not,
            "REFF": self._reff,
            "ATTACH": self._attach,
        }

    # --- running ------------------------------------------------------------------
    def run(self) -> RunResult:
        """Evaluate every top-level form; the value of the last one."""
        value: object = False
        sampling = self._on_sample is not None
        if sampling:
            if not callable(getattr(self.backend, "set_sampler", None)):
                raise TypeError(f"expected a backend that records pose samples (set_sampler), found "
                                f"{type(self.backend).__name__}")
            self.backend.set_sampler(self._sampled, sample_period(self.options.sample_rate))
        try:
            for form in self.program.forms:
                value = self._eval(form)
        except RecursionError:
            at = self._at
            text = f" while executing {_short(at)}" if at is not None else ""
            raise self._limit(
                f"stopped when the interpreter's stack was exhausted (calls and forms nested too deep){text}",
                "depth",
                at.span if at is not None else None,
            ) from None
        finally:
            if sampling:
                self.backend.set_sampler(None)
        return RunResult(value, self.steps, self.time, tuple(self.trace))

    def _sampled(self, sample: PoseSample) -> None:
        """The backend's sample, placed in the run's time, with its statement."""
        text, span = self._statement
        self._on_sample(SampleRecord(self.time + sample.t, text, span, sample))

    def _eval(self, node):
        return self._handlers[type(node)](node)

    def _tick(self, node) -> None:
        self._at = node
        self.steps += 1
        if self.steps > self.options.max_steps:
            raise self._limit(
                f"stopped after {self.options.max_steps} steps (the step bound) while executing {_short(node)}",
                "steps",
                node.span,
            )

    def _fault(self, message: str, span: SourceSpan | None) -> LlamaRuntimeError:
        return LlamaRuntimeError(message, span, tuple(self.trace), self.steps, self.time)

    def _limit(self, message: str, limit: str, span) -> LimitExceeded:
        return LimitExceeded(message, limit, span, tuple(self.trace), self.steps, self.time)

    # --- variables ------------------------------------------------------------------
    def _lookup(self, name: str, span):
        for frame in reversed(self._frames):
            if name in frame:
                return frame[name]
        if name in self._globals:
            return self._globals[name]
        raise self._fault(f"expected {name} to have a value, found it unbound (it is set later or only in another function)", span)

    def _assign(self, name: str, value) -> None:
        for frame in reversed(self._frames):
            if name in frame:
                frame[name] = value
                return
        self._globals[name] = value

    # --- atoms ------------------------------------------------------------------------
    def _num(self, node: T.Num):
        return node.value

    def _str(self, node: T.Str):
        return node.value

    def _bool(self, node: T.Bool):
        return node.value

    def _var(self, node: T.Var):
        return self._lookup(node.name, node.span)

    def _quantity(self, node: T.Quantity):
        self._tick(node)
        v = self._eval(node.value)
        dim, factor = WRAPPERS[node.unit]
        if not V.is_number(v):
            raise self._fault(f"expected a plain number inside ({node.unit} ...), found {V.describe(v, self.unit)}",
                              node.value.span or node.span)
        return V.Quantity(float(v) * factor, dim)

    def _vector(self, node: T.QuantityVector):
        self._tick(node)
        dim, factor = WRAPPERS[node.unit]
        out = []
        for item in node.items:
            v = self._eval(item)
            if not V.is_number(v):
                raise self._fault(f"expected plain numbers inside ({node.unit} (x y z)), found {V.describe(v, self.unit)}", item.span or node.span)
            out.append(float(v) * factor)
        return V.Vector(tuple(out), dim)

    def _triple(self, node: T.Triple):
        """A plain triple: its items' values, plain (dimension NUMBER) when all are
        plain numbers, else of the one dimension its quantities share (a plain
        item then taken in it, in the program's unit)."""
        self._tick(node)
        values = [self._eval(i) for i in node.items]
        for v, item in zip(values, node.items):
            if not (V.is_number(v) or isinstance(v, V.Quantity)):
                raise self._fault(f"expected numbers or quantities in a triple (x y z), found {V.describe(v, self.unit)}",
                                  item.span or node.span)
        dims = {v.dim for v in values if isinstance(v, V.Quantity)}
        if len(dims) > 1:
            raise self._fault(f"expected a triple of one dimension, found {' and '.join(sorted(d.value for d in dims))}",
                              node.span)
        if not dims:
            return V.Vector(tuple(float(v) for v in values), Dimension.NUMBER)
        dim = dims.pop()
        factor = V.bare_factor(dim, self.unit)
        return V.Vector(tuple(v.si if isinstance(v, V.Quantity) else float(v) * factor for v in values), dim)

    # --- LISP forms ---------------------------------------------------------------------
    def _call(self, node: T.Call):
        self._tick(node)
        args = [self._eval(a) for a in node.args]
        builtin = self._builtins.get(node.name)
        try:
            if builtin is not None:
                return builtin(node, args)
        except V.ValueFault as e:
            raise self._fault(f"{e} in {_short(node)}", node.span) from None
        fn = self._functions.get(node.name)
        if fn is None:
            raise self._fault(f"expected a function, found {node.name}", node.span)
        if len(args) != len(fn.params):
            raise self._fault(f"expected {len(fn.params)} arguments to {fn.name}, found {len(args)}", node.span)
        if len(self._calls) >= self.options.max_depth:
            raise self._limit(f"stopped at a call nested {self.options.max_depth} deep (the depth bound): {_short(node)}", "depth", node.span)
        self._frames.append(dict(zip(fn.params, args)))
        self._calls.append(node.span)
        try:
            value: object = False
            for form in fn.body:
                value = self._eval(form)
            return value
        finally:
            self._frames.pop()
            self._calls.pop()

    def _and(self, node: T.And):
        self._tick(node)
        value: object = True
        for item in node.items:
            value = self._eval(item)
            if value is False:
                return False
        return value

    def _or(self, node: T.Or):
        self._tick(node)
        for item in node.items:
            value = self._eval(item)
            if value is not False:
                return value
        return False

    def _setq(self, node: T.SetQ):
        self._tick(node)
        value = self._eval(node.value)
        self._assign(node.name, value)
        return value

    def _cond(self, node: T.Cond):
        self._tick(node)
        for clause in node.clauses:
            test = self._eval(clause.test)
            if test is not False:
                value = test
                for form in clause.body:
                    value = self._eval(form)
                return value
        return False

    def _prog(self, node: T.Prog):
        self._tick(node)
        body = node.body
        tags = {b.name: i for i, b in enumerate(body) if isinstance(b, T.Tag)}
        self._frames.append({v: False for v in node.variables})
        try:
            pc = 0
            while pc < len(body):
                item = body[pc]
                pc += 1
                if isinstance(item, T.Tag):
                    continue
                try:
                    self._eval(item)
                except _Go as go:
                    if go.tag not in tags:
                        raise
                    pc = tags[go.tag] + 1
            return False
        except _Return as r:
            return r.value
        finally:
            self._frames.pop()

    def _go(self, node: T.Go):
        self._tick(node)
        raise _Go(node.tag)

    def _return(self, node: T.Return):
        self._tick(node)
        raise _Return(False if node.value is None else self._eval(node.value))

    def _defun(self, node: T.Defun):
        self._tick(node)
        return True

    def _error(self, node: T.Error):
        self._tick(node)
        if node.message is None:
            reason = "ERROR called"
        else:
            v = self._eval(node.message)
            reason = v if isinstance(v, str) else V.describe(v, self.unit)
        raise ProgramError(reason, node.span, tuple(self.trace), self.steps, self.time)

    # --- builtins --------------------------------------------------------------------------
    def _add(self, node, args):
        return V.add(args, self.unit)

    def _sub(self, node, args):
        return V.add(args, self.unit, subtract=True)

    def _mul(self, node, args):
        return V.multiply(args, self.unit)

    def _div(self, node, args):
        return V.divide(args[0], args[1], self.unit)

    def _cmp(self, node, args):
        return V.compare(node.name, args[0], args[1], self.unit)

    def _not(self, node, args):
        return args[0] is False

    def _reff(self, node, args):
        """``(REFF displacement angles base)`` (appendix 1, docs/semantics.md 9):
        wrapped triples in either order, told apart by their units; a plain
        triple beside a wrapped one is the other kind; two plain triples are the
        displacement (in the program's unit) then the angles (radians)."""
        first, second, base = args
        for v in (first, second):
            if not isinstance(v, V.Vector) or v.dim not in (Dimension.LENGTH, Dimension.ANGLE, Dimension.NUMBER):
                raise V.ValueFault("expected a displacement ((INCH (x y z)) or (x y z)) and angles ((DEGREE (a b c)) "
                                   f"or (a b c)), found {V.describe(v, self.unit)}")
        if first.dim is not Dimension.NUMBER and first.dim is second.dim:
            raise V.ValueFault(f"expected one displacement and one triple of angles, found two {first.dim.value} triples")
        kinds = [first.dim, second.dim]
        plain = Dimension.NUMBER
        if kinds == [plain, plain]:
            kinds = [Dimension.LENGTH, Dimension.ANGLE]
        elif plain in kinds:
            known = kinds[0] if kinds[1] is plain else kinds[1]
            other = Dimension.ANGLE if known is Dimension.LENGTH else Dimension.LENGTH
            kinds = [other if k is plain else k for k in kinds]
        vectors = {}
        for v, kind in zip((first, second), kinds):
            factor = V.bare_factor(kind, self.unit) if v.dim is plain else 1.0
            vectors[kind] = tuple(x * factor for x in v.si)
        if not isinstance(base, V.Reff):
            raise V.ValueFault(f"expected a reff as the base of REFF, found {V.describe(base, self.unit)}")
        local = Frame.from_offset_angles(vectors[Dimension.LENGTH], vectors[Dimension.ANGLE])
        ident = len(self._reffs)
        self._reffs.append(_Reff(base.ident, local, f"reff {ident}"))
        return V.Reff(ident, f"reff {ident}")

    def _attach(self, node, args):
        a, b = args
        if not isinstance(a, V.Reff) or not isinstance(b, V.Reff):
            raise V.ValueFault(f"expected two reffs to ATTACH, found {V.describe(a, self.unit)} and {V.describe(b, self.unit)}")
        if a.ident in (_TABLE, _ARM):
            raise V.ValueFault("expected a reff made by REFF as the first argument of ATTACH, found the table's or the arm's")
        k = b.ident
        while k >= 0:
            if k == a.ident:
                raise V.ValueFault(f"expected {V.describe(b, self.unit)} not to be attached to {V.describe(a, self.unit)} already")
            k = self._reffs[k].parent
        local = self._world(b).inverse() @ self._world(a)
        self._reffs[a.ident] = _Reff(b.ident, local, self._reffs[a.ident].label)
        return True

    def _world(self, reff: V.Reff) -> Frame:
        if reff.ident == _TABLE:
            return Frame.identity()
        if reff.ident == _ARM:
            return self.backend.hand_pose()
        entry = self._reffs[reff.ident]
        return self._world(V.Reff(entry.parent)) @ entry.local

    # --- LOCAL-REFF ---------------------------------------------------------------------
    def _local(self, span) -> _Local | None:
        """LOCAL-REFF's mapping, or None when it is the table's frame itself."""
        reff = self._lookup("LOCAL-REFF", span)
        if not isinstance(reff, V.Reff):
            raise self._fault(f"expected LOCAL-REFF to be a reff, found {V.describe(reff, self.unit)}", span)
        if reff.ident == _TABLE:
            return None
        frame = self._world(reff)
        r = frame.rotation
        axes: dict[str, tuple[str, int]] = {}
        for i in range(3):
            col = r[:, i]
            k = int(np.argmax(np.abs(col)))
            if abs(abs(col[k]) - 1.0) > REFF_AXIS_EPS:
                raise self._fault(
                    "expected LOCAL-REFF's axes along the table's (rotations by multiples of pi/2, appendix 1), "
                    f"found its {'xyz'[i]} axis along ({col[0]:.4g} {col[1]:.4g} {col[2]:.4g})",
                    span,
                )
            sign = 1 if col[k] > 0 else -1
            axes["XYZ"[i]] = ("XYZ"[k], sign)
            axes[_ROTATION_BY_INDEX[i]] = (_ROTATION_BY_INDEX[k], sign)
        yaw = math.atan2(r[1, 0], r[0, 0]) if abs(abs(r[2, 2]) - 1.0) <= REFF_AXIS_EPS else 0.0
        return _Local(frame, MappingProxyType(axes), yaw)

    def _manipulator_axis(self, axis: str, local: _Local | None, span) -> tuple[str, int]:
        axis = N.canonical_axis(axis)
        world, sign = (axis, 1) if local is None else local.to_manipulator(axis)
        if world not in self.backend.axes:
            via = "" if world == axis else f" ({axis} in LOCAL-REFF is {world} of the manipulator)"
            raise self._fault(
                f"expected an axis of {self.backend.name} ({' '.join(self.backend.axes)}), found {world}{via}", span
            )
        return world, sign

    def _local_position(self, axis: str, local: _Local | None) -> float:
        axis = N.canonical_axis(axis)
        if local is None or axis not in _IDENTITY_AXES:
            return self._position(axis)
        world, sign = local.to_manipulator(axis)
        if axis in _TRANSLATION_INDEX:
            p = np.array([self._position(a) for a in ("X", "Y", "Z")])
            i = _TRANSLATION_INDEX[axis]
            return float(local.frame.rotation[:, i] @ (p - local.frame.translation))
        offset = local.yaw if world == "R" else 0.0
        return sign * (self._position(world) - offset)

    def _position(self, axis: str) -> float:
        return self.backend.position(axis) if axis in self.backend.axes else 0.0

    # --- arm control -------------------------------------------------------------------
    def _dimension(self, axis: str) -> Dimension:
        return Dimension.LENGTH if N.canonical_axis(axis) in N.LENGTH_AXES else Dimension.ANGLE

    def _si(self, v, dim: Dimension, what: str, span):
        try:
            return V.as_si(v, dim, self.unit, what)
        except V.ValueFault as e:
            raise self._fault(str(e), span) from None

    def _threshold(self, t: T.ForceTest) -> float:
        """A force test's threshold in SI (:func:`lama.llama.force_options.threshold_si`:
        a force in newtons, or for a torque a torque in newton-metres, where a
        force stands for its torque at :data:`lama.units.TORQUE_LEVER`,
        docs/semantics.md 9); a fault is located at the threshold."""
        self._tick(t)
        try:
            return F.threshold_si(self._eval(t.threshold), t.force, self.unit)
        except V.ValueFault as e:
            raise self._fault(str(e), t.threshold.span or t.span) from None

    def _refused(self, e: F.Refusal) -> LlamaRuntimeError:
        return self._fault(e.message, e.span)

    def _resolve(self, cond: T.ForceCondition, local: _Local | None, reached: bool = False):
        """The condition with its thresholds evaluated, in the manipulator's
        forces.  ``reached``: a WITH's stop condition, where ``(F = t)`` holds
        once F's magnitude reaches |t| (docs/semantics.md 3).  Every test reads
        its force's magnitude, so its threshold is at least 0
        (:func:`lama.llama.force_options.magnitude_threshold`), but such an ``=``."""
        if isinstance(cond, T.ForceTest):
            force = self._world_force(cond.force, local, cond.span)[0]
            t = self._threshold(cond)
            if reached and cond.op == "=":
                return ForceTest(force, ">=", abs(t))
            try:
                F.magnitude_threshold(cond, t)
            except F.Refusal as e:
                raise self._refused(e) from None
            return ForceTest(force, cond.op, t)
        if isinstance(cond, T.ForceNot):
            return NoneOf(self._resolve(cond.item, local, reached))
        items = tuple(self._resolve(i, local, reached) for i in cond.items)
        return AllOf(items) if isinstance(cond, T.ForceAnd) else AnyOf(items)

    def _world_force(self, force: str, local: _Local | None, span) -> tuple[str, int]:
        axis = N.FORCE_AXIS[N.canonical_force(force)]
        world, sign = (axis, 1) if local is None else local.to_manipulator(axis)
        return N.AXIS_FORCE[world], sign

    def _axis_motion(self, node: T.Motion, local: _Local | None,
                     ranges: dict[str, tuple[float, float]]) -> tuple[AxisMotion, str, int]:
        """One motion of a statement, in the manipulator's axes; the complying
        axes its WITH names go into ``ranges`` (the signed forces each holds,
        intersected over the statement).  The rules on the thresholds' values
        are :mod:`lama.llama.force_options`'s, which the checker applies
        before the run wherever the text fixes them."""
        self._tick(node)
        axis = N.canonical_axis(node.axis)
        world, sign = self._manipulator_axis(axis, local, node.span)
        dim = self._dimension(axis)
        displacement = None
        if node.amount is not None:
            amount = self._si(self._eval(node.amount), dim, f"the amount of {node.verb} {node.axis}",
                              node.amount.span or node.span)
            if node.verb == "MOVE":
                amount = amount - self._local_position(axis, local)
            displacement = sign * amount
        guards: list = []
        push = None
        direction = 1 if displacement is None or displacement >= 0 else -1
        try:
            if node.mode == "WHILE":
                guards.append(self._resolve(node.condition, local))
            elif node.mode == "WITH":
                plan = plan_with(node.condition, node.axis)
                own_world = N.AXIS_FORCE[world]
                pushes: list[tuple[float, T.ForceTest]] = []
                bounds: list[tuple[float, T.ForceTest]] = []
                for t in plan.own:
                    value = self._threshold(t)
                    if t.op in PUSH_OPS:
                        pushes.append((value, t))
                    else:
                        F.magnitude_threshold(t, value)
                        bounds.append((value, t))
                        guards.append(ForceTest(own_world, t.op, value))
                push, signed = F.push_target(node.axis, pushes, bounds, displacement is not None,
                                             node.condition.span)
                if displacement is None and signed is not None:
                    direction = sign * signed
                for t in plan.comply:
                    value = self._threshold(t)
                    other, fsign = self._world_force(t.force, local, t.span)
                    other_axis = N.FORCE_AXIS[other]
                    self._manipulator_axis(other_axis, None, t.span)
                    lo, hi = F.comply_range(t, value)
                    if fsign < 0:
                        lo, hi = -hi, -lo
                    ranges[other_axis] = F.intersect_range(other_axis, ranges.get(other_axis), (lo, hi), t)
                for clause in plan.stops:
                    guards.append(NoneOf(self._resolve(clause, local, reached=True)))
        except F.Refusal as e:
            raise self._refused(e) from None
        guard = None if not guards else guards[0] if len(guards) == 1 else AllOf(tuple(guards))
        return AxisMotion(world, displacement, direction, guard, push, force_driven=node.mode == "WITH"), axis, sign

    def _emergency_stop(self, span) -> float:
        e = self._si(self._lookup("EMERGENCY-STOP", span), Dimension.FORCE, "EMERGENCY-STOP", span)
        if not (e > 0 and e * TORQUE_LEVER > 0 and math.isfinite(e)):
            raise self._fault(f"expected a positive EMERGENCY-STOP, finite and with a torque bound above 0, found {e:.6g} N", span)
        return e

    def _execute(self, node, motions: tuple[T.Motion, ...]):
        local = self._local(node.span)
        ranges: dict[str, tuple[float, float]] = {}
        parts = [self._axis_motion(m, local, ranges) for m in motions]
        driven = {p[0].axis for p in parts}
        clash = driven & set(ranges)
        if clash:
            axis = min(clash)
            at = next((t.span for m in motions if m.mode == "WITH" for t in complying_forces(m.condition, m.axis)
                       if self._world_force(t.force, local, t.span)[0] == N.AXIS_FORCE[axis]), node.span)
            raise self._fault(f"expected an axis to move or to comply, found {axis} asked to do both", at)
        comply = {a: lo for a, (lo, hi) in ranges.items() if lo == hi}
        comply_range = {a: r for a, r in ranges.items() if r[0] != r[1]}
        emergency = self._emergency_stop(node.span)
        command = MotionCommand(tuple(p[0] for p in parts), emergency, comply, comply_range,
                                emergency_torque=emergency * TORQUE_LEVER)
        text = expression_text(node)
        self._statement = (text, node.span)
        try:
            result = self.backend.execute(command)
        except MotionRejected as e:
            via = next((f" ({local_axis} of LOCAL-REFF is {m.axis} of the manipulator)" for m, local_axis, _ in parts
                        if m.axis == e.axis and local_axis != e.axis), "")
            raise self._fault(f"{self.backend.name} refused {_short(node)}: {_rejection_text(e, self.unit)}{via}",
                              node.span) from None
        displacements = {}  # every axis the statement moves (0 if it did not move), and any other that moved
        stated = {local_axis for _, local_axis, _ in parts}
        for local_axis in N.AXES:
            world, sign = (local_axis, 1) if local is None else local.to_manipulator(local_axis)
            d = result.displacement(world)
            if d or local_axis in stated:
                displacements[local_axis] = sign * d + 0.0
        record = MotionRecord(node.span, text, command, result, displacements,
                              self.backend.positions())
        self.trace.append(record)
        if self._on_motion is not None:
            self._on_motion(record)
        self._last = record
        self.time += result.duration
        if self.time > self.options.max_time:
            raise self._limit(
                f"stopped after {self.time:.6g} s of simulated time (the bound is {self.options.max_time:g} s) "
                f"while executing {_short(node)}",
                "time",
                node.span,
            )
        return True

    def _motion(self, node: T.Motion):
        return self._execute(node, (node,))

    def _simult(self, node: T.Simult):
        self._tick(node)
        return self._execute(node, node.motions)

    def _contact(self, node: T.Contact):
        self._tick(node)
        dim = self._dimension(node.axis)
        lo = self._si(self._eval(node.low), dim, "the minimum of CONTACT?", node.low.span or node.span)
        hi = self._si(self._eval(node.high), dim, "the maximum of CONTACT?", node.high.span or node.span)
        last = self._last
        if last is None or not last.result.termination.is_contact:
            return False
        d = last.displacements.get(N.canonical_axis(node.axis), 0.0)
        return min(lo, hi) <= d <= max(lo, hi)

    def _gethf(self, node: T.GetHF):
        self._tick(node)
        local = self._local(node.span)
        if node.name in N.POSITION_READINGS:
            axis = N.POSITION_READINGS[node.name]
            return V.Quantity(self._local_position(axis, local), self._dimension(axis))
        force, sign = self._world_force(node.name, local, node.span)
        dim = Dimension.TORQUE if force in N.TORQUE_FORCES else Dimension.FORCE
        return V.Quantity(sign * self.backend.forces().of(force), dim)


def _short(node) -> str:
    text = expression_text(node)
    return text if len(text) <= 70 else text[:67] + "..."


def _rejection_text(e: MotionRejected, unit: str) -> str:
    """A backend's refusal in the program's unit (LANGUAGE.md 2: printing
    converts back to the file's unit): a target beyond an axis's range, whose
    limits and target the backend gives in SI, with lengths in ``unit`` and
    rotations in radians (what a plain number on a rotation means); any other
    refusal as the backend words it."""
    if e.axis is None or e.limits is None or e.target is None:
        return e.message
    if N.canonical_axis(e.axis) in N.LENGTH_AXES:
        k, u = 1.0 / LENGTH_UNITS[unit], UNIT_ABBREVIATION[unit]
    else:
        k, u = 1.0, "rad"
    lo, hi = e.limits
    return (f"expected {e.axis} to stay within {lo * k + 0.0:.6g}..{hi * k + 0.0:.6g} {u}, "
            f"found a target of {e.target * k + 0.0:.6g} {u}")


def run_program(program: T.Program, backend: ManipulatorBackend, options: RunOptions = RunOptions(),
                on_motion: Callable[[MotionRecord], None] | None = None,
                on_sample: Callable[[SampleRecord], None] | None = None) -> RunResult:
    """Check ``program`` against ``backend``'s manipulator, then run it.

    ``on_motion`` is called with each :class:`MotionRecord` as soon as its
    motion ends (a trace streamed while the run goes keeps what an interrupted
    run did).  ``on_sample``, when given, is called with each
    :class:`SampleRecord` as the backend takes it (at ``options.sample_rate``
    during each motion and once at its end, docs/views.md): the backend's
    sampler (:meth:`lama.sim.protocol.ManipulatorBackend.set_sampler`) is set
    for the run and cleared after it.

    Raises :class:`~lama.llama.errors.LlamaSyntaxError` (exit 2) when the check
    fails, before anything moves; :class:`~lama.llama.errors.ProgramError` for
    the program's ERROR and :class:`~lama.llama.errors.LimitExceeded` for a
    bound (both :class:`~lama.llama.errors.LlamaRuntimeError`, exit 1).
    """
    if options.check:
        check_program(program, backend.axes, backend.name)
    return Interpreter(program, backend, options, on_motion, on_sample).run()


__all__ = [
    "DEFAULT_EMERGENCY_STOP",
    "DEFAULT_MAX_DEPTH",
    "DEFAULT_MAX_STEPS",
    "DEFAULT_MAX_TIME",
    "REFF_AXIS_EPS",
    "Interpreter",
    "MotionRecord",
    "RunOptions",
    "RunResult",
    "SampleRecord",
    "run_program",
]
