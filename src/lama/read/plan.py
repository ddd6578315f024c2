"""Reading ASSEMBLY and DECIDE forms (thesis figs. 1.7, 1.8, V.3.2, V.6;
LANGUAGE.md 6, 7) into :mod:`lama.strategy.plan` values.

    (INCLUDE "cell.lama")
    (ASSEMBLY ROD-ONTO-PIN
      (GRASP OBJ: [ROD] SUCH-THAT: (FACING+ ([ROD BAR] TOP) UP))
      (LAND : (INSERT OBJ1: [PISTON-PIN] OBJ2: [ROD SMALL-END-HOLE]))
      (UNGRASP OBJ: [ROD]))
    (DECIDE (ROD-ONTO-PIN 2 DROP SHIFT) IGNORE)

A step is ``(OPERATOR KEY: value ...)``, or ``(TAG : (OPERATOR ...))``.  The
keys (``OBJ1 :`` and ``SUCH-THAT`` without the colon are read the same, as the
thesis writes them): GRASP, UNGRASP, PLACE, PLACE-IN-VISE and REMOVE-FROM-VISE
take ``OBJ:``; INSERT ``OBJ1:`` and ``OBJ2:``; PUSH-INTO ``OBJ1:`` (or
``OBJ:``) and, optionally, ``OBJ2:`` -- a hole or ``(AND hole ...)``; without
it its holes are the FITS-IN relations of its SUCH-THAT whose peg it is.
Every step may have ``SUCH-THAT:`` (PLACE must) and ``STRATEGY: NAME``.  In
SUCH-THAT, ``OBJ``, ``OBJ1`` and ``OBJ2`` stand for the paths they name, also
at the head of a longer path (``(OBJ TOP)``).

The plan knows the shipped library and every STRATEGY read before it.  Names
are checked against the cell by :func:`lama.strategy.check.check_plan`.
"""

from __future__ import annotations

from dataclasses import replace

from lama.constraints.relations import Ref, Relation
from lama.errors import LamaModelError, SourceSpan
from lama.read.builder import Model, _Builder, _err, _symbol
from lama.read.relations import read_ref, read_relation
from lama.read.sexpr import FeaturePath, Keyword, Node, Number, Separator, SList, Symbol, to_text
from lama.read.strategy import _Reader, strategies_with_library
from lama.strategy.plan import (
    Decision, Grasp, Insert, Place, PlaceInVise, Plan, PlanStep, PushInto, RemoveFromVise, StepPath, Ungrasp,
)

#: Each operator's keys: (required, optional).
KEYS = {
    "GRASP": (("OBJ",), ("SUCH-THAT", "STRATEGY")),
    "UNGRASP": (("OBJ",), ("SUCH-THAT", "STRATEGY")),
    "PLACE": (("OBJ", "SUCH-THAT"), ("STRATEGY",)),
    "PLACE-IN-VISE": (("OBJ",), ("SUCH-THAT", "STRATEGY")),
    "REMOVE-FROM-VISE": (("OBJ",), ("SUCH-THAT", "STRATEGY")),
    "INSERT": (("OBJ1", "OBJ2"), ("SUCH-THAT", "STRATEGY")),
    "PUSH-INTO": ((), ("OBJ", "OBJ1", "OBJ2", "SUCH-THAT", "STRATEGY")),
}
_CLASSES = {"GRASP": Grasp, "UNGRASP": Ungrasp, "PLACE": Place, "PLACE-IN-VISE": PlaceInVise,
            "REMOVE-FROM-VISE": RemoveFromVise}


def _keys(node: SList, op: str) -> dict[str, tuple[Node, Node]]:
    """``{key: (the key's node, its value)}`` of a step."""
    out: dict[str, tuple[Node, Node]] = {}
    items = list(node.items[1:])
    required, optional = KEYS[op]
    allowed = required + optional
    i = 0
    while i < len(items):
        item = items[i]
        if isinstance(item, Keyword):
            key, step = item.name, 1
        elif isinstance(item, Symbol) and i + 1 < len(items) and isinstance(items[i + 1], Separator):
            key, step = item.name, 2  # the thesis's "OBJ1 :"
        elif isinstance(item, Symbol) and item.name == "SUCH-THAT":
            key, step = "SUCH-THAT", 1
        else:
            raise _err(f"expected a key of {op} ({', '.join(k + ':' for k in allowed)}), found {to_text(item)}", item)
        if key not in allowed:
            raise _err(f"expected a key of {op} ({', '.join(k + ':' for k in allowed)}), found {key}:", item)
        if key in out:
            raise _err(f"expected one {key}:, found a second", item)
        if i + step >= len(items):
            raise _err(f"expected a value after {key}:, found nothing", item)
        out[key] = (item, items[i + step])
        i += step + 1
    for key in required:
        if key not in out:
            raise _err(f"expected {key}: in the {op} step", node)
    return out


