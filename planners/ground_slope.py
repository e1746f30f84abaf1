"""The floor's local slope, estimated from the footholds: where the feet found the ground.

The floor near the robot is taken as a plane z = z0 + s . (x, y), with the gradient s = (dz/dx, dz/dy)
(m/m, world axes). Each pair of points known to be on the floor, a and b (m), is one observation of it:

    dz = s . d + e,     d = b_xy - a_xy,   dz = b_z - a_z

(the offset z0 drops out: only height differences are observed). A walker gets one at each loaded
touchdown, the new foot's lowest contact point against the stance foot's, both from the same tick's
leg kinematics, so neither the base height estimate nor its drift enters. Consecutive footholds are
about one foot separation apart sideways and one step length apart forward, so the lateral gradient
is observed at every step and the forward one as the walk advances.

The estimate is a recursive least squares with exponential forgetting, lambda = 1 - 1 / memory
(observations older than about ``memory`` steps fade out, so the plane follows a changing floor),
and a prior of zero slope with the weight of one level observation ``prior_length`` long in each
axis (so a direction that has not been observed, e.g. forward while stepping in place, stays level):

    A <- lambda A + d d^T,    r <- lambda r + d dz,    s = (A + prior_length^2 I)^-1 r

clipped to |s| <= tan(max_slope). A pair whose rise is steeper than max_slope (|dz - s . d| > |d|
tan(max_slope)) is a step edge, not a slope, and is left out.

The prior is also the estimate's answer to noisy footholds. As a Bayesian least squares with height
differences of noise sigma_dz and a slope prior N(0, tan^2(prior_slope) I) per axis, its weight is
(sigma_dz / tan(prior_slope))^2. sigma_dz is measured: MAD_TO_SIGMA times the median |dz - s . d|
of the last ``noise_window`` pairs against the current fit, from ``noise_min`` pairs on; the weight
used is the larger of that and prior_length^2. On the bench's flat floor (seed 0, 10 s) sigma_dz is
0.2 mm, so the weight stays prior_length^2 (1e-4 m^2 for 0.5 mm under a 3 deg prior); with ECO's
encoder noise (0.03 rad, 0.6 rad/s) it is 3.7 mm, and single-tick footholds read the flat floor as
1.9 deg along the walk, where the walker fell at 3.6 s (seed 0); the prior then pulls such readings
toward level in proportion to the noise.
"""

from __future__ import annotations

import math

import numpy as np

#: sigma of a Gaussian from its median absolute value
MAD_TO_SIGMA = 1.0 / 0.6744897501960817


class GroundSlope:
    """Least-squares floor gradient from pairs of floor points (see the module docstring).

    memory: the forgetting horizon in observations (steps); lambda = 1 - 1 / memory, >= 1.
    max_slope_deg: the steepest slope taken as a slope (deg), in (0, 30].
    prior_length: the zero-slope prior's length (m), > 0 (its least weight).
    prior_slope_deg: 1 sigma of the slope prior (deg), in (0, 30]; noise_window, noise_min: the pairs
    over which the foothold noise is measured, and how many before it is used.
    """

    def __init__(self, memory: float, max_slope_deg: float, prior_length: float = 0.01,
                 prior_slope_deg: float = 3.0, noise_window: int = 9, noise_min: int = 5):
        if not (memory >= 1.0 and math.isfinite(memory)):
            raise ValueError(f"GroundSlope memory must be at least 1 observation, got {memory!r}")
        if not (0.0 < max_slope_deg <= 30.0):
            raise ValueError(f"GroundSlope max_slope_deg must be in (0, 30] deg, got {max_slope_deg!r}")
        if not (prior_length > 0.0 and math.isfinite(prior_length)):
            raise ValueError(f"GroundSlope prior_length must be a positive length (m), got {prior_length!r}")
        if not (0.0 < prior_slope_deg <= 30.0):
            raise ValueError(f"GroundSlope prior_slope_deg must be in (0, 30] deg, got {prior_slope_deg!r}")
        if not (isinstance(noise_window, int) and isinstance(noise_min, int) and 1 <= noise_min <= noise_window):
            raise ValueError(f"GroundSlope needs integers 1 <= noise_min <= noise_window, got {noise_min!r}, "
                             f"{noise_window!r}")
        self.forgetting = 1.0 - 1.0 / memory
        self.prior_gradient = math.tan(math.radians(prior_slope_deg))
        self.noise_window, self.noise_min = noise_window, noise_min
        self.max_gradient = math.tan(math.radians(max_slope_deg))
        self.prior = prior_length ** 2
        self.reset()

    def reset(self) -> None:
        """Forget every observation: the floor is level again."""
        self._a = np.zeros((2, 2))
        self._r = np.zeros(2)
        self.gradient = np.zeros(2)
        self.observations = 0
        self.rejected = 0
        self.height_noise = 0.0  # sigma_dz (m); 0 until noise_min pairs are in
        self._pairs: list[tuple[float, float, float]] = []  # the last noise_window (dx, dy, dz)

    def observe(self, a, b) -> bool:
        """Take the floor points ``a`` and ``b`` (world, m, 3-vectors); False when the pair was left out
        as a step edge or is not finite (the estimate is then unchanged)."""
        dx, dy = float(b[0]) - float(a[0]), float(b[1]) - float(a[1])
        dz = float(b[2]) - float(a[2])
        if not all(map(math.isfinite, (dx, dy, dz))):
            self.rejected += 1
            return False
        gx, gy = self.gradient.tolist()
        if abs(dz - gx * dx - gy * dy) > self.max_gradient * math.hypot(dx, dy):
            self.rejected += 1
            return False
        lam = self.forgetting
        d = np.array([dx, dy])
        self._a = lam * self._a + np.outer(d, d)
        self._r = lam * self._r + d * dz
        self._pairs = (self._pairs + [(dx, dy, dz)])[-self.noise_window:]
        s = self._solve(self.prior)
        if len(self._pairs) >= self.noise_min:
            gx, gy = s.tolist()
            resid = [abs(z - gx * x - gy * y) for x, y, z in self._pairs]
            self.height_noise = float(np.median(resid)) * MAD_TO_SIGMA
            weight = (self.height_noise / self.prior_gradient) ** 2
            if weight > self.prior:
                s = self._solve(weight)
        self.gradient = s
        self.observations += 1
        return True

    def _solve(self, prior_weight: float) -> np.ndarray:
        s = np.linalg.solve(self._a + prior_weight * np.eye(2), self._r)
        norm = float(np.hypot(*s))
        if norm > self.max_gradient:
            s *= self.max_gradient / norm
        return s

    def rise(self, xy_from, xy_to) -> float:
        """How far (m) the floor plane rises from ``xy_from`` to ``xy_to`` (world xy, m): s . (to - from)."""
        gx, gy = self.gradient.tolist()
        return gx * (float(xy_to[0]) - float(xy_from[0])) + gy * (float(xy_to[1]) - float(xy_from[1]))

    @property
    def slope_deg(self) -> tuple[float, float]:
        """(along x, along y): the slope angles (deg) of the estimated plane, atan of each gradient."""
        return tuple(math.degrees(math.atan(g)) for g in self.gradient.tolist())
