"""The motor map and the torque envelope of the reference, by hand."""

import numpy as np

from models.actuation import (MOTOR_MAP, joint_to_motor_torque, joint_to_motor_velocity,
                              joint_torque_bounds, saturate_motor_torque, torque_envelope)


def test_right_leg_motor_map_by_hand():
    b = np.array([0.1, 0.4, 0.2, 0.3, -0.1])
    q = MOTOR_MAP[5:, 5:] @ b
    np.testing.assert_allclose(q, [-0.1, (0.4 - 0.2) / 2, -(0.4 + 0.2) / 2, -0.3, 0.3 - 0.1])


def test_envelope_rows_match_the_reference_inequalities():
    g, h = torque_envelope()
    rng = np.random.default_rng(0)
    for _ in range(2000):
        tau = rng.uniform(-25, 25, 10)
        inside = np.all(g @ tau <= h + 1e-12)
        ok = True
        for leg in (tau[:5], tau[5:]):
            yaw, pitch, roll, knee, ankle = leg
            ok &= abs(yaw) <= 10.5 and abs(pitch - roll) <= 21 and abs(pitch + roll) <= 21
            ok &= abs(ankle) <= 10.5 and abs(ankle - knee) <= 10.5
        assert inside == ok


def test_saturation_clips_motor_torques_and_keeps_feasible_ones():
    tau_ok = np.array([5.0, 10.0, 5.0, -8.0, 2.0] * 2)
    np.testing.assert_allclose(saturate_motor_torque(tau_ok), tau_ok)
    tau_big = np.array([20.0, 30.0, 0.0, 0.0, 15.0] * 2)
    sat = saturate_motor_torque(tau_big)
    assert np.all(np.abs(joint_to_motor_torque(sat)) <= 10.5 + 1e-9)
    assert sat[0] == 10.5 and sat[1] == 21.0


def test_power_is_the_same_in_joint_and_motor_space():
    rng = np.random.default_rng(1)
    tau, qdot = rng.normal(size=10), rng.normal(size=10)
    assert np.dot(tau, qdot) == __import__("pytest").approx(
        np.dot(joint_to_motor_torque(tau), joint_to_motor_velocity(qdot)))


def test_single_joint_bounds():
    b = joint_torque_bounds()
    np.testing.assert_allclose(b[:5], [10.5, 21, 21, 10.5, 10.5])
