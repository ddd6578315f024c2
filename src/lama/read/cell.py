"""Reading the work cell (LANGUAGE.md 4): MANIPULATOR, TABLE, VISE, OBSTACLE, PLACE.

One ``read_*`` function a form, listed in :data:`lama.read.model.FORMS`; the
builder collects what they read and :meth:`_Builder.finish` makes the
:class:`~lama.constraints.cellspec.CellSpec`.  Every number has a documented
default (:mod:`lama.spatial.world`) and a legal range (:mod:`lama.read.limits`),
checked here at the number.
"""

from __future__ import annotations

from dataclasses import replace

from lama.geometry.frame import Frame
from lama.geometry.primitives import Cuboid, Cylinder
from lama.constraints.cellspec import ObstacleSpec, PlaceSpec
from lama.read.builder import _Builder, _err, _symbol
from lama.read.limits import ANGLE, ANGLE_TOLERANCE, COORDINATE, LENGTH_TOLERANCE, OPENING, SIZE, Range
from lama.read.relations import read_relation
from lama.read.sexpr import Keyword, Separator, SList, Symbol, to_text
from lama.read.values import checked, checked_vector, read_sides
from lama.spatial.world import Manipulator, Table, Uncertainty, Vise, obstacle_part


def _props(node: SList, start: int, allowed: tuple[str, ...], what: str) -> dict[str, SList]:
    props: dict[str, SList] = {}
    for item in node.items[start:]:
        if not isinstance(item, SList) or item.head is None:
            raise _err(f"expected a property of {what} ({', '.join(allowed)}), found {to_text(item)}", item)
        if item.head not in allowed:
            raise _err(f"expected a property of {what} ({', '.join(allowed)}), found {item.head}", item.items[0])
        if item.head in props:
            raise _err(f"expected one ({item.head} ...), found a second", item)
        if len(item.items) < 2:
            raise _err(f"expected ({item.head} value ...), found ({item.head}) with nothing in it", item)
        props[item.head] = item
    return props


def _once(b: _Builder, key: str, node: SList) -> None:
    seen = b.cell_seen.get(key)
    if seen is not None:
        raise _err(f"expected one {key} in the cell, found a second (the first is at {seen})", node)
    b.cell_seen[key] = node.span


def _length(b: _Builder, p: SList, rng: Range = SIZE) -> float:
    if len(p.items) != 2:
        raise _err(f"expected ({p.head} length)", p)
    return checked(p.items[1], rng, b.unit, p.head)


def _vec(b: _Builder, p: SList, rng: Range = COORDINATE, n: int = 3) -> tuple[float, ...]:
    return checked_vector(p.items[1:], rng, b.unit, p, n, what=p.head)


def _scalar(b: _Builder, p: SList, rng: Range) -> float:
    """The one number of the property ``(NAME value)``, within ``rng``."""
    if len(p.items) != 2:
        raise _err(f"expected ({p.head} value), found {to_text(p)}", p)
    return checked(p.items[1], rng, b.unit, p.head)


#: START's axes and the range of each (SI); RZ is R.
_START_RANGES = {"X": COORDINATE, "Y": COORDINATE, "Z": COORDINATE, "R": ANGLE, "RZ": ANGLE, "VRY": ANGLE,
                 "G": OPENING, "VG": OPENING}


