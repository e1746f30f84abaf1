"""Whole-body QP control of BRUCE: TSID-style inverse dynamics on the Pinocchio model.

    wbc = WholeBodyController(robot, WBCConfig())
    sol = wbc.solve(q, v, WBCTargets(...))      # vdot, forces (4, 3), tau_legs (10), tau (16), ok

A pure library: it knows the model (``models``) and nothing of the bench. The controllers in
``eco_mpc.controllers`` turn its solutions into actuator commands.
"""

from wbc.config import SOLVERS, JointFeedbackConfig, WBCConfig, standing_wbc_config
from wbc.controller import WholeBodyController
from wbc.targets import SwingTarget, WBCSolution, WBCTargets

__all__ = ["JointFeedbackConfig", "SOLVERS", "SwingTarget", "WBCConfig", "WBCSolution", "WBCTargets",
           "WholeBodyController", "standing_wbc_config"]
