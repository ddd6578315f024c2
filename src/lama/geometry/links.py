"""Symbolic links: solving AGAINST / ALIGNED relations into LINK frames.

Thesis II.3 proposes writing a part's internal links as constraints
(``(AGAINST (SHAFT-END-CYL SIDE) (BAR TOP))``); III.2.3 turns such constraints
into a *partial AT array*: an orientation row fixed by each face normal, a
displacement entry fixed by each constraint plane.  This module does that, and
goes where III.2.3 stopped: constraint planes need not be perpendicular (a
cylinder's side against two faces that are not at right angles), because the
displacement is solved as a linear system ``N t = d`` rather than entry by
entry.

The relations (thesis III.4):

- ``AGAINST`` face/face: normals opposed, coplanar, and the faces overlap
  (III.2.4).  Side/face: the cylinder's axis perpendicular to the face normal
  and its centre a radius away from the face, in front of it.
- ``ALIGNED`` (= ``ALIGNED+``): faces coplanar, normals the same way; two
  curved sides: axes the same way and collinear.
- ``ALIGNED-``: as ALIGNED+ with the normals (axes) opposed.
- ``ALIGNED&CENTERED``: ALIGNED- and the face centres on one normal line.
- ``FACING+`` / ``FACING-``: orientation vectors parallel / opposed; no position.

Orientation first: equalities ``R a = v`` and perpendicularities ``(R a).w = 0``.
Discrete ambiguities (two rotations satisfy everything) are resolved by the
rotation nearest the minimal one that achieves the first equality; a rotation of
a cylinder about its own axis is not a free degree of freedom when nothing
off-axis is linked to it (thesis III.2.5: it matters "only when the cylinder has
another object rigidly attached to its side").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lama.errors import LamaModelError, UnderdeterminedError
from lama.geometry.frame import Frame, rot_axis, rotation_between
from lama.geometry.primitives import CurvedSide, Face, Feature
from lama.tolerances import CLIP_EDGE_EPS, DEGENERATE_EPS, DIRECTION_EPS, LENGTH_EPS, RELATION_ANGLE_EPS

RELATIONS = ("AGAINST", "ALIGNED", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED", "FACING", "FACING+", "FACING-")


@dataclass(frozen=True)
class LinkRelation:
    """One symbolic link: ``kind`` between a feature of the constrained object
    (in its own frame) and a feature of a base object (in the common frame)."""

    kind: str
    mine: Feature
    theirs: Feature
    base: str  # the base object's name, for messages
    text: str = ""  # the relation as written, for messages


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def _orientation_vector(f: Feature) -> np.ndarray:
    if isinstance(f, Face):
        return f.normal
    if isinstance(f, CurvedSide):
        return f.axis
    raise LamaModelError(f"expected a face or a SIDE, found {f.name}, which has no orientation")


def _kind(kind: str) -> str:
    return {"ALIGNED": "ALIGNED+", "FACING": "FACING+"}.get(kind, kind)


def solve_link(relations: Sequence[LinkRelation], name: str, axisymmetric: bool, base_frame: Frame) -> Frame:
    """The constrained object's frame in the common frame.

    ``axisymmetric``: the object is a cylinder with nothing off its axis linked
    to it, so spinning it about its axis changes nothing.  ``base_frame`` is the
    first base object's frame, used to name free directions in its axes.
    Raises :class:`UnderdeterminedError` naming free degrees of freedom, or
    :class:`LamaModelError` when the relations contradict each other.
    """
    equal: list[tuple[np.ndarray, np.ndarray, LinkRelation]] = []
    perp: list[tuple[np.ndarray, np.ndarray, LinkRelation]] = []
    for rel in relations:
        kind = _kind(rel.kind)
        if kind not in ("AGAINST", "ALIGNED+", "ALIGNED-", "ALIGNED&CENTERED", "FACING+", "FACING-"):
            raise LamaModelError(f"expected one of {', '.join(RELATIONS)} as a symbolic link, found {rel.kind}")
        a_local = _orientation_vector(rel.mine)
        b = _orientation_vector(rel.theirs)
        mine_side = isinstance(rel.mine, CurvedSide)
        theirs_side = isinstance(rel.theirs, CurvedSide)
        if kind == "AGAINST":
            if mine_side and theirs_side:
                raise LamaModelError(f"{rel.text}: AGAINST between two curved sides is not a link LAMA can solve")
            if mine_side or theirs_side:
                perp.append((a_local, b, rel))
            else:
                equal.append((a_local, -b, rel))
        elif kind in ("ALIGNED+", "FACING+"):
            if mine_side != theirs_side and kind == "ALIGNED+":
                raise LamaModelError(f"{rel.text}: ALIGNED relates two faces or two curved sides")
            equal.append((a_local, b, rel))
        elif kind in ("ALIGNED-", "FACING-", "ALIGNED&CENTERED"):
            if mine_side != theirs_side and kind != "FACING-":
                raise LamaModelError(f"{rel.text}: {kind} relates two faces or two curved sides")
            equal.append((a_local, -b, rel))
    rotation, free_rot = _solve_rotation(equal, perp, axisymmetric)
    planes: list[tuple[np.ndarray, float, LinkRelation]] = []
    for rel in relations:
        planes.extend(_position_planes(_kind(rel.kind), rel, rotation))
    translation, free_dirs = _solve_translation(planes)
    free = list(free_rot) + [_name_direction(d, relations[0].base, base_frame) for d in free_dirs]
    if free:
        raise UnderdeterminedError(
            f"the symbolic links of {name} leave it free: {'; '.join(free)}; "
            "add relations (or a LINK) that fix these",
            free=tuple(free),
        )
    frame = Frame(rotation, translation)
    for rel in relations:
        if _kind(rel.kind) == "AGAINST":
            _check_overlap(rel, frame)
    return frame


def _solve_rotation(equal, perp, axisymmetric: bool) -> tuple[np.ndarray, list[str]]:
    free: list[str] = []
    # Two perpendicularities of one local axis fix its image up to sign.
    if not equal:
        for i in range(len(perp)):
            for j in range(i + 1, len(perp)):
                a1, w1, r1 = perp[i]
                a2, w2, _ = perp[j]
                if np.allclose(a1, a2, atol=DIRECTION_EPS):
                    c = np.cross(w1, w2)
                    if np.linalg.norm(c) > DIRECTION_EPS:
                        c = _unit(c)
                        if np.dot(c, a1) < 0:
                            c = -c
                        equal.append((a1, c, r1))
                        break
            if equal:
                break
    if not equal:
        return np.eye(3), ["rotation (no relation fixes the object's orientation)"]
    a0, v0, rel0 = equal[0]
    r0 = rotation_between(a0, v0)
    # A second, independent equality fixes the rotation completely.
    for a1, v1, rel1 in equal[1:]:
        if np.linalg.norm(np.cross(a0, a1)) > RELATION_ANGLE_EPS:
            if abs(np.dot(a0, a1) - np.dot(v0, v1)) > RELATION_ANGLE_EPS:
                raise LamaModelError(
                    f"{rel0.text} and {rel1.text} ask for orientations that no rotation gives"
                )
            rot = _triad(a0, a1, v0, v1)
            _check_rotation(rot, equal, perp)
            return rot, free
    # One direction fixed: the spin about it is theta.
    candidates: list[float] = []
    constrained = False
    for b, w, rel in perp:
        w_l = r0.T @ w
        b_par = np.dot(b, a0) * a0
        b_perp = b - b_par
        if np.linalg.norm(b_perp) < DIRECTION_EPS:
            if abs(np.dot(b_par, w_l)) > RELATION_ANGLE_EPS:
                raise LamaModelError(f"{rel.text} cannot hold together with {rel0.text}")
            continue
        constrained = True
        A = float(np.dot(b_perp, w_l))
        B = float(np.dot(np.cross(a0, b), w_l))
        C = float(np.dot(b_par, w_l))
        rho = math.hypot(A, B)
        if rho < DEGENERATE_EPS or abs(C) > rho + DIRECTION_EPS:
            raise LamaModelError(f"{rel.text} cannot hold together with {rel0.text}")
        base = math.atan2(B, A)
        delta = math.acos(max(-1.0, min(1.0, -C / rho)))
        candidates.extend([base + delta, base - delta])
    if not constrained:
        _check_rotation(r0, equal, perp)
        if not axisymmetric:
            free.append(f"rotation about {_fmt(v0)}")
        return r0, free
    best = None
    for theta in sorted(candidates, key=lambda t: abs(math.remainder(t, 2 * math.pi))):
        rot = r0 @ rot_axis(a0, theta)
        try:
            _check_rotation(rot, equal, perp)
        except LamaModelError:
            continue
        best = rot
        break
    if best is None:
        raise LamaModelError(f"the orientation relations of {rel0.text} and the rest cannot all hold")
    return best, free


def _triad(a0, a1, v0, v1) -> np.ndarray:
    def basis(x, y):
        e1 = _unit(x)
        e3 = _unit(np.cross(x, y))
        e2 = np.cross(e3, e1)
        return np.column_stack([e1, e2, e3])

    return basis(v0, v1) @ basis(a0, a1).T


def _check_rotation(rot, equal, perp) -> None:
    for a, v, rel in equal:
        if np.abs(rot @ a - v).max() > RELATION_ANGLE_EPS:
            raise LamaModelError(f"{rel.text} cannot hold together with the other relations")
    for a, w, rel in perp:
        if abs(np.dot(rot @ a, w)) > RELATION_ANGLE_EPS:
            raise LamaModelError(f"{rel.text} cannot hold together with the other relations")


def _position_planes(kind: str, rel: LinkRelation, rot: np.ndarray):
    """Constraint planes ``n . t = d`` on the translation, given the rotation."""
    mine, theirs = rel.mine, rel.theirs
    if kind in ("FACING+", "FACING-"):
        return []
    if isinstance(mine, Face) and isinstance(theirs, Face):
        n = theirs.normal
        c_mine = rot @ mine.center
        planes = [(n, float(n @ theirs.center - n @ c_mine), rel)]
        if kind == "ALIGNED&CENTERED":
            u = theirs.frame.axis(0)
            v = theirs.frame.axis(1)
            planes.append((u, float(u @ theirs.center - u @ c_mine), rel))
            planes.append((v, float(v @ theirs.center - v @ c_mine), rel))
        return planes
    if isinstance(mine, CurvedSide) and isinstance(theirs, Face):
        n = theirs.normal
        origin = rot @ mine.frame.translation
        return [(n, float(n @ theirs.center + mine.radius - n @ origin), rel)]
    if isinstance(mine, Face) and isinstance(theirs, CurvedSide):
        # My face, a radius from their axis, facing it: n_mine = R n.
        n = rot @ mine.normal
        c_mine = rot @ mine.center
        # (axis point - my face centre) . n_mine = r  =>  n.t = n.axis - r - n.c
        return [(n, float(n @ theirs.frame.translation - theirs.radius - n @ c_mine), rel)]
    if isinstance(mine, CurvedSide) and isinstance(theirs, CurvedSide):
        # Collinear axes: the origin on their axis line.
        axis = theirs.axis
        u = _unit(np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0]))
        v = np.cross(axis, u)
        origin = rot @ mine.frame.translation
        p = theirs.frame.translation
        return [(u, float(u @ p - u @ origin), rel), (v, float(v @ p - v @ origin), rel)]
    raise LamaModelError(f"{rel.text}: expected faces or curved sides, found {mine.name} and {theirs.name}")


def _solve_translation(planes) -> tuple[np.ndarray, list[np.ndarray]]:
    if not planes:
        return np.zeros(3), [np.eye(3)[i] for i in range(3)]
    n = np.array([p[0] for p in planes])
    d = np.array([p[1] for p in planes])
    u, s, vt = np.linalg.svd(n)
    rank = int(np.sum(s > DIRECTION_EPS))
    t, *_ = np.linalg.lstsq(n, d, rcond=None)
    residual = np.abs(n @ t - d)
    worst = int(np.argmax(residual))
    if residual[worst] > LENGTH_EPS:
        raise LamaModelError(
            f"{planes[worst][2].text} cannot hold together with the other relations "
            f"(off by {residual[worst]:.3g} m)"
        )
    free = [vt[i] for i in range(rank, 3)]
    return t, free


def _fmt(v) -> str:
    return "(" + " ".join(f"{x:.4g}" if abs(x) > DEGENERATE_EPS else "0" for x in v) + ")"


def _name_direction(d: np.ndarray, base: str, base_frame: Frame) -> str:
    local = base_frame.rotation.T @ d
    for i, axis in enumerate("xyz"):
        if abs(abs(local[i]) - 1.0) < RELATION_ANGLE_EPS:
            return f"translation along {base} {axis}"
    return f"translation along {_fmt(local)} in {base}'s axes"


def _polygon(face: Face, frame: Frame | None = None, sides: int = 64) -> np.ndarray:
    """The face's outline as 3D points."""
    if face.radius > 0:
        ang = np.linspace(0.0, 2.0 * math.pi, sides, endpoint=False)
        local = np.column_stack([face.radius * np.cos(ang), face.radius * np.sin(ang), np.zeros(sides)])
    else:
        hu, hv = face.half_extent
        local = np.array([[-hu, -hv, 0], [hu, -hv, 0], [hu, hv, 0], [-hu, hv, 0]], dtype=float)
    pts = face.frame.apply(local)
    return pts if frame is None else frame.apply(pts)


