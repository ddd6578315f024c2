"""From ``.lama`` forms to the model: objects, links, parts (LANGUAGE.md 1-3).

:func:`load` reads a file and everything it INCLUDEs and returns a
:class:`Model`, or raises a :class:`lama.errors.LamaUserError` that points at the
offending text.  Nothing is half-loaded: the model is built in a private
:class:`_Builder` and only a finished, checked model is returned.

Forms are read in order; a name must be defined before it is used (an OBJECT
before the LINK that names it, a PART before the PART or ALIAS that names it),
as in the thesis's own listings.  Every OBJECT must end up in a PART.

:data:`FORMS` is the table of every form a file may hold and the function that
reads it: this module's part forms (OBJECT, LINK, the symbolic links, PART,
ALIAS) and the cell's (:mod:`lama.read.cell`).  A form not in it is an error.
Every number is checked against its legal range (:mod:`lama.read.limits`).
"""

from __future__ import annotations

import os
from pathlib import Path
from types import MappingProxyType
from typing import Mapping

from lama.errors import LamaUserError
from lama.geometry.frame import Frame
from lama.geometry.parts import MATERIAL_DENSITY, DEFAULT_DENSITY, Part, PartObject, resolve
from lama.geometry.primitives import Cuboid, Cylinder, Primitive
from lama.read import cell, plan, strategy
from lama.read.builder import FormHandler, LinkDef, Model, ObjectDef, _Builder, _err, _symbol
from lama.read.limits import ANGLE, COORDINATE, DENSITY, SIZE
from lama.read.sexpr import FeaturePath, Node, SList, parse, to_text
from lama.read.values import checked, checked_vector, read_sides

__all__ = ["FORMS", "LinkDef", "Model", "ObjectDef", "load", "load_plan", "loads"]

