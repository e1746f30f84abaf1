"""The whole-body QP: static equilibrium, the torque envelope, solver agreement, failure fallback."""

from __future__ import annotations

import numpy as np
import pytest

from models import bruce_data as bd
from models.actuation import torque_envelope
from models.rotations import skew
from planners.qp import QP, make_solver
from wbc.config import SOLVERS, WBCConfig
from wbc.controller import WholeBodyController
from wbc.targets import SwingTarget, WBCTargets

G = 9.81


def _stand_targets(wbc, q, v):
    wbc.kin.update(q, v)
    return WBCTargets(contact=np.ones(4, dtype=bool), com=wbc.kin.com.copy(), posture=bd.POSES["vendor_stance"])


def _contact_jacobians(robot, q):
    """Contact point Jacobians built independently of the WBC: sphere-centre frame Jacobian moved
    to the point 5 mm below the centre along the foot's -z axis."""
    pin = robot.pin
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    pin.updateFramePlacements(robot.model, data)
    rows = []
    for name in bd.CONTACT_POINTS:
        fid = robot.frame_id(name)
        jac = pin.getFrameJacobian(robot.model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        d = data.oMf[fid].rotation @ np.array([0.0, 0.0, -bd.CONTACT_SPHERE_RADIUS])
        rows.append(jac[:3] - skew(d) @ jac[3:])
    return np.vstack(rows)


def test_static_double_stance_matches_rnea(robot, standing_q):
    wbc = WholeBodyController(robot, WBCConfig())
    q, v = standing_q, np.zeros(robot.nv)
    sol = wbc.solve(q, v, _stand_targets(wbc, q, v))
    assert sol.ok
    # the regularization trades a residual vdot of order 1e-4 against the force norm
    assert np.max(np.abs(sol.vdot)) < 1e-3
    g = robot.pin.rnea(robot.model, robot.model.createData(), q, v, np.zeros(robot.nv))
    jc = _contact_jacobians(robot, q)
    f = sol.forces.ravel()
    # base rows: gravity carried by the contact forces alone; joint rows: tau = g - J^T f
    np.testing.assert_allclose(jc[:, :6].T @ f, g[:6], atol=2e-3)
    legs = robot.v_index[: bd.N_LEG]
    np.testing.assert_allclose(sol.tau_legs, g[legs] - jc[:, legs].T @ f, atol=2e-3)
    assert sol.forces[:, 2].sum() == pytest.approx(robot.mass * G, rel=1e-4)
    assert np.all(sol.forces[:, 2] >= 1.0 - 1e-6)
    np.testing.assert_array_equal(sol.tau[bd.N_LEG:], 0.0)
    np.testing.assert_allclose(sol.tau[: bd.N_LEG], sol.tau_legs)


def test_swing_points_carry_no_force_and_stance_obeys_friction(robot, standing_q):
    wbc = WholeBodyController(robot, WBCConfig(mu=0.3))
    q, v = standing_q, np.zeros(robot.nv)
    t = _stand_targets(wbc, q, v)
    t.contact = np.array([False, False, True, True])
    ankle = wbc.kin.frame_placement("ankle_l").translation.copy()
    t.swing = {"l": SwingTarget(ankle + np.array([0.0, 0.0, 0.03]))}
    t.com_acc = np.array([1.0, 0.5, 0.0])  # asks for a horizontal force
    t.com_xy_damped_only = True
    sol = wbc.solve(q, v, t)
    assert sol.ok
    np.testing.assert_allclose(sol.forces[:2], 0.0, atol=1e-6)
    fz = sol.forces[2:, 2]
    assert np.all(np.abs(sol.forces[2:, :2]) <= 0.3 * fz[:, None] + 1e-5)


def test_torque_envelope_holds_when_a_task_asks_for_more(robot, standing_q):
    q, v = standing_q, np.zeros(robot.nv)
    g_env, h_env = torque_envelope()

    def solve(cfg):
        wbc = WholeBodyController(robot, cfg)
        t = _stand_targets(wbc, q, v)
        t.com_acc = np.array([0.0, 0.0, 60.0])  # a hard jump: far beyond the knees' motors
        return wbc.solve(q, v, t)

    free = solve(WBCConfig(motor_peak=1000.0, fz_max=1000.0))
    assert free.ok
    assert np.max(g_env @ free.tau_legs - h_env) > 1.0, "the test demand does not exceed the envelope"
    held = solve(WBCConfig(fz_max=1000.0))
    assert held.ok
    assert np.max(g_env @ held.tau_legs - h_env) <= 1e-4


def _varied_qp(robot, standing_q, solver, contact):
    """One QP with several constraints binding (a left foot in swing when contact says so)."""
    cfg = WBCConfig(solver=solver, solver_eps=1e-9)
    wbc = WholeBodyController(robot, cfg)
    rng = np.random.default_rng(7)
    q = robot.integrate(standing_q, rng.normal(0.0, 0.02, robot.nv))
    v = rng.normal(0.0, 0.2, robot.nv)
    wbc.kin.update(q, v)
    t = WBCTargets(contact=np.array(contact), com=wbc.kin.com + [0.02, -0.01, 0.0],
                   posture=bd.POSES["vendor_stance"], com_acc=np.array([3.0, 0.0, 12.0]))
    if not any(contact[:2]):
        ankle = wbc.kin.frame_placement("ankle_l").translation
        t.swing = {"l": SwingTarget(ankle + [0.01, 0.0, 0.02], vel=np.array([0.1, 0.0, 0.2]), yaw=0.05)}
        t.com_xy_damped_only = True
    return wbc.solve(q, v, t)


@pytest.mark.parametrize("contact", [(True, True, True, False), (False, False, True, True)])
def test_solver_back_ends_agree(robot, standing_q, contact):
    sols = {name: _varied_qp(robot, standing_q, name, contact) for name in SOLVERS}
    ref = sols["daqp"]
    x_ref = np.concatenate([ref.vdot, ref.forces.ravel()])
    for name, sol in sols.items():
        assert sol.ok, name
        x = np.concatenate([sol.vdot, sol.forces.ravel()])
        assert np.linalg.norm(x - x_ref) <= 1e-4 * np.linalg.norm(x_ref), name


@pytest.mark.parametrize("solver", SOLVERS + ("qpsolvers:daqp",))
def test_back_ends_report_an_infeasible_qp_without_raising(solver):
    qp = QP(2, 1, 2)
    backend = make_solver(solver, qp)
    qp.set(H=np.eye(2), g=np.zeros(2), A=[[1.0, 1.0]], b=[0.0], C=np.eye(2),
           l=[1.0, 1.0], u=[np.inf, np.inf])   # x0 >= 1 and x1 >= 1 contradict x0 + x1 = 0
    _, ok = backend.solve()
    assert not ok and backend.failures == 1
    qp.l[:] = -np.inf
    x, ok = backend.solve()
    assert ok
    np.testing.assert_allclose(x, 0.0, atol=1e-6)
    # a NaN in the data is a counted failure that keeps the previous solution
    qp.g[0] = np.nan
    x_bad, ok = backend.solve()
    assert not ok and backend.failures == 2
    np.testing.assert_allclose(x_bad, 0.0, atol=1e-6)


@pytest.mark.parametrize("bad", ["nan_target", "infeasible_bound"])
def test_failed_tick_returns_previous_solution(robot, standing_q, bad):
    wbc = WholeBodyController(robot, WBCConfig())
    q, v = standing_q, np.zeros(robot.nv)
    t = _stand_targets(wbc, q, v)
    first = wbc.solve(q, v, t)
    assert first.ok and wbc.qp_failures == 0
    if bad == "nan_target":
        t.com = np.array([np.nan, 0.0, 0.3])
    else:
        t.fz_min = np.full(4, 200.0)  # above fz_max = 100
    second = wbc.solve(q, v, t)
    assert not second.ok
    assert wbc.qp_failures == 1
    np.testing.assert_array_equal(second.tau, first.tau)
    np.testing.assert_array_equal(second.forces, first.forces)


def test_bad_shapes_and_config_raise_clear_errors(robot, standing_q):
    with pytest.raises(ValueError, match="mu"):
        WBCConfig(mu=-1.0)
    with pytest.raises(ValueError, match="solver"):
        WBCConfig(solver="cplex")
    with pytest.raises(ValueError, match="fz_min"):
        WBCConfig(fz_min=50.0, fz_max=10.0)
    wbc = WholeBodyController(robot)
    t = _stand_targets(wbc, standing_q, np.zeros(robot.nv))
    t.posture = np.zeros(10)
    with pytest.raises(ValueError, match="posture"):
        wbc.solve(standing_q, np.zeros(robot.nv), t)
    t = _stand_targets(wbc, standing_q, np.zeros(robot.nv))
    t.contact = np.array([False, False, True, True])
    with pytest.raises(ValueError, match="SwingTarget"):
        wbc.solve(standing_q, np.zeros(robot.nv), t)


def test_timing_is_recorded(robot, standing_q):
    wbc = WholeBodyController(robot)
    t = _stand_targets(wbc, standing_q, np.zeros(robot.nv))
    for _ in range(5):
        wbc.solve(standing_q, np.zeros(robot.nv), t)
    s = wbc.stats()
    assert s["ticks"] == 5 and s["solve_time"]["n"] == 5 and s["step_time"]["n"] == 5
    assert 0.0 < s["solve_time"]["median_us"] <= s["step_time"]["max_us"]


def test_task_gains_are_validated():
    from wbc.tasks import SwingAnklePositionTask

    with pytest.raises(ValueError, match="swing_ankle_l.kp"):
        SwingAnklePositionTask("l", kp=(1.0, 2.0))
    with pytest.raises(ValueError, match="side"):
        SwingAnklePositionTask("x")
