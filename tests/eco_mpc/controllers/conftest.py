"""Shared fixtures of the controller tests."""

from __future__ import annotations

import pytest

from models.pinocchio_robot import PinocchioRobot


@pytest.fixture(scope="session")
def robot():
    return PinocchioRobot()
