"""The posture task with a moving reference (rate and acceleration feed-forward) and per-joint weights
set by the targets: what a tracked gait asks of the whole-body QP."""

import numpy as np
import pytest

from models import bruce_data as bd
from wbc.controller import WholeBodyController
from wbc.kinematics import WBCKinematics
from wbc.targets import WBCTargets
from wbc.tasks import JointPostureTask


def test_posture_feed_forward_reaches_the_task(robot, standing_q):
    """a_des = qdd_ref + Kp (q_ref - q) + Kd (qd_ref - qdot), by hand at a state with joint rates."""
    kin = WBCKinematics(robot)
    v = np.zeros(robot.nv)
    v[kin.v_index[3]] = 0.2           # the left knee moving
    kin.update(standing_q, v)
    task = JointPostureTask("posture", range(10), kin, kp=100.0, kd=20.0, weight=1.0)
    ref, vel, acc = bd.POSES["vendor_stance"].copy(), np.zeros(16), np.zeros(16)
    ref[3], vel[3], acc[3] = -0.8, 0.5, 2.0
    task.set_target(ref, vel, acc)
    q_knee = standing_q[kin.q_index[3]]
    assert task.desired_acceleration(kin)[3] == pytest.approx(2.0 + 100.0 * (-0.8 - q_knee) + 20.0 * (0.5 - 0.2))
    task.set_target(ref)   # a held posture again: no feed-forward left over
    assert task.desired_acceleration(kin)[3] == pytest.approx(100.0 * (-0.8 - q_knee) - 20.0 * 0.2)


def _targets(robot, q, **extra):
    kin = WBCKinematics(robot)
    kin.update(q, np.zeros(robot.nv))
    return WBCTargets(contact=np.ones(4, dtype=bool), com=kin.com.copy(), posture=bd.POSES["vendor_stance"].copy(),
                      **extra)


def test_targets_set_the_posture_weights_per_joint_and_the_default_returns(robot, standing_q):
    wbc = WholeBodyController(robot)
    v = np.zeros(robot.nv)
    weights = np.r_[np.full(5, 0.5), np.full(5, 2.0)]
    assert wbc.solve(standing_q, v, _targets(robot, standing_q, posture_weight=weights)).ok
    np.testing.assert_array_equal(wbc.posture.weight, weights)
    assert wbc.solve(standing_q, v, _targets(robot, standing_q)).ok
    np.testing.assert_array_equal(wbc.posture.weight, np.full(10, wbc.config.w_posture))


def test_posture_reference_rates_move_the_joints_the_qp_gives(robot, standing_q):
    """With a heavy posture task, the QP's knee acceleration follows the reference's feed-forward."""
    from wbc.config import WBCConfig

    wbc = WholeBodyController(robot, WBCConfig(w_posture=100.0))
    v = np.zeros(robot.nv)
    acc = np.zeros(16)
    base = wbc.solve(standing_q, v, _targets(robot, standing_q)).qddot[3]
    acc[3] = 5.0
    pushed = wbc.solve(standing_q, v, _targets(robot, standing_q, posture_acc=acc, posture_vel=np.zeros(16))).qddot[3]
    assert pushed - base > 1.0


def test_bad_shapes_are_named(robot, standing_q):
    with pytest.raises(ValueError, match="posture_weight"):
        _targets(robot, standing_q, posture_weight=np.ones(3)).check_shapes()
    with pytest.raises(ValueError, match="posture_vel"):
        _targets(robot, standing_q, posture_vel=np.ones(10)).check_shapes()
