"""A controller-agnostic push trigger: fires a force pulse at a foot's lift-off, seen in the contact
flags of the read-out, optionally a fraction of single support later.

Timing 'left' / 'right': the first lift-off of that foot from double stance after ``settle_s``; with
``phase`` > 0 the push starts phase x T_ss after it, T_ss estimated from the single-support durations
seen so far (a lift-off before any full step was seen is skipped: the next one is used).
Timing 'double_stance': at the first sample at or after ``settle_s`` (both feet down for a controller
that stands). The direction is in the heading frame at the push (0 deg forward, 90 deg left).
A lift-off counts once confirmed (GaitTracker.min_lift_s, 5 ms), so a phase-0 push starts 5 ms after it.
"""

from __future__ import annotations

import numpy as np

from eco_mpc.bench.gait import GaitTracker
from eco_mpc.verdict import yaw_of
from eco_mpc.simulator import Push


class LiftOffPushTrigger:
    def __init__(self, timing: str, settle_s: float, phase: float, direction_deg: float, duration_s: float,
                 magnitude_n: float):
        if timing not in ("left", "right", "double_stance"):
            raise ValueError(f"timing {timing!r} must be 'left', 'right' or 'double_stance'")
        self.timing, self.settle_s, self.phase = timing, float(settle_s), float(phase)
        self.direction_deg = float(direction_deg)
        self.duration_s, self.magnitude_n = float(duration_s), float(magnitude_n)
        self.tracker = GaitTracker()
        self.lift_t: float | None = None
        self.fire_at: float | None = None
        self.fired_t: float | None = None
        self.single_support_s: float | None = None
        self.yaw_deg: float | None = None

    @property
    def stance_side(self) -> str | None:
        return {"left": "r", "right": "l"}.get(self.timing)

    @property
    def waiting(self) -> bool:
        """A lift-off was seen and the push is scheduled but not yet started."""
        return self.fire_at is not None and self.fired_t is None

    def __call__(self, state) -> list[Push]:
        events = self.tracker.update(state.t, state.contact)
        if self.fired_t is not None:
            return []
        if self.fire_at is None:
            if self.timing == "double_stance":
                if state.t >= self.settle_s - 1e-9:
                    self.fire_at = state.t
            else:
                foot = self.timing[0]
                for e in events:
                    if e.kind == "lift_off" and e.foot == foot and e.t >= self.settle_s - 1e-9:
                        ss = self.tracker.single_support_estimate()
                        if self.phase > 0 and ss is None:
                            continue
                        self.lift_t, self.single_support_s = e.t, ss
                        self.fire_at = e.t + self.phase * (ss or 0.0)
        if self.fire_at is not None and state.t >= self.fire_at - 1e-9:
            self.fired_t = state.t
            yaw = np.degrees(yaw_of(state.base_quat))
            self.yaw_deg = float(yaw)
            return [Push.from_direction(state.t, self.duration_s, self.magnitude_n, self.direction_deg + yaw)]
        return []
