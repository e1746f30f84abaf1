"""The one actuator interface every controller drives the robot through.

A command carries feed-forward torques and optional joint PD targets. Each 1 kHz physics step the
interface evaluates

    tau = tau_ff + Kp (q_des - q) + Kd (qdot_des - qdot)

on the (optionally delayed) command, scales it by the motor strength, adds torque noise, and limits it
either by the motor envelope (each motor clipped at its peak through the leg transmission, the default)
or by a per-joint clamp (the ECO code's 8.5 N m). Arms are held at their nominal pose by their own PD
unless the command takes them over. The torques it applies are reported back.

The law itself is :func:`actuator_torques`, written once and vectorised over a leading batch axis:
the bench's :class:`ActuatorInterface` evaluates it for one robot, the training environment's CPU back
end (:mod:`rl_bridge.env.batched_mujoco`) for a chunk of envs per physics step.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from models import bruce_data as bd
from models.actuation import saturate_motor_torque

N = bd.N_JOINTS
_ARMS = slice(bd.N_LEG, N)
_sum = np.add.reduce  # ndarray.sum without its Python-level wrapper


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
            arr = v if type(v) is np.ndarray and v.dtype == np.float64 else np.asarray(v, dtype=float)
            if arr.shape != (N,):
                raise ValueError(f"ActuatorCommand.{name}: expected shape ({N},), got {arr.shape}")
            # one reduction per field (this runs every 1 kHz tick): a sum is finite only when every
            # term is (an overflow of huge values to inf is refused too)
            if not math.isfinite(_sum(arr)):
                raise ValueError(f"ActuatorCommand.{name}: non-finite values {arr}")
            setattr(self, name, arr)
        return self


@dataclass
class ActuatorConfig:
    """Actuator model settings.

    limit: 'envelope' (motor peak through the transmission) or 'clamp' (|tau_j| <= clamp_nm each).
    delay_s: command latency (rounded to whole physics steps). torque_noise_std: Gaussian N m per joint.
    motor_strength: scale on every leg torque before limiting (domain randomization).
    kp_factor, kd_factor: None, or 10 factors (one per leg joint, model order) on the leg PD gains a
        command sends (Table II's gain randomization: the plant's PD acts with Kp_j * f_j, whatever
        controller commanded Kp_j); the arms' gains are left alone.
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
    arm_torque_limit: float = bd.ARM_TORQUE_LIMIT
    kp_factor: tuple | None = None
    kd_factor: tuple | None = None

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
        for name in ("kp_factor", "kd_factor"):
            setattr(self, name, _gain_factors(name, getattr(self, name)))


GAIN_FACTOR_RANGE = (0.1, 3.0)


def _gain_factors(name: str, value) -> tuple | None:
    """``value`` as a tuple of N_LEG floats, each in GAIN_FACTOR_RANGE (None stays None)."""
    if value is None:
        return None
    lo, hi = GAIN_FACTOR_RANGE
    try:
        factors = tuple(float(v) for v in np.atleast_1d(np.asarray(value, dtype=float)))
    except (TypeError, ValueError):
        factors = ()
    if len(factors) != bd.N_LEG or not all(lo <= f <= hi for f in factors):
        raise ValueError(f"ActuatorConfig.{name} must be null or {bd.N_LEG} factors (one per leg joint), each in "
                         f"[{lo}, {hi}], got {value!r}")
    return factors


def _gain_factor_array(factors: tuple | None) -> np.ndarray | None:
    """The 16-wide factor on a command's gains: the leg factors, then 1 for the arms (x * 1.0 == x)."""
    return None if factors is None else np.concatenate([factors, np.ones(N - bd.N_LEG)])


@dataclass
class ActuatorInterface:
    """Turns commands into applied joint torques, one physics step at a time."""

    config: ActuatorConfig = field(default_factory=ActuatorConfig)
    dt: float = 0.001

    def __post_init__(self):
        self._delay_steps = int(round(self.config.delay_s / self.dt))
        self._kp_factor = _gain_factor_array(self.config.kp_factor)
        self._kd_factor = _gain_factor_array(self.config.kd_factor)
        self._rng = np.random.default_rng(0)
        self._queue: deque = deque()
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
        cfg = self.config
        noise = self._rng.normal(0.0, cfg.torque_noise_std, bd.N_LEG) if cfg.torque_noise_std > 0 else None
        kp, kd = cmd.kp, cmd.kd
        # the plant's gain factors on the commanded gains, as the training env forms Kp * f before the law
        if kp is not None and self._kp_factor is not None:
            kp = kp * self._kp_factor[:_width(kp)]
        if kd is not None and self._kd_factor is not None:
            kd = kd * self._kd_factor[:_width(kd)]
        tau = actuator_torques(cfg, q, qdot, tau_ff=cmd.tau_ff, q_des=cmd.q_des, qdot_des=cmd.qdot_des, kp=kp,
                               kd=kd, command_arms=cmd.command_arms, noise=noise)
        self.last_tau = tau
        return tau


