"""Filters on the encoder and IMU read-outs, with gains matched to the noise they measure.

Each channel is a Kalman filter whose measurement noise is estimated from the read-out itself, so
the same walker runs (nearly) unfiltered on clean sensors and filters hard on noisy ones, with no
setting per sensor model:

- **Noise from differences.** For a smooth signal plus white noise of 1 sigma s, sampled at 1 kHz,
  the second difference x_k - 2 x_{k-1} + x_{k-2} is the noise's, N(0, 6 s^2), plus xddot dt^2 (1e-4
  rad for a joint at 100 rad/s^2). Its median absolute value over a window is 0.6745 sqrt(6) s, a
  robust estimate of s that impacts (a few ticks) do not move. :func:`noise_sigma`.
- **Joints** (:class:`JointFilter`): per joint a rate filter driven by the whole-body QP's joint
  acceleration of the previous tick, and a position filter driven by the rate read-out, each with
  its process and measurement noises; the gains settle to :func:`scalar_gain`.
- **Orientation** (:class:`OrientationFilter`): the IMU's orientation estimate R_m carried on by the
  gyro, R <- R exp((w_m - b) dt), and corrected toward it, R <- R exp(K_r e), b <- b + K_b e with the
  innovation e = log(R^T R_m); per axis the state (angle, gyro bias b), the gyro's white noise as the
  process noise and R_m's white noise as the measurement's. The orientation noise is estimated from
  e_k = log(R_{m,k-1}^T R_{m,k}) - w_m dt (the noise difference, N(0, 2 s^2)), the gyro's from its
  second difference.

With the bench's datasheet sensors the rate gain settles near one and the position passes through
(its rate read-out is its own difference); the orientation filter settles to a time constant of
about 0.2 s.
"""

from __future__ import annotations

import math

import numpy as np

from models.rotations import exp3, log3

MAD_TO_SIGMA = 1.0 / 0.6744897501960817  # sigma of a Gaussian from its median absolute value
WINDOW = 100  # ticks of differences per noise estimate


#: 1 sigma of the first and second differences of white noise of 1 sigma
DIFF_SCALE = {1: math.sqrt(2.0), 2: math.sqrt(6.0)}


def noise_sigma(differences: np.ndarray, order: int = 2) -> float:
    """1-sigma white noise from the ``order``-th differences of its samples: their median absolute
    value over the differences' own 1 sigma in units of the noise's (sqrt 2 first, sqrt 6 second)."""
    return float(np.median(np.abs(differences))) * MAD_TO_SIGMA / DIFF_SCALE[order]


class _NoiseWindow:
    """The last WINDOW differences of order ``order`` of a vector channel, and its noise estimate.
    ``taken``: the samples pushed are already differences of that order (take none here).

    The samples are kept as they come, in rows of one buffer; the differences are taken all at once
    when the window is full (the same arithmetic per entry as one sample at a time), and its last
    ``order`` samples start the next window's differences."""

    def __init__(self, n: int, order: int, taken: bool = False):
        self.order = order
        self._lag = 0 if taken else order  # samples before the first difference
        self.raw = np.zeros((WINDOW + self._lag, n))
        self.k = 0
        self.sigma: float | None = None

    def reset(self) -> None:
        self.k, self.sigma = 0, None

    def push(self, x: np.ndarray) -> bool:
        """Add a sample; True when a new estimate is ready."""
        raw = self.raw
        raw[self.k] = x
        self.k += 1
        if self.k < len(raw):
            return False
        lag = self._lag
        if lag == 0:
            d = raw
        elif lag == 1:
            d = raw[1:] - raw[:-1]
        else:
            d = raw[2:] - 2.0 * raw[1:-1] + raw[:-2]
        self.sigma = noise_sigma(d, self.order)
        raw[:lag] = raw[len(raw) - lag:]
        self.k = lag
        return True


def scalar_gain(process_sigma: float, meas_sigma: float) -> float:
    """Steady-state gain of x+ = x + u + w (w ~ N(0, Q)), y = x + v (v ~ N(0, R)) with Q =
    process_sigma^2, R = meas_sigma^2: the a priori variance solves P = P R / (P + R) + Q, so
    P = (Q + sqrt(Q^2 + 4 Q R)) / 2 and K = P / (P + R)."""
    Q, R = process_sigma ** 2, meas_sigma ** 2
    if R <= 0.0:
        return 1.0
    P = 0.5 * (Q + math.sqrt(Q * Q + 4.0 * Q * R))
    return P / (P + R)


