"""Small frame helpers shared by the MJCF and URDF writers: rotations and the foot points."""

from __future__ import annotations

import numpy as np

from models import bruce_data as bd


def rpy_to_matrix(rpy) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def quat_wxyz_to_matrix(quat) -> np.ndarray:
    """World-from-body rotation matrix of a quaternion (w, x, y, z); the input is normalised."""
    quat = np.asarray(quat, dtype=float)
    w, x, y, z = (quat / np.linalg.norm(quat)).tolist()
    return unit_quat_matrix(w, x, y, z)


def unit_quat_matrix(w: float, x: float, y: float, z: float) -> np.ndarray:
    """Rotation matrix of a unit quaternion given as floats (scalar math: cheaper than arrays of 4,
    which matters in the 1 kHz loop; scipy's Rotation costs tens of microseconds per call)."""
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat_wxyz(rot: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(rot).as_quat()
    return np.array([w, x, y, z])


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
