"""PinocchioRobot.configuration: the one-concatenation form against the slot-by-slot one."""

import numpy as np

from models.pinocchio_robot import PinocchioRobot


def test_concatenated_configuration_is_bitwise_the_slotwise_one():
    robot = PinocchioRobot()
    assert robot._q_order is not None  # BRUCE's joints fill q[7:] and v[6:]
    rng = np.random.default_rng(0)
    for _ in range(200):
        args = (rng.normal(size=3), rng.normal(size=4), rng.normal(size=16), rng.normal(size=3),
                rng.normal(size=3), rng.normal(size=16))
        fast = robot.configuration(*args)
        order = robot._q_order
        robot._q_order = None  # the general form
        try:
            slow = robot.configuration(*args)
        finally:
            robot._q_order = order
        for a, b in zip(fast, slow):
            np.testing.assert_array_equal(a, b)


def test_configuration_places_the_joints_by_name_and_rotates_the_velocity():
    robot = PinocchioRobot()
    qj, qd = np.arange(16.0), 100.0 + np.arange(16.0)
    c, s = np.cos(0.25), np.sin(0.25)  # a half-angle of 0.5 rad about z
    q, v = robot.configuration((1.0, 2.0, 3.0), (c, 0.0, 0.0, s), qj, (1.0, 0.0, 0.0), (0.0, 0.0, 0.3), qd)
    np.testing.assert_array_equal(q[:3], [1.0, 2.0, 3.0])
    np.testing.assert_allclose(q[3:7], [0.0, 0.0, s, c])  # Pinocchio's (x, y, z, w)
    np.testing.assert_array_equal(q[robot.q_index], qj)
    np.testing.assert_array_equal(v[robot.v_index], qd)
    # the world velocity (1, 0, 0) in the body frame of a base turned by 0.5 rad
    np.testing.assert_allclose(v[:3], [np.cos(0.5), -np.sin(0.5), 0.0], atol=1e-15)
    np.testing.assert_array_equal(v[3:6], [0.0, 0.0, 0.3])
    # without velocities the base twist is zero
    q2, v2 = robot.configuration((1.0, 2.0, 3.0), (c, 0.0, 0.0, s), qj)
    np.testing.assert_array_equal(q2, q)
    assert not v2.any()
