"""The MPC teacher's labels: on a recorded tick window of the clock-locked walker on the bench, the
fitted ECO action reproduces the teacher's torques under the bench's PD law as far as a constant
target can (least squares, checked by hand and against perturbed targets); the teacher's torques are
the ones the bench applies; its steps sit on the ECO clock."""

import numpy as np
import pytest

from eco_mpc.actuator import ActuatorConfig, actuator_torques
from eco_mpc.runner import CommandEvent, run_controller
from eco_mpc.simulator import SimConfig, Simulator
from models import bruce_data as bd
from models.joint_order import mujoco_addresses
from rl_bridge.distill.labels import eco_gains, fit_eco_action, teacher_leg_torques
from rl_bridge.distill.teacher import ClockedWalker, TeacherConfig
from rl_bridge.env.rewards import stance_mask

Q0 = bd.POSES["eco_default"][:10]


@pytest.fixture(scope="module")
def recorded():
    """0.4 s of the teacher walking at 0.15 m/s (it lifts off at 0.275 s); per tick the true leg
    joints, the teacher's torques at them and the torques the bench applied."""
    sim = Simulator(SimConfig(), ActuatorConfig(limit="clamp", clamp_nm=bd.ECO_TORQUE_CLAMP))
    qadr, vadr, _ = mujoco_addresses(sim.model)
    truth = sim.reset("eco_default", 0)
    teacher = ClockedWalker(TeacherConfig())
    teacher.set_command(0.15, 0.0, 0.0)
    sensors = sim.sense()
    from dataclasses import replace
    teacher.reset(replace(sensors, q=truth.q, qdot=truth.qdot, truth=truth))
    rec = {"q": [], "qdot": [], "tau_teacher": [], "tau_applied": []}
    for _ in range(400):
        cmd = teacher.step(replace(sensors, q=truth.q, qdot=truth.qdot, truth=truth), sensors.t)
        q, qd = sim.data.qpos[qadr].copy(), sim.data.qvel[vadr].copy()
        rec["q"].append(q[:10])
        rec["qdot"].append(qd[:10])
        rec["tau_teacher"].append(teacher_leg_torques(cmd, q, qd))
        truth = sim.step(cmd)
        sensors = sim.sense()
        rec["tau_applied"].append(truth.tau[:10].copy())
    return {k: np.array(v) for k, v in rec.items()}


def test_teacher_torques_are_what_the_bench_applies(recorded):
    # unit strength, no delay and torques under the 8.5 N m clamp: the bench applies the teacher's torques
    assert np.abs(recorded["tau_teacher"]).max() < bd.ECO_TORQUE_CLAMP
    np.testing.assert_allclose(recorded["tau_applied"], recorded["tau_teacher"], rtol=0, atol=1e-12)


def test_label_of_a_recorded_tick_window_by_hand(recorded):
    # the policy step from tick 320 (in single support, 45 ms after the first lift-off)
    w = slice(320, 330)
    q, qd, tau = recorded["q"][w], recorded["qdot"][w], recorded["tau_teacher"][w]
    action, residual = fit_eco_action(q, qd, tau)
    kp, kd = eco_gains()
    np.testing.assert_array_equal(kp[:5], [7.0, 10.0, 7.0, 10.0, 1.5])
    # by hand, joint by joint: q* = mean over the 10 ticks of q + (tau + Kd qdot) / Kp; a = (q* - q0) / 0.25
    for j in range(10):
        q_star = sum(q[k, j] + (tau[k, j] + kd[j] * qd[k, j]) / kp[j] for k in range(10)) / 10.0
        assert action[j] == pytest.approx((q_star - Q0[j]) / 0.25, abs=1e-12)
    assert np.all(np.abs(action) < 18.0)
    # the label under the bench's own PD law, tick by tick, reproduces the teacher's torques ...
    q_des = np.concatenate([Q0 + 0.25 * action, np.zeros(6)])
    law = ActuatorConfig(limit="clamp", clamp_nm=bd.ECO_TORQUE_CLAMP)
    pd = np.array([actuator_torques(law, np.r_[q[k], np.zeros(6)], np.r_[qd[k], np.zeros(6)], q_des=q_des,
                                    kp=np.r_[kp, np.zeros(6)], kd=np.r_[kd, np.zeros(6)])[:10] for k in range(10)])
    err = pd - tau
    assert np.sqrt(np.mean(err ** 2)) == pytest.approx(residual, rel=1e-9)
    # ... as far as a constant target can: the error is zero-mean per joint (the least-squares optimum),
    # a small fraction of the torque, and any other target does worse
    np.testing.assert_allclose(err.mean(axis=0), 0.0, atol=1e-12)
    assert residual < 0.3 * np.sqrt(np.mean(tau ** 2))
    rng = np.random.default_rng(0)
    for _ in range(20):
        other, _ = fit_eco_action(q, qd, tau)
        other = other + rng.normal(0.0, 0.05, 10)
        e = kp * (Q0 + 0.25 * other - q) - kd * qd - tau
        assert np.sqrt(np.mean(e ** 2)) > residual


