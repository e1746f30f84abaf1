"""N-step capturability of the LIP (Koolen et al. 2012) with the planner's reachability limits.

1-D recursion (distances along one direction, from the stance ankle):

    d_0 = r_max
    d_N = (l_max + d_{N-1} - r_max) exp(-omega dt_s) + r_max

r_max: how far the CoP can move inside the foot in that direction; l_max: how far the next ankle
can be placed in that direction; dt_s: the shortest step duration. The DCM is N-step capturable if
|xi - p_ankle| <= d_N; from standing still (xi = c) the recoverable CoM velocity is v_N = omega d_N.

Mid-step, with ``t_r`` left before the earliest touchdown, the first step uses t_r instead of dt_s:
d_1(t_r) = (l_max + d_0 - r_max) exp(-omega t_r) + r_max = l_max exp(-omega t_r) + r_max.
(The reference notes write (l_max - r_max) exp(-omega t_r) + r_max; that is the same formula when
r_max = 0, which is the lateral case of a line foot; for r_max > 0 this module keeps the form that
follows from the recursion and from integrating the LIP with the CoP held at r_max.)

2-D version used for push sweeps: in the stance heading frame a step may land in the box
x in [-reach_x, reach_x], y in s [lateral_min, lateral_max] (s = +1 for a left swing foot), and the
CoP may sit anywhere on the line foot, x in [-cop_backward, cop_forward], y = 0. The set of DCM
offsets b = xi - p_ankle from which N steps suffice is then an axis-aligned box:

    C_0 = CoP region
    C_N(t) = CoP region * (1 - exp(-omega t))  (+)  exp(-omega t) * (StepBox (+) C_{N-1}(other side))

with (+) the Minkowski sum, t = t_r for the current step and step_time_min for later ones.
Directions: 'forward' / 'backward' are sagittal; 'outward' is lateral toward the SWING side (away
from the stance leg, where the swing foot can reach far); 'inward' is lateral toward the STANCE
side, where the swing foot cannot cross and the second step must do the work.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models.bruce_data import COP_BACKWARD, COP_FORWARD, total_mass
from planners.config import StepPlannerConfig
from planners.lip import nominal_dcm_offset, side_sign

#: BRUCE's mass (kg), the default of the impulse bounds
MASS = total_mass()


def capture_distances(n_steps: int, l_max: float, r_max: float, omega: float,
                      step_time: float) -> np.ndarray:
    """Koolen N-step capture distances [d_0, ..., d_N] in m (1-D recursion above)."""
    if n_steps < 0:
        raise ValueError(f"n_steps must be >= 0, got {n_steps}")
    if not (omega > 0 and step_time >= 0):
        raise ValueError("omega must be positive and step_time non-negative")
    d = np.empty(n_steps + 1)
    d[0] = r_max
    decay = math.exp(-omega * step_time)
    for k in range(1, n_steps + 1):
        d[k] = (l_max + d[k - 1] - r_max) * decay + r_max
    return d


def mid_step_capture_distance(t_remaining: float, l_max: float, r_max: float, omega: float,
                              d_after: float | None = None) -> float:
    """Capture distance [m] with ``t_remaining`` [s] left before the earliest touchdown.

    d = (l_max + d_after - r_max) exp(-omega t_r) + r_max, where d_after is the capture distance
    available after the touchdown (default d_0 = r_max: the step itself must capture).
    """
    if t_remaining < 0:
        raise ValueError(f"t_remaining must be >= 0 s, got {t_remaining}")
    d_next = r_max if d_after is None else d_after
    return (l_max + d_next - r_max) * math.exp(-omega * t_remaining) + r_max


def recoverable_velocity(capture_distance, omega: float):
    """CoM velocity [m/s] recoverable from standing still: v = omega d."""
    return omega * np.asarray(capture_distance, dtype=float)


@dataclass(frozen=True)
class CaptureRegion:
    """Axis-aligned box of capturable DCM offsets from the stance ankle, heading frame [m]."""

    x_lo: float
    x_hi: float
    y_lo: float
    y_hi: float

    def contains(self, b, tol: float = 1e-12) -> bool:
        return (self.x_lo - tol <= b[0] <= self.x_hi + tol) and (self.y_lo - tol <= b[1] <= self.y_hi + tol)

    def ray_exit(self, b, u) -> float:
        """Largest s >= 0 with b + s u inside the box (b must be inside); inf if unbounded."""
        s_max = math.inf
        for lo, hi, bi, ui in ((self.x_lo, self.x_hi, b[0], u[0]), (self.y_lo, self.y_hi, b[1], u[1])):
            if ui > 1e-15:
                s_max = min(s_max, (hi - bi) / ui)
            elif ui < -1e-15:
                s_max = min(s_max, (lo - bi) / ui)
        return max(s_max, 0.0)


def capture_region(stance_side: str, t_remaining: float, n_steps: int,
                   config: StepPlannerConfig | None = None,
                   cop_forward: float = COP_FORWARD, cop_backward: float = COP_BACKWARD) -> CaptureRegion:
    """N-step capture region (see module docstring) for the current stance foot, n_steps >= 0."""
    cfg = config or StepPlannerConfig()
    if n_steps < 0:
        raise ValueError(f"n_steps must be >= 0, got {n_steps}")
    if t_remaining < 0:
        raise ValueError(f"t_remaining must be >= 0 s, got {t_remaining}")
    w = cfg.omega
    cop = (-cop_backward, cop_forward, 0.0, 0.0)
    # sides of the stance feet, current first; region built from the last step backward
    sides = [side_sign(stance_side) * (-1.0) ** k for k in range(n_steps)]
    region = cop
    for k in reversed(range(n_steps)):
        s = sides[k]
        t = t_remaining if k == 0 else cfg.step_time_min
        e = math.exp(-w * t)
        ylo, yhi = sorted((s * cfg.lateral_min, s * cfg.lateral_max))
        target = (region[0] - cfg.reach_x, region[1] + cfg.reach_x, region[2] + ylo, region[3] + yhi)
        region = tuple((1.0 - e) * cop[i] + e * target[i] for i in range(4))
    return CaptureRegion(*region)


_NAMED = ("forward", "backward", "outward", "inward")


def _direction_vector(direction, stance_side: str) -> np.ndarray:
    s = side_sign(stance_side)
    if isinstance(direction, str):
        table = {"forward": (1.0, 0.0), "backward": (-1.0, 0.0), "outward": (0.0, s), "inward": (0.0, -s)}
        if direction not in table:
            raise ValueError(f"direction must be one of {_NAMED} or an angle in rad, got {direction!r}")
        return np.array(table[direction])
    a = float(direction)
    return np.array([math.cos(a), math.sin(a)])


@dataclass(frozen=True)
class CaptureBound:
    """LIP bound for a push in one direction at one gait phase.

    dcm_margin: largest DCM jump [m] from the nominal gait that some N <= n_steps_max steps can
    still capture; velocity = omega * dcm_margin [m/s]; impulse = mass * velocity [N s];
    n_steps: the N that gave the margin (0 if the nominal DCM itself is not capturable).
    """

    direction: np.ndarray
    tau: float
    dcm_margin: float
    velocity: float
    impulse: float
    n_steps: int


def max_recoverable_dcm_offset(direction, tau: float, stance_side: str = "r", *,
                               mass: float = MASS, n_steps_max: int = 3,
                               command: tuple[float, float] = (0.0, 0.0),
                               config: StepPlannerConfig | None = None,
                               cop_forward: float = COP_FORWARD,
                               cop_backward: float = COP_BACKWARD) -> CaptureBound:
    """Largest DCM jump along ``direction`` that the LIP with the planner's limits can capture.

    direction: 'forward', 'backward' (sagittal), 'outward' (lateral toward the swing side),
        'inward' (lateral toward the stance side; no crossing) or an angle [rad] in the stance
        heading frame (0 = forward, +pi/2 = left).
    tau: time into the current step [s]; the earliest touchdown is at step_time_min, so
        t_r = max(step_time_min - tau, 0).
    The DCM before the push is the nominal periodic-gait one for ``command`` = (vx, vy),
    b = b_nominal exp(omega tau). Uses N = 1..n_steps_max alternating steps and keeps the best.
    """
    cfg = config or StepPlannerConfig()
    if tau < 0:
        raise ValueError(f"tau must be >= 0 s, got {tau}")
    if n_steps_max < 1:
        raise ValueError(f"n_steps_max must be >= 1, got {n_steps_max}")
    u = _direction_vector(direction, stance_side)
    w = cfg.omega
    b = nominal_dcm_offset(command[0], command[1], cfg.step_time, cfg.foot_separation, stance_side, w)
    b = b * math.exp(w * min(tau, cfg.step_time))
    t_r = max(cfg.step_time_min - tau, 0.0)
    best, best_n = 0.0, 0
    for n in range(1, n_steps_max + 1):
        region = capture_region(stance_side, t_r, n, cfg, cop_forward, cop_backward)
        if region.contains(b):
            s = region.ray_exit(b, u)
            if s > best or best_n == 0:
                best, best_n = s, n
    v = w * best
    impulse = best * mass * w  # J / (m omega) = dcm_margin
    return CaptureBound(direction=u, tau=tau, dcm_margin=best, velocity=v, impulse=impulse, n_steps=best_n)


def capturable_impulse(direction, tau: float, mass: float = MASS, stance_side: str = "r",
                       **kwargs) -> float:
    """Largest capturable impulse [N s] at the CoM along ``direction`` at time ``tau`` into a step.

    Same arguments as :func:`max_recoverable_dcm_offset`; J = m omega * dcm_margin.
    """
    return max_recoverable_dcm_offset(direction, tau, stance_side, mass=mass, **kwargs).impulse
