"""Stance-foot slip detection (leg odometry against the IMU) and the walker's response to it: on a
slippery floor the swing foot lands where its horizontal motion has stopped."""

import dataclasses
import math

import numpy as np
import pytest

from eco_mpc.controllers.estimation import BaseKalmanFilter, EstimatorConfig
from eco_mpc.controllers.walker import MPCWalker, WalkerConfig
from eco_mpc.controllers.walker.slip import StanceSlipDetector
from eco_mpc.registry import make_controller
from eco_mpc.runner import CommandEvent, run_controller
from eco_mpc.simulator import SimConfig
from planners.swing import QuinticSwing

Z_GROUND = 0.03  # stance ankle z = the landing ankle's z on flat ground (m)
T_END = 0.28


def test_the_filter_reports_a_sliding_point_in_its_velocity_innovation():
    """Standing at rest, all four points planted; one tick in which the legs' kinematics say the
    points move at u = (0.1, -0.05) relative to the base (R (J qdot + w x r) = u), as when the feet
    slide: the innovation is e_v = -u - v = -u (v = 0 predicted), its 1-sigma sqrt(P_vv + r_vel / 4)
    with P_vv the predicted velocity variance."""
    cfg = EstimatorConfig()
    kf = BaseKalmanFilter(cfg, dt=0.001)
    points = np.array([[0.05, 0.07, 0.0], [-0.035, 0.07, 0.0], [0.05, -0.07, 0.0], [-0.035, -0.07, 0.0]])
    p = np.array([0.0, 0.0, 0.42])
    kf.reset(p, points)
    assert kf.velocity_innovation == (0.0, 0.0) and kf.velocity_innovation_std == math.inf
    kf.predict(np.zeros(3))
    p_vv = kf.P[1, 1]
    u = np.array([0.1, -0.05, 0.0])
    kf.correct(points - p, np.tile(u, (4, 1)), np.ones(4, bool))
    np.testing.assert_allclose(kf.velocity_innovation, [-0.1, 0.05], atol=1e-15)
    assert kf.velocity_innovation_std == pytest.approx(math.sqrt(p_vv + cfg.kin_vel_noise ** 2 / 4), rel=1e-12)
    kf.correct(points - p, np.zeros((4, 3)), np.zeros(4, bool))  # nothing planted: no test this tick
    assert kf.velocity_innovation == (0.0, 0.0) and kf.velocity_innovation_std == math.inf


def test_the_detector_measures_the_innovation_spread_and_tests_against_it():
    """100 tested ticks of innovations (+-0.04, +-0.02) m/s (x, y) while standing: median |e| per axis
    0.04 / 0.02, so the measured 1-sigma is 0.04 MAD_TO_SIGMA = 0.0593 m/s (the larger axis). With the
    filter's sqrt(d) = 0.01 (3 sigma: 0.03 m/s) a tick at |e| = 0.25 is then below 5 x 0.0593 = 0.297
    (no slip), one at |e| = 0.3 above it; before the window is full the filter's threshold alone
    applies. Standing ticks are measured, never tested."""
    from eco_mpc.controllers.sensor_filters import MAD_TO_SIGMA, WINDOW

    det = StanceSlipDetector(sigma=3.0, min_duration=0.001, settle=0.06, noise_sigma=5.0)
    assert det.update(0.07, (0.25, 0.0), 0.01)  # no measured spread yet: 0.25 > 3 x 0.01
    det.reset()
    for k in range(WINDOW):
        s = 1.0 if k % 2 else -1.0
        assert not det.update(0.07, (0.04 * s, 0.02 * s), 0.01, walking=False)
    assert det.noise_sigma == pytest.approx(0.04 * MAD_TO_SIGMA, rel=1e-12)
    assert not det.update(0.07, (0.0, 0.25), 0.01)
    assert not det.update(0.01, (0.0, 0.3), 0.01)  # inside the settle: neither measured nor tested
    assert det.update(0.07, (0.0, 0.3), 0.01)
    with pytest.raises(ValueError, match="noise_sigma"):
        StanceSlipDetector(sigma=3.0, min_duration=0.001, settle=0.0, noise_sigma=0.0)


