"""Range checks for velocity commands, shared by the CLI and the walking controllers."""

from __future__ import annotations

import math

VX_RANGE = (-0.3, 0.3)       # m/s
VY_RANGE = (-0.15, 0.15)     # m/s
YAW_RATE_RANGE = (-0.6, 0.6)  # rad/s


def check_command(vx: float, vy: float, yaw_rate: float) -> None:
    """Raise ValueError naming the component that is non-finite or outside the supported range."""
    for name, value, (lo, hi), unit in (("vx", vx, VX_RANGE, "m/s"), ("vy", vy, VY_RANGE, "m/s"),
                                        ("yaw_rate", yaw_rate, YAW_RATE_RANGE, "rad/s")):
        if not math.isfinite(value):
            raise ValueError(f"command {name} must be finite, got {value}")
        if not (lo <= value <= hi):
            raise ValueError(f"command {name}={value} {unit} is outside the supported range [{lo}, {hi}]")
