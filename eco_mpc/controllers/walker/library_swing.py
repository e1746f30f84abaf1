"""The library gait's swing-ankle path, bent onto the measured lift-off point and the DCM foothold.

With the step's frame (stance ankle A, heading rotation R) and the stored path p_sw(u) relative to
the stance ankle (eco_mpc.controllers.walker.library_reference), the library's ankle is
l(u) = A + R p_sw(u). The reference is

    p(u) = l(u) + (1 - b(u)) d0 + b(u) d1,   d0 = p_lift - l(0),   d1 = p_target - l(1)

with b the minimum-jerk blend and u = (t - t0) / T, T = t_end - t0: it starts at the measured
lift-off ankle p_lift and lands on the target (the DCM planner's foothold at the stance ankle's
height, ``touchdown_depth`` below), and it is the library's path wherever the planner agrees with
the library. Rates: v = (R p_sw_u + b_u (d1 - d0)) / T, a = (R p_sw_uu + b_uu (d1 - d0)) / T^2.
A target or end time moved by a replan changes d1 and T from then on. After t_end (a late contact)
x, y hold the target and z descends as planners.swing.late_descent says until contact is detected.
"""

from __future__ import annotations

import numpy as np

from eco_mpc.controllers.walker.blend import min_jerk
from eco_mpc.controllers.walker.library_reference import LibraryGaitSource
from planners.swing import SwingConfig, late_descent


class LibrarySwing:
    """Swing trajectory (the walker's swing-curve protocol: start, update, sample) of the library mode.
    The step's frame and path come from ``source`` (LibraryGaitSource.begin_step before start)."""

    def __init__(self, source: LibraryGaitSource, config: SwingConfig | None = None):
        self.source = source
        self.cfg = config or SwingConfig()

    def start(self, t0: float, pos0, target, t_end: float, stance_ankle_z: float, vel0=None, acc0=None) -> None:
        if not t_end > t0:
            raise ValueError(f"swing end time {t_end} must follow its start {t0}")
        src = self.source
        self.t0 = float(t0)
        self.table, self.origin, self.rot = src.table, src.stance_ankle, src.rot
        self.stance_ankle_z = float(stance_ankle_z)
        self.d0 = np.asarray(pos0, dtype=float) - self._library(0.0)
        self.update(t0, target, t_end)

    def update(self, t: float, target=None, t_end: float | None = None) -> None:
        if t_end is not None:
            self.t_end = max(float(t_end), self.t0 + 1e-3)
        if target is not None:
            p = np.asarray(target, dtype=float)
            self.target = np.array([p[0], p[1], p[2] - self.cfg.touchdown_depth])
        self.d1 = self.target - self._library(1.0)

    def _library(self, u: float) -> np.ndarray:
        return self.origin + self.rot @ self.table.sample(u).swing

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        T = self.t_end - self.t0
        if t >= self.t_end:
            z, vz, az = late_descent(self.cfg, float(self.target[2]), t - self.t_end)
            pos = self.target.copy()
            pos[2] = z
            return pos, np.array([0.0, 0.0, vz]), np.array([0.0, 0.0, az])
        u = max(t - self.t0, 0.0) / T
        s = self.table.sample(u)
        b, b_u, b_uu = min_jerk(u)
        dd = self.d1 - self.d0
        pos = self.origin + self.rot @ s.swing + self.d0 + b * dd
        vel = (self.rot @ s.swing_u + b_u * dd) / T
        acc = (self.rot @ s.swing_uu + b_uu * dd) / T**2
        return pos, vel, acc


__all__ = ["LibrarySwing"]
