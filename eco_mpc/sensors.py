"""BRUCE's sensors as the bench models them: joint encoders and the IMU, each with noise, bias and
latency, turned from the simulator's exact state into the :class:`~eco_mpc.state.SensorReadout` a
controller receives.

The default figures (``model='datasheet'``) and where each comes from:

- IMU: BRUCE's sensing board carries an ST ISM330DHCX 6-axis IMU (the vendor's open BRUCE_SENSE
  firmware). From its datasheet (typical, high-performance mode): gyro rate noise density
  5 mdps/sqrt(Hz) = 8.7e-5 rad/s/sqrt(Hz); accelerometer noise density 60 ug/sqrt(Hz) =
  5.9e-4 m/s^2/sqrt(Hz); accelerometer zero-g offset +-10 mg. White noise per 1 kHz sample is
  density * sqrt(bandwidth) with the bandwidth at the 500 Hz Nyquist rate of the 1 kHz read-out:
  gyro 1.9e-3 rad/s, accelerometer 0.013 m/s^2 (1 sigma).
- Gyro bias: a constant per run, 1 sigma 0.1 deg/s = 1.7e-3 rad/s per axis: our figure for what
  stays after the start-up calibration (the datasheet's raw zero-rate level is +-1 deg/s).
- Orientation: the board's fusion filter output (``imu_quat``). Our figures, not a datasheet's: a
  constant tilt error per run of 0.5 deg (1 sigma per roll/pitch axis, the usual static accuracy of a
  MEMS attitude filter), 0.1 deg white noise per sample, and yaw with 1 deg of constant error.
- IMU latency: 1 ms (one read-out period of the board's 1 kHz serial stream; our figure).
- Encoders: each BEAR motor reads a 14-bit absolute encoder on its rotor (our assumption of the part;
  the vendor publishes no encoder figure we could find), so a joint behind the 9:1 reduction reads in
  steps of 2 pi / (2^14 * 9) = 4.3e-5 rad: the position is quantized to that step. The reported velocity
  is the difference of successive quantized readings over 1 ms, the hardware's way, which carries
  the quantization noise (about 0.017 rad/s). Latency 0 (the bus is read every tick).
- Hardware filtering: the vendor's firmware low-passes position, velocity and current with
  y <- 0.9 y + 0.1 x at 1 kHz (bruce-robot.md, section 6); ``encoder_filter`` applies it to the
  velocity read-out (off by default, since the ECO policy was trained without it).

On top of these, ``joint_pos_noise``, ``joint_vel_noise``, ``gyro_noise`` and ``euler_noise`` add the
ECO training's white Gaussian noise (Table II: 0.03 rad, 0.6 rad/s, 0.06 rad/s, 0.018 rad at full
level), off by default. ``model='ideal'`` turns the datasheet model off (exact encoders and IMU, no
latency); the extra noises still apply.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import mujoco
import numpy as np

from eco_mpc.config import check_ranges
from eco_mpc.state import GroundTruth, SensorReadout
from models import bruce_data as bd

GRAVITY = bd.GRAVITY
ENCODER_BITS = 14
GEAR_RATIO = 9.0
ENCODER_STEP_RAD = 2.0 * math.pi / (2**ENCODER_BITS * GEAR_RATIO)
GYRO_NOISE_DENSITY = 5e-3 * math.pi / 180.0  # rad/s/sqrt(Hz), ISM330DHCX typical
ACC_NOISE_DENSITY = 60e-6 * GRAVITY  # m/s^2/sqrt(Hz), ISM330DHCX typical
BANDWIDTH_HZ = 500.0
_CHUNK = 1000  # ticks of Gaussian draws made at once (one generator call per second of simulation)


@dataclass
class SensorConfig:
    """The sensor model (units: rad, rad/s, m/s^2, s). See the module docstring for the sources.

    model: 'datasheet' (the documented noise, bias, quantization and latency) or 'ideal'.
    gyro_bias_std, acc_bias_std, tilt_bias_std, yaw_bias_std: 1-sigma constant errors drawn per run.
    orientation_noise: white noise on the orientation estimate (rad, per axis).
    imu_latency_s, encoder_latency_s: read-out latency, whole 1 ms ticks.
    encoder_filter: a in y <- a y + (1 - a) x on the velocity read-out (0 = off; the hardware's 0.9).
    joint_pos_noise, joint_vel_noise, gyro_noise, euler_noise: extra white Gaussian noise (1 sigma).
    """

    model: str = "datasheet"
    gyro_bias_std: float = 0.1 * math.pi / 180.0
    acc_bias_std: float = 0.010 * GRAVITY
    tilt_bias_std: float = 0.5 * math.pi / 180.0
    yaw_bias_std: float = 1.0 * math.pi / 180.0
    orientation_noise: float = 0.1 * math.pi / 180.0
    imu_latency_s: float = 0.001
    encoder_latency_s: float = 0.0
    encoder_filter: float = 0.0
    joint_pos_noise: float = 0.0
    joint_vel_noise: float = 0.0
    gyro_noise: float = 0.0
    euler_noise: float = 0.0

    def __post_init__(self):
        if self.model not in ("datasheet", "ideal"):
            raise ValueError(f"SensorConfig.model must be 'datasheet' or 'ideal', got {self.model!r}")
        check_ranges(self, ((name, 0.0, hi) for name, hi in (
            ("gyro_bias_std", 0.5), ("acc_bias_std", 5.0), ("tilt_bias_std", 0.5), ("yaw_bias_std", 1.0),
            ("orientation_noise", 0.5), ("imu_latency_s", 0.05), ("encoder_latency_s", 0.05),
            ("encoder_filter", 0.99), ("joint_pos_noise", 1.0), ("joint_vel_noise", 10.0), ("gyro_noise", 5.0),
            ("euler_noise", 1.0))))

    @property
    def datasheet(self) -> bool:
        return self.model == "datasheet"


def perturb_quat(quat_wxyz: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """The orientation rotated by a small BODY-frame rotation vector (rad): q * exp(rotvec / 2)
    (MuJoCo's quaternion routines)."""
    out = np.asarray(quat_wxyz, dtype=float).copy()
    # mju_quatIntegrate(q, v, dt) rotates q by the body-frame rotation vector v dt in place
    mujoco.mju_quatIntegrate(out, np.asarray(rotvec, dtype=float), 1.0)
    return out


class SensorModel:
    """Turns ground truth plus the raw MuJoCo IMU channels into a :class:`SensorReadout`, one per tick."""

    def __init__(self, config: SensorConfig | None = None, dt: float = 0.001, n_joints: int = 16):
        self.config = config or SensorConfig()
        self.dt = dt
        self.n = n_joints
        cfg = self.config
        self._imu_delay = int(round(cfg.imu_latency_s / dt)) if cfg.datasheet else 0
        self._enc_delay = int(round(cfg.encoder_latency_s / dt)) if cfg.datasheet else 0
        gyro_sigma = GYRO_NOISE_DENSITY * math.sqrt(BANDWIDTH_HZ) if cfg.datasheet else 0.0
        acc_sigma = ACC_NOISE_DENSITY * math.sqrt(BANDWIDTH_HZ) if cfg.datasheet else 0.0
        orient_sigma = cfg.orientation_noise if cfg.datasheet else 0.0
        n = n_joints
        self._scale = np.concatenate([np.full(n, cfg.joint_pos_noise), np.full(n, cfg.joint_vel_noise),
                                      np.full(3, math.hypot(gyro_sigma, cfg.gyro_noise)), np.full(3, acc_sigma),
                                      np.full(3, math.hypot(orient_sigma, cfg.euler_noise))])
        self._rotate = cfg.datasheet or cfg.euler_noise > 0
        self.reset(np.random.default_rng(0))

    def reset(self, rng: np.random.Generator) -> None:
        """Draw this run's constant errors and clear the latency and differentiation state."""
        cfg, ds = self.config, self.config.datasheet
        self._rng = rng
        self.gyro_bias = rng.normal(0.0, cfg.gyro_bias_std, 3) if ds else np.zeros(3)
        self.acc_bias = rng.normal(0.0, cfg.acc_bias_std, 3) if ds else np.zeros(3)
        self.orientation_bias = (np.array([rng.normal(0.0, cfg.tilt_bias_std), rng.normal(0.0, cfg.tilt_bias_std),
                                           rng.normal(0.0, cfg.yaw_bias_std)]) if ds else np.zeros(3))
        self._imu_hist: deque = deque(maxlen=self._imu_delay + 1)
        self._enc_hist: deque = deque(maxlen=self._enc_delay + 1)
        self._q_prev = None
        self._v_filt = None
        self._z = np.empty((0, 0))
        self._k = _CHUNK

    def _noise(self) -> np.ndarray:
        """This tick's white noise, drawn a second at a time and scaled once per chunk: q (n), qdot (n),
        then gyro, accelerometer and orientation (3 each). The datasheet and the extra noise of a
        channel are independent Gaussians, so they are drawn as one of variance sigma_1^2 + sigma_2^2."""
        if self._k >= _CHUNK:
            self._z = self._rng.standard_normal((_CHUNK, 2 * self.n + 9)) * self._scale
            self._k = 0
        z = self._z[self._k]
        self._k += 1
        return z

    def read(self, truth: GroundTruth, gyro: np.ndarray, acc: np.ndarray, quat: np.ndarray) -> SensorReadout:
        """The readout of this tick from the exact state and the exact IMU channels (body frame)."""
        cfg, n = self.config, self.n
        z = self._noise()
        # encoders: quantize, differentiate, filter, add the extra noise, delay
        if cfg.datasheet:
            # np.rint is what np.round does at 0 decimals, without its dispatch
            q = np.rint(truth.q / ENCODER_STEP_RAD) * ENCODER_STEP_RAD
            qdot = truth.qdot.copy() if self._q_prev is None else (q - self._q_prev) / self.dt
            self._q_prev = q
        else:
            q, qdot = truth.q.copy(), truth.qdot.copy()
        if cfg.encoder_filter > 0.0:
            a = cfg.encoder_filter
            self._v_filt = qdot if self._v_filt is None else a * self._v_filt + (1.0 - a) * qdot
            qdot = self._v_filt
        if cfg.joint_pos_noise:
            q = q + z[:n]
        if cfg.joint_vel_noise:
            qdot = qdot + z[n:2 * n]
        tau = truth.tau.copy()
        if self._enc_delay:
            self._enc_hist.append((q, qdot, tau))
            q, qdot, tau = self._enc_hist[0]
        # IMU: noise, bias, orientation error, delay
        zi = z[2 * n:]
        gyro_m = gyro + self.gyro_bias + zi[0:3]
        acc_m = acc + self.acc_bias + zi[3:6]
        quat_m = np.array(quat, dtype=float)
        if self._rotate:
            # perturb_quat in place on the copy: the body-frame rotation vector bias + noise
            mujoco.mju_quatIntegrate(quat_m, self.orientation_bias + zi[6:9], 1.0)
        if self._imu_delay:
            self._imu_hist.append((gyro_m, acc_m, quat_m))
            gyro_m, acc_m, quat_m = self._imu_hist[0]
        return SensorReadout(t=truth.t, q=q, qdot=qdot, imu_gyro=gyro_m, imu_acc=acc_m, imu_quat=quat_m, tau=tau)
