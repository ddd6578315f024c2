"""Reading relations (LANGUAGE.md 5): S-expressions to :mod:`lama.constraints.relations`.

Arguments may be written as feature paths ``[ROD BAR BACK]``, as a bare part
name ``ROD``, as the thesis's ``([PISTON] TOP)`` or ``(PISTON TOP)`` (a path and
then member or feature names), or as ``UP`` / ``DOWN``.  ``ALIGNED`` means
``ALIGNED+`` and ``FACING`` means ``FACING+``.
"""

from __future__ import annotations

from lama.constraints.relations import (
    ALIASES, ALL_KINDS, LOGICAL, MOTION_RELATIONS, ORDER_RELATIONS, PAIR_RELATIONS, WEAK_RELATIONS,
    Direction, Ref, Relation,
)
from lama.errors import LamaModelError
from lama.read.limits import ANGLE, ANGLE_TOLERANCE, COORDINATE, FRACTION, LENGTH_TOLERANCE
from lama.read.sexpr import FeaturePath, Node, SList, Symbol, to_text
from lama.read.values import checked

_ARITY = {k: 2 for k in PAIR_RELATIONS + tuple(ORDER_RELATIONS) + tuple(WEAK_RELATIONS)}
_ARITY["BETWEEN"] = 3


def is_relation(node: Node) -> bool:
    return isinstance(node, SList) and node.head in ALL_KINDS


def read_ref(node: Node) -> Ref | Direction:
    if isinstance(node, FeaturePath):
        return Ref(node.names, node.span)
    if isinstance(node, Symbol):
        if node.name in ("UP", "DOWN"):
            return Direction(node.name, node.span)
        return Ref((node.name,), node.span)
    if isinstance(node, SList) and node.items and not is_relation(node):
        names: list[str] = []
        for i, item in enumerate(node.items):
            if isinstance(item, FeaturePath) and i == 0:
                names.extend(item.names)
            elif isinstance(item, Symbol):
                names.append(item.name)
            else:
                raise LamaModelError(f"expected a feature name, found {to_text(item)}", item.span)
        return Ref(tuple(names), node.span)
    raise LamaModelError(f"expected a feature path such as [ROD BAR TOP], found {to_text(node)}", getattr(node, "span", None))


def read_relation(node: Node, unit: str) -> Relation:
    """A relation form, checked for its shape (names are checked against the cell later)."""
    if not isinstance(node, SList) or node.head is None:
        raise LamaModelError(f"expected a relation (KIND arg ...), found {to_text(node)}", getattr(node, "span", None))
    kind = ALIASES.get(node.head, node.head)
    if node.head not in ALL_KINDS:
        raise LamaModelError(
            f"expected a relation ({', '.join(k for k in ALL_KINDS if k not in ALIASES)}), found {node.head}",
            node.items[0].span,
        )
    args = node.items[1:]
    if kind in LOGICAL:
        if kind == "NOT" and len(args) != 1:
            raise LamaModelError("expected (NOT relation)", node.span)
        if not args:
            raise LamaModelError(f"expected ({kind} relation ...)", node.span)
        return Relation(kind, tuple(read_relation(a, unit) for a in args), span=node.span)
    if kind == "PARTLY":
        if len(args) not in (1, 2):
            raise LamaModelError("expected (PARTLY (FITS-IN peg hole) [fraction])", node.span)
        inner = read_relation(args[0], unit)
        if inner.kind != "FITS-IN":
            raise LamaModelError(f"expected PARTLY to modify FITS-IN (thesis III.5), found {inner.kind}", args[0].span)
        value = None
        if len(args) == 2:
            value = checked(args[1], FRACTION, unit, "the fraction of PARTLY")
        return Relation(kind, (inner,), value=value, span=node.span)
    if kind == "ALMOST":
        if len(args) != 2:
            raise LamaModelError("expected (ALMOST relation tolerance)", node.span)
        inner = read_relation(args[0], unit)
        allowed = ("ALIGNED+", "ALIGNED-", "FACING+", "FACING-", "OVERLAPS", "AGAINST", "CONTACT")
        if inner.kind not in allowed:
            raise LamaModelError(f"expected ALMOST to modify one of {', '.join(allowed)} (thesis III.5), found {inner.kind}", args[0].span)
        angular = inner.kind in ("ALIGNED+", "ALIGNED-", "FACING+", "FACING-")
        value = checked(args[1], ANGLE_TOLERANCE if angular else LENGTH_TOLERANCE, unit, "the tolerance of ALMOST")
        return Relation(kind, (inner,), value=value, span=node.span)
    if kind in MOTION_RELATIONS:
        # (FREE-TO-MOVE object axis [amount]): the axis is X, Y or Z (the
        # table's, through the object's frame), UP or DOWN, or a feature whose
        # orientation vector it is (a face's normal, a cylinder's or hole's axis).
        shape = f"expected ({kind} object X|Y|Z|UP|DOWN|[feature] [amount])"
        if len(args) not in (2, 3):
            raise LamaModelError(shape, node.span)
        rng = COORDINATE if kind == "FREE-TO-MOVE" else ANGLE
        value = checked(args[2], rng, unit, f"the amount of {kind}") if len(args) == 3 else None
        moved = read_ref(args[0])
        if not isinstance(moved, Ref):
            raise LamaModelError(f"{shape}: the object moved, found {to_text(args[0])}", args[0].span)
        if isinstance(args[1], Symbol) and args[1].name in ("X", "Y", "Z"):
            return Relation(kind, (moved,), value=value, axis=args[1].name, span=node.span)
        if isinstance(args[1], Symbol) and args[1].name not in ("UP", "DOWN"):
            raise LamaModelError(f"{shape}: the axis, found {args[1].name}", args[1].span)
        return Relation(kind, (moved, read_ref(args[1])), value=value, span=node.span)
    want = _ARITY[kind]
    if len(args) != want:
        raise LamaModelError(f"expected {want} arguments to {kind}, found {len(args)}", node.span)
    return Relation(kind, tuple(read_ref(a) for a in args), span=node.span)