def test_the_detector_needs_the_threshold_held_after_the_settle_and_latches():
    """k = 3, sqrt(d) = 0.02 m/s: the threshold is 0.06 m/s on |e|; (0.048, 0.036) has |e| = 0.06
    (not above), (0.05, 0.04) has 0.064 (above)."""
    det = StanceSlipDetector(sigma=3.0, min_duration=0.003, settle=0.06)
    above, at = (0.05, 0.04), (0.048, 0.036)
    assert not det.update(0.01, above, 0.02)  # inside the touchdown's settle
    assert not det.update(0.07, at, 0.02)
    assert not det.update(0.07, above, 0.02) and not det.update(0.071, above, 0.02)
    assert not det.update(0.072, (0.0, 0.0), 0.02)  # a tick below restarts the count
    assert not det.update(0.073, above, math.inf)  # no planted point: no test
    assert [det.update(0.074 + 1e-3 * k, above, 0.02) for k in range(3)] == [False, False, True]
    assert det.update(0.2, (0.0, 0.0), 0.02) and det.detected  # latched
    det.reset()
    assert not det.detected
    with pytest.raises(ValueError, match="sigma"):
        StanceSlipDetector(sigma=0.0, min_duration=0.001, settle=0.0)


@pytest.mark.parametrize("field, value", [("slip_sigma", -1.0), ("slip_min_duration", 0.0),
                                          ("slip_settle", 0.5), ("slip_noise_sigma", 0.5)])
def test_slip_settings_are_validated(field, value):
    with pytest.raises(ValueError, match=field):
        WalkerConfig(**{field: value})


def _first_ground_contact(cfg):
    """(t, |v_xy|, -v_z) of the swing reference where its ankle first reaches the ground height,
    sampled at 0.5 ms over a 0.28 s step from 6 cm behind to 6 cm ahead of the stance ankle."""
    swing = QuinticSwing(cfg)
    swing.start(0.0, [-0.06, 0.08, Z_GROUND], [0.06, 0.09, Z_GROUND], T_END, Z_GROUND)
    for t in np.arange(cfg.apex_time, T_END + 1e-9, 5e-4):  # after the apex: on the way down
        pos, vel, _ = swing.sample(t)
        if pos[2] <= Z_GROUND + 1e-12:
            return float(t), float(np.hypot(vel[0], vel[1])), float(-vel[2])
    raise AssertionError("the swing reference never reaches the ground")


def test_after_a_slip_the_swing_reaches_the_ground_at_the_planned_end_at_rest_sideways():
    """An impact at (v_t, v_n) needs impulses in that ratio, inside the cone only if v_t <= mu v_n.
    Aimed 2 mm below the ground (the default) the reference meets it 28 ms early at v_t = 0.104 m/s
    against v_n = 0.107 m/s; after a detected slip it meets it at t_end with v_t = 0 (any mu) and
    v_n = late_descent_speed."""
    walker = MPCWalker(WalkerConfig())
    t, v_t, v_n = _first_ground_contact(walker.swing_curve.config)
    assert t == pytest.approx(0.252, abs=1e-3)
    assert v_t == pytest.approx(0.1045, abs=1e-3) and v_n == pytest.approx(0.1065, abs=1e-3)
    walker._on_slip(1.0)
    assert walker.slip_detected_s == 1.0
    cfg = walker.swing_curve.config
    assert cfg == dataclasses.replace(WalkerConfig().swing, touchdown_depth=0.0)
    t, v_t, v_n = _first_ground_contact(cfg)
    assert t == pytest.approx(T_END, abs=1e-9)
    assert v_t == pytest.approx(0.0, abs=1e-9)
    assert v_n == pytest.approx(cfg.late_descent_speed, abs=1e-9)


@pytest.mark.slow
def test_walks_on_a_floor_of_friction_0_2_at_0_2_mps_and_finds_the_slip_in_the_first_step():
    """Floor friction 0.2 (the controller is not told; its QP keeps mu = 0.5), seed 0: without the
    response (slip_sigma = 0) the walker fell at 2.0 s, its feet sliding from each early touchdown."""
    walker = make_controller("mpc")
    r = run_controller(walker, 8.0, seed=0, commands=[CommandEvent(0.0, 0.2)], window_start_s=4.0,
                       sim_config=SimConfig(floor_friction=0.2), record=False)
    s = r.summary
    assert s["fell"] is False
    assert s["mean_speed_mps"] == pytest.approx(0.2, rel=0.10)
    assert s["controller_stats"]["slip_detected_s"] < 0.5


@pytest.mark.slow
def test_no_slip_is_found_on_the_default_floor():
    walker = make_controller("mpc")
    r = run_controller(walker, 8.0, seed=1, commands=[CommandEvent(0.0, -0.15)], record=False)
    assert r.summary["fell"] is False
    assert r.summary["controller_stats"]["slip_detected_s"] is None
