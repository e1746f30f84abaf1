"""The actuator interface: PD law, limits, delay, noise, strength, arms, bad commands."""

import numpy as np
import pytest

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig, ActuatorInterface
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
