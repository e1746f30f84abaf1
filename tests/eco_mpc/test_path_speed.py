"""Speed along the path: the per-tick projection on the instantaneous heading, right for any turn."""

import math

import numpy as np
import pytest

from eco_mpc.registry import make_controller
from eco_mpc.runner import run_controller
from eco_mpc.simulator import Push
from eco_mpc.verdict import PathMeter


def circle(v: float, vy: float, yaw_rate: float, duration: float, dt: float = 0.001) -> PathMeter:
    """A base moving at (v forward, vy left) in its heading frame while turning at yaw_rate."""
    meter = PathMeter(dt)
    for k in range(int(round(duration / dt))):
        yaw = yaw_rate * (k + 1) * dt
        c, s = math.cos(yaw), math.sin(yaw)
        meter.update(np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]),
                     np.array([c * v - s * vy, s * v + c * vy, 0.0]))
    return meter


@pytest.mark.parametrize("yaw_rate", [0.3, -0.3])
def test_a_turn_past_180_degrees_keeps_its_speed(yaw_rate):
    # 15 s at 0.3 rad/s: 258 degrees of turn, the chord along the mean heading would read backward
    meter = circle(0.1, 0.02, yaw_rate, 15.0)
    assert math.degrees(abs(yaw_rate) * 15.0) > 180.0
    assert meter.forward_m / 15.0 == pytest.approx(0.1, rel=1e-9)
    assert meter.lateral_m / 15.0 == pytest.approx(0.02, rel=1e-9)


def test_full_turns_and_straight_lines():
    meter = circle(0.2, 0.0, 2 * math.pi / 5.0, 12.5)  # two and a half turns
    assert meter.forward_m == pytest.approx(2.5, rel=1e-9) and abs(meter.lateral_m) < 1e-9
    back = circle(-0.15, 0.0, 0.0, 4.0)
    assert back.forward_m == pytest.approx(-0.6) and back.steps == 4000


def test_the_drift_reference_is_the_mean_heading_not_one_instant_of_the_sway():
    """A base walking straight along 0.3 rad while its heading sways +-0.5 deg with each 0.56 s
    gait cycle: the reference heading is within the average's residue of 0.3 rad (at most
    A P / (pi T) = 1.6 mrad over the first 1 s), where one instant can be 8.7 mrad off."""
    dt, sway, period, yaw0 = 0.001, math.radians(0.5), 0.56, 0.3
    meter = PathMeter(dt)
    for k in range(5000):
        t = (k + 1) * dt
        yaw = yaw0 + sway * math.sin(2 * math.pi * (t / period + 0.25))  # starts at a sway peak
        meter.update(np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]),
                     np.array([0.1 * math.cos(yaw0), 0.1 * math.sin(yaw0), 0.0]))
    assert abs(meter.reference_heading - yaw0) < sway * period / (math.pi * PathMeter.reference_s)
    assert PathMeter(dt).reference_heading is None


def test_runner_reports_path_speed_and_lateral_speed():
    # a sideways shove on a standing robot that also turns it a little: the runner's figures are the
    # per-tick projections of the recorded ground truth, from the window start on
    r = run_controller(make_controller("stand"), 0.6, pushes=[Push.from_direction(0.1, 0.1, 20.0, 90.0)],
                       window_start_s=0.2)
    s, tr = r.summary, r.trajectory
    w = tr["t"] > 0.2 + 1e-9
    q, v = tr["base_quat"][w], tr["base_lin_vel"][w]
    yaw = np.arctan2(2 * (q[:, 0] * q[:, 3] + q[:, 1] * q[:, 2]), 1 - 2 * (q[:, 2] ** 2 + q[:, 3] ** 2))
    forward = np.sum(np.cos(yaw) * v[:, 0] + np.sin(yaw) * v[:, 1]) * 0.001
    lateral = np.sum(np.cos(yaw) * v[:, 1] - np.sin(yaw) * v[:, 0]) * 0.001
    assert s["path_distance_m"] == pytest.approx(forward, abs=1e-12)
    assert s["mean_speed_mps"] == pytest.approx(forward / 0.4)
    assert s["mean_lateral_speed_mps"] == pytest.approx(lateral / 0.4)
    assert s["mean_lateral_speed_mps"] > 0.2  # shoved to the left


@pytest.mark.slow
@pytest.mark.parametrize("yaw_rate", [0.3, -0.3])
def test_the_walker_turning_past_180_degrees_reports_its_speed_and_cot(yaw_rate):
    from eco_mpc.runner import CommandEvent

    r = run_controller(make_controller("mpc"), 14.0, commands=[CommandEvent(0.0, 0.1, 0.0, yaw_rate)],
                       window_start_s=2.0, record=False)
    s = r.summary
    assert not s["fell"] and abs(s["yaw_change_deg"]) > 200.0
    assert s["mean_speed_mps"] == pytest.approx(0.1, rel=0.3) and s["cot"] is not None
