"""The actuator interface and its law (actuator_torques): PD, limits, delay, noise, strength, arms,
batches, bad commands."""

import numpy as np
import pytest

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig, ActuatorInterface, actuator_torques
from models import bruce_data as bd


def make(**kw):
    act = ActuatorInterface(ActuatorConfig(**kw))
    act.reset(np.random.default_rng(0))
    return act


def test_pd_law_by_hand():
    act = make(limit="clamp", clamp_nm=100.0)
    q = np.full(16, 0.1)
    qdot = np.full(16, -0.2)
    cmd = ActuatorCommand(tau_ff=np.full(16, 0.5), q_des=np.full(16, 0.3), qdot_des=np.full(16, 0.1),
                          kp=np.full(16, 10.0), kd=np.full(16, 2.0))
    act.submit(cmd)
    tau = act.torques(q, qdot)
    # 0.5 + 10 (0.3 - 0.1) + 2 (0.1 + 0.2) = 3.1
    np.testing.assert_allclose(tau[:10], 3.1)


def test_arms_held_at_nominal_unless_commanded():
    act = make()
    q = np.zeros(16)
    act.submit(ActuatorCommand())
    tau = act.torques(q, np.zeros(16))
    np.testing.assert_allclose(tau[10:], np.clip(5.0 * np.array(bd.ARM_NOMINAL_R + bd.ARM_NOMINAL_L), -4, 4))
    act.submit(ActuatorCommand(tau_ff=np.full(16, 1.0), command_arms=True))
    np.testing.assert_allclose(act.torques(q, np.zeros(16))[10:], 1.0)


def test_clamp_mode_is_per_joint():
    act = make(limit="clamp", clamp_nm=8.5)
    act.submit(ActuatorCommand(tau_ff=np.array([20.0, -20, 3, 9, -9] * 2 + [0] * 6)))
    np.testing.assert_allclose(act.torques(np.zeros(16), np.zeros(16))[:5], [8.5, -8.5, 3, 8.5, -8.5])


def test_envelope_mode_allows_21_nm_hip_pitch_but_not_11_nm_yaw():
    act = make()
    act.submit(ActuatorCommand(tau_ff=np.array([11.0, 21.0, 0, 0, 0] * 2 + [0] * 6)))
    tau = act.torques(np.zeros(16), np.zeros(16))
    np.testing.assert_allclose(tau[:2], [10.5, 21.0])


def test_delay_in_whole_steps():
    act = make(limit="clamp", clamp_nm=100.0, delay_s=0.003)
    out = []
    for k in range(6):
        act.submit(ActuatorCommand(tau_ff=np.full(16, float(k))))
        out.append(act.torques(np.zeros(16), np.zeros(16))[0])
    # the first command serves until three newer ones exist
    assert out == [0.0, 0.0, 0.0, 0.0, 1.0, 2.0]


def test_motor_strength_and_noise():
    act = make(limit="clamp", clamp_nm=100.0, motor_strength=0.5)
    act.submit(ActuatorCommand(tau_ff=np.full(16, 2.0)))
    np.testing.assert_allclose(act.torques(np.zeros(16), np.zeros(16))[:10], 1.0)
    noisy = make(limit="clamp", clamp_nm=100.0, torque_noise_std=0.1)
    samples = []
    for _ in range(2000):
        noisy.submit(ActuatorCommand())
        samples.append(noisy.torques(np.zeros(16), np.zeros(16))[:10])
    assert np.std(samples) == pytest.approx(0.1, rel=0.05)


@pytest.mark.parametrize("field,value,msg", [("tau_ff", np.zeros(15), "shape"),
                                             ("q_des", np.full(16, np.nan), "non-finite")])
def test_bad_commands_name_the_field(field, value, msg):
    act = make()
    with pytest.raises(ValueError, match=f"{field}.*{msg}"):
        act.submit(ActuatorCommand(**{field: value}))


def test_config_ranges():
    with pytest.raises(ValueError, match="limit"):
        ActuatorConfig(limit="soft")
    with pytest.raises(ValueError, match="delay_s"):
        ActuatorConfig(delay_s=1.0)


ARM_POSE = np.array(bd.ARM_NOMINAL_R + bd.ARM_NOMINAL_L)


