import math
from dataclasses import replace

import numpy as np
import pytest

from planners.config import StepPlannerConfig
from planners.footstep_planner import DCMStepPlanner
from models.rotations import rot2

CFG = StepPlannerConfig()
W = CFG.omega


@pytest.fixture(scope="module")
def planner():
    return DCMStepPlanner(CFG)


def _check_limits(res, cfg=CFG, tol=1e-6):
    """Reachability, lateral side/separation and timing limits of a plan."""
    prev = res.stance_xy
    heads = np.concatenate(([res.headings[0] - (res.headings[1] - res.headings[0])], res.headings))
    # heading of each step's stance foot: current stance heading then the planned ones
    stance_heads = heads[:3]
    for k in range(3):
        d = rot2(stance_heads[k]).T @ (res.footholds[k] - prev)
        s = 1.0 if res.footholds_side[k] == "l" else -1.0
        assert abs(d[0]) <= cfg.reach_x + tol
        assert cfg.lateral_min - tol <= s * d[1] <= cfg.lateral_max + tol
        prev = res.footholds[k]
    assert math.exp(W * cfg.step_time_min) - 1e-6 <= res.sigma <= math.exp(W * max(cfg.step_time_max, res.tau)) + 1e-6
    assert cfg.step_time_min - 1e-9 <= res.step_duration <= max(cfg.step_time_max, res.tau) + 1e-9


@pytest.mark.parametrize("command", [(0.0, 0.0, 0.0), (0.15, 0.0, 0.0), (0.0, 0.1, 0.0),
                                     (0.0, -0.1, 0.0), (0.1, 0.0, 0.5), (0.05, 0.05, -0.8)])
@pytest.mark.parametrize("side", ["l", "r"])
@pytest.mark.parametrize("tau,heading", [(0.0, 0.0), (0.11, 0.7)])
def test_nominal_gait_returns_nominal_plan(planner, command, side, tau, heading):
    p0 = np.array([0.3, -0.2])
    xi = planner.nominal_dcm(p0, side, tau, heading, command)
    planner.clear_plan()
    res = planner.solve(xi, p0, side, tau, heading, command)
    assert res.status == "solved" and res.success
    np.testing.assert_allclose(res.footholds, planner.nominal_footholds(p0, side, heading, command), atol=1e-6)
    assert res.step_duration == pytest.approx(CFG.step_time, abs=1e-6)
    assert res.step_time_remaining == pytest.approx(CFG.step_time - tau, abs=1e-6)
    _, B, _ = planner.nominal(side, heading, command)
    np.testing.assert_allclose(res.dcm_offsets, B[1:], atol=1e-6)
    dpsi = float(np.clip(command[2] * CFG.step_time, -CFG.max_step_yaw, CFG.max_step_yaw))
    np.testing.assert_allclose(res.headings, heading + dpsi * np.arange(1, 4), atol=1e-12)
    other = "l" if side == "r" else "r"
    assert res.footholds_side == (other, side, other)


def test_straight_nominal_hand_values(planner):
    """vx = 0.1 with right stance: steps of (0.024, +-0.08), heading frame = world frame."""
    p0 = np.zeros(2)
    res = planner.solve(planner.nominal_dcm(p0, "r", 0.0, 0.0, (0.1, 0, 0)), p0, "r", 0.0, 0.0, (0.1, 0, 0))
    np.testing.assert_allclose(res.footholds, [[0.024, 0.08], [0.048, 0.0], [0.072, 0.08]], atol=1e-6)
    # same thing rotated by 90 degrees: forward is +y, the left foot lands at -x
    planner.clear_plan()
    res = planner.solve(planner.nominal_dcm(p0, "r", 0.0, math.pi / 2, (0.1, 0, 0)), p0, "r", 0.0,
                        math.pi / 2, (0.1, 0, 0))
    np.testing.assert_allclose(res.footholds[0], [-0.08, 0.024], atol=1e-6)


def test_turning_nominal_is_close_to_rotated_step(planner):
    """In each stance heading frame the turning nominal step differs from [Lx, Ly] by O(dpsi |b|)."""
    _, _, dP = planner.nominal("r", 0.0, (0.1, 0.0, 0.0))
    thetas, B, dP_turn = planner.nominal("r", 0.0, (0.1, 0.0, 0.2))
    local = np.array([rot2(thetas[k]).T @ dP_turn[k] for k in range(3)])
    dpsi = thetas[1] - thetas[0]
    assert dpsi == pytest.approx(0.2 * CFG.step_time)
    bound = abs(dpsi) * np.max(np.linalg.norm(B, axis=1)) * 1.01
    assert np.max(np.abs(local - dP)) <= bound
    assert np.max(np.abs(local - dP)) > 1e-4  # but it is not a plain rotation