def _path(node: Node, key: str) -> Ref:
    if isinstance(node, (FeaturePath, Symbol)):
        ref = read_ref(node)
        if isinstance(ref, Ref):
            return ref
    raise _err(f"expected a path such as [PISTON PIN-HOLE] after {key}:, found {to_text(node)}", node)


def _holes(node: Node) -> tuple[Ref, ...]:
    if isinstance(node, SList) and node.head == "AND":
        if len(node.items) < 2:
            raise _err("expected (AND hole ...) with at least one hole after OBJ2:", node)
        return tuple(_path(n, "OBJ2") for n in node.items[1:])
    return (_path(node, "OBJ2"),)


def _substitute(rel: Relation, names: dict[str, tuple[Ref, ...]]) -> Relation:
    """``rel`` with OBJ, OBJ1, OBJ2 replaced by the paths they name."""
    args = []
    for a in rel.args:
        if isinstance(a, Relation):
            args.append(_substitute(a, names))
        elif isinstance(a, Ref) and a.path[0] in names:
            target = names[a.path[0]]
            if len(target) != 1:
                raise LamaModelError(
                    f"expected {a.path[0]} to name one path, found the {len(target)} holes of an (AND ...)", a.span
                )
            args.append(Ref(target[0].path + a.path[1:], a.span))
        else:
            args.append(a)
    return replace(rel, args=tuple(args))


def _fits_in_holes(rel: Relation, peg: Ref) -> list[Ref]:
    out: list[Ref] = []
    if rel.kind == "FITS-IN" and len(rel.args) == 2 and isinstance(rel.args[0], Ref) and rel.args[0].path == peg.path:
        if isinstance(rel.args[1], Ref):
            out.append(rel.args[1])
    for a in rel.args:
        if isinstance(a, Relation):
            out.extend(_fits_in_holes(a, peg))
    return out


def read_step(node: Node, index: int, unit: str) -> PlanStep:
    """One plan step (shape only; names are checked against the cell later)."""
    tag = None
    if isinstance(node, SList) and len(node.items) == 3 and isinstance(node.items[0], Symbol) and isinstance(node.items[1], Separator):
        tag, node = node.items[0].name, node.items[2]
    if not isinstance(node, SList) or node.head not in KEYS:
        raise _err(f"expected a plan step ({', '.join(KEYS)}), found {to_text(node)}", node)
    op = node.head
    if tag in KEYS:
        raise _err(f"expected a tag, found {tag}, which is an operator", node)
    keys = _keys(node, op)
    strategy = strategy_span = None
    if "STRATEGY" in keys:
        strategy = _symbol(keys["STRATEGY"][1], "a strategy's name", node)
        strategy_span = keys["STRATEGY"][1].span
    raw = read_relation(keys["SUCH-THAT"][1], unit) if "SUCH-THAT" in keys else None
    common = dict(index=index, tag=tag, strategy=strategy, span=node.span, strategy_span=strategy_span)
    if op in _CLASSES:
        obj = _path(keys["OBJ"][1], "OBJ")
        such = _substitute(raw, {"OBJ": (obj,)}) if raw is not None else None
        return _CLASSES[op](obj=obj, such_that=such, **common)
    if op == "INSERT":
        peg = _path(keys["OBJ1"][1], "OBJ1")
        hole = _path(keys["OBJ2"][1], "OBJ2")
        such = _substitute(raw, {"OBJ1": (peg,), "OBJ2": (hole,)}) if raw is not None else None
        return Insert(peg=peg, hole=hole, such_that=such, **common)
    # PUSH-INTO
    if "OBJ" in keys and "OBJ1" in keys:
        raise _err("expected OBJ: or OBJ1: for the peg pushed, found both", keys["OBJ1"][0])
    if "OBJ" not in keys and "OBJ1" not in keys:
        raise _err("expected OBJ1: (or OBJ:), the peg pushed, in the PUSH-INTO step", node)
    peg_key = "OBJ1" if "OBJ1" in keys else "OBJ"
    peg = _path(keys[peg_key][1], peg_key)
    holes = _holes(keys["OBJ2"][1]) if "OBJ2" in keys else ()
    names = {"OBJ": (peg,), "OBJ1": (peg,)}
    if holes:
        names["OBJ2"] = holes
    such = _substitute(raw, names) if raw is not None else None
    if not holes:
        found = _fits_in_holes(such, peg) if such is not None else []
        if not found:
            raise _err(
                f"expected OBJ2: or a SUCH-THAT: with (FITS-IN {peg} hole) naming the holes the peg is pushed into, "
                "found neither",
                node,
            )
        holes = tuple(found)
    return PushInto(peg=peg, holes=holes, such_that=such, **common)


