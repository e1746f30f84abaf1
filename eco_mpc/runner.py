"""Run one controller on the MuJoCo bench: step, meter, detect falls, record, summarise.

The runner owns the simulator; the controller sees only RobotState and answers with ActuatorCommands.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from eco_mpc.actuator import ActuatorConfig
from eco_mpc.energy import EnergyMeter
from eco_mpc.falls import detect_fall
from eco_mpc.provenance import dumps, package_versions
from eco_mpc.simulator import Push, SimConfig, Simulator
from eco_mpc.state import RobotState
from models.bruce_data import JOINT_NAMES


@dataclass(frozen=True)
class CommandEvent:
    """From ``t_s`` on, the velocity command is (vx m/s, vy m/s, yaw_rate rad/s); ``stop`` asks a walking
    controller to return to standing."""

    t_s: float
    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0
    stop: bool = False


@dataclass
class RunResult:
    summary: dict
    trajectory: dict = field(repr=False)

    def save(self, out_dir: str | os.PathLike) -> Path:
        """Write summary.json and trajectory.npz (compressed) atomically into out_dir."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        tmp = out / ".trajectory.tmp.npz"
        # joint_names: the order of q, qdot and tau (docs/outputs.md)
        np.savez_compressed(tmp, joint_names=np.array(JOINT_NAMES), **self.trajectory)
        os.replace(tmp, out / "trajectory.npz")
        tmp = out / ".summary.json.tmp"
        tmp.write_text(json.dumps(json.loads(dumps(self.summary)), indent=2) + "\n")
        os.replace(tmp, out / "summary.json")
        return out


def yaw_of(quat_wxyz: np.ndarray) -> float:
    w, x, y, z = np.asarray(quat_wxyz, dtype=float).tolist()
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _wrap_angle(a: float) -> float:
    """a wrapped to (-pi, pi] (rad), as the angle of exp(i a)."""
    return math.atan2(math.sin(a), math.cos(a))


def run_controller(controller, duration_s: float, seed: int = 0, pose: str | np.ndarray | None = None,
                   sim_config: SimConfig | None = None, actuator_config: ActuatorConfig | None = None,
                   commands: list[CommandEvent] | None = None, pushes: list[Push] | None = None,
                   window_start_s: float = 0.0, stop_on_fall: bool = True, record: bool = True,
                   winding_resistance: float = 0.2, on_step=None, push_triggers=None) -> RunResult:
    """Run ``controller`` for ``duration_s`` seconds of simulated time at 1 kHz.

    ``pose`` (a name in models.POSES or 16 joint values) defaults to the controller's own
    ``start_pose`` (a policy starts from its training pose), else the vendor stance.
    Power, speed and CoT are averaged over [window_start_s, end]. A fall ends the run early when
    ``stop_on_fall`` (the summary says so). ``on_step(state)`` is called after each physics step
    (e.g. a live viewer). Each of ``push_triggers`` is called with every new state and returns the
    pushes to start now (e.g. at a foot's lift-off, seen in the contact flags); the runner adds them.
    """
    if not (0.0 < duration_s <= 3600.0):
        raise ValueError(f"duration_s={duration_s} must be in (0, 3600]")
    if not (0.0 <= window_start_s < duration_s):
        raise ValueError(f"window_start_s={window_start_s} must be in [0, duration_s={duration_s})")
    if actuator_config is None:
        actuator_config = getattr(controller, "actuator_config", lambda: ActuatorConfig())()
    sim = Simulator(sim_config or SimConfig(), actuator_config)
    if pose is None:
        pose = getattr(controller, "start_pose", "vendor_stance")
    state = sim.reset(pose, seed)
    for p in pushes or []:
        sim.add_push(p)
    events = sorted(commands or [], key=lambda e: e.t_s)
    set_command = getattr(controller, "set_command", None)
    controller.reset(state)
    meter = EnergyMeter(dt=sim.dt, winding_resistance=winding_resistance)
    n_steps = int(round(duration_s / sim.dt))
    window_step = int(round(window_start_s / sim.dt))
    rec = _Recorder(n_steps) if record else None
    fall_reason, fall_time = None, None
    window_state = state if window_step == 0 else None
    k_event = 0
    yaw_prev, yaw_total = yaw_of(state.base_quat), 0.0
    wall0 = time.perf_counter()
    k = 0
    for k in range(n_steps):
        while k_event < len(events) and events[k_event].t_s <= state.t + 1e-9:
            ev = events[k_event]
            if set_command is not None:
                set_command(ev.vx, ev.vy, ev.yaw_rate, stop=ev.stop)
            k_event += 1
        command = controller.step(state, state.t)
        state = sim.step(command)
        yaw_now = yaw_of(state.base_quat)
        yaw_total += _wrap_angle(yaw_now - yaw_prev)
        yaw_prev = yaw_now
        if k + 1 > window_step:
            meter.update(state.tau, state.qdot)
        if k + 1 == window_step:
            window_state = state
        if rec is not None:
            rec.add(state, sim.push_force(state.t - sim.dt))
        if on_step is not None:
            on_step(state)
        for trigger in push_triggers or ():
            for p in trigger(state):
                sim.add_push(p)
        reason = detect_fall(state, sim.nominal_base_height)
        if reason is not None and fall_reason is None:
            fall_reason, fall_time = reason, state.t
            if stop_on_fall:
                break
    wall = time.perf_counter() - wall0
    summary = _summary(controller, sim, seed, duration_s, state, window_state, meter,
                       fall_reason, fall_time, wall, events, window_start_s, float(np.degrees(yaw_total)))
    summary["pushes"] = [dataclasses.asdict(p) for p in sim.pushes]
    trajectory = rec.arrays() if rec is not None else {}
    return RunResult(summary, trajectory)


