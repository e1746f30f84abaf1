import numpy as np
import pytest

from planners.swing import (BezierSegment, BezierSwing, QuinticSegment, QuinticSwing, SwingConfig,
                            SwingTrajectory, late_descent)

CFG = SwingConfig()
START = np.array([0.0, -0.04, 0.024])
TARGET = np.array([0.12, 0.05, 0.024])
STANCE_Z = 0.024
T_END = 0.24

KINDS = [QuinticSwing, BezierSwing]


def _fd_check(traj, t, h=1e-6):
    p_m, v_m, _ = traj.sample(t - h)
    p_p, v_p, _ = traj.sample(t + h)
    _, v, a = traj.sample(t)
    np.testing.assert_allclose((p_p - p_m) / (2 * h), v, atol=1e-5)
    np.testing.assert_allclose((v_p - v_m) / (2 * h), a, atol=2e-3)


@pytest.mark.parametrize("seg", [QuinticSegment, BezierSegment])
def test_segment_boundary_conditions(seg):
    rng = np.random.default_rng(0)
    p0, v0, a0, p1, v1, a1 = rng.normal(size=(6, 3))
    s = seg(0.3, 0.7, p0, v0, a0, p1, v1, a1)
    for t, ref in ((0.3, (p0, v0, a0)), (0.7, (p1, v1, a1))):
        for got, want in zip(s.sample(t), ref):
            np.testing.assert_allclose(got, want, atol=1e-10)


def test_bezier_and_quintic_segments_coincide():
    rng = np.random.default_rng(1)
    args = rng.normal(size=(6, 2))
    q, b = QuinticSegment(0.0, 0.25, *args), BezierSegment(0.0, 0.25, *args)
    for t in np.linspace(0, 0.25, 11):
        for x, y in zip(q.sample(t), b.sample(t)):
            np.testing.assert_allclose(x, y, atol=1e-9)


@pytest.mark.parametrize("kind", KINDS)
def test_swing_boundary_conditions_and_apex(kind):
    traj: SwingTrajectory = kind()
    vel0 = np.array([0.05, 0.0, 0.1])
    traj.start(0.0, START, TARGET, T_END, STANCE_Z, vel0=vel0)
    p, v, a = traj.sample(0.0)
    np.testing.assert_allclose(p, START, atol=1e-12)
    np.testing.assert_allclose(v, vel0, atol=1e-12)
    np.testing.assert_allclose(a, 0.0, atol=1e-9)
    p, v, a = traj.sample(CFG.apex_time)
    assert p[2] == pytest.approx(STANCE_Z + 0.035, abs=1e-12)
    assert v[2] == pytest.approx(0.0, abs=1e-10)
    # apex is the highest point of the curve
    zs = [traj.sample(t)[0][2] for t in np.linspace(0, T_END, 241)]
    assert max(zs) == pytest.approx(STANCE_Z + 0.035, abs=1e-9)
    p, v, a = traj.sample(T_END)
    np.testing.assert_allclose(p, TARGET - [0, 0, 0.002], atol=1e-10)  # aims 2 mm below
    np.testing.assert_allclose(v, [0.0, 0.0, -CFG.late_descent_speed], atol=1e-9)
    np.testing.assert_allclose(a, 0.0, atol=1e-7)
    for t in (0.05, 0.1 + 1e-4, 0.17):
        _fd_check(traj, t)


@pytest.mark.parametrize("kind", KINDS)
def test_late_contact_keeps_descending(kind):
    # without the search (its speed at the landing speed) the descent holds the landing speed
    cfg = SwingConfig(search_speed=CFG.late_descent_speed)
    traj = kind(cfg)
    traj.start(0.0, START, TARGET, T_END, STANCE_Z)
    for dt in (0.01, 0.05):
        p, v, a = traj.sample(T_END + dt)
        np.testing.assert_allclose(p[:2], TARGET[:2])
        assert p[2] == pytest.approx(TARGET[2] - 0.002 - cfg.late_descent_speed * dt)
        np.testing.assert_allclose(v, [0, 0, -cfg.late_descent_speed])
    traj.update(T_END + 0.01, TARGET + [0.05, 0, 0], T_END + 0.05)  # too late to change anything
    np.testing.assert_allclose(traj.sample(T_END + 0.02)[0][:2], TARGET[:2])


