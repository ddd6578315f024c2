"""Interaction volumes: a solid over ranges of position and orientation
(thesis III.3.1, V.2.1).

"This range ... defines a volume of space, the interaction volume, obtained by
the union of the object's volume at each position in the range" (III.3).  The
thesis builds it in two steps (III.3.1): the *rotation volume* -- the object
rotated over its range about x, the result rotated about y, that result about
z -- and then that volume swept over the range of positions.  Here each
rotation is a conservative convex cover (:func:`lama.spatial.swept.rotation_cover`)
and the positions a Minkowski sum with a box, exact for convex pieces.

The ranges are an :class:`Uncertainty` about a *nominal frame* ``F``: half-widths
of position along ``F``'s axes and half-ranges of angle about them.  The solid
may be at any pose ``F D F^-1`` applied to its nominal pose, where
``D = Frame.from_offset_angles(t, a)`` -- ``D(q) = Rz(a_z) Ry(a_y) Rx(a_x) q + t``
(the LANGUAGE.md / :class:`lama.geometry.frame.Frame` Euler order) -- with
``|t_i| <= position_i`` and ``|a_i| <= angles_i``.  That order is exactly the
thesis's: rotating over x first, then y, then z, about ``F``'s fixed axes
through its origin, then translating, covers ``{Rz Ry Rx q + t}``.

Cascaded uncertainty (V.2.1, figs. 5.5-5.7): object A uncertain in B's frame, B
uncertain in C's.  :func:`cascaded_interaction_volume` computes A's interaction
volume in B's frame, attaches it to B's solid, and computes the interaction
volume of that compound under B's uncertainty in C's frame, as the thesis
does.

"The current implementation then approximates the interaction volume by a
cuboid" (III.3.1): :func:`interaction_box`.

Every result is conservative: the solid at every pose in the ranges lies inside
one of the returned pieces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from lama.geometry.convex import ConvexPolyhedron
from lama.geometry.frame import Frame
from lama.spatial.swept import FramedBox, Pieces, hull_polyhedron, rotation_cover

_AXES = np.eye(3)


@dataclass(frozen=True)
class Uncertainty:
    """Ranges of position and orientation about a nominal frame (III.3, V.2.1).

    ``position``: half-widths (dx, dy, dz) along the frame's axes, metres.
    ``angles``: half-ranges (ax, ay, az) about the frame's x, y and z axes,
    radians; a half-range of pi or more is the whole turn.  All are finite and
    non-negative.
    """

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    angles: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        for name in ("position", "angles"):
            raw = getattr(self, name)
            values = tuple(float(v) for v in raw)
            if len(values) != 3 or not all(math.isfinite(v) and v >= 0.0 for v in values):
                raise ValueError(f"expected three finite non-negative {name} half-ranges, got {raw!r}")
            object.__setattr__(self, name, values)

    @classmethod
    def none(cls) -> "Uncertainty":
        """No uncertainty: the solid is at its nominal pose."""
        return cls()

    @property
    def is_zero(self) -> bool:
        return not any(self.position) and not any(self.angles)

    def displacement(self, offset, angles) -> Frame:
        """The displacement ``D`` for one sample of the ranges (not checked against them)."""
        return Frame.from_offset_angles(offset, angles)


@dataclass(frozen=True)
class UncertainLink:
    """One level of a cascade (V.2.1): a solid, where it nominally is in its
    parent, and how uncertain that is.

    ``pieces``: the solid, in its own frame.  ``frame``: its nominal frame in
    the parent's frame.  ``uncertainty``: about ``frame`` (its origin and axes).
    """

    pieces: tuple[ConvexPolyhedron, ...]
    frame: Frame
    uncertainty: Uncertainty

    def __post_init__(self):
        object.__setattr__(self, "pieces", tuple(self.pieces))


def rotation_volume(pieces: Sequence[ConvexPolyhedron], angles, frame: Frame | None = None) -> Pieces:
    """The rotation volume of III.3.1: the solid (parent coordinates) rotated over
    ``[-a_x, a_x]`` about ``frame``'s x axis, the result over ``[-a_y, a_y]``
    about y, that over ``[-a_z, a_z]`` about z (all through ``frame``'s origin).

    Conservative: each stage is a :func:`~lama.spatial.swept.rotation_cover`,
    whose pieces each hold the whole input piece at every angle of their arc.
    So for any ``(a, b, c)`` in the ranges, ``Rx(a) Q`` lies in an x-stage piece
    ``X``, ``Ry(b) X`` in a y-stage piece ``Y`` and ``Rz(c) Y`` in a z-stage piece:
    ``Rz(c) Ry(b) Rx(a) Q`` lies in one output piece.
    """
    a = Uncertainty(angles=tuple(angles)).angles
    f = Frame.identity() if frame is None else frame
    current = tuple(p for p in pieces if not p.is_empty)
    for axis in range(3):
        half = min(a[axis], math.pi)
        if half == 0.0:
            continue
        direction = f.axis(axis)
        current = tuple(q for p in current for q in rotation_cover(p, f.translation, direction, -half, half))
    return current


def position_volume(pieces: Sequence[ConvexPolyhedron], half_widths, frame: Frame | None = None) -> Pieces:
    """The solid (parent coordinates) swept over the box of translations
    ``|t_i| <= half_widths[i]`` along ``frame``'s axes (III.3.1).

    Exact for convex pieces: ``Q + box = hull(V) + hull(C) = hull(V + C)`` with
    ``V`` the vertices and ``C`` the box's eight corners.
    """
    h = Uncertainty(position=tuple(half_widths)).position
    current = tuple(p for p in pieces if not p.is_empty)
    if not any(h):
        return current
    f = Frame.identity() if frame is None else frame
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    corners = np.unique((signs * np.asarray(h)) @ f.rotation.T, axis=0)
    out = []
    for p in current:
        cloud = (p.vertices[:, None, :] + corners[None, :, :]).reshape(-1, 3)
        out.append(hull_polyhedron(cloud))
    return tuple(q for q in out if not q.is_empty)


def interaction_volume(
    pieces: Sequence[ConvexPolyhedron], uncertainty: Uncertainty, frame: Frame | None = None
) -> Pieces:
    """The interaction volume of a solid (III.3.1): its rotation volume, then swept
    over the positions.

    ``pieces`` are the solid at its nominal pose, in the parent (e.g. world)
    coordinates; ``frame`` is the nominal frame, in the same coordinates, whose
    origin and axes the ranges refer to (default: the parent's own).  The
    result is in the parent coordinates.  With no uncertainty it is the solid's
    pieces themselves.
    """
    f = Frame.identity() if frame is None else frame
    rotated = rotation_volume(pieces, uncertainty.angles, f)
    return position_volume(rotated, uncertainty.position, f)


def cascaded_interaction_volume(links: Sequence[UncertainLink]) -> Pieces:
    """The interaction volume of a chain of uncertain attachments (V.2.1).

    ``links[0]`` is the innermost object (A), each next link the object it is
    attached to (B, then ...); ``links[i].frame`` is object i's nominal frame in
    object i+1's frame, and the last link's frame is in the outermost frame C,
    in which the result is expressed.  Following the thesis: A's interaction
    volume under its uncertainty is computed in B's frame and attached to B's
    solid; the interaction volume of that compound under B's uncertainty is
    computed in C's frame; and so on outward.

    Conservative: A's true pose in C is ``F_B D_B F_A D_A`` (``F`` nominal frames,
    ``D`` displacements in their ranges), so A's points are
    ``F_B D_B F_B^-1 (F_B X)`` with ``X = F_A D_A (A)`` inside A's interaction
    volume in B's frame; B's own points are ``F_B D_B F_B^-1 (F_B B)``.  Both are
    the compound's nominal points under one displacement of B's ranges, so
    they lie in the compound's interaction volume (each stage is monotone: a
    larger input gives a larger cover).
    """
    if not links:
        raise ValueError("expected at least one link in a cascade")
    carried: Pieces = ()
    for link in links:
        nominal = tuple(p.transformed(link.frame) for p in carried + link.pieces if not p.is_empty)
        carried = interaction_volume(nominal, link.uncertainty, link.frame)
    return carried


def interaction_box(
    pieces: Sequence[ConvexPolyhedron],
    uncertainty: Uncertainty,
    frame: Frame | None = None,
    box_frame: Frame | None = None,
) -> FramedBox:
    """The thesis's cuboid approximation of the interaction volume (III.3.1).

    The box is aligned with ``box_frame`` (default ``frame``, the uncertainty's
    nominal frame) and bounds every vertex of :func:`interaction_volume`'s
    pieces, so it contains their hulls and the whole interaction volume.
    """
    return bounding_box(interaction_volume(pieces, uncertainty, frame), box_frame or frame or Frame.identity())


def cascaded_interaction_box(links: Sequence[UncertainLink], box_frame: Frame | None = None) -> FramedBox:
    """The cuboid approximation of :func:`cascaded_interaction_volume`, aligned with
    ``box_frame`` (default the outermost frame's own axes)."""
    return bounding_box(cascaded_interaction_volume(links), box_frame or Frame.identity())


def bounding_box(pieces: Sequence[ConvexPolyhedron], frame: Frame) -> FramedBox:
    """The smallest box aligned with ``frame`` holding every piece."""
    vs = [p.vertices for p in pieces if not p.is_empty]
    if not vs:
        raise ValueError("expected at least one non-empty piece to bound")
    local = frame.inverse().apply(np.vstack(vs))
    return FramedBox.of(frame, local.min(axis=0), local.max(axis=0))


__all__ = [
    "UncertainLink",
    "Uncertainty",
    "bounding_box",
    "cascaded_interaction_box",
    "cascaded_interaction_volume",
    "interaction_box",
    "interaction_volume",
    "position_volume",
    "rotation_volume",
]
