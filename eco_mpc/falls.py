"""The one fall rule, the same for every controller."""

from __future__ import annotations

import numpy as np

from eco_mpc.state import RobotState

HEIGHT_FRACTION = 0.6
MAX_TILT_DEG = 45.0


def tilt_deg(base_quat_wxyz: np.ndarray) -> float:
    """Angle between the base z axis and the world vertical (deg)."""
    w, x, y, z = base_quat_wxyz / np.linalg.norm(base_quat_wxyz)
    cos_tilt = 1.0 - 2.0 * (x * x + y * y)
    return float(np.degrees(np.arccos(np.clip(cos_tilt, -1.0, 1.0))))


def detect_fall(state: RobotState, nominal_base_height: float) -> str | None:
    """Why the robot has fallen, or None: base under 0.6 of its nominal height, tilt over 45 deg,
    or a non-foot contact with the floor."""
    if not np.all(np.isfinite(state.base_pos)):
        return "non-finite state"
    if state.base_pos[2] < HEIGHT_FRACTION * nominal_base_height:
        return f"base height {state.base_pos[2]:.3f} m < {HEIGHT_FRACTION} x {nominal_base_height:.3f} m"
    tilt = tilt_deg(state.base_quat)
    if tilt > MAX_TILT_DEG:
        return f"tilt {tilt:.1f} deg > {MAX_TILT_DEG:.0f} deg"
    if state.non_foot_contact:
        return "non-foot contact with the floor"
    return None
