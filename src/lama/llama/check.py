"""Checking a program before it runs, against a manipulator (thesis appendix 1).

The reader checked every form's shape; :func:`check_program` checks what
needs the whole program, and the manipulator it will run on, before anything
moves:

- DEFUN names are distinct; every call names a builtin or one of the
  program's DEFUNs, with as many arguments as its parameters.
- Every variable read is bound somewhere: a predefined one
  (:data:`lama.llama.names.PREDEFINED`), a SETQ target, a parameter or a PROG
  variable of the program.  LLAMA's variables are dynamically scoped, as in
  the thesis's MacLisp, so a name bound anywhere may be read anywhere; whether
  it is bound *when* it is read is decided at run time.
- A WITH's condition is one the arm can move to make true
  (:func:`lama.llama.force_options.check_with`: any boolean combination of
  force tests but a NOT of an ``=`` test; docs/semantics.md 3).
- Given the manipulator's axes: every axis a motion moves, a CONTACT? tests,
  a GETHF position reads, or a WITH makes comply (``(YFORCE = 0.)`` moves Y;
  the tests of a WITH's OR clauses move nothing) is one the manipulator has.  Appendix 1: "The Little Robot hardware has
  limited rotational degrees of freedom ... Any motion command that calls for
  a rotation ... that corresponds to an unavailable degree of freedom
  generates an error".  A hand rotation (RX RY RZ) is written relative to
  LOCAL-REFF, so when the program binds LOCAL-REFF (SETQ, a parameter or a
  PROG variable of that name) the hand rotations it names are checked at run
  time, when the frame is known and before the motion starts; the other axes
  (translations, grip, vise) are checked here in every case.

- What the text fixes about the program's values (:func:`lama.llama.infer.check_values`):
  a motion's amount, a force test's threshold, a unit wrapper's number, the
  arithmetic's dimensions, a WITH's forces (a complying limit below 0, a press
  to 0, tests of one axis that cannot agree, an axis that both moves and
  complies in a SIMULT), each refused at its sub-form when known before the
  run; what only the run knows is the interpreter's to refuse (exit 1).

Errors are :class:`~lama.llama.errors.LlamaSyntaxError` at the statement or
the sub-form at fault (exit 2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from lama.llama import names as N
from lama.llama import tree as T
from lama.llama.errors import LlamaSyntaxError
from lama.llama.force_options import check_with, complying_forces
from lama.llama.infer import check_values
from lama.llama.printer import expression_text

_AXIS_WORDS = {"RX": "rotation about x", "RY": "rotation about y", "R": "rotation about z",
               "VRX": "vise rotation about x", "VRY": "vise rotation about y", "VRZ": "vise rotation about z",
               "G": "grip", "VG": "vise grip", "X": "x axis", "Y": "y axis", "Z": "z axis"}


def _axis_order(axis: str) -> int:
    return N.AXES.index(axis) if axis in N.AXES else len(N.AXES)


@dataclass(frozen=True)
class CheckedProgram:
    """What the check found: the functions, the bound names, whether LOCAL-REFF is rebound."""

    program: T.Program
    defuns: dict
    bound: frozenset[str]
    binds_local_reff: bool


def check_program(program: T.Program, axes: Iterable[str] | None = None, manipulator: str = "the manipulator") -> CheckedProgram:
    """Check ``program`` (and, given ``axes``, against that manipulator); raise at the first fault."""
    defuns: dict[str, T.Defun] = {}
    for form in program.forms:
        if isinstance(form, T.Defun):
            if form.name in defuns:
                first = defuns[form.name].span
                raise LlamaSyntaxError(f"expected one DEFUN of {form.name}, found a second (the first is at {first})", form.span)
            defuns[form.name] = form
    bound = set(N.PREDEFINED)
    for form in program.forms:
        for node in T.walk(form):
            if isinstance(node, T.SetQ):
                bound.add(node.name)
            elif isinstance(node, T.Defun):
                bound.update(node.params)
            elif isinstance(node, T.Prog):
                bound.update(node.variables)
    binds_local_reff = any(
        (isinstance(n, T.SetQ) and n.name == "LOCAL-REFF")
        or (isinstance(n, T.Defun) and "LOCAL-REFF" in n.params)
        or (isinstance(n, T.Prog) and "LOCAL-REFF" in n.variables)
        for f in program.forms
        for n in T.walk(f)
    )
    have = None if axes is None else frozenset(N.canonical_axis(a) for a in axes)
    for form in program.forms:
        for node in T.walk(form):
            _check_node(node, defuns, bound, have, binds_local_reff, manipulator)
    check_values(program)
    return CheckedProgram(program, defuns, frozenset(bound), binds_local_reff)


def _check_node(node, defuns, bound, have, binds_local_reff, manipulator) -> None:
    if isinstance(node, T.Motion) and node.mode == "WITH":
        check_with(node.condition, node.axis)
    if isinstance(node, T.Call):
        if node.name in N.BUILTINS:
            return
        if node.name not in defuns:
            known = ", ".join(sorted(defuns)) or "none"
            raise LlamaSyntaxError(
                f"expected a function (a builtin: {' '.join(N.BUILTINS)}; or a DEFUN of the program: {known}), found {node.name}",
                node.span,
            )
        params = defuns[node.name].params
        if len(node.args) != len(params):
            raise LlamaSyntaxError(
                f"expected {len(params)} argument{'' if len(params) == 1 else 's'} to {node.name} "
                f"({' '.join(params) or 'none'}), found {len(node.args)}",
                node.span,
            )
    elif isinstance(node, T.Var):
        if node.name not in bound:
            hint = ""
            if node.name in N.FORCE_NAMES or node.name in N.POSITION_READINGS:
                hint = f"; read it with (GETHF {node.name})"
            raise LlamaSyntaxError(
                f"expected a variable set by SETQ, a parameter, a PROG variable or a predefined name "
                f"({' '.join(sorted(N.PREDEFINED))}), found {node.name}{hint}",
                node.span,
            )
    elif have is not None:
        for axis, what in _axes_used(node):
            if axis in have:
                continue
            if binds_local_reff and axis in N.ROTATIONS:
                continue
            raise LlamaSyntaxError(
                f"expected an axis of {manipulator} ({' '.join(sorted(have, key=_axis_order))}), found {axis} "
                f"{what}: {manipulator} has no {_AXIS_WORDS[axis]}; in {expression_text(node)}",
                node.span,
            )


def _axes_used(node) -> list[tuple[str, str]]:
    """(canonical axis, how the node uses it) for the axes a node needs."""
    out: list[tuple[str, str]] = []
    if isinstance(node, T.Motion):
        out.append((N.canonical_axis(node.axis), f"in a {node.verb}"))
        if node.mode == "WITH":
            for t in complying_forces(node.condition, node.axis):
                axis = N.FORCE_AXIS[N.canonical_force(t.force)]
                out.append((axis, f"(complying to hold {t.force})"))
    elif isinstance(node, T.Contact):
        out.append((N.canonical_axis(node.axis), "in CONTACT?"))
    elif isinstance(node, T.GetHF) and node.name in N.POSITION_READINGS:
        out.append((N.POSITION_READINGS[node.name], f"read by GETHF {node.name}"))
    return out


__all__ = ["CheckedProgram", "check_program"]
