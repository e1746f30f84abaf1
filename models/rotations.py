"""Named rotation helpers over Pinocchio's rotation functions: the project's one rotation toolkit.

Conventions: a rotation matrix R maps body (or child) vectors to world (or parent) vectors;
quaternions are (w, x, y, z) with the scalar first, as MuJoCo writes them (Pinocchio stores
(x, y, z, w)); roll-pitch-yaw angles are the URDF's fixed-axis ones, R = Rz(yaw) Ry(pitch) Rx(roll);
angles in rad. Every function takes plain floats or arrays and returns new arrays.

The helpers call Pinocchio (each call 0.2-1 us from Python), which is cheaper than scipy's
``Rotation`` (tens of microseconds) in the 1 kHz loop; the few that only the model writers use
(matrix to quaternion or roll-pitch-yaw) call scipy.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

__all__ = ["jlog3", "log3", "log3_drift", "exp3", "matrix_to_quat_wxyz", "matrix_to_rpy", "quat_multiply_wxyz",
           "quat_wxyz_to_matrix", "quat_wxyz_to_rpy", "rot2", "rot_z", "rpy_to_matrix", "rpy_to_quat_wxyz",
           "skew", "yaw_of_matrix", "yaw_of_quat"]


def _quat(quat_wxyz) -> pin.Quaternion:
    # tolist() gives the same floats as float() of each entry, without a generator per call
    w, x, y, z = quat_wxyz.tolist() if isinstance(quat_wxyz, np.ndarray) else (float(c) for c in quat_wxyz)
    q = pin.Quaternion(w, x, y, z)
    q.normalize()
    return q


def quat_wxyz_to_matrix(quat_wxyz) -> np.ndarray:
    """World-from-body rotation matrix (3x3) of a quaternion (w, x, y, z); the input is normalised."""
    return _quat(quat_wxyz).toRotationMatrix()


def matrix_to_quat_wxyz(rot, canonical: bool = False) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (scipy's Shepperd method); ``canonical``
    picks the sign with w >= 0."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(np.asarray(rot, dtype=float)).as_quat()
    q = np.array([w, x, y, z])
    return -q if canonical and w < 0.0 else q


def quat_multiply_wxyz(a, b) -> np.ndarray:
    """Hamilton product a * b of two quaternions (w, x, y, z): the rotation b, then a."""
    x, y, z, w = (_quat(a) * _quat(b)).coeffs()
    return np.array([w, x, y, z])


def rpy_to_matrix(rpy) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) of (roll, pitch, yaw) in rad (URDF fixed axes)."""
    r, p, y = (float(a) for a in rpy)
    rotate = pin.utils.rotate
    return rotate("z", y) @ rotate("y", p) @ rotate("x", r)


def matrix_to_rpy(rot) -> np.ndarray:
    """(roll, pitch, yaw) in rad with R = Rz(yaw) Ry(pitch) Rx(roll), pitch in [-pi/2, pi/2]
    (scipy's Euler decomposition)."""
    from scipy.spatial.transform import Rotation

    yaw, pitch, roll = Rotation.from_matrix(np.asarray(rot, dtype=float)).as_euler("ZYX")
    return np.array([roll, pitch, yaw])


def quat_wxyz_to_rpy(quat_wxyz) -> np.ndarray:
    """(roll, pitch, yaw) in rad of a quaternion (w, x, y, z) (Pinocchio's decomposition)."""
    return pin.rpy.matrixToRpy(quat_wxyz_to_matrix(quat_wxyz))


def rpy_to_quat_wxyz(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of R = Rz(yaw) Ry(pitch) Rx(roll), with w >= 0."""
    x, y, z, w = pin.Quaternion(pin.rpy.rpyToMatrix(float(roll), float(pitch), float(yaw))).coeffs()
    q = np.array([w, x, y, z])
    return q if w >= 0.0 else -q


def rot_z(yaw: float) -> np.ndarray:
    """Rotation (3x3) by ``yaw`` rad about the z axis."""
    return pin.utils.rotate("z", float(yaw))


def rot2(theta: float) -> np.ndarray:
    """Planar rotation (2x2) by ``theta`` rad: heading-frame xy vectors to world xy."""
    return pin.utils.rotate("z", float(theta))[:2, :2]


def yaw_of_matrix(rot) -> float:
    """Yaw (rad, in (-pi, pi]) of R = Rz(yaw) Ry(pitch) Rx(roll): the heading of the x axis,
    atan2(R_10, R_00).

    Written out in floats, it is bit for bit the yaw of ``pin.rpy.matrixToRpy`` (tested), without
    its 2 us per call in the 1 kHz loop: that takes Eigen's Euler angles, whose first angle is
    atan2(R_10, R_00) + pi when that is negative, and then moves it back by -pi.
    """
    r = rot if isinstance(rot, np.ndarray) else np.asarray(rot, dtype=float)
    a = math.atan2(r[1, 0], r[0, 0])
    return (a + math.pi) - math.pi if a < 0.0 else a


def yaw_of_quat(quat_wxyz) -> float:
    """Yaw (rad) of a quaternion (w, x, y, z), as :func:`yaw_of_matrix`."""
    return float(pin.rpy.matrixToRpy(quat_wxyz_to_matrix(quat_wxyz))[2])


def log3(rot) -> np.ndarray:
    """Rotation vector r (rad, |r| <= pi) with R = exp([r]x)."""
    return pin.log3(rot)


def exp3(rotvec) -> np.ndarray:
    """Rotation matrix exp([r]x) of a rotation vector r (rad)."""
    return pin.exp3(np.asarray(rotvec, dtype=float))


def jlog3(rot) -> np.ndarray:
    """Jacobian of log3 under a right (body-frame) perturbation: for R(t) with Rdot = R [w]x,
    d/dt log3(R) = jlog3(R) w (3x3; the identity at R = I)."""
    return pin.Jlog3(rot)


def log3_drift(rot, w, e=None, out=None) -> np.ndarray:
    """The velocity-product term of d2/dt2 log3(R) for Rdot = R [w]x (body-frame rate w, rad/s):

        d2/dt2 log3(R) = jlog3(R) wdot + log3_drift(R, w),   log3_drift = (d/dt jlog3(R)) w

    (rad/s^2). Pinocchio's Hlog3(R, w) w above |log3(R)| = 1e-3 rad; below, where Pinocchio 4.1's
    Hlog3 is not defined at the identity and off by up to half of the term, the series
    (e x w) x w / 6 (e = log3(R), relative error under 5e-4 there). ``e``: log3(R) if known.
    ``out``: a (3,) float array to write the result into (returned), for a caller that keeps one.
    """
    w = np.asarray(w, dtype=float)
    e = pin.log3(rot) if e is None else e
    if float(e @ e) >= 1e-6:
        return np.matmul(pin.Hlog3(rot, w), w, out=out)
    drift = np.cross(np.cross(e, w), w) / 6.0
    if out is None:
        return drift
    out[:] = drift
    return out


def skew(v) -> np.ndarray:
    """Cross-product matrix [v]x (3x3) with [v]x u = v x u."""
    return pin.skew(np.asarray(v, dtype=float))
