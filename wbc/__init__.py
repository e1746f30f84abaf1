"""Whole-body QP control of BRUCE: TSID-style inverse dynamics on the Pinocchio model.

    wbc = WholeBodyController(robot, WBCConfig())
    sol = wbc.solve(q, v, WBCTargets(...))      # vdot, qddot, forces (4, 3), tau_legs (10), tau (16), ok

A pure library: it knows the model (``models``) and the QP layer (``planners.qp``) and nothing of
the bench. Tasks (``wbc.tasks``) and constraints (``wbc.limits``) are objects that
``wbc.problem.WholeBodyQP`` stacks into one QP. The controllers in ``eco_mpc.controllers`` turn its
solutions into actuator commands.
"""

from wbc.config import SOLVERS, JointFeedbackConfig, WBCConfig, standing_wbc_config
from wbc.controller import WholeBodyController
from wbc.feedback import JointFeedback
from wbc.limits import (EQUALITY, INEQUALITY, FloatingBaseDynamics, FrictionPyramid, Limit, NormalForceBounds,
                        TorqueEnvelope, VariableLayout)
from wbc.problem import WholeBodyQP
from wbc.targets import SwingTarget, WBCSolution, WBCTargets

__all__ = ["EQUALITY", "INEQUALITY", "FloatingBaseDynamics", "FrictionPyramid", "JointFeedback",
           "JointFeedbackConfig", "Limit", "NormalForceBounds", "SOLVERS", "SwingTarget", "TorqueEnvelope",
           "VariableLayout", "WBCConfig", "WBCSolution", "WBCTargets", "WholeBodyController", "WholeBodyQP",
           "standing_wbc_config"]
