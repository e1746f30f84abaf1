"""The noise-matched read-out filters: the noise estimate from differences, the joint filter on
noisy encoders and on the datasheet's differenced rates, and the orientation filter with a gyro bias."""

from __future__ import annotations

import math

import numpy as np
import pytest

from eco_mpc.controllers.sensor_filters import (WINDOW, JointFilter, OrientationFilter, noise_sigma,
                                                scalar_gain)
from models.rotations import exp3, log3

DT = 0.001


@pytest.mark.parametrize("order", [1, 2])
def test_noise_sigma_reads_white_noise_under_a_smooth_signal(order):
    rng = np.random.default_rng(1)
    t = np.arange(5000) * DT
    x = 0.3 * np.sin(2 * math.pi * 1.5 * t) + rng.normal(0.0, 0.02, t.size)
    assert noise_sigma(np.diff(x, order), order) == pytest.approx(0.02, rel=0.05)


def test_scalar_gain_is_the_fixed_point_of_the_variance_recursion():
    K = scalar_gain(0.001, 0.03)
    Q, R = 0.001 ** 2, 0.03 ** 2
    P = K * R / (1.0 - K)  # a priori variance behind the gain
    assert P == pytest.approx(P * R / (P + R) + Q, rel=1e-12)


def _joint_run(q_noise: float, qdot_noise: float, differenced: bool, seed: int = 0):
    """A 2 Hz, 0.3 rad swing of 16 joints read with noise; the QP's acceleration is exact."""
    rng = np.random.default_rng(seed)
    f = JointFilter(16, accel_noise=300.0)
    w = 2 * math.pi * 2.0
    err_raw, err_f = [], []
    q_prev = None
    for k in range(3000):
        t = k * DT
        q = 0.3 * np.sin(w * t) * np.ones(16)
        qdot = 0.3 * w * np.cos(w * t) * np.ones(16)
        qddot = -0.3 * w * w * np.sin(w * t) * np.ones(16)
        q_m = q + rng.normal(0.0, q_noise, 16) if q_noise else np.round(q / 4.3e-5) * 4.3e-5
        if differenced:
            qdot_m = qdot if q_prev is None else (q_m - q_prev) / DT
            q_prev = q_m
        else:
            qdot_m = qdot + rng.normal(0.0, qdot_noise, 16)
        q_f, qdot_f = f.update(q_m, qdot_m, qddot)
        if k > 1000:
            err_raw.append((np.abs(q_m - q).mean(), np.abs(qdot_m - qdot).mean()))
            err_f.append((np.abs(q_f - q).mean(), np.abs(qdot_f - qdot).mean()))
    return np.mean(err_raw, axis=0), np.mean(err_f, axis=0), f


def test_the_joint_filter_cleans_eco_level_encoder_noise():
    """ECO's training noise (0.03 rad, 0.6 rad/s): the filtered position is 5 times closer to the
    truth than the read-out (the steady state's sqrt(P) = 4 mrad against 24 mrad: the rate's noise
    integrates into the prediction), the rate 1.5 times."""
    raw, filt, f = _joint_run(0.03, 0.6, differenced=False)
    assert filt[0] < raw[0] / 5.0
    assert filt[1] < raw[1] / 1.5
    assert f.k_q < 0.05 and f.k_v < 0.6


def test_the_joint_filter_passes_quantized_differenced_encoders_through():
    """The datasheet encoders (quantized positions, rates their difference): the position comes out
    as read (its prediction from the rate is the read-out itself) and the rate gain stays near one."""
    raw, filt, f = _joint_run(0.0, 0.0, differenced=True)
    assert filt[0] == pytest.approx(raw[0], rel=1e-6, abs=1e-9)
    assert f.k_v > 0.9


def test_the_joint_filter_passes_the_first_window_through():
    f = JointFilter(2, accel_noise=300.0)
    for k in range(WINDOW - 5):
        q, qdot = f.update(np.array([k * 1.0, -k]), np.array([0.5, 0.5]), None)
        np.testing.assert_array_equal(q, [k * 1.0, -k])


def test_the_orientation_filter_averages_noise_and_learns_the_gyro_bias():
    """A base turning at 0.2 rad/s about a tilted axis, its orientation read with 0.018 rad of white
    noise (ECO's level) and the gyro with a 0.01 rad/s bias: after 4 s the filtered orientation is
    within a third of the noise and the bias is found to 20 %."""
    rng = np.random.default_rng(3)
    omega = np.array([0.05, -0.03, 0.2])
    bias = np.array([0.01, -0.01, 0.005])
    f = OrientationFilter(bias_walk=1e-4)
    R = np.eye(3)
    errs_raw, errs = [], []
    for k in range(6000):
        R = R @ exp3(omega * DT)
        R_m = R @ exp3(rng.normal(0.0, 0.018, 3))
        R_f, w_f = f.update(R_m, omega + bias + rng.normal(0.0, 0.002, 3))
        if k > 4000:
            errs_raw.append(np.linalg.norm(log3(R.T @ R_m)))
            errs.append(np.linalg.norm(log3(R.T @ R_f)))
    assert np.mean(errs) < np.mean(errs_raw) / 3.0
    np.testing.assert_allclose(f.bias, bias, atol=0.2 * np.abs(bias).max())
