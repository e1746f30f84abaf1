"""The one fall rule, the same for every controller."""

from __future__ import annotations

import math

from eco_mpc.state import GroundTruth

HEIGHT_FRACTION = 0.6
MAX_TILT_DEG = 45.0
# the tilt test on the quaternion: cos(tilt) = 1 - 2 (x^2 + y^2) for a unit quaternion
_COS_MAX_TILT = math.cos(math.radians(MAX_TILT_DEG))


def tilt_deg(base_quat_wxyz) -> float:
    """Angle between the base z axis and the world vertical (deg)."""
    w, x, y, z = (float(v) for v in base_quat_wxyz)
    n2 = w * w + x * x + y * y + z * z
    cos_tilt = 1.0 - 2.0 * (x * x + y * y) / n2
    return math.degrees(math.acos(min(1.0, max(-1.0, cos_tilt))))


def detect_fall(state: GroundTruth, nominal_base_height: float) -> str | None:
    """Why the robot has fallen, or None: base under 0.6 of its nominal height, tilt over 45 deg,
    or a non-foot contact with the floor. Called every 1 kHz step, so it works on plain floats."""
    px, py, pz = (float(v) for v in state.base_pos)
    if not (math.isfinite(px) and math.isfinite(py) and math.isfinite(pz)):
        return "non-finite state"
    if pz < HEIGHT_FRACTION * nominal_base_height:
        return f"base height {pz:.3f} m < {HEIGHT_FRACTION} x {nominal_base_height:.3f} m"
    w, x, y, z = (float(v) for v in state.base_quat)
    n2 = w * w + x * x + y * y + z * z
    if not math.isfinite(n2) or 1.0 - 2.0 * (x * x + y * y) / n2 < _COS_MAX_TILT:
        return f"tilt {tilt_deg(state.base_quat):.1f} deg > {MAX_TILT_DEG:.0f} deg"
    if state.non_foot_contact:
        return "non-foot contact with the floor"
    return None
