"""Every task's Jacobian and drift against finite differences along pinocchio.integrate."""

from __future__ import annotations

import numpy as np
import pytest

from models import bruce_data as bd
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


def _target_at_current(task, kin):
    """Targets equal to the current task quantity, so that d e = J dq exactly at the test point."""
    if isinstance(task, LinearMomentumTask):
        task.set_target(kin, kin.com + np.array([0.01, -0.02, 0.03]))
    elif isinstance(task, BaseOrientationTask):
        task.set_target(kin.base_rotation().copy())
    elif isinstance(task, SwingAnklePositionTask):
        task.set_target(kin.frame_placement(task.frame).translation + 0.05)
    elif isinstance(task, SwingFootOrientationTask):
        task.rot_des = kin.frame_placement(task.frame).rotation.copy()
    elif isinstance(task, JointPostureTask):
        task.set_target(np.full(bd.N_JOINTS, 0.1))


def _contact_error(kin):
    """ContactPointsTask has no error; its task quantity is the stacked contact point positions."""
    return kin.contact_pos.ravel().copy()


@pytest.mark.parametrize("seed", [0, 1])
def test_task_jacobians_match_finite_differences(robot, make_random_state, seed):
    rng = np.random.default_rng(seed)
    q, v = make_random_state(rng)
    kin = _kin_at(robot, q, v)
    dq = rng.normal(0.0, 1.0, robot.nv)
    q_plus = robot.integrate(q, EPS * dq)
    q_minus = robot.integrate(q, -EPS * dq)
    kin_p, kin_m = _kin_at(robot, q_plus, v), _kin_at(robot, q_minus, v)
    for task in _tasks(kin):
        _target_at_current(task, kin)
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


@pytest.mark.parametrize("seed", [2, 3])
def test_task_drifts_match_finite_differences(robot, make_random_state, seed):
    """Jdot v = d/dt (J(q(t)) v) along q(t) = q (+) t v with v constant."""
    rng = np.random.default_rng(seed)
    q, v = make_random_state(rng)
    kin = _kin_at(robot, q, v)
    kin_p = _kin_at(robot, robot.integrate(q, EPS * v), v)
    kin_m = _kin_at(robot, robot.integrate(q, -EPS * v), v)
    tasks = _tasks(kin) + [AngularMomentumTask()]
    for task in tasks:
        drift = task.compute_drift(kin).copy()
        fd = (task.compute_jacobian(kin_p) @ v - task.compute_jacobian(kin_m) @ v) / (2 * EPS)
        scale = max(1.0, float(np.max(np.abs(fd))))
        np.testing.assert_allclose(drift, fd, rtol=1e-5, atol=1e-6 * scale, err_msg=task.name)


def test_orientation_error_is_rotation_from_target(robot, standing_q):
    """A base pitched by +0.1 rad about its y axis reads e = (0, 0.1, 0); the PD pushes it back."""
    from wbc.tasks import rot_z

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
