"""Trajectory library: LIP / DCM closed forms, capturability bounds, the DCM step-location +
step-timing planner, swing-foot trajectories and walking plans as data."""
from planners.capturability import (CaptureBound, CaptureRegion, capturable_impulse, capture_distances,
                                    capture_region, max_recoverable_dcm_offset,
                                    mid_step_capture_distance, recoverable_velocity)
from planners.config import SOLVERS, StepPlannerConfig
from planners.footstep_planner import DCMStepPlanner, PlannerStats, StepPlanResult
from planners.lip import (com_propagate, dcm_from_com, dcm_jump_from_impulse, dcm_propagate,
                          impulse_from_dcm_jump, instantaneous_capture_point, lip_omega,
                          nominal_dcm_offset, nominal_step, rot2, side_sign)
from planners.plan import WalkPlan, plan_offline
from planners.qp_backends import QPBackend, make_backend
from planners.swing import BezierSwing, QuinticSwing, SwingConfig, SwingTrajectory

__all__ = [
    "BezierSwing", "CaptureBound", "CaptureRegion", "DCMStepPlanner", "PlannerStats", "QPBackend",
    "QuinticSwing", "SOLVERS", "StepPlanResult", "StepPlannerConfig", "SwingConfig", "SwingTrajectory",
    "WalkPlan", "capturable_impulse", "capture_distances", "capture_region", "com_propagate",
    "dcm_from_com", "dcm_jump_from_impulse", "dcm_propagate", "impulse_from_dcm_jump",
    "instantaneous_capture_point", "lip_omega", "make_backend", "max_recoverable_dcm_offset",
    "mid_step_capture_distance", "nominal_dcm_offset", "nominal_step", "plan_offline",
    "recoverable_velocity", "rot2", "side_sign",
]
