"""LIP capturability bound for a push, to hold push-sweep results against.

An impulse J (N s) at the CoM changes its velocity by dv = J / m and jumps the DCM by
d xi = J / (m omega), omega = sqrt(g / z_com). The push is survivable in the LIP when the jumped DCM
stays inside the capture region of the current stance foot (Koolen et al. 2012):

    d_0 = r_max,   d_N = (l_max + d_{N-1} - r_max) exp(-omega dt) + r_max

and mid-step, with t_r left before the earliest touchdown, d(t_r) = (l_max - r_max) exp(-omega t_r) + r_max
(one step), all distances measured from the stance ankle along the push. Per axis of the stance heading
frame (x forward, y toward the swing side):

- sagittal forward:  r_max = cop_forward (toe), l_max = reach_x; backward: r_max = cop_backward (heel);
- lateral toward the SWING side: line foot (r_max = 0), l_max = lateral_max, one step;
- lateral toward the STANCE side: the swing foot may not cross, so the first step lands lateral_min on
  its own side (l = -lateral_min) and the second step (the other foot, after step_time_min) does the work:
  d = (l_max exp(-omega step_time_min) - lateral_min) exp(-omega t_r), clipped at 0.

The DCM before the push is the nominal periodic-gait one, b(tau) = b_0 exp(omega tau) with
b_0 = (vx Ts / (E - 1), dy / (E + 1)), E = exp(omega Ts): it already leans toward the swing side, which
costs margin outward and lends margin inward, more so late in the step. The margin along an axis is
d - b (toward the lean) or d + b (against it); along a unit direction u the DCM may move s with
s |u_i| <= margin_i on each axis, so J = m omega min_i(margin_i / |u_i|).

tau = phase x single-support duration; t_r = max(step_time_min - tau, 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

GRAVITY = 9.81


@dataclass(frozen=True)
class LipBoundConfig:
    """LIP and reach limits. Lengths in m, times in s, mass in kg.

    Defaults follow the walking planner: z_com 0.365 (omega about 5.18 1/s), Ts 0.24, Tmin 0.20,
    foot separation 0.08, reach_x 0.20, lateral step range [0.04, 0.20] on the swing side, line foot
    with its CoP 0.050 ahead of and 0.035 behind the ankle.
    """

    z_com: float = 0.365
    mass_kg: float = 4.45
    step_time: float = 0.24
    step_time_min: float = 0.20
    foot_separation: float = 0.08
    reach_x: float = 0.20
    lateral_min: float = 0.04
    lateral_max: float = 0.20
    cop_forward: float = 0.050
    cop_backward: float = 0.035

    def __post_init__(self):
        for name, lo, hi in (("z_com", 0.05, 2.0), ("mass_kg", 0.1, 500.0), ("step_time", 0.01, 2.0),
                             ("step_time_min", 0.01, 2.0), ("foot_separation", 0.0, 1.0),
                             ("reach_x", 0.0, 1.0), ("lateral_min", 0.0, 1.0), ("lateral_max", 0.0, 1.0),
                             ("cop_forward", 0.0, 0.5), ("cop_backward", 0.0, 0.5)):
            v = getattr(self, name)
            if not (math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"LipBoundConfig.{name}={v} is outside [{lo}, {hi}]")
        if self.lateral_max < self.lateral_min:
            raise ValueError("LipBoundConfig.lateral_max must be >= lateral_min")

    @property
    def omega(self) -> float:
        return math.sqrt(GRAVITY / self.z_com)


@dataclass(frozen=True)
class LipBound:
    """Largest capturable push along one direction: DCM margin (m), CoM velocity (m/s), impulse (N s)."""

    dcm_margin_m: float
    velocity_mps: float
    impulse_ns: float
    axis_margins_m: dict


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


def axis_capture_distances(t_remaining: float, cfg: LipBoundConfig) -> dict:
    """Capture distances (m) from the stance ankle per half-axis, t_remaining (s) before touchdown."""
    if t_remaining < 0:
        raise ValueError(f"t_remaining={t_remaining} s must be >= 0")
    w = cfg.omega
    e_r = math.exp(-w * t_remaining)
    e_min = math.exp(-w * cfg.step_time_min)
    return {
        "forward": (cfg.reach_x - cfg.cop_forward) * e_r + cfg.cop_forward,
        "backward": (cfg.reach_x - cfg.cop_backward) * e_r + cfg.cop_backward,
        "toward swing": cfg.lateral_max * e_r,
        "toward stance": max((cfg.lateral_max * e_min - cfg.lateral_min) * e_r, 0.0),
    }


def nominal_dcm_offset(speed_mps: float, tau: float, cfg: LipBoundConfig) -> tuple[float, float]:
    """(forward, toward swing) DCM offset (m) from the stance ankle at tau (s) into the step."""
    w = cfg.omega
    e = math.exp(w * cfg.step_time)
    grow = math.exp(w * min(max(tau, 0.0), cfg.step_time))
    return speed_mps * cfg.step_time / (e - 1.0) * grow, cfg.foot_separation / (e + 1.0) * grow


def lip_push_bound(direction_deg: float, phase: float = 0.0, single_support_s: float | None = None,
                   speed_mps: float = 0.0, config: LipBoundConfig | None = None) -> LipBound:
    """LIP bound for a push along ``direction_deg`` in the stance heading frame, measured so that
    +90 deg points to the SWING side, at ``phase`` in [0, 1] of single support (duration
    ``single_support_s``, default the nominal step time) while walking at ``speed_mps``."""
    cfg = config or LipBoundConfig()
    if not (0.0 <= phase <= 1.0):
        raise ValueError(f"phase={phase} must be in [0, 1] (fraction of single support)")
    ss = cfg.step_time if single_support_s is None else float(single_support_s)
    if not (ss > 0 and math.isfinite(ss)):
        raise ValueError(f"single_support_s={single_support_s} must be a positive time (s)")
    tau = phase * ss
    d = axis_capture_distances(max(cfg.step_time_min - tau, 0.0), cfg)
    bx, by = nominal_dcm_offset(speed_mps, tau, cfg)
    a = math.radians(direction_deg)
    ux, uy = math.cos(a), math.sin(a)
    margins = {}
    if ux > 1e-9:
        margins["forward"] = max(d["forward"] - bx, 0.0)
    elif ux < -1e-9:
        margins["backward"] = max(d["backward"] + bx, 0.0)
    if uy > 1e-9:
        margins["toward swing"] = max(d["toward swing"] - by, 0.0)
    elif uy < -1e-9:
        margins["toward stance"] = max(d["toward stance"] + by, 0.0)
    comps = {"forward": abs(ux), "backward": abs(ux), "toward swing": abs(uy), "toward stance": abs(uy)}
    s = min(m / comps[k] for k, m in margins.items())
    w = cfg.omega
    return LipBound(dcm_margin_m=s, velocity_mps=w * s, impulse_ns=cfg.mass_kg * w * s, axis_margins_m=margins)


def swing_frame_direction(direction_deg: float, stance_side: str | None) -> float:
    """Heading-frame direction (0 forward, 90 left) re-expressed with +90 toward the swing side."""
    if stance_side == "l":  # swing foot on the right: mirror y
        return (-direction_deg) % 360.0
    return direction_deg % 360.0
