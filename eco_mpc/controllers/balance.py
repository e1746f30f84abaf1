"""Standing balance on the whole-body QP: both feet in stance, CoM xy over the support centre, CoM
height held, base level with the yaw it had on reset. Implements the eco_mpc Controller protocol
and sees only the robot's sensors (its base state comes from the leg-kinematics Kalman filter of
:mod:`eco_mpc.controllers.estimation`, both feet in stance)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from eco_mpc.actuator import ActuatorCommand
from eco_mpc.controllers.estimation import BaseStateEstimator, EstimatorConfig
from eco_mpc.controllers.wbc_command import wbc_command
from eco_mpc.state import SensorReadout
from models import bruce_data as bd
from models.rotations import rot_z, yaw_of_quat
from wbc.config import JointFeedbackConfig, WBCConfig, _check_len, _check_range, standing_wbc_config
from wbc.controller import WholeBodyController
from wbc.feedback import JointFeedback
from wbc.targets import WBCTargets


@dataclass
class BalanceConfig:
    """BalanceController settings: CoM xy over the support centre (plus ``com_offset_xy``, m), CoM
    height held at its value on reset (or ``com_height`` m above the mean contact height), base
    level with the yaw of reset. The QP profile defaults to :func:`standing_wbc_config`."""

    wbc: WBCConfig = field(default_factory=standing_wbc_config)
    feedback: JointFeedbackConfig = field(default_factory=JointFeedbackConfig)
    com_offset_xy: tuple = (0.0, 0.0)
    com_height: float | None = None
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)

    def __post_init__(self):
        _check_len("BalanceConfig", "com_offset_xy", self.com_offset_xy, 2)
        _check_range("BalanceConfig", "com_offset_xy", self.com_offset_xy, -0.1, 0.1)
        if self.com_height is not None:
            _check_range("BalanceConfig", "com_height", self.com_height, 0.1, 0.6)


class BalanceController:
    """Double-stance CoM balance through :class:`WholeBodyController`."""

    name = "wbc_balance"

    def __init__(self, robot, config: BalanceConfig | None = None, posture: np.ndarray | None = None):
        self.cfg = config if config is not None else BalanceConfig()
        self.robot = robot
        self.wbc = WholeBodyController(robot, self.cfg.wbc)
        self.feedback = JointFeedback(self.cfg.feedback)
        self.posture = np.asarray(bd.POSES["vendor_stance"] if posture is None else posture, dtype=float).copy()
        if self.posture.shape != (bd.N_JOINTS,):
            raise ValueError(f"BalanceController: posture must have {bd.N_JOINTS} values, got {self.posture.shape}")
        self.targets = None
        self.estimator = BaseStateEstimator(robot, self.cfg.estimator)
        self.privileged = self.estimator.oracle

    def reset(self, state: SensorReadout) -> None:
        """Fix the targets from the state: support centre, CoM height, heading."""
        kin = self.wbc.kin
        q, v = self.estimator.reset(state, kin)
        kin.update(q, v)
        centre = kin.contact_pos.mean(axis=0)
        com = kin.com.copy()
        com[:2] = centre[:2] + np.asarray(self.cfg.com_offset_xy)
        if self.cfg.com_height is not None:
            com[2] = centre[2] + self.cfg.com_height
        self.targets = WBCTargets(contact=np.ones(4, dtype=bool), com=com, posture=self.posture,
                                  base_rot=rot_z(yaw_of_quat(self.estimator.quat)))
        self.wbc.reset_stats()
        self.feedback.reset(state.q, state.qdot)

    def step(self, state: SensorReadout, t: float) -> ActuatorCommand:
        if self.targets is None:
            self.reset(state)
        q, v = self.estimator.predict(state)
        self.wbc.kin.update(q, v)
        self.estimator.correct(self.wbc.kin, v, {"l": True, "r": True})
        sol = self.wbc.solve(q, v, self.targets)
        return wbc_command(sol, state.q, state.qdot, self.feedback)

    def config(self) -> dict:
        fb = self.cfg.feedback
        return {"type": self.name, "wbc": self.cfg.wbc.to_dict(),
                "feedback": {"kp": fb.kp, "kd": fb.kd, "leak": fb.leak},
                "com_offset_xy": list(self.cfg.com_offset_xy), "com_height": self.cfg.com_height,
                "posture": self.posture.tolist()}

    def stats(self) -> dict:
        return self.wbc.stats()

    def estimated_state(self) -> dict:
        return self.estimator.estimate()
