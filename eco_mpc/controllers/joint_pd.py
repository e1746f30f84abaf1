"""A joint PD that holds a pose through the actuator interface (the `stand` controller)."""

from __future__ import annotations

import numpy as np

from eco_mpc.actuator import ActuatorCommand
from eco_mpc.state import SensorReadout


class JointPDController:
    """Holds a joint pose with the actuator interface's 1 kHz PD: tau = Kp (q* - q) - Kd qdot.

    Gains in N m/rad and N m s/rad, one per joint (16) or one per leg joint type (5, both legs).
    """

    name = "stand"

    def __init__(self, pose: np.ndarray, kp, kd):
        self.pose = np.asarray(pose, dtype=float).copy()
        self.kp = _per_joint(kp, "kp")
        self.kd = _per_joint(kd, "kd")
        if self.pose.shape != (16,):
            raise ValueError(f"JointPDController: pose must have 16 joint values, got {self.pose.shape}")

    def reset(self, state: SensorReadout) -> None:
        pass

    def step(self, state: SensorReadout, t: float) -> ActuatorCommand:
        return ActuatorCommand(q_des=self.pose, kp=self.kp, kd=self.kd)

    def config(self) -> dict:
        return {"type": "joint_pd", "pose": self.pose.tolist(), "kp": self.kp.tolist(), "kd": self.kd.tolist()}

    def stats(self) -> dict:
        return {}


def _per_joint(gain, label: str) -> np.ndarray:
    g = np.atleast_1d(np.asarray(gain, dtype=float))
    if g.size == 1:
        g = np.full(16, g.item())
    elif g.size == 5:
        g = np.concatenate([g, g, np.zeros(6)])
    elif g.size == 10:
        g = np.concatenate([g, np.zeros(6)])
    if g.shape != (16,):
        raise ValueError(f"{label}: expected 1, 5, 10 or 16 gains, got {g.size}")
    if np.any(g < 0) or not np.all(np.isfinite(g)):
        raise ValueError(f"{label}: gains must be finite and non-negative, got {g}")
    return g
