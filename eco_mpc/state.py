"""The simulator's state read-out: the only thing a controller sees of the plant."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class RobotState:
    """One sample of the robot, taken after a physics step.

    Joint vectors are in the model joint order (``models.JOINT_NAMES``: left leg, right leg, right
    arm, left arm). Contact arrays follow ``models.CONTACT_POINTS`` (left toe, left heel, right toe,
    right heel).

    Attributes:
        t: simulated time (s).
        q, qdot: joint positions (rad) and velocities (rad/s), shape (16,).
        base_pos: pelvis (base_link) origin in the world (m), shape (3,).
        base_quat: base orientation, world from body, (w, x, y, z).
        base_lin_vel: base origin velocity in the WORLD frame (m/s).
        base_ang_vel: base angular velocity in the BODY frame (rad/s).
        imu_gyro: gyro reading, body frame (rad/s), noise included if configured.
        imu_acc: accelerometer reading, body frame (m/s^2), gravity included.
        imu_quat: orientation estimate (w, x, y, z), noise included if configured.
        contact: bool (4,), True where that toe/heel sphere touches the floor.
        contact_force: (4, 3) force the floor exerts on each point, world frame (N).
        tau: torques the actuators applied on the previous step, shape (16,) (N m).
        non_foot_contact: True when any geom other than a toe/heel sphere touches the floor.
    """

    t: float
    q: np.ndarray
    qdot: np.ndarray
    base_pos: np.ndarray
    base_quat: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    imu_gyro: np.ndarray
    imu_acc: np.ndarray
    imu_quat: np.ndarray
    contact: np.ndarray
    contact_force: np.ndarray
    tau: np.ndarray
    non_foot_contact: bool = False
