"""The sensor model: what it adds to the exact state, by hand and in distribution."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eco_mpc.sensors import (ACC_NOISE_DENSITY, BANDWIDTH_HZ, ENCODER_STEP_RAD, GYRO_NOISE_DENSITY, SensorConfig,
                             SensorModel, perturb_quat)
from eco_mpc.state import GroundTruth


def _truth(t, q, qdot=None):
    return GroundTruth(t=t, q=np.asarray(q, float), qdot=np.zeros(16) if qdot is None else np.asarray(qdot, float),
                       base_pos=np.zeros(3), base_quat=np.array([1.0, 0, 0, 0]), base_lin_vel=np.zeros(3),
                       base_ang_vel=np.zeros(3), contact=np.zeros(4, bool), contact_force=np.zeros((4, 3)),
                       tau=np.arange(16.0))


QUIET_IMU = dict(gyro_bias_std=0.0, acc_bias_std=0.0, tilt_bias_std=0.0, yaw_bias_std=0.0, orientation_noise=0.0)


def test_ideal_sensors_read_the_exact_state():
    m = SensorModel(SensorConfig(model="ideal"))
    m.reset(np.random.default_rng(0))
    q = np.linspace(-1, 1, 16)
    r = m.read(_truth(0.1, q, q * 2), np.array([0.1, 0.2, 0.3]), np.array([0, 0, 9.81]), np.array([1.0, 0, 0, 0]))
    np.testing.assert_array_equal(r.q, q)
    np.testing.assert_array_equal(r.qdot, q * 2)
    np.testing.assert_array_equal(r.imu_gyro, [0.1, 0.2, 0.3])
    np.testing.assert_array_equal(r.tau, np.arange(16.0))
    assert r.truth is None


def test_encoders_quantize_and_differentiate():
    """A joint behind the 9:1 reduction reads in 2 pi / (2^14 * 9) steps; the rate is the difference
    of two successive readings over 1 ms."""
    assert ENCODER_STEP_RAD == pytest.approx(2 * math.pi / (16384 * 9))
    m = SensorModel(SensorConfig(**QUIET_IMU))
    m.reset(np.random.default_rng(0))
    q0 = np.full(16, 0.3)
    q1 = q0 + 0.01
    m.read(_truth(0.0, q0), np.zeros(3), np.zeros(3), np.array([1.0, 0, 0, 0]))
    r = m.read(_truth(0.001, q1), np.zeros(3), np.zeros(3), np.array([1.0, 0, 0, 0]))
    steps = r.q / ENCODER_STEP_RAD
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)
    assert np.abs(r.q - q1).max() <= ENCODER_STEP_RAD / 2 + 1e-15
    expected_rate = (np.round(q1 / ENCODER_STEP_RAD) - np.round(q0 / ENCODER_STEP_RAD)) * ENCODER_STEP_RAD / 0.001
    np.testing.assert_allclose(r.qdot, expected_rate, atol=1e-9)


def test_the_imu_is_one_tick_late():
    m = SensorModel(SensorConfig(**QUIET_IMU))
    m.reset(np.random.default_rng(0))
    quats = [perturb_quat(np.array([1.0, 0, 0, 0]), np.array([0.01 * k, 0, 0])) for k in range(3)]
    reads = [m.read(_truth(0.001 * k, np.zeros(16)), np.zeros(3), np.zeros(3), quats[k]) for k in range(3)]
    np.testing.assert_allclose(reads[1].imu_quat, quats[0], atol=1e-15)
    np.testing.assert_allclose(reads[2].imu_quat, quats[1], atol=1e-15)


def test_datasheet_noise_has_the_documented_spread_and_biases_are_per_run():
    n = 20000
    m = SensorModel(SensorConfig(gyro_bias_std=0.0, acc_bias_std=0.0))
    m.reset(np.random.default_rng(1))
    g = np.array([m.read(_truth(0.0, np.zeros(16)), np.zeros(3), np.zeros(3), np.array([1.0, 0, 0, 0])).imu_gyro
                  for _ in range(n)])
    assert g.std(0) == pytest.approx(np.full(3, GYRO_NOISE_DENSITY * math.sqrt(BANDWIDTH_HZ)), rel=0.05)
    assert abs(g.mean()) < 1e-4
    assert ACC_NOISE_DENSITY * math.sqrt(BANDWIDTH_HZ) == pytest.approx(0.013, rel=0.05)

    def biases(seed):
        s = SensorModel(SensorConfig())
        s.reset(np.random.default_rng(seed))
        return np.r_[s.gyro_bias, s.acc_bias, s.orientation_bias]

    np.testing.assert_array_equal(biases(3), biases(3))
    assert np.abs(biases(3) - biases(4)).min() > 0


def test_extra_training_noise_adds_independently():
    m = SensorModel(SensorConfig(model="ideal", joint_pos_noise=0.03, joint_vel_noise=0.6))
    m.reset(np.random.default_rng(2))
    reads = [m.read(_truth(0.0, np.zeros(16)), np.zeros(3), np.zeros(3), np.array([1.0, 0, 0, 0])) for _ in range(4000)]
    q = np.array([r.q for r in reads])
    v = np.array([r.qdot for r in reads])
    assert q.std() == pytest.approx(0.03, rel=0.05) and v.std() == pytest.approx(0.6, rel=0.05)
    assert abs(np.corrcoef(q[:, 0], v[:, 0])[0, 1]) < 0.05


def test_bad_sensor_settings_are_refused_with_the_field_named():
    with pytest.raises(ValueError, match="gyro_noise"):
        SensorConfig(gyro_noise=-1.0)
    with pytest.raises(ValueError, match="model"):
        SensorConfig(model="perfect")