def _solve_with_error(planner, err, side="r", tau=0.05, command=(0.0, 0.0, 0.0)):
    p0 = np.zeros(2)
    xi = planner.nominal_dcm(p0, side, tau, 0.0, command)
    planner.clear_plan()
    base = planner.solve(xi, p0, side, tau, 0.0, command)
    planner.clear_plan()
    res = planner.solve(xi + np.asarray(err), p0, side, tau, 0.0, command)
    return base, res


def test_forward_dcm_error_moves_foot_forward_and_shortens_step(planner):
    base, res = _solve_with_error(planner, [0.02, 0.0])
    assert res.footholds[0, 0] > base.footholds[0, 0] + 0.01
    assert res.step_duration < base.step_duration - 1e-3
    base, res = _solve_with_error(planner, [-0.02, 0.0])
    assert res.footholds[0, 0] < base.footholds[0, 0] - 0.01


@pytest.mark.parametrize("side", ["l", "r"])
def test_lateral_push_toward_swing_side_moves_foot_outward(planner, side):
    s = 1.0 if side == "r" else -1.0  # direction of the swing side
    base, res = _solve_with_error(planner, [0.0, 0.02 * s], side=side)
    assert s * res.footholds[0, 1] > s * base.footholds[0, 1] + 0.01
    assert res.step_duration < base.step_duration
    # a push toward the stance side brings the swing foot in, but never across
    base, res = _solve_with_error(planner, [0.0, -0.05 * s], side=side)
    assert s * res.footholds[0, 1] < s * base.footholds[0, 1]
    assert s * res.footholds[0, 1] >= CFG.lateral_min - 1e-6


@pytest.mark.parametrize("command", [(1.0, 0.0, 0.0), (-1.0, 0.0, 0.0), (0.0, 0.5, 0.0), (0.0, -0.5, 0.0),
                                     (0.3, 0.2, 2.0), (0.5, -0.5, -2.0)])
@pytest.mark.parametrize("err", [(0.0, 0.0), (0.5, 0.0), (-0.4, 0.3), (0.0, -0.6), (2.0, 2.0)])
@pytest.mark.parametrize("side", ["l", "r"])
def test_limits_hold_for_extreme_inputs(planner, command, err, side):
    p0 = np.array([1.0, 2.0])
    heading = 0.4
    planner.clear_plan()
    xi = planner.nominal_dcm(p0, side, 0.05, heading, command) + np.asarray(err)
    res = planner.solve(xi, p0, side, 0.05, heading, command)
    assert res.status == "solved"
    _check_limits(res)
    # the DCM equalities hold exactly
    E = math.exp(W * CFG.step_time)
    b_tau = xi - p0
    np.testing.assert_allclose(res.footholds[0] + res.dcm_offsets[0],
                               p0 + b_tau * math.exp(-W * 0.05) * res.sigma, atol=1e-7)
    np.testing.assert_allclose(res.footholds[1] + res.dcm_offsets[1],
                               res.footholds[0] + E * res.dcm_offsets[0], atol=1e-7)


def test_late_step_pins_duration(planner):
    planner.clear_plan()
    res = planner.solve([0.0, 0.05], [0.0, 0.0], "r", 0.35)
    assert res.step_duration == pytest.approx(0.35)
    assert res.step_time_remaining == pytest.approx(0.0, abs=1e-9)


def test_freeze_window_keeps_plan():
    pl = DCMStepPlanner(CFG)
    p0 = np.zeros(2)
    xi = pl.nominal_dcm(p0, "r", 0.2, 0.0)
    first = pl.solve(xi, p0, "r", 0.2)
    assert first.status == "solved"  # 0.04 s left, but there is no previous plan to keep
    again = pl.solve(xi + [0.05, 0.0], p0, "r", 0.202)
    assert again.status == "frozen"
    np.testing.assert_array_equal(again.footholds, first.footholds)
    assert again.step_time_remaining == pytest.approx(first.step_duration - 0.202)
    # a new step (other stance foot) is solved again
    new = pl.solve(first.footholds[0] + [0.0, -0.018], first.footholds[0], "l", 0.0)
    assert new.status == "solved"
    assert pl.stats.n_frozen == 1 and pl.stats.n_solved == 2


