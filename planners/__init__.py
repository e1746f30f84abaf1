"""Trajectory library: LIP / DCM closed forms, capturability bounds, the DCM step-location +
step-timing planner, swing-foot trajectories, walking plans as data, and the dense QP layer
(``planners.qp``) that the planner and the whole-body controller share."""
from planners.capturability import (CaptureBound, CaptureRegion, capturable_impulse, capture_distances,
                                    capture_region, max_recoverable_dcm_offset,
                                    mid_step_capture_distance, recoverable_velocity)
from planners.config import StepPlannerConfig
from planners.footstep_planner import DCMStepPlanner, PlannerStats, StepPlanResult
from planners.lip import (com_propagate, dcm_from_com, dcm_jump_from_impulse, dcm_propagate,
                          effective_cop, impulse_from_dcm_jump, instantaneous_capture_point, lip_omega,
                          nominal_dcm_offset, nominal_step, side_sign)
from planners.plan import WalkPlan, plan_offline
from planners.qp import QP, SOLVERS, QPSolver, make_solver
from planners.swing import BezierSwing, QuinticSwing, SwingConfig, SwingTrajectory

__all__ = [
    "BezierSwing", "CaptureBound", "CaptureRegion", "DCMStepPlanner", "PlannerStats", "QP", "QPSolver",
    "QuinticSwing", "SOLVERS", "StepPlanResult", "StepPlannerConfig", "SwingConfig", "SwingTrajectory",
    "WalkPlan", "capturable_impulse", "capture_distances", "capture_region", "com_propagate",
    "dcm_from_com", "dcm_jump_from_impulse", "dcm_propagate", "effective_cop", "impulse_from_dcm_jump",
    "instantaneous_capture_point", "lip_omega", "make_solver", "max_recoverable_dcm_offset",
    "mid_step_capture_distance", "nominal_dcm_offset", "nominal_step", "plan_offline",
    "recoverable_velocity", "side_sign",
]
