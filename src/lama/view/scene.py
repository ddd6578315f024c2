"""The scene of a view: every solid of a cell (or of a parts file) as its exact
mesh, with its colour, its pose, its features and the overlays the page can
toggle, as one JSON-ready value (lama.view.page turns it into the page).

The thesis drew its cells, grasp sets and swept volumes as line drawings
(figs. 1.6, 4.20, 5.11, 5.13); the page draws the same things in 3-D:

- the parts from their exact polyhedral meshes (:func:`lama.geometry.mesh.part_mesh`,
  principle 3), each triangle tagged with the feature it lies on, so a pick
  names a feature path (``[PISTON PIN-HOLE]``, ``[ROD BAR TOP]``);
- the table, the vise, the obstacles and the hand with its fingers (thesis
  IV.5), the hand at the MANIPULATOR's START;
- each part's uncertainty as its interaction volume (thesis III.3.1, IV.2:
  :func:`lama.spatial.uncertain.interaction_solid`);
- a chosen grasp (thesis IV.1.3) with its legal range drawn on the part: the
  hand's origin over each legal box of the grasp set's parameters;
- the hand's approach and the part's transfer of a planned pick and place
  (thesis IV.7).

Lengths in the scene are metres in the table's frame; poses are 4x4
column-major matrices (three.js's order); the cell's unit names what the page
writes for people to read.
"""

from __future__ import annotations

import base64
import math

import numpy as np

from lama.errors import LamaModelError
from lama.geometry.frame import Frame
from lama.geometry.mesh import part_mesh
from lama.geometry.parts import Part
from lama.geometry.primitives import Cuboid, CurvedSide, Cylinder, Face
from lama.units import LENGTH_UNITS, UNIT_ABBREVIATION
from lama.view.tolerances import FEATURE_DISTANCE, FEATURE_NORMAL_COS

#: Colours (sRGB hex) of the parts' materials (the MATERIAL a PART names,
#: lama.geometry.parts.MATERIAL_DENSITY), and of what has none.
MATERIAL_COLOUR = {"STEEL": "#7d8a99", "ALUMINIUM": "#c3cad4", "ALUMINUM": "#c3cad4",
                   "BRASS": "#c9a23f", "PLASTIC": "#3f7fd0", None: "#b5784a"}
#: Colours of the fixtures and the hand.
FIXTURE_COLOUR = {"TABLE": "#d9cba8", "VISE": "#4f5d70", "OBSTACLE": "#9c4b4b", "HAND": "#e39b2d"}
#: The page's background (the clear colour), which a screenshot test compares against.
BACKGROUND = "#1e2530"


def _b64(array: np.ndarray, dtype) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


def frame_matrix(frame: Frame) -> list[float]:
    """A frame as three.js's Matrix4.elements (column-major 4x4)."""
    return [float(v) for v in frame.matrix().T.reshape(-1)]


def mesh_value(vertices: np.ndarray, faces: np.ndarray) -> dict:
    """A triangle mesh as the page reads it: float32 positions, uint32 indices, base64."""
    return {"positions": _b64(np.asarray(vertices).reshape(-1), "<f4"),
            "indices": _b64(np.asarray(faces).reshape(-1), "<u4"),
            "vertices": int(len(vertices)), "triangles": int(len(faces))}


def _polygon_radii(prim: Cylinder) -> tuple[float, float]:
    """(apothem, vertex radius) of the cylinder's n-gon as the mesh has it."""
    rv = prim.polygon_radius
    return rv * math.cos(math.pi / prim.sides), rv


