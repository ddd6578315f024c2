"""Exact meshes of parts through manifold3d, and export (GLB, STL, OBJ, PLY).

A part's solid is ``union(positives) - union(negatives)`` (see
:mod:`lama.geometry.parts`); each primitive enters the boolean library as the
convex hull of its exact polyhedral vertices, placed in double precision, so
the mesh *is* the polyhedral model: its volume equals
:meth:`lama.geometry.parts.Part.polyhedral_volume` to rounding.

STL stores vertices as 32-bit floats only, which moves a volume by ~1e-8
relative.  GLB does too, but LAMA adds each coordinate's float32 residual (see
:mod:`lama.geometry.glb`), so a GLB LAMA wrote keeps the double-precision mesh;
OBJ and PLY are written with 17 significant digits and keep it as well.
"""

from __future__ import annotations

from pathlib import Path

import manifold3d
import numpy as np
import trimesh

from lama.errors import LamaInternalError, LamaUserError
from lama.geometry.convex import ConvexPolyhedron
from lama.geometry.glb import write_glb
from lama.geometry.parts import Part
from lama.geometry.primitives import Cylinder
from lama.tolerances import TRUE_VOLUME_SIDES

EXPORT_FORMATS = (".glb", ".stl", ".obj", ".ply")


def _hull(points: np.ndarray) -> manifold3d.Manifold:
    m = manifold3d.Manifold.hull_points(np.ascontiguousarray(points, dtype=float))
    if m.is_empty():
        raise LamaInternalError("a primitive's hull came out empty")
    return m


def polyhedron_manifold(poly: ConvexPolyhedron) -> manifold3d.Manifold:
    """A convex polyhedron as a manifold solid."""
    return _hull(poly.vertices)


def part_manifold(part: Part, sides: int | None = None) -> manifold3d.Manifold:
    """The part's solid; ``sides`` overrides every cylinder's polygon (for estimates)."""
    pos, neg = [], []
    for o in part.objects:
        prim = o.primitive
        if sides is not None and isinstance(prim, Cylinder):
            solid = prim.polyhedron_with(sides)
        else:
            solid = prim.polyhedron
        (neg if o.negative else pos).append(_hull(solid.transformed(o.frame).vertices))
    if not pos:
        raise LamaUserError(f"the part {part.name} has no positive primitive, so no solid")
    body = manifold3d.Manifold.batch_boolean(pos, manifold3d.OpType.Add) if len(pos) > 1 else pos[0]
    if neg:
        cut = manifold3d.Manifold.batch_boolean(neg, manifold3d.OpType.Add) if len(neg) > 1 else neg[0]
        body = body - cut
    return body


def part_mesh(part: Part) -> trimesh.Trimesh:
    """The exact polyhedral model as a double-precision triangle mesh (metres)."""
    mesh64 = part_manifold(part).to_mesh64()
    return trimesh.Trimesh(
        vertices=np.asarray(mesh64.vert_properties[:, :3], dtype=float),
        faces=np.asarray(mesh64.tri_verts, dtype=np.int64),
        process=False,
    )


def true_volume(part: Part) -> tuple[float, bool]:
    """(volume with true cylinders, whether it is exact).

    Exact when :meth:`Part.true_volume_exact` applies; otherwise the CSG volume
    with every cylinder a TRUE_VOLUME_SIDES-gon and a 2x finer one,
    Richardson-extrapolated (the polygon error goes as 1/n^2), good to about
    1e-7 relative.
    """
    exact = part.true_volume_exact()
    if exact is not None:
        return exact, True
    n = TRUE_VOLUME_SIDES
    coarse = part_manifold(part, n).volume()
    fine = part_manifold(part, 2 * n).volume()
    return (4.0 * fine - coarse) / 3.0, False


def export_part(part: Part, path: str | Path, scale: float = 1.0) -> trimesh.Trimesh:
    """Write the part's mesh to ``path`` (format by suffix); returns the mesh.

    ``scale`` multiplies coordinates (1.0 writes metres).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in EXPORT_FORMATS:
        raise LamaUserError(f"expected an output file ending in {', '.join(EXPORT_FORMATS)}, found {path.name}")
    mesh = part_mesh(part)
    if scale != 1.0:
        mesh = trimesh.Trimesh(vertices=mesh.vertices * scale, faces=mesh.faces, process=False)
    try:
        if suffix == ".obj":
            lines = [f"# LAMA part {part.name}"]
            lines += [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in mesh.vertices]
            lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in mesh.faces]
            path.write_text("\n".join(lines) + "\n")
        elif suffix == ".ply":
            lines = ["ply", "format ascii 1.0", f"comment LAMA part {part.name}",
                     f"element vertex {len(mesh.vertices)}", "property double x", "property double y",
                     "property double z", f"element face {len(mesh.faces)}", "property list uchar int vertex_indices",
                     "end_header"]
            lines += [f"{x:.17g} {y:.17g} {z:.17g}" for x, y, z in mesh.vertices]
            lines += [f"3 {a} {b} {c}" for a, b, c in mesh.faces]
            path.write_text("\n".join(lines) + "\n")
        elif suffix == ".glb":
            write_glb(path, mesh.vertices, mesh.faces, part.name)
        else:
            mesh.export(str(path), file_type="stl")
    except OSError as e:
        raise LamaUserError(f"expected a writable output file, found {path}: {e}") from None
    return mesh


def mesh_volume(mesh: trimesh.Trimesh) -> float:
    """Signed volume of a closed triangle mesh (divergence theorem, double)."""
    v = np.asarray(mesh.vertices, dtype=float)
    f = np.asarray(mesh.faces)
    ref = v.mean(axis=0)
    a, b, c = v[f[:, 0]] - ref, v[f[:, 1]] - ref, v[f[:, 2]] - ref
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
