"""Reward terms of the ECO paper's Table I, and the extra terms of the ECO code, one small function each,
looked up by name.

Tracking metric phi(e, w) = exp(-w ||e||^2). Every term takes the :class:`RewardInputs` of a batch
and the :class:`rl_bridge.env.config.RewardConfig`, and returns one value per env (N,), UNSCALED;
:func:`compute_rewards` multiplies by the configured scales (and by the policy step when
``scale_by_dt``) and sums. A foot is in contact when its toe or its heel sphere is; its position is
the mean of the two sphere centres and its height is the lower sphere's bottom above the floor.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass
class RewardInputs:
    """What the reward terms read, for N envs. Frames: ``lin_vel_body`` base velocity in the body
    frame (m/s); ``ang_vel_body`` (rad/s); ``roll_pitch`` (rad); ``gravity_body`` unit gravity in the
    body frame; feet arrays are (N, 2) in (left, right) order."""

    command: np.ndarray          # (N, 3) vx, vy, yaw rate
    lin_vel_body: np.ndarray     # (N, 3)
    ang_vel_body: np.ndarray     # (N, 3)
    roll_pitch: np.ndarray       # (N, 2)
    gravity_body: np.ndarray     # (N, 3)
    base_height: np.ndarray      # (N,) m above the floor
    q_leg: np.ndarray            # (N, 10)
    q0_leg: np.ndarray           # (10,)
    foot_contact: np.ndarray     # (N, 2) bool
    foot_first_contact_air_time: np.ndarray  # (N, 2) s of air time ending at a touchdown this step, else 0
    foot_speed: np.ndarray       # (N, 2) m/s
    foot_height: np.ndarray      # (N, 2) m
    foot_force: np.ndarray       # (N, 2) N, |total floor force on the foot|
    stance_mask: np.ndarray      # (N, 2) bool, the gait schedule's stance legs
    self_collisions: np.ndarray  # (N,) count
    action: np.ndarray           # (N, 10) a_t
    last_action: np.ndarray      # (N, 10) a_{t-1}
    last_last_action: np.ndarray  # (N, 10) a_{t-2}
    # read by the ECO code's extra terms only
    foot_pos_xy: np.ndarray | None = None      # (N, 2, 2) m, world xy of (left, right) foot
    base_vel_change: np.ndarray | None = None  # (N, 6) world (linear m/s, angular rad/s) change over the step


def phi(e: np.ndarray, w: float) -> np.ndarray:
    """exp(-w ||e||^2) over the last axis (e (N, k)) or elementwise (e (N,))."""
    sq = e * e if e.ndim == 1 else np.sum(e * e, axis=-1)
    return np.exp(-w * sq)


def tracking_lin_vel(x: RewardInputs, cfg) -> np.ndarray:
    return phi(x.command[:, :2] - x.lin_vel_body[:, :2], cfg.tracking_sigma)


def tracking_ang_vel(x: RewardInputs, cfg) -> np.ndarray:
    return phi(x.command[:, 2] - x.ang_vel_body[:, 2], cfg.tracking_sigma)


def feet_air_time(x: RewardInputs, cfg) -> np.ndarray:
    """sum over feet of 1_touchdown * min(t_air, 0.5): paid once, when a swing ends."""
    return np.sum(np.minimum(x.foot_first_contact_air_time, 0.5), axis=1)


def foot_contact_velocity(x: RewardInputs, cfg) -> np.ndarray:
    """sum over feet in contact of sqrt(|v_foot|) (a slipping or stamping foot)."""
    return np.sum(np.sqrt(x.foot_speed) * x.foot_contact, axis=1)


def foot_clearance(x: RewardInputs, cfg) -> np.ndarray:
    """sum over swing feet of 1(|h_foot - h_target| < 0.01 m)."""
    near = np.abs(x.foot_height - cfg.swing_height_target_m) < 0.01
    return np.sum(near & ~x.stance_mask, axis=1).astype(float)


def feet_contact_number(x: RewardInputs, cfg) -> np.ndarray:
    """(1/2) sum over feet of 1(contact == stance in the gait schedule)."""
    return np.mean(x.foot_contact == x.stance_mask, axis=1)


def orientation(x: RewardInputs, cfg) -> np.ndarray:
    """(phi(roll, pitch; 10) + phi(gravity_xy; 20)) / 2."""
    return 0.5 * (phi(x.roll_pitch, 10.0) + phi(x.gravity_body[:, :2], 20.0))


def feet_contact_forces(x: RewardInputs, cfg) -> np.ndarray:
    """sum over feet of max(0, |F| - F_max) (N)."""
    return np.sum(np.maximum(0.0, x.foot_force - cfg.max_contact_force_n), axis=1)


YAW_ROLL = np.array([0, 2, 5, 7])  # hip yaw and hip roll of both legs in the ECO order


def default_joint_pos(x: RewardInputs, cfg) -> np.ndarray:
    """phi(q_yaw/roll - q0, 100) over the four hip yaw and roll joints."""
    return phi(x.q_leg[:, YAW_ROLL] - x.q0_leg[YAW_ROLL], 100.0)


def base_height(x: RewardInputs, cfg) -> np.ndarray:
    return phi(x.base_height - cfg.base_height_target_m, 100.0)


def self_collision(x: RewardInputs, cfg) -> np.ndarray:
    return x.self_collisions.astype(float)


def action_smoothness(x: RewardInputs, cfg) -> np.ndarray:
    """|a_t - a_{t-1}|^2 + |a_t - 2 a_{t-1} + a_{t-2}|^2 + 0.05 sum|a_t| (the last as in the ECO code, L1)."""
    d1 = x.action - x.last_action
    d2 = x.action - 2.0 * x.last_action + x.last_last_action
    return np.sum(d1 * d1, 1) + np.sum(d2 * d2, 1) + 0.05 * np.sum(np.abs(x.action), 1)


# --- the ECO code's extra terms (humanoid-gym lineage); not in Table I -----------------------------

def _needs(x: RewardInputs, field: str, term: str) -> np.ndarray:
    v = getattr(x, field)
    if v is None:
        raise ValueError(f"reward term {term!r} needs RewardInputs.{field}")
    return v


def track_vel_hard(x: RewardInputs, cfg) -> np.ndarray:
    """(exp(-10 e_v) + exp(-10 e_w)) / 2 - 0.2 (e_v + e_w), e_v = ||c_xy - v_xy|| (m/s), e_w = |c_yaw - w_z|
    (rad/s): NOT squared, so a robot standing still under a 0.1 m/s command loses 0.37 of the first part."""
    e_v = np.linalg.norm(x.command[:, :2] - x.lin_vel_body[:, :2], axis=1)
    e_w = np.abs(x.command[:, 2] - x.ang_vel_body[:, 2])
    return 0.5 * (np.exp(-10.0 * e_v) + np.exp(-10.0 * e_w)) - 0.2 * (e_v + e_w)


def low_speed(x: RewardInputs, cfg) -> np.ndarray:
    """Forward speed against the command, piecewise: +1.2 within [0.5, 1.2] |c_x|, -1 below, 0 above,
    -2 when it moves the other way; 0 for commands with |c_x| <= ``cfg.low_speed_command_min``."""
    v, c = x.lin_vel_body[:, 0], x.command[:, 0]
    too_low = np.abs(v) < 0.5 * np.abs(c)
    too_high = np.abs(v) > 1.2 * np.abs(c)
    r = np.where(too_low, -1.0, np.where(too_high, 0.0, 1.2))
    r = np.where(np.sign(v) != np.sign(c), -2.0, r)
    return r * (np.abs(c) > cfg.low_speed_command_min)


def vel_mismatch_exp(x: RewardInputs, cfg) -> np.ndarray:
    """(exp(-10 v_z^2) + exp(-5 ||w_xy||)) / 2: no bouncing, no rocking (body-frame velocities)."""
    return 0.5 * (np.exp(-10.0 * x.lin_vel_body[:, 2] ** 2) + np.exp(-5.0 * np.linalg.norm(x.ang_vel_body[:, :2], axis=1)))


def base_acc(x: RewardInputs, cfg) -> np.ndarray:
    """exp(-3 ||delta (v, w)||) with the world-frame base twist change over one policy step."""
    dv = _needs(x, "base_vel_change", "base_acc")
    return np.exp(-3.0 * np.linalg.norm(dv, axis=1))


def feet_distance(x: RewardInputs, cfg) -> np.ndarray:
    """(exp(-100 |min(d - d_min, 0)|) + exp(-100 |max(d - d_max, 0)|)) / 2 with d the feet's xy distance
    (m) and (d_min, d_max) = ``cfg.feet_distance_range_m``; each excess clipped at 0.5 m."""
    p = _needs(x, "foot_pos_xy", "feet_distance")
    d = np.linalg.norm(p[:, 0] - p[:, 1], axis=1)
    lo, hi = cfg.feet_distance_range_m
    below = np.clip(d - lo, -0.5, 0.0)
    above = np.clip(d - hi, 0.0, 0.5)
    return 0.5 * (np.exp(-100.0 * np.abs(below)) + np.exp(-100.0 * np.abs(above)))


REWARD_TERMS: dict[str, Callable[[RewardInputs, object], np.ndarray]] = {
    f.__name__: f for f in (tracking_lin_vel, tracking_ang_vel, feet_air_time, foot_contact_velocity,
                            foot_clearance, feet_contact_number, orientation, feet_contact_forces,
                            default_joint_pos, base_height, self_collision, action_smoothness,
                            track_vel_hard, low_speed, vel_mismatch_exp, base_acc, feet_distance)
}


def compute_rewards(x: RewardInputs, cfg, policy_dt: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Total reward (N,) and each scaled term (N,) by name."""
    factor = policy_dt if cfg.scale_by_dt else 1.0
    terms = {name: scale * factor * REWARD_TERMS[name](x, cfg) for name, scale in cfg.scales.items() if scale != 0}
    total = np.zeros(x.action.shape[0])
    for v in terms.values():
        total += v
    if cfg.only_positive:
        total = np.maximum(total, 0.0)
    return total, terms


def stance_mask(phase: np.ndarray, double_support: float = 0.1) -> np.ndarray:
    """Gait schedule (N, 2): left stance while sin(2 pi phase) >= 0, right while < 0, both when
    |sin| < double_support (the ECO code's schedule). phase = t / gait period."""
    s = np.sin(2.0 * np.pi * phase)
    mask = np.stack([s >= 0.0, s < 0.0], axis=1)
    mask[np.abs(s) < double_support] = True
    return mask