def _on_face(face: Face, prim, c: np.ndarray, n: np.ndarray, sign: float) -> bool:
    local = face.frame.inverse().apply(c[None, :])[0]
    if abs(local[2]) > FEATURE_DISTANCE:
        return False
    if float(n @ face.normal) * sign < 1.0 - FEATURE_NORMAL_COS:
        return False
    if face.radius > 0.0:
        outer = _polygon_radii(prim)[1] if isinstance(prim, Cylinder) else face.radius
        return math.hypot(local[0], local[1]) <= outer + FEATURE_DISTANCE
    hu, hv = face.half_extent
    return abs(local[0]) <= hu + FEATURE_DISTANCE and abs(local[1]) <= hv + FEATURE_DISTANCE


def _on_side(side: CurvedSide, prim: Cylinder, c: np.ndarray, n: np.ndarray) -> bool:
    local = side.frame.inverse().apply(c[None, :])[0]
    if abs(local[2]) > side.half_length + FEATURE_DISTANCE:
        return False
    if abs(float(n @ side.axis)) > FEATURE_NORMAL_COS:
        return False
    apothem, vertex = _polygon_radii(prim)
    rho = math.hypot(local[0], local[1])
    return apothem - FEATURE_DISTANCE <= rho <= vertex + FEATURE_DISTANCE


def feature_paths(part: Part) -> list[tuple[tuple[str, ...], object, object, bool]]:
    """Every face and side of the part's objects: (feature path, feature in the
    part's frame, primitive, whether the object is a hole).  A hole's side is
    named by the hole itself (``[PISTON PIN-HOLE]``), as the thesis names holes."""
    out = []
    single = len(part.objects) == 1
    for o in part.objects:
        prim = o.primitive
        names = list(prim.face_names())
        if isinstance(prim, Cylinder):
            names.append("SIDE")
        for name in names:
            feature = o.feature(name)
            if feature is None:
                continue
            if o.negative and name == "SIDE":
                path = (part.name, o.name)
            elif single:
                path = (part.name, name)
            else:
                path = (part.name, o.name, name)
            out.append((path, feature, prim, o.negative))
    return out


def tag_triangles(part: Part, vertices: np.ndarray, faces: np.ndarray) -> tuple[list[str], np.ndarray]:
    """(feature paths, per triangle the index of the feature it lies on, -1 for none)."""
    feats = feature_paths(part)
    tri = vertices[faces]
    centroids = tri.mean(axis=1)
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    normals = normals / np.where(lengths > 0, lengths, 1.0)[:, None]
    tags = np.full(len(faces), -1, dtype=np.int32)
    for i, (c, n) in enumerate(zip(centroids, normals)):
        for k, (_, feature, prim, negative) in enumerate(feats):
            # A hole's face bounds material on its other side: the mesh's outward normal is opposite.
            sign = -1.0 if negative else 1.0
            if isinstance(feature, Face) and _on_face(feature, prim, c, n, sign):
                tags[i] = k
                break
            if isinstance(feature, CurvedSide) and _on_side(feature, prim, c, n):
                tags[i] = k
                break
    return ["[" + " ".join(p) + "]" for p, *_ in feats], tags


def solid_value(name: str, kind: str, part: Part, pose: Frame, colour: str, material: str | None = None,
                features: bool = True) -> dict:
    """One solid of the scene: its exact mesh in its own frame, its pose, its colour and features."""
    mesh = part_mesh(part)
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    doc = {"name": name, "kind": kind, "colour": colour, "material": material,
           "mesh": mesh_value(v, f), "pose": frame_matrix(pose)}
    if features:
        paths, tags = tag_triangles(part, v, f)
        doc["features"] = paths
        doc["triangle_features"] = _b64(tags, "<i4")
    return doc


def _hull_mesh(point_sets) -> tuple[np.ndarray, np.ndarray]:
    import manifold3d

    hulls = [manifold3d.Manifold.hull_points(np.ascontiguousarray(p, dtype=float)) for p in point_sets if len(p) >= 4]
    body = manifold3d.Manifold.batch_boolean(hulls, manifold3d.OpType.Add) if len(hulls) > 1 else hulls[0]
    m = body.to_mesh64()
    return np.asarray(m.vert_properties[:, :3], dtype=float), np.asarray(m.tri_verts, dtype=np.int64)


