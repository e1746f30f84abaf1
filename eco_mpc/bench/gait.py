"""Gait events from the contact flags alone, so that any controller can be timed the same way.

A foot is down when its toe or heel sphere touches the floor (flags in the order toe_l, heel_l, toe_r,
heel_r). Lift-off: the foot goes up after both feet were down for at least ``min_double_s`` and stays up
for ``min_lift_s``.
Touchdown: the foot comes down after it was up for at least ``min_air_s``; the time between a foot's
lift-off and its touchdown is one single-support duration (of the other foot).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

FEET = ("l", "r")


def feet_down(contact) -> tuple[bool, bool]:
    """(left down, right down) from the four contact flags."""
    c = np.asarray(contact, dtype=bool)
    return bool(c[0] or c[1]), bool(c[2] or c[3])


@dataclass(frozen=True)
class GaitEvent:
    kind: str  # "lift_off" or "touchdown"
    foot: str  # "l" or "r"
    t: float


@dataclass
class GaitTracker:
    """Online detector of lift-offs and touchdowns; feed it every physics sample in time order.

    min_double_s: both feet must have been down this long (s) before a lift-off counts, so that a
        bounce of the contact flags in double stance is not taken for a step.
    min_lift_s: a lift-off is confirmed once the foot has stayed up this long (s); the event carries
        the time the foot left the floor and is reported at the confirming sample (a push timed on it
        starts min_lift_s late, 5 ms by default: 2 % of a 0.24 s single support).
    min_air_s: a foot must have been up this long (s) before its return counts as a touchdown.
    """

    min_double_s: float = 0.01
    min_lift_s: float = 0.005
    min_air_s: float = 0.02
    single_support_s: list = field(default_factory=list)
    _down: tuple = (True, True)
    _double_since: float | None = None
    _pending: dict = field(default_factory=lambda: {"l": None, "r": None})
    _up_since: dict = field(default_factory=lambda: {"l": None, "r": None})
    _lift_t: dict = field(default_factory=lambda: {"l": None, "r": None})

    def __post_init__(self):
        for name in ("min_double_s", "min_lift_s", "min_air_s"):
            v = getattr(self, name)
            if not (0.0 <= v <= 1.0):
                raise ValueError(f"GaitTracker.{name}={v} s is outside [0, 1]")

    def update(self, t: float, contact) -> list[GaitEvent]:
        down = feet_down(contact)
        events = []
        both_before = self._down[0] and self._down[1]
        double_held = (both_before and self._double_since is not None
                       and t - self._double_since >= self.min_double_s - 1e-9)
        for i, foot in enumerate(FEET):
            was, now = self._down[i], down[i]
            if was and not now:
                self._up_since[foot] = t
                self._pending[foot] = t if (double_held and down[1 - i]) else None
            elif not was and now:
                up = self._up_since[foot]
                if up is not None and t - up >= self.min_air_s - 1e-9 and self._pending[foot] is None:
                    events.append(GaitEvent("touchdown", foot, t))
                    if self._lift_t[foot] is not None:
                        self.single_support_s.append(t - self._lift_t[foot])
                self._up_since[foot] = None
                self._lift_t[foot] = None
                self._pending[foot] = None  # came back before confirmation: a bounce
            pending = self._pending[foot]
            if pending is not None and not now and t - pending >= self.min_lift_s - 1e-9:
                events.append(GaitEvent("lift_off", foot, pending))
                self._lift_t[foot] = pending
                self._pending[foot] = None
        if down[0] and down[1]:
            if self._double_since is None:
                self._double_since = t
        else:
            self._double_since = None
        self._down = down
        return events

    def single_support_estimate(self, last: int = 2) -> float | None:
        """Mean of the last ``last`` single-support durations seen (s), None before the first step."""
        if not self.single_support_s:
            return None
        return float(np.mean(self.single_support_s[-last:]))


def gait_events(t: np.ndarray, contact: np.ndarray, **tracker_options) -> list[GaitEvent]:
    """All gait events of a recorded trajectory (t: (n,), contact: (n, 4))."""
    tracker = GaitTracker(**tracker_options)
    out = []
    for ti, ci in zip(t, contact):
        out.extend(tracker.update(float(ti), ci))
    return out


def count_touchdowns(t: np.ndarray, contact: np.ndarray, t_from: float = 0.0) -> int:
    """Number of foot touchdowns (steps) at or after ``t_from`` seconds."""
    return sum(1 for e in gait_events(t, contact) if e.kind == "touchdown" and e.t >= t_from - 1e-9)
