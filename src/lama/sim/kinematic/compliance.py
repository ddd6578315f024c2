"""The kinematic backend's compliance and stop forces (quasi-static).

:func:`compliant_velocity`: the least velocity over the complying axes that
keeps every touching contact from closing, a small quadratic programme solved
exactly by active sets (:mod:`lama.sim.kinematic`, "Compliance").
:func:`least_correction`: the least correction of the complying axes that
keeps linearised contacts open (the hand turning while it complies).
:func:`jam_wrench`: the reading per unit force at a jam (the driven axes
resisted, the complying ones at their commanded force).
:func:`stop_force`: the least magnitude of a rising contact force at which a
blocked motion ends (its WHILE test, its WITH push, the emergency stop), and
the readings there (:mod:`lama.sim.kinematic`, "Quasi-static force"; thesis
V.3.2).
"""
from __future__ import annotations

from dataclasses import replace
import math
from itertools import combinations
from typing import Mapping

import numpy as np
from scipy.optimize import nnls

from lama.sim.protocol import FORCE_EQ_TOL, FORCE_FIELDS, Condition, Forces, thresholds
from lama.tolerances import COMPLIANCE_EPS, DIRECTION_EPS, STOP_FORCE_NUDGE

#: The servo's largest force (newtons) or torque (newton-metres): a stalled
#: motion whose tests never trip ends by TIME at this reading.
MAX_FORCE = 50.0
#: The jam's contact forces (:func:`jam_wrench`): the ridge (relative to the
#: unit-scaled equations) that picks the least forces among those that hold the
#: motion, and the residual within which they hold it (the ridge's own bias on
#: a unit equation is about the ridge times the forces, far below this).
JAM_RIDGE = 1e-10
JAM_RESIDUAL = 1e-6
#: Least-distance programming (:func:`least_correction`): a residual's last
#: component within this of 0 means the constraints are inconsistent, and an
#: answer may miss a unit-scaled row by this (relative to the largest right-hand
#: side, at least 1).
LDP_EPS = 1e-12


def compliant_velocity(u: np.ndarray, axes: list[int], walls: list[np.ndarray],
                       floors: list[float] | None = None) -> np.ndarray | None:
    """The least velocity ``a`` over ``axes`` with ``(u + a) . n >= f`` for every wall
    normal ``n`` (pointing toward the hand) and its floor ``f`` (``floors``; 0 for
    a wall that stands still, the wall's own velocity along ``n`` for one that
    moves), or None when there is none."""
    tol = COMPLIANCE_EPS * max(1.0, float(np.linalg.norm(u)))
    floors = [0.0] * len(walls) if floors is None else list(floors)
    normals: list[np.ndarray] = []
    levels: list[float] = []
    for n, f in zip(walls, floors):
        same = next((k for k, m in enumerate(normals) if float(n @ m) > 1.0 - DIRECTION_EPS), None)
        if same is None:
            normals.append(n)
            levels.append(float(f))
        else:
            levels[same] = max(levels[same], float(f))
    if all(float(u @ n) - f >= -tol for n, f in zip(normals, levels)):
        return np.zeros(3)
    if not axes:
        return None
    best = None
    for size in range(1, min(len(axes), len(normals)) + 1):
        for subset in combinations(range(len(normals)), size):
            A = np.array([[normals[k][c] for c in axes] for k in subset])
            b = np.array([levels[k] - float(u @ normals[k]) for k in subset])
            x, *_ = np.linalg.lstsq(A, b, rcond=None)
            if np.max(np.abs(A @ x - b)) > tol:
                continue
            a = np.zeros(3)
            a[axes] = x
            if all(float((u + a) @ n) - f >= -tol for n, f in zip(normals, levels)):
                if best is None or float(a @ a) < float(best @ best):
                    best = a
    return best