def test_the_late_descent_speeds_up_to_the_search_speed_by_hand():
    """v0 = 0.05, v1 = 0.3 m/s, a = 10 m/s^2: the ramp lasts s1 = 0.025 s. At 10 ms z has dropped
    (0.05 + 5 * 0.01) * 0.01 = 1 mm at 0.15 m/s; at 50 ms, (0.05 + 0.125) * 0.025 + 0.3 * 0.025 =
    11.875 mm at 0.3 m/s; C1 across the end of the ramp."""
    cfg = SwingConfig(late_descent_speed=0.05, search_speed=0.3, search_accel=10.0)
    z, vz, az = late_descent(cfg, 0.02, 0.01)
    assert (z, vz, az) == pytest.approx((0.02 - 0.001, -0.15, -10.0), abs=1e-12)
    z, vz, az = late_descent(cfg, 0.02, 0.05)
    assert (z, vz, az) == pytest.approx((0.02 - 0.011875, -0.3, 0.0), abs=1e-12)
    below, above = late_descent(cfg, 0.0, 0.025 - 1e-9), late_descent(cfg, 0.0, 0.025 + 1e-9)
    assert below[0] == pytest.approx(above[0], abs=1e-9) and below[1] == pytest.approx(above[1], abs=1e-7)
    # a search speed at or below the landing speed keeps the landing speed
    slow = SwingConfig(late_descent_speed=0.05, search_speed=0.05)
    assert late_descent(slow, 0.0, 0.04) == pytest.approx((-0.002, -0.05, 0.0), abs=1e-12)


@pytest.mark.parametrize("kind", KINDS)
def test_a_late_foot_searches_faster_on_a_swing_curve(kind):
    cfg = SwingConfig(search_speed=0.3, search_accel=10.0)
    traj = kind(cfg)
    traj.start(0.0, START, TARGET, T_END, STANCE_Z)
    p, v, a = traj.sample(T_END + 0.05)
    assert p[2] == pytest.approx(TARGET[2] - cfg.touchdown_depth + late_descent(cfg, 0.0, 0.05)[0], abs=1e-12)
    np.testing.assert_allclose(v, [0.0, 0.0, -0.3])
    _fd_check(traj, T_END + 0.01)


@pytest.mark.parametrize("field, value", [("search_speed", -0.1), ("search_accel", 2000.0),
                                          ("search_speed", float("nan"))])
def test_bad_search_settings_are_refused(field, value):
    with pytest.raises(ValueError, match=field):
        SwingConfig(**{field: value})


@pytest.mark.parametrize("kind", KINDS)
def test_resolve_with_unchanged_target_is_the_same_curve(kind):
    a, b = kind(), kind()
    for tr in (a, b):
        tr.start(0.0, START, TARGET, T_END, STANCE_Z)
    for t in np.arange(0.002, 0.23, 0.002):
        b.update(t, TARGET, T_END)
        for ahead in (0.0, 0.003, 0.02):  # the re-solved curve from now on
            for x, y in zip(a.sample(t + ahead), b.sample(t + ahead)):
                np.testing.assert_allclose(x, y, atol=1e-7)


@pytest.mark.parametrize("kind", KINDS)
def test_moving_target_and_end_time(kind):
    traj = kind()
    traj.start(0.0, START, TARGET, T_END, STANCE_Z)
    t_end = T_END
    target = TARGET.copy()
    apex_z = None
    for t in np.arange(0.002, 0.20, 0.002):
        before = traj.sample(t)
        if abs(t - CFG.apex_time) < 1e-9:
            apex_z = before[0][2]
        target = target + [0.0005, -0.0002, 0.0]
        t_end = t_end - 0.0002
        traj.update(t, target, t_end)
        after = traj.sample(t)
        # re-solving starts from the current desired state: no jump in pos, vel or acc
        for x, y in zip(before, after):
            np.testing.assert_allclose(x, y, atol=1e-9)
    p, v, _ = traj.sample(t_end)
    np.testing.assert_allclose(p, target - [0, 0, 0.002], atol=1e-9)
    np.testing.assert_allclose(v, [0, 0, -CFG.late_descent_speed], atol=1e-9)
    # the apex was kept while the end time moved
    assert apex_z == pytest.approx(STANCE_Z + 0.035, abs=1e-9)


def test_bezier_height_bound():
    traj = BezierSwing()
    traj.start(0.0, START, TARGET, T_END, STANCE_Z)
    zs = [traj.sample(t)[0][2] for t in np.linspace(0, T_END, 100)]
    assert traj.height_bound() >= max(zs) - 1e-12


def test_config_and_usage_errors():
    with pytest.raises(ValueError, match="apex_height"):
        SwingConfig(apex_height=-0.01)
    with pytest.raises(RuntimeError, match="start"):
        QuinticSwing().sample(0.0)
    with pytest.raises(ValueError, match="swing duration"):
        QuinticSwing().start(0.0, START, TARGET, 0.05, STANCE_Z)
