"""From ``.lama`` forms to the model: objects, links, parts (LANGUAGE.md 1-3).

:func:`load` reads a file and everything it INCLUDEs and returns a
:class:`Model`, or raises a :class:`lama.errors.LamaUserError` that points at the
offending text.  Nothing is half-loaded: the model is built in a private
:class:`_Builder` and only a finished, checked model is returned.

Forms are read in order; a name must be defined before it is used (an OBJECT
before the LINK that names it, a PART before the PART or ALIAS that names it),
as in the thesis's own listings.  Every OBJECT must end up in a PART.

The forms of later layers (the work cell, the assembly, strategies) are added to
:data:`FORMS` by those layers' readers.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Mapping

from lama.errors import LamaModelError, LamaUserError, SourceSpan
from lama.geometry.frame import Frame
from lama.geometry.links import LinkRelation, solve_link
from lama.geometry.parts import MATERIAL_DENSITY, DEFAULT_DENSITY, Part, PartObject, Resolved, resolve
from lama.geometry.primitives import Cuboid, Cylinder, Primitive
from lama.constraints.cellspec import CellSpec
from lama.spatial.world import Manipulator, Table
from lama.read.sexpr import FeaturePath, Node, Number, SList, String, Symbol, parse, to_text
from lama.read.values import positive_scalar, vector
from lama.units import FILE_UNITS, Dimension

PRIMITIVE_TYPES = ("RECT", "CYL", "RECT-HOLE", "CYL-HOLE")
_TYPE_PROPERTIES = {
    "RECT": ({"X", "Y", "Z"}, set()),
    "RECT-HOLE": ({"X", "Y", "Z"}, set()),
    "CYL": ({"RADIUS", "LENGTH"}, {"SIDES"}),
    "CYL-HOLE": ({"RADIUS", "LENGTH"}, {"SIDES"}),
}
SYMBOLIC_LINKS = ("AGAINST", "ALIGNED", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED", "FACING", "FACING+", "FACING-")


@dataclass(frozen=True)
class ObjectDef:
    """A primitive object as defined by an OBJECT form."""

    name: str
    primitive: Primitive
    span: SourceSpan | None


@dataclass(frozen=True)
class LinkDef:
    """``child``'s frame in ``parent``'s frame, from a LINK or solved symbolic links."""

    child: str
    parent: str
    frame: Frame
    span: SourceSpan | None
    symbolic: bool = False


@dataclass(frozen=True)
class Model:
    """Everything read from a ``.lama`` file and its includes.

    ``parts`` holds every part by name, nested ones included; ``top_parts`` the
    names of the parts that are members of no other part, in definition order.
    ``unit`` is the main file's length unit, in which reports are printed.
    """

    parts: Mapping[str, Part]
    top_parts: tuple[str, ...]
    objects: Mapping[str, ObjectDef]
    links: Mapping[str, LinkDef]
    unit: str
    files: tuple[str, ...]
    part_spans: Mapping[str, SourceSpan | None] = field(default_factory=dict)
    cell: CellSpec | None = None

    def part(self, name: str) -> Part:
        try:
            return self.parts[name.upper()]
        except KeyError:
            raise LamaModelError(
                f"expected the name of a part, found {name}; parts: {', '.join(self.parts) or 'none'}"
            ) from None

    def resolve(self, path: FeaturePath | tuple[str, ...] | str) -> Resolved:
        """What a feature path names; errors list the names available."""
        span = path.span if isinstance(path, FeaturePath) else None
        if isinstance(path, FeaturePath):
            names = path.names
        elif isinstance(path, str):
            nodes = parse(path, "<path>")
            if len(nodes) != 1 or not isinstance(nodes[0], FeaturePath):
                raise LamaModelError(f"expected a feature path [PART MEMBER FEATURE], found {path}")
            names = nodes[0].names
        else:
            names = tuple(n.upper() for n in path)
        if names[0] not in self.parts:
            raise LamaModelError(
                f"expected a part at the start of the feature path, found {names[0]}; "
                f"parts: {', '.join(self.parts) or 'none'}",
                span,
            )
        try:
            return resolve(self.parts[names[0]], tuple(names[1:]))
        except LamaUserError as e:
            raise e.located(span) from None


#: A form handler: (builder, the form) -> None.  Later layers add their forms.
FormHandler = Callable[["_Builder", SList], None]
FORMS: dict[str, FormHandler] = {}


def form(name: str):
    def register(fn: FormHandler) -> FormHandler:
        FORMS[name] = fn
        return fn

    return register


def _err(message: str, node: Node | None) -> LamaModelError:
    return LamaModelError(message, getattr(node, "span", None))


def _symbol(node: Node | None, what: str, parent: Node) -> str:
    if not isinstance(node, Symbol):
        found = "nothing" if node is None else to_text(node)
        raise _err(f"expected {what}, found {found}", node if node is not None else parent)
    return node.name


class _Builder:
    """Mutable state of one load; only :meth:`finish` makes the Model."""

    def __init__(self) -> None:
        self.objects: dict[str, ObjectDef] = {}
        self.links: dict[str, LinkDef] = {}
        self.symbolic: dict[str, list[tuple[str, SList, str, str, str]]] = {}
        self.parts: dict[str, Part] = {}
        self.part_spans: dict[str, SourceSpan | None] = {}
        self.member_of: dict[str, str] = {}  # object or part -> the part that has it
        self.used_at: dict[str, SourceSpan | None] = {}  # part -> where it became a member
        self.files: list[str] = []
        self.reading: list[str] = []
        self.unit = "INCH"
        self.main_unit: str | None = None
        self.cell: dict = {}  # the work cell's forms (lama.read.cell)
        self.cell_seen: dict[str, SourceSpan | None] = {}

    def check_new_name(self, name: str, node: Node) -> None:
        """Raise unless ``name`` is not yet an object, part or obstacle."""
        earlier = None
        if name in self.objects:
            earlier = self.objects[name].span
        elif name in self.parts:
            earlier = self.part_spans.get(name)
        elif any(o.name == name for o in self.cell.get("obstacles", [])) or name in ("TABLE", "VISE", "HAND"):
            earlier = "the cell" if name in ("TABLE", "VISE", "HAND") else "an OBSTACLE"
        else:
            return
        raise _err(f"expected a new name, found {name}, already defined at {earlier}", node)

    # --- files ------------------------------------------------------------------
    def read_file(self, path: Path, span: SourceSpan | None) -> None:
        key = os.path.realpath(path)
        if key in self.reading:
            chain = " -> ".join(os.path.basename(p) for p in self.reading[self.reading.index(key):] + [key])
            raise LamaModelError(f"expected no INCLUDE cycle, found {chain}", span)
        if key in self.files:
            return
        try:
            text = Path(path).read_text(encoding="utf-8")
        except FileNotFoundError:
            raise LamaModelError(f"expected a readable file, found no file {path}", span) from None
        except (OSError, UnicodeDecodeError) as e:
            raise LamaModelError(f"expected a readable UTF-8 text file, found {path}: {e}", span) from None
        self.reading.append(key)
        self.read_forms(parse(text, str(path)), Path(path))
        self.reading.pop()
        self.files.append(key)

    def read_forms(self, nodes: tuple[Node, ...], here: Path) -> None:
        """Handle a file's forms in order; ``here`` is the file (for INCLUDE)."""
        outer_unit = self.unit
        self.unit = "INCH"
        saw_form = False
        for node in nodes:
            if not isinstance(node, SList) or node.head is None:
                raise _err(f"expected a form (NAME ...), found {to_text(node)}", node)
            if node.head == "UNITS":
                if saw_form:
                    raise _err("expected (UNITS ...) at the top of the file, before every other form", node)
                self._units(node)
                saw_form = True
                continue
            saw_form = True
            if node.head == "INCLUDE":
                self._include(node, here)
                continue
            handler = FORMS.get(node.head)
            if handler is None:
                known = ", ".join(sorted(list(FORMS) + ["INCLUDE", "UNITS"]))
                raise _err(f"expected one of the forms {known}; found ({node.head} ...)", node.items[0])
            handler(self, node)
        if len(self.reading) == 1:
            self.main_unit = self.unit
        self.unit = outer_unit

    def _units(self, node: SList) -> None:
        if len(node.items) != 2 or not isinstance(node.items[1], Symbol) or node.items[1].name not in FILE_UNITS:
            found = to_text(node.items[1]) if len(node.items) > 1 else "nothing"
            raise _err(f"expected (UNITS {'|'.join(FILE_UNITS)}), found {found}", node.items[1] if len(node.items) > 1 else node)
        self.unit = node.items[1].name

    def _include(self, node: SList, here: Path) -> None:
        if len(node.items) != 2 or not isinstance(node.items[1], String):
            raise _err('expected (INCLUDE "file.lama")', node)
        target = here.parent / node.items[1].value
        self.read_file(target, node.items[1].span)

    # --- helpers ----------------------------------------------------------------
    def object_name(self, node: Node | None, parent: Node, role: str) -> str:
        name = _symbol(node, f"the name of an object ({role})", parent)
        if name not in self.objects:
            if name in self.parts:
                raise _err(f"expected an object, found the part {name}; LINK its objects (its root is {self.parts[name].root})", node)
            known = ", ".join(self.objects) or "none defined yet"
            raise _err(f"expected a defined object, found {name}; objects: {known}", node)
        return name

    def root_of(self, name: str) -> tuple[str, Frame]:
        """The root of ``name``'s link tree and ``name``'s frame in it."""
        frame = Frame.identity()
        seen = set()
        while name in self.links or name in self.symbolic:
            if name in self.symbolic:
                self.solve_symbolic(name)
            link = self.links[name]
            frame = link.frame @ frame
            if name in seen:  # defensive: LINK rejects cycles
                raise LamaModelError(f"the links through {name} form a cycle")
            seen.add(name)
            name = link.parent
        return name, frame

    def solve_symbolic(self, name: str, _stack: tuple[str, ...] = ()) -> None:
        if name not in self.symbolic:
            return
        if name in _stack:
            raise LamaModelError(f"the symbolic links of {' -> '.join(_stack + (name,))} depend on each other in a cycle")
        entries = self.symbolic[name]
        prim = self.objects[name].primitive
        relations = []
        root = None
        first_base_frame = None
        for kind, node, mine_feat, base, base_feat in entries:
            for dep in (base,):
                if dep in self.symbolic:
                    self.solve_symbolic(dep, _stack + (name,))
            base_root, base_frame = self.root_of(base)
            if base_root == name:
                raise _err(f"expected {base} not to hang from {name}: the relation would link {name} to itself", node)
            if root is None:
                root, first_base_frame = base_root, base_frame
            elif base_root != root:
                raise _err(
                    f"expected the relations of {name} to refer to objects linked together; "
                    f"{base} is not linked to {entries[0][3]}",
                    node,
                )
            mine = prim.feature(mine_feat)
            theirs = self.objects[base].primitive.feature(base_feat).transformed(base_frame)
            relations.append(LinkRelation(kind, mine, theirs, base, to_text(node)))
        axisymmetric = isinstance(prim, Cylinder) and all(
            _coaxial(link, self.objects[child].primitive)
            for child, link in self.links.items()
            if link.parent == name
        )
        span = entries[0][1].span
        try:
            frame_in_root = solve_link(relations, name, axisymmetric, first_base_frame)
        except LamaUserError as e:
            raise e.located(span) from None
        base0 = entries[0][3]
        _, base0_frame = self.root_of(base0)
        del self.symbolic[name]
        self.links[name] = LinkDef(name, base0, base0_frame.inverse() @ frame_in_root, span, symbolic=True)

    # --- finish -----------------------------------------------------------------
    def finish(self) -> Model:
        for name in list(self.symbolic):
            self.solve_symbolic(name)
        loose = [o for o in self.objects.values() if o.name not in self.member_of]
        if loose:
            names = ", ".join(o.name for o in loose)
            raise LamaModelError(
                f"expected every object to be a member of a PART, found {names} in none", loose[0].span
            )
        top = tuple(name for name in self.parts if name not in self.member_of)
        for name in top:
            root = self.parts[name].root
            if root in self.links:
                link = self.links[root]
                raise LamaModelError(
                    f"expected the PART {name}, whose root {root} is LINKed to {link.parent}, "
                    f"to be a member of a PART that also has {link.parent}",
                    link.span,
                )
        cell = None
        if self.cell_seen or self.cell:
            cell = CellSpec(
                manipulator=self.cell.get("manipulator", Manipulator()),
                table=self.cell.get("table", Table()),
                vise=self.cell.get("vise"),
                obstacles=tuple(self.cell.get("obstacles", [])),
                places=tuple(self.cell.get("places", [])),
                unit=self.main_unit or "INCH",
            )
        return Model(
            parts=MappingProxyType(dict(self.parts)),
            top_parts=top,
            objects=MappingProxyType(dict(self.objects)),
            links=MappingProxyType(dict(self.links)),
            unit=self.main_unit or "INCH",
            files=tuple(self.files),
            part_spans=MappingProxyType(dict(self.part_spans)),
            cell=cell,
        )


