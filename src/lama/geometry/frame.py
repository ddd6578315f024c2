"""Frames: rigid transforms, the thesis's AT arrays (II.2.1).

A :class:`Frame` maps coordinates in a child frame to its parent:
``p_parent = R @ p_child + t``.  The thesis stores the same thing as a 4x3 *AT
array* whose first three rows are the child's x, y and z axes in the parent and
whose fourth row is the displacement; :meth:`Frame.at_array` and
:meth:`Frame.from_at_array` convert.  Euler angles follow LANGUAGE.md 3:
``R = Rz(az) @ Ry(ay) @ Rx(ax)``.
"""

from __future__ import annotations

import math
from typing import Iterable

import numpy as np

from lama.tolerances import DEGENERATE_EPS, LENGTH_EPS, ORTHONORMAL_EPS, PERPENDICULAR_PICK


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def rot_x(angle: float) -> np.ndarray:
    """Rotation by ``angle`` radians about x."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """Rotation by ``angle`` radians about y."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """Rotation by ``angle`` radians about z."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_axis(axis: Iterable[float], angle: float) -> np.ndarray:
    """Rotation by ``angle`` about the unit vector ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * kx + (1.0 - math.cos(angle)) * (kx @ kx)


def rotation_between(a: Iterable[float], b: Iterable[float]) -> np.ndarray:
    """The smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    a = np.asarray(a, dtype=float) / np.linalg.norm(a)
    b = np.asarray(b, dtype=float) / np.linalg.norm(b)
    axis = np.cross(a, b)
    s = float(np.linalg.norm(axis))
    c = float(np.clip(np.dot(a, b), -1.0, 1.0))
    if s < DEGENERATE_EPS:
        if c > 0:
            return np.eye(3)
        # Opposite: a half turn about any axis perpendicular to a.
        perp = np.cross(a, [1.0, 0.0, 0.0])
        if np.linalg.norm(perp) < PERPENDICULAR_PICK:
            perp = np.cross(a, [0.0, 1.0, 0.0])
        return rot_axis(perp, math.pi)
    return rot_axis(axis / s, math.atan2(s, c))


class Frame:
    """An immutable rigid transform: rotation ``R`` (3x3) and translation ``t``."""

    __slots__ = ("_r", "_t")

    def __init__(self, rotation: Iterable = None, translation: Iterable = None, *, check: bool = True):
        r = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
        t = np.zeros(3) if translation is None else np.asarray(translation, dtype=float)
        if r.shape != (3, 3) or t.shape != (3,):
            raise ValueError(f"expected a 3x3 rotation and a 3-vector, got {r.shape} and {t.shape}")
        if check and (
            np.abs(r.T @ r - np.eye(3)).max() > ORTHONORMAL_EPS or np.linalg.det(r) < 0
        ):
            raise ValueError("expected a proper orthonormal rotation matrix")
        object.__setattr__(self, "_r", _readonly(r))
        object.__setattr__(self, "_t", _readonly(t))

    def __setattr__(self, name, value):
        raise AttributeError("Frame is immutable")

    # --- constructors -------------------------------------------------------
    @classmethod
    def identity(cls) -> "Frame":
        return cls()

    @classmethod
    def from_offset_angles(cls, offset=(0.0, 0.0, 0.0), angles=(0.0, 0.0, 0.0)) -> "Frame":
        """LINK's ``(OFFSET dx dy dz) (ANGLES ax ay az)``: R = Rz(az) Ry(ay) Rx(ax)."""
        ax, ay, az = (float(a) for a in angles)
        return cls(rot_z(az) @ rot_y(ay) @ rot_x(ax), offset, check=False)

    @classmethod
    def translation_only(cls, offset) -> "Frame":
        return cls(None, offset, check=False)

    @classmethod
    def from_matrix(cls, m) -> "Frame":
        """From a 4x4 homogeneous matrix (column-vector convention)."""
        m = np.asarray(m, dtype=float)
        return cls(m[:3, :3], m[:3, 3])

    @classmethod
    def from_at_array(cls, at) -> "Frame":
        """From the thesis's 4x3 AT array: rows 1-3 the axes, row 4 the displacement."""
        at = np.asarray(at, dtype=float)
        if at.shape != (4, 3):
            raise ValueError(f"expected a 4x3 AT array, got shape {at.shape}")
        return cls(at[:3].T, at[3])

    # --- views ----------------------------------------------------------------
    @property
    def rotation(self) -> np.ndarray:
        return self._r

    @property
    def translation(self) -> np.ndarray:
        return self._t

    def axis(self, i: int) -> np.ndarray:
        """The child's i-th axis (0=x, 1=y, 2=z) in the parent."""
        return self._r[:, i]

    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous matrix."""
        m = np.eye(4)
        m[:3, :3] = self._r
        m[:3, 3] = self._t
        return m

    def matrix3x4(self) -> np.ndarray:
        """The 3x4 affine matrix [R | t]."""
        return np.hstack([self._r, self._t[:, None]])

    def at_array(self) -> np.ndarray:
        """The thesis's AT array: the axes as rows, then the displacement."""
        return np.vstack([self._r.T, self._t[None, :]])

    def angles(self) -> tuple[float, float, float]:
        """Euler angles (ax, ay, az) with R = Rz(az) Ry(ay) Rx(ax), ay in [-pi/2, pi/2]."""
        r = self._r
        cy = math.hypot(r[0, 0], r[1, 0])
        ay = math.atan2(-r[2, 0], cy)  # well conditioned, unlike asin near +-pi/2
        if cy > DEGENERATE_EPS:
            ax = math.atan2(r[2, 1], r[2, 2])
            az = math.atan2(r[1, 0], r[0, 0])
        else:  # gimbal lock: put the whole rotation about z into az, ax = 0
            ax = 0.0
            az = math.atan2(-r[0, 1], r[1, 1])
        return (ax, ay, az)

    # --- algebra --------------------------------------------------------------
    def compose(self, other: "Frame") -> "Frame":
        """``self @ other``: first ``other``, then ``self`` (child of a child)."""
        return Frame(self._r @ other._r, self._r @ other._t + self._t, check=False)

    __matmul__ = compose

    def inverse(self) -> "Frame":
        return Frame(self._r.T, -(self._r.T @ self._t), check=False)

    def apply(self, points) -> np.ndarray:
        """Points (3,) or (n, 3) from the child frame to the parent."""
        p = np.asarray(points, dtype=float)
        return p @ self._r.T + self._t

    def apply_direction(self, directions) -> np.ndarray:
        """Directions (3,) or (n, 3): rotated, not translated."""
        return np.asarray(directions, dtype=float) @ self._r.T

    def is_close(self, other: "Frame", tol: float = LENGTH_EPS) -> bool:
        """Whether every entry of the rotations and of the translations (metres)
        differs by at most ``tol``."""
        return bool(
            np.abs(self._r - other._r).max() <= tol and np.abs(self._t - other._t).max() <= tol
        )

    def __eq__(self, other) -> bool:
        if not isinstance(other, Frame):
            return NotImplemented
        return bool(np.array_equal(self._r, other._r) and np.array_equal(self._t, other._t))

    def __hash__(self) -> int:
        return hash((self._r.tobytes(), self._t.tobytes()))

    def __repr__(self) -> str:
        ax, ay, az = self.angles()
        t = ", ".join(f"{v:.6g}" for v in self._t)
        return f"Frame(offset=({t}), angles=({ax:.6g}, {ay:.6g}, {az:.6g}))"
