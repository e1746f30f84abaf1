"""Joint PD around a desired posture integrated from the QP's joint accelerations.

The QP's torques are an inverse-dynamics feed-forward computed on a model that has no joint friction
and a stiff contact; a small joint PD around the QP's own predicted motion absorbs that mismatch
without fighting the QP (the PD is zero when the joints follow the QP's accelerations):

    qdot_des <- (1 - leak) (qdot_des + vdot_j dt) + leak qdot
    q_des    <- (1 - leak) (q_des + qdot_des dt)  + leak q
    tau_j    = tau_qp + Kp (q_des - q) + Kd (qdot_des - qdot)   (evaluated by the actuator at 1 kHz)
"""

from __future__ import annotations

import numpy as np

from models import bruce_data as bd
from wbc.config import JointFeedbackConfig


class JointFeedback:
    """Integrated desired leg posture (model order) and the PD gains to send with it."""

    def __init__(self, config: JointFeedbackConfig):
        self.config = config
        self.q_des = None
        self.qdot_des = None
        n = bd.N_LEG
        self.kp = np.zeros(bd.N_JOINTS)
        self.kd = np.zeros(bd.N_JOINTS)
        self.kp[:n] = config.kp
        self.kd[:n] = config.kd

    @property
    def enabled(self) -> bool:
        return self.config.kp > 0.0 or self.config.kd > 0.0

    def reset(self, q: np.ndarray, qdot: np.ndarray) -> None:
        self.q_des = np.asarray(q, dtype=float).copy()
        self.qdot_des = np.asarray(qdot, dtype=float).copy()

    def update(self, q: np.ndarray, qdot: np.ndarray, qddot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance the desired posture by one tick; all 16-vectors in model order."""
        if self.q_des is None:
            self.reset(q, qdot)
        c = self.config
        a = c.leak
        self.qdot_des = (1.0 - a) * (self.qdot_des + qddot * c.dt) + a * qdot
        self.q_des = (1.0 - a) * (self.q_des + self.qdot_des * c.dt) + a * q
        return self.q_des, self.qdot_des
