"""The floor-slope estimate from foothold pairs (planners.ground_slope): hand-computed cases."""

import math

import numpy as np
import pytest

from planners.ground_slope import GroundSlope

PRIOR = 0.01 ** 2  # the default prior_length squared (m^2)


def _on_plane(gx: float, gy: float, x: float, y: float) -> list:
    return [x, y, gx * x + gy * y]


def test_one_lateral_pair_gives_the_regularised_least_squares_slope():
    # d = (0, 0.08), dz = 0.004: s_y = 0.08 * 0.004 / (0.08^2 + prior), s_x = 0 (not observed)
    g = GroundSlope(memory=4.0, max_slope_deg=6.0)
    assert g.observe([0.1, -0.04, 0.0], [0.1, 0.04, 0.004])
    assert g.gradient[0] == pytest.approx(0.0, abs=1e-15)
    assert g.gradient[1] == pytest.approx(0.08 * 0.004 / (0.08 ** 2 + PRIOR), rel=1e-12)


def test_alternating_footholds_on_a_sideways_slope_converge_to_it():
    gy = math.tan(math.radians(3.0))
    g = GroundSlope(memory=4.0, max_slope_deg=6.0)
    prev = _on_plane(0.0, gy, 0.0, -0.04)
    for k in range(1, 30):
        foot = _on_plane(0.0, gy, 0.028 * k, 0.04 if k % 2 else -0.04)
        assert g.observe(prev, foot)
        prev = foot
    # the prior's pull is prior / (information), a fraction of a percent after a few steps
    assert g.slope_deg[1] == pytest.approx(3.0, abs=0.02)
    assert g.slope_deg[0] == pytest.approx(0.0, abs=0.02)
    # the rise between two points is the gradient's dot product with their distance
    assert g.rise([0.0, 0.0], [0.3, 0.1]) == pytest.approx(g.gradient[0] * 0.3 + g.gradient[1] * 0.1, rel=1e-12)


def test_a_step_edge_is_left_out_and_the_estimate_forgets_an_old_slope():
    g = GroundSlope(memory=2.0, max_slope_deg=6.0)
    # 1 cm up over 3 cm forward is 18 deg: a step, not a slope
    assert not g.observe([0.0, 0.0, 0.0], [0.03, 0.0, 0.01])
    assert g.rejected == 1 and g.observations == 0 and np.all(g.gradient == 0.0)
    gy = math.tan(math.radians(3.0))
    for _ in range(6):
        g.observe([0.0, -0.04, 0.0], [0.0, 0.04, 0.08 * gy])
    assert g.slope_deg[1] == pytest.approx(3.0, abs=0.1)
    # the floor turns level: with lambda = 1/2 the old slope's weight halves per observation
    for _ in range(12):
        g.observe([0.0, -0.04, 0.0], [0.0, 0.04, 0.0])
    assert abs(g.slope_deg[1]) < 0.01


def test_the_gradient_is_clipped_to_the_steepest_slope():
    # 5 deg along x and along y is a 7 deg slope along the diagonal: clipped to 6 deg
    t5, t6 = math.tan(math.radians(5.0)), math.tan(math.radians(6.0))
    g = GroundSlope(memory=10.0, max_slope_deg=6.0, prior_length=1e-6)
    assert g.observe([0.0, 0.0, 0.0], [0.1, 0.0, 0.1 * t5])
    assert g.observe([0.0, 0.0, 0.0], [0.0, 0.1, 0.1 * t5])
    assert float(np.hypot(*g.gradient)) == pytest.approx(t6, rel=1e-12)
    assert g.gradient[0] == pytest.approx(g.gradient[1], rel=1e-9)


@pytest.mark.parametrize("kwargs, message", [
    ({"memory": 0.5, "max_slope_deg": 6.0}, "memory"), ({"memory": 4.0, "max_slope_deg": 0.0}, "max_slope_deg"),
    ({"memory": 4.0, "max_slope_deg": 6.0, "prior_length": 0.0}, "prior_length")])
def test_bad_settings_are_refused_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        GroundSlope(**kwargs)


def test_a_non_finite_point_is_refused_without_touching_the_estimate():
    g = GroundSlope(memory=4.0, max_slope_deg=6.0)
    assert not g.observe([0.0, 0.0, 0.0], [0.0, float("nan"), 0.0])
    assert g.rejected == 1 and np.all(g.gradient == 0.0)


def test_noisy_footholds_pull_the_estimate_toward_level_by_the_measured_noise():
    """Five pairs 0.1 m apart sideways, rises +h, -h, +h, -h, +h (h = 2 mm), no forgetting to speak of.
    With the prior length 0.01 m: s_y = 0.1 h / (5 0.01 + 1e-4); the residuals |dz - 0.1 s_y| have the
    median h - 0.1 s_y, so sigma_dz = 1.4826 (h - 0.1 s_y), the Bayesian weight (sigma_dz / tan 3 deg)^2
    exceeds 1e-4, and s_y = 0.1 h / (0.05 + weight). A clean 3 deg rise keeps the plain estimate."""
    import math

    from planners.ground_slope import MAD_TO_SIGMA

    h = 0.002
    g = GroundSlope(memory=1e9, max_slope_deg=6.0, prior_length=0.01, prior_slope_deg=3.0, noise_window=5,
                    noise_min=5)
    for k in range(5):
        g.observe([0.0, 0.0, 0.0], [0.0, 0.1, h if k % 2 == 0 else -h])
    s_plain = 0.1 * h / (0.05 + 1e-4)
    sigma = MAD_TO_SIGMA * (h - 0.1 * s_plain)
    weight = (sigma / math.tan(math.radians(3.0))) ** 2
    assert weight > 1e-4
    assert g.height_noise == pytest.approx(sigma, rel=1e-9)
    assert g.gradient[1] == pytest.approx(0.1 * h / (0.05 + weight), rel=1e-9)
    assert g.gradient[0] == 0.0
    clean = GroundSlope(memory=1e9, max_slope_deg=6.0, noise_window=5, noise_min=5)
    rise = 0.1 * math.tan(math.radians(3.0))
    for _ in range(5):
        clean.observe([0.0, 0.0, 0.0], [0.0, 0.1, rise])
    assert clean.height_noise < 0.01 * math.tan(math.radians(3.0))  # the regularisation's own residual: under the prior
    assert clean.gradient[1] == pytest.approx(5 * 0.1 * rise / (5 * 0.01 + 1e-4), rel=1e-12)