def test_law_leg_pd_strength_clamp_and_arm_hold_by_hand():
    cfg = ActuatorConfig(limit="clamp", clamp_nm=1.0)
    q, qdot = np.full((2, 16), 0.1), np.full((2, 16), -0.2)
    # a leg-only command for two robots: 10 (0.3 - 0.1) + 2 (0 + 0.2) = 2.4 N m, times 0.5 or 0.25
    tau = actuator_torques(cfg, q, qdot, q_des=np.full((2, 10), 0.3), kp=np.full((2, 10), 10.0),
                           kd=np.full((2, 10), 2.0), strength=np.array([[0.5], [0.25]]))
    np.testing.assert_allclose(tau[0, :10], 1.0)  # 1.2 clamped to 1 N m
    np.testing.assert_allclose(tau[1, :10], 0.6)
    # arms held: 5 (pose - 0.1) - 1 (-0.2), limited to +-4 N m
    arms = [-3.8, 4.0, 4.0, 3.2, -4.0, -4.0]
    np.testing.assert_allclose(tau[:, 10:], [arms, arms], atol=1e-12)
    assert bd.ARM_TORQUE_LIMIT == cfg.arm_torque_limit == 4.0 and cfg.arm_kp == bd.ARM_KP


def test_law_envelope_clips_the_motors_not_the_joints():
    cfg = ActuatorConfig()  # envelope at 10.5 N m per motor
    # hip pitch 15 and roll 10 ask motor B for -(15 + 10) / 2 = -12.5 N m: it gives -10.5, motor A keeps
    # (15 - 10) / 2 = 2.5, so the joints get pitch 2.5 + 10.5 = 13 and roll -(2.5 - 10.5) = 8
    leg = [11.0, 15.0, 10.0, 0.0, 0.0]
    tau = actuator_torques(cfg, np.zeros(16), np.zeros(16), tau_ff=np.array(leg + leg + [0.0] * 6), command_arms=True)
    np.testing.assert_allclose(tau[:10], [10.5, 13.0, 8.0, 0.0, 0.0] * 2, atol=1e-12)
    np.testing.assert_array_equal(tau[10:], 0.0)


def test_law_strength_then_noise_on_the_legs_only_and_commanded_arms():
    cfg = ActuatorConfig(limit="clamp", clamp_nm=100.0, motor_strength=0.5)
    tau_ff = np.array([2.0] * 10 + [3.0, -3.0, 10.0, -10.0, 0.0, 1.0])
    tau = actuator_torques(cfg, np.zeros(16), np.zeros(16), tau_ff=tau_ff, noise=np.full(10, 0.25), command_arms=True)
    np.testing.assert_allclose(tau[:10], 1.25)  # 2 x 0.5 + 0.25 (noise after strength)
    np.testing.assert_allclose(tau[10:], [3.0, -3.0, 4.0, -4.0, 0.0, 1.0])  # no strength, arm limit
    np.testing.assert_array_equal(tau_ff[:2], [2.0, 2.0])  # the command is not modified
    # an explicit strength overrides the config's; without a command the legs are limp
    tau = actuator_torques(cfg, np.zeros(16), np.zeros(16), tau_ff=tau_ff, strength=2.0)
    np.testing.assert_allclose(tau[:10], 4.0)
    np.testing.assert_allclose(tau[10:], np.clip(bd.ARM_KP * ARM_POSE, -4.0, 4.0))
    np.testing.assert_array_equal(actuator_torques(cfg, np.zeros(16), np.zeros(16))[:10], 0.0)
    with pytest.raises(ValueError, match="command_arms"):
        actuator_torques(cfg, np.zeros(16), np.zeros(16), kp=np.ones(10), q_des=np.ones(10), command_arms=True)


@pytest.mark.parametrize("limit", ["envelope", "clamp"])
def test_law_on_a_batch_is_the_law_on_each_row_bit_for_bit(limit):
    rng = np.random.default_rng(5)
    cfg = ActuatorConfig(limit=limit, clamp_nm=6.0)
    n = 7
    q, qdot = rng.normal(0, 0.5, (n, 16)), rng.normal(0, 3.0, (n, 16))
    cmd = {k: rng.normal(0, 5.0, (n, 16)) for k in ("tau_ff", "q_des", "qdot_des", "kp", "kd")}
    strength, noise = rng.uniform(0.8, 1.2, (n, 1)), rng.normal(0, 0.3, (n, 10))
    out = np.full((n, 16), np.nan)
    tau = actuator_torques(cfg, q, qdot, **cmd, strength=strength, noise=noise, out=out)
    assert tau is out
    for i in range(n):
        row = actuator_torques(cfg, q[i], qdot[i], **{k: v[i] for k, v in cmd.items()}, strength=strength[i, 0],
                               noise=noise[i])
        np.testing.assert_array_equal(tau[i], row)
    # the interface is the law on its active command
    act = ActuatorInterface(ActuatorConfig(limit=limit, clamp_nm=6.0, motor_strength=float(strength[0, 0])))
    act.submit(ActuatorCommand(**{k: v[0] for k, v in cmd.items()}, command_arms=True))
    np.testing.assert_array_equal(act.torques(q[0], qdot[0]),
                                  actuator_torques(cfg, q[0], qdot[0], **{k: v[0] for k, v in cmd.items()},
                                                   strength=strength[0, 0], command_arms=True))
