"""The walker's lateral path loop: it holds the commanded path, not the direction the feet point.

The commanded path starts at the first touchdown and runs along the commanded heading psi_ref (the
integral of the yaw-rate command), moving sideways at the commanded vy. Its cross-track offset e (m)
is that of the gait's centreline, the midpoint m of the two ankles at each touchdown, on the path's
left axis n = (-sin psi_ref, cos psi_ref), accumulated step by step so that it also holds while
psi_ref turns (from the first touchdown on: the first step from standing changes the feet's
separation, and so moves their midpoint, by design):

    e_k = e_{k-1} + n(psi_ref,k) . (m_k - m_{k-1}) - vy_cmd (t_k - t_{k-1})

(the midpoint of the two feet has none of the CoM's side-to-side sway, which alternates sign from
one touchdown to the next). Each step the planner is handed a lateral velocity correction, on n,

    u_k = -(k_p e_k + k_i s_k) / T_s,    s_k = s_{k-1} + e_k,

with T_s the nominal step time: a PI loop per step on the offset. Closed on e_{k+1} = e_k + T_s
(u_k + d) with a steady lateral disturbance d (the gait's asymmetries, the feet's yaw offset), its
poles are the roots of z^2 - (2 - k_p - k_i) z + (1 - k_p), and the offset returns to zero: the
integral takes up d. At k_i = 2 - k_p - 2 sqrt(1 - k_p) the poles meet (0.027 at k_p = 0.3), the
fastest decay that does not oscillate on this model; above it they are a complex pair of modulus
sqrt(1 - k_p) (k_p = 0.3, k_i = 0.03: 0.84, a decay in about 6 steps). On the walker the midline
lags: a correction moves the next foothold, and the midpoint moves by half of that at the next
touchdown and by the other half one step later, e_{k+1} = e_k + T_s ((u_k + u_{k-1}) / 2 + d), whose
poles are the roots of 2 z^3 + (k_p + k_i - 4) z^2 + (2 + k_i) z - k_p (moduli 0.83, 0.77, 0.23 at
(0.3, 0.03): a 20 % overshoot to a step in the offset). Measured on the walker (0.1 m/s, seed 0, a
4 cm step): 40 % overshoot at 14 steps, back within 1 mm of the step in about 30. |u| is bounded by
u_max, and s is held within u_max T_s / k_i so that a long saturation does not wind it up.

Everything here is the walker's own estimate (estimated ankles, psi_ref in the estimator's frame).
"""

from __future__ import annotations

import math

import numpy as np


class PathLoop:
    """Cross-track offset of the gait's centreline from the commanded path and its PI correction."""

    def __init__(self, k_p: float, k_i: float, u_max: float, step_time: float):
        if step_time <= 0.0:
            raise ValueError(f"PathLoop step_time={step_time} must be > 0 s")
        self.k_p, self.k_i, self.u_max, self.step_time = float(k_p), float(k_i), float(u_max), float(step_time)
        self.reset()

    def reset(self) -> None:
        """Forget the path: the next touchdown starts a new one."""
        self.offset = 0.0       # e, m
        self.integral = 0.0     # s, m (sum of per-step offsets)
        self.correction = 0.0   # u, m/s on the path's left axis
        self._mid, self._t = None, 0.0

    def touchdown(self, midpoint, t: float, heading_ref: float, vy_cmd: float) -> float:
        """Update at a touchdown: the ankles' midpoint now (world xy, m), the time (s), the commanded
        heading (rad) and the lateral velocity commanded over the step that ended (m/s, heading
        frame). Returns the new correction u (m/s); the first touchdown after a reset starts the path
        there and returns 0."""
        mid = np.asarray(midpoint, dtype=float)[:2]
        if self._mid is None:
            self._mid, self._t = mid.copy(), float(t)
            return self.correction
        d = mid - self._mid
        self.offset += -math.sin(heading_ref) * d[0] + math.cos(heading_ref) * d[1] - vy_cmd * (t - self._t)
        self._mid, self._t = mid.copy(), float(t)
        if self.k_i > 0.0:
            s_max = self.u_max * self.step_time / self.k_i
            self.integral = min(max(self.integral + self.offset, -s_max), s_max)
        u = -(self.k_p * self.offset + self.k_i * self.integral) / self.step_time
        self.correction = min(max(u, -self.u_max), self.u_max)
        return self.correction

    def command_in(self, heading: float, heading_ref: float) -> tuple[float, float]:
        """The correction as a (vx, vy) velocity in the frame of ``heading`` (rad), the stance foot's
        frame the planner's command is read in: R(heading)^T R(heading_ref) (0, u)."""
        delta = heading_ref - heading
        return -math.sin(delta) * self.correction, math.cos(delta) * self.correction
