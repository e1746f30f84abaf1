"""Stance-foot slip detection: leg odometry against the IMU, in the base Kalman filter's own terms.

The base filter (eco_mpc.controllers.estimation.BaseKalmanFilter) predicts the base velocity v from
the accelerometer and measures it from the planted points, v_kin = -mean_k(R (J_k qdot + w x r_k)),
which holds while those points are at rest. Its horizontal innovation e = v_kin - v is then the
filter's own error, zero-mean with the predicted variance d = P_vv + r_vel / n per axis, so that
|e|^2 / d is chi-square with 2 degrees of freedom and

    P(|e| > k sqrt(d)) = exp(-k^2 / 2)        (k = 3: 1.1 %, k = 4: 0.03 % of the ticks).

A planted point that slides at u adds -u to e: the leg odometry moves with the foot while the IMU
does not. A slip is declared when |e| > k sqrt(d) on every tick for ``min_duration`` seconds, counted
only from ``settle`` seconds after a touchdown on (the impact and the weight transfer shake the
innovation on any floor: 0.2-0.7 m/s in the first 60 ms of a step at friction 1.0, against at most
0.035 m/s after it; on friction 0.2, 0.05-0.13 m/s after it at every step of a 0.1-0.2 m/s walk).
With the filter's sqrt(d) of 0.02-0.03 m/s that is at most 1.6 sigma on the holding floor and 3.3-6
sigma, in spikes of a few ticks, on the slippery one. The detection is latched: the floor is taken to
be slippery from then on.
"""

from __future__ import annotations

import math


class StanceSlipDetector:
    """Latched stance-slip test on the filter's velocity innovation (see the module docstring).

    sigma: the threshold k on |e| / sqrt(d) (dimensionless); min_duration: how long it must hold (s);
    settle: the part of each step after its touchdown that is not tested (s); dt: the tick (s).
    """

    def __init__(self, sigma: float, min_duration: float, settle: float, dt: float = 0.001):
        if not sigma > 0.0:
            raise ValueError(f"slip threshold sigma must be positive, got {sigma}")
        self.sigma = float(sigma)
        self.settle = float(settle)
        # ticks in a row above the threshold (at least one)
        self.min_ticks = max(1, int(round(min_duration / dt)))
        self.reset()

    def reset(self) -> None:
        self.detected = False
        self._run = 0

    def update(self, tau: float, innovation, std: float) -> bool:
        """One tick, ``tau`` seconds into the step, with the filter's horizontal velocity innovation
        (m/s, 2 floats) and its predicted 1-sigma (m/s); True from the tick the slip is declared on."""
        if self.detected:
            return True
        ex, ey = innovation
        if tau < self.settle or not math.hypot(ex, ey) > self.sigma * std:
            self._run = 0
            return False
        self._run += 1
        self.detected = self._run >= self.min_ticks
        return self.detected
