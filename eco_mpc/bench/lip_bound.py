"""LIP capturability bound for a push, to hold push-sweep results against.

The bound is :mod:`planners.capturability`'s (Koolen et al. 2012, N-step capture regions of the LIP
with the reference planner's reach limits and the line foot's CoP range); this module only chooses
its inputs from what a sweep case measured:

- direction in the stance heading frame (0 deg forward, 90 deg left) and the stance foot at the push;
  with both feet down (no stance foot) the foot on the push side steps out, so the stance foot is the
  other one;
- tau = phase x the measured single-support duration, and the nominal periodic-gait DCM of a gait
  with that step time (the DCM before the push already leans toward the swing side);
- at most ``MAX_STEPS`` = 2 steps: a push toward the stance side needs two, because the swing foot may
  not cross;
- the walking speed command and the model's mass.

An impulse J at the CoM jumps the DCM by J / (m omega); the bound is J = m omega s with s the largest
such jump along the push that stays capturable.
"""

from __future__ import annotations

import dataclasses
import math

from planners.capturability import CaptureBound, max_recoverable_dcm_offset
from planners.config import StepPlannerConfig

MAX_STEPS = 2


def side_label(direction_deg: float, stance_side: str | None) -> str:
    """'sagittal', 'toward swing' or 'toward stance' for a push direction in the heading frame
    (0 deg = forward, 90 deg = left) with the stance foot 'l' or 'r' ('lateral' without a stance foot)."""
    lateral = math.sin(math.radians(direction_deg))
    if abs(lateral) < 1e-9:
        return "sagittal"
    if stance_side not in ("l", "r"):
        return "lateral"
    swing_sign = -1.0 if stance_side == "l" else 1.0  # left stance: the swing foot is at -y
    return "toward swing" if lateral * swing_sign > 0 else "toward stance"


def gait_config(single_support_s: float | None, base: StepPlannerConfig | None = None) -> StepPlannerConfig:
    """The reference planner's limits with the step time set to the measured single support (s)."""
    cfg = base or StepPlannerConfig()
    if single_support_s is None:
        return cfg
    ss = float(single_support_s)
    if not (ss > 0 and math.isfinite(ss)):
        raise ValueError(f"single_support_s={single_support_s} must be a positive time (s)")
    return dataclasses.replace(cfg, step_time=ss, step_time_min=min(cfg.step_time_min, ss),
                               step_time_max=max(cfg.step_time_max, ss))


def lip_push_bound(direction_deg: float, stance_side: str | None, phase: float = 0.0,
                   single_support_s: float | None = None, speed_mps: float = 0.0,
                   mass_kg: float = 4.45, config: StepPlannerConfig | None = None) -> CaptureBound:
    """LIP bound (``impulse`` N s, ``velocity`` m/s, ``dcm_margin`` m, ``n_steps``) for a push along
    ``direction_deg`` at ``phase`` in [0, 1] of single support; see the module docstring."""
    if not (0.0 <= phase <= 1.0):
        raise ValueError(f"phase={phase} must be in [0, 1] (fraction of single support)")
    if not (mass_kg > 0 and math.isfinite(mass_kg)):
        raise ValueError(f"mass_kg={mass_kg} must be positive")
    cfg = gait_config(single_support_s, config)
    if stance_side is None:
        stance_side = "r" if math.sin(math.radians(direction_deg)) >= 0.0 else "l"
        phase = 0.0
    elif stance_side not in ("l", "r"):
        raise ValueError(f"stance_side must be 'l', 'r' or None, got {stance_side!r}")
    return max_recoverable_dcm_offset(math.radians(direction_deg), phase * cfg.step_time, stance_side,
                                      mass=mass_kg, n_steps_max=MAX_STEPS, command=(speed_mps, 0.0), config=cfg)
