"""Energy meters on hand-computed torque and velocity sequences."""

import numpy as np
import pytest

from eco_mpc.energy import EnergyMeter, power_terms
from models.actuation import joint_to_motor_torque


def test_mechanical_meters_by_hand():
    meter = EnergyMeter(dt=0.001, winding_resistance=0.0, policy_decimation=2)
    tau = np.zeros(16)
    qdot = np.zeros(16)
    # step 1: yaw_l +2 N m at +3 rad/s (6 W, positive); step 2: the same joint at -3 rad/s (6 W, negative)
    tau[0], qdot[0] = 2.0, 3.0
    meter.update(tau, qdot)
    qdot[0] = -3.0
    meter.update(tau, qdot)
    # arms are not metered
    tau[12], qdot[12] = 100.0, 100.0
    meter.update(tau * 0, qdot * 0)
    meter.update(tau, qdot * 0)
    s = meter.summary(distance_m=0.0, mass_kg=4.45)
    assert meter.energy_j[0] == pytest.approx(0.012)
    assert meter.energy_j[1] == pytest.approx(0.006)
    assert s["mech_power_w"] == pytest.approx(0.012 / 0.004)
    assert s["positive_power_w"] == pytest.approx(0.006 / 0.004)
    # ECO sum: samples at steps 0 and 2 (decimation 2), no dt
    assert s["eco_step_sum"] == pytest.approx(6.0 + 0.0)
    assert s["cot"] is None


def test_motor_power_shows_circulating_power():
    # hip pitch and roll torques that cancel in joint power but not at the motors:
    # tau = (pitch 1, roll 1), qdot = (pitch 1, roll -1): joint power 1 - 1 = 0 in sum, |.| = 2
    tau = np.zeros(10)
    qdot = np.zeros(10)
    tau[1], tau[2] = 1.0, 1.0
    qdot[1], qdot[2] = 1.0, -1.0
    p_abs, p_pos, p_mot, _ = power_terms(tau, qdot, 0.0)
    assert p_abs == pytest.approx(2.0)
    assert p_pos == pytest.approx(1.0)
    # motors: tau_m = (0.5 - 0.5, -0.5 - 0.5) = (0, -1); w_m = A^-1 qdot: b2 - b3 = 2, -(b2 + b3) = -2 -> b = (2, 0)
    assert p_mot == pytest.approx(0.0)


def test_joule_term_by_hand():
    tau = np.zeros(10)
    tau[0] = 3.5  # yaw motor torque magnitude 3.5 N m -> 10 A
    p = power_terms(tau, np.zeros(10), 0.2)
    assert abs(joint_to_motor_torque(tau)[0]) == pytest.approx(3.5)
    assert p[3] == pytest.approx(0.2 * 10.0 ** 2)


def test_cot_and_energy_per_metre():
    meter = EnergyMeter(dt=0.001, winding_resistance=0.0)
    tau, qdot = np.zeros(16), np.zeros(16)
    tau[3], qdot[3] = 2.0, 1.0  # 2 W
    for _ in range(1000):
        meter.update(tau, qdot)
    s = meter.summary(distance_m=0.1, mass_kg=5.0)
    assert s["mech_power_w"] == pytest.approx(2.0)
    assert s["cot"] == pytest.approx(2.0 / (5.0 * 9.81 * 0.1))
    assert s["energy_per_m_j"] == pytest.approx(20.0)
    assert s["eco_energy_j"] == pytest.approx(100 * 2.0 * 0.01)


def test_chunked_metering_equals_step_by_step_sums():
    """The meter buffers steps; reading it at any point must include every step, across chunk edges."""
    rng = np.random.default_rng(3)
    tau, qdot = rng.normal(size=(2503, 16)), rng.normal(size=(2503, 16))
    meter = EnergyMeter(dt=0.001, winding_resistance=0.3, policy_decimation=7, chunk=1000)
    expect = np.zeros(4)
    eco = 0.0
    for k in range(2503):
        meter.update(tau[k], qdot[k])
        p = power_terms(tau[k, :10], qdot[k, :10], 0.3)
        expect += p * 0.001
        eco += p[0] if k % 7 == 0 else 0.0
        if k in (0, 999, 1000, 1777, 2502):
            np.testing.assert_allclose(meter.energy_j, expect, rtol=1e-12)
            assert meter.eco_step_sum == pytest.approx(eco, rel=1e-12)
    assert meter.steps == 2503