def test_failed_solve_falls_back_to_previous_plan():
    """A back end that cannot converge (OSQP with 1 iteration) triggers the counted fallback."""
    good = DCMStepPlanner(CFG)
    p0 = np.zeros(2)
    xi = good.nominal_dcm(p0, "r", 0.05, 0.0, (0.1, 0, 0))
    ref = good.solve(xi, p0, "r", 0.05, 0.0, (0.1, 0, 0))
    bad = DCMStepPlanner(replace(CFG, solver="osqp"), solver_options={"max_iter": 1})
    # no previous plan: nominal plan, flagged
    first = bad.solve(xi + [0.03, 0.0], p0, "r", 0.05, 0.0, (0.1, 0, 0))
    assert first.status == "fallback" and not first.success
    np.testing.assert_allclose(first.footholds, good.nominal_footholds(p0, "r", 0.0, (0.1, 0, 0)))
    # with a previous plan of the same step: that plan, remaining time updated
    bad._prev = ref
    same = bad.solve(xi, p0, "r", 0.08, 0.0, (0.1, 0, 0))
    np.testing.assert_allclose(same.footholds, ref.footholds)
    assert same.step_time_remaining == pytest.approx(ref.step_duration - 0.08)
    # after a touchdown 5 mm off the plan: the plan shifts by one step and by the error
    bad._prev = ref
    td = ref.footholds[0] + [0.005, 0.0]
    nxt = bad.solve(td + ref.dcm_offsets[0], td, "l", 0.0, ref.headings[0], (0.1, 0, 0))
    np.testing.assert_allclose(nxt.footholds[:2], ref.footholds[1:] + [0.005, 0.0])
    np.testing.assert_allclose(nxt.dcm_offsets[:2], ref.dcm_offsets[1:])
    assert bad.stats.n_failures == 3 and bad.stats.n_solved == 0


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning", "ignore:Converted matrix")
@pytest.mark.parametrize("solver", ["quadprog", "proxqp", "proxqp_cold", "osqp", "qpsolvers:daqp",
                                    "qpsolvers:quadprog", "qpsolvers:proxqp", "qpsolvers:osqp"])
def test_back_ends_agree(solver):
    ref = DCMStepPlanner(CFG)
    other = DCMStepPlanner(replace(CFG, solver=solver))
    rng = np.random.default_rng(3)
    for _ in range(5):
        p0 = rng.normal(0, 0.2, 2)
        side = "r" if rng.random() < 0.5 else "l"
        cmd = (rng.uniform(-0.3, 0.5), rng.uniform(-0.2, 0.2), rng.uniform(-1, 1))
        tau, hd = rng.uniform(0, 0.2), rng.uniform(-3, 3)
        xi = ref.nominal_dcm(p0, side, tau, hd, cmd) + rng.normal(0, 0.05, 2)
        a = ref.solve(xi, p0, side, tau, hd, cmd)
        b = other.solve(xi, p0, side, tau, hd, cmd)
        assert a.status == b.status == "solved"
        tol = 1e-5 if "osqp" in solver else 1e-6
        np.testing.assert_allclose(b.footholds, a.footholds, atol=tol)
        np.testing.assert_allclose(b.dcm_offsets, a.dcm_offsets, atol=tol)
        assert b.step_duration == pytest.approx(a.step_duration, abs=tol)
        ref.clear_plan()
        other.clear_plan()


def test_config_validation():
    with pytest.raises(ValueError, match="step_time_max"):
        StepPlannerConfig(step_time_max=0.1)
    with pytest.raises(ValueError, match="z_com"):
        StepPlannerConfig(z_com=0.0)
    with pytest.raises(ValueError, match="solver"):
        StepPlannerConfig(solver="cplex")
    with pytest.raises(ValueError, match="lateral_max"):
        StepPlannerConfig(lateral_min=0.1, lateral_max=0.05)
    assert StepPlannerConfig().omega == pytest.approx(5.184, abs=1e-3)


def test_input_validation(planner):
    with pytest.raises(ValueError, match="stance_side"):
        planner.solve([0, 0], [0, 0], "x", 0.0)
    with pytest.raises(ValueError, match="tau"):
        planner.solve([0, 0], [0, 0], "r", -0.1)
    with pytest.raises(ValueError, match="finite"):
        planner.solve([np.nan, 0], [0, 0], "r", 0.0)
    with pytest.raises(ValueError, match="xy"):
        planner.solve([0, 0, 0], [0, 0], "r", 0.0)