def least_correction(G: np.ndarray, h: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray | None:
    """The least ``x`` (``sum weights_j x_j^2``, default Euclidean) with ``G x >= h``,
    or None when no ``x`` satisfies it.

    Least-distance programming by non-negative least squares (Lawson and
    Hanson, *Solving Least Squares Problems*, ch. 23): with ``E = [G^T; h^T]`` and
    ``f = (0, ..., 0, 1)``, the residual ``r = E u - f`` of the least ``|E u - f|``
    over ``u >= 0`` is 0 exactly when the constraints are inconsistent, and
    otherwise ``x = -r[:n] / r[n]``.  Each row is scaled to unit norm first, and
    the answer is checked against the rows to within :data:`LDP_EPS` of their scale.
    """
    G = np.asarray(G, dtype=float)
    h = np.asarray(h, dtype=float)
    m, n = G.shape
    if m == 0:
        return np.zeros(n)
    scale = np.ones(n) if weights is None else 1.0 / np.sqrt(np.asarray(weights, dtype=float))
    Gs = G * scale  # x = scale * y: the least |y| is the least weighted x
    norms = np.linalg.norm(Gs, axis=1)
    keep = norms > 0.0
    if np.any(h[~keep] > 0.0):
        return None  # a row 0 >= h > 0
    Gs, hs = Gs[keep] / norms[keep, None], h[keep] / norms[keep]
    if Gs.shape[0] == 0:
        return np.zeros(n)
    E = np.vstack([Gs.T, hs[None, :]])
    f = np.zeros(n + 1)
    f[n] = 1.0
    u, _ = nnls(E, f, maxiter=50 * (n + 1 + Gs.shape[0]))
    r = E @ u - f
    if abs(r[n]) <= LDP_EPS:
        return None
    y = -r[:n] / r[n]
    if np.any(Gs @ y < hs - LDP_EPS * max(1.0, float(np.max(np.abs(hs))))):
        return None
    return y * scale


def jam_wrench(rows: list[np.ndarray], drive: np.ndarray, comply: list[int]) -> np.ndarray | None:
    """The reading at a jam per unit of its rising force, or None when the contacts
    cannot hold the motion so.

    ``rows``: each touching contact's reading per unit of its (compressive)
    force, the wrench the hand exerts (fx fy fz tx ty tz about the hand's
    origin); ``drive``: the driven axes' velocity over the same components (the
    power row); ``comply``: the components whose axes comply.  The contact
    forces ``l >= 0`` are the least that hold the complying axes at their
    commanded force (their components 0: what they hold besides is the base's)
    and resist the drive with unit power, ``sum l_i rows_i . drive = 1`` (a
    non-negative least-squares problem, each equation scaled to unit norm, with a
    ridge of :data:`JAM_RIDGE` picking the least forces where several hold it).
    The reading is scaled so that the largest driven component is 1: the force
    rises on the driven axes, the complying ones stay at their commanded force,
    the held ones (neither) carry what the contacts put on them.  By Farkas's
    lemma such forces exist whenever no complying velocity frees the motion
    (:func:`compliant_velocity` found none), as at a jam.
    """
    if not rows:
        return None
    norm = float(np.linalg.norm(drive))
    if norm == 0.0:
        return None
    M = np.array(rows, dtype=float).T  # 6 x m
    eqs = [M[c] for c in comply] + [(drive / norm) @ M]
    rhs = [0.0] * len(comply) + [1.0]
    A, b = [], []
    for row, r in zip(eqs, rhs):
        scale = float(np.linalg.norm(row))
        if scale == 0.0:
            if r != 0.0:
                return None
            continue
        A.append(row / scale)
        b.append(r / scale)
    A = np.array(A)
    m = A.shape[1]
    lam, _res = nnls(np.vstack([A, math.sqrt(JAM_RIDGE) * np.eye(m)]), np.concatenate([b, np.zeros(m)]))
    if np.max(np.abs(A @ lam - np.array(b))) > JAM_RESIDUAL:
        return None
    wrench = M @ lam
    driven = [k for k in range(6) if drive[k] != 0.0]
    top = max(abs(float(wrench[k])) for k in driven)
    if top <= 0.0:
        return None
    out = wrench / top
    out[list(comply)] = 0.0
    return out


# --- the guard as the force rises ---------------------------------------------------------


def _readings(base: Forces, coeffs: Mapping[str, float], lam: float) -> Forces:
    return replace(base, **{k: getattr(base, k) + lam * c for k, c in coeffs.items()})


#: The readings that are torques (newton-metres): the emergency stop bounds them
#: by its torque bound (:attr:`lama.sim.protocol.MotionCommand.torque_bound`).
TORQUES = frozenset(("rx", "ry", "rz", "vrx", "vry", "vrz"))


def stop_force(
    base: Forces,
    coeffs: Mapping[str, float],
    guard: Condition | None,
    pushes: Mapping[str, float],
    emergency: float,
    emergency_torque: float | None = None,
) -> tuple[float | None, Forces]:
    """The least force (magnitude of the rising contact force) at which the motion
    ends, and the readings there; (None, readings at MAX_FORCE) if it never does.

    The emergency stop bounds the wrist's readings and those of the axes the
    force rises on (``coeffs``), forces by ``emergency`` and torques
    (:data:`TORQUES`) by ``emergency_torque`` (None: ``emergency``'s number)."""

    torque_bound = emergency if emergency_torque is None else emergency_torque
    watched = ("x", "y", "z", "rx", "ry", "rz") + tuple(k for k in coeffs if k not in ("x", "y", "z", "rx", "ry", "rz"))

    def bound(k: str) -> float:
        return torque_bound if k in TORQUES else emergency

    def stops(f: Forces) -> bool:
        if any(abs(getattr(f, k)) >= bound(k) for k in watched):
            return True
        if guard is not None and not guard.holds(f):
            return True
        return any(abs(getattr(f, k)) >= p for k, p in pushes.items())

    candidates = {0.0, MAX_FORCE}
    tests = thresholds(guard) if guard is not None else ()
    levels = {k: [bound(k)] for k in coeffs}
    for t in tests:
        fieldname = FORCE_FIELDS[t.force]
        levels.setdefault(fieldname, [bound(fieldname)]).extend(
            [t.threshold, t.threshold - FORCE_EQ_TOL, t.threshold + FORCE_EQ_TOL])
    for k, p in pushes.items():
        levels.setdefault(k, [bound(k)]).append(p)
    for k, c in coeffs.items():
        if c == 0.0:
            continue
        b = getattr(base, k)
        for level in levels.get(k, ()):
            for target in (level, -level):
                lam = (target - b) / c
                if 0.0 <= lam <= MAX_FORCE:
                    candidates.add(lam)
                    candidates.add(min(MAX_FORCE, lam * (1.0 + STOP_FORCE_NUDGE) + STOP_FORCE_NUDGE))
    for lam in sorted(candidates):
        f = _readings(base, coeffs, lam)
        if stops(f):
            return lam, f
    return None, _readings(base, coeffs, MAX_FORCE)