def uncertainty_value(world, name: str) -> dict | None:
    """The part's interaction volume (thesis III.3.1) as a mesh in the table's
    frame, or None when its pose is certain."""
    from lama.spatial.uncertain import interaction_solid, pose_uncertainty

    if pose_uncertainty(world, name) is None:
        return None
    solid = interaction_solid(world, name)
    pose = solid.pose
    v, f = _hull_mesh([pose.apply(pc.polyhedron.vertices) for pc in solid.pieces])
    return mesh_value(v, f)


def hand_value(world, pose: Frame | None = None, opening: float | None = None) -> dict:
    """The hand (thesis IV.5): the wrist and the two fingers, each a mesh in its own
    frame, and where they stand (the MANIPULATOR's START unless given)."""
    m = world.manipulator
    if pose is None:
        pose, opening = world.start_hand()
    g = m.max_opening if opening is None else opening
    wx, wy, wz = m.wrist
    fx, fy, fz = m.finger
    wrist = _box_mesh(wx, wy, wz)
    finger = _box_mesh(fx, fy, fz)
    return {"name": "HAND", "kind": "hand", "colour": FIXTURE_COLOUR["HAND"], "pose": frame_matrix(pose),
            "opening": float(g), "wrist": mesh_value(*wrist), "finger": mesh_value(*finger),
            "wrist_z": float(fz + wz / 2.0), "finger_z": float(fz / 2.0), "finger_x": float(fx)}


def _box_mesh(x: float, y: float, z: float) -> tuple[np.ndarray, np.ndarray]:
    mesh = part_mesh(Part("BOX", (_box_object(x, y, z),), "BOX", ("BOX",)))
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def _box_object(x: float, y: float, z: float):
    from lama.geometry.parts import PartObject

    return PartObject("BOX", Cuboid(x, y, z), Frame.identity(), None, Frame.identity())


def cell_scene(model, world, title: str) -> dict:
    """The scene of a cell: its fixtures, its parts and the hand at START."""
    unit = model.unit
    solids = []
    for name, placed in world.fixtures.items():
        kind = "table" if name == "TABLE" else "vise" if name == "VISE" else "obstacle"
        colour = FIXTURE_COLOUR.get(name, FIXTURE_COLOUR["OBSTACLE"])
        solids.append(solid_value(name, kind, placed.part, placed.pose, colour, features=kind != "table"))
    for name, placed in world.parts.items():
        doc = solid_value(name, "part", placed.part, placed.pose, MATERIAL_COLOUR.get(placed.part.material,
                          MATERIAL_COLOUR[None]), placed.part.material)
        doc["holder"] = placed.holder
        doc["uncertainty"] = uncertainty_value(world, name)
        solids.append(doc)
    return {"title": title, "unit": unit, "unit_symbol": UNIT_ABBREVIATION.get(unit, unit),
            "metres_per_unit": LENGTH_UNITS[unit], "background": BACKGROUND,
            "solids": solids, "hand": hand_value(world), "grasps": [], "paths": [], "trace": None, "program": None,
            "table": {"x": world.table.x, "y": world.table.y}}