def _coaxial(link: LinkDef, prim: Primitive) -> bool:
    """A child linked on the cylinder's axis, itself a cylinder about that axis."""
    r = link.frame.rotation
    t = link.frame.translation
    return isinstance(prim, Cylinder) and abs(abs(r[2, 2]) - 1.0) < 1e-9 and abs(t[0]) < 1e-12 and abs(t[1]) < 1e-12


def _properties(node: SList, start: int) -> dict[str, SList]:
    props: dict[str, SList] = {}
    for item in node.items[start:]:
        if not isinstance(item, SList) or item.head is None or len(item.items) < 2:
            raise _err(f"expected a property (NAME value), found {to_text(item)}", item)
        if item.head in props:
            raise _err(f"expected one ({item.head} ...), found a second", item)
        props[item.head] = item
    return props


@form("OBJECT")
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
        return positive_scalar(props[key].items[1], Dimension.LENGTH, b.unit, key)

    negative = tname.endswith("-HOLE")
    if tname.startswith("RECT"):
        prim: Primitive = Cuboid(length("X"), length("Y"), length("Z"), negative)
    else:
        sides = 8
        if "SIDES" in props:
            s = props["SIDES"].items[1]
            if not isinstance(s, Number) or not isinstance(s.value, int) or s.value < 3:
                raise _err(f"expected SIDES to be an integer of at least 3, found {to_text(s)}", s)
            sides = s.value
        prim = Cylinder(length("RADIUS"), length("LENGTH"), sides, negative)
    b.objects[name] = ObjectDef(name, prim, node.span)


