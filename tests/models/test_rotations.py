"""The float forms of the rotation toolkit against the Pinocchio calls they stand in for."""

import math

import numpy as np
import pinocchio as pin

from models.rotations import quat_wxyz_to_matrix, yaw_of_matrix, yaw_of_quat


def _random_rotations(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    for i in range(n):
        if i % 2:
            # near-level bodies at any heading, as the walker's feet and base are
            yield pin.rpy.rpyToMatrix(*(rng.normal(size=3) * [0.05, 0.05, 2.0]))
        else:
            # any rotation, pitch beyond +-90 deg included
            yield pin.exp3(rng.normal(size=3) * 1.5)


def test_yaw_of_matrix_is_bitwise_pinocchios_yaw():
    for rot in _random_rotations(20000):
        assert yaw_of_matrix(rot) == float(pin.rpy.matrixToRpy(rot)[2])


def test_yaw_of_matrix_hand_cases():
    for yaw in (0.0, 0.3, -0.3, 2.9, -2.9, math.pi / 2, -math.pi / 2):
        assert abs(yaw_of_matrix(pin.rpy.rpyToMatrix(0.0, 0.0, yaw)) - yaw) < 1e-15
    # a heading of pi comes out as +pi (the range is (-pi, pi])
    assert abs(yaw_of_matrix(pin.rpy.rpyToMatrix(0.0, 0.0, math.pi)) - math.pi) < 1e-15
    # lists are accepted like arrays
    assert yaw_of_matrix(np.eye(3).tolist()) == 0.0


def test_quaternion_helpers_take_arrays_and_sequences_alike():
    q = np.array([0.9, 0.1, -0.2, 0.3])
    np.testing.assert_array_equal(quat_wxyz_to_matrix(q), quat_wxyz_to_matrix(tuple(q.tolist())))
    rot = quat_wxyz_to_matrix(q)
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-15)
    assert yaw_of_quat(q) == yaw_of_matrix(rot)
