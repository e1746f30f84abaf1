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

import numpy as np

from models.actuation import joint_to_motor_torque, joint_to_motor_velocity
from models.bruce_data import GRAVITY, MOTOR_TORQUE_CONSTANT, N_LEG

MIN_TRANSPORT_SPEED = 0.02  # m/s: below it CoT and J/m are not reported


def power_terms(tau_legs: np.ndarray, qdot_legs: np.ndarray, winding_resistance: float) -> np.ndarray:
    """(..., 4) instantaneous [P_abs, P_pos, P_mot, P_el] in W for (..., 10) torques and velocities."""
    p_joint = tau_legs * qdot_legs
    tau_m = joint_to_motor_torque(tau_legs)
    p_motor = tau_m * joint_to_motor_velocity(qdot_legs)
    joule = winding_resistance * (tau_m / MOTOR_TORQUE_CONSTANT) ** 2
    return np.stack([np.abs(p_joint).sum(-1), np.maximum(p_joint, 0.0).sum(-1), np.abs(p_motor).sum(-1),
                     (np.maximum(p_motor, 0.0) + joule).sum(-1)], axis=-1)


class EnergyMeter:
    """Accumulates the meters step by step; :meth:`summary` turns them into mean powers and CoT.

    Steps are buffered and metered ``chunk`` at a time (a few array operations over the chunk instead
    of a dozen on 10-vectors every step); reading ``energy_j`` or ``eco_step_sum``, :meth:`flush` and
    :meth:`summary` meter whatever is pending first, so the totals always include every step.
    """

    def __init__(self, dt: float = 0.001, winding_resistance: float = 0.2, policy_decimation: int = 10,
                 energy_j: np.ndarray | None = None, eco_step_sum: float = 0.0, steps: int = 0,
                 chunk: int = 1000):
        if not (0.0 <= winding_resistance <= 5.0):
            raise ValueError(f"winding_resistance={winding_resistance} ohm is outside [0, 5]")
        if policy_decimation < 1:
            raise ValueError("policy_decimation must be >= 1")
        if chunk < 1:
            raise ValueError(f"chunk={chunk} must be >= 1")
        self.dt = dt
        self.winding_resistance = winding_resistance
        self.policy_decimation = policy_decimation
        self._energy_j = np.zeros(4) if energy_j is None else np.array(energy_j, dtype=float)
        self._eco_step_sum = float(eco_step_sum)
        self.steps = steps
        self._tau = np.zeros((chunk, N_LEG))
        self._qdot = np.zeros((chunk, N_LEG))
        self._pending = 0

    def __repr__(self) -> str:
        return (f"EnergyMeter(dt={self.dt}, winding_resistance={self.winding_resistance}, "
                f"policy_decimation={self.policy_decimation}, energy_j={self.energy_j!r}, "
                f"eco_step_sum={self.eco_step_sum}, steps={self.steps})")

    @property
    def energy_j(self) -> np.ndarray:
        """(4,) energies [E_abs, E_pos, E_mot, E_el] in J (the integrals of power_terms)."""
        self.flush()
        return self._energy_j

    @energy_j.setter
    def energy_j(self, value) -> None:
        self.flush()
        self._energy_j = np.array(value, dtype=float)

    @property
    def eco_step_sum(self) -> float:
        """sum_j |tau_j qdot_j| over the policy-rate samples (W, summed without dt)."""
        self.flush()
        return self._eco_step_sum

    @eco_step_sum.setter
    def eco_step_sum(self, value: float) -> None:
        self.flush()
        self._eco_step_sum = float(value)

    def update(self, tau: np.ndarray, qdot: np.ndarray) -> None:
        """Add one physics step; tau and qdot hold at least the 10 leg joints first (model order)."""
        if self._pending == len(self._tau):
            self.flush()
        k = self._pending
        self._tau[k] = tau[:N_LEG]
        self._qdot[k] = qdot[:N_LEG]
        self._pending = k + 1
        self.steps += 1

    def flush(self) -> None:
        """Meter the buffered steps into the totals."""
        n = self._pending
        if n == 0:
            return
        p = power_terms(self._tau[:n], self._qdot[:n], self.winding_resistance)
        self._energy_j += (p * self.dt).sum(axis=0)
        # the ECO metric samples the steps whose index is a multiple of the decimation
        first = (-(self.steps - n)) % self.policy_decimation
        self._eco_step_sum += float(p[first::self.policy_decimation, 0].sum())
        self._pending = 0

    @property
    def duration_s(self) -> float:
        return self.steps * self.dt

    def summary(self, distance_m: float, mass_kg: float) -> dict:
        """Mean powers (W), energies (J), CoT and J/m over the metered window. Below MIN_TRANSPORT_SPEED
        the robot is not transporting itself (stepping in place, standing) and CoT and J/m are None."""
        t = self.duration_s
        if t <= 0:
            raise ValueError("EnergyMeter.summary: no steps were metered")
        mech, pos, motor, elec = self.energy_j / t
        speed = distance_m / t
        moving = speed > MIN_TRANSPORT_SPEED
        return {
            "mech_power_w": float(mech), "positive_power_w": float(pos), "motor_power_w": float(motor),
            "electrical_power_w": float(elec), "winding_resistance_ohm": self.winding_resistance,
            "mech_energy_j": float(self.energy_j[0]), "eco_step_sum": self.eco_step_sum,
            "eco_energy_j": self.eco_step_sum * self.dt * self.policy_decimation,
            "metered_s": t, "distance_m": float(distance_m),
            "cot": float(mech / (mass_kg * GRAVITY * speed)) if moving else None,
            "energy_per_m_j": float(mech / speed) if moving else None,
        }
