"""Whole-body QP control of BRUCE: TSID-style inverse dynamics on the Pinocchio model.

    wbc = WholeBodyController(robot, WBCConfig())
    sol = wbc.solve(q, v, WBCTargets(...))      # vdot, forces (4, 3), tau_legs (10), tau (16), ok
    cmd = wbc.command(sol, state)               # eco_mpc ActuatorCommand

BalanceController stands BRUCE in double support through it (eco_mpc Controller protocol).
"""

from wbc.balance import BalanceController
from wbc.config import SOLVERS, BalanceConfig, JointFeedbackConfig, WBCConfig, standing_wbc_config
from wbc.controller import WholeBodyController
from wbc.targets import SwingTarget, WBCSolution, WBCTargets

__all__ = ["BalanceController", "BalanceConfig", "JointFeedbackConfig", "SOLVERS", "SwingTarget",
           "WBCConfig", "WBCSolution", "WBCTargets", "WholeBodyController", "standing_wbc_config"]
