"""Floating-base state estimation from BRUCE's own sensors: IMU orientation and acceleration fused
with stance-leg kinematics in a linear Kalman filter, the usual legged-robot odometry (as in the
MIT Cheetah 3 estimator), with the line feet's toe and heel points as the anchored landmarks.

Orientation R is the IMU's own estimate (``imu_quat``) and the base angular velocity its gyro; the
joint angles and rates are the encoders. With those known, the rest is linear. The state, in world
axes, is the base position p, its velocity v, and the four contact points' positions p_k (toe and
heel of each foot):

    predict    p <- p + v dt + a dt^2 / 2,   v <- v + a dt,   p_k <- p_k
               a = R f_imu + g   (f_imu the accelerometer's specific force; the IMU sits at the base origin)
    measure    p_k - p = R r_k(q)                         for every point (leg kinematics, r_k in the base frame)
               -v = R (J_k(q) qdot + omega x r_k(q))      for each point that bears weight (a planted point
                                                          does not move)

with process noise sigma_a on a, and on p_k a small slip noise while it bears weight and a large one
otherwise, so that a lifted point follows its kinematics and is re-anchored where it lands. A point
bears weight when its foot is in stance and it is within ``roll_tolerance`` of that foot's lowest
point: a foot rolling onto its toe at push-off anchors the toe, not a point that rises. The three
axes share F, H, Q and R when the noises are isotropic, so ONE 6 x 6 covariance recursion and one
gain serve all three axes' states (a (6, 3) array): the filter costs a few small matrix products per
tick.

Which feet are in stance is the controller's knowledge (its gait phase, confirmed by the foot forces
that :class:`MomentumObserver` estimates from the motor torques), never the simulator's contact flags.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eco_mpc.config import check_ranges
from models.frames import quat_wxyz_to_matrix

GRAVITY = np.array([0.0, 0.0, -9.81])
SIDES = ("l", "r")
POINTS = ("toe_l", "heel_l", "toe_r", "heel_r")  # models.CONTACT_POINTS
POINT_SIDE = ("l", "l", "r", "r")


@dataclass
class EstimatorConfig:
    """Kalman filter noises (1 sigma; m, m/s, m/s^2) and the estimator kind.

    kind: 'kalman' (from the sensors; the default) or 'oracle' (simulator ground truth: a labelled
        ablation, the run is marked privileged).
    accel_noise: process noise on the base acceleration (IMU noise plus bias), m/s^2.
    foot_slip_noise: random walk of a stance foot (slip), m/sqrt(s).
    foot_swing_noise: random walk of a swinging foot, m/sqrt(s).
    kin_pos_noise: leg kinematics position measurement noise (encoders, model), m.
    kin_vel_noise: leg kinematics velocity measurement noise (encoder rates, gyro), m/s.
    roll_tolerance: a stance foot's toe or heel bears weight when within this height (m) of the
        foot's lowest point (a foot rolling onto its toe anchors the toe only).
    touchdown_force: estimated normal force (N) above which a swinging foot counts as landed.
    touchdown_height: and only once its lowest point is at most this high (m) above the stance foot's
        (leg kinematics from the encoders), so that a swing deceleration is not taken for a landing.
    observer_gain: bandwidth of the momentum observer that estimates the foot forces (1/s).
    """

    kind: str = "kalman"
    accel_noise: float = 1.0
    foot_slip_noise: float = 0.002
    foot_swing_noise: float = 2.0
    kin_pos_noise: float = 0.002
    kin_vel_noise: float = 0.03
    roll_tolerance: float = 0.002
    touchdown_force: float = 5.0
    touchdown_height: float = 0.004
    observer_gain: float = 100.0

    def __post_init__(self):
        if self.kind not in ("kalman", "oracle"):
            raise ValueError(f"EstimatorConfig.kind must be 'kalman' or 'oracle', got {self.kind!r}")
        check_ranges(self, (("accel_noise", 1e-4, 100.0), ("foot_slip_noise", 1e-6, 1.0),
                            ("foot_swing_noise", 1e-3, 100.0), ("kin_pos_noise", 1e-5, 0.1),
                            ("kin_vel_noise", 1e-4, 1.0), ("roll_tolerance", 0.0, 0.05),
                            ("touchdown_force", 0.0, 100.0), ("touchdown_height", 0.0, 0.1),
                            ("observer_gain", 1.0, 1000.0)))


class LegKinematics:
    """Contact-point positions and velocities relative to the base, in world axes, from the encoders
    and the IMU orientation: a private Pinocchio data with the base at the origin."""

    def __init__(self, robot):
        self.robot = robot
        self.pin = robot.pin
        self.model = robot.model
        self.data = robot.model.createData()
        self.frames = [robot.frame_id(name) for name in POINTS]
        self._lwa = self.pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        self.pos = np.zeros((4, 3))
        self.vel = np.zeros((4, 3))

    def evaluate(self, quat_wxyz, q_joints, omega_body, qdot_joints) -> tuple[np.ndarray, np.ndarray]:
        """(R r_k, R (J_k qdot + omega x r_k)) of the four points, (4, 3) each, m and m/s."""
        pin = self.pin
        q, v = self.robot.configuration((0.0, 0.0, 0.0), quat_wxyz, q_joints, None, omega_body, qdot_joints)
        pin.forwardKinematics(self.model, self.data, q, v)
        for k, fid in enumerate(self.frames):
            self.pos[k] = pin.updateFramePlacement(self.model, self.data, fid).translation
            self.vel[k] = pin.getFrameVelocity(self.model, self.data, fid, self._lwa).linear
        return self.pos, self.vel


class BaseKalmanFilter:
    """The linear filter of the module docstring; ``update`` once per 1 kHz tick.

    The planted points' velocity measurements all observe the same v, so they enter as their mean
    with variance sigma_v^2 / n: at most five measurement rows per axis, and the predict step is
    written out for F's two coupled rows (p, v). About 15 small array operations a tick.
    """

    def __init__(self, config: EstimatorConfig, dt: float = 0.001):
        self.cfg = config
        self.dt = dt
        self.x = np.zeros((6, 3))  # rows p, v, p_toe_l, p_heel_l, p_toe_r, p_heel_r; columns x, y, z
        self.P = np.eye(6)
        qa = config.accel_noise ** 2
        self._q_base = np.array([[qa * dt**4 / 4, qa * dt**3 / 2], [qa * dt**3 / 2, qa * dt * dt]])
        self._q_slip = config.foot_slip_noise ** 2 * dt
        self._q_swing = config.foot_swing_noise ** 2 * dt
        h = np.hstack([-np.ones((4, 1)), np.zeros((4, 1)), np.eye(4)])
        h_v = np.zeros((1, 6))
        h_v[0, 1] = 1.0
        self._H = {False: h, True: np.vstack([h, h_v])}
        self._r_pos = config.kin_pos_noise ** 2
        self._r_vel = config.kin_vel_noise ** 2
        self._y = np.zeros((5, 3))
        self._feet = np.arange(2, 6)

    def reset(self, base_pos, point_pos: np.ndarray, base_vel=None) -> None:
        self.x[0] = base_pos
        self.x[1] = 0.0 if base_vel is None else base_vel
        self.x[2:] = point_pos
        self.P = np.diag([1e-6, 1e-4, 1e-6, 1e-6, 1e-6, 1e-6])

    def update(self, acc_world: np.ndarray, rel_pos: np.ndarray, point_vel: np.ndarray, planted: np.ndarray) -> None:
        """One predict/correct step. ``rel_pos[k]`` = R r_k, ``point_vel[k]`` = R (J_k qdot + w x r_k),
        ``planted[k]`` True for a weight-bearing point."""
        dt, x, P = self.dt, self.x, self.P
        # predict: p += v dt + a dt^2 / 2, v += a dt; P <- F P F^T + Q with F = I + dt e_0 e_1^T
        x[0] += dt * x[1] + (0.5 * dt * dt) * acc_world
        x[1] += dt * acc_world
        P[0] += dt * P[1]
        P[:, 0] += dt * P[:, 1]
        P[:2, :2] += self._q_base
        P[self._feet, self._feet] += np.where(planted, self._q_slip, self._q_swing)
        # correct with the four relative positions and the planted points' mean velocity
        n_v = int(planted.sum())
        H = self._H[n_v > 0]
        m = H.shape[0]
        y = self._y[:m]
        y[:4] = rel_pos
        if n_v:
            y[4] = -point_vel[planted].mean(0)
        PHt = P @ H.T
        S = H @ PHt
        S[0, 0] += self._r_pos
        S[1, 1] += self._r_pos
        S[2, 2] += self._r_pos
        S[3, 3] += self._r_pos
        if n_v:
            S[4, 4] += self._r_vel / n_v
        K = np.linalg.solve(S, PHt.T).T  # P H^T S^-1 (S symmetric)
        x += K @ (y - H @ x)
        P -= K @ PHt.T

    @property
    def base_pos(self) -> np.ndarray:
        return self.x[0].copy()

    @property
    def base_vel(self) -> np.ndarray:
        return self.x[1].copy()


class BaseStateEstimator:
    """Pinocchio (q, v) of the floating base from a :class:`~eco_mpc.state.SensorReadout`.

    ``reset(sensors, stance)`` starts the filter with the base over the feet at the height the leg
    kinematics give (soles on the floor at z = 0); ``update(sensors, stance)`` runs one tick and
    returns (q, v) in Pinocchio conventions. With ``kind='oracle'`` both read the readout's ground
    truth instead (privileged ablation).
    """

    def __init__(self, robot, config: EstimatorConfig | None = None, dt: float = 0.001):
        self.cfg = config or EstimatorConfig()
        self.robot = robot
        self.oracle = self.cfg.kind == "oracle"
        self.kin = LegKinematics(robot)
        self.kf = BaseKalmanFilter(self.cfg, dt)
        self.quat = np.array([1.0, 0.0, 0.0, 0.0])

    def reset(self, sensors, stance: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
        if self.oracle:
            return self._oracle(sensors)
        rel, _ = self.kin.evaluate(sensors.imu_quat, sensors.q, sensors.imu_gyro, sensors.qdot)
        # the lowest points rest on the floor (z = 0) at the start; x, y start at the origin
        base = np.array([0.0, 0.0, -float(rel[:, 2].min())])
        self.kf.reset(base, base + rel)
        return self._configuration(sensors)

    def update(self, sensors, stance: dict) -> tuple[np.ndarray, np.ndarray]:
        if self.oracle:
            return self._oracle(sensors)
        rel, vel = self.kin.evaluate(sensors.imu_quat, sensors.q, sensors.imu_gyro, sensors.qdot)
        acc_world = quat_wxyz_to_matrix(sensors.imu_quat) @ sensors.imu_acc + GRAVITY
        self.kf.update(acc_world, rel, vel, self.planted_points(rel, stance))
        return self._configuration(sensors)

    def planted_points(self, rel: np.ndarray, stance: dict) -> np.ndarray:
        """(4,) bool: a point bears weight when its foot is in stance and it lies within
        ``roll_tolerance`` (m) of that foot's lowest point."""
        tol = self.cfg.roll_tolerance
        z = rel[:, 2].tolist()
        flags = [False] * 4
        for i, s in ((0, "l"), (2, "r")):
            if stance[s]:
                low = min(z[i], z[i + 1]) + tol
                flags[i], flags[i + 1] = z[i] <= low, z[i + 1] <= low
        return np.array(flags)

    def _configuration(self, sensors):
        self.quat = np.asarray(sensors.imu_quat, dtype=float)
        return self.robot.configuration(self.kf.base_pos, sensors.imu_quat, sensors.q, self.kf.base_vel,
                                        sensors.imu_gyro, sensors.qdot)

    def _oracle(self, sensors):
        truth = sensors.require_truth("the oracle state estimator")
        self.quat = np.asarray(truth.base_quat, dtype=float)
        self._truth = truth
        return self.robot.configuration(truth.base_pos, truth.base_quat, truth.q, truth.base_lin_vel,
                                        truth.base_ang_vel, truth.qdot)

    def estimate(self) -> dict:
        """What the controller believes (world frame): base position, velocity and orientation."""
        if self.oracle:
            t = self._truth
            return {"estimator": "oracle", "base_pos": t.base_pos, "base_lin_vel": t.base_lin_vel,
                    "base_quat": t.base_quat}
        return {"estimator": "kalman", "base_pos": self.kf.x[0], "base_lin_vel": self.kf.x[1], "base_quat": self.quat}


