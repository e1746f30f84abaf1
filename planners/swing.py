"""Swing-foot (ankle) trajectories re-solved every tick toward a moving foothold and end time.

Per axis the curve is a quintic with position, velocity and acceleration fixed at both ends of a
segment (a quintic Hermite segment). x and y run in one segment from the current desired state to
(target, 0, 0) at t_end. z runs in two segments: up to (z_apex, 0, 0) at t_apex, then down to
(z_touchdown, -v_late, 0) at t_end, with

    z_apex      = stance ankle z + apex_height      (0.035 m), t_apex = t_start + apex_time (0.10 s)
    z_touchdown = target ankle z - touchdown_depth  (the foot aims 2 mm below the ground)

After t_end (late contact) x, y hold the target and z keeps descending, so that the curve stays C1
and the foot keeps pressing down until contact is detected: from v_late it speeds up at a_search to
the search speed v_search and then holds it (:func:`late_descent`); with v_search <= v_late it
stays at v_late. A foot that lands where the ground is lower than planned (the downhill side of a
sideways slope, a step down) finds it in about sqrt(2 dz / a_search) instead of dz / v_late.

Re-solving starts each segment from the CURRENT DESIRED state (not the measured one), so the
reference is C2 at every replan; with an unchanged target the re-solved curve is the same curve.
Within ``min_horizon`` of a segment's end the segment is kept (a quintic over a vanishing interval
is ill-conditioned), which also freezes the target in the last ticks.

Two interchangeable implementations: :class:`QuinticSwing` (power basis) and :class:`BezierSwing`
(degree-5 Bezier / Bernstein basis; identical curves for identical boundary data, and its control
points bound the curve, e.g. for clearance checks).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class SwingConfig:
    """apex_height [m] above the stance ankle, apex_time [s] after lift-off, touchdown_depth [m]
    below the target, late_descent_speed [m/s] (the touchdown vz, where the late descent starts),
    search_speed [m/s] and search_accel [m/s^2] (the late descent's top speed and how fast it gets
    there), min_horizon [s]."""

    apex_height: float = 0.035
    apex_time: float = 0.10
    touchdown_depth: float = 0.002
    late_descent_speed: float = 0.05
    search_speed: float = 0.3
    search_accel: float = 10.0
    min_horizon: float = 0.005

    def __post_init__(self) -> None:
        for name, lo, hi in (("apex_height", 0.0, 0.5), ("apex_time", 0.0, 2.0),
                             ("touchdown_depth", 0.0, 0.05), ("late_descent_speed", 0.0, 2.0),
                             ("search_speed", 0.0, 2.0), ("search_accel", 0.0, 1000.0),
                             ("min_horizon", 0.0, 0.1)):
            v = getattr(self, name)
            if not (math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"{name} must be in [{lo}, {hi}], got {v!r}")
        if self.apex_time <= self.min_horizon:
            raise ValueError(f"apex_time must exceed min_horizon ({self.min_horizon}), got {self.apex_time}")


class SwingTrajectory(Protocol):
    """What a controller needs from a swing-foot reference."""

    def start(self, t0: float, pos0, target, t_end: float, stance_ankle_z: float,
              vel0=None, acc0=None) -> None: ...

    def update(self, t: float, target=None, t_end: float | None = None) -> None: ...

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...


# --------------------------------------------------------------------------------- segments
def _quintic_coefficients(h: float, p0: float, v0: float, a0: float, p1: float, v1: float,
                          a1: float) -> tuple[float, ...]:
    """c_0..c_5 of the quintic on [0, h] with (p, v, a) = (p0, v0, a0) at 0 and (p1, v1, a1) at h."""
    dp = p1 - p0
    return (p0, v0, 0.5 * a0,
            (20 * dp - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h * h) / (2 * h ** 3),
            (-30 * dp + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h * h) / (2 * h ** 4),
            (12 * dp - 6 * (v1 + v0) * h - (a0 - a1) * h * h) / (2 * h ** 5))


class QuinticSegment:
    """x(t0 + s) = sum_i c_i s^i, s in [0, h], matching (p, v, a) at both ends (any dimension).

    The coefficients are kept per axis as plain floats: a swing curve has two or three axes and is
    solved and sampled every tick, where array operations on 2-vectors cost more than the math.
    """

    def __init__(self, t0, t1, p0, v0, a0, p1, v1, a1):
        h = t1 - t0
        if not h > 0:
            raise ValueError(f"segment duration must be positive, got {h}")
        ends = [np.asarray(q, dtype=float) for q in (p0, v0, a0, p1, v1, a1)]
        shape = ends[0].shape
        if any(e.shape != shape for e in ends):
            shape = np.broadcast_shapes(*(e.shape for e in ends))
            ends = [np.broadcast_to(e, shape) for e in ends]
        self._fit(t0, t1, shape, [e.reshape(-1).tolist() for e in ends])

    @classmethod
    def from_axes(cls, t0: float, t1: float, p0, v0, a0, p1, v1, a1) -> "QuinticSegment":
        """The segment from end states given as equal-length sequences of floats (no array checks)."""
        h = t1 - t0
        if not h > 0:
            raise ValueError(f"segment duration must be positive, got {h}")
        seg = cls.__new__(cls)
        seg._fit(t0, t1, (len(p0),), (p0, v0, a0, p1, v1, a1))
        return seg

    def _fit(self, t0, t1, shape, columns) -> None:
        self._shape = shape
        self.t0, self.t1 = float(t0), float(t1)
        h = t1 - t0
        self._axes = [_quintic_coefficients(h, *axis) for axis in zip(*columns)]

    @property
    def c(self) -> np.ndarray:
        """(6, *shape) coefficients c_0..c_5."""
        return np.array(self._axes, dtype=float).T.reshape((6,) + self._shape)

    def sample_floats(self, t) -> tuple[list, list, list]:
        """Position, velocity and acceleration at t as lists of floats, one per axis."""
        s = min(max(t - self.t0, 0.0), self.t1 - self.t0)
        pos, vel, acc = [], [], []
        for c0, c1, c2, c3, c4, c5 in self._axes:
            pos.append(c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5)))))
            vel.append(c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5))))
            acc.append(2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5)))
        return pos, vel, acc

    def sample(self, t):
        shape = self._shape
        if not shape:  # scalar end states give scalars
            return tuple(np.float64(x[0]) for x in self.sample_floats(t))
        return tuple(np.array(x).reshape(shape) for x in self.sample_floats(t))


class BezierSegment:
    """Degree-5 Bezier in normalised time u = (t - t0) / h with control points from end states."""

    def __init__(self, t0, t1, p0, v0, a0, p1, v1, a1):
        h = t1 - t0
        if not h > 0:
            raise ValueError(f"segment duration must be positive, got {h}")
        p0, v0, a0, p1, v1, a1 = (np.asarray(q, dtype=float) for q in (p0, v0, a0, p1, v1, a1))
        self.t0, self.t1, self.h = float(t0), float(t1), h
        # B'(0) = 5 (P1 - P0) / h,  B''(0) = 20 (P2 - 2 P1 + P0) / h^2 (and mirrored at u = 1)
        q1 = p0 + v0 * h / 5.0
        q2 = 2 * q1 - p0 + a0 * h * h / 20.0
        q4 = p1 - v1 * h / 5.0
        q3 = 2 * q4 - p1 + a1 * h * h / 20.0
        self.ctrl = np.array([p0, q1, q2, q3, q4, p1])

    @staticmethod
    def _bernstein(points, u):
        pts = points.copy()
        for r in range(1, len(points)):
            pts = (1 - u) * pts[:-1] + u * pts[1:]
        return pts[0]

    def sample(self, t):
        u = min(max((t - self.t0) / self.h, 0.0), 1.0)
        P = self.ctrl
        d1 = 5.0 * np.diff(P, axis=0)
        d2 = 4.0 * np.diff(d1, axis=0)
        return (self._bernstein(P, u), self._bernstein(d1, u) / self.h,
                self._bernstein(d2, u) / self.h ** 2)

    @classmethod
    def from_axes(cls, t0: float, t1: float, p0, v0, a0, p1, v1, a1) -> "BezierSegment":
        return cls(t0, t1, p0, v0, a0, p1, v1, a1)

    def sample_floats(self, t) -> tuple[list, list, list]:
        pos, vel, acc = self.sample(t)
        return np.ravel(pos).tolist(), np.ravel(vel).tolist(), np.ravel(acc).tolist()


def late_descent(cfg: SwingConfig, z_touchdown: float, late_s: float) -> tuple[float, float, float]:
    """(z, vz, az) of the ankle ``late_s`` seconds after the curve's end at z_touchdown (m, m/s, m/s^2):
    from vz = -v0 (v0 = late_descent_speed) the descent speeds up at a = search_accel until it reaches
    v1 = search_speed, then holds it,

        z = z_td - v0 s - a s^2 / 2              for s < s1 = (v1 - v0) / a,
        z = z_td - v0 s1 - a s1^2 / 2 - v1 (s - s1)   after,

    and with v1 <= v0 (or a = 0) it stays at v0: z = z_td - v0 s."""
    v0, v1, a = cfg.late_descent_speed, cfg.search_speed, cfg.search_accel
    if v1 <= v0 or a <= 0.0:
        return z_touchdown - v0 * late_s, -v0, 0.0
    s1 = (v1 - v0) / a
    if late_s < s1:
        return z_touchdown - (v0 + 0.5 * a * late_s) * late_s, -(v0 + a * late_s), -a
    return z_touchdown - (v0 + 0.5 * a * s1) * s1 - v1 * (late_s - s1), -v1, 0.0


# --------------------------------------------------------------------------------- swing
class _SwingBase:
    _segment = QuinticSegment

    def __init__(self, config: SwingConfig | None = None):
        self.config = config or SwingConfig()
        self._xy = None
        self._z_up = None
        self._z_down = None

    @property
    def started(self) -> bool:
        return self._xy is not None

    def start(self, t0: float, pos0, target, t_end: float, stance_ankle_z: float,
              vel0=None, acc0=None) -> None:
        """Lift-off at t0 from pos0 (3,) [m] toward target (3,) (ankle xyz when flat on the ground)."""
        cfg = self.config
        pos0 = np.asarray(pos0, dtype=float).reshape(3)
        vel0 = np.zeros(3) if vel0 is None else np.asarray(vel0, dtype=float).reshape(3)
        acc0 = np.zeros(3) if acc0 is None else np.asarray(acc0, dtype=float).reshape(3)
        if not t_end - t0 > cfg.apex_time + cfg.min_horizon:
            raise ValueError(f"swing duration t_end - t0 = {t_end - t0:.4f} s must exceed "
                             f"apex_time + min_horizon = {cfg.apex_time + cfg.min_horizon:.4f} s")
        self.t_start = float(t0)
        self.t_apex = float(t0) + cfg.apex_time
        self.z_apex = float(stance_ankle_z) + cfg.apex_height
        self._set_target(target, t_end)
        self._solve_from(self.t_start, pos0.tolist(), vel0.tolist(), acc0.tolist())

    def _set_target(self, target, t_end):
        cfg = self.config
        target = np.array(target, dtype=float).reshape(3)
        self.target = target
        self._target_xyz = target.tolist()
        # the down segment needs some time after the apex
        self.t_end = max(float(t_end), self.t_apex + cfg.min_horizon)
        self.z_touchdown = float(target[2]) - cfg.touchdown_depth

    def _solve_from(self, t, pos: list, vel: list, acc: list):
        """Re-fit the segments from the state (pos, vel, acc: lists of 3 floats) at time t."""
        cfg = self.config
        seg = self._segment.from_axes
        z2 = [0.0, 0.0]
        self._xy = seg(t, self.t_end, pos[:2], vel[:2], acc[:2], self._target_xyz[:2], z2, z2)
        if t < self.t_apex:
            if self.t_apex - t >= cfg.min_horizon or self._z_up is None:
                self._z_up = seg(t, self.t_apex, pos[2:], vel[2:], acc[2:], [self.z_apex], [0.0], [0.0])
            self._z_down = seg(self.t_apex, self.t_end, [self.z_apex], [0.0], [0.0],
                               [self.z_touchdown], [-cfg.late_descent_speed], [0.0])
        else:
            self._z_up = None
            self._z_down = seg(t, self.t_end, pos[2:], vel[2:], acc[2:],
                               [self.z_touchdown], [-cfg.late_descent_speed], [0.0])

    def update(self, t: float, target=None, t_end: float | None = None) -> None:
        """Re-solve from the current desired state at time t toward a new target / end time."""
        if not self.started:
            raise RuntimeError("call start() before update()")
        if t >= self.t_end - self.config.min_horizon:
            return  # touchdown is imminent or late: keep the curve (and the descent)
        pos, vel, acc = self._sample_lists(t)
        new_end = self.t_end if t_end is None else max(float(t_end), t + self.config.min_horizon)
        self._set_target(self.target if target is None else target, new_end)
        self._solve_from(t, pos, vel, acc)

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Desired ankle position [m], velocity [m/s] and acceleration [m/s^2] at time t."""
        if not self.started:
            raise RuntimeError("call start() before sample()")
        pos, vel, acc = self._sample_lists(t)
        return np.array(pos), np.array(vel), np.array(acc)

    def _sample_lists(self, t: float) -> tuple[list, list, list]:
        """:meth:`sample` as lists of floats."""
        if t > self.t_end:
            z, vz, az = late_descent(self.config, self.z_touchdown, t - self.t_end)
            x, y, _ = self._target_xyz
            return [x, y, z], [0.0, 0.0, vz], [0.0, 0.0, az]
        pxy, vxy, axy = self._xy.sample_floats(t)
        seg_z = self._z_up if (self._z_up is not None and t < self.t_apex) else self._z_down
        pz, vz, az = seg_z.sample_floats(t)
        return pxy + pz, vxy + vz, axy + az


class QuinticSwing(_SwingBase):
    """Swing trajectory from quintic polynomials (power basis); see the module docstring."""

    _segment = QuinticSegment


class BezierSwing(_SwingBase):
    """Swing trajectory from degree-5 Bezier segments; same boundary data as :class:`QuinticSwing`."""

    _segment = BezierSegment

    def height_bound(self) -> float:
        """Upper bound on the swing z over the remaining curve (max of the z control points)."""
        segs = [s for s in (self._z_up, self._z_down) if s is not None]
        return float(max(s.ctrl.max() for s in segs))