def actuator_torques(config: ActuatorConfig, q: np.ndarray, qdot: np.ndarray, *, tau_ff=None, q_des=None,
                     qdot_des=None, kp=None, kd=None, command_arms: bool = False, strength=None, noise=None,
                     out: np.ndarray | None = None) -> np.ndarray:
    """The actuator law: applied joint torques (..., 16) (N m) from the state and a command.

    ``q``, ``qdot``: joint positions and velocities, arrays of one shape (..., 16), model order, with
    any leading batch shape. Command arrays (``tau_ff``, ``q_des``, ``qdot_des``, ``kp``, ``kd``) are
    (..., 16), or (..., 10) for a leg-only command; ``None`` means zero, and the P term needs both
    ``kp`` and ``q_des``. ``command_arms`` hands the arms to the (16-wide) command; otherwise they are held at
    ``config.arm_pose`` by the arm PD. ``strength``: the leg motor strength, a scalar or (..., 1)
    (``None``: ``config.motor_strength``). ``noise``: leg torque noise (..., 10) to add, or ``None``.
    ``out``: an (..., 16) array to write the result into (returned).

    The order of floating-point operations is fixed (the bench-vs-training test checks it to 1e-9):
    tau = tau_ff + Kp (q_des - q) + Kd (qdot_des - qdot), summed left to right; arm hold
    Kp_arm (q_arm0 - q) - Kd_arm qdot; legs times strength, plus noise, then limited by the motor
    envelope (:func:`models.actuation.saturate_motor_torque`) or the per-joint clamp; arms clipped at
    +-``config.arm_torque_limit``.
    """
    cmd = None if tau_ff is None else np.asarray(tau_ff, dtype=float)
    if kp is not None and q_des is not None:
        p = kp * (q_des - q[..., :_width(kp)])
        cmd = p if cmd is None else cmd + p
    if kd is not None:
        d = kd * ((0.0 if qdot_des is None else qdot_des) - qdot[..., :_width(kd)])
        cmd = d if cmd is None else cmd + d
    if out is None:
        out = np.empty(q.shape)
    legs = np.zeros(q.shape[:-1] + (bd.N_LEG,)) if cmd is None else cmd[..., :bd.N_LEG]
    legs = legs * (config.motor_strength if strength is None else strength)
    if noise is not None:
        legs = legs + noise
    if config.limit == "envelope":
        out[..., :bd.N_LEG] = saturate_motor_torque(legs, config.peak_nm)
    else:
        # min(max(.)): np.clip's values without its Python wrappers
        np.minimum(np.maximum(legs, -config.clamp_nm), config.clamp_nm, out=out[..., :bd.N_LEG])
    if not command_arms:
        arm_pose = _arm_pose(config.arm_pose)
        arms = config.arm_kp * (arm_pose - q[..., _ARMS]) - config.arm_kd * qdot[..., _ARMS]
    elif cmd is None:
        arms = 0.0
    elif np.shape(cmd)[-1] == N:
        arms = cmd[..., _ARMS]
    else:
        raise ValueError(f"command_arms needs {N}-wide command arrays, got width {np.shape(cmd)[-1]}")
    lim = config.arm_torque_limit
    np.minimum(np.maximum(arms, -lim), lim, out=out[..., _ARMS])
    return out


def _width(a) -> int:
    """Last-axis length of a command array (np.shape's, without its call for an ndarray)."""
    return a.shape[-1] if type(a) is np.ndarray else np.shape(a)[-1]


_last_arm_pose: list = [None, None]  # [the pose tuple last converted, its array]


def _arm_pose(pose) -> np.ndarray:
    """The arm hold pose as an array, converted once for the tuple a config keeps (read every tick)."""
    if pose is _last_arm_pose[0]:
        return _last_arm_pose[1]
    arr = np.asarray(pose, dtype=float)
    if isinstance(pose, tuple):
        # a tuple cannot change in place: its array is kept (read-only) for the next call
        arr.flags.writeable = False
        _last_arm_pose[:] = [pose, arr]
    return arr
