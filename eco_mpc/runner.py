"""Run one controller on the MuJoCo bench: step, sense, meter, detect falls, record, summarise.

The runner owns the simulator; the controller sees only the SensorReadout and answers with
ActuatorCommands. The verdict (fell, speed, power, mass, ...) is the bench's alone
(:mod:`eco_mpc.verdict`); the controller's own statistics go under ``controller_stats``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from eco_mpc.actuator import ActuatorConfig
from eco_mpc.energy import EnergyMeter
from eco_mpc.falls import FallMonitor
from eco_mpc.provenance import dumps
from eco_mpc.simulator import Push, SimConfig, Simulator
from eco_mpc.state import GroundTruth
from eco_mpc.verdict import EstimationError, PathMeter, measure, wrap_angle, yaw_of
from models.bruce_data import JOINT_NAMES


#: physics steps between samples of a controller's state estimate for the estimation-error meter
#: (100 Hz: statistically the same RMS as every tick, at a tenth of the cost inside the timed loop)
ESTIMATE_SAMPLE_STEPS = 10
#: physics steps between samples of the heading for the yaw-change meter
YAW_SAMPLE_STEPS = 10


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


def run_controller(controller, duration_s: float, seed: int = 0, pose: str | np.ndarray | None = None,
                   sim_config: SimConfig | None = None, actuator_config: ActuatorConfig | None = None,
                   commands: list[CommandEvent] | None = None, pushes: list[Push] | None = None,
                   window_start_s: float = 0.0, stop_on_fall: bool = True, record: bool = True,
                   winding_resistance: float = 0.2, on_step=None, push_triggers=None,
                   actuator_overrides: dict | None = None) -> RunResult:
    """Run ``controller`` for ``duration_s`` seconds of simulated time at 1 kHz.

    The controller receives only the :class:`SensorReadout` of each tick (its ``truth`` is filled
    only when the controller declares ``privileged = True``, a labelled ablation). The bench reads the
    :class:`GroundTruth` for the meters, the fall rule, the recorder, ``on_step`` (e.g. a live viewer)
    and ``push_triggers`` (each called with every new ground truth, returning pushes to start now).

    The start pose defaults to the controller's own (``start_pose``). The actuator is the
    controller's own (``controller.actuator_config()``, e.g. a policy's 8.5 N m clamp) with
    ``actuator_overrides`` (field -> value) applied on top; an explicit ``actuator_config`` replaces
    it whole. Power, speed and CoT are averaged over [window_start_s, end]. A fall ends the run early
    when ``stop_on_fall`` (the summary says so).
    """
    if not (0.0 < duration_s <= 3600.0):
        raise ValueError(f"duration_s={duration_s} must be in (0, 3600]")
    if not (0.0 <= window_start_s < duration_s):
        raise ValueError(f"window_start_s={window_start_s} must be in [0, duration_s={duration_s})")
    actuator_config = resolve_actuator_config(controller, actuator_config, actuator_overrides)
    if pose is None:
        pose = getattr(controller, "start_pose", "vendor_stance")
    privileged = bool(getattr(controller, "privileged", False))
    sim = Simulator(sim_config or SimConfig(), actuator_config)
    truth = sim.reset(pose, seed)
    for p in pushes or []:
        sim.add_push(p)
    events = sorted(commands or [], key=lambda e: e.t_s)
    set_command = getattr(controller, "set_command", None)
    sensors = sim.sense()
    controller.reset(replace(sensors, truth=truth) if privileged else sensors)
    estimate = getattr(controller, "estimated_state", None)
    est_err = EstimationError() if estimate is not None else None
    meter = EnergyMeter(dt=sim.dt, winding_resistance=winding_resistance)
    path = PathMeter(sim.dt)
    # the one fall rule at its one rate (every 10 ms, the training environment's checks)
    falls = FallMonitor(sim.nominal_base_height)
    n_steps = int(round(duration_s / sim.dt))
    window_step = int(round(window_start_s / sim.dt))
    rec = _Recorder(n_steps) if record else None
    fall_reason, fall_time = None, None
    window_truth = truth if window_step == 0 else None
    k_event = 0
    yaw_prev, yaw_total = yaw_of(truth.base_quat), 0.0
    # the contact read-out feeds the fall rule (on its checking steps), the recorder, a privileged
    # controller, on_step and the push triggers; with none of the last four it is read only on the
    # fall rule's steps, at the window start and at the end (the other truths carry None there)
    contacts_every_step = record or privileged or on_step is not None or bool(push_triggers)
    wall0 = time.perf_counter()
    for k in range(n_steps):
        while k_event < len(events) and events[k_event].t_s <= truth.t + 1e-9:
            ev = events[k_event]
            if set_command is not None:
                set_command(ev.vx, ev.vy, ev.yaw_rate, stop=ev.stop)
            k_event += 1
        command = controller.step(replace(sensors, truth=truth) if privileged else sensors, sensors.t)
        if est_err is not None and k % ESTIMATE_SAMPLE_STEPS == 0:
            est_err.add(estimate(), truth)
        step = k + 1
        check_fall = falls.due(step)
        truth = sim.step(command, contacts_every_step or check_fall or step == window_step or step == n_steps)
        sensors = sim.sense()
        if step % YAW_SAMPLE_STEPS == 0:
            # the heading unwrapped every 10 ms (a turn of pi in 10 ms is far beyond any gait)
            yaw_now = yaw_of(truth.base_quat)
            yaw_total += wrap_angle(yaw_now - yaw_prev)
            yaw_prev = yaw_now
        if step > window_step:
            # the meters read the true joint velocities, never the encoders
            meter.update(truth.tau, truth.qdot)
            path.update(truth.base_quat, truth.base_lin_vel)
        if step == window_step:
            window_truth = truth
        if rec is not None:
            rec.add(truth, sim.push_force(truth.t - sim.dt))
        if on_step is not None:
            on_step(truth)
        for trigger in push_triggers or ():
            for p in trigger(truth):
                sim.add_push(p)
        # the base height counts from the floor under the base (a slope, a step)
        reason = (falls.update(step, sim.above_floor(truth.base_pos), truth.base_quat, truth.non_foot_contact)
                  if check_fall else None)
        if reason is not None and fall_reason is None:
            fall_reason, fall_time = reason, truth.t
            if stop_on_fall:
                break
    wall = time.perf_counter() - wall0
    yaw_total += wrap_angle(yaw_of(truth.base_quat) - yaw_prev)
    verdict = measure(sim, seed, duration_s, truth, window_truth, meter, fall_reason, fall_time, wall, events,
                      window_start_s, float(np.degrees(yaw_total)), path=path)
    summary = {
        "controller": getattr(controller, "name", type(controller).__name__),
        "controller_config": controller.config() if hasattr(controller, "config") else {},
        **verdict.to_dict(),
        "privileged": privileged,
        "estimation": est_err.summary() if est_err is not None else None,
        # the controller's own statistics, under their own key: they never overwrite the bench's fields
        "controller_stats": dict(controller.stats()) if hasattr(controller, "stats") else {},
        "pushes": [dataclasses.asdict(p) for p in sim.pushes],
    }
    trajectory = rec.arrays() if rec is not None else {}
    return RunResult(summary, trajectory)


def resolve_actuator_config(controller, actuator_config: ActuatorConfig | None = None,
                            overrides: dict | None = None) -> ActuatorConfig:
    """The actuator a run uses: ``actuator_config`` if given, else the controller's own
    (``controller.actuator_config()``, else the default), with the named ``overrides`` replaced."""
    if actuator_config is None:
        own = getattr(controller, "actuator_config", None)
        actuator_config = own() if callable(own) else ActuatorConfig()
    if overrides:
        unknown = sorted(set(overrides) - {f.name for f in dataclasses.fields(ActuatorConfig)})
        if unknown:
            raise ValueError(f"actuator: unknown field(s) {unknown}")
        actuator_config = replace(actuator_config, **overrides)
    return actuator_config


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

    def add(self, s: GroundTruth, push_force: np.ndarray) -> None:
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
