"""PolicyController: decimation, targets, clock, commands, non-finite actions, and runs on the bench."""

import numpy as np
import pytest
import torch

from eco_mpc.actuator import ActuatorConfig
from eco_mpc.controllers.protocol import Controller
from eco_mpc.falls import detect_fall
from eco_mpc.runner import CommandEvent, run_controller
from eco_mpc.simulator import SimConfig, Simulator
from eco_mpc.state import readout_with_truth
from models import bruce_data as bd
from rl_bridge.exporters import export_onnx, export_torchscript
from rl_bridge.networks import ActorCritic
from rl_bridge.observations import LEGGED_GYM_SPEC
from rl_bridge.policies import Policy, load_policy
from eco_mpc.controllers.policy import PolicyController, PolicyControllerConfig

Q0 = bd.POSES["eco_default"]
KP = np.array(bd.ECO_KP_LEG * 2)
KD = np.array(bd.ECO_KD_LEG * 2)


class ScriptedPolicy(Policy):
    """Plays back a list of actions and keeps the observations it was given."""

    format = "scripted"

    def __init__(self, actions, obs_dim=600, action_dim=10):
        super().__init__(obs_dim, action_dim)
        self.actions = [np.asarray(a, dtype=float) for a in actions]
        self.seen = []

    def _run(self, batch):
        self.seen.append(batch[0].astype(float))
        return self.actions[min(len(self.seen), len(self.actions)) - 1][None]


def state_at(t, q=None):
    return readout_with_truth(
        t=t, q=Q0.copy() if q is None else q, qdot=np.zeros(16), base_pos=np.array([0.0, 0.0, 0.45]),
        base_quat=np.array([1.0, 0, 0, 0]), base_lin_vel=np.zeros(3), base_ang_vel=np.zeros(3),
        imu_gyro=np.zeros(3), imu_acc=np.array([0, 0, 9.81]), imu_quat=np.array([1.0, 0, 0, 0]),
        contact=np.ones(4, bool), contact_force=np.zeros((4, 3)), tau=np.zeros(16))


def eco_checkpoint(path, zero_actor=False, seed=0):
    torch.manual_seed(seed)
    ac = ActorCritic(600, 195, 10, num_costs=2)
    sd = ac.state_dict()
    if zero_actor:
        sd["actor.6.weight"].zero_()
        sd["actor.6.bias"].zero_()
    torch.save({"model_state_dict": sd, "iter": 0}, path)
    return path


def test_protocol_and_command_fields():
    a = np.linspace(-1, 1, 10)
    c = PolicyController(ScriptedPolicy([a]))
    assert isinstance(c, Controller)
    c.reset(state_at(0.0))
    cmd = c.step(state_at(0.0), 0.0)
    np.testing.assert_allclose(cmd.q_des[:10], Q0[:10] + 0.25 * a)
    np.testing.assert_allclose(cmd.q_des[10:], Q0[10:])
    np.testing.assert_allclose(cmd.kp, np.r_[KP, np.zeros(6)])
    np.testing.assert_allclose(cmd.kd, np.r_[KD, np.zeros(6)])
    assert cmd.tau_ff is None and not cmd.command_arms
    assert c.start_pose == "eco_default"


def test_decimation_holds_targets_between_policy_steps():
    acts = [np.full(10, 0.1 * (k + 1)) for k in range(5)]
    p = ScriptedPolicy(acts)
    c = PolicyController(p)
    c.reset(state_at(0.0))
    targets = [c.step(state_at(k * 1e-3), k * 1e-3).q_des[0] for k in range(25)]
    assert len(p.seen) == 3  # physics steps 0, 10, 20
    np.testing.assert_allclose(targets[:10], Q0[0] + 0.025)
    np.testing.assert_allclose(targets[10:20], Q0[0] + 0.05)
    np.testing.assert_allclose(targets[20:], Q0[0] + 0.075)
    assert c.stats()["policy_steps"] == 3


