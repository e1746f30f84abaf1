"""The one fall rule: each reason by hand, one reason per fall in a fixed order, N robots at once, and
the rate at which the bench's monitor checks it."""

import math

import numpy as np
import pytest

from eco_mpc.falls import (FALL_CHECK_STEPS, FALL_REASONS, FallMonitor, describe_fall, detect_fall, fall_flags,
                           fall_reason)

H = 0.42  # nominal base height (m); the rule's line is at 0.6 x 0.42 = 0.252 m
UPRIGHT = (1.0, 0.0, 0.0, 0.0)


def _tilted(deg, axis=(1.0, 0.0, 0.0), scale=1.0):
    a = math.radians(deg) / 2
    return tuple(scale * v for v in (math.cos(a), *(math.sin(a) * np.asarray(axis) / np.linalg.norm(axis))))


def test_each_reason_by_hand():
    assert fall_reason((0.0, 0.0, 0.3), UPRIGHT, False, H) is None
    assert fall_reason((0.0, 0.0, 0.2), UPRIGHT, False, H) == "base height 0.200 m < 0.6 x 0.420 m"
    assert fall_reason((0.0, 0.0, 0.252001), UPRIGHT, False, H) is None
    assert fall_reason((0.0, 0.0, 0.3), _tilted(50.1), False, H) == "tilt 50.1 deg > 45 deg"
    # the tilt of the base z axis: about x and y count, about z (yaw) does not; any quaternion norm
    assert fall_reason((0.0, 0.0, 0.3), _tilted(46.0, (1.0, 1.0, 0.0), scale=3.0), False, H).startswith("tilt 46.0")
    assert fall_reason((0.0, 0.0, 0.3), _tilted(44.0, (0.0, 1.0, 0.0)), False, H) is None
    assert fall_reason((0.0, 0.0, 0.3), _tilted(170.0, (0.0, 0.0, 1.0)), False, H) is None
    assert fall_reason((0.0, 0.0, 0.3), UPRIGHT, True, H) == "non-foot contact with the floor"
    assert fall_reason((0.0, np.nan, 0.3), UPRIGHT, False, H) == "non-finite state"
    assert fall_reason((0.0, 0.0, 0.3), (np.inf, 0.0, 0.0, 0.0), False, H) == "non-finite state"
    assert fall_reason((0.0, 0.0, 0.3), (0.0, 0.0, 0.0, 0.0), False, H) == "non-finite state"


def test_one_reason_per_fall_in_order_for_n_robots():
    pos = np.array([[0, 0, 0.3], [0, 0, 0.2], [0, 0, 0.3], [0, 0, 0.3], [0, 0, 0.1], [0, 0, 0.3], [np.nan, 0, 0.1]])
    quat = np.array([UPRIGHT, UPRIGHT, _tilted(60.0), UPRIGHT, _tilted(80.0), _tilted(60.0), _tilted(60.0)])
    non_foot = np.array([False, False, False, True, True, True, True])
    nominal = np.full(7, H)
    fell, reasons = fall_flags(pos, quat, non_foot, nominal)
    assert tuple(reasons) == FALL_REASONS
    np.testing.assert_array_equal(fell, [False, True, True, True, True, True, True])
    first = [next((k for k in FALL_REASONS if reasons[k][i]), None) for i in range(7)]
    assert first == [None, "height", "tilt", "non_foot_contact", "height", "tilt", "non_finite"]
    assert sum(v.astype(int) for v in reasons.values()).max() == 1  # exclusive
    # a scalar nominal height, and row by row the same as the batch
    fell_s, _ = fall_flags(pos, quat, non_foot, H)
    np.testing.assert_array_equal(fell_s, fell)
    for i in range(7):
        expected = None if first[i] is None else describe_fall(first[i], pos[i], quat[i], H)
        assert fall_reason(pos[i], quat[i], non_foot[i], H) == expected
    # each env its own nominal height
    fell_h, reasons_h = fall_flags(pos[:2], quat[:2], non_foot[:2], np.array([0.6, 0.3]))
    np.testing.assert_array_equal(reasons_h["height"], [True, False])


def test_detect_fall_reads_a_robot_state():
    class State:
        base_pos, base_quat, non_foot_contact = np.array([0.0, 0.0, 0.2]), np.array(UPRIGHT), False

    assert detect_fall(State(), H).startswith("base height 0.200 m")
    with pytest.raises(ValueError, match="unknown fall reason"):
        describe_fall("slipped", State.base_pos, State.base_quat, H)


def test_the_monitor_checks_every_policy_step_from_the_reset():
    assert FALL_CHECK_STEPS == 10
    mon = FallMonitor(H)
    low = (0.0, 0.0, 0.1)
    # fallen from physics step 13 on: seen after step 20, the second policy step, not before
    seen = {k: mon.update(k, low if k >= 13 else (0, 0, 0.3), UPRIGHT, False) for k in range(1, 31)}
    assert [k for k, r in seen.items() if r is not None] == [20, 30]
    assert seen[20] == "base height 0.100 m < 0.6 x 0.420 m"
    assert [k for k in range(1, 31) if mon.due(k)] == [10, 20, 30]
    # a touch shorter than a period between two checks is not a fall, as in training
    assert all(mon.update(k, (0, 0, 0.3), UPRIGHT, 11 <= k <= 19) is None for k in range(1, 31))
    every_ms = FallMonitor(H, period_steps=1)
    assert every_ms.update(13, low, UPRIGHT, False) is not None
    for bad in (0, -10, 2.5, True):
        with pytest.raises(ValueError, match="period_steps"):
            FallMonitor(H, period_steps=bad)