@form("LINK")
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
    offset = vector(props["OFFSET"].items[1:], Dimension.LENGTH, b.unit, props["OFFSET"]) if "OFFSET" in props else (0.0, 0.0, 0.0)
    angles = vector(props["ANGLES"].items[1:], Dimension.ANGLE, b.unit, props["ANGLES"]) if "ANGLES" in props else (0.0, 0.0, 0.0)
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


for _name in SYMBOLIC_LINKS:
    FORMS[_name] = _symbolic


@form("PART")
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
                density = positive_scalar(item.items[1], Dimension.NUMBER, b.unit, "DENSITY (kg/m^3)")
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
        if o not in frames:
            link = b.links[o]
            frames[o] = frame_of(link.parent) @ link.frame
        return frames[o]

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


@form("ALIAS")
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


def load(path: str | os.PathLike) -> Model:
    """Read ``path`` and its includes into a :class:`Model`.

    Raises a :class:`lama.errors.LamaUserError` with the file, line and column of
    the first problem; no partial model escapes.
    """
    b = _Builder()
    b.read_file(Path(path), None)
    return b.finish()


def loads(text: str, file: str = "<string>") -> Model:
    """Read a model from text; INCLUDEs resolve relative to ``file``'s folder."""
    b = _Builder()
    nodes = parse(text, file)
    b.reading.append(f"<text:{file}>")
    b.read_forms(nodes, Path(file))
    b.reading.pop()
    return b.finish()