class JointFilter:
    """Encoder positions and rates through two scalar Kalman filters per joint:

        qdot <- qdot + u dt,                  qdot <- qdot + K_v (qdot_meas - qdot)
        q    <- q + qdot_meas dt,             q    <- q + K_q (q_meas - q)

    with u the QP's joint acceleration of the previous tick. The rate filter's process noise is
    ``accel_noise`` dt (the accelerations the QP does not predict), its measurement noise the
    read-out's; the position filter's process noise is the rate read-out's noise times dt. The
    variances P evolve as P <- P + Q, K = P / (P + R), P <- (1 - K) P (all joints share them), so
    the filter averages from its first noise estimate on and settles to :func:`scalar_gain`. Until
    that first estimate (WINDOW ticks) the read-out passes through. With rates that are differences
    of the positions (the datasheet encoders) the position prediction is the read-out itself, so
    the position passes through whatever the gain.
    """

    def __init__(self, n: int, accel_noise: float, dt: float = 0.001):
        self.n, self.dt = n, dt
        self.accel_noise = accel_noise
        self._q_noise = _NoiseWindow(n, 2)
        self._v_noise = _NoiseWindow(n, 2)
        self.reset()

    def reset(self) -> None:
        self.q = None
        self.qdot = None
        self.k_q = self.k_v = 1.0
        self._var = None  # (Q_q, R_q, Q_v, R_v) once the noise is known
        self._P = [0.0, 0.0]  # a priori variances of q and qdot
        self._q_noise.reset()
        self._v_noise.reset()

    def _noise_known(self) -> None:
        sq = max(self._q_noise.sigma, 1e-6)
        sv = max(self._v_noise.sigma, 1e-4)
        if self._var is None:
            self._P = [sq * sq, sv * sv]  # the state is one read-out: its variance is the read-out's
        self._var = ((sv * self.dt) ** 2, sq * sq, (self.accel_noise * self.dt) ** 2, sv * sv)

    def _gains(self) -> None:
        Qq, Rq, Qv, Rv = self._var
        P = self._P
        P[0] += Qq
        P[1] += Qv
        self.k_q = P[0] / (P[0] + Rq)
        self.k_v = P[1] / (P[1] + Rv)
        P[0] *= 1.0 - self.k_q
        P[1] *= 1.0 - self.k_v

    def update(self, q_meas: np.ndarray, qdot_meas: np.ndarray, qddot: np.ndarray | None) -> tuple:
        """Filtered (q, qdot) of this tick from the read-out and the previous tick's commanded joint
        accelerations ``qddot`` (None: zero)."""
        new_q = self._q_noise.push(q_meas)
        new_v = self._v_noise.push(qdot_meas)
        if (new_q or new_v) and self._q_noise.sigma is not None and self._v_noise.sigma is not None:
            self._noise_known()
        if self.q is None or self._var is None:
            self.q, self.qdot = np.array(q_meas, dtype=float), np.array(qdot_meas, dtype=float)
            return self.q.copy(), self.qdot.copy()
        self._gains()
        v_pred = self.qdot if qddot is None else self.qdot + self.dt * qddot
        self.qdot = v_pred + self.k_v * (qdot_meas - v_pred)
        q_pred = self.q + self.dt * qdot_meas
        self.q = q_pred + self.k_q * (q_meas - q_pred)
        return self.q.copy(), self.qdot.copy()


class OrientationFilter:
    """The IMU orientation and gyro through the (angle, gyro bias) filter of the module docstring,
    per axis a two-state Kalman filter that shares its 2 x 2 covariance across the axes:

        P <- F P F^T + Q,  F = [[1, -dt], [0, 1]],  Q = diag((s_g dt)^2, bias_walk^2 dt)
        K = P H^T / (H P H^T + s_e^2),  H = [1, 0],  P <- (I - K H) P

    started at P = diag(s_e^2, bias_prior^2) from its first noise estimate (WINDOW ticks, the
    read-out passing through until then), so that it averages the first samples and settles to its
    steady gain. bias_walk: random walk of the gyro bias (rad/s/sqrt(s)); bias_prior: 1 sigma of
    the bias at the start (rad/s). :meth:`update` returns the filtered world-from-body rotation and
    the bias-corrected angular velocity (body frame).
    """

    def __init__(self, bias_walk: float, dt: float = 0.001, bias_prior: float = 0.005):
        self.dt = dt
        self.bias_walk = bias_walk
        self.bias_prior = bias_prior
        self._e_noise = _NoiseWindow(3, 1, taken=True)
        self._g_noise = _NoiseWindow(3, 2)
        self.reset()

    def reset(self) -> None:
        self.R = None
        self.bias = np.zeros(3)
        self.K = (1.0, 0.0)
        self._var = None  # (Q_angle, Q_bias, R_angle) once the noise is known
        self._P = None
        self._e_noise.reset()
        self._g_noise.reset()
        self._R_meas_prev = None

    def _noise_known(self) -> None:
        se = max(self._e_noise.sigma, 1e-7)
        sg = max(self._g_noise.sigma, 1e-6)
        if self._P is None:
            self._P = [se * se, 0.0, self.bias_prior ** 2]  # P00, P01, P11
        self._var = ((sg * self.dt) ** 2, self.bias_walk ** 2 * self.dt, se * se)

    def _gains(self) -> None:
        qa, qb, r = self._var
        p00, p01, p11 = self._P
        dt = self.dt
        # P <- F P F^T + Q
        p00, p01, p11 = p00 - 2.0 * dt * p01 + dt * dt * p11 + qa, p01 - dt * p11, p11 + qb
        s = p00 + r
        k0, k1 = p00 / s, p01 / s
        self._P = [(1.0 - k0) * p00, (1.0 - k0) * p01, p11 - k1 * p01]
        self.K = (k0, k1)

    def update(self, R_meas: np.ndarray, gyro: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        dt = self.dt
        new_e = (self._R_meas_prev is not None
                 and self._e_noise.push(log3(self._R_meas_prev.T @ R_meas) - gyro * dt))
        self._R_meas_prev = R_meas
        new_g = self._g_noise.push(gyro)
        if (new_e or new_g) and self._e_noise.sigma is not None and self._g_noise.sigma is not None:
            self._noise_known()
        if self.R is None or self._var is None:
            self.R = np.array(R_meas, dtype=float)
            return self.R.copy(), gyro - self.bias
        self._gains()
        R_pred = self.R @ exp3((gyro - self.bias) * dt)
        e = log3(R_pred.T @ R_meas)
        k0, k1 = self.K
        self.R = R_pred @ exp3(k0 * e)
        # the bias gain comes out negative: an angle behind the measurement means the bias was high
        self.bias = self.bias + k1 * e
        return self.R.copy(), gyro - self.bias
