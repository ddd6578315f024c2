"""Reading LLAMA: text -> S-expressions -> a checked syntax tree (thesis appendix 1).

The text is read by :func:`lama.read.sexpr.parse` (the one tokenizer of the
project: positions on every node).  :func:`read_program` then *expands* every
form, as lispy's ``expand`` does: it checks the shape of each form up front and
turns it into a :mod:`lama.llama.tree` node, so nothing later meets a
malformed form.  Every error is a :class:`~lama.llama.errors.LlamaSyntaxError`
naming ``file:line:column``, what was expected and what was found.

The forms (LANGUAGE.md 8):

- ``(UNITS INCH|MM|M)``, only as the first form: the unit of bare lengths
  (default INCH, the thesis's).
- Motions (appendix 1): ``(CHANGE axis BY amount [WHILE|WITH cond])``,
  ``(MOVE axis TO position [WHILE|WITH cond])``; ``BY``/``TO`` may be left out
  only in a force-driven (WITH) motion that tests the axis's own force (it then
  pushes until that force is reached, at most to the axis's limit);
  ``(SIMULT motion ...)`` with each axis at most once.  A force condition is a
  test ``(force op threshold)`` (``op`` one of ``< > = <= >=``; the prefix
  spelling ``(op force threshold)`` is read as the same test) or an ``AND``,
  ``OR`` or ``NOT`` of conditions, after WHILE and WITH alike (appendix 1: "a
  boolean combination of force tests"); after WITH, but a NOT of an ``=``
  test, which names no force to move to
  (:func:`lama.llama.force_options.check_with`, docs/semantics.md 3).
- ``(CONTACT? axis min max)``, ``(GETHF reading)``, ``(ERROR [message])``.
- ``(SETQ name value)``, ``(DEFUN name (param ...) body ...)`` (top level
  only), ``(COND (test body ...) ...)``, ``(PROG (var ...) statement-or-tag ...)``
  with ``(GO tag)`` (a tag of the innermost enclosing PROG of the same
  function; a symbol standing alone in a PROG body is a tag, except the
  constants T, NIL and PI) and ``(RETURN [value])`` (inside a PROG), ``(AND ...)``, ``(OR ...)``.
- Builtins with a fixed arity: ``+ - * /``, ``< > = <= >=``, ``NOT``,
  ``(REFF displacement angles base)``, ``(ATTACH reff reff)``.
- Quantities: ``(INCH x)``, ``(DEGREE x)``, ``(OUNCE x)`` and every wrapper of
  :data:`lama.units.WRAPPERS`; ``(INCH (x y z))`` is a triple when the wrapped
  list's first item is not a symbol (a number or a list), else the list is an
  expression (a call) in that unit.  A list of three items whose first is not
  a symbol is a plain triple ``(x y z)`` (REFF's, appendix 1).
- Atoms: numbers; ``PI``, ``-PI``, ``PI/k``, ``-PI/k`` (read as numbers);
  strings; ``T``; ``NIL`` and ``()``; any other symbol is a variable, but a
  token that looks like a number and is not one (``1.2.3``) is refused as a
  malformed number.

Brackets nest at most :data:`lama.read.limits.MAX_NESTING` deep (the shared
S-expression reader refuses a deeper one at its bracket), so expanding,
printing and checking never meet Python's stack limit.

Whether called functions and read variables exist, and whether the manipulator
has the axes the program moves, is decided by
:func:`lama.llama.check.check_program`, not here.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from lama.errors import LamaSyntaxError as SexprSyntaxError
from lama.llama import names as N
from lama.llama import tree as T
from lama.llama.errors import LlamaSyntaxError
from lama.llama.force_options import check_with, pushes_own
from lama.read.sexpr import FeaturePath, Keyword, Node, Number, Separator, SList, String, Symbol, parse, to_text
from lama.read.source import read_source

_PI = re.compile(r"([+-]?)PI(?:/(\d+(?:\.\d+)?))?\Z")
#: A symbol that looks like a number but is not one (``1.2.3``, ``1E5E5``,
#: ``2.5E``, ``1/2``): a sign, then a digit or a point and a digit, then only
#: digits, points, signs, exponent marks and slashes.  The S-expression reader
#: reads whatever is not a number as a symbol; LLAMA names such a token a
#: malformed number, not an unbound variable (``2ND-TRY`` stays a symbol).
_NUMBER_LIKE = re.compile(r"[+-]?\.?\d[\d.E+/-]*\Z")


def _not_a_number(sym: Symbol) -> LlamaSyntaxError:
    hint = f"; write (/ {sym.name.replace('/', ' ', 1)}) for a ratio" if sym.name.count("/") == 1 else ""
    return _fail(f"expected a number, found {sym.name}{hint}", sym)


def _describe(node: Node) -> str:
    text = to_text(node)
    return text if len(text) <= 60 else text[:57] + "..."


def _fail(message: str, node: Node | None) -> LlamaSyntaxError:
    return LlamaSyntaxError(message, getattr(node, "span", None))


@dataclass
class _Context:
    """Where a form stands: at the top level, in a DEFUN, inside PROGs."""

    top: bool = True
    progs: list[frozenset[str]] = field(default_factory=list)

    def inner(self) -> "_Context":
        return _Context(False, self.progs)


def read_program(text: str, file: str = "<string>") -> T.Program:
    """The program in ``text``; a malformed one raises :class:`LlamaSyntaxError`."""
    try:
        nodes = parse(text, file)
    except SexprSyntaxError as e:
        raise LlamaSyntaxError(e.message, e.span, e.notes) from None
    unit = "INCH"
    start = 0
    for i, node in enumerate(nodes):
        if isinstance(node, SList) and node.head == "UNITS":
            if i != 0:
                raise _fail("expected (UNITS ...) only as the first form of the program", node)
            if len(node.items) != 2 or not isinstance(node.items[1], Symbol) or node.items[1].name not in N.PROGRAM_UNITS:
                raise _fail(f"expected (UNITS {'|'.join(N.PROGRAM_UNITS)}), found {_describe(node)}", node)
            unit = node.items[1].name
            start = 1
    forms = tuple(expand(n, _Context()) for n in nodes[start:])
    return T.Program(unit, forms, file)


def read_file(path) -> T.Program:
    """The program in the file at ``path``; a file that cannot be read (missing,
    a directory, not permitted, not UTF-8) is a :class:`LlamaSyntaxError`
    naming the path (:func:`lama.read.source.read_source`)."""
    p = Path(path)
    return read_program(read_source(p, LlamaSyntaxError), str(p))


def read_expression(text: str, file: str = "<string>") -> T.Expr:
    """One expression (not at the top level: no DEFUN, no UNITS)."""
    try:
        nodes = parse(text, file)
    except SexprSyntaxError as e:
        raise LlamaSyntaxError(e.message, e.span, e.notes) from None
    if len(nodes) != 1:
        raise LlamaSyntaxError(f"expected one expression, found {len(nodes)}", nodes[1].span if len(nodes) > 1 else None)
    return expand(nodes[0], _Context(top=False))


# --- expressions ------------------------------------------------------------------


def expand(node: Node, ctx: _Context) -> T.Expr:
    """The tree of one form; raises at the first malformed part."""
    span = node.span
    if isinstance(node, Number):
        return T.Num(node.value, span)
    if isinstance(node, String):
        return T.Str(node.value, span)
    if isinstance(node, Symbol):
        return _atom(node)
    if isinstance(node, (Keyword, Separator, FeaturePath)):
        raise _fail(f"expected a LLAMA expression, found {_describe(node)} (keywords, ':' and [feature paths] belong to .lama files)", node)
    assert isinstance(node, SList)
    if not node.items:
        return T.Bool(False, span)
    head = node.items[0]
    if not isinstance(head, Symbol):
        if len(node.items) == 3:
            return T.Triple(tuple(expand(i, ctx.inner()) for i in node.items), span)
        raise _fail(f"expected a function name or a special form at the head of the list, or a triple (x y z), "
                    f"found {_describe(head)}", head)
    name = head.name
    if name == "DEFUN":
        return _defun(node, ctx)
    handler = _SPECIAL.get(name)
    if handler is not None:
        return handler(node, ctx.inner())
    if name in N.UNIT_WRAPPERS:
        return _quantity(node, ctx.inner())
    if name in N.CONSTANTS or _PI.match(name):
        raise _fail(f"expected a function name at the head of the list, found the constant {name}", head)
    args = tuple(expand(a, ctx.inner()) for a in node.items[1:])
    if name in N.BUILTINS:
        least, most = N.BUILTINS[name]
        n = len(args)
        if n < least or (most is not None and n > most):
            want = f"{least}" if least == most else (f"at least {least}" if most is None else f"{least} to {most}")
            raise _fail(f"expected {want} argument{'s' if (most or 2) != 1 else ''} to {name}, found {n}", node)
    return T.Call(name, args, span)


def _atom(sym: Symbol) -> T.Expr:
    name = sym.name
    if _NUMBER_LIKE.match(name):
        raise _not_a_number(sym)
    if name == "T":
        return T.Bool(True, sym.span)
    if name == "NIL":
        return T.Bool(False, sym.span)
    m = _PI.match(name)
    if m:
        if m.group(2) and float(m.group(2)) == 0:
            raise _fail("expected a divisor other than 0 in PI/k", sym)
        value = math.pi / (float(m.group(2)) if m.group(2) else 1.0)
        return T.Num(-value if m.group(1) == "-" else value, sym.span)
    if name in N.SPECIAL_FORMS or name == "DEFUN":
        raise _fail(f"expected an expression, found the special form name {name} alone; write ({name} ...)", sym)
    return T.Var(name, sym.span)


def _symbol_name(node: Node | None, what: str, parent: Node) -> str:
    if not isinstance(node, Symbol):
        found = "nothing" if node is None else _describe(node)
        raise _fail(f"expected {what}, found {found}", node if node is not None else parent)
    return node.name


def _bindable(node: Node | None, what: str, parent: Node) -> str:
    name = _symbol_name(node, what, parent)
    if _NUMBER_LIKE.match(name):
        raise _fail(f"expected {what}, found {name}, which is neither a name nor a number", node)
    if name in N.UNBINDABLE or _PI.match(name):
        raise _fail(f"expected {what}, found {name}, which cannot be bound", node)
    if name in N.SPECIAL_FORMS or name == "DEFUN":
        raise _fail(f"expected {what}, found the special form name {name}", node)
    return name


def _setq(node: SList, ctx: _Context) -> T.SetQ:
    if len(node.items) != 3:
        raise _fail(f"expected (SETQ name value), found {_describe(node)}", node)
    name = _bindable(node.items[1], "a variable name", node)
    return T.SetQ(name, expand(node.items[2], ctx), node.span)


def _defun(node: SList, ctx: _Context) -> T.Defun:
    if not ctx.top:
        raise _fail("expected DEFUN only at the top level of the program", node)
    items = node.items
    if len(items) < 3:
        raise _fail(f"expected (DEFUN name (param ...) body ...), found {_describe(node)}", node)
    name = _symbol_name(items[1], "a function name", node)
    if name in N.SPECIAL_FORMS or name in N.BUILTINS or name in N.UNIT_WRAPPERS or name in N.CONSTANTS or name == "DEFUN":
        raise _fail(f"expected a new function name, found {name}, which LLAMA defines", items[1])
    plist = items[2]
    if isinstance(plist, Symbol) and plist.name == "NIL":
        params: tuple[str, ...] = ()
    elif isinstance(plist, SList):
        seen: list[str] = []
        for p in plist.items:
            pname = _bindable(p, "a parameter name", plist)
            if pname in seen:
                raise _fail(f"expected distinct parameter names, found {pname} twice", p)
            seen.append(pname)
        params = tuple(seen)
    else:
        raise _fail(f"expected the parameter list (param ...) of {name}, found {_describe(plist)}", plist)
    body_ctx = _Context(False, [])
    body = tuple(expand(b, body_ctx) for b in items[3:])
    return T.Defun(name, params, body, node.span)


def _cond(node: SList, ctx: _Context) -> T.Cond:
    clauses = []
    for c in node.items[1:]:
        if not isinstance(c, SList) or not c.items:
            raise _fail(f"expected a COND clause (test body ...), found {_describe(c)}", c)
        test = expand(c.items[0], ctx)
        body = tuple(expand(b, ctx) for b in c.items[1:])
        clauses.append(T.Clause(test, body, c.span))
    return T.Cond(tuple(clauses), node.span)


def _prog(node: SList, ctx: _Context) -> T.Prog:
    items = node.items
    if len(items) < 2:
        raise _fail("expected (PROG (var ...) body ...), found (PROG)", node)
    vlist = items[1]
    if isinstance(vlist, Symbol) and vlist.name == "NIL":
        variables: tuple[str, ...] = ()
    elif isinstance(vlist, SList):
        seen: list[str] = []
        for v in vlist.items:
            vname = _bindable(v, "a PROG variable name", vlist)
            if vname in seen:
                raise _fail(f"expected distinct PROG variables, found {vname} twice", v)
            seen.append(vname)
        variables = tuple(seen)
    else:
        raise _fail(f"expected the PROG's variable list (var ...), found {_describe(vlist)}", vlist)
    tags: list[str] = []
    for b in items[2:]:
        if _is_tag(b):
            if b.name in tags:
                raise _fail(f"expected distinct tags in a PROG, found {b.name} twice", b)
            tags.append(b.name)
    inner = _Context(False, ctx.progs + [frozenset(tags)])
    body: list = []
    for b in items[2:]:
        if _is_tag(b):
            body.append(T.Tag(b.name, b.span))
        else:
            body.append(expand(b, inner))
    return T.Prog(variables, tuple(body), node.span)


def _is_tag(node: Node) -> bool:
    """A symbol standing alone in a PROG body is a tag, except T, NIL and PI
    (constants, read as statements that do nothing)."""
    return (isinstance(node, Symbol) and node.name not in N.CONSTANTS and not _PI.match(node.name)
            and not _NUMBER_LIKE.match(node.name))


def _go(node: SList, ctx: _Context) -> T.Go:
    if len(node.items) != 2:
        raise _fail(f"expected (GO tag), found {_describe(node)}", node)
    tag = _symbol_name(node.items[1], "a tag", node)
    if not ctx.progs:
        raise _fail("expected GO inside a PROG", node)
    if tag not in ctx.progs[-1]:
        known = ", ".join(sorted(ctx.progs[-1])) or "none"
        raise _fail(f"expected a tag of the enclosing PROG ({known}), found {tag}", node.items[1])
    return T.Go(tag, node.span)


def _return(node: SList, ctx: _Context) -> T.Return:
    if len(node.items) > 2:
        raise _fail(f"expected (RETURN [value]), found {_describe(node)}", node)
    if not ctx.progs:
        raise _fail("expected RETURN inside a PROG", node)
    value = expand(node.items[1], ctx) if len(node.items) == 2 else None
    return T.Return(value, node.span)


def _and(node: SList, ctx: _Context) -> T.And:
    return T.And(tuple(expand(a, ctx) for a in node.items[1:]), node.span)


def _or(node: SList, ctx: _Context) -> T.Or:
    return T.Or(tuple(expand(a, ctx) for a in node.items[1:]), node.span)


def _error(node: SList, ctx: _Context) -> T.Error:
    if len(node.items) > 2:
        raise _fail(f"expected (ERROR [message]), found {_describe(node)}", node)
    message = expand(node.items[1], ctx) if len(node.items) == 2 else None
    return T.Error(message, node.span)


def _axis(node: Node | None, parent: Node) -> str:
    if not isinstance(node, Symbol) or node.name not in N.AXIS_NAMES:
        found = "nothing" if node is None else _describe(node)
        raise _fail(f"expected an axis ({' '.join(N.AXES)}, or RZ), found {found}", node if node is not None else parent)
    return node.name


def _contact(node: SList, ctx: _Context) -> T.Contact:
    if len(node.items) != 4:
        raise _fail(f"expected (CONTACT? axis min max), found {_describe(node)}", node)
    axis = _axis(node.items[1], node)
    return T.Contact(axis, expand(node.items[2], ctx), expand(node.items[3], ctx), node.span)


def _gethf(node: SList, ctx: _Context) -> T.GetHF:
    if len(node.items) != 2:
        raise _fail(f"expected (GETHF reading), found {_describe(node)}", node)
    item = node.items[1]
    if not isinstance(item, Symbol) or item.name not in N.READINGS:
        raise _fail(
            f"expected a reading (a position XPOS ... VGPOS or a force XFORCE ... VGFORCE), found {_describe(item)}", item
        )
    return T.GetHF(item.name, node.span)


def _quantity(node: SList, ctx: _Context) -> T.Expr:
    unit = node.items[0].name  # type: ignore[union-attr]
    if len(node.items) != 2:
        raise _fail(f"expected ({unit} value) or ({unit} (x y z)), found {_describe(node)}", node)
    arg = node.items[1]
    if isinstance(arg, SList) and arg.items and not isinstance(arg.items[0], Symbol):
        if len(arg.items) != 3:
            raise _fail(f"expected three components in ({unit} (x y z)), found {len(arg.items)}", arg)
        return T.QuantityVector(unit, tuple(expand(i, ctx) for i in arg.items), node.span)
    return T.Quantity(unit, expand(arg, ctx), node.span)


# --- motions ------------------------------------------------------------------------


def _motion(node: SList, ctx: _Context) -> T.Motion:
    items = node.items
    verb = items[0].name  # type: ignore[union-attr]
    key = "BY" if verb == "CHANGE" else "TO"
    other = "TO" if verb == "CHANGE" else "BY"
    shape = f"({verb} axis {key} {'amount' if verb == 'CHANGE' else 'position'} [WHILE|WITH force-condition])"
    axis = _axis(items[1] if len(items) > 1 else None, node)
    i = 2
    amount = None
    mode = None
    condition = None
    while i < len(items):
        item = items[i]
        word = item.name if isinstance(item, Symbol) else None
        if word == key and amount is None and mode is None:
            if i + 1 >= len(items):
                raise _fail(f"expected an amount after {key}, found the end of the motion; {shape}", item)
            amount = expand(items[i + 1], ctx)
            i += 2
        elif word in ("WHILE", "WITH") and mode is None:
            if i + 1 >= len(items):
                raise _fail(f"expected a force condition after {word}, found the end of the motion", item)
            mode = word
            condition = _force_condition(items[i + 1], ctx)
            i += 2
        elif word == other:
            raise _fail(f"expected {key} after {verb} {axis}, found {other}; {shape}", item)
        else:
            raise _fail(f"expected {key}, WHILE or WITH in the motion, found {_describe(item)}; {shape}", item)
    if mode == "WITH":
        check_with(condition, axis)
    if amount is None:
        own = N.AXIS_FORCE[N.canonical_axis(axis)]
        if mode != "WITH" or not pushes_own(condition, axis):
            raise _fail(
                f"expected {key} and an amount: only a force-driven motion (WITH ({own} = force)) may leave it out; {shape}",
                node,
            )
    return T.Motion(verb, axis, amount, mode, condition, node.span)


def _force_condition(node: Node, ctx: _Context) -> T.ForceCondition:
    shape = "a force test (FORCE op threshold), e.g. (XFORCE < DETECT-CONTACT), or an AND, OR or NOT of them"
    if not isinstance(node, SList) or not node.items:
        raise _fail(f"expected {shape}, found {_describe(node)}", node)
    head = node.head
    if head in ("AND", "OR"):
        if len(node.items) < 2:
            raise _fail(f"expected ({head} condition ...) with at least one condition", node)
        items = tuple(_force_condition(i, ctx) for i in node.items[1:])
        return (T.ForceAnd if head == "AND" else T.ForceOr)(items, node.span)
    if head == "NOT":
        if len(node.items) != 2:
            raise _fail("expected (NOT condition)", node)
        return T.ForceNot(_force_condition(node.items[1], ctx), node.span)
    if len(node.items) == 3:
        a, b, c = node.items
        if isinstance(a, Symbol) and a.name in N.FORCE_NAMES:
            if not isinstance(b, Symbol) or b.name not in N.FORCE_OPS:
                raise _fail(f"expected a comparison ({' '.join(N.FORCE_OPS)}) after {a.name}, found {_describe(b)}", b)
            return T.ForceTest(a.name, b.name, expand(c, ctx), node.span)
        if isinstance(a, Symbol) and a.name in N.FORCE_OPS and isinstance(b, Symbol) and b.name in N.FORCE_NAMES:
            return T.ForceTest(b.name, a.name, expand(c, ctx), node.span)
        if isinstance(a, Symbol) and a.name not in N.FORCE_NAMES and isinstance(b, Symbol) and b.name in N.FORCE_OPS:
            raise _fail(f"expected a force ({' '.join(N.FORCES)}), found {a.name}", a)
    raise _fail(f"expected {shape}, found {_describe(node)}", node)


def _simult(node: SList, ctx: _Context) -> T.Simult:
    if len(node.items) < 2:
        raise _fail("expected (SIMULT motion ...) with at least one motion", node)
    motions = []
    seen: dict[str, Node] = {}
    for m in node.items[1:]:
        if not isinstance(m, SList) or m.head not in ("CHANGE", "MOVE"):
            raise _fail(f"expected a single axis motion (CHANGE ...) or (MOVE ...) in SIMULT, found {_describe(m)}", m)
        motion = _motion(m, ctx)
        axis = N.canonical_axis(motion.axis)
        if axis in seen:
            raise _fail(f"expected each axis once in a SIMULT, found {motion.axis} twice", m)
        seen[axis] = m
        motions.append(motion)
    return T.Simult(tuple(motions), node.span)


def _units(node: SList, ctx: _Context):
    raise _fail("expected (UNITS ...) only as the first form of the program", node)


_SPECIAL = {
    "SETQ": _setq,
    "COND": _cond,
    "PROG": _prog,
    "GO": _go,
    "RETURN": _return,
    "AND": _and,
    "OR": _or,
    "ERROR": _error,
    "CONTACT?": _contact,
    "GETHF": _gethf,
    "CHANGE": _motion,
    "MOVE": _motion,
    "SIMULT": _simult,
    "UNITS": _units,
}

__all__ = ["expand", "read_expression", "read_file", "read_program"]
