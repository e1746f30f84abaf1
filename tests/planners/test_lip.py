import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from models.bruce_data import total_mass
from planners.lip import (com_propagate, dcm_from_com, dcm_jump_from_impulse, dcm_propagate,
                          effective_cop, impulse_from_dcm_jump, instantaneous_capture_point, lip_omega,
                          nominal_dcm_offset, nominal_step)

W = lip_omega(0.365)


def _integrate(c0, cdot0, p, T):
    def rhs(_, y):
        return np.concatenate((y[2:], W * W * (y[:2] - p)))

    sol = solve_ivp(rhs, (0.0, T), np.concatenate((c0, cdot0)), rtol=1e-12, atol=1e-13,
                    method="DOP853", dense_output=True)
    return sol


def test_omega_value():
    assert W == pytest.approx(5.184, abs=1e-3)
    with pytest.raises(ValueError, match="z_com"):
        lip_omega(-0.1)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_com_closed_form_matches_integration(seed):
    rng = np.random.default_rng(seed)
    c0, cdot0, p = rng.normal(0, 0.05, 2), rng.normal(0, 0.3, 2), rng.normal(0, 0.05, 2)
    ts = np.linspace(0.0, 0.4, 9)
    sol = _integrate(c0, cdot0, p, 0.4)
    c, cdot = com_propagate(c0, cdot0, p, ts, W)
    y = sol.sol(ts).T
    np.testing.assert_allclose(c, y[:, :2], atol=1e-6, rtol=0)
    np.testing.assert_allclose(cdot, y[:, 2:], atol=1e-6, rtol=0)
    # DCM closed form agrees with the DCM of the integrated CoM
    xi = dcm_propagate(dcm_from_com(c0, cdot0, W), p, ts, W)
    np.testing.assert_allclose(xi, y[:, :2] + y[:, 2:] / W, atol=1e-6, rtol=0)


def test_scalar_time_and_capture_point_alias():
    c, cdot = com_propagate([0.01, 0.0], [0.1, 0.0], [0.0, 0.0], 0.2, W)
    assert c.shape == (2,)
    xi = instantaneous_capture_point(c, cdot, W)
    # a CoP on the capture point brings the CoM to rest there: xi stays constant
    np.testing.assert_allclose(dcm_propagate(xi, xi, 0.3, W), xi, atol=1e-15)
    c2, cdot2 = com_propagate(c, cdot, xi, 3.0, W)
    np.testing.assert_allclose(c2, xi, atol=1e-6)
    np.testing.assert_allclose(cdot2, 0.0, atol=1e-5)


@pytest.mark.parametrize("side", ["l", "r"])
@pytest.mark.parametrize("vx,vy", [(0.0, 0.0), (0.15, 0.0), (0.1, -0.08)])
def test_nominal_offsets_are_periodic(side, vx, vy):
    Ts, dy = 0.24, 0.08
    E = math.exp(W * Ts)
    other = "l" if side == "r" else "r"
    b = nominal_dcm_offset(vx, vy, Ts, dy, side, W)
    b_next = nominal_dcm_offset(vx, vy, Ts, dy, other, W)
    L = nominal_step(vx, vy, Ts, dy, side)
    # step transition: DCM at the end of the step = next foothold + next offset
    np.testing.assert_allclose(L + b_next, E * b, atol=1e-14)
    # the LIP itself: the DCM starts at p + b, diverges from the CoP p for Ts, and the next step
    # (foothold p + L) starts at offset b_next; a second step brings the first offset back
    p = np.array([0.3, -0.1])
    xi_end = dcm_propagate(p + b, p, Ts, W)
    np.testing.assert_allclose(xi_end - (p + L), b_next, atol=1e-12)
    p_next = p + L
    xi_end2 = dcm_propagate(xi_end, p_next, Ts, W)
    np.testing.assert_allclose(xi_end2 - (p_next + nominal_step(vx, vy, Ts, dy, other)), b, atol=1e-12)


def test_nominal_offset_hand_values():
    E = math.exp(W * 0.24)
    b = nominal_dcm_offset(0.1, 0.0, 0.24, 0.08, "r", W)
    assert b[0] == pytest.approx(0.024 / (E - 1))
    assert b[1] == pytest.approx(0.08 / (E + 1))  # right stance: DCM starts inboard (+y)
    assert nominal_dcm_offset(0.0, 0.0, 0.24, 0.08, "l", W)[1] < 0
    with pytest.raises(ValueError, match="stance_side"):
        nominal_dcm_offset(0.0, 0.0, 0.24, 0.08, "x", W)


def test_impulse_dcm_jump():
    # by hand: J = 2 N s on m = 5 kg at omega = 4 1/s: dv = 0.4 m/s, d xi = dv / omega = 0.1 m
    assert float(dcm_jump_from_impulse(2.0, 5.0, 4.0)) == pytest.approx(0.1, rel=1e-15)
    assert float(impulse_from_dcm_jump(0.1, 5.0, 4.0)) == pytest.approx(2.0, rel=1e-15)
    # BRUCE (the model's 4.4497 kg, omega = sqrt(9.81 / 0.365) = 5.18428 1/s): 1 N s is
    # 1 / 4.4497 = 0.22473 m/s and 0.22473 / 5.18428 = 0.043349 m of DCM (the reference's
    # "about 0.21 m/s and 4 cm" is for 4.8 kg)
    m = total_mass()
    assert m == pytest.approx(4.4497, abs=1e-4)
    assert W == pytest.approx(5.18428, abs=1e-5)
    assert float(dcm_jump_from_impulse(1.0, m, W)) == pytest.approx(0.043349, abs=1e-6)
    assert float(impulse_from_dcm_jump(dcm_jump_from_impulse(2.5, m, W), m, W)) == pytest.approx(2.5)
    # a velocity kick dv changes xi = c + cdot / omega by dv / omega
    c, cd = np.zeros(2), np.array([0.1, 0.0])
    jump = dcm_from_com(c, cd + np.array([1.0 / m, 0.0]), W) - dcm_from_com(c, cd, W)
    np.testing.assert_allclose(jump, [float(dcm_jump_from_impulse(1.0, m, W)), 0.0], atol=1e-15)



def test_effective_cop_inverts_the_dcm_motion_by_hand():
    # omega t = ln 2: E = 2, so p = (xi1 - 2 xi0) / (1 - 2) = 2 xi0 - xi1; xi0 = 1, xi1 = 3 gives p = -1
    # (check: -1 + (1 - (-1)) * 2 = 3)
    assert effective_cop(1.0, 3.0, 1.0, math.log(2.0)) == pytest.approx(-1.0)
    # and it recovers the CoP that dcm_propagate ran with, per axis
    p, xi0, omega = np.array([0.003, -0.001]), np.array([-0.02, 0.03]), 5.18
    xi1 = dcm_propagate(xi0, p, 0.28, omega)
    np.testing.assert_allclose(effective_cop(xi0, xi1, 0.28, omega), p, atol=1e-12)


@pytest.mark.parametrize("t", [0.0, -0.1, float("nan")])
def test_effective_cop_refuses_an_empty_interval(t):
    with pytest.raises(ValueError, match="positive duration"):
        effective_cop(0.0, 0.0, t, 5.0)
