"""The kinematic backend's compliance and stop forces (quasi-static).

:func:`compliant_velocity`: the least velocity over the complying axes that
keeps every touching contact from closing, a small quadratic programme solved
exactly by active sets (:mod:`lama.sim.kinematic`, "Compliance").
:func:`stop_force`: the least magnitude of a rising contact force at which a
blocked motion ends (its WHILE test, its WITH push, the emergency stop), and
the readings there (:mod:`lama.sim.kinematic`, "Quasi-static force"; thesis
V.3.2).
"""
from __future__ import annotations

from dataclasses import replace
from itertools import combinations
from typing import Mapping

import numpy as np

from lama.sim.protocol import FORCE_EQ_TOL, FORCE_FIELDS, Condition, Forces, thresholds
from lama.tolerances import COMPLIANCE_EPS, DIRECTION_EPS, STOP_FORCE_NUDGE

#: The servo's largest force (newtons) or torque (newton-metres): a stalled
#: motion whose tests never trip ends by TIME at this reading.
MAX_FORCE = 50.0


def compliant_velocity(u: np.ndarray, axes: list[int], walls: list[np.ndarray]) -> np.ndarray | None:
    """The least velocity ``a`` over ``axes`` with ``(u + a) . n >= 0`` for every wall
    normal ``n`` (pointing toward the hand), or None when there is none."""
    tol = COMPLIANCE_EPS * max(1.0, float(np.linalg.norm(u)))
    normals: list[np.ndarray] = []
    for n in walls:
        if not any(float(n @ m) > 1.0 - DIRECTION_EPS for m in normals):
            normals.append(n)
    if all(float((u) @ n) >= -tol for n in normals):
        return np.zeros(3)
    if not axes:
        return None
    best = None
    for size in range(1, min(len(axes), len(normals)) + 1):
        for subset in combinations(range(len(normals)), size):
            A = np.array([[normals[k][c] for c in axes] for k in subset])
            b = np.array([-float(u @ normals[k]) for k in subset])
            x, *_ = np.linalg.lstsq(A, b, rcond=None)
            if np.max(np.abs(A @ x - b)) > tol:
                continue
            a = np.zeros(3)
            a[axes] = x
            if all(float((u + a) @ n) >= -tol for n in normals):
                if best is None or float(a @ a) < float(best @ best):
                    best = a
    return best


# --- the guard as the force rises ---------------------------------------------------------


def _readings(base: Forces, coeffs: Mapping[str, float], lam: float) -> Forces:
    return replace(base, **{k: getattr(base, k) + lam * c for k, c in coeffs.items()})


def stop_force(
    base: Forces,
    coeffs: Mapping[str, float],
    guard: Condition | None,
    pushes: Mapping[str, float],
    emergency: float,
) -> tuple[float | None, Forces]:
    """The least force (magnitude of the rising contact force) at which the motion
    ends, and the readings there; (None, readings at MAX_FORCE) if it never does."""

    watched = ("x", "y", "z", "rx", "ry", "rz") + tuple(k for k in coeffs if k not in ("x", "y", "z", "rx", "ry", "rz"))

    def stops(f: Forces) -> bool:
        if any(abs(getattr(f, k)) >= emergency for k in watched):
            return True
        if guard is not None and not guard.holds(f):
            return True
        return any(abs(getattr(f, k)) >= p for k, p in pushes.items())

    candidates = {0.0, MAX_FORCE}
    tests = thresholds(guard) if guard is not None else ()
    levels = {k: [emergency] for k in coeffs}
    for t in tests:
        fieldname = FORCE_FIELDS[t.force]
        levels.setdefault(fieldname, [emergency]).extend([t.threshold, t.threshold - FORCE_EQ_TOL, t.threshold + FORCE_EQ_TOL])
    for k, p in pushes.items():
        levels.setdefault(k, [emergency]).append(p)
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
