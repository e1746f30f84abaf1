"""Labelled episodes on the bench: the teacher (or the student) drives, the teacher labels.

One episode is the bench's :class:`~eco_mpc.simulator.Simulator` at 1 kHz from the ECO default pose,
with one velocity command, the ECO clamp (8.5 N m) and, when randomized, the Table II draws the bench
can take (:func:`episode_setup`). Every tick the teacher (:class:`~rl_bridge.distill.teacher.ClockedWalker`)
steps on its privileged read-out and commands torques. Every 10 ticks (one policy step) the student's
observation is built the deployment way, :class:`~rl_bridge.observations.ObservationBuilder` on the
bench's :class:`~eco_mpc.state.SensorReadout` (encoder and IMU models, plus Table II's observation
noise), with the clock on the time since reset and the previous action; then either the teacher's
torques drive the plant for the next 10 ticks (probability ``beta``; always without a student) or
the student's PD target q0 + 0.25 a does, under the bench's PD law, as
:class:`~eco_mpc.controllers.policy.PolicyController` would. Either way the label of the step is
the ECO action fitted to the teacher's torques at the states actually visited
(:func:`~rl_bridge.distill.labels.fit_eco_action`). The previous-action input of the next step is
the student's action where it acted, the label where the teacher did.

With ``teacher_channel='eco_pd'`` the teacher acts as a policy does instead: at each step's first
tick its torque becomes the hold action (:func:`~rl_bridge.distill.labels.hold_action`), held 10 ms
through ECO's PD (with the student's delay and gain factors), and that action is the label. The
labels are then a function of the state at the step's start, which the student observes, and the
teacher's demonstrations visit the states its labels produce under the 10 ms hold. Measured on the
bench with ``python -m benchmarks.teacher_channel`` (six episodes at 0.05-0.25 m/s): without the
hold action's lead the walker acting through the PD walks 1 of 6 ten-second episodes, with it 6 of
6. The channel is less robust than the walker's own torques: with Table II at half ranges and the
disturbances it walks 2 of 6 six-second episodes (its own torques: 5 of 6), with Gaussian noise of
0.1 on its executed action 3 of 6.

A sample is (observation at the step's start, label, executed action, who acted, the fit's residual,
time, command); an episode ends at its duration or at the bench's fall rule.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig
from eco_mpc.falls import FallMonitor
from eco_mpc.sensors import SensorConfig
from eco_mpc.simulator import Push, SimConfig, Simulator
from models import bruce_data as bd
from models.joint_order import mujoco_addresses
from rl_bridge.distill.labels import HOLD_LEAD_S, eco_gains, fit_eco_action, hold_action, teacher_leg_torques
from rl_bridge.distill.teacher import TEACHER_CHANNELS, ClockedWalker, TeacherConfig
from rl_bridge.env.batched_mujoco import apply_plant_params, nominal_plant_params
from rl_bridge.env.config import DisturbanceConfig, RandomizationConfig
from rl_bridge.env.randomization import PLANT_KEYS, sample_kick, sample_params, sample_push_force
from rl_bridge.observations import ECO_SPEC, ObsContext, ObservationBuilder

N = bd.N_JOINTS
N_LEG = bd.N_LEG
DECIMATION = 10
ACTION_SCALE = 0.25
ACTION_CLIP = 18.0


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode: seed (draws everything), command (vx m/s, vy m/s, yaw rate rad/s), duration (s),
    Table II randomization and disturbances on/off, ``beta`` (the probability, per policy step,
    that the teacher drives; 1 without a student), the student's actor weights (``[(W, b), ...]``
    of its Linear layers, ELU between them) or None, and ``teacher_channel``: 'torque' (the
    teacher's own torques every tick; the label is fitted over the hold) or 'eco_pd' (the teacher
    acts as a policy would: its hold action from the step's first tick, :func:`hold_action`, held
    for 10 ms through ECO's PD with the student's delay and gain factors; that action is the label,
    whoever acts). ``teacher_noise``: with 'eco_pd', the teacher's executed action is its label plus
    Gaussian noise of this standard deviation per joint and step (action units; DART, which widens
    the states the teacher demonstrates from), the label staying noise-free. ``hold_lead_s``: the
    hold action's lead (:func:`hold_action`; 0 is the first tick's exact target)."""

    seed: int
    command: tuple[float, float, float]
    duration_s: float = 6.0
    randomize: bool = True
    disturbances: bool = True
    beta: float = 1.0
    student: tuple | None = None
    teacher_channel: str = "torque"
    teacher_noise: float = 0.0
    hold_lead_s: float = HOLD_LEAD_S

    def __post_init__(self):
        if self.teacher_channel not in TEACHER_CHANNELS:
            raise ValueError(f"EpisodeSpec.teacher_channel must be one of {TEACHER_CHANNELS}, "
                             f"got {self.teacher_channel!r}")
        if not (0.0 <= self.teacher_noise <= 5.0):
            raise ValueError(f"EpisodeSpec.teacher_noise={self.teacher_noise} is outside [0, 5]")
        if self.teacher_noise > 0 and self.teacher_channel != "eco_pd":
            raise ValueError("EpisodeSpec.teacher_noise needs teacher_channel='eco_pd' (it perturbs the "
                             "teacher's executed action)")
        if not (0.0 <= self.hold_lead_s <= 0.1):
            raise ValueError(f"EpisodeSpec.hold_lead_s={self.hold_lead_s} is outside [0, 0.1] s")