def _clip_polygon(subject: np.ndarray, clip: np.ndarray) -> np.ndarray:
    """Sutherland-Hodgman: convex ``subject`` (k, 2) clipped by convex ``clip`` (CCW)."""
    out = subject
    m = len(clip)
    for i in range(m):
        a, b = clip[i], clip[(i + 1) % m]
        edge = b - a
        if len(out) == 0:
            break
        inside = lambda p: edge[0] * (p[1] - a[1]) - edge[1] * (p[0] - a[0]) >= -CLIP_EDGE_EPS  # noqa: E731
        new = []
        for k in range(len(out)):
            p, q = out[k], out[(k + 1) % len(out)]
            ip, iq = inside(p), inside(q)
            if ip:
                new.append(p)
            if ip != iq:
                d = q - p
                denom = edge[0] * d[1] - edge[1] * d[0]
                t = (edge[1] * (p[0] - a[0]) - edge[0] * (p[1] - a[1])) / denom
                new.append(p + t * d)
        out = np.array(new) if new else np.zeros((0, 2))
    return out


def _area(poly: np.ndarray) -> float:
    if len(poly) < 3:
        return 0.0
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def faces_overlap(mine: Feature, theirs: Face, frame: Frame) -> bool:
    """Thesis III.4 OVERLAPS: ``mine`` (in its own frame, placed by ``frame``)
    projected along ``theirs``' normal meets ``theirs`` in more than a point."""
    inv = theirs.frame.inverse()
    theirs_2d = inv.apply(_polygon(theirs))[:, :2]
    if isinstance(mine, Face):
        mine_2d = inv.apply(_polygon(mine, frame))[:, :2]
        if _area(mine_2d) < 0:
            mine_2d = mine_2d[::-1]
        if _area(theirs_2d) < 0:
            theirs_2d = theirs_2d[::-1]
        return _area(_clip_polygon(mine_2d, theirs_2d)) > LENGTH_EPS**2
    if isinstance(mine, CurvedSide):
        placed = mine.transformed(frame)
        ends = placed.frame.apply(np.array([[0, 0, -mine.half_length], [0, 0, mine.half_length]]))
        seg = inv.apply(ends)[:, :2]
        # A thin sliver around the contact line.
        direction = seg[1] - seg[0]
        normal = np.array([-direction[1], direction[0]])
        normal = normal / (np.linalg.norm(normal) or 1.0) * LENGTH_EPS
        sliver = np.array([seg[0] - normal, seg[1] - normal, seg[1] + normal, seg[0] + normal])
        if _area(sliver) < 0:
            sliver = sliver[::-1]
        if _area(theirs_2d) < 0:
            theirs_2d = theirs_2d[::-1]
        return _area(_clip_polygon(sliver, theirs_2d)) > 0.0
    return False


def _check_overlap(rel: LinkRelation, frame: Frame) -> None:
    if isinstance(rel.theirs, Face) and not faces_overlap(rel.mine, rel.theirs, frame):
        raise LamaModelError(
            f"{rel.text}: the faces are coplanar but do not overlap (thesis III.2.4: AGAINST needs OVERLAPS)"
        )


__all__ = ["LinkRelation", "RELATIONS", "faces_overlap", "solve_link"]
