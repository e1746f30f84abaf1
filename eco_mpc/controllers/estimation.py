"""Floating-base state estimation from BRUCE's own sensors: IMU orientation and acceleration fused
with stance-leg kinematics in a linear Kalman filter, the usual legged-robot odometry (in the spirit of
the MIT Cheetah 3 estimator), with the line feet's toe and heel points as the anchored footholds.

Orientation R is the IMU's own estimate (``imu_quat``) and the base angular velocity its gyro; the
joint angles and rates are the encoders. With those known, the rest is linear. The state is the base
position p, its velocity v and the bias b of the measured acceleration (world axes):

    predict    p <- p + v dt + (a - b) dt^2 / 2,   v <- v + (a - b) dt,   b <- b (a random walk)
               a = R f_imu + g  (f_imu the accelerometer's specific force; the IMU sits at the base origin)
    measure    p = a_k - R r_k(q)                       for each weight-bearing point k
               v = -R (J_k(q) qdot + omega x r_k(q))    (a planted point does not move)

with r_k the point's position in the base frame and a_k its anchor: where the point was, p + R r_k,
on the tick it started to bear weight. Anchors are taken as exact (leg odometry: position drifts only
by what the velocity errors integrate to while the support changes hands), and the points' position
and velocity measurements enter as their means with variances sigma^2 / n. A point bears weight when
its foot is in stance and it is within ``roll_tolerance`` of that foot's lowest point: a foot rolling
onto its toe at push-off anchors the toe, not a point that rises. The bias b takes up the
accelerometer's offset and the gravity that leaks into the horizontal through the orientation
estimate's tilt error (9.81 sin 0.5 deg = 0.09 m/s^2): without it the velocity estimate carries a
steady error that the walker can turn into a fall. The axes share F, H, Q and R, so one 3 x 3
covariance serves all three axes: the filter is a few small array operations a tick.

The encoders and the IMU's orientation and rate reach the filter, and the controller, through the
noise-matched filters of :mod:`eco_mpc.controllers.sensor_filters` (``filter_sensors``): a joint
filter driven by the whole-body QP's commanded joint accelerations and an (angle, gyro bias) filter
on the orientation, each with the noise it measures in the read-out. On the datasheet sensors they
change little; at ECO's training noise (0.03 rad, 0.018 rad) they are what keeps the walker up.

Which feet are in stance is the controller's knowledge (its gait phase, confirmed by the foot forces
that :class:`MomentumObserver` estimates from the motor torques), never the simulator's contact flags.

The leg kinematics are the controller's own whole-body kinematics (:class:`wbc.kinematics.WBCKinematics`),
evaluated once a tick at the PREDICTED base state: ``predict`` returns that (q, v) for the controller
to evaluate its model at, and ``correct`` then reads the contact points' positions and Jacobians from
it (both independent of the base position) and updates the filter. The controller thus acts on the
prediction, and a correction shows from the next tick on: one model evaluation a tick instead of two.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eco_mpc.config import check_ranges
from eco_mpc.controllers.sensor_filters import JointFilter, OrientationFilter
from models import bruce_data as bd
from models.rotations import quat_wxyz_to_matrix

GRAVITY = np.array([0.0, 0.0, -bd.GRAVITY])


@dataclass
class EstimatorConfig:
    """Kalman filter noises (1 sigma; m, m/s, m/s^2) and the estimator kind.

    kind: 'kalman' (from the sensors; the default) or 'oracle' (simulator ground truth: a labelled
        ablation, the run is marked privileged).
    accel_noise: process noise on the base acceleration (IMU noise, unmodelled motion), m/s^2.
    accel_bias_std: prior 1-sigma of the acceleration bias (accelerometer offset plus the gravity a
        tilt error leaks into the horizontal), m/s^2.
    accel_bias_walk: random walk of that bias (it turns with the heading when the robot turns),
        m/s^2/sqrt(s).
    kin_pos_noise: leg kinematics position measurement noise (encoders, model), m.
    kin_vel_noise: leg kinematics velocity measurement noise (encoder rates, gyro), m/s.
    roll_tolerance: a stance foot's toe or heel bears weight when within this height (m) of the
        foot's lowest point (a foot rolling onto its toe anchors the toe only).
    touchdown_force: estimated normal force (N) above which a swinging foot counts as landed.
    touchdown_height: and only once its lowest point is at most this high (m) above the stance foot's
        (leg kinematics from the encoders), so that a swing deceleration is not taken for a landing.
    observer_gain: bandwidth of the momentum observer that estimates the foot forces (1/s).
    filter_sensors: pass the encoders and the IMU orientation through the noise-matched filters of
        :mod:`eco_mpc.controllers.sensor_filters` (their gains come from the noise they measure).
    joint_accel_noise: 1 sigma of the joint accelerations the whole-body QP does not predict, the
        joint filter's process noise (rad/s^2).
    gyro_bias_walk: random walk of the gyro bias in the orientation filter (rad/s/sqrt(s)).
    """

    kind: str = "kalman"
    accel_noise: float = 1.0
    accel_bias_std: float = 0.2
    accel_bias_walk: float = 0.02
    kin_pos_noise: float = 0.002
    kin_vel_noise: float = 0.03
    roll_tolerance: float = 0.002
    touchdown_force: float = 5.0
    touchdown_height: float = 0.004
    observer_gain: float = 100.0
    filter_sensors: bool = True
    joint_accel_noise: float = 300.0
    gyro_bias_walk: float = 1e-4

    def __post_init__(self):
        if self.kind not in ("kalman", "oracle"):
            raise ValueError(f"EstimatorConfig.kind must be 'kalman' or 'oracle', got {self.kind!r}")
        check_ranges(self, (("accel_noise", 1e-4, 100.0), ("accel_bias_std", 1e-6, 10.0),
                            ("accel_bias_walk", 0.0, 10.0), ("kin_pos_noise", 1e-5, 0.1),
                            ("kin_vel_noise", 1e-4, 1.0), ("roll_tolerance", 0.0, 0.05),
                            ("touchdown_force", 0.0, 100.0), ("touchdown_height", 0.0, 0.1),
                            ("observer_gain", 1.0, 1000.0), ("joint_accel_noise", 1.0, 1e5),
                            ("gyro_bias_walk", 1e-6, 1.0)))


class BaseKalmanFilter:
    """The linear filter of the module docstring; :meth:`predict` then :meth:`correct` each tick."""

    def __init__(self, config: EstimatorConfig, dt: float = 0.001):
        self.cfg = config
        self.dt = dt
        self.x = np.zeros((3, 3))  # rows p, v, b; columns x, y, z
        self.P = np.diag([1e-6, 1e-4, config.accel_bias_std ** 2])
        self.anchors = np.zeros((4, 3))
        self.planted = np.zeros(4, dtype=bool)
        self.F = np.array([[1.0, dt, -0.5 * dt * dt], [0.0, 1.0, -dt], [0.0, 0.0, 1.0]])
        qa, qb = config.accel_noise ** 2, config.accel_bias_walk ** 2
        self.Q = np.array([[qa * dt**4 / 4, qa * dt**3 / 2, 0.0], [qa * dt**3 / 2, qa * dt * dt, 0.0],
                           [0.0, 0.0, qb * dt]])
        self._b = np.array([0.5 * dt * dt, dt, 0.0])
        self._r_pos = config.kin_pos_noise ** 2
        self._r_vel = config.kin_vel_noise ** 2

    def reset(self, base_pos, point_pos: np.ndarray, base_vel=None) -> None:
        self.x[0] = base_pos
        self.x[1] = 0.0 if base_vel is None else base_vel
        self.x[2] = 0.0
        # the reset positions are the anchors of every point that bears weight from the start
        self.anchors[:] = point_pos
        self.planted = np.ones(4, dtype=bool)
        self.P = np.diag([1e-6, 1e-4, self.cfg.accel_bias_std ** 2])

    def update(self, acc_world: np.ndarray, rel_pos: np.ndarray, point_vel: np.ndarray, planted: np.ndarray) -> None:
        """One predict/correct step. ``rel_pos[k]`` = R r_k, ``point_vel[k]`` = R (J_k qdot + w x r_k),
        ``planted[k]`` True for a weight-bearing point."""
        self.predict(acc_world)
        self.correct(rel_pos, point_vel, planted)

    def predict(self, acc_world: np.ndarray) -> None:
        """x <- F x + [dt^2/2, dt, 0] a;  P <- F P F^T + Q."""
        x = self.x
        x[:] = self.F @ x + np.outer(self._b, acc_world)
        self.P = self.F @ self.P @ self.F.T + self.Q

    def correct(self, rel_pos: np.ndarray, point_vel: np.ndarray, planted: np.ndarray) -> None:
        """Anchor the points that start to bear weight, then update with the planted points' mean
        position and velocity measurements (H = [I2 0]; see :meth:`update` for the arguments)."""
        x = self.x
        flags = planted.tolist()
        was = self.planted.tolist()
        for k in range(4):
            if flags[k] and not was[k]:
                self.anchors[k] = x[0] + rel_pos[k]
        self.planted = planted
        n = sum(flags)
        if n == 0:
            return
        w = planted * (1.0 / n)  # the mean over the planted points as one product
        e = np.array([w @ (self.anchors - rel_pos), -(w @ point_vel)]) - x[:2]
        P = self.P
        # S = H P H^T + R (2 x 2) inverted in closed form; K = P H^T S^-1 (3 x 2)
        a, b, d = P[0, 0] + self._r_pos / n, P[0, 1], P[1, 1] + self._r_vel / n
        det = a * d - b * b
        s_inv = np.array([[d, -b], [-b, a]]) / det
        K = P[:, :2] @ s_inv
        x += K @ e
        self.P = P - K @ P[:2]

    @property
    def base_pos(self) -> np.ndarray:
        return self.x[0].copy()

    @property
    def base_vel(self) -> np.ndarray:
        return self.x[1].copy()


class BaseStateEstimator:
    """Pinocchio (q, v) of the floating base from a :class:`~eco_mpc.state.SensorReadout`.

    Each tick: ``q, v = predict(sensors)``, the controller evaluates its kinematics ``kin`` at (q, v),
    then ``correct(kin, v, stance)``. ``reset(sensors, kin)`` starts the filter with the lowest
    contact point on the floor (z = 0) and the base at rest at x = y = 0. With ``kind='oracle'``
    ``predict`` returns the readout's ground truth and ``correct`` does nothing (privileged ablation).
    """

    def __init__(self, robot, config: EstimatorConfig | None = None, dt: float = 0.001):
        self.cfg = config or EstimatorConfig()
        self.robot = robot
        self.oracle = self.cfg.kind == "oracle"
        self.kf = BaseKalmanFilter(self.cfg, dt)
        self.quat = np.array([1.0, 0.0, 0.0, 0.0])
        self._v_world = np.zeros(3)
        self.joints = JointFilter(robot.nv - 6, self.cfg.joint_accel_noise, dt)
        self.orientation = OrientationFilter(self.cfg.gyro_bias_walk, dt)
        self._filtered = None

    def reset(self, sensors, kin) -> tuple[np.ndarray, np.ndarray]:
        if self.oracle:
            return self.predict(sensors)
        self.joints.reset()
        self.orientation.reset()
        self._filter(sensors, None)
        q_j, qdot_j, quat, gyro = self._filtered
        q, v = self.robot.configuration((0.0, 0.0, 0.0), quat, q_j, None, gyro, qdot_j)
        kin.update(q, v)
        rel = kin.contact_pos
        base = np.array([0.0, 0.0, -float(rel[:, 2].min())])
        self.kf.reset(base, base + rel)
        return self._configuration(sensors)

    def _filter(self, sensors, joint_acc) -> None:
        """This tick's filtered read-out (joint q, qdot, orientation quaternion, gyro), or the raw one."""
        if not self.cfg.filter_sensors:
            self._filtered = (sensors.q, sensors.qdot, sensors.imu_quat, sensors.imu_gyro)
            return
        q, qdot = self.joints.update(sensors.q, sensors.qdot, joint_acc)
        R, gyro = self.orientation.update(quat_wxyz_to_matrix(sensors.imu_quat), sensors.imu_gyro)
        # Eigen's matrix-to-quaternion (a microsecond; scipy's costs a hundred times that a tick)
        x, y, z, w = self.robot.pin.Quaternion(R).coeffs()
        self._filtered = (q, qdot, np.array([w, x, y, z]), gyro)

    def predict(self, sensors, joint_acc: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The a-priori (q, v) of this tick: the last estimate carried on by the accelerometer.
        ``joint_acc``: the joint accelerations (16, rad/s^2) the controller commanded last tick, the
        joint filter's input."""
        if self.oracle:
            truth = sensors.require_truth("the oracle state estimator")
            self.quat = np.asarray(truth.base_quat, dtype=float)
            self._truth = truth
            return self.robot.configuration(truth.base_pos, truth.base_quat, truth.q, truth.base_lin_vel,
                                            truth.base_ang_vel, truth.qdot)
        self._filter(sensors, joint_acc)
        acc_world = quat_wxyz_to_matrix(self._filtered[2]) @ sensors.imu_acc + GRAVITY
        self.kf.predict(acc_world)
        return self._configuration(sensors)

    def correct(self, kin, v: np.ndarray, stance: dict) -> None:
        """The measurement update from the kinematics ``kin`` evaluated at the predicted (q, v):
        relative point positions contact_pos - p, and point velocities relative to the base,
        J_c v - v_base (world axes)."""
        if self.oracle:
            return
        rel = kin.contact_pos - self.kf.x[0]
        point_vel = (kin.Jc @ v).reshape(-1, 3) - self._v_world
        self.kf.correct(rel, point_vel, self.planted_points(rel, stance))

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
        q_j, qdot_j, quat, gyro = self._filtered
        self.quat = np.asarray(quat, dtype=float)
        self._v_world = self.kf.x[1].copy()
        return self.robot.configuration(self.kf.x[0], quat, q_j, self._v_world, gyro, qdot_j)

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
