"""The base-state estimator: the Kalman filter on a hand-made case, the momentum observer's foot
forces against the simulator's contact forces, and the estimate on the bench."""

from __future__ import annotations

import numpy as np
import pytest

from eco_mpc.controllers.estimation import (BaseKalmanFilter, EstimatorConfig, MomentumObserver, foot_force)
from eco_mpc.registry import make_controller
from eco_mpc.sensors import SensorConfig
from eco_mpc.simulator import SimConfig, Simulator


def test_the_filter_follows_a_base_gliding_over_a_planted_toe():
    """The base moves at a constant 0.2 m/s over a left toe fixed at the origin; the other points
    are in the air. Exact measurements: p_k - p and -v. The filter must find v and p."""
    kf = BaseKalmanFilter(EstimatorConfig(), dt=0.001)
    v_true = np.array([0.2, -0.05, 0.0])
    points = np.array([[0.0, 0.0, 0.0], [-0.085, 0.0, 0.0], [0.0, -0.15, 0.02], [-0.085, -0.15, 0.02]])
    p0 = np.array([0.0, 0.05, 0.42])
    kf.reset(p0, points)  # starts at rest: the velocity must be found
    planted = np.array([True, False, False, False])
    for k in range(1, 3000):
        p = p0 + v_true * k * 0.001
        point_vel = np.tile(-v_true, (4, 1))  # R (J qdot + w x r) of a planted point is -v
        kf.update(np.zeros(3), points - p, point_vel, planted)
    np.testing.assert_allclose(kf.base_vel, v_true, atol=1e-3)  # 1 mm/s, after the bias transient
    # the toe keeps the anchor it had at the reset (exact), so the base position is found too
    np.testing.assert_allclose(kf.anchors[0], points[0], atol=1e-9)
    np.testing.assert_allclose(kf.base_pos, p, atol=1e-4)


def test_the_filter_learns_an_accelerometer_bias_from_the_legs():
    """Standing on planted feet with an accelerometer that reads 0.3 m/s^2 forward (an offset, or
    gravity leaking through a 1.75 deg tilt error): the bias state takes it up and the velocity
    estimate stays at zero."""
    kf = BaseKalmanFilter(EstimatorConfig(), dt=0.001)
    points = np.array([[0.05, 0.07, 0.0], [-0.035, 0.07, 0.0], [0.05, -0.07, 0.0], [-0.035, -0.07, 0.0]])
    p = np.array([0.0, 0.0, 0.42])
    kf.reset(p, points)
    for _ in range(4000):
        kf.update(np.array([0.3, 0.0, 0.0]), points - p, np.zeros((4, 3)), np.ones(4, bool))
    np.testing.assert_allclose(kf.x[2], [0.3, 0.0, 0.0], atol=0.02)
    np.testing.assert_allclose(kf.base_vel, 0.0, atol=2e-3)
    np.testing.assert_allclose(kf.base_pos, p, atol=1e-4)


def test_the_filter_integrates_the_imu_between_leg_measurements():
    """With no point planted, the velocity comes from the accelerometer alone: 1 m/s^2 for 0.1 s."""
    kf = BaseKalmanFilter(EstimatorConfig(), dt=0.001)
    points = np.zeros((4, 3))
    kf.reset(np.zeros(3), points)
    p = np.zeros(3)
    for k in range(1, 101):
        t = k * 0.001
        p = np.array([0.5 * t * t, 0.0, 0.0])
        kf.update(np.array([1.0, 0.0, 0.0]), points - p + np.array([0.0, 0.0, 0.0]), np.zeros((4, 3)),
                  np.zeros(4, bool))
    assert kf.base_vel[0] == pytest.approx(0.1, abs=2e-3)


