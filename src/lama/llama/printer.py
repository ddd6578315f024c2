"""Printing LLAMA: a syntax tree back to readable text, re-readable to an equal tree.

``read_program(to_text(p)) == p`` for every program ``p`` the reader can make
(tested with Hypothesis).  The layout is the thesis's (fig. 5.12): one
top-level form a line, DEFUN, PROG, COND and SIMULT bodies one statement a
line indented by two, any other form on one line when it fits in
:data:`WIDTH` columns.  A node's ``comment`` is written as ``;`` lines before
it where it stands as a statement (top level, or in a body), so a generated
program can name the assembly step and the constraint each motion achieves
(LANGUAGE.md 8); comments are not part of the tree's equality.
"""

from __future__ import annotations

from lama.llama import tree as T
from lama.read.sexpr import String, to_text as _sexpr_text

#: The line width the printer keeps to where it can.
WIDTH = 100

_INDENT = "  "


def to_text(program: T.Program) -> str:
    """The whole program: ``(UNITS ...)`` and then its forms."""
    out = [f"(UNITS {program.unit})"]
    for form in program.forms:
        if isinstance(form, T.Defun):
            out.append("")
        out.append(_statement(form, 0))
    return "\n".join(out) + "\n"


def expression_text(node: T.Node) -> str:
    """One node on one line (for messages and short forms)."""
    return _flat(node)


# --- layout ---------------------------------------------------------------------------


def _comment_lines(node: T.Node, depth: int) -> list[str]:
    text = getattr(node, "comment", "")
    if not text:
        return []
    pad = _INDENT * depth
    return [f"{pad}; {line}".rstrip() for line in text.split("\n")]


def _statement(node: T.Node, depth: int) -> str:
    """``node`` standing as a statement at ``depth``: its comment, then the node."""
    lines = _comment_lines(node, depth)
    lines.append(_INDENT * depth + _layout(node, depth))
    return "\n".join(lines)


def _has_comments(node: T.Node) -> bool:
    return any(getattr(n, "comment", "") for n in T.walk(node) if n is not node)


def _layout(node: T.Node, depth: int) -> str:
    """``node`` starting at column ``2*depth``: one line if it fits, else broken."""
    flat = _flat(node)
    if len(flat) + 2 * depth <= WIDTH and not _has_comments(node) and not isinstance(node, (T.Defun, T.Prog)):
        return flat
    if isinstance(node, T.Defun):
        head = f"(DEFUN {node.name} ({' '.join(node.params)})"
        return _block(head, node.body, depth)
    if isinstance(node, T.Prog):
        head = f"(PROG ({' '.join(node.variables)})"
        return _block(head, node.body, depth)
    if isinstance(node, T.Cond):
        return _block("(COND", node.clauses, depth)
    if isinstance(node, T.Clause):
        first = _layout(node.test, depth + 1)
        return _block("(" + first, node.body, depth)
    if isinstance(node, T.Simult):
        return _block("(SIMULT", node.motions, depth)
    if isinstance(node, (T.And, T.Or)):
        return _block("(" + ("AND" if isinstance(node, T.And) else "OR"), node.items, depth)
    return flat


def _block(head: str, body, depth: int) -> str:
    if not body:
        return head + ")"
    lines = [head]
    for item in body:
        lines.append(_statement(item, depth + 1))
    return "\n".join(lines) + ")"


# --- one line ----------------------------------------------------------------------------


def _number(value) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"not a number: {value!r}")
    if isinstance(value, int):
        return str(value)
    text = repr(value)
    if text in ("inf", "-inf", "nan"):
        raise ValueError(f"cannot print the number {text}")
    return text


def _join(head: str, parts) -> str:
    return "(" + " ".join([head, *parts]) + ")"


def _flat(node: T.Node) -> str:
    if isinstance(node, T.Num):
        return _number(node.value)
    if isinstance(node, T.Str):
        return _sexpr_text(String(node.value))
    if isinstance(node, T.Bool):
        return "T" if node.value else "NIL"
    if isinstance(node, (T.Var, T.Tag)):
        return node.name
    if isinstance(node, T.Quantity):
        return _join(node.unit, [_flat(node.value)])
    if isinstance(node, T.QuantityVector):
        return _join(node.unit, ["(" + " ".join(_flat(i) for i in node.items) + ")"])
    if isinstance(node, T.Triple):
        return "(" + " ".join(_flat(i) for i in node.items) + ")"
    if isinstance(node, T.Call):
        return _join(node.name, [_flat(a) for a in node.args])
    if isinstance(node, T.And):
        return _join("AND", [_flat(a) for a in node.items])
    if isinstance(node, T.Or):
        return _join("OR", [_flat(a) for a in node.items])
    if isinstance(node, T.SetQ):
        return _join("SETQ", [node.name, _flat(node.value)])
    if isinstance(node, T.Clause):
        return "(" + " ".join(_flat(n) for n in (node.test, *node.body)) + ")"
    if isinstance(node, T.Cond):
        return _join("COND", [_flat(c) for c in node.clauses])
    if isinstance(node, T.Prog):
        return _join("PROG", ["(" + " ".join(node.variables) + ")", *(_flat(b) for b in node.body)])
    if isinstance(node, T.Go):
        return _join("GO", [node.tag])
    if isinstance(node, T.Return):
        return "(RETURN)" if node.value is None else _join("RETURN", [_flat(node.value)])
    if isinstance(node, T.Defun):
        return _join("DEFUN", [node.name, "(" + " ".join(node.params) + ")", *(_flat(b) for b in node.body)])
    if isinstance(node, T.Error):
        return "(ERROR)" if node.message is None else _join("ERROR", [_flat(node.message)])
    if isinstance(node, T.ForceTest):
        return "(" + " ".join((node.force, node.op, _flat(node.threshold))) + ")"
    if isinstance(node, T.ForceAnd):
        return _join("AND", [_flat(i) for i in node.items])
    if isinstance(node, T.ForceOr):
        return _join("OR", [_flat(i) for i in node.items])
    if isinstance(node, T.ForceNot):
        return _join("NOT", [_flat(node.item)])
    if isinstance(node, T.Motion):
        parts = [node.axis]
        if node.amount is not None:
            parts += ["BY" if node.verb == "CHANGE" else "TO", _flat(node.amount)]
        if node.mode is not None:
            parts += [node.mode, _flat(node.condition)]
        return _join(node.verb, parts)
    if isinstance(node, T.Simult):
        return _join("SIMULT", [_flat(m) for m in node.motions])
    if isinstance(node, T.Contact):
        return _join("CONTACT?", [node.axis, _flat(node.low), _flat(node.high)])
    if isinstance(node, T.GetHF):
        return _join("GETHF", [node.name])
    raise TypeError(f"not a LLAMA node: {node!r}")


__all__ = ["WIDTH", "expression_text", "to_text"]