class MomentumObserver:
    """External joint torques from the generalized momentum (De Luca's observer), the usual way a
    legged robot without foot sensors feels its contacts:

        p = M(q) v,    r_k = K_o (p_k - p_0 - sum_j (S^T tau_j + C^T v_j - g_j + r_{j-1}) dt)

    since pdot = S^T tau + C^T v - g + tau_ext, r follows tau_ext = sum_feet J_foot^T f through a first-
    order lag of time constant 1 / K_o. It needs only velocities (no accelerations) and the measured
    motor torques. Units: N m (joint rows), N and N m (base rows).
    """

    def __init__(self, robot, gain: float = 100.0, dt: float = 0.001):
        self.pin = robot.pin
        self.model = robot.model
        self.data = robot.model.createData()
        self.v_index = robot.v_index
        self.gain = gain
        self.dt = dt
        self.r = np.zeros(robot.nv)
        self._p0 = None

    def reset(self) -> None:
        self._p0 = None
        self.r[:] = 0.0

    def update(self, q, v, M, h, tau_joints) -> np.ndarray:
        """One tick at (q, v) with the model's M and h = C v + g there and the measured joint torques
        (16, model order); returns r (nv,)."""
        p = M @ v
        if self._p0 is None:
            self._p0, self._integral = p.copy(), np.zeros_like(p)
            return self.r
        C = self.pin.computeCoriolisMatrix(self.model, self.data, q, v)
        drive = np.zeros_like(p)
        drive[self.v_index] = tau_joints
        # C^T v - g = C^T v + C v - h
        self._integral += (drive + C.T @ v + C @ v - h + self.r) * self.dt
        self.r = self.gain * (p - self._p0 - self._integral)
        return self.r


def foot_force(kin, tau_ext: np.ndarray, point_rows: slice, leg_cols: np.ndarray) -> np.ndarray:
    """Estimated force (world axes, N) the floor exerts on one foot: the least-squares f of
    J_foot^T f = tau_ext over the leg's five joint rows, f applied at the mean of the foot's toe and
    heel points. ``tau_ext`` is the :class:`MomentumObserver`'s external torque (nv,), ``kin`` the
    controller's updated :class:`wbc.kinematics.WBCKinematics`, ``leg_cols`` the leg's velocity indices.
    """
    jc = kin.Jc[point_rows]  # (6, nv): toe and heel rows of this foot
    j_foot = 0.5 * (jc[0:3] + jc[3:6])[:, leg_cols]  # (3, 5)
    return np.linalg.solve(j_foot @ j_foot.T + 1e-9 * np.eye(3), j_foot @ tau_ext[leg_cols])