class NumpyActor:
    """The ECO actor's mean on numpy (workers need no torch): Linear layers with ELU between."""

    def __init__(self, layers):
        self.layers = [(np.asarray(w, dtype=np.float64), np.asarray(b, dtype=np.float64)) for w, b in layers]

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float64)
        for i, (w, b) in enumerate(self.layers):
            x = x @ w.T + b
            if i < len(self.layers) - 1:
                x = np.where(x > 0.0, x, np.expm1(np.minimum(x, 0.0)))
        return x


def actor_layers(actor) -> tuple:
    """``[(W, b), ...]`` of a torch ``nn.Sequential`` actor (its Linear layers), as numpy arrays."""
    out = []
    for m in actor:
        if hasattr(m, "weight"):
            out.append((m.weight.detach().cpu().numpy().copy(), m.bias.detach().cpu().numpy().copy()))
    return tuple(out)


def episode_setup(spec: EpisodeSpec, rand: RandomizationConfig | None = None) -> dict:
    """The episode's draws: plant parameters, motor strength, action delay, the student's gain
    factors, sensor noise, pushes and kicks. Table II items the bench cannot take here: the initial
    base orientation (the bench resets upright). The action delay and the gain factors act on the
    student's PD channel only (the training env's semantics: the new target takes effect ``delay``
    ticks into the policy step); the teacher's torques act undelayed, and the teacher knows the
    payload and the COM displacement (:meth:`ClockedWalker.know_plant`)."""
    rng = np.random.default_rng(spec.seed)
    rand = rand or RandomizationConfig()
    setup = {"rng": rng, "plant": {}, "strength": 1.0, "delay_s": 0.0, "kp_factor": np.ones(N_LEG),
             "kd_factor": np.ones(N_LEG), "sensors": SensorConfig(), "pushes": [], "kicks": []}
    if spec.randomize:
        p = sample_params(rand, 1, rng, 0.001, N_LEG)
        setup["plant"] = {k: p[k] for k in PLANT_KEYS if k in p}
        setup["strength"] = float(p["motor_strength"][0])
        setup["delay_s"] = 0.001 * int(p["delay_steps"][0])
        setup["kp_factor"], setup["kd_factor"] = p["kp_factor"][0], p["kd_factor"][0]
        setup["sensors"] = SensorConfig(joint_pos_noise=rand.obs_noise_q, joint_vel_noise=rand.obs_noise_qdot,
                                        gyro_noise=rand.obs_noise_gyro, euler_noise=rand.obs_noise_euler)
    if spec.disturbances:
        d = DisturbanceConfig()
        t = d.force_interval_s
        while t < spec.duration_s:
            setup["pushes"].append(Push(t, d.force_duration_s, tuple(sample_push_force(1, d.force_n, rng)[0])))
            t += d.force_interval_s
        t = d.kick_interval_s
        while t < spec.duration_s:
            dv, dw = sample_kick(1, d.kick_lin_mps, d.kick_ang_radps, rng)
            setup["kicks"].append((t, dv[0], dw[0]))
            t += d.kick_interval_s
    return setup


