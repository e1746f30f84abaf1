"""What the plant gives out, split by who may read it.

- :class:`SensorReadout` is what BRUCE senses: joint encoders, the IMU, and the motor drivers' torque
  read-back, each with its noise, bias and latency (:mod:`eco_mpc.sensors`). It is the only thing a
  controller receives.
- :class:`GroundTruth` is the simulator's exact state: base pose and twist, contact flags and forces.
  Only the bench reads it (meters, fall rule, recorder, viewer, push triggers). A controller sees it
  only in a labelled privileged ablation (``SensorReadout.truth``), never by default.

Joint vectors are in the model joint order (``models.JOINT_NAMES``: left leg, right leg, right arm,
left arm). Contact arrays follow ``models.CONTACT_POINTS`` (left toe, left heel, right toe, right heel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GroundTruth:
    """The plant's exact state after a physics step (bench side only).

    Attributes:
        t: simulated time (s).
        q, qdot: joint positions (rad) and velocities (rad/s), shape (16,).
        base_pos: pelvis (base_link) origin in the world (m), shape (3,).
        base_quat: base orientation, world from body, (w, x, y, z).
        base_lin_vel: base origin velocity in the WORLD frame (m/s).
        base_ang_vel: base angular velocity in the BODY frame (rad/s).
        contact: bool (4,), True where that toe/heel sphere touches the floor.
        contact_force: (4, 3) force the floor exerts on each point, world frame (N).
        tau: torques the actuators applied on the previous step, shape (16,) (N m).
        non_foot_contact: True when any geom other than a toe/heel sphere touches the floor.

    ``contact``, ``contact_force`` and ``non_foot_contact`` are None in a truth taken without the
    contact read-out (``Simulator.step(command, contacts=False)``: the runner's steps on which
    nothing reads them).
    """

    t: float
    q: np.ndarray
    qdot: np.ndarray
    base_pos: np.ndarray
    base_quat: np.ndarray
    base_lin_vel: np.ndarray
    base_ang_vel: np.ndarray
    contact: np.ndarray | None
    contact_force: np.ndarray | None
    tau: np.ndarray
    non_foot_contact: bool | None = False


@dataclass(frozen=True)
class SensorReadout:
    """One sample of BRUCE's own sensors, as a controller receives it.

    Attributes:
        t: controller clock (s), the simulated time of the sample.
        q, qdot: joint encoder positions (rad) and velocities (rad/s), shape (16,).
        imu_gyro: gyro rate, body frame (rad/s).
        imu_acc: accelerometer specific force, body frame (m/s^2): a_body - g, so (0, 0, 9.81) at rest.
        imu_quat: the IMU board's orientation estimate, world from body, (w, x, y, z).
        tau: joint torques read back from the motor drivers (current times torque constant), (16,) N m.
        truth: the ground truth, present ONLY in a privileged ablation (the bench labels such runs).
    """

    t: float
    q: np.ndarray
    qdot: np.ndarray
    imu_gyro: np.ndarray
    imu_acc: np.ndarray
    imu_quat: np.ndarray
    tau: np.ndarray
    truth: GroundTruth | None = None

    def require_truth(self, who: str) -> GroundTruth:
        """The ground truth, or a clear error: ``who`` needs privileged state the bench did not grant."""
        if self.truth is None:
            raise RuntimeError(f"{who} needs privileged ground truth, which a controller only receives in a "
                               "labelled privileged ablation (the controller must set privileged = True)")
        return self.truth


def readout_with_truth(*, t: float, q, qdot, imu_gyro, imu_acc, imu_quat, tau, **truth_fields) -> SensorReadout:
    """A readout with its ground truth attached (as a privileged ablation receives it), from the
    fields of both records at once: the sensor channels, and ``base_pos``, ``base_quat``,
    ``base_lin_vel``, ``base_ang_vel``, ``contact``, ``contact_force`` (and ``non_foot_contact``) for
    the truth, whose joints and torques are the readout's. For tests and offline tools."""
    truth = GroundTruth(t=t, q=np.asarray(q, dtype=float), qdot=np.asarray(qdot, dtype=float),
                        tau=np.asarray(tau, dtype=float), **truth_fields)
    return SensorReadout(t=t, q=truth.q, qdot=truth.qdot, imu_gyro=np.asarray(imu_gyro, dtype=float),
                         imu_acc=np.asarray(imu_acc, dtype=float), imu_quat=np.asarray(imu_quat, dtype=float),
                         tau=truth.tau, truth=truth)
