"""Shared fixtures of the whole-body controller tests: the Pinocchio model and standing states."""

from __future__ import annotations

import numpy as np
import pytest

from models import bruce_data as bd
from models.pinocchio_robot import PinocchioRobot


@pytest.fixture(scope="session")
def robot():
    return PinocchioRobot()


def standing_configuration(robot, pose: str = "vendor_stance") -> np.ndarray:
    """q with the base upright and the lowest contact point exactly on the floor (z = 0)."""
    from wbc.kinematics import WBCKinematics

    q, v = robot.configuration([0.0, 0.0, 0.45], [1.0, 0.0, 0.0, 0.0], bd.POSES[pose])
    kin = WBCKinematics(robot)
    kin.update(q, v)
    q[2] -= kin.contact_pos[:, 2].min()
    return q


def random_state(robot, rng: np.random.Generator, scale: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    """A random configuration near the stance pose (base tilted, joints moved) and a random velocity."""
    pin = robot.pin
    q0 = standing_configuration(robot)
    q = pin.integrate(robot.model, q0, rng.normal(0.0, scale, robot.nv))
    v = rng.normal(0.0, 1.0, robot.nv)
    return q, v


@pytest.fixture(scope="session")
def standing_q(robot):
    return standing_configuration(robot)


@pytest.fixture
def make_random_state(robot):
    """Factory: make_random_state(rng, scale) -> (q, v)."""
    return lambda rng, scale=0.3: random_state(robot, rng, scale)
