"""A learned policy as a bench controller, driving the robot through the one actuator interface.

Every ``decimation`` physics steps (10 at 1 kHz = 100 Hz) the controller builds the observation,
evaluates the policy and sets the leg PD targets

    a = clip(policy(obs), -action_clip, +action_clip),     q_target = q0 + action_scale * a,

which it holds in between. The PD itself, tau = Kp (q_target - q) - Kd qdot, runs every 1 kHz step
inside the actuator interface from the gains passed in the :class:`ActuatorCommand`. The arms are
left to the interface's own PD (Kp 5, Kd 1 at the nominal arm pose), which is what the ECO code does.

Torque limit: ``torque_mode='clamp'`` is the ECO training setting (|tau_j| <= 8.5 N m on every leg
joint), ``'envelope'`` the motor envelope of the real transmission. The limit is applied by the
actuator interface, so the bench must build its actuator with :meth:`PolicyController.actuator_config`
(``eco_mpc.runner.run_controller`` does so when it is given no actuator_config; an explicit one wins).

Clock: the observation's gait clock runs on the simulated time since :meth:`reset`, so the first
policy step sees t = 0 and the k-th sees t = k * decimation * dt, as in training, where the phase
is the episode time at which the observation is taken.

A non-finite action never reaches the actuators: the controller keeps the last finite target (and the
last finite previous-action observation), counts the event in ``stats()['nonfinite_actions']`` and
carries on.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig
from eco_mpc.state import SensorReadout
from models import bruce_data as bd
from rl_bridge.observations import ECO_SPEC, ObsContext, ObservationBuilder, ObservationSpec, get_spec
from rl_bridge.policies import Policy, check_obs_size, load_policy

N = bd.N_JOINTS
N_LEG = bd.N_LEG
TORQUE_MODES = ("clamp", "envelope")


@dataclass
class PolicyControllerConfig:
    """Settings of a policy controller (units: rad, N m/rad, N m s/rad, N m, m/s, rad/s).

    kp, kd: per leg joint type (5 values, both legs) or per leg joint (10). default_pose: 16 joint
    values or the name of a pose in ``models.POSES``. command: initial (vx, vy, yaw_rate).
    """

    obs_spec: ObservationSpec | str = ECO_SPEC
    action_scale: float = 0.25
    default_pose: tuple[float, ...] = tuple(bd.POSES["eco_default"].tolist())
    kp: tuple[float, ...] = bd.ECO_KP_LEG
    kd: tuple[float, ...] = bd.ECO_KD_LEG
    torque_mode: str = "clamp"
    clamp_nm: float = bd.ECO_TORQUE_CLAMP
    action_clip: float = 18.0
    decimation: int = 10
    command: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self):
        self.obs_spec = get_spec(self.obs_spec)
        if isinstance(self.default_pose, str):
            if self.default_pose not in bd.POSES:
                raise ValueError(f"PolicyControllerConfig.default_pose {self.default_pose!r} is not one of "
                                 f"{sorted(bd.POSES)}")
            self.default_pose = tuple(bd.POSES[self.default_pose].tolist())
        self.default_pose = tuple(float(v) for v in self.default_pose)
        if not np.all(np.isfinite(self.default_pose)):
            raise ValueError(f"PolicyControllerConfig.default_pose must be finite, got {self.default_pose}")
        if not (0.0 < self.action_scale <= 10.0):
            raise ValueError(f"PolicyControllerConfig.action_scale={self.action_scale} is outside (0, 10]")
        if len(self.default_pose) != N:
            raise ValueError(f"PolicyControllerConfig.default_pose needs {N} joint values, "
                             f"got {len(self.default_pose)}")
        for name in ("kp", "kd"):
            g = np.asarray(getattr(self, name), dtype=float).reshape(-1)
            if g.size not in (5, N_LEG):
                raise ValueError(f"PolicyControllerConfig.{name} needs 5 or {N_LEG} values, got {g.size}")
            if not np.all(np.isfinite(g)) or np.any(g < 0) or np.any(g > 1e3):
                raise ValueError(f"PolicyControllerConfig.{name} must lie in [0, 1000], got {g.tolist()}")
        if self.torque_mode not in TORQUE_MODES:
            raise ValueError(f"PolicyControllerConfig.torque_mode must be one of {TORQUE_MODES}, "
                             f"got {self.torque_mode!r}")
        if not (0.0 < self.clamp_nm <= 100.0):
            raise ValueError(f"PolicyControllerConfig.clamp_nm={self.clamp_nm} is outside (0, 100]")
        if not (0.0 < self.action_clip <= 1e3):
            raise ValueError(f"PolicyControllerConfig.action_clip={self.action_clip} is outside (0, 1000]")
        if not (1 <= int(self.decimation) <= 1000) or int(self.decimation) != self.decimation:
            raise ValueError(f"PolicyControllerConfig.decimation={self.decimation} must be an integer in [1, 1000]")
        _check_command(self.command)

    def leg_gains(self) -> tuple[np.ndarray, np.ndarray]:
        """(kp, kd) as 16-vectors in model order, arms zero (the interface holds them)."""
        def full(g):
            g = np.asarray(g, dtype=float).reshape(-1)
            legs = np.tile(g, 2) if g.size == 5 else g
            return np.concatenate([legs, np.zeros(N - N_LEG)])
        return full(self.kp), full(self.kd)


def _check_command(command) -> np.ndarray:
    c = np.asarray(command, dtype=float).reshape(-1)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise ValueError(f"command must be 3 finite values (vx m/s, vy m/s, yaw_rate rad/s), got {command}")
    return c


class PolicyController:
    """Runs a :class:`Policy` at 1/decimation of the physics rate; see the module docstring.

    ``policy`` is a loaded Policy or a path for :func:`load_policy`. Settings come either as a
    ``config`` or as keyword arguments of :class:`PolicyControllerConfig`.
    """

    name = "policy"

    def __init__(self, policy: Policy | str | Path, config: PolicyControllerConfig | None = None, **settings):
        if config is not None and settings:
            raise ValueError("PolicyController: pass either config or keyword settings, not both")
        self.cfg = config if config is not None else PolicyControllerConfig(**settings)
        spec = self.cfg.obs_spec
        if not isinstance(policy, Policy):
            policy = load_policy(policy, obs_spec=spec, action_dim=N_LEG)
        check_obs_size(policy, spec)
        if policy.action_dim != N_LEG:
            raise ValueError(f"policy outputs {policy.action_dim} actions, expected {N_LEG} (one per leg joint)")
        self.policy = policy
        self.builder = ObservationBuilder(spec)
        # a layout that reads the ground truth runs only as a labelled ablation
        self.privileged = spec.privileged
        self._q0 = np.asarray(self.cfg.default_pose, dtype=float)
        self._kp, self._kd = self.cfg.leg_gains()
        self._command = _check_command(self.cfg.command)
        self._reset_run_state(0.0)

    # --- protocol ---------------------------------------------------------------------------------

    def reset(self, state: SensorReadout) -> None:
        self._reset_run_state(float(state.t))

    def step(self, state: SensorReadout, t: float) -> ActuatorCommand:
        if self._tick % self.cfg.decimation == 0:
            self._policy_step(state, float(t))
        self._tick += 1
        return ActuatorCommand(q_des=self._q_target.copy(), kp=self._kp, kd=self._kd)

    def config(self) -> dict:
        c = self.cfg
        p = self.policy
        return {"type": "policy",
                "policy": {"format": p.format, "path": None if p.path is None else str(p.path),
                           "obs_dim": p.obs_dim, "action_dim": p.action_dim, "layer_sizes": p.layer_sizes,
                           "runtime": getattr(p, "runtime", None)},
                "obs_spec": c.obs_spec.name, "action_scale": c.action_scale, "action_clip": c.action_clip,
                "default_pose": list(c.default_pose), "kp": self._kp[:N_LEG].tolist(), "kd": self._kd[:N_LEG].tolist(),
                "torque_mode": c.torque_mode, "clamp_nm": c.clamp_nm if c.torque_mode == "clamp" else None,
                "decimation": c.decimation, "command": self._command.tolist()}

    def stats(self) -> dict:
        n = self._policy_steps
        return {"policy_steps": n, "nonfinite_actions": self._nonfinite,
                "inference_us_mean": 1e6 * self._infer_sum / n if n else None,
                "inference_us_max": 1e6 * self._infer_max if n else None}

    # --- extras -----------------------------------------------------------------------------------

    def set_command(self, vx: float, vy: float = 0.0, yaw_rate: float = 0.0, stop: bool = False) -> None:
        """Velocity command (m/s, m/s, rad/s), read at the next policy step; ``stop`` commands zero."""
        self._command = np.zeros(3) if stop else _check_command((vx, vy, yaw_rate))

    @property
    def start_pose(self) -> str | np.ndarray:
        """The pose the bench should reset to: the default pose (by name where it has one)."""
        for name, pose in bd.POSES.items():
            if np.array_equal(pose, self._q0):
                return name
        return self._q0.copy()

    @property
    def command(self) -> np.ndarray:
        return self._command.copy()

    def actuator_config(self, **overrides) -> ActuatorConfig:
        """The actuator settings this policy needs: the ECO clamp (8.5 N m) or the motor envelope.

        Extra keyword arguments (delay_s, torque_noise_std, ...) pass through to ActuatorConfig.
        """
        if self.cfg.torque_mode == "clamp":
            return ActuatorConfig(limit="clamp", clamp_nm=self.cfg.clamp_nm, **overrides)
        return ActuatorConfig(limit="envelope", **overrides)

    @property
    def last_action(self) -> np.ndarray:
        return self._last_action.copy()

    @property
    def last_observation(self) -> np.ndarray | None:
        return None if self._last_obs is None else self._last_obs.copy()

    # --- internals --------------------------------------------------------------------------------

    def _reset_run_state(self, t0: float) -> None:
        self.builder.reset()
        self._t0 = t0
        self._tick = 0
        self._last_action = np.zeros(N_LEG)
        self._q_target = self._q0.copy()
        self._last_obs = None
        self._policy_steps = 0
        self._nonfinite = 0
        self._infer_sum = 0.0
        self._infer_max = 0.0

    def _policy_step(self, state: SensorReadout, t: float) -> None:
        ctx = ObsContext(command=self._command, last_action=self._last_action, t=t - self._t0, default_q=self._q0)
        obs = self.builder.push(state, ctx)
        self._last_obs = obs
        start = time.perf_counter()
        action = np.asarray(self.policy(obs), dtype=float).reshape(-1)
        elapsed = time.perf_counter() - start
        self._infer_sum += elapsed
        self._infer_max = max(self._infer_max, elapsed)
        self._policy_steps += 1
        if action.shape != (N_LEG,) or not np.all(np.isfinite(action)):
            # a broken step must not reach the motors: hold the last finite target
            self._nonfinite += 1
            return
        action = np.clip(action, -self.cfg.action_clip, self.cfg.action_clip)
        self._last_action = action
        self._q_target = self._q0.copy()
        self._q_target[:N_LEG] += self.cfg.action_scale * action
