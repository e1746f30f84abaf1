"""BRUCE's leg transmission: the motor map and the joint-space torque envelope it implies.

Per leg the five motors b = (b1..b5) drive the joints through a constant linear map q = A b:

    right leg: q_yaw = -b1, q_pitch = (b2 - b3)/2, q_roll = -(b2 + b3)/2, q_knee = -b4, q_ankle = b4 + b5
    left leg:  the same with the knee and ankle signs mirrored (q_knee = b4, q_ankle = -(b4 + b5)).

By virtual work tau_motor = A^T tau_joint, and |tau_motor| <= 10.5 N m (the BEAR peak) gives the
envelope |tau_yaw| <= 10.5, |tau_pitch -+ tau_roll| <= 21, |tau_ankle| <= 10.5,
|tau_ankle - tau_knee| <= 10.5 in joint space. Joint order per leg: yaw, pitch, roll, knee, ankle.
"""

from __future__ import annotations

import numpy as np

from models.bruce_data import MOTOR_PEAK_TORQUE, N_JOINTS


def leg_motor_map(side: str) -> np.ndarray:
    """A (5x5) with q_leg = A b_leg for side 'l' or 'r'."""
    if side not in ("l", "r"):
        raise ValueError(f"side must be 'l' or 'r', got {side!r}")
    s = 1.0 if side == "r" else -1.0
    return np.array([
        [-1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.5, -0.5, 0.0, 0.0],
        [0.0, -0.5, -0.5, 0.0, 0.0],
        [0.0, 0.0, 0.0, -s, 0.0],
        [0.0, 0.0, 0.0, s, s],
    ])


def _block(left: np.ndarray, right: np.ndarray) -> np.ndarray:
    out = np.zeros((10, 10))
    out[:5, :5] = left
    out[5:, 5:] = right
    return out


#: q_legs = MOTOR_MAP @ b for the 10 leg joints in model order (left leg, right leg).
MOTOR_MAP = _block(leg_motor_map("l"), leg_motor_map("r"))
#: tau_motor = MOTOR_MAP.T @ tau_joint; tau_joint = MOTOR_MAP_INV_T @ tau_motor.
MOTOR_MAP_INV_T = np.linalg.inv(MOTOR_MAP.T)
MOTOR_MAP_INV = np.linalg.inv(MOTOR_MAP)


def joint_to_motor_torque(tau_legs: np.ndarray) -> np.ndarray:
    """tau_motor = A^T tau_joint for the 10 leg joints (N m). Accepts (..., 10)."""
    return np.asarray(tau_legs) @ MOTOR_MAP


def joint_to_motor_velocity(qdot_legs: np.ndarray) -> np.ndarray:
    """bdot = A^{-1} qdot for the 10 leg joints (rad/s). Accepts (..., 10)."""
    return np.asarray(qdot_legs) @ MOTOR_MAP_INV.T


def saturate_motor_torque(tau_legs: np.ndarray, peak: float = MOTOR_PEAK_TORQUE) -> np.ndarray:
    """Clip each motor's torque to +-peak and map back to the joints, as the real drives do."""
    # min(max(.)) is np.clip's own ufunc loop, without its Python wrappers (1 kHz on the bench)
    tau_m = np.minimum(np.maximum(joint_to_motor_torque(tau_legs), -peak), peak)
    return tau_m @ MOTOR_MAP_INV_T.T


def torque_envelope(peak: float = MOTOR_PEAK_TORQUE) -> tuple[np.ndarray, np.ndarray]:
    """The leg torque envelope as G tau_legs <= h (20 rows: +-A^T, 10 joints, model order)."""
    g = np.vstack([MOTOR_MAP.T, -MOTOR_MAP.T])
    return g, np.full(20, peak)


def joint_torque_bounds(peak: float = MOTOR_PEAK_TORQUE) -> np.ndarray:
    """The largest |tau| each of the 16 joints can reach alone inside the envelope (N m).

    Arms are servos with their own limit; they get the same figure as a hip yaw.
    """
    per_leg = np.array([peak, 2 * peak, 2 * peak, peak, peak])
    # knee alone: |tau_ankle - tau_knee| <= peak with ankle = 0 gives peak; pitch alone: 2 peak.
    return np.concatenate([per_leg, per_leg, np.full(N_JOINTS - 10, peak)])
