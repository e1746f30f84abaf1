"""The one actuator interface every controller drives the robot through.

A command carries feed-forward torques and optional joint PD targets. Each 1 kHz physics step the
interface evaluates

    tau = tau_ff + Kp (q_des - q) + Kd (qdot_des - qdot)

on the (optionally delayed) command, scales it by the motor strength, adds torque noise, and limits it
either by the motor envelope (each motor clipped at its peak through the leg transmission, the default)
or by a per-joint clamp (the ECO code's 8.5 N m). Arms are held at their nominal pose by their own PD
unless the command takes them over. The torques it applies are reported back.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from models import bruce_data as bd
from models.actuation import saturate_motor_torque

N = bd.N_JOINTS
_ARMS = slice(bd.N_LEG, N)


@dataclass
class ActuatorCommand:
    """What a controller asks of the actuators for the next physics step(s).

    All vectors have 16 entries in model joint order. ``None`` means zero. ``command_arms`` hands the
    arm joints to the controller; otherwise the interface holds them at the nominal pose.
    Units: N m, rad, rad/s, N m/rad, N m s/rad.
    """

    tau_ff: np.ndarray | None = None
    q_des: np.ndarray | None = None
    qdot_des: np.ndarray | None = None
    kp: np.ndarray | None = None
    kd: np.ndarray | None = None
    command_arms: bool = False

    def validated(self) -> "ActuatorCommand":
        """Return self after checking shapes and finiteness; raise ValueError naming the field."""
        for name in ("tau_ff", "q_des", "qdot_des", "kp", "kd"):
            v = getattr(self, name)
            if v is None:
                continue
            arr = np.asarray(v, dtype=float)
            if arr.shape != (N,):
                raise ValueError(f"ActuatorCommand.{name}: expected shape ({N},), got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"ActuatorCommand.{name}: non-finite values {arr}")
            setattr(self, name, arr)
        return self


@dataclass
class ActuatorConfig:
    """Actuator model settings.

    limit: 'envelope' (motor peak through the transmission) or 'clamp' (|tau_j| <= clamp_nm each).
    delay_s: command latency (rounded to whole physics steps). torque_noise_std: Gaussian N m per joint.
    motor_strength: scale on every leg torque before limiting (domain randomization).
    """

    limit: str = "envelope"
    clamp_nm: float = bd.ECO_TORQUE_CLAMP
    peak_nm: float = bd.MOTOR_PEAK_TORQUE
    delay_s: float = 0.0
    torque_noise_std: float = 0.0
    motor_strength: float = 1.0
    arm_kp: float = bd.ARM_KP
    arm_kd: float = bd.ARM_KD
    arm_pose: tuple = bd.ARM_NOMINAL_R + bd.ARM_NOMINAL_L
    arm_torque_limit: float = 4.0

    def __post_init__(self):
        if self.limit not in ("envelope", "clamp"):
            raise ValueError(f"ActuatorConfig.limit must be 'envelope' or 'clamp', got {self.limit!r}")
        for name, lo, hi in (("clamp_nm", 0.0, 100.0), ("peak_nm", 0.0, 100.0), ("delay_s", 0.0, 0.1),
                             ("torque_noise_std", 0.0, 10.0), ("motor_strength", 0.1, 2.0),
                             ("arm_kp", 0.0, 1e3), ("arm_kd", 0.0, 1e2), ("arm_torque_limit", 0.0, 100.0)):
            v = getattr(self, name)
            if not (lo <= v <= hi):
                raise ValueError(f"ActuatorConfig.{name}={v} is outside [{lo}, {hi}]")
        if len(self.arm_pose) != N - bd.N_LEG:
            raise ValueError(f"ActuatorConfig.arm_pose needs {N - bd.N_LEG} values")


@dataclass
class ActuatorInterface:
    """Turns commands into applied joint torques, one physics step at a time."""

    config: ActuatorConfig = field(default_factory=ActuatorConfig)
    dt: float = 0.001

    def __post_init__(self):
        self._delay_steps = int(round(self.config.delay_s / self.dt))
        self._rng = np.random.default_rng(0)
        self._queue: deque = deque()
        self._arm_pose = np.asarray(self.config.arm_pose, dtype=float)
        self.last_tau = np.zeros(N)

    def reset(self, rng: np.random.Generator) -> None:
        self._rng = rng
        self._queue.clear()
        self.last_tau = np.zeros(N)

    def submit(self, command: ActuatorCommand) -> None:
        """Queue a command; with a delay of k steps it takes effect k physics steps later."""
        self._queue.append(command.validated())
        while len(self._queue) > self._delay_steps + 1:
            self._queue.popleft()

    def torques(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """Applied torques (16, N m) for this physics step from the active command and the state."""
        # submit() keeps at most delay+1 commands, so the oldest is the one submitted delay steps ago
        cmd = self._queue[0] if self._queue else ActuatorCommand()
        tau = np.zeros(N) if cmd.tau_ff is None else cmd.tau_ff.copy()
        if cmd.kp is not None and cmd.q_des is not None:
            tau += cmd.kp * (cmd.q_des - q)
        if cmd.kd is not None:
            vdes = 0.0 if cmd.qdot_des is None else cmd.qdot_des
            tau += cmd.kd * (vdes - qdot)
        cfg = self.config
        if not cmd.command_arms:
            tau[_ARMS] = cfg.arm_kp * (self._arm_pose - q[_ARMS]) - cfg.arm_kd * qdot[_ARMS]
        tau[: bd.N_LEG] *= cfg.motor_strength
        if cfg.torque_noise_std > 0:
            tau[: bd.N_LEG] += self._rng.normal(0.0, cfg.torque_noise_std, bd.N_LEG)
        if cfg.limit == "envelope":
            tau[: bd.N_LEG] = saturate_motor_torque(tau[: bd.N_LEG], cfg.peak_nm)
        else:
            tau[: bd.N_LEG] = np.clip(tau[: bd.N_LEG], -cfg.clamp_nm, cfg.clamp_nm)
        tau[_ARMS] = np.clip(tau[_ARMS], -cfg.arm_torque_limit, cfg.arm_torque_limit)
        self.last_tau = tau
        return tau