def read_assembly(b: _Builder, node: SList) -> None:
    """The ASSEMBLY form's handler (:data:`lama.read.model.FORMS`)."""
    name = _symbol(node.items[1] if len(node.items) > 1 else None, "the assembly's name", node)
    if name in b.assemblies:
        raise _err(f"expected a new assembly name, found {name}, already defined at {b.assemblies[name].span}", node.items[1])
    steps: list[PlanStep] = []
    tags: dict[str, SourceSpan | None] = {}
    for i, item in enumerate(node.items[2:], start=1):
        step = read_step(item, i, b.unit)
        if step.tag is not None:
            if step.tag in tags:
                raise _err(f"expected each tag of {name} once, found {step.tag} again (first at {tags[step.tag]})", item)
            tags[step.tag] = step.span
        steps.append(step)
    if not steps:
        raise _err(f"expected at least one step in the ASSEMBLY {name}", node)
    b.assemblies[name] = Plan(name, tuple(steps), strategies_with_library(b.strategies), node.span, b.main_unit or b.unit)


def read_decide(b: _Builder, node: SList) -> None:
    """``(DECIDE (PLAN step tag ...) IGNORE|FATAL|(CORRECT action ...))``."""
    items = node.items
    if len(items) != 3:
        raise _err("expected (DECIDE (PLAN step tag ...) IGNORE|FATAL|(CORRECT action ...))", node)
    p = items[1]
    if not isinstance(p, SList) or len(p.items) < 2 or not isinstance(p.items[0], Symbol):
        raise _err(f"expected a step path (PLAN step tag ...), such as (ROD-ONTO-PIN 2 DROP SHIFT), found {to_text(p)}", p)
    step_node = p.items[1]
    if isinstance(step_node, Number) and isinstance(step_node.value, int) and step_node.value >= 1:
        step: int | str = step_node.value
    elif isinstance(step_node, Symbol):
        step = step_node.name
    else:
        raise _err(f"expected the step's position (from 1) or its tag, found {to_text(step_node)}", step_node)
    tags = []
    for t in p.items[2:]:
        if isinstance(t, Number) and isinstance(t.value, int) and t.value >= 1:
            tags.append(str(t.value))
        else:
            tags.append(_symbol(t, "a strategy step's tag", p))
    path = StepPath(p.items[0].name, step, tuple(tags), p.span)
    d = items[2]
    if isinstance(d, Symbol) and d.name in ("IGNORE", "FATAL"):
        decision = Decision(path, d.name, (), node.span)
    elif isinstance(d, SList) and d.head == "CORRECT" and len(d.items) >= 2:
        r = _Reader(b.unit)
        decision = Decision(path, "CORRECT", tuple(r.step(a) for a in d.items[1:]), node.span)
    else:
        raise _err(f"expected IGNORE, FATAL or (CORRECT action ...), found {to_text(d)}", d)
    for earlier in b.decisions:
        if earlier.path == path:
            raise _err(f"expected one decision for {path}, found a second (the first is at {earlier.span})", node)
    b.decisions.append(decision)


def plan_of(model: Model, name: str | None = None) -> Plan:
    """The model's ASSEMBLY ``name`` (or its only one), which must come with its cell."""
    where = model.files[-1] if model.files else "the file"
    if not model.assemblies:
        raise LamaModelError(f"expected an (ASSEMBLY NAME step ...) in {where}, found none")
    if name is None:
        if len(model.assemblies) != 1:
            raise LamaModelError(
                f"expected one ASSEMBLY in {where} or its name, found {len(model.assemblies)}: "
                f"{', '.join(model.assemblies)}"
            )
        (plan,) = model.assemblies.values()
    else:
        if name.upper() not in model.assemblies:
            raise LamaModelError(f"expected the name of an ASSEMBLY, found {name}; assemblies: {', '.join(model.assemblies)}")
        plan = model.assemblies[name.upper()]
    if model.cell is None:
        raise LamaModelError(
            f"expected the plan {plan.name} to INCLUDE its cell (a MANIPULATOR, TABLE and PLACEs), found no cell",
            plan.span,
        )
    return plan
