"""Energy meters, integrated every 1 kHz step over the 10 leg joints.

With joint torques tau_j (N m) and velocities qdot_j (rad/s) at each physics step of length dt (s):

- absolute mechanical power  P_abs = sum_j |tau_j qdot_j|                       (W)
- positive mechanical power  P_pos = sum_j max(tau_j qdot_j, 0)                 (W)
- motor-level absolute power P_mot = sum_m |tau_m w_m|, tau_m = A^T tau, w_m = A^-1 qdot   (W)
  (power that circulates between the two hip motors or the knee/ankle pair shows here, not above)
- electrical estimate        P_el  = sum_m [tau_m w_m]^+ + R i_m^2, i_m = tau_m / k_t    (W)
- the ECO metric: sum_j |tau_j qdot_j| sampled once per 100 Hz policy step, summed without dt
  (their 6000 per 24 s episode = 60 J = 2.5 W), and its per-second equivalent eco_sum * dt_policy.

Cost of transport CoT = P / (m g v) with the ACHIEVED speed v; energy per metre = P / v (J/m).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from models.actuation import joint_to_motor_torque, joint_to_motor_velocity
from models.bruce_data import MOTOR_TORQUE_CONSTANT, N_LEG

GRAVITY = 9.81


def power_terms(tau_legs: np.ndarray, qdot_legs: np.ndarray, winding_resistance: float) -> np.ndarray:
    """(..., 4) instantaneous [P_abs, P_pos, P_mot, P_el] in W for (..., 10) torques and velocities."""
    p_joint = tau_legs * qdot_legs
    tau_m = joint_to_motor_torque(tau_legs)
    p_motor = tau_m * joint_to_motor_velocity(qdot_legs)
    joule = winding_resistance * (tau_m / MOTOR_TORQUE_CONSTANT) ** 2
    return np.stack([np.abs(p_joint).sum(-1), np.maximum(p_joint, 0.0).sum(-1), np.abs(p_motor).sum(-1),
                     (np.maximum(p_motor, 0.0) + joule).sum(-1)], axis=-1)


@dataclass
class EnergyMeter:
    """Accumulates the meters step by step; :meth:`summary` turns them into mean powers and CoT."""

    dt: float = 0.001
    winding_resistance: float = 0.2
    policy_decimation: int = 10
    energy_j: np.ndarray = field(default_factory=lambda: np.zeros(4))
    eco_step_sum: float = 0.0
    steps: int = 0

    def __post_init__(self):
        if not (0.0 <= self.winding_resistance <= 5.0):
            raise ValueError(f"winding_resistance={self.winding_resistance} ohm is outside [0, 5]")
        if self.policy_decimation < 1:
            raise ValueError("policy_decimation must be >= 1")

    def update(self, tau: np.ndarray, qdot: np.ndarray) -> None:
        """Add one physics step; tau and qdot hold at least the 10 leg joints first (model order)."""
        tau_l, qdot_l = np.asarray(tau)[:N_LEG], np.asarray(qdot)[:N_LEG]
        p = power_terms(tau_l, qdot_l, self.winding_resistance)
        self.energy_j += p * self.dt
        if self.steps % self.policy_decimation == 0:
            self.eco_step_sum += float(p[0])
        self.steps += 1

    @property
    def duration_s(self) -> float:
        return self.steps * self.dt

    def summary(self, distance_m: float, mass_kg: float) -> dict:
        """Mean powers (W), energies (J), CoT and J/m over the metered window."""
        t = self.duration_s
        if t <= 0:
            raise ValueError("EnergyMeter.summary: no steps were metered")
        mech, pos, motor, elec = self.energy_j / t
        speed = distance_m / t
        moving = speed > 1e-3
        return {
            "mech_power_w": float(mech), "positive_power_w": float(pos), "motor_power_w": float(motor),
            "electrical_power_w": float(elec), "winding_resistance_ohm": self.winding_resistance,
            "mech_energy_j": float(self.energy_j[0]), "eco_step_sum": self.eco_step_sum,
            "eco_energy_j": self.eco_step_sum * self.dt * self.policy_decimation,
            "metered_s": t, "distance_m": float(distance_m),
            "cot": float(mech / (mass_kg * GRAVITY * speed)) if moving else None,
            "energy_per_m_j": float(mech / speed) if moving else None,
        }
