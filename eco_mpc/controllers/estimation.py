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

import math
from dataclasses import dataclass

import numpy as np

from eco_mpc.config import check_ranges
from eco_mpc.controllers.sensor_filters import JointFilter, OrientationFilter
from models import bruce_data as bd
from models.rotations import quat_wxyz_to_matrix

GRAVITY = np.array([0.0, 0.0, -bd.GRAVITY])
_FOOT_FORCE_REG = 1e-9 * np.eye(3)  # keeps foot_force's 3 x 3 normal matrix invertible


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
        (leg kinematics from the encoders), so that a swing deceleration is not taken for a landing;
        the MPC walker measures it from its estimated floor plane through the stance foot's lowest
        point (WalkerConfig.ground_slope_memory).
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
    """The linear filter of the module docstring; :meth:`predict` then :meth:`correct` each tick.

    The state (p, v, b per axis) and the shared 3 x 3 covariance are kept as Python floats: with
    F = [[1, dt, -h], [0, 1, -dt], [0, 0, 1]] (h = dt^2 / 2) and H = [I2 0] each step is a few dozen
    products, which cost less as float arithmetic than as a dozen calls on 3 x 3 arrays. ``x``,
    ``P`` and ``anchors`` read them as new arrays.
    """

    def __init__(self, config: EstimatorConfig, dt: float = 0.001):
        self.cfg = config
        self.dt = dt
        self._h = 0.5 * dt * dt
        self._x = [[0.0] * 3 for _ in range(3)]  # rows p, v, b; columns x, y, z
        self._P = self._prior()
        self._anchors = [[0.0] * 3 for _ in range(4)]
        self._planted = [False] * 4
        self.planted = np.zeros(4, dtype=bool)
        self.velocity_innovation = (0.0, 0.0)
        self.velocity_innovation_std = math.inf
        qa, qb = config.accel_noise ** 2, config.accel_bias_walk ** 2
        self._Q = ((qa * dt**4 / 4, qa * dt**3 / 2, 0.0), (qa * dt**3 / 2, qa * dt * dt, 0.0), (0.0, 0.0, qb * dt))
        self._r_pos = config.kin_pos_noise ** 2
        self._r_vel = config.kin_vel_noise ** 2

    def _prior(self) -> list:
        return [[1e-6, 0.0, 0.0], [0.0, 1e-4, 0.0], [0.0, 0.0, self.cfg.accel_bias_std ** 2]]

    @property
    def x(self) -> np.ndarray:
        """(3, 3) rows p, v, b (a new array)."""
        return np.array(self._x)

    @property
    def P(self) -> np.ndarray:
        """(3, 3) covariance of (p, v, b), shared by the three axes (a new array)."""
        return np.array(self._P)

    @property
    def anchors(self) -> np.ndarray:
        """(4, 3) world positions of the points where they started to bear weight (a new array)."""
        return np.array(self._anchors)

    def reset(self, base_pos, point_pos: np.ndarray, base_vel=None) -> None:
        self._x = [[float(c) for c in base_pos], [0.0] * 3 if base_vel is None else [float(c) for c in base_vel],
                   [0.0] * 3]
        # the reset positions are the anchors of every point that bears weight from the start
        self._anchors = np.asarray(point_pos, dtype=float).tolist()
        self._planted = [True] * 4
        self.planted = np.ones(4, dtype=bool)
        self.velocity_innovation = (0.0, 0.0)
        self.velocity_innovation_std = math.inf
        self._P = self._prior()

    def update(self, acc_world: np.ndarray, rel_pos: np.ndarray, point_vel: np.ndarray, planted: np.ndarray) -> None:
        """One predict/correct step. ``rel_pos[k]`` = R r_k, ``point_vel[k]`` = R (J_k qdot + w x r_k),
        ``planted[k]`` True for a weight-bearing point."""
        self.predict(acc_world)
        self.correct(rel_pos, point_vel, planted)

    def predict(self, acc_world) -> None:
        """x <- F x + [h, dt, 0] a, i.e. p <- p + dt v + h (a - b), v <- v + dt (a - b);
        P <- F P F^T + Q."""
        dt, h = self.dt, self._h
        (p, v, b), acc = self._x, np.asarray(acc_world, dtype=float).tolist()
        da = [acc[j] - b[j] for j in range(3)]
        self._x = [[p[j] + dt * v[j] + h * da[j] for j in range(3)], [v[j] + dt * da[j] for j in range(3)], b]
        # F P (rows), then (F P) F^T (columns), plus Q
        P0, P1, P2 = self._P
        FP = ([P0[j] + dt * P1[j] - h * P2[j] for j in range(3)], [P1[j] - dt * P2[j] for j in range(3)], P2)
        self._P = [[r[0] + dt * r[1] - h * r[2] + q[0], r[1] - dt * r[2] + q[1], r[2] + q[2]]
                   for r, q in zip(FP, self._Q)]

    def correct(self, rel_pos: np.ndarray, point_vel: np.ndarray, planted: np.ndarray) -> None:
        """Anchor the points that start to bear weight, then update with the planted points' mean
        position and velocity measurements (see :meth:`update` for the arguments).

        The innovations are e_p = mean_k(a_k - R r_k) - p and e_v = -mean_k(point_vel_k) - v over the
        n planted points; with S = H P H^T + R = [[a, b], [b, d]] (a = P00 + r_pos / n, b = P01,
        d = P11 + r_vel / n), K = P H^T S^-1 has rows K_i = (P_i0 d - P_i1 b, P_i1 a - P_i0 b) / (a d - b^2),
        and x_i <- x_i + K_i0 e_p + K_i1 e_v (per axis), P_ij <- P_ij - K_i0 P_0j - K_i1 P_1j.

        It keeps this tick's horizontal velocity innovation (e_v,x, e_v,y) and its predicted 1-sigma
        sqrt(d) per axis (``velocity_innovation``, ``velocity_innovation_std``; (0, 0) and inf on a tick
        with no planted point): with the planted points at rest e_v is the filter's own error,
        N(0, d); a planted point that slides adds its velocity (with the sign reversed), which is how
        the walker sees a stance foot slip (leg odometry against the IMU).
        """
        flags = planted.tolist()
        rel = rel_pos.tolist()
        p, v, b_row = self._x
        anchors, was = self._anchors, self._planted
        for k in range(4):
            if flags[k] and not was[k]:
                r = rel[k]
                anchors[k] = [p[0] + r[0], p[1] + r[1], p[2] + r[2]]
        self._planted = flags
        self.planted = planted
        n = sum(flags)
        if n == 0:
            self.velocity_innovation, self.velocity_innovation_std = (0.0, 0.0), math.inf
            return
        vel = point_vel.tolist()
        sp, sv = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
        for k in range(4):
            if flags[k]:
                a_k, r_k, u_k = anchors[k], rel[k], vel[k]
                for j in range(3):
                    sp[j] += a_k[j] - r_k[j]
                    sv[j] += u_k[j]
        inv_n = 1.0 / n
        e_p = [sp[j] * inv_n - p[j] for j in range(3)]
        e_v = [-sv[j] * inv_n - v[j] for j in range(3)]
        P = self._P
        P0, P1 = P[0], P[1]
        a = P0[0] + self._r_pos * inv_n
        b = P0[1]
        d = P1[1] + self._r_vel * inv_n
        self.velocity_innovation, self.velocity_innovation_std = (e_v[0], e_v[1]), math.sqrt(d)
        inv_det = 1.0 / (a * d - b * b)
        K = [((r[0] * d - r[1] * b) * inv_det, (r[1] * a - r[0] * b) * inv_det) for r in P]
        self._x = [[xi[j] + k0 * e_p[j] + k1 * e_v[j] for j in range(3)] for xi, (k0, k1) in zip((p, v, b_row), K)]
        self._P = [[r[j] - k0 * P0[j] - k1 * P1[j] for j in range(3)] for r, (k0, k1) in zip(P, K)]

    @property
    def base_pos(self) -> np.ndarray:
        return np.array(self._x[0])

    @property
    def base_vel(self) -> np.ndarray:
        return np.array(self._x[1])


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
        self._quat = np.array([1.0, 0.0, 0.0, 0.0])
        self._quat_pin = None  # the tick's estimated orientation (pin.Quaternion), read by ``quat``
        self._v_world = np.zeros(3)
        self._p_world = np.zeros(3)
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
        q, v = self.robot.configuration_at(quat, (0.0, 0.0, 0.0), q_j, None, gyro, qdot_j)
        kin.update(q, v)
        rel = kin.contact_pos
        base = np.array([0.0, 0.0, -float(rel[:, 2].min())])
        self.kf.reset(base, base + rel)
        return self._configuration()

    def _filter(self, sensors, joint_acc) -> None:
        """This tick's filtered read-out (joint q, qdot, the orientation as a unit ``pin.Quaternion``
        with its rotation matrix, gyro), or the raw one."""
        if not self.cfg.filter_sensors:
            quat = self.robot.unit_quaternion(sensors.imu_quat)
            self._filtered = (sensors.q, sensors.qdot, quat, sensors.imu_gyro)
            self._R = quat.toRotationMatrix()
            return
        q, qdot = self.joints.update(sensors.q, sensors.qdot, joint_acc)
        R, gyro = self.orientation.update(quat_wxyz_to_matrix(sensors.imu_quat), sensors.imu_gyro)
        # Eigen's matrix-to-quaternion (a microsecond; scipy's costs a hundred times that a tick)
        quat = self.robot.pin.Quaternion(R)
        quat.normalize()
        self._filtered = (q, qdot, quat, gyro)
        self._R = R

    def predict(self, sensors, joint_acc: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The a-priori (q, v) of this tick: the last estimate carried on by the accelerometer.
        ``joint_acc``: the joint accelerations (16, rad/s^2) the controller commanded last tick, the
        joint filter's input."""
        if self.oracle:
            truth = sensors.require_truth("the oracle state estimator")
            self._quat = np.asarray(truth.base_quat, dtype=float)
            self._quat_pin = None
            self._truth = truth
            return self.robot.configuration(truth.base_pos, truth.base_quat, truth.q, truth.base_lin_vel,
                                            truth.base_ang_vel, truth.qdot)
        self._filter(sensors, joint_acc)
        acc_world = self._R @ sensors.imu_acc + GRAVITY
        self.kf.predict(acc_world)
        return self._configuration()

    def correct(self, kin, v: np.ndarray, stance: dict) -> None:
        """The measurement update from the kinematics ``kin`` evaluated at the predicted (q, v):
        relative point positions contact_pos - p, and point velocities relative to the base,
        J_c v - v_base (world axes)."""
        if self.oracle:
            return
        rel = kin.contact_pos - self._p_world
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

    def _configuration(self):
        # the (q, v) of this tick from the filtered read-out and the filter's base position and velocity
        q_j, qdot_j, quat, gyro = self._filtered
        self._quat_pin = quat
        # the predicted base position and velocity, which correct() reads again
        self._v_world = self.kf.base_vel
        self._p_world = self.kf.base_pos
        return self.robot.configuration_at(quat, self._p_world, q_j, self._v_world, gyro, qdot_j)

    @property
    def quat(self) -> np.ndarray:
        """The estimated base orientation of this tick, world from body, (w, x, y, z) (a new array)."""
        if self._quat_pin is not None:
            x, y, z, w = self._quat_pin.coeffs().tolist()
            return np.array([w, x, y, z])
        return self._quat.copy()

    def estimate(self) -> dict:
        """What the controller believes (world frame): base position, velocity and orientation."""
        if self.oracle:
            t = self._truth
            return {"estimator": "oracle", "base_pos": t.base_pos, "base_lin_vel": t.base_lin_vel,
                    "base_quat": t.base_quat}
        return {"estimator": "kalman", "base_pos": self.kf.base_pos, "base_lin_vel": self.kf.base_vel,
                "base_quat": self.quat}


class MomentumObserver:
    """External joint torques from the generalized momentum (De Luca's observer), the usual way a
    legged robot without foot sensors feels its contacts:

        p = M(q) v,    r_k = K_o (p_k - p_0 - sum_j (S^T tau_j + C^T v_j - g_j + r_{j-1}) dt)

    since pdot = S^T tau + C^T v - g + tau_ext, r follows tau_ext = sum_feet J_foot^T f through a first-
    order lag of time constant 1 / K_o. It needs only velocities (no accelerations) and the measured
    motor torques. With Mdot = C + C^T and h = C v + g, C^T v - g = Mdot v - h, and Mdot v dt is taken
    as (M_j - M_{j-1}) v_j, the change of the model's M over the tick (first order in dt, as the sum
    itself): the M and h the controller evaluated anyway, instead of a Coriolis-matrix pass a tick.
    Units: N m (joint rows), N and N m (base rows).
    """

    def __init__(self, robot, gain: float = 100.0, dt: float = 0.001):
        self.v_index = robot.v_index
        self.gain = gain
        self.dt = dt
        self.r = np.zeros(robot.nv)
        self._p0 = None
        # S^T tau: the measured joint torques in their velocity rows, zero on the base rows
        self._drive = np.zeros(robot.nv)
        self._M_prev = np.zeros((robot.nv, robot.nv))
        self._dM = np.zeros((robot.nv, robot.nv))

    def reset(self) -> None:
        self._p0 = None
        self.r[:] = 0.0

    def update(self, q, v, M, h, tau_joints) -> np.ndarray:
        """One tick at (q, v) with the model's M and h = C v + g there and the measured joint torques
        (16, model order); returns r (nv,). ``M`` is read now (it may be a view the next model
        evaluation overwrites); ``q`` enters through M and h."""
        p = M @ v
        if self._p0 is None:
            self._p0, self._integral = p.copy(), np.zeros_like(p)
            self._M_prev[:] = M
            return self.r
        drive = self._drive
        drive[self.v_index] = tau_joints
        # (S^T tau - h + r) dt + Mdot v dt, with Mdot dt = M - M_prev
        dM = np.subtract(M, self._M_prev, out=self._dM)
        self._M_prev[:] = M
        self._integral += (drive - h + self.r) * self.dt + dM @ v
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
    return np.linalg.solve(j_foot @ j_foot.T + _FOOT_FORCE_REG, j_foot @ tau_ext[leg_cols])
