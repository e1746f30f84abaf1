"""Batched (N environments) ECO observations, numerically the same as ``ObservationBuilder(ECO_SPEC)``.

Actor frame (40 values, ECO_SPEC order), every row clipped to +-18:

    [sin, cos](2 pi t / 0.55), (vx, vy, yaw_rate) * (2, 2, 1), (q - q0) * 1, qdot * 0.05,
    previous action, gyro * 1, (roll, pitch) of the IMU quaternion (ZYX convention).

The actor input is the last 15 frames, oldest first, zeros at reset (600 values).

Critic frame (65 values, noise-free, privileged), 3 frames, oldest first (195 values):

    [0:40]   the actor frame of the true state
    [40:43]  base linear velocity, body frame * 2            [43]     yaw (rad)
    [44:47]  push force on the base (N) / 100                [47:50]  last velocity kick (m/s, m/s, rad/s)
    [50]     floor friction                                 [51]     payload (kg)
    [52:55]  COM displacement (m) * 10                       [55]     motor strength
    [56:58]  gait stance mask (left, right)                  [58:60]  foot contact flags (left, right)
    [60]     base height (m)                                [61:63]  foot heights above the floor (m) * 10
    [63]     mean Kp factor                                 [64]     mean Kd factor
"""

from __future__ import annotations

import numpy as np

from rl_bridge.observations import ECO_GAIT_PERIOD, ECO_SPEC

ACTOR_FRAME = ECO_SPEC.frame_size  # 40
CRITIC_FRAME = 65
_SCALE = np.concatenate([t.scale_vector() for t in ECO_SPEC.terms])


def quat_to_matrix_batch(quat: np.ndarray) -> np.ndarray:
    """(N, 3, 3) world-from-body rotations of (N, 4) quaternions (w, x, y, z), normalised first."""
    qn = quat / np.linalg.norm(quat, axis=-1, keepdims=True)
    w, x, y, z = qn[..., 0], qn[..., 1], qn[..., 2], qn[..., 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def quat_to_rpy_batch(quat: np.ndarray) -> np.ndarray:
    """(N, 3) ZYX angles (roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll), as quat_to_rpy."""
    r = quat_to_matrix_batch(quat)
    roll = np.arctan2(r[:, 2, 1], r[:, 2, 2])
    pitch = np.arcsin(np.clip(-r[:, 2, 0], -1.0, 1.0))
    yaw = np.arctan2(r[:, 1, 0], r[:, 0, 0])
    return np.stack([roll, pitch, yaw], -1)


def eco_frames(t: np.ndarray, command: np.ndarray, q_leg: np.ndarray, qdot_leg: np.ndarray,
               last_action: np.ndarray, gyro: np.ndarray, roll_pitch: np.ndarray, q0_leg: np.ndarray,
               period: float = ECO_GAIT_PERIOD, clip: float = ECO_SPEC.clip) -> np.ndarray:
    """(N, 40) ECO frames from batched inputs (t (N,) s since reset, the rest (N, k))."""
    phase = 2.0 * np.pi * t / period
    raw = np.concatenate([np.sin(phase)[:, None], np.cos(phase)[:, None], command, q_leg - q0_leg, qdot_leg,
                          last_action, gyro, roll_pitch], axis=1) * _SCALE
    return np.clip(raw, -clip, clip)


class FrameHistory:
    """(N, H, F) frame stacks, oldest first, zero-filled at reset."""

    def __init__(self, num_envs: int, history: int, frame_size: int):
        self.buffer = np.zeros((num_envs, history, frame_size))

    def reset(self, env_ids: np.ndarray) -> None:
        self.buffer[env_ids] = 0.0

    def push(self, frames: np.ndarray) -> np.ndarray:
        """Append the newest frame of every env; return the flat (N, H * F) inputs."""
        self.buffer[:, :-1] = self.buffer[:, 1:]
        self.buffer[:, -1] = frames
        return self.buffer.reshape(self.buffer.shape[0], -1).copy()
