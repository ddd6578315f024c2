"""The state of one load of a ``.lama`` file, and the model it makes (LANGUAGE.md 1-5).

:class:`_Builder` holds what the forms read so far define (objects, links,
parts, the cell's forms); it reads files (their INCLUDEs too) and hands each
form to its handler in the table of forms it was made with
(:data:`lama.read.model.FORMS`: the part forms of :mod:`lama.read.model` and
the cell forms of :mod:`lama.read.cell`).  Only :meth:`_Builder.finish` makes
the :class:`Model`: nothing is half-loaded.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Mapping

from lama.errors import LamaModelError, LamaUserError, SourceSpan
from lama.geometry.decompose import decompose
from lama.geometry.frame import Frame
from lama.geometry.links import LinkRelation, solve_link
from lama.geometry.parts import Part, Resolved, resolve
from lama.geometry.primitives import Cylinder, Primitive
from lama.constraints.cellspec import CellSpec
from lama.strategy.plan import Decision, Plan
from lama.strategy.tree import Strategy
from lama.spatial.world import Manipulator, Table, World
from lama.tolerances import LENGTH_EPS
from lama.read.limits import MAX_INCLUDE_DEPTH
from lama.read.sexpr import FeaturePath, Node, SList, String, Symbol, parse, to_text
from lama.read.source import read_source
from lama.units import FILE_UNITS, LENGTH_UNITS, UNIT_ABBREVIATION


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
    #: The STRATEGY forms read (not the shipped library's), by name, in order
    #: (lama.read.strategy); the ASSEMBLY plans (lama.read.plan); the DECIDE forms.
    strategies: Mapping[str, Strategy] = field(default_factory=dict)
    assemblies: Mapping[str, Plan] = field(default_factory=dict)
    decisions: tuple[Decision, ...] = ()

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


#: A form handler: (builder, the form) -> None.
FormHandler = Callable[["_Builder", SList], None]


def _err(message: str, node: Node | None) -> LamaModelError:
    return LamaModelError(message, getattr(node, "span", None))


def _symbol(node: Node | None, what: str, parent: Node) -> str:
    if not isinstance(node, Symbol):
        found = "nothing" if node is None else to_text(node)
        raise _err(f"expected {what}, found {found}", node if node is not None else parent)
    return node.name


class _Builder:
    """Mutable state of one load; only :meth:`finish` makes the Model.

    ``forms`` maps each form's name to its handler (INCLUDE and UNITS are the
    builder's own).
    """

    def __init__(self, forms: Mapping[str, FormHandler]) -> None:
        self.forms = forms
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
        # Plans and strategies (lama.read.plan, lama.read.strategy).
        self.strategies: dict[str, Strategy] = {}
        self.assemblies: dict[str, Plan] = {}
        self.decisions: list[Decision] = []
        #: Checks a form's handler leaves for :meth:`finish`, run first, in order
        #: (each strategy's expansion once every strategy is read).
        self.finishers: list[Callable[["_Builder"], None]] = []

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
        if len(self.reading) >= MAX_INCLUDE_DEPTH:
            raise LamaModelError(f"expected INCLUDEs nested at most {MAX_INCLUDE_DEPTH} deep, found one deeper", span)
        text = read_source(path, LamaModelError, span)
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
            handler = self.forms.get(node.head)
            if handler is None:
                known = ", ".join(sorted(list(self.forms) + ["INCLUDE", "UNITS"]))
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
                raise LamaModelError(f"expected LINKs without a cycle, found one through {name}", link.span)
            seen.add(name)
            name = link.parent
        return name, frame

    def solve_symbolic(self, name: str, _stack: tuple[str, ...] = ()) -> None:
        if name not in self.symbolic:
            return
        if name in _stack:
            raise LamaModelError(
                f"expected symbolic links that do not depend on each other in a cycle, found "
                f"{' -> '.join(_stack + (name,))}",
                self.symbolic[name][0][1].span,
            )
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
        for check in self.finishers:
            check(self)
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
            # Everything that handles a part (FINDSPACE, collisions, grasping,
            # physics) works on its convex pieces: a part of none is no solid.
            if not decompose(self.parts[name]).pieces:
                raise LamaModelError(
                    f"expected the PART {name} to have material once its holes are cut, found none",
                    self.part_spans.get(name),
                )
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
            self._check_start()
            cell = CellSpec(
                manipulator=self.cell.get("manipulator", Manipulator()),
                table=self.cell.get("table", Table()),
                vise=self.cell.get("vise"),
                obstacles=tuple(self.cell.get("obstacles", [])),
                places=tuple(self.cell.get("places", [])),
                unit=self.main_unit or "INCH",
                span=self.cell.get("manipulator_span"),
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
            strategies=MappingProxyType(dict(self.strategies)),
            assemblies=MappingProxyType(dict(self.assemblies)),
            decisions=tuple(self.decisions),
        )

    def _check_start(self) -> None:
        """Each axis the MANIPULATOR's START sets lies in its range: X Y Z in the
        reach (:meth:`lama.spatial.world.World.reach_box`), R within a half
        turn either way, VRY a quarter, G from closed to the MAX-OPENING, VG to
        the VISE's (the ranges every backend gives its axes)."""
        m = self.cell.get("manipulator")
        spans = self.cell.get("start_spans", {})
        if m is None or not m.start:
            return
        vise = self.cell.get("vise")
        lo, hi = World(m, self.cell.get("table", Table()), vise, {}, {}).reach_box()
        ranges = {"X": (lo[0], hi[0], "the REACH"), "Y": (lo[1], hi[1], "the REACH"), "Z": (lo[2], hi[2], "the REACH"),
                  "R": (-math.pi, math.pi, "a half turn either way"),
                  "VRY": (-math.pi / 2.0, math.pi / 2.0, "a quarter turn either way"),
                  "G": (0.0, m.max_opening, "the MAX-OPENING"),
                  "VG": (0.0, vise.max_opening if vise is not None else 0.0, "the VISE's MAX-OPENING")}
        unit = self.main_unit or "INCH"
        for axis, value in m.start:
            low, high, what = ranges[axis]
            if low - LENGTH_EPS <= value <= high + LENGTH_EPS:
                continue
            k = 1.0 / LENGTH_UNITS[unit] if axis in ("X", "Y", "Z", "G", "VG") else 1.0
            u = UNIT_ABBREVIATION[unit] if k != 1.0 else "rad"
            raise LamaModelError(
                f"expected START {axis} within {what}, {low * k:.6g} to {high * k:.6g} {u}, found {value * k:.6g} {u}",
                spans.get(axis),
            )


def _coaxial(link: LinkDef, prim: Primitive) -> bool:
    """A child linked on the cylinder's axis, itself a cylinder about that axis."""
    r = link.frame.rotation
    t = link.frame.translation
    return isinstance(prim, Cylinder) and abs(abs(r[2, 2]) - 1.0) < 1e-9 and abs(t[0]) < 1e-12 and abs(t[1]) < 1e-12
