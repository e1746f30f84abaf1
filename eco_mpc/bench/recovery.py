"""Did a pushed walker recover? "Walking again" at the end of the survival window, judged on the
ground truth: no fall, steps still being taken (at least ``min_steps`` touchdowns in the window's last
``judge_s`` seconds) and the forward speed over those seconds within ``speed_tolerance`` of the
command (|v - v_cmd| <= 0.5 v_cmd by default). A robot that stands still after the push, or staggers
on at the wrong speed, has not recovered. For a command below ``MIN_WALK_SPEED`` (standing pushes)
survival is the absence of a fall alone.
"""

from __future__ import annotations

import numpy as np

from eco_mpc.verdict import PathMeter

MIN_WALK_SPEED = 0.02  # m/s


class RecoveryMonitor:
    """Fed every ground truth after the push ends; :meth:`verdict` at the window's end."""

    def __init__(self, speed_cmd: float, window_end_s: float, judge_s: float = 1.5, min_steps: int = 2,
                 speed_tolerance: float = 0.5, dt: float = 0.001):
        self.speed_cmd = float(speed_cmd)
        self.judge_from = window_end_s - judge_s
        self.judge_s = judge_s
        self.min_steps = min_steps
        self.tolerance = speed_tolerance
        self._foot_down = None
        self.touchdowns = 0
        self._path = PathMeter(dt)

    def update(self, truth) -> None:
        down = np.array([truth.contact[0:2].any(), truth.contact[2:4].any()])
        if truth.t >= self.judge_from:
            if self._foot_down is not None:
                self.touchdowns += int(np.sum(down & ~self._foot_down))
            # the bench's own path meter: forward speed on the instantaneous heading
            self._path.update(truth.base_quat, truth.base_lin_vel)
        self._foot_down = down

    @property
    def speed(self) -> float | None:
        path = self._path
        return path.forward_m / (path.steps * path.dt) if path.steps else None

    def verdict(self) -> tuple[bool, str | None]:
        """(walking again, why not)."""
        if self.speed_cmd < MIN_WALK_SPEED:
            return True, None
        v = self.speed
        if self.touchdowns < self.min_steps:
            return False, (f"stopped walking: {self.touchdowns} touchdown(s) in the last {self.judge_s:g} s of the "
                           f"survival window")
        if v is None or abs(v - self.speed_cmd) > self.tolerance * self.speed_cmd:
            return False, (f"not walking at the command: {v:.3f} m/s over the last {self.judge_s:g} s "
                           f"(command {self.speed_cmd:g} m/s, tolerance {self.tolerance:.0%})")
        return True, None
