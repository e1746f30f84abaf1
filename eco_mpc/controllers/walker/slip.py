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

The filter's r_vel is a fixed figure (EstimatorConfig.kin_vel_noise), so sqrt(d) is the spread the
filter assumes, not the one the encoders deliver. The detector therefore also measures the spread:
the median absolute innovation of each axis over windows of WINDOW tested ticks (standing before the
walk included, the touchdowns' settle excluded), sigma_m = MAD_TO_SIGMA median |e| (robust to the
few-tick spikes of a slip), and the threshold is max(k sqrt(d), k_m sigma_m). Against a measured
spread a tick exceeds k_m sigma_m with probability exp(-k_m^2 / 2), 3.7e-6 at k_m = 5 (k = 3 on the
filter's sqrt(d) is already about 5 measured sigma on the nominal floor, below). Standing on seed 0
sigma_m is 0.009 / 0.005 m/s (x / y) on friction 1.0 and 0.009 / 0.006 on friction 0.2: 5 sigma_m is
under the filter's 3 x 0.016, so the test is the filter's own there; with ECO's encoder rate noise
(0.6 rad/s) sigma_m is 0.11 / 0.08 m/s, and the filter's threshold declared a slip on a floor that
holds (0.29 s, seed 0), after which the walker fell at 12.9 s. A slip slower than the measured noise
is not told from it.
"""

from __future__ import annotations

import math

import numpy as np

from eco_mpc.controllers.sensor_filters import MAD_TO_SIGMA, WINDOW


class StanceSlipDetector:
    """Latched stance-slip test on the filter's velocity innovation (see the module docstring).

    sigma: the threshold k on |e| / sqrt(d) (dimensionless); noise_sigma: the threshold k_m on |e| over
    the measured spread (dimensionless); min_duration: how long it must hold (s); settle: the part of
    each step after its touchdown that is not tested (s); dt: the tick (s).
    """

    def __init__(self, sigma: float, min_duration: float, settle: float, dt: float = 0.001,
                 noise_sigma: float = 5.0):
        if not sigma > 0.0:
            raise ValueError(f"slip threshold sigma must be positive, got {sigma}")
        if not noise_sigma > 0.0:
            raise ValueError(f"slip threshold noise_sigma must be positive, got {noise_sigma}")
        self.sigma = float(sigma)
        self.noise_k = float(noise_sigma)
        self.settle = float(settle)
        # ticks in a row above the threshold (at least one)
        self.min_ticks = max(1, int(round(min_duration / dt)))
        self.reset()

    def reset(self) -> None:
        self.detected = False
        self._run = 0
        self.noise_sigma = 0.0  # the measured 1-sigma of the innovation (m/s, the larger axis); 0: none yet
        self._window = np.zeros((WINDOW, 2))
        self._k = 0

    def _measure(self, ex: float, ey: float) -> None:
        """Add a tested tick's innovation; at each full window, sigma_m of the module docstring."""
        self._window[self._k] = (ex, ey)
        self._k += 1
        if self._k == WINDOW:
            self.noise_sigma = float(np.max(np.median(np.abs(self._window), axis=0))) * MAD_TO_SIGMA
            self._k = 0

    def update(self, tau: float, innovation, std: float, walking: bool = True) -> bool:
        """One tick, ``tau`` seconds into the step (or into the stand), with the filter's horizontal
        velocity innovation (m/s, 2 floats) and its predicted 1-sigma (m/s); ``walking``: test this
        tick (False: only measure the spread, as while standing before the walk). True from the tick
        the slip is declared on."""
        if self.detected:
            return True
        ex, ey = innovation
        if tau < self.settle or not math.isfinite(std):
            self._run = 0
            return False
        self._measure(ex, ey)
        if not walking or not math.hypot(ex, ey) > max(self.sigma * std, self.noise_k * self.noise_sigma):
            self._run = 0
            return False
        self._run += 1
        self.detected = self._run >= self.min_ticks
        return self.detected
