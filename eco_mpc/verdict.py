"""The bench's verdict on a run: what it measured from the ground truth, as a typed record that only
the runner fills. A controller's own statistics never enter it (the runner keeps them under
``controller_stats``).

Speed is the distance along the path over the metering window divided by its duration: the true base
velocity projected on the instantaneous heading, integrated every tick (:class:`PathMeter`), so a
turning run counts its arc whatever the turn; the lateral speed is the same on the instantaneous left
axis. Power, CoT and J/m come from :class:`eco_mpc.energy.EnergyMeter` on the true joint
velocities; CoT and J/m use the path distance.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from eco_mpc.provenance import package_versions
from eco_mpc.state import GroundTruth
from models.rotations import quat_wxyz_to_matrix, yaw_of_matrix, yaw_of_quat


@dataclass(frozen=True)
class BenchVerdict:
    """What the bench measured (SI units; None where the run gave no metering window)."""

    duration_s: float
    fell: bool
    fall_reason: str | None
    fall_time_s: float | None
    mech_power_w: float | None
    positive_power_w: float | None
    motor_power_w: float | None
    electrical_power_w: float | None
    winding_resistance_ohm: float | None
    eco_energy_j: float | None
    metered_s: float | None
    cot: float | None
    energy_per_m_j: float | None
    mean_speed_mps: float | None
    mean_lateral_speed_mps: float | None
    path_distance_m: float | None
    lateral_drift_m: float | None
    window_start_s: float
    yaw_change_deg: float
    commanded_yaw_change_deg: float
    yaw_drift_deg: float
    base_height_m: float
    nominal_base_height_m: float
    sim_time_s: float
    wall_time_s: float
    real_time_factor: float | None
    mass_kg: float
    seed: int
    versions: dict
    actuator: object
    sim: object
    #: the run's Table II draw and the plant it gave (:attr:`eco_mpc.simulator.Simulator.plant_draw`;
    #: None without randomization): with the seed and ``sim`` it reproduces the run
    randomization: dict | None = None

    def to_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}


_ENERGY_KEYS = ("mech_power_w", "positive_power_w", "motor_power_w", "electrical_power_w",
                "winding_resistance_ohm", "eco_energy_j", "metered_s", "cot", "energy_per_m_j")


def measure(sim, seed, duration_s, truth: GroundTruth, window_truth: GroundTruth | None, meter, fall_reason,
            fall_time, wall, events, window_start_s, yaw_change_deg, *, path: PathMeter) -> BenchVerdict:
    """The verdict of a finished run from the simulator, the last and window-start ground truths, the
    energy meter and the path meter (both fed over the same window)."""
    mass = sim.total_mass
    values = dict.fromkeys(_ENERGY_KEYS)
    values.update(mean_speed_mps=None, mean_lateral_speed_mps=None, path_distance_m=None, lateral_drift_m=None)
    if window_truth is not None and meter.steps > 0:
        # the lateral drift's straight line: the window's mean heading over its first second (PathMeter)
        heading0 = path.reference_heading
        if heading0 is None:
            heading0 = yaw_of(window_truth.base_quat)
        d = truth.base_pos[:2] - window_truth.base_pos[:2]
        forward = path.forward_m
        energy = meter.summary(distance_m=max(forward, 0.0), mass_kg=mass)
        values.update({k: energy[k] for k in _ENERGY_KEYS})
        values["mean_speed_mps"] = forward / meter.duration_s
        values["mean_lateral_speed_mps"] = path.lateral_m / meter.duration_s
        values["path_distance_m"] = forward
        c, s = np.cos(heading0), np.sin(heading0)
        # sideways displacement in the window's reference heading frame, less what vy commanded; a
        # turning run has no straight line to drift from, so it reports none
        t0 = window_truth.t
        turn_deg = np.degrees(_commanded_integral(events, t0, truth.t, "yaw_rate"))
        values["lateral_drift_m"] = (None if abs(turn_deg) > 5.0 else
                                     float(-s * d[0] + c * d[1] - _commanded_integral(events, t0, truth.t, "vy")))
    commanded_yaw = _commanded_yaw_deg(events, truth.t)
    return BenchVerdict(
        duration_s=duration_s, fell=fall_reason is not None, fall_reason=fall_reason, fall_time_s=fall_time,
        window_start_s=window_start_s, yaw_change_deg=yaw_change_deg, commanded_yaw_change_deg=commanded_yaw,
        yaw_drift_deg=yaw_change_deg - commanded_yaw, base_height_m=float(sim.above_floor(truth.base_pos)[2]),
        nominal_base_height_m=sim.nominal_base_height, sim_time_s=float(truth.t), wall_time_s=wall,
        real_time_factor=float(truth.t / wall) if wall > 0 else None, mass_kg=mass, seed=seed,
        versions=package_versions(), actuator=sim.actuator_config, sim=sim.config,
        randomization=getattr(sim, "plant_draw", None), **values)


class EstimationError:
    """RMS error of a controller's state estimate against the ground truth, accumulated per tick.

    The estimate is a dict (``controller.estimated_state()``) with any of ``base_lin_vel`` (world,
    m/s), ``base_pos`` (world, m; only its height is scored, the horizontal position of a legged
    odometry drifts by design) and ``base_quat`` (w, x, y, z; scored as the tilt error and, apart,
    the yaw error), and ``estimator`` (its name). The bench computes the errors; the controller only
    reports what it believes.
    """

    def __init__(self):
        self.n = 0
        self._sq = {"base_vel_xy_mps": 0.0, "base_vel_z_mps": 0.0, "base_height_m": 0.0, "tilt_deg": 0.0,
                    "yaw_deg": 0.0}
        self._max = dict.fromkeys(self._sq, 0.0)
        self._seen = set()
        self.name = None

    def add(self, estimate: dict | None, truth: GroundTruth) -> None:
        if not estimate:
            return
        self.n += 1
        self.name = estimate.get("estimator", self.name)
        # plain floats: this runs every 1 kHz tick inside the timed loop
        v = estimate.get("base_lin_vel")
        if v is not None:
            vt = truth.base_lin_vel
            self._score("base_vel_xy_mps", math.hypot(float(v[0]) - float(vt[0]), float(v[1]) - float(vt[1])))
            self._score("base_vel_z_mps", abs(float(v[2]) - float(vt[2])))
        p = estimate.get("base_pos")
        if p is not None:
            self._score("base_height_m", abs(float(p[2]) - float(truth.base_pos[2])))
        quat = estimate.get("base_quat")
        if quat is not None:
            tilt, yaw = _tilt_yaw_error_deg(quat, truth.base_quat)
            self._score("tilt_deg", tilt)
            self._score("yaw_deg", yaw)

    def _score(self, key: str, e: float) -> None:
        self._seen.add(key)
        self._sq[key] += e * e
        if e > self._max[key]:
            self._max[key] = e

    def summary(self) -> dict | None:
        if self.n == 0:
            return None
        out = {"estimator": self.name, "samples": self.n}
        for k in self._sq:
            if k in self._seen:
                out[f"{k}_rms"] = math.sqrt(self._sq[k] / self.n)
                out[f"{k}_max"] = self._max[k]
        return out


def _tilt_yaw_error_deg(q_est, q_true) -> tuple[float, float]:
    """(tilt error, yaw error) in degrees between two orientations (w, x, y, z): the angle between
    their body z axes, and the difference of their headings (the yaw of each body x axis)."""
    r_est, r_true = quat_wxyz_to_matrix(q_est), quat_wxyz_to_matrix(q_true)
    cos_tilt = max(-1.0, min(1.0, float(r_est[:, 2] @ r_true[:, 2])))
    dyaw = wrap_angle(yaw_of_matrix(r_est) - yaw_of_matrix(r_true))
    return math.degrees(math.acos(cos_tilt)), abs(math.degrees(dyaw))


def yaw_of(quat_wxyz) -> float:
    """Heading (rad) of the base x axis (the rotation toolkit's yaw)."""
    return yaw_of_quat(quat_wxyz)


def wrap_angle(a: float) -> float:
    """a wrapped to (-pi, pi] (rad), as the angle of exp(i a)."""
    return math.atan2(math.sin(a), math.cos(a))


class PathMeter:
    """Distance along the path, integrated every physics step from the true base velocity (world
    frame) and heading: forward on the instantaneous heading, lateral on the instantaneous left axis.
    With MuJoCo's position update from the new velocity, a straight run's forward distance equals its
    displacement along the heading to round-off.

    It also keeps the window's reference heading for the lateral drift: the direction of the mean of
    the heading unit vectors over the window's first ``reference_s`` seconds (two or more gait cycles).
    The pelvis yaws back and forth with every step (a few tenths of a degree), so its heading at one
    instant is off the walking direction by up to that much, which over a long run reads as drift
    (0.5 deg over 90 m is 0.8 m)."""

    reference_s = 1.0

    def __init__(self, dt: float):
        self.dt = float(dt)
        self.forward_m = 0.0
        self.lateral_m = 0.0
        self.steps = 0
        self._reference_steps = max(1, int(round(self.reference_s / self.dt)))
        self._heading_sum = [0.0, 0.0]

    @property
    def reference_heading(self) -> float | None:
        """The window's reference heading (rad, world yaw), None before the first step."""
        if self.steps == 0:
            return None
        return math.atan2(self._heading_sum[1], self._heading_sum[0])

    def update(self, base_quat, base_lin_vel) -> None:
        """One step: the base orientation (w, x, y, z) and velocity (m/s, world) after it. The heading
        is the base x axis on the horizontal plane, read from the quaternion without trigonometry."""
        w, x, y, z = base_quat.tolist() if hasattr(base_quat, "tolist") else base_quat
        hx, hy = 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z)
        n = math.sqrt(hx * hx + hy * hy)
        c, s = (hx / n, hy / n) if n > 0.0 else (1.0, 0.0)
        vx, vy = float(base_lin_vel[0]), float(base_lin_vel[1])
        self.forward_m += (c * vx + s * vy) * self.dt
        self.lateral_m += (c * vy - s * vx) * self.dt
        if self.steps < self._reference_steps:
            self._heading_sum[0] += c
            self._heading_sum[1] += s
        self.steps += 1


def _commanded_integral(events: list, t_start: float, t_end: float, field: str) -> float:
    """Integral of a piecewise-constant command component over [t_start, t_end] (stop events count 0)."""
    total = 0.0
    for i, ev in enumerate(events):
        t1 = events[i + 1].t_s if i + 1 < len(events) else t_end
        lo, hi = max(ev.t_s, t_start), min(t1, t_end)
        if hi > lo and not ev.stop:
            total += getattr(ev, field) * (hi - lo)
    return float(total)


def _commanded_yaw_deg(events: list, t_end: float) -> float:
    return float(np.degrees(_commanded_integral(events, 0.0, t_end, "yaw_rate")))
