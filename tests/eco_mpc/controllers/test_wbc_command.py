"""The adapter from a whole-body QP solution to an actuator command."""

import numpy as np

from eco_mpc.controllers.wbc_command import wbc_command
from eco_mpc.simulator import Simulator
from models import bruce_data as bd
from models.pinocchio_robot import PinocchioRobot
from wbc.config import JointFeedbackConfig
from wbc.controller import WholeBodyController
from wbc.feedback import JointFeedback
from wbc.targets import WBCTargets


def test_command_carries_qp_torques_and_optional_joint_pd():
    robot = PinocchioRobot()
    state = Simulator().reset("vendor_stance", seed=0)
    q, v = robot.from_state(state)
    wbc = WholeBodyController(robot)
    wbc.kin.update(q, v)
    targets = WBCTargets(contact=np.ones(4, dtype=bool), com=wbc.kin.com.copy(), posture=bd.POSES["vendor_stance"])
    sol = wbc.solve(q, v, targets)
    assert sol.ok
    np.testing.assert_array_equal(sol.qddot, sol.vdot[robot.v_index])
    for feedback in (None, JointFeedback(JointFeedbackConfig())):  # none, or one with zero gains
        cmd = wbc_command(sol, state.q, state.qdot, feedback)
        np.testing.assert_array_equal(cmd.tau_ff, sol.tau)
        assert cmd.kp is None and cmd.q_des is None and not cmd.command_arms
    fb = JointFeedback(JointFeedbackConfig(kp=3.0, kd=0.1, leak=0.0, dt=0.001))
    cmd = wbc_command(sol, state.q, state.qdot, fb)
    # one tick of integration from the measured state: qdot_des = qdot + qddot dt, q_des = q + qdot_des dt
    np.testing.assert_array_equal(cmd.tau_ff, sol.tau)
    np.testing.assert_allclose(cmd.qdot_des, state.qdot + 0.001 * sol.qddot)
    np.testing.assert_allclose(cmd.q_des, state.q + 0.001 * cmd.qdot_des)
    np.testing.assert_array_equal(cmd.kp[:10], 3.0)
    np.testing.assert_array_equal(cmd.kp[10:], 0.0)
