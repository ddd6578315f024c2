"""Intervals for success rates (``lama verify``, docs/verify.md).

- :func:`wilson`: Wilson's score interval for a proportion (E. B. Wilson, 1927),
  which stays inside [0, 1] and is honest at 0/n and n/n, where the normal
  approximation collapses to a point;
- :func:`newcombe`: the hybrid score interval for the difference of two
  independent proportions (R. G. Newcombe, 1998, method 10): each rate's
  Wilson interval combined by the square-and-add rule.

``z`` is the normal quantile of the two-sided level: 1.96 for 95 %.
"""

from __future__ import annotations

import math

#: The normal quantile of a two-sided 95 % interval.
Z95 = 1.959963984540054


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson's score interval for ``k`` successes in ``n`` trials ((0, 1) when
    ``n`` is 0: nothing is known)."""
    if not 0 <= k <= n:
        raise ValueError(f"expected 0 <= k <= n, found k={k}, n={n}")
    if n == 0:
        return 0.0, 1.0
    p = k / n
    d = 1.0 + z * z / n
    c = (p + z * z / (2.0 * n)) / d
    h = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def newcombe(k1: int, n1: int, k2: int, n2: int, z: float = Z95) -> tuple[float, float, float]:
    """``(p1 - p2, lower, upper)``: the difference of two rates and Newcombe's
    hybrid score interval for it (method 10)."""
    p1 = k1 / n1 if n1 else 0.0
    p2 = k2 / n2 if n2 else 0.0
    l1, u1 = wilson(k1, n1, z)
    l2, u2 = wilson(k2, n2, z)
    d = p1 - p2
    lower = d - math.sqrt((p1 - l1) ** 2 + (u2 - p2) ** 2)
    upper = d + math.sqrt((u1 - p1) ** 2 + (p2 - l2) ** 2)
    return d, max(-1.0, lower), min(1.0, upper)


__all__ = ["Z95", "newcombe", "wilson"]
