"""The broad phase every check of the path layer shares (thesis IV.7.1).

The coal shapes the checks hand to the narrow phase (the reusable translation
prisms of the movers' pieces, the hulls of grown pieces) and coal's distance
request come from :mod:`lama.spatial.coal_adapter`; two pieces collide when
their penetration depth exceeds :data:`lama.tolerances.OVERLAP_EPS`.
"""

from __future__ import annotations

import numpy as np

from lama.tolerances import OVERLAP_EPS


def overlapping_pairs(lo: np.ndarray, hi: np.ndarray, olo: np.ndarray, ohi: np.ndarray) -> np.ndarray:
    """Pairs (mover piece, obstacle piece) whose bounds overlap by more than
    ``OVERLAP_EPS`` on every axis, ordered by mover piece then obstacle piece."""
    if len(olo) == 0:
        return np.zeros((0, 2), dtype=np.intp)
    ov = np.minimum(hi[:, None, :], ohi[None, :, :]) - np.maximum(lo[:, None, :], olo[None, :, :])
    return np.argwhere(np.all(ov > OVERLAP_EPS, axis=2))


__all__ = ["overlapping_pairs"]