def test_label_is_exact_for_a_pd_teacher():
    rng = np.random.default_rng(1)
    kp, kd = eco_gains()
    a_true = rng.normal(0.0, 2.0, 10)
    q, qd = Q0 + rng.normal(0.0, 0.2, (10, 10)), rng.normal(0.0, 2.0, (10, 10))
    tau = kp * (Q0 + 0.25 * a_true - q) - kd * qd
    action, residual = fit_eco_action(q, qd, tau)
    np.testing.assert_allclose(action, a_true, atol=1e-12)
    assert residual < 1e-12
    # a label beyond the action range is clipped to it
    big, _ = fit_eco_action(q, qd, tau + 1e3)
    assert np.all(big == 18.0)


def test_teacher_steps_on_the_eco_clock():
    teacher = ClockedWalker(TeacherConfig())
    r = run_controller(teacher, 1.6, seed=0, pose="eco_default", commands=[CommandEvent(0.0, 0.15, 0.0, 0.0)])
    assert not r.summary["fell"]
    walk = [t for t, mode in teacher.mode_log if mode == "walk"]
    assert walk and walk[0] == pytest.approx(0.275, abs=1e-9)
    assert teacher.steps >= 4 and teacher.clock_error() < 1e-9
    # from the second step on, the feet's contacts follow the ECO schedule's stance halves
    tr = r.trajectory
    contact = tr["contact"].reshape(-1, 2, 2).any(-1)
    later = tr["t"] > 0.6
    assert np.mean(contact[later] == stance_mask(tr["t"][later] / 0.55)) > 0.9


def test_hold_action_is_the_fit_over_the_first_order_predicted_hold(recorded):
    from rl_bridge.distill.labels import HOLD_LEAD_S, hold_action

    kp, kd = eco_gains()
    q, qd, tau = recorded["q"][320], recorded["qdot"][320], recorded["tau_teacher"][320]
    action = hold_action(q, qd, tau)
    # by hand: q* = q + 4.5 ms qdot + (tau + Kd qdot) / Kp
    np.testing.assert_allclose(action, (q + 0.0045 * qd + (tau + kd * qd) / kp - Q0) / 0.25, atol=1e-12)
    # the least-squares fit over the hold predicted to first order (q_k = q + k dt qdot, qdot and tau
    # held) is the same action: the PD's torque over the hold is centred on the teacher's
    k = np.arange(10)[:, None]
    fitted, _ = fit_eco_action(q + k * 0.001 * qd, np.tile(qd, (10, 1)), np.tile(tau, (10, 1)))
    np.testing.assert_allclose(action, fitted, atol=1e-12)
    assert HOLD_LEAD_S == pytest.approx(np.mean(np.arange(10)) * 0.001)
    # without the lead it is the first tick's exact target: the PD gives the teacher's torque there
    a0 = hold_action(q, qd, tau, lead_s=0.0)
    np.testing.assert_allclose(kp * (Q0 + 0.25 * a0 - q) - kd * qd, tau, atol=1e-12)
    with pytest.raises(ValueError, match="lead_s"):
        hold_action(q, qd, tau, lead_s=-0.001)
    with pytest.raises(ValueError, match="Kp"):
        hold_action(q, qd, tau, kp=np.zeros(10))
