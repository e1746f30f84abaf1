"""Configuration of the DCM step-location + step-timing planner (Khadiv et al. 2020, 3 steps)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from models.bruce_data import GRAVITY, VENDOR_WALKING_COM_HEIGHT
from planners.lip import lip_omega
from planners.qp import check_solver_name


def _in_range(name: str, value: float, lo: float, hi: float, *, lo_open: bool = False) -> None:
    ok = math.isfinite(value) and (value > lo if lo_open else value >= lo) and value <= hi
    if not ok:
        bracket = "(" if lo_open else "["
        raise ValueError(f"{name} must be in {bracket}{lo}, {hi}], got {value!r}")


@dataclass(frozen=True)
class StepPlannerConfig:
    """Planner parameters. Lengths in m, times in s, angles in rad.

    z_com: constant CoM height of the LIP, sets omega = sqrt(gravity / z_com); the vendor's walking
        CoM height by default (models.bruce_data.VENDOR_WALKING_COM_HEIGHT).
    step_time: nominal step duration Ts; step_time_min / step_time_max bound the current step's
        duration through exp(omega Tmin) <= sigma <= exp(omega Tmax).
    foot_separation: nominal lateral distance dy between consecutive footholds.
    reach_x: |dx| limit of a step in the stance heading frame.
    lateral_min / lateral_max: lateral step range on the swing leg's side (no crossing).
    weight_footstep / weight_dcm_offset / weight_sigma: cost weights 10 / 100 / 0.1.
    hessian_reg: added to the Hessian diagonal so the QP is strictly convex for any back end.
    max_step_yaw: per-step heading change limit; the heading advances by
        clip(yaw_rate * Ts, +-max_step_yaw) per planned step.
    freeze_time: in the last ``freeze_time`` of a step the previous plan is kept (not re-solved).
    solver: QP back end, one of :data:`planners.qp.SOLVERS` (or 'qpsolvers:<name>'). DAQP is exact
        and the fastest here; warm-started ProxQP ('proxqp') often reports these receding-horizon
        QPs as infeasible and then pays for a cold retry.
    solver_eps: tolerance of the iterative back ends (ProxQP, OSQP).
    """

    z_com: float = VENDOR_WALKING_COM_HEIGHT
    gravity: float = GRAVITY
    step_time: float = 0.24
    step_time_min: float = 0.20
    step_time_max: float = 0.28
    foot_separation: float = 0.08
    reach_x: float = 0.20
    lateral_min: float = 0.04
    lateral_max: float = 0.20
    weight_footstep: float = 10.0
    weight_dcm_offset: float = 100.0
    weight_sigma: float = 0.1
    hessian_reg: float = 1e-9
    max_step_yaw: float = 0.5
    freeze_time: float = 0.05
    solver: str = "daqp"
    solver_eps: float = 1e-9

    def __post_init__(self) -> None:
        _in_range("z_com", self.z_com, 0.05, 2.0)
        _in_range("gravity", self.gravity, 0.0, 100.0, lo_open=True)
        _in_range("step_time_min", self.step_time_min, 0.0, 2.0, lo_open=True)
        _in_range("step_time_max", self.step_time_max, self.step_time_min, 2.0)
        _in_range("step_time", self.step_time, self.step_time_min, self.step_time_max)
        _in_range("reach_x", self.reach_x, 0.0, 1.0, lo_open=True)
        _in_range("lateral_min", self.lateral_min, 0.0, 1.0)
        _in_range("lateral_max", self.lateral_max, self.lateral_min, 1.0, lo_open=True)
        _in_range("foot_separation", self.foot_separation, 0.0, self.lateral_max)
        _in_range("weight_footstep", self.weight_footstep, 0.0, 1e8, lo_open=True)
        _in_range("weight_dcm_offset", self.weight_dcm_offset, 0.0, 1e8, lo_open=True)
        _in_range("weight_sigma", self.weight_sigma, 0.0, 1e8, lo_open=True)
        _in_range("hessian_reg", self.hessian_reg, 0.0, 1.0)
        _in_range("max_step_yaw", self.max_step_yaw, 0.0, math.pi / 2)
        _in_range("freeze_time", self.freeze_time, 0.0, self.step_time_min)
        check_solver_name(self.solver, "solver")
        _in_range("solver_eps", self.solver_eps, 0.0, 1e-2, lo_open=True)

    @property
    def omega(self) -> float:
        """LIP natural frequency sqrt(g / z_com) [1/s]."""
        return lip_omega(self.z_com, self.gravity)
