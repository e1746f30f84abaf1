"""Bisection on push magnitude for the largest force survived, on a grid of ``resolution`` newtons.

Assumes survival is monotone in the magnitude (survives below a threshold F*, falls above); the result
F_max = k * resolution is the largest grid force that survived, with (k + 1) * resolution failing or
beyond max_force. Each probe is one call to ``survives(force_n)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class BisectionResult:
    max_survived_n: float
    first_fail_n: float | None  # the weakest failing probe, None when max_force was survived
    at_max_force: bool
    probes: list = field(default_factory=list)  # (force_n, survived) in the order run


def check_bisection(max_force_n: float, resolution_n: float) -> None:
    """ValueError unless max_force_n > 0 (N, finite) and resolution_n in (0, max_force_n]."""
    if not (max_force_n > 0 and math.isfinite(max_force_n)):
        raise ValueError(f"max_force_n={max_force_n:g} N (--max-force) must be a positive, finite force")
    if not (0 < resolution_n <= max_force_n):
        raise ValueError(f"resolution_n={resolution_n:g} N (--resolution) must be in (0, max_force_n="
                         f"{max_force_n:g} N]")


def bisect_max_force(survives, max_force_n: float, resolution_n: float = 1.0,
                     zero_checked: bool = False) -> BisectionResult:
    """Largest survived force in [0, max_force_n] to ``resolution_n``.

    ``survives(0)`` is probed first unless ``zero_checked`` (the caller already knows the robot
    survives without a push); if even 0 N fails the result is 0 with first_fail_n = 0.
    """
    check_bisection(max_force_n, resolution_n)
    probes = []

    def probe(k: int, force: float) -> bool:
        ok = bool(survives(force))
        probes.append((force, ok))
        return ok

    if not zero_checked and not probe(0, 0.0):
        return BisectionResult(0.0, 0.0, False, probes)
    hi_k = int(math.ceil(max_force_n / resolution_n - 1e-9))
    top = min(hi_k * resolution_n, max_force_n)
    if probe(hi_k, top):
        return BisectionResult(top, None, True, probes)
    lo_k = 0
    while hi_k - lo_k > 1:
        mid = (lo_k + hi_k) // 2
        if probe(mid, mid * resolution_n):
            lo_k = mid
        else:
            hi_k = mid
    return BisectionResult(lo_k * resolution_n, min(hi_k * resolution_n, max_force_n), False, probes)