def _summary(controller, sim, seed, duration_s, state, window_state, meter, fall_reason,
             fall_time, wall, events, window_start_s, yaw_change_deg) -> dict:
    mass = sim.total_mass
    out = {
        "controller": getattr(controller, "name", type(controller).__name__),
        "controller_config": controller.config() if hasattr(controller, "config") else {},
        "duration_s": duration_s,
        "fell": fall_reason is not None,
        "fall_reason": fall_reason,
        "fall_time_s": fall_time,
    }
    if window_state is not None and meter.steps > 0:
        heading0 = yaw_of(window_state.base_quat)
        d = state.base_pos[:2] - window_state.base_pos[:2]
        # distance along the mean heading of the window, so turning runs count their arc progress
        forward = _forward_progress(window_state, state)
        energy = meter.summary(distance_m=max(forward, 0.0), mass_kg=mass)
        out.update({k: energy[k] for k in ("mech_power_w", "positive_power_w", "motor_power_w",
                                            "electrical_power_w", "winding_resistance_ohm", "eco_energy_j",
                                            "metered_s", "cot", "energy_per_m_j")})
        out["mean_speed_mps"] = forward / meter.duration_s
        c, s = np.cos(heading0), np.sin(heading0)
        # sideways displacement in the window's initial heading frame, less what vy commanded; a
        # turning run has no straight line to drift from, so it reports none
        t0 = window_state.t
        turn_deg = np.degrees(_commanded_integral(events, t0, state.t, "yaw_rate"))
        out["lateral_drift_m"] = (None if abs(turn_deg) > 5.0 else
                                  float(-s * d[0] + c * d[1] - _commanded_integral(events, t0, state.t, "vy")))
    else:
        out.update({"mech_power_w": None, "positive_power_w": None, "motor_power_w": None,
                    "mean_speed_mps": None, "cot": None, "energy_per_m_j": None})
    commanded_yaw = _commanded_yaw_deg(events, state.t)
    out.update({
        "window_start_s": window_start_s,
        "yaw_change_deg": yaw_change_deg,
        "commanded_yaw_change_deg": commanded_yaw,
        "yaw_drift_deg": yaw_change_deg - commanded_yaw,
        "base_height_m": float(state.base_pos[2]),
        "nominal_base_height_m": sim.nominal_base_height,
        "sim_time_s": float(state.t),
        "wall_time_s": wall,
        "real_time_factor": float(state.t / wall) if wall > 0 else None,
        "mass_kg": mass,
        "seed": seed,
        "versions": package_versions(),
        "actuator": sim.actuator_config,
        "sim": sim.config,
    })
    if hasattr(controller, "stats"):
        out.update(controller.stats())
    return out


def _forward_progress(s0: RobotState, s1: RobotState) -> float:
    """Distance travelled along the base heading, integrated from the start/end heading average."""
    y0, y1 = yaw_of(s0.base_quat), yaw_of(s1.base_quat)
    ym = np.arctan2(np.sin(y0) + np.sin(y1), np.cos(y0) + np.cos(y1))
    d = s1.base_pos[:2] - s0.base_pos[:2]
    dyaw = np.angle(np.exp(1j * (y1 - y0)))
    chord = float(np.cos(ym) * d[0] + np.sin(ym) * d[1])
    # a chord of a circular arc under-reads the arc by sin(a/2)/(a/2)
    half = abs(dyaw) / 2
    return chord / (np.sin(half) / half) if half > 1e-6 else chord


def _commanded_integral(events: list[CommandEvent], t_start: float, t_end: float, field: str) -> float:
    """Integral of a piecewise-constant command component over [t_start, t_end] (stop events count 0)."""
    total = 0.0
    for i, ev in enumerate(events):
        t1 = events[i + 1].t_s if i + 1 < len(events) else t_end
        lo, hi = max(ev.t_s, t_start), min(t1, t_end)
        if hi > lo and not ev.stop:
            total += getattr(ev, field) * (hi - lo)
    return float(total)


def _commanded_yaw_deg(events: list[CommandEvent], t_end: float) -> float:
    return float(np.degrees(_commanded_integral(events, 0.0, t_end, "yaw_rate")))


class _Recorder:
    """Preallocated 1 kHz trajectory buffers."""

    def __init__(self, n: int):
        self.n = 0
        self.buf = {
            "t": np.zeros(n), "base_pos": np.zeros((n, 3)), "base_quat": np.zeros((n, 4)),
            "base_lin_vel": np.zeros((n, 3)), "base_ang_vel": np.zeros((n, 3)), "q": np.zeros((n, 16)),
            "qdot": np.zeros((n, 16)), "tau": np.zeros((n, 16)), "contact": np.zeros((n, 4), dtype=bool),
            "contact_force": np.zeros((n, 4, 3)), "push_force": np.zeros((n, 3)),
        }

    def add(self, s: RobotState, push_force: np.ndarray) -> None:
        i, b = self.n, self.buf
        b["t"][i] = s.t
        b["base_pos"][i] = s.base_pos
        b["base_quat"][i] = s.base_quat
        b["base_lin_vel"][i] = s.base_lin_vel
        b["base_ang_vel"][i] = s.base_ang_vel
        b["q"][i] = s.q
        b["qdot"][i] = s.qdot
        b["tau"][i] = s.tau
        b["contact"][i] = s.contact
        b["contact_force"][i] = s.contact_force
        b["push_force"][i] = push_force
        self.n += 1

    def arrays(self) -> dict:
        return {k: v[: self.n] for k, v in self.buf.items()}