def test_the_momentum_observer_matches_its_coriolis_matrix_form():
    """Along a swinging motion with torques, the observer (Mdot v dt from M's change over the tick)
    follows De Luca's form with the Coriolis matrix, C^T v - g = C^T v + C v - h, to 1e-4 of |r|
    (without the Mdot v term the two differ by 1e-3 of |r| here)."""
    import pinocchio as pin

    from models.pinocchio_robot import PinocchioRobot
    from wbc.kinematics import WBCKinematics

    robot = PinocchioRobot()
    kin = WBCKinematics(robot)
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(3)
    q0 = pin.neutral(model)
    amp, freq = rng.uniform(-0.4, 0.4, model.nv), rng.uniform(1.0, 3.0, model.nv)
    tau_amp = rng.uniform(-2.0, 2.0, 16)
    observer, dt, gain = MomentumObserver(robot, gain=100.0), 0.001, 100.0
    p0 = integral = None
    worst = scale = 0.0
    for k in range(600):
        t = k * dt
        q = pin.integrate(model, q0, amp * np.sin(freq * t))
        v = amp * freq * np.cos(freq * t)  # the rate of the tangent coordinates, close to v for small motions
        tau = tau_amp * np.sin(5.0 * t)
        kin.update(q, v)
        r = observer.update(q, v, kin.M, kin.h, tau).copy()
        # the reference: the same sum with the Coriolis matrix
        p = kin.M @ v
        if p0 is None:
            p0, integral, r_ref = p.copy(), np.zeros(model.nv), np.zeros(model.nv)
            continue
        C = pin.computeCoriolisMatrix(model, data, q, v)
        drive = np.zeros(model.nv)
        drive[robot.v_index] = tau
        integral += (drive + C.T @ v + C @ v - kin.h + r_ref) * dt
        r_ref = gain * (p - p0 - integral)
        worst, scale = max(worst, float(np.abs(r - r_ref).max())), max(scale, float(np.abs(r_ref).max()))
    assert scale > 1.0  # the motion and torques excite the observer
    assert worst < 1e-4 * scale


def test_the_momentum_observer_feels_the_weight_on_each_foot():
    """Standing still on the bench, the observer's foot forces (from the motor torques only) match
    the simulator's contact forces foot by foot, and their sum is the robot's weight."""
    from wbc.kinematics import WBCKinematics

    walker = make_controller("mpc")
    robot = walker.robot
    kin = WBCKinematics(robot)
    observer = MomentumObserver(robot, gain=100.0)
    stand = make_controller("stand")
    sim = Simulator(SimConfig(sensors=SensorConfig(model="ideal")))
    truth = sim.reset("vendor_stance", seed=0)
    for _ in range(600):
        truth = sim.step(stand.step(sim.sense(), truth.t))
        q, v = robot.from_state(truth)
        kin.update(q, v)
        observer.update(q, v, kin.M, kin.h, truth.tau)
    leg_cols = {"l": kin.v_index[0:5], "r": kin.v_index[5:10]}
    rows = {"l": slice(0, 6), "r": slice(6, 12)}
    total = 0.0
    for side, pts in (("l", slice(0, 2)), ("r", slice(2, 4))):
        f = foot_force(kin, observer.r, rows[side], leg_cols[side])
        f_true = truth.contact_force[pts].sum(0)
        assert f[2] == pytest.approx(f_true[2], abs=2.0)
        total += f[2]
    assert total == pytest.approx(robot.mass * 9.81, rel=0.05)


def test_the_walker_estimate_is_close_to_the_truth_on_a_noisy_walk():
    from eco_mpc.runner import CommandEvent, run_controller

    s = run_controller(make_controller("mpc"), 3.0, seed=2, commands=[CommandEvent(0.0, 0.15)], record=False).summary
    e = s["estimation"]
    assert s["fell"] is False
    assert e["base_vel_xy_mps_rms"] < 0.02 and e["base_vel_z_mps_rms"] < 0.03
    assert e["tilt_deg_rms"] < 2.0  # the IMU's own tilt error, 0.5 deg per axis (1 sigma)
    assert e["estimator"] == "kalman"


@pytest.mark.slow
@pytest.mark.parametrize("noise", [{"joint_pos_noise": 0.03}, {"euler_noise": 0.018}])
def test_the_walker_walks_on_eco_level_sensor_noise(noise):
    """ECO's training noise on the encoders' positions (0.03 rad) or on the IMU's orientation
    (0.018 rad), on top of the datasheet sensors: the read-out filters hold the walker up for 10 s
    (without them, estimator.filter_sensors=False, it fell at seeds 0, 1 and 2 within 10 s: 9.86,
    8.86, 4.47 s and 2.35, 8.07, 2.57 s on the fault bench) and the estimate stays near the truth."""
    from eco_mpc.runner import CommandEvent, run_controller

    sim = SimConfig(sensors=SensorConfig(**noise))
    s = run_controller(make_controller("mpc"), 10.0, seed=1, sim_config=sim, commands=[CommandEvent(0.0, 0.1)],
                       window_start_s=5.0, record=False).summary
    assert s["fell"] is False
    assert s["mean_speed_mps"] == pytest.approx(0.1, abs=0.01)
    assert s["estimation"]["tilt_deg_rms"] < 2.0
