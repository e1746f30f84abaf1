"""Push survival is walking again, not merely standing: the recovery monitor on hand-made gaits."""

from __future__ import annotations

import numpy as np

from eco_mpc.bench.recovery import RecoveryMonitor
from eco_mpc.state import GroundTruth


def _gait(speed, step_period, seconds=3.0, heading=0.0):
    """Ground truths of a robot moving at ``speed`` along ``heading``, alternating feet every
    ``step_period`` seconds (None: both feet down throughout)."""
    out = []
    q = np.array([np.cos(heading / 2), 0.0, 0.0, np.sin(heading / 2)])
    for k in range(int(seconds * 1000)):
        t = k * 0.001
        if step_period is None:
            contact = np.ones(4, bool)
        else:
            left = int(t / step_period) % 2 == 0
            contact = np.array([left, left, not left, not left])
        out.append(GroundTruth(t=t, q=np.zeros(16), qdot=np.zeros(16), base_pos=np.zeros(3), base_quat=q,
                               base_lin_vel=speed * np.array([np.cos(heading), np.sin(heading), 0.0]),
                               base_ang_vel=np.zeros(3), contact=contact, contact_force=np.zeros((4, 3)),
                               tau=np.zeros(16)))
    return out


def _judge(truths, cmd):
    m = RecoveryMonitor(cmd, window_end_s=truths[-1].t)
    for s in truths:
        m.update(s)
    return m


def test_stepping_at_the_command_is_walking_again_in_any_heading():
    m = _judge(_gait(0.1, 0.28, heading=2.5), 0.1)
    assert m.verdict() == (True, None)
    assert abs(m.speed - 0.1) < 1e-9 and m.touchdowns >= 4


def test_standing_still_after_a_push_is_not_a_recovery():
    ok, why = _judge(_gait(0.0, None), 0.1).verdict()
    assert not ok and "stopped walking" in why


def test_stepping_in_place_is_not_walking_at_the_command():
    ok, why = _judge(_gait(0.02, 0.28), 0.1).verdict()
    assert not ok and "not walking at the command" in why
    assert _judge(_gait(0.06, 0.28), 0.1).verdict()[0]  # within 50 %


def test_a_standing_push_only_asks_for_no_fall():
    assert _judge(_gait(0.0, None), 0.0).verdict() == (True, None)
