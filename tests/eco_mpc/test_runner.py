"""Summary arithmetic of the runner, by hand."""

import math

import pytest

from eco_mpc.runner import CommandEvent
from eco_mpc.verdict import _commanded_integral, _commanded_yaw_deg, yaw_of


def test_commanded_integrals_with_a_stop_in_between():
    events = [CommandEvent(0.0, 0.1, 0.02, 0.1), CommandEvent(2.0, stop=True), CommandEvent(3.0, 0.1, 0.0, 0.2)]
    # yaw over [1, 4]: 0.1 x 1 s + stop 1 s + 0.2 x 1 s
    assert _commanded_integral(events, 1.0, 4.0, "yaw_rate") == pytest.approx(0.3)
    assert _commanded_integral(events, 0.0, 5.0, "vy") == pytest.approx(0.04)
    assert _commanded_yaw_deg(events, 4.0) == pytest.approx(math.degrees(0.2 + 0.2))


def test_yaw_of_a_quaternion():
    a = 0.7
    assert yaw_of((math.cos(a / 2), 0.0, 0.0, math.sin(a / 2))) == pytest.approx(a)


def test_estimation_error_scores_tilt_and_heading_by_hand():
    import numpy as np

    from eco_mpc.sensors import perturb_quat
    from eco_mpc.verdict import _tilt_yaw_error_deg

    level = np.array([1.0, 0.0, 0.0, 0.0])
    rolled = perturb_quat(level, np.array([0.1, 0.0, 0.0]))
    assert _tilt_yaw_error_deg(rolled, level) == pytest.approx((math.degrees(0.1), 0.0), abs=1e-9)
    turned = perturb_quat(level, np.array([0.0, 0.0, -0.3]))
    assert _tilt_yaw_error_deg(turned, level) == pytest.approx((0.0, math.degrees(0.3)), abs=1e-9)
    # headings wrap: 179 deg against -179 deg is 2 deg apart
    a = np.array([math.cos(math.radians(179) / 2), 0, 0, math.sin(math.radians(179) / 2)])
    b = np.array([math.cos(math.radians(-179) / 2), 0, 0, math.sin(math.radians(-179) / 2)])
    assert _tilt_yaw_error_deg(a, b)[1] == pytest.approx(2.0, abs=1e-9)
