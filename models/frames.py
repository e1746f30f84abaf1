"""Frame helpers shared by the MJCF and URDF writers: the foot points in the ankle frame.

Rotation maths lives in :mod:`models.rotations`.
"""

from __future__ import annotations

import numpy as np

from models import bruce_data as bd
from models.rotations import rpy_to_matrix

__all__ = ["ankle_rotation_at_zero", "fmt", "foot_point_in_ankle_frame"]


def ankle_rotation_at_zero(side: str) -> np.ndarray:
    """Orientation of ankle_pitch_link in the base frame at q = 0 (leg straight, foot flat)."""
    rot = np.eye(3)
    for joint in bd.JOINTS:
        if joint.name.endswith("_" + side) and joint.name.split("_")[0] in ("hip", "knee", "ankle"):
            rot = rot @ rpy_to_matrix(joint.origin_rpy)
    return rot


def foot_point_in_ankle_frame(side: str, point_flat) -> np.ndarray:
    """A point given in the flat-foot frame (x forward, z up, origin on the ankle axis) expressed in
    the ankle_pitch_link frame. At q = 0 the flat-foot frame is parallel to the base frame."""
    return ankle_rotation_at_zero(side).T @ np.asarray(point_flat, dtype=float)


def fmt(values, digits: int = 12) -> str:
    return " ".join(f"{float(v):.{digits}g}" for v in values)