def test_previous_action_is_clipped_and_fed_back():
    big = np.r_[30.0, -25.0, np.zeros(8)]
    p = ScriptedPolicy([big, np.zeros(10)])
    c = PolicyController(p)
    c.reset(state_at(0.0))
    first = c.step(state_at(0.0), 0.0)
    np.testing.assert_allclose(first.q_des[:2], Q0[:2] + 0.25 * np.array([18.0, -18.0]))
    for k in range(1, 11):
        c.step(state_at(k * 1e-3), k * 1e-3)
    newest = p.seen[1][-40:]
    np.testing.assert_allclose(newest[25:35], np.r_[18.0, -18.0, np.zeros(8)])
    np.testing.assert_allclose(p.seen[0][-40:][25:35], 0.0)  # zero before the first action
    np.testing.assert_allclose(p.seen[1][-80:-40], p.seen[0][-40:])  # history moves by one frame


def test_clock_counts_from_reset_and_command_is_settable():
    p = ScriptedPolicy([np.zeros(10)])
    c = PolicyController(p, command=(0.1, 0.0, 0.0))
    c.reset(state_at(5.0))
    c.step(state_at(5.0), 5.0)
    np.testing.assert_allclose(p.seen[0][-40:][:5], [0.0, 1.0, 0.2, 0.0, 0.0], atol=1e-12)
    c.set_command(0.15, -0.05, 0.3)
    for k in range(1, 138):
        t = 5.0 + k * 1e-3
        c.step(state_at(t), t)
    # policy steps at 0, 10, ..., 130 ms; the 14th sees t = 0.13 s
    np.testing.assert_allclose(p.seen[-1][-40:][:2], [np.sin(2 * np.pi * 0.13 / 0.55), np.cos(2 * np.pi * 0.13 / 0.55)])
    np.testing.assert_allclose(p.seen[-1][-40:][2:5], [0.3, -0.1, 0.3])
    c.set_command(0.2, stop=True)
    np.testing.assert_array_equal(c.command, 0.0)
    with pytest.raises(ValueError, match="3 finite values"):
        c.set_command(float("nan"))


def test_nonfinite_actions_hold_the_last_target_and_are_counted():
    good = np.full(10, 0.4)
    p = ScriptedPolicy([good, np.full(10, np.nan), np.r_[np.inf, np.zeros(9)], np.zeros(10)])
    c = PolicyController(p)
    c.reset(state_at(0.0))
    qs = [c.step(state_at(k * 1e-3), k * 1e-3).q_des.copy() for k in range(40)]
    assert c.stats()["nonfinite_actions"] == 2
    np.testing.assert_allclose(qs[15][:10], Q0[:10] + 0.1)
    np.testing.assert_allclose(qs[25][:10], Q0[:10] + 0.1)
    np.testing.assert_allclose(qs[35][:10], Q0[:10])
    # the previous-action observation kept the last finite action, not the NaN
    np.testing.assert_allclose(p.seen[3][-40:][25:35], good)
    assert all(np.all(np.isfinite(q)) for q in qs)
    c.reset(state_at(1.0))
    assert c.stats()["nonfinite_actions"] == 0


def test_actuator_config_follows_torque_mode():
    c = PolicyController(ScriptedPolicy([np.zeros(10)]))
    cfg = c.actuator_config()
    assert isinstance(cfg, ActuatorConfig) and cfg.limit == "clamp" and cfg.clamp_nm == 8.5
    assert c.actuator_config(delay_s=0.005).delay_s == 0.005
    env = PolicyController(ScriptedPolicy([np.zeros(10)]), torque_mode="envelope").actuator_config()
    assert env.limit == "envelope"
    assert c.config()["torque_mode"] == "clamp" and c.config()["obs_spec"] == "eco"


def test_config_validation_and_size_errors(tmp_path):
    with pytest.raises(ValueError, match="torque_mode"):
        PolicyControllerConfig(torque_mode="soft")
    with pytest.raises(ValueError, match="decimation"):
        PolicyControllerConfig(decimation=0)
    with pytest.raises(ValueError, match="kp needs 5 or 10"):
        PolicyControllerConfig(kp=(1.0, 2.0))
    with pytest.raises(ValueError, match="default_pose"):
        PolicyControllerConfig(default_pose="crouch")
    with pytest.raises(ValueError, match=r"600.*42"):
        PolicyController(ScriptedPolicy([np.zeros(10)], obs_dim=600), obs_spec=LEGGED_GYM_SPEC)
    with pytest.raises(ValueError, match="11 actions"):
        PolicyController(ScriptedPolicy([np.zeros(11)], action_dim=11))
    assert PolicyController(ScriptedPolicy([np.zeros(10)], obs_dim=42), obs_spec="legged_gym").builder.obs_dim == 42


