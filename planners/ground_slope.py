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
"""

from __future__ import annotations

import math

import numpy as np


class GroundSlope:
    """Least-squares floor gradient from pairs of floor points (see the module docstring).

    memory: the forgetting horizon in observations (steps); lambda = 1 - 1 / memory, >= 1.
    max_slope_deg: the steepest slope taken as a slope (deg), in (0, 30].
    prior_length: the zero-slope prior's length (m), > 0.
    """

    def __init__(self, memory: float, max_slope_deg: float, prior_length: float = 0.01):
        if not (memory >= 1.0 and math.isfinite(memory)):
            raise ValueError(f"GroundSlope memory must be at least 1 observation, got {memory!r}")
        if not (0.0 < max_slope_deg <= 30.0):
            raise ValueError(f"GroundSlope max_slope_deg must be in (0, 30] deg, got {max_slope_deg!r}")
        if not (prior_length > 0.0 and math.isfinite(prior_length)):
            raise ValueError(f"GroundSlope prior_length must be a positive length (m), got {prior_length!r}")
        self.forgetting = 1.0 - 1.0 / memory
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
        s = np.linalg.solve(self._a + self.prior * np.eye(2), self._r)
        norm = float(np.hypot(*s))
        if norm > self.max_gradient:
            s *= self.max_gradient / norm
        self.gradient = s
        self.observations += 1
        return True

    def rise(self, xy_from, xy_to) -> float:
        """How far (m) the floor plane rises from ``xy_from`` to ``xy_to`` (world xy, m): s . (to - from)."""
        gx, gy = self.gradient.tolist()
        return gx * (float(xy_to[0]) - float(xy_from[0])) + gy * (float(xy_to[1]) - float(xy_from[1]))

    @property
    def slope_deg(self) -> tuple[float, float]:
        """(along x, along y): the slope angles (deg) of the estimated plane, atan of each gradient."""
        return tuple(math.degrees(math.atan(g)) for g in self.gradient.tolist())