def read_manipulator(b: _Builder, node: SList) -> None:
    _once(b, "MANIPULATOR", node)
    name = _symbol(node.items[1] if len(node.items) > 1 else None, "the manipulator's name", node)
    props = _props(node, 2, ("WRIST", "FINGER", "MAX-OPENING", "ACCURACY", "RESOLUTION", "REACH", "AXES", "START"), "MANIPULATOR")
    m = Manipulator(name=name)
    if "WRIST" in props:
        m = replace(m, wrist=_positive_vec(b, props["WRIST"]))
    if "FINGER" in props:
        m = replace(m, finger=_positive_vec(b, props["FINGER"]))
    if "MAX-OPENING" in props:
        m = replace(m, max_opening=_length(b, props["MAX-OPENING"]))
    if "ACCURACY" in props:
        m = replace(m, accuracy=_length(b, props["ACCURACY"]))
    if "RESOLUTION" in props:
        m = replace(m, resolution=_length(b, props["RESOLUTION"]))
    if "REACH" in props:
        p = props["REACH"]
        if len(p.items) != 3:
            raise _err("expected (REACH (xmin ymin zmin) (xmax ymax zmax))", p)
        lo = checked_vector(p.items[1:2], COORDINATE, b.unit, p, what="REACH")
        hi = checked_vector(p.items[2:3], COORDINATE, b.unit, p, what="REACH")
        if any(l >= h for l, h in zip(lo, hi)):
            raise _err("expected each REACH minimum below its maximum", p)
        m = replace(m, reach=(lo, hi))
    if "START" in props:
        start = []
        spans = {}  # axis -> where its start is written
        for item in props["START"].items[1:]:
            if not isinstance(item, SList) or item.head not in _START_RANGES or len(item.items) != 2:
                raise _err(f"expected (START (X x) (Y y) (Z z) (R angle) (G opening) ...), found {to_text(item)}", item)
            axis = "R" if item.head == "RZ" else item.head
            if axis in spans:
                raise _err(f"expected one ({item.head} ...) in START, found a second", item)
            spans[axis] = item.items[1].span
            start.append((axis, checked(item.items[1], _START_RANGES[item.head], b.unit, f"START {item.head}")))
        m = replace(m, start=tuple(start))
        b.cell["start_spans"] = spans
    if "AXES" in props:
        axes = tuple(_symbol(a, "an axis name", props["AXES"]) for a in props["AXES"].items[1:])
        m = replace(m, axes=axes)
    span = props["START"].span if "START" in props else node.span
    b.cell["manipulator"] = replace(m, span=span)
    b.cell["manipulator_span"] = span


def _positive_vec(b: _Builder, p: SList) -> tuple[float, float, float]:
    return _vec(b, p, SIZE)  # type: ignore[return-value]


def read_table(b: _Builder, node: SList) -> None:
    _once(b, "TABLE", node)
    props = _props(node, 1, ("X", "Y", "THICKNESS"), "TABLE")
    t = Table()
    if "X" in props:
        t = replace(t, x=_length(b, props["X"]))
    if "Y" in props:
        t = replace(t, y=_length(b, props["Y"]))
    if "THICKNESS" in props:
        t = replace(t, thickness=_length(b, props["THICKNESS"]))
    b.cell["table"] = t


def read_vise(b: _Builder, node: SList) -> None:
    _once(b, "VISE", node)
    props = _props(node, 1, ("AT", "JAW-LENGTH", "MAX-OPENING", "OPENING", "JAW-HEIGHT", "JAW-THICKNESS", "BASE-HEIGHT"), "VISE")
    v = Vise()
    if "AT" in props:
        v = replace(v, at=_vec(b, props["AT"], COORDINATE, n=2))
    for key, attr in (("JAW-LENGTH", "jaw_length"), ("MAX-OPENING", "max_opening"), ("OPENING", "opening"),
                      ("JAW-HEIGHT", "jaw_height"), ("JAW-THICKNESS", "jaw_thickness"), ("BASE-HEIGHT", "base_height")):
        if key in props:
            v = replace(v, **{attr: _length(b, props[key])})
    if v.opening is not None and v.opening > v.max_opening:
        raise _err(f"expected an OPENING at most the MAX-OPENING, found {v.opening} m > {v.max_opening} m", props["OPENING"])
    b.cell["vise"] = v


def _pose(b: _Builder, props: dict[str, SList], node: SList) -> Frame:
    if "AT" not in props:
        raise _err("expected (AT x y z)", node)
    at = props["AT"]
    if len(at.items) == 3:  # (AT x y): on the table, z from the part's own bounds later
        raise _err("expected (AT x y z) with a height", at)
    offset = _vec(b, at)
    angles = _vec(b, props["ANGLES"], ANGLE) if "ANGLES" in props else (0.0, 0.0, 0.0)
    return Frame.from_offset_angles(offset, angles)


def read_obstacle(b: _Builder, node: SList) -> None:
    name = _symbol(node.items[1] if len(node.items) > 1 else None, "the obstacle's name", node)
    b.check_new_name(name, node.items[1])
    props = _props(node, 2, ("TYPE", "X", "Y", "Z", "RADIUS", "LENGTH", "SIDES", "AT", "ANGLES"), "OBSTACLE")
    if "TYPE" not in props:
        raise _err("expected (TYPE RECT|CYL) in the OBSTACLE", node)
    tname = _symbol(props["TYPE"].items[1], "a primitive type", props["TYPE"])
    if tname == "RECT":
        for k in ("X", "Y", "Z"):
            if k not in props:
                raise _err(f"expected ({k} ...) in the RECT OBSTACLE {name}", node)
        prim = Cuboid(_length(b, props["X"]), _length(b, props["Y"]), _length(b, props["Z"]))
    elif tname == "CYL":
        for k in ("RADIUS", "LENGTH"):
            if k not in props:
                raise _err(f"expected ({k} ...) in the CYL OBSTACLE {name}", node)
        sides = read_sides(props["SIDES"].items[1]) if "SIDES" in props else 8
        prim = Cylinder(_length(b, props["RADIUS"]), _length(b, props["LENGTH"]), sides)
    else:
        raise _err(f"expected an OBSTACLE TYPE of RECT or CYL, found {tname}", props["TYPE"].items[1])
    b.cell.setdefault("obstacles", []).append(ObstacleSpec(name, obstacle_part(name, prim), _pose(b, props, node), node.span))