# --- on the MuJoCo bench -------------------------------------------------------------------------

def test_random_eco_checkpoint_runs_2s_and_the_fall_is_reported(tmp_path):
    path = eco_checkpoint(tmp_path / "model_0.pt")
    fall_times = []
    for f in (path, export_torchscript(path, tmp_path / "p.jit"), export_onnx(path, tmp_path / "p.onnx")):
        c = PolicyController(f)
        # keep running after the fall: the full 2 s must go through without an exception
        result = run_controller(c, 2.0, seed=0, pose=c.start_pose, record=False, stop_on_fall=False,
                                commands=[CommandEvent(0.0, 0.1, 0.0, 0.0)])
        s = result.summary
        assert s["sim_time_s"] == pytest.approx(2.0)
        assert s["controller"] == "policy" and s["actuator"].limit == "clamp"
        assert s["fell"] is True and isinstance(s["fall_reason"], str) and 0.0 < s["fall_time_s"] < 2.0
        cs = s["controller_stats"]
        assert cs["policy_steps"] == 200 and cs["nonfinite_actions"] == 0
        assert np.allclose(c.command, [0.1, 0.0, 0.0])
        fall_times.append(s["fall_time_s"])
    # the three runtimes of one network drive the robot the same way
    assert max(fall_times) - min(fall_times) <= 0.005


def test_zero_action_policy_holds_the_eco_pose_3s_under_stiff_pd(tmp_path):
    # The zero-action policy turns the controller into a joint PD on q0. ECO's own gains are too soft
    # for that (2 x ankle Kp 1.5 N m/rad against m g h ~ 17 N m/rad: it tips over in ~0.8 s, the
    # policy must balance actively), so this end-to-end check of joint order, signs and the PD path
    # uses stiffer leg gains through the same controller.
    c = PolicyController(eco_checkpoint(tmp_path / "zero.pt", zero_actor=True),
                         kp=(30.0, 40.0, 30.0, 40.0, 20.0), kd=(1.0, 1.0, 1.0, 1.0, 0.5))
    result = run_controller(c, 3.0, seed=0, pose="eco_default", record=True)
    s = result.summary
    assert not s["fell"], s["fall_reason"]
    assert s["sim_time_s"] == pytest.approx(3.0)
    assert abs(s["base_height_m"] - s["nominal_base_height_m"]) < 0.02
    q_end = result.trajectory["q"][-1]
    np.testing.assert_allclose(q_end[:10], Q0[:10], atol=0.06)
    np.testing.assert_allclose(q_end[10:], Q0[10:], atol=0.1)
    assert c.stats()["policy_steps"] == 300


def test_applied_torque_is_the_eco_pd_on_the_policy_target(tmp_path):
    # ECO gains and the 8.5 N m clamp: the interface applies exactly Kp (q0 + 0.25 a - q) - Kd qdot
    policy = load_policy(eco_checkpoint(tmp_path / "m.pt", seed=3))
    c = PolicyController(policy)
    sim = Simulator(SimConfig(), actuator_config=c.actuator_config())
    state = sim.reset(pose="eco_default", seed=1)
    sensors = sim.sense()
    c.reset(sensors)
    for k in range(30):
        cmd = c.step(sensors, sensors.t)
        new = sim.step(cmd)
        expected = np.clip(KP * (cmd.q_des[:10] - state.q[:10]) - KD * state.qdot[:10], -8.5, 8.5)
        np.testing.assert_allclose(new.tau[:10], expected, atol=1e-9)
        arm = 5.0 * (Q0[10:] - state.q[10:]) - 1.0 * state.qdot[10:]
        np.testing.assert_allclose(new.tau[10:], np.clip(arm, -4.0, 4.0), atol=1e-9)
        state, sensors = new, sim.sense()
    np.testing.assert_allclose(c.last_action, np.clip(policy(c.last_observation), -18, 18))
    assert detect_fall(state, sim.nominal_base_height) is None
