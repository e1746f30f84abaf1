"""The one fall rule, the same for every controller on the bench and for the training environment.

A robot has fallen when its state is non-finite, its base is below ``HEIGHT_FRACTION`` of its nominal
height, its base z axis tilts more than ``MAX_TILT_DEG`` from the vertical, or a geom other than a
toe/heel sphere touches the floor. :func:`fall_flags` evaluates it for N robots at once (N = 1
included); the training environment calls it on every policy step, the bench through
:class:`FallMonitor`.

The rule is checked every ``FALL_CHECK_STEPS`` = 10 physics steps (10 ms), counted from the reset:
after physics steps 10, 20, 30, ... That is the policy step, the only place the training environment
sees its plants (its back ends run ten physics steps per call); a bench that checked every 1 ms
would end runs up to 9 ms earlier, or on a touch shorter than 10 ms that training never sees, so a
policy replayed on the bench could fall where its training env did not. At the same physics steps
the two agree exactly. A fall develops over hundreds of milliseconds, so 10 ms moves a reported fall
time by at most 9 ms.
"""

from __future__ import annotations

import math

import numpy as np

from eco_mpc.state import GroundTruth

HEIGHT_FRACTION = 0.6
MAX_TILT_DEG = 45.0
FALL_CHECK_STEPS = 10  # physics steps (1 ms each) between checks: one policy step
#: the fall reasons, in the order the rule tries them (each fall gets the first that applies)
FALL_REASONS = ("non_finite", "height", "tilt", "non_foot_contact")
# the tilt test on the quaternion: cos(tilt) = 1 - 2 (x^2 + y^2) / |q|^2
_COS_MAX_TILT = math.cos(math.radians(MAX_TILT_DEG))


def tilt_deg(base_quat_wxyz) -> float:
    """Angle between the base z axis and the world vertical (deg)."""
    w, x, y, z = (float(v) for v in base_quat_wxyz)
    n2 = w * w + x * x + y * y + z * z
    cos_tilt = 1.0 - 2.0 * (x * x + y * y) / n2
    return math.degrees(math.acos(min(1.0, max(-1.0, cos_tilt))))


def fall_flags(base_pos, base_quat, non_foot_contact, nominal_base_height) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The fall rule for N robots: (fell (N,), {reason: (N,) bool} over ``FALL_REASONS``).

    ``base_pos`` (N, 3) m, ``base_quat`` (N, 4) (w, x, y, z, any norm), ``non_foot_contact`` (N,)
    bool, ``nominal_base_height`` (N,) or a scalar (m). Each fallen robot has exactly one reason,
    the first of ``FALL_REASONS`` that applies; a zero quaternion counts as non-finite.
    """
    pos = np.asarray(base_pos, dtype=float)
    quat = np.asarray(base_quat, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        q2 = quat * quat
        xy2 = q2[:, 1] + q2[:, 2]
        n2 = q2.sum(1)
        # a sum is finite only when every term is (an overflow to inf counts as non-finite too)
        ok = np.isfinite(pos.sum(1) + n2) & (n2 > 0.0)
        high = ok & (pos[:, 2] >= HEIGHT_FRACTION * np.asarray(nominal_base_height, dtype=float))
        height = ok ^ high
        tilt = high & (1.0 - 2.0 * xy2 / n2 < _COS_MAX_TILT)
    non_foot = high & ~tilt & np.asarray(non_foot_contact, dtype=bool)
    reasons = {"non_finite": ~ok, "height": height, "tilt": tilt, "non_foot_contact": non_foot}
    return ~ok | height | tilt | non_foot, reasons


def describe_fall(reason: str, base_pos, base_quat, nominal_base_height: float) -> str:
    """The human-readable form of one robot's fall ``reason`` (a key of ``FALL_REASONS``)."""
    if reason == "non_finite":
        return "non-finite state"
    if reason == "height":
        return f"base height {float(base_pos[2]):.3f} m < {HEIGHT_FRACTION} x {nominal_base_height:.3f} m"
    if reason == "tilt":
        return f"tilt {tilt_deg(base_quat):.1f} deg > {MAX_TILT_DEG:.0f} deg"
    if reason == "non_foot_contact":
        return "non-foot contact with the floor"
    raise ValueError(f"unknown fall reason {reason!r}; known: {FALL_REASONS}")


def fall_reason(base_pos, base_quat, non_foot_contact: bool, nominal_base_height: float) -> str | None:
    """Why one robot has fallen (human-readable), or None: :func:`fall_flags` for N = 1."""
    base_pos, base_quat = np.asarray(base_pos, dtype=float), np.asarray(base_quat, dtype=float)
    fell, reasons = fall_flags(base_pos[None], base_quat[None], np.array([non_foot_contact]), nominal_base_height)
    if not fell[0]:
        return None
    key = next(k for k in FALL_REASONS if reasons[k][0])
    return describe_fall(key, base_pos, base_quat, nominal_base_height)


def detect_fall(state: GroundTruth, nominal_base_height: float) -> str | None:
    """:func:`fall_reason` of one :class:`eco_mpc.state.GroundTruth`, whenever it is called (no rate:
    a bench run checks through :class:`FallMonitor`)."""
    return fall_reason(state.base_pos, state.base_quat, state.non_foot_contact, nominal_base_height)


class FallMonitor:
    """The fall rule at its rate, for a loop that steps one robot 1 ms at a time.

    Call :meth:`update` after every physics step with the number of physics steps since the reset
    (1 after the first); it checks the rule when that number is a multiple of ``period_steps``
    (``FALL_CHECK_STEPS``, the training environment's steps) and returns the reason of a fall, else None.
    """

    def __init__(self, nominal_base_height: float, period_steps: int = FALL_CHECK_STEPS):
        if isinstance(period_steps, bool) or not isinstance(period_steps, (int, np.integer)) or period_steps < 1:
            raise ValueError(f"period_steps must be a positive integer, got {period_steps!r}")
        self.nominal_base_height = float(nominal_base_height)
        self.period_steps = int(period_steps)

    def due(self, step_index: int) -> bool:
        """Whether the rule is checked after physics step ``step_index``."""
        return step_index % self.period_steps == 0

    def update(self, step_index: int, base_pos, base_quat, non_foot_contact: bool) -> str | None:
        """The fall reason after physics step ``step_index`` (since the reset), or None (no fall, or
        not a checking step)."""
        if not self.due(step_index):
            return None
        return fall_reason(base_pos, base_quat, non_foot_contact, self.nominal_base_height)