def read_place(b: _Builder, node: SList) -> None:
    items = node.items
    name = _symbol(items[1] if len(items) > 1 else None, "the name of a part to place", node)
    if name not in b.parts:
        raise _err(f"expected a defined part, found {name}; parts: {', '.join(b.parts) or 'none'}", items[1])
    if name in b.member_of:
        raise _err(f"expected a whole part, found {name}, a member of {b.member_of[name]}", items[1])
    for earlier in b.cell.get("places", []):
        if earlier.part == name:
            raise _err(f"expected {name} to be placed once, found a second PLACE (the first is at {earlier.span})", items[1])
    rest = list(items[2:])
    such_that = []
    near = None
    props: dict[str, SList] = {}
    i = 0
    mode_such_that = False
    while i < len(rest):
        item = rest[i]
        if (isinstance(item, Symbol) and item.name == "SUCH-THAT") or (isinstance(item, Keyword) and item.name == "SUCH-THAT") or isinstance(item, Separator):
            mode_such_that = True
            i += 1
            continue
        if isinstance(item, SList) and item.head == "NEAR":
            near = _vec(b, item, n=2)
        elif isinstance(item, SList) and item.head in ("HELD-BY", "CLAMPED-BY"):
            want = "HAND" if item.head == "HELD-BY" else "VISE"
            if len(item.items) != 2 or not isinstance(item.items[1], Symbol) or item.items[1].name != want:
                raise _err(f"expected ({item.head} {want})", item)
            if "HOLDER" in props:
                raise _err("expected one of (HELD-BY HAND) and (CLAMPED-BY VISE), found both", item)
            props["HOLDER"] = item
        elif isinstance(item, SList) and item.head in ("AT", "ANGLES", "UNCERTAINTY") and not mode_such_that:
            if item.head in props:
                raise _err(f"expected one ({item.head} ...), found a second", item)
            props[item.head] = item
        elif isinstance(item, SList) and item.head in ("AT", "ANGLES", "UNCERTAINTY"):
            props[item.head] = item
        elif mode_such_that:
            such_that.append(read_relation(item, b.unit))
        else:
            raise _err(f"expected (AT x y z), (ANGLES ...), (UNCERTAINTY ...) or SUCH-THAT, found {to_text(item)}", item)
        i += 1
    unc = Uncertainty()
    if "UNCERTAINTY" in props:
        up = _props(props["UNCERTAINTY"], 1, ("POSITION", "ANGLE", "TILT"), "UNCERTAINTY")
        pos = _scalar(b, up["POSITION"], LENGTH_TOLERANCE) if "POSITION" in up else 0.0
        ang = _scalar(b, up["ANGLE"], ANGLE_TOLERANCE) if "ANGLE" in up else 0.0
        tilt = _scalar(b, up["TILT"], ANGLE_TOLERANCE) if "TILT" in up else 0.0
        unc = Uncertainty(pos, ang, tilt)
    if such_that:
        if "AT" in props:
            raise _err("expected either (AT ...) or SUCH-THAT relations, found both", props["AT"])
        pose = None
    else:
        if mode_such_that:
            raise _err("expected at least one relation after SUCH-THAT", node)
        pose = _pose(b, props, node)
    holder = None
    if "HOLDER" in props:
        holder = "HAND" if props["HOLDER"].head == "HELD-BY" else "VISE"
        if holder == "VISE" and "vise" not in b.cell:
            raise _err("expected a VISE in the cell before a part is CLAMPED-BY it", props["HOLDER"])
        if such_that:
            raise _err("expected a held or clamped part to be placed by (AT ...), found SUCH-THAT", props["HOLDER"])
    b.cell.setdefault("places", []).append(PlaceSpec(name, pose, tuple(such_that), near, unc, node.span, holder))

