"""Every task's Jacobian and drift against finite differences along pinocchio.integrate, at random
targets (the task errors far from zero: the orientation Jacobians are exact, not small-angle)."""

from __future__ import annotations

import numpy as np
import pytest

from models import bruce_data as bd
from models.rotations import exp3, log3_drift, rot_z
from wbc.kinematics import WBCKinematics
from wbc.tasks import (AngularMomentumTask, BaseOrientationTask, ContactPointsTask, JointPostureTask,
                       LinearMomentumTask, SwingAnklePositionTask, SwingFootOrientationTask)

EPS = 1e-6


def _kin_at(robot, q, v):
    kin = WBCKinematics(robot)
    kin.update(q, v)
    return kin


def _tasks(kin):
    return [
        LinearMomentumTask(),
        BaseOrientationTask(nv=kin.nv),
        ContactPointsTask(),
        SwingAnklePositionTask("l"),
        SwingAnklePositionTask("r"),
        SwingFootOrientationTask("l"),
        SwingFootOrientationTask("r"),
        JointPostureTask("posture", range(bd.N_JOINTS), kin),
    ]


def _random_target(task, kin, rng):
    """Targets away from the current task quantity: rotations 0.2-0.8 rad off, positions cm off."""
    if isinstance(task, LinearMomentumTask):
        task.set_target(kin, kin.com + rng.normal(0.0, 0.03, 3))
    elif isinstance(task, BaseOrientationTask):
        task.set_target(kin.base_rotation() @ exp3(_rotvec(rng)), rng.normal(0.0, 0.5, 3))
    elif isinstance(task, SwingAnklePositionTask):
        task.set_target(kin.frame_placement(task.frame).translation + rng.normal(0.0, 0.05, 3))
    elif isinstance(task, SwingFootOrientationTask):
        task.set_target(rng.uniform(-np.pi, np.pi), rng.normal(0.0, 0.5))
    elif isinstance(task, JointPostureTask):
        task.set_target(rng.normal(0.0, 0.5, bd.N_JOINTS))


def _rotvec(rng) -> np.ndarray:
    axis = rng.normal(size=3)
    return rng.uniform(0.2, 0.8) * axis / np.linalg.norm(axis)


def _contact_error(kin):
    """ContactPointsTask has no error; its task quantity is the stacked contact point positions."""
    return kin.contact_pos.ravel().copy()


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_task_jacobians_match_finite_differences(robot, make_random_state, seed):
    rng = np.random.default_rng(seed)
    q, v = make_random_state(rng)
    kin = _kin_at(robot, q, v)
    dq = rng.normal(0.0, 1.0, robot.nv)
    q_plus = robot.integrate(q, EPS * dq)
    q_minus = robot.integrate(q, -EPS * dq)
    kin_p, kin_m = _kin_at(robot, q_plus, v), _kin_at(robot, q_minus, v)
    for task in _tasks(kin):
        _random_target(task, kin, rng)
        jac = task.compute_jacobian(kin).copy()
        if isinstance(task, ContactPointsTask):
            fd = (_contact_error(kin_p) - _contact_error(kin_m)) / (2 * EPS)
        else:
            fd = (task.compute_error(kin_p) - task.compute_error(kin_m)) / (2 * EPS)
        np.testing.assert_allclose(jac @ dq, fd, rtol=1e-5, atol=1e-6, err_msg=task.name)


def test_momentum_jacobians_give_pinocchio_momentum(robot, make_random_state):
    """J v of the momentum tasks is the centroidal momentum (linear = m cdot)."""
    q, v = make_random_state(np.random.default_rng(5))
    kin = _kin_at(robot, q, v)
    lin = LinearMomentumTask().compute_jacobian(kin) @ v
    ang = AngularMomentumTask().compute_jacobian(kin) @ v
    np.testing.assert_allclose(lin, kin.mass * kin.vcom, atol=1e-10)
    pin = robot.pin
    data = robot.model.createData()
    hg = pin.computeCentroidalMomentum(robot.model, data, q, v)
    np.testing.assert_allclose(ang, hg.angular, atol=1e-10)
    np.testing.assert_allclose(lin, hg.linear, atol=1e-10)


@pytest.mark.parametrize("seed", [4, 5, 6])
def test_task_drifts_match_finite_differences(robot, make_random_state, seed):
    """Jdot v = d/dt (J(q(t)) v) along q(t) = q (+) t v with v constant, at random targets."""
    rng = np.random.default_rng(seed)
    q, v = make_random_state(rng)
    kin = _kin_at(robot, q, v)
    kin_p = _kin_at(robot, robot.integrate(q, EPS * v), v)
    kin_m = _kin_at(robot, robot.integrate(q, -EPS * v), v)
    tasks = _tasks(kin) + [AngularMomentumTask()]
    for task in tasks:
        _random_target(task, kin, rng)
        drift = task.compute_drift(kin).copy()
        fd = (task.compute_jacobian(kin_p) @ v - task.compute_jacobian(kin_m) @ v) / (2 * EPS)
        scale = max(1.0, float(np.max(np.abs(fd))))
        np.testing.assert_allclose(drift, fd, rtol=1e-5, atol=1e-6 * scale, err_msg=task.name)