PRIMITIVE_TYPES = ("RECT", "CYL", "RECT-HOLE", "CYL-HOLE")
_TYPE_PROPERTIES = {
    "RECT": ({"X", "Y", "Z"}, set()),
    "RECT-HOLE": ({"X", "Y", "Z"}, set()),
    "CYL": ({"RADIUS", "LENGTH"}, {"SIDES"}),
    "CYL-HOLE": ({"RADIUS", "LENGTH"}, {"SIDES"}),
}
SYMBOLIC_LINKS = ("AGAINST", "ALIGNED", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED", "FACING", "FACING+", "FACING-")


def _properties(node: SList, start: int) -> dict[str, SList]:
    props: dict[str, SList] = {}
    for item in node.items[start:]:
        if not isinstance(item, SList) or item.head is None or len(item.items) < 2:
            raise _err(f"expected a property (NAME value), found {to_text(item)}", item)
        if item.head in props:
            raise _err(f"expected one ({item.head} ...), found a second", item)
        props[item.head] = item
    return props


def _object(b: _Builder, node: SList) -> None:
    props = _properties(node, 1)
    if "TYPE" not in props:
        raise _err("expected (TYPE RECT|CYL|RECT-HOLE|CYL-HOLE) in the OBJECT", node)
    if "NAME" not in props:
        raise _err("expected (NAME name) in the OBJECT", node)
    type_node = props["TYPE"].items[1]
    tname = _symbol(type_node, "a primitive type", props["TYPE"])
    if tname not in PRIMITIVE_TYPES or len(props["TYPE"].items) != 2:
        raise _err(f"expected a TYPE of {', '.join(PRIMITIVE_TYPES)}, found {to_text(type_node)}", type_node)
    name = _symbol(props["NAME"].items[1], "an object name", props["NAME"])
    if len(props["NAME"].items) != 2:
        raise _err("expected (NAME name)", props["NAME"])
    b.check_new_name(name, props["NAME"].items[1])
    required, optional = _TYPE_PROPERTIES[tname]
    allowed = required | optional | {"TYPE", "NAME"}
    for key, p in props.items():
        if key not in allowed:
            raise _err(f"expected a property of a {tname} ({', '.join(sorted(allowed))}), found {key}", p.items[0])
    for key in sorted(required):
        if key not in props:
            raise _err(f"expected ({key} ...) in the {tname} OBJECT {name}", node)
    for key, p in props.items():
        if key not in ("TYPE", "NAME") and len(p.items) != 2:
            raise _err(f"expected ({key} number), found {to_text(p)}", p)

    def length(key: str) -> float:
        return checked(props[key].items[1], SIZE, b.unit, key)

    negative = tname.endswith("-HOLE")
    if tname.startswith("RECT"):
        prim: Primitive = Cuboid(length("X"), length("Y"), length("Z"), negative)
    else:
        sides = read_sides(props["SIDES"].items[1]) if "SIDES" in props else 8
        prim = Cylinder(length("RADIUS"), length("LENGTH"), sides, negative)
    b.objects[name] = ObjectDef(name, prim, node.span)


def _link(b: _Builder, node: SList) -> None:
    items = node.items
    if len(items) < 3:
        raise _err("expected (LINK CHILD PARENT [(OFFSET dx dy dz)] [(ANGLES ax ay az)])", node)
    child = b.object_name(items[1], node, "the object linked")
    parent = b.object_name(items[2], node, "the object it is linked to")
    if child == parent:
        raise _err(f"expected two different objects, found {child} linked to itself", items[2])
    props = _properties(node, 3)
    for key, p in props.items():
        if key not in ("OFFSET", "ANGLES"):
            raise _err(f"expected (OFFSET ...) or (ANGLES ...), found ({key} ...)", p.items[0])
    offset = checked_vector(props["OFFSET"].items[1:], COORDINATE, b.unit, props["OFFSET"], what="OFFSET") if "OFFSET" in props else (0.0, 0.0, 0.0)
    angles = checked_vector(props["ANGLES"].items[1:], ANGLE, b.unit, props["ANGLES"], what="ANGLES") if "ANGLES" in props else (0.0, 0.0, 0.0)
    _check_new_link(b, child, parent, node)
    b.links[child] = LinkDef(child, parent, Frame.from_offset_angles(offset, angles), node.span)


def _check_new_link(b: _Builder, child: str, parent: str, node: SList) -> None:
    if child in b.links or child in b.symbolic:
        earlier = b.links[child].span if child in b.links else b.symbolic[child][0][1].span
        raise _err(f"expected {child} to be linked once, found a second link (the first is at {earlier})", node.items[1])
    if child in b.member_of:
        owner = b.member_of[child]
        # A part's root may be LINKed later: that places the part in an enclosing one.
        if owner not in b.parts or b.parts[owner].root != child or owner in b.member_of:
            raise _err(f"expected {child} to be linked before it became a member of the part {owner}", node.items[1])
    # A cycle: the parent already hangs from the child.
    name = parent
    while True:
        if name == child:
            raise _err(f"expected no cycle of links, found {parent} already linked (through others) to {child}", node.items[2])
        if name in b.links:
            name = b.links[name].parent
        elif name in b.symbolic:
            name = b.symbolic[name][0][3]
        else:
            break


def _feature_ref(b: _Builder, node: Node, parent: SList) -> tuple[str, str]:
    """``(OBJECT FEATURE)`` or ``[OBJECT FEATURE]``: a feature of a defined object."""
    if isinstance(node, (SList, FeaturePath)) and len(node.items) == 2:
        obj = b.object_name(node.items[0], node, "the object whose feature it is")
        feat = _symbol(node.items[1], "a feature name", node)
        prim = b.objects[obj].primitive
        if prim.feature(feat) is None or feat == "CENTER":
            names = ", ".join(n for n in prim.feature_names() if n != "CENTER")
            raise _err(f"expected a feature of the {prim.type_name} {obj} ({names}), found {feat}", node.items[1])
        return obj, feat
    raise _err(f"expected (OBJECT FEATURE), such as (BAR TOP), found {to_text(node)}", node)


def _symbolic(b: _Builder, node: SList) -> None:
    if len(node.items) != 3:
        raise _err(f"expected ({node.head} (OBJECT FEATURE) (OBJECT FEATURE))", node)
    child, mine = _feature_ref(b, node.items[1], node)
    base, theirs = _feature_ref(b, node.items[2], node)
    if child == base:
        raise _err(f"expected two different objects, found {child} related to itself", node.items[2])
    if child in b.links:
        raise _err(f"expected {child} to be linked once, found a relation after its LINK at {b.links[child].span}", node.items[1])
    if child in b.member_of:
        raise _err(f"expected {child} to be related before it became a member of the part {b.member_of[child]}", node.items[1])
    if child not in b.symbolic:
        _check_new_link(b, child, base, node)
    b.symbolic.setdefault(child, []).append((node.head, node, mine, base, theirs))


def _part(b: _Builder, node: SList) -> None:
    items = node.items
    name = _symbol(items[1] if len(items) > 1 else None, "a part name", node)
    b.check_new_name(name, items[1])
    members: list[str] = []
    density = DEFAULT_DENSITY
    material = None
    for item in items[2:]:
        if isinstance(item, SList) and item.head in ("DENSITY", "MATERIAL"):
            if len(item.items) != 2:
                raise _err(f"expected ({item.head} value)", item)
            if item.head == "DENSITY":
                density = checked(item.items[1], DENSITY, b.unit, "DENSITY")
            else:
                mat = _symbol(item.items[1], "a material", item)
                if mat not in MATERIAL_DENSITY:
                    raise _err(f"expected a MATERIAL of {', '.join(MATERIAL_DENSITY)}, found {mat}", item.items[1])
                material, density = mat, MATERIAL_DENSITY[mat]
            continue
        m = _symbol(item, "a member (an object or an earlier part)", node)
        if m not in b.objects and m not in b.parts:
            raise _err(f"expected a defined object or part as a member, found {m}; objects: {', '.join(b.objects) or 'none'}", item)
        if m in b.member_of:
            raise _err(f"expected {m} to be a member of one part, found it already in {b.member_of[m]}", item)
        if m in members:
            raise _err(f"expected each member once, found {m} twice", item)
        members.append(m)
    if not members:
        raise _err(f"expected at least one member in the PART {name}", node)
    # Every object of the part, with the nested parts expanded.
    obj_names: list[str] = []
    subparts: dict[str, Part] = {}
    for m in members:
        if m in b.parts:
            subparts[m] = b.parts[m]
            obj_names.extend(b.parts[m].object_names())
        else:
            obj_names.append(m)
    for o in obj_names:
        if o in b.symbolic:
            b.solve_symbolic(o)
    inside = set(obj_names)
    # The root has no LINK parent inside the part; its LINK to an object
    # outside, if any, is where the part will sit in an enclosing part.
    roots = [o for o in obj_names if o not in b.links or b.links[o].parent not in inside]
    if len(roots) != 1:
        outside = [o for o in roots if o in b.links]
        hint = (
            f"; {', '.join(f'{o} is linked to {b.links[o].parent}, outside {name}' for o in outside)}"
            if outside else "; LINK the others to it"
        )
        raise _err(
            f"expected exactly one member of {name} without a LINK parent inside it (its root), "
            f"found {len(roots)}: {', '.join(roots)}{hint}",
            node,
        )
    root = roots[0]
    frames: dict[str, Frame] = {root: Frame.identity()}

    def frame_of(o: str) -> Frame:
        chain = []  # o and its LINK parents up to one whose frame is known
        while o not in frames:
            chain.append(o)
            o = b.links[o].parent
        for name in reversed(chain):
            frames[name] = frames[b.links[name].parent] @ b.links[name].frame
        return frames[chain[0]] if chain else frames[o]

    objects = tuple(
        PartObject(o, b.objects[o].primitive, frame_of(o), None if o == root else b.links[o].parent,
                   Frame.identity() if o == root else b.links[o].frame)
        for o in obj_names
    )
    b.parts[name] = Part(name, objects, root, tuple(members), subparts, {}, density, material)
    b.part_spans[name] = node.span
    for m in members:
        b.member_of[m] = name
        b.used_at[m] = node.span
    for o in obj_names:
        b.member_of.setdefault(o, name)


def _alias(b: _Builder, node: SList) -> None:
    items = node.items
    if len(items) < 4:
        raise _err("expected (ALIAS PART NEW-NAME member-or-feature...)", node)
    part_name = _symbol(items[1], "a part name", node)
    if part_name not in b.parts:
        raise _err(f"expected a defined part, found {part_name}; parts: {', '.join(b.parts) or 'none'}", items[1])
    if part_name in b.member_of:
        raise _err(
            f"expected ALIAS of {part_name} before {part_name} became a member of {b.member_of[part_name]} "
            f"at {b.used_at[part_name]}",
            items[1],
        )
    alias = _symbol(items[2], "the new name", node)
    part = b.parts[part_name]
    if alias in part.aliases or alias in part.object_names() or alias in part.all_subparts():
        raise _err(f"expected a new name in {part_name}, found {alias}, which it already has", items[2])
    if len(items) == 4 and isinstance(items[3], FeaturePath):
        path = items[3].names
        if path[0] != part_name:
            raise _err(f"expected a path inside {part_name}, found one into {path[0]}", items[3])
        target = tuple(path[1:])
    else:
        target = tuple(_symbol(i, "a member or feature name", node) for i in items[3:])
    try:
        resolve(part, target)
    except LamaUserError as e:
        raise e.located(items[3].span) from None
    b.parts[part_name] = part.with_alias(alias, target)


#: Every form of a ``.lama`` file and the function that reads it (INCLUDE and
#: UNITS are the builder's own): the parts (LANGUAGE.md 3), the cell (4-5),
#: plans and decisions (6; :mod:`lama.read.plan`) and strategies (7;
#: :mod:`lama.read.strategy`).
FORMS: Mapping[str, FormHandler] = MappingProxyType({
    "OBJECT": _object,
    "LINK": _link,
    **{name: _symbolic for name in SYMBOLIC_LINKS},
    "PART": _part,
    "ALIAS": _alias,
    "MANIPULATOR": cell.read_manipulator,
    "TABLE": cell.read_table,
    "VISE": cell.read_vise,
    "OBSTACLE": cell.read_obstacle,
    "PLACE": cell.read_place,
    "STRATEGY": strategy.read_strategy_form,
    "ASSEMBLY": plan.read_assembly,
    "DECIDE": plan.read_decide,
})


def load(path: str | os.PathLike) -> Model:
    """Read ``path`` and its includes into a :class:`Model`.

    Raises a :class:`lama.errors.LamaUserError` with the file, line and column of
    the first problem; no partial model escapes.
    """
    b = _Builder(FORMS)
    b.read_file(Path(path), None)
    return b.finish()


def loads(text: str, file: str = "<string>") -> Model:
    """Read a model from text; INCLUDEs resolve relative to ``file``'s folder."""
    b = _Builder(FORMS)
    nodes = parse(text, file)
    b.reading.append(f"<text:{file}>")
    b.read_forms(nodes, Path(file))
    b.reading.pop()
    return b.finish()


def load_plan(path: str | os.PathLike, name: str | None = None):
    """``(plan, model)``: the ASSEMBLY ``name`` (or the only one) of the file at
    ``path`` and everything it INCLUDEs (its cell, its strategies), read
    (:func:`lama.read.plan.plan_of`)."""
    model = load(path)
    return plan.plan_of(model, name), model
