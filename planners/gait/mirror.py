"""The sagittal mirror (reflection y -> -y) of gait quantities: the map that turns a left-stance step
into the right-stance step that follows it.

Gait coordinates are x = (base position (3), base roll-pitch-yaw (3), 10 leg joints in model order).
Under the reflection, positions map (x, y, z) -> (x, -y, z); roll and yaw change sign, pitch keeps it
(S Rz(y) Ry(p) Rx(r) S = Rz(-y) Ry(p) Rx(-r) with S = diag(1, -1, 1), exactly); the two legs swap,
with hip yaw and hip roll negated (their axes are +z and +x on both legs) and pitch, knee and ankle
kept. Rates map with the same signs; forces are polar vectors; the four contact points
(toe_l, heel_l, toe_r, heel_r) swap sides.
"""

from __future__ import annotations

import numpy as np

#: per leg (yaw, pitch, roll, knee, ankle)
LEG_SIGN = np.array([-1.0, 1.0, -1.0, 1.0, 1.0])
BASE_SIGN = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
POLAR_SIGN = np.array([1.0, -1.0, 1.0])
#: contact point order toe_l, heel_l, toe_r, heel_r -> its mirror image's index
POINT_SWAP = np.array([2, 3, 0, 1])
LEG_SWAP = np.r_[np.arange(5, 10), np.arange(0, 5)]


def leg_matrix() -> np.ndarray:
    """Signed permutation P (10 x 10) with mirrored legs = P legs (model order, left leg first)."""
    p = np.zeros((10, 10))
    p[np.arange(10), LEG_SWAP] = np.r_[LEG_SIGN, LEG_SIGN]
    return p


def coordinate_matrix() -> np.ndarray:
    """Signed permutation M (16 x 16) of the gait coordinates (base position, rpy, legs); M M = I."""
    m = np.zeros((16, 16))
    m[:6, :6] = np.diag(BASE_SIGN)
    m[6:, 6:] = leg_matrix()
    return m


def mirror_legs(values: np.ndarray) -> np.ndarray:
    """Mirror (..., 10) leg joint values (angles, rates, torques)."""
    return np.asarray(values)[..., LEG_SWAP] * np.r_[LEG_SIGN, LEG_SIGN]


def mirror_coordinates(x: np.ndarray, shift: float = 0.0) -> np.ndarray:
    """Mirror (..., 16) gait coordinates and move the base forward by ``shift`` (m); rates: shift 0."""
    out = np.asarray(x) @ coordinate_matrix().T
    out[..., 0] += shift
    return out


def mirror_points(points: np.ndarray, shift: float = 0.0) -> np.ndarray:
    """Mirror (..., 4, 3) per-contact-point vectors (positions with ``shift``, or forces, velocities)."""
    out = np.asarray(points)[..., POINT_SWAP, :] * POLAR_SIGN
    out[..., 0] += shift
    return out


def mirror_vectors(v: np.ndarray, shift: float = 0.0) -> np.ndarray:
    """Mirror (..., 3) polar vectors (a CoM position with ``shift``; velocities, forces with 0)."""
    out = np.asarray(v) * POLAR_SIGN
    out[..., 0] += shift
    return out