def parts_scene(model, title: str) -> dict:
    """The scene of a parts file (no cell): its top-level parts in a row along
    the x axis, each standing on z = 0, a part's width apart."""
    unit = model.unit
    solids = []
    x = 0.0
    names = list(model.top_parts)
    if not names:
        raise LamaModelError(f"expected parts or a work cell in {title}, found neither")
    gap = None
    for name in names:
        part = model.parts[name]
        mesh = part_mesh(part)
        lo, hi = np.asarray(mesh.vertices).min(axis=0), np.asarray(mesh.vertices).max(axis=0)
        gap = gap or float(max(hi - lo)) * 0.5
        pose = Frame.translation_only((x - lo[0], -(lo[1] + hi[1]) / 2.0, -lo[2]))
        x += float(hi[0] - lo[0]) + gap
        solids.append(solid_value(name, "part", part, pose, MATERIAL_COLOUR.get(part.material, MATERIAL_COLOUR[None]),
                                  part.material))
    shift = Frame.translation_only((-(x - gap) / 2.0, 0.0, 0.0))
    for s in solids:
        s["pose"] = frame_matrix(shift @ Frame.from_matrix(np.asarray(s["pose"]).reshape(4, 4).T))
    return {"title": title, "unit": unit, "unit_symbol": UNIT_ABBREVIATION.get(unit, unit),
            "metres_per_unit": LENGTH_UNITS[unit], "background": BACKGROUND, "solids": solids, "hand": None,
            "grasps": [], "paths": [], "trace": None, "program": None, "table": None}


def grasp_value(world, part_name: str, samples: int = 8) -> dict:
    """The chosen grasp of ``part_name`` (thesis IV.1.3) with its legal range: for
    each legal box of the chosen grasp set's parameters, the hand's origin along
    the box's boundary (``samples`` points an edge), in the table's frame."""
    from lama.grasp.choose import NoLegalGrasp, choose
    from lama.grasp.operation import Operation, legal_grasps

    if part_name not in world.parts:
        raise LamaModelError(f"expected a movable part of the cell, found {part_name}; "
                             f"parts: {', '.join(world.parts) or 'none'}")
    grasps = legal_grasps(world, Operation(part_name, (), name=f"MOVE {part_name}"))
    try:
        choice = choose(grasps, world)
    except NoLegalGrasp as e:
        return {"part": part_name, "chosen": None, "failure": str(e), "ranges": []}
    gset = choice.gset
    pose = world.parts[part_name].pose
    legal = choice.result.legal
    loops = []
    t = np.linspace(0.0, 1.0, samples, endpoint=False)
    for lo, hi in zip(legal.lo, legal.hi):
        lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        corners = [lo, np.array([hi[0], lo[1]]), hi, np.array([lo[0], hi[1]])]
        params = [a + s * (b - a) for a, b in zip(corners, corners[1:] + corners[:1]) for s in t]
        pts = [pose.apply(gset.hand_frame(p).translation[None, :])[0] for p in params]
        loops.append([[float(c) for c in p] for p in pts])
    return {"part": part_name, "chosen": choice.chosen.name, "type": choice.chosen.label,
            "hand": frame_matrix(choice.initial_hand_frame), "opening": float(choice.opening), "ranges": loops}


def path_value(world, part_name: str, goal: Frame) -> dict:
    """A planned pick and place of ``part_name`` to ``goal`` (thesis IV.7): the hand's
    approach and the carry as polylines of the hand's origin (table frame, metres)."""
    from lama.paths.report import path_report

    doc, _ = path_report(world, part_name, goal, "M")
    legs = []
    if doc.get("ok", True):
        for label, key in (("approach", "approach"), ("transfer", "path")):
            leg = doc.get(key)
            if leg and leg.get("waypoints"):
                legs.append({"label": label, "points": [_waypoint_xyz(w) for w in leg["waypoints"]]})
    return {"part": part_name, "ok": bool(doc.get("ok", True)), "legs": legs,
            "error": (doc.get("error") or {}).get("message") if isinstance(doc.get("error"), dict) else None}


def _waypoint_xyz(w) -> list[float]:
    if isinstance(w, dict):
        for key in ("offset", "position", "xyz"):
            if key in w:
                return [float(v) for v in w[key][:3]]
        return [float(w["x"]), float(w["y"]), float(w["z"])]
    return [float(v) for v in w[:3]]


__all__ = ["BACKGROUND", "FIXTURE_COLOUR", "MATERIAL_COLOUR", "cell_scene", "feature_paths", "frame_matrix",
           "grasp_value", "hand_value", "parts_scene", "path_value", "solid_value", "tag_triangles"]
