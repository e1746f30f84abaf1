"""The physics back-end interface of the training environment, and the batch read-out it returns.

A back end owns N copies of the plant and advances all of them by one policy step (``decimation``
physics steps) under held PD targets. It evaluates, at EVERY physics step, the bench's actuator law
(:func:`eco_mpc.actuator.actuator_torques` with a leg-only command and the per-joint clamp)

    tau_leg = clip(s * (Kp (q_target - q) + Kd (0 - qdot)), -clamp, +clamp)
    tau_arm = clip(Kp_arm (q_arm0 - q) - Kd_arm qdot, -ARM_TORQUE_LIMIT, +ARM_TORQUE_LIMIT)

(s the motor strength; arm gains, pose and limit from :mod:`models.bruce_data`), with the new target
taking effect ``delay`` physics steps into the policy step. Back ends:
:mod:`rl_bridge.env.batched_mujoco` (MuJoCo on CPU threads, float64, the bench's physics bit for bit)
and :mod:`rl_bridge.env.batched_warp` (MuJoCo Warp, float32, on a CUDA device, or on Warp's CPU
device for checking).
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import numpy as np


@dataclass
class BatchState:
    """The plant of N environments after a policy step (arrays with a leading N axis).

    Conventions follow :class:`eco_mpc.state.GroundTruth`: joints in model order (16), base linear
    velocity in the WORLD frame, base angular velocity and gyro in the BODY frame, quaternions
    (w, x, y, z), contact arrays in ``models.CONTACT_POINTS`` order (toe_l, heel_l, toe_r, heel_r).
    Contacts, sensors and geom positions are those MuJoCo computed at the start of the last physics
    step, exactly as the bench's read-out after ``mj_step``.
    """

    q: np.ndarray               # (N, 16) rad
    qdot: np.ndarray            # (N, 16) rad/s
    base_pos: np.ndarray        # (N, 3) m
    base_quat: np.ndarray       # (N, 4)
    base_lin_vel: np.ndarray    # (N, 3) m/s, world
    base_ang_vel: np.ndarray    # (N, 3) rad/s, body
    imu_gyro: np.ndarray        # (N, 3) rad/s, body
    imu_quat: np.ndarray        # (N, 4)
    point_pos: np.ndarray       # (N, 4, 3) contact sphere centres, world (m)
    contact: np.ndarray         # (N, 4) bool
    contact_force: np.ndarray   # (N, 4, 3) N, floor on the point, world
    non_foot_contact: np.ndarray  # (N,) bool
    self_collisions: np.ndarray   # (N,) int, robot-robot contacts
    tau: np.ndarray             # (N, 16) N m applied on the last physics step


class PhysicsBackend(abc.ABC):
    """N plants stepped together; see the module docstring for the actuator law."""

    num_envs: int
    physics_dt: float
    decimation: int

    @abc.abstractmethod
    def apply_params(self, env_ids: np.ndarray, params: dict) -> None:
        """Set per-env plant parameters (see :mod:`rl_bridge.env.randomization`) for ``env_ids``."""

    @abc.abstractmethod
    def reset_envs(self, env_ids: np.ndarray, joint_pos: np.ndarray, base_quat: np.ndarray) -> np.ndarray:
        """Put envs at rest at the given joints (k, 16) and base orientation (k, 4), feet on the
        floor; return the nominal base height (k,) of each (the fall rule's reference)."""

    @abc.abstractmethod
    def step(self, target_prev: np.ndarray, target: np.ndarray, delay_steps: np.ndarray, kp: np.ndarray,
             kd: np.ndarray, strength: np.ndarray, push_force: np.ndarray, push_steps: int = 1) -> np.ndarray:
        """One policy step of every env. Targets (N, 10) leg joint targets, delay_steps (N,) ints,
        kp/kd (N, 10), strength (N,), push_force (N, 3) world force on the base during the first
        ``push_steps`` physics steps. Returns the leg energy sum_substeps sum_j |tau_j qdot_j| dt per env (J)."""

    @abc.abstractmethod
    def read(self) -> BatchState:
        """The read-out after the last step (or reset)."""

    @abc.abstractmethod
    def add_base_velocity(self, env_ids: np.ndarray, dv_world: np.ndarray, dw_body: np.ndarray) -> None:
        """Velocity kick: add dv (k, 3) m/s (world) and dw (k, 3) rad/s (body) to the base twist."""