def run_episode(spec: EpisodeSpec, teacher_config: TeacherConfig | None = None,
                rand: RandomizationConfig | None = None) -> dict:
    """Run one episode; return its samples (arrays over policy steps) and ``meta``."""
    setup = episode_setup(spec, rand)
    rng = setup["rng"]
    sim = Simulator(SimConfig(sensors=setup["sensors"]),
                    ActuatorConfig(limit="clamp", clamp_nm=bd.ECO_TORQUE_CLAMP, motor_strength=setup["strength"]))
    qadr, vadr, _ = mujoco_addresses(sim.model)
    base, legs = sim.model.body("base_link").id, vadr[:N_LEG]
    if setup["plant"]:
        apply_plant_params(sim.model, base, legs, nominal_plant_params(sim.model, base, legs), setup["plant"])
    truth = sim.reset("eco_default", int(rng.integers(2**31)))
    start_xy = truth.base_pos[:2].copy()
    for p in setup["pushes"]:
        sim.add_push(p)
    kicks = list(setup["kicks"])
    teacher = ClockedWalker(teacher_config)
    if setup["plant"]:
        plant = setup["plant"]
        teacher.know_plant(float(plant["payload_kg"][0]), plant["com_offset_m"][0], float(plant["armature_add"][0]))
    command = np.asarray(spec.command, dtype=float)
    teacher.set_command(*command)
    sensors = sim.sense()
    teacher.reset(_teacher_view(sensors, truth, teacher))
    student = NumpyActor(spec.student) if spec.student is not None else None
    beta = 1.0 if student is None else float(spec.beta)
    builder = ObservationBuilder(ECO_SPEC)
    q0 = bd.POSES["eco_default"].copy()
    kp, kd = eco_gains()
    kp_s = np.concatenate([kp * setup["kp_factor"], np.zeros(N - N_LEG)])
    kd_s = np.concatenate([kd * setup["kd_factor"], np.zeros(N - N_LEG)])
    falls = FallMonitor(sim.nominal_base_height)
    n_ticks = int(round(spec.duration_s / sim.dt))
    n_steps = n_ticks // DECIMATION
    out = {"obs": np.zeros((n_steps, ECO_SPEC.obs_dim), dtype=np.float32),
           "label": np.zeros((n_steps, N_LEG), dtype=np.float32),
           "executed": np.zeros((n_steps, N_LEG), dtype=np.float32),
           "teacher_acted": np.zeros(n_steps, dtype=bool), "residual_nm": np.zeros(n_steps, dtype=np.float32),
           "t": np.zeros(n_steps, dtype=np.float32), "command": np.tile(command, (n_steps, 1)).astype(np.float32)}
    win_q, win_qd, win_tau = (np.zeros((DECIMATION, N_LEG)) for _ in range(3))
    last_action = np.zeros(N_LEG)
    teacher_acts, action = True, np.zeros(N_LEG)
    through_pd = spec.teacher_channel == "eco_pd"
    delay_ticks = int(round(setup["delay_s"] / sim.dt))
    prev_target, new_target = q0.copy(), q0.copy()
    done_steps, fall_reason, error = 0, None, None
    t0 = truth.t
    for k in range(n_ticks):
        j, s = divmod(k, DECIMATION)
        if s == 0:
            obs = builder.push(sensors, ObsContext(command=command, last_action=last_action, t=sensors.t - t0,
                                                   default_q=q0))
            teacher_acts = student is None or rng.random() < beta
            if not teacher_acts:
                action = np.clip(student(obs), -ACTION_CLIP, ACTION_CLIP)
            out["obs"][j] = obs
            out["t"][j] = sensors.t - t0
            out["teacher_acted"][j] = teacher_acts
        while kicks and kicks[0][0] <= truth.t + 1e-9:
            _, dv, dw = kicks.pop(0)
            sim.kick(dv, dw)
        try:
            teacher_cmd = teacher.step(_teacher_view(sensors, truth, teacher), sensors.t)
        except Exception as exc:  # a teacher failure (a QP the solver refuses) ends the episode
            error = f"{type(exc).__name__}: {exc}"
            break
        q, qd = sim.data.qpos[qadr].copy(), sim.data.qvel[vadr].copy()
        win_q[s], win_qd[s] = q[:N_LEG], qd[:N_LEG]
        win_tau[s] = teacher_leg_torques(teacher_cmd, q, qd)
        if s == 0:
            if through_pd:
                pd_label = hold_action(q[:N_LEG], qd[:N_LEG], win_tau[0], kp, kd, q0, ACTION_SCALE, ACTION_CLIP,
                                       spec.hold_lead_s)
                if teacher_acts:
                    action = pd_label
                    if spec.teacher_noise > 0:
                        action = np.clip(pd_label + rng.normal(0.0, spec.teacher_noise, N_LEG), -ACTION_CLIP,
                                         ACTION_CLIP)
            if not teacher_acts or through_pd:
                new_target = q0.copy()
                new_target[:N_LEG] += ACTION_SCALE * action
        if teacher_acts and not through_pd:
            truth = sim.step(teacher_cmd)
        else:  # the student's target takes effect after the action delay, as in training
            truth = sim.step(ActuatorCommand(q_des=prev_target if s < delay_ticks else new_target, kp=kp_s, kd=kd_s))
        sensors = sim.sense()
        reason = falls.update(k + 1, truth.base_pos, truth.base_quat, truth.non_foot_contact)
        if s == DECIMATION - 1:
            label, residual = fit_eco_action(win_q, win_qd, win_tau, kp, kd, q0, ACTION_SCALE, ACTION_CLIP)
            if through_pd:  # the residual stays the fitted label's: what a constant target could do
                label = pd_label
            out["label"][j], out["residual_nm"][j] = label, residual
            executed = label if teacher_acts and not through_pd else action
            out["executed"][j] = executed
            last_action = executed
            prev_target = q0.copy()
            prev_target[:N_LEG] += ACTION_SCALE * last_action
            done_steps = j + 1
        if reason is not None:
            fall_reason = reason
            break
    samples = {key: v[:done_steps] for key, v in out.items()}
    samples["meta"] = {"seed": spec.seed, "command": command.tolist(), "steps": done_steps,
                       "duration_s": done_steps * DECIMATION * sim.dt, "fell": fall_reason is not None,
                       "fall_reason": fall_reason, "teacher_error": error, "beta": beta,
                       "student": student is not None, "teacher_channel": spec.teacher_channel,
                       "clock_error_s": teacher.clock_error(),
                       "teacher_steps": teacher.steps,
                       "distance_m": float(np.linalg.norm(truth.base_pos[:2] - start_xy)),
                       "strength": setup["strength"], "delay_s": setup["delay_s"],
                       "plant": {k: np.asarray(v).reshape(-1).tolist() for k, v in setup["plant"].items()}}
    return samples


def _teacher_view(sensors, truth, teacher):
    """What the teacher reads: privileged (its oracle mode) with the true joints, else the sensors."""
    if teacher.privileged:
        return dataclasses.replace(sensors, q=truth.q, qdot=truth.qdot, truth=truth)
    return sensors
