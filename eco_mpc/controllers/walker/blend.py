"""The minimum-jerk blend of the walker's transitions (weight shift, swing-path corrections)."""

from __future__ import annotations


def min_jerk(u: float) -> tuple[float, float, float]:
    """s(u), ds/du, d2s/du2 of s = 10u^3 - 15u^4 + 6u^5 on [0, 1] (u clipped): s goes 0 -> 1 with
    zero rate and curvature at both ends."""
    u = min(max(u, 0.0), 1.0)
    return (10 * u**3 - 15 * u**4 + 6 * u**5, 30 * u**2 - 60 * u**3 + 30 * u**4,
            60 * u - 180 * u**2 + 120 * u**3)