def test_orientation_error_is_rotation_from_target(robot, standing_q):
    """A base pitched by +0.1 rad about its y axis reads e = (0, 0.1, 0); the PD pushes it back."""
    kin = WBCKinematics(robot)
    q = standing_q.copy()
    dv = np.zeros(robot.nv)
    dv[4] = 0.1
    q = robot.integrate(q, dv)
    kin.update(q, np.zeros(robot.nv))
    task = BaseOrientationTask(nv=robot.nv)
    task.set_target(rot_z(0.0))
    np.testing.assert_allclose(task.compute_error(kin), [0.0, 0.1, 0.0], atol=1e-9)
    assert task.desired_acceleration(kin)[1] == pytest.approx(-1000.0 * 0.1)


@pytest.mark.parametrize("seed", [7, 8])
def test_orientation_tasks_are_exact_at_large_errors(robot, make_random_state, seed):
    """At errors of 0.2-0.8 rad the error rate is J v to finite-difference precision (the
    small-angle map J = [0 I 0] would be off by about |e| / 2, 10-40 %)."""
    rng = np.random.default_rng(seed)
    q, v = make_random_state(rng)
    kin = _kin_at(robot, q, v)
    dt = 1e-7
    kin_p = _kin_at(robot, robot.integrate(q, dt * v), v)
    kin_m = _kin_at(robot, robot.integrate(q, -dt * v), v)
    task = BaseOrientationTask(nv=robot.nv)
    task.set_target(kin.base_rotation() @ exp3(_rotvec(rng)))
    rate = (task.compute_error(kin_p) - task.compute_error(kin_m)) / (2 * dt)
    np.testing.assert_allclose(task.compute_jacobian(kin) @ v, rate, rtol=1e-6, atol=1e-7)
    small_angle = v[3:6]
    assert np.linalg.norm(small_angle - rate) > 0.05 * np.linalg.norm(rate)


def test_log3_drift_is_continuous_through_small_angles():
    """The series below 1e-3 rad and Pinocchio's Hlog3 above it agree at the switch, and the term
    vanishes at the identity (where Pinocchio's Hlog3 is NaN)."""
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    w = np.array([0.5, -1.0, 2.0])
    below = log3_drift(exp3(0.999e-3 * axis), w) / 0.999e-3
    above = log3_drift(exp3(1.001e-3 * axis), w) / 1.001e-3
    np.testing.assert_allclose(below, above, rtol=1e-3)
    np.testing.assert_allclose(log3_drift(np.eye(3), w), 0.0, atol=1e-15)
    # the term is linear in the angle near the identity: (e x w) x w / 6
    np.testing.assert_allclose(log3_drift(exp3(1e-4 * axis), w), 10 * log3_drift(exp3(1e-5 * axis), w), rtol=1e-6)


@pytest.mark.parametrize("seed", [9, 10])
def test_write_terms_equal_the_compute_methods(robot, make_random_state, seed):
    """The assembler's fast path (write_terms into the stacked rows) and the compute_* methods
    give the same J, e and Jdot v."""
    rng = np.random.default_rng(seed)
    q, v = make_random_state(rng)
    kin = _kin_at(robot, q, v)
    for task in _tasks(kin) + [AngularMomentumTask()]:
        _random_target(task, kin, rng)
        jac, err, drift = np.zeros((task.dim, kin.nv)), np.zeros(task.dim), np.zeros(task.dim)
        task.setup_terms(jac, err, drift)
        task.write_terms(kin, jac, err, drift)
        np.testing.assert_allclose(jac, task.compute_jacobian(kin), atol=1e-12, err_msg=task.name)
        np.testing.assert_allclose(err, task.compute_error(kin), atol=1e-12, err_msg=task.name)
        np.testing.assert_allclose(drift, task.compute_drift(kin), atol=1e-9, err_msg=task.name)


@pytest.mark.parametrize("task_kind", ["base", "foot"])
def test_orientation_rate_toward_a_turning_target(robot, make_random_state, task_kind):
    """de/dt = J v - xdot_des exactly when the target turns at its angular velocity (its own axes)."""
    rng = np.random.default_rng(12)
    q, v = make_random_state(rng)
    kin = _kin_at(robot, q, v)
    if task_kind == "base":
        task = BaseOrientationTask(nv=robot.nv)
        rot0, w_d = kin.base_rotation() @ exp3(_rotvec(rng)), rng.normal(0.0, 1.0, 3)
        set_at = lambda dt: task.set_target(rot0 @ exp3(dt * w_d), w_d)  # noqa: E731
    else:
        task = SwingFootOrientationTask("l")
        yaw0, rate = 0.7, -1.3
        set_at = lambda dt: task.set_target(yaw0 + dt * rate, rate)  # noqa: E731
    set_at(0.0)
    dim = task.dim
    jac, err, drift = np.zeros((dim, kin.nv)), np.zeros(dim), np.zeros(dim)
    task.bind(np.zeros(dim), np.zeros(dim), np.zeros(dim), np.zeros(dim), np.zeros(dim))
    task.write_terms(kin, jac, err, drift)
    rate_model = jac @ v - task.xdot_des
    dt = 1e-7
    set_at(dt)
    e_p = task.compute_error(_kin_at(robot, robot.integrate(q, dt * v), v))
    set_at(-dt)
    e_m = task.compute_error(_kin_at(robot, robot.integrate(q, -dt * v), v))
    np.testing.assert_allclose(rate_model, (e_p - e_m) / (2 * dt), rtol=1e-5, atol=1e-6)
