import math

import numpy as np
import pytest

from models.bruce_data import total_mass
from planners.capturability import (capturable_impulse, capture_distances, capture_region,
                                    max_recoverable_dcm_offset, mid_step_capture_distance,
                                    recoverable_velocity)
from planners.config import StepPlannerConfig
from planners.lip import dcm_propagate

CFG = StepPlannerConfig()
W = CFG.omega


def test_recursion_hand_values():
    d = capture_distances(3, l_max=0.2, r_max=0.05, omega=W, step_time=0.2)
    e = math.exp(-W * 0.2)
    assert d[0] == 0.05
    assert d[1] == pytest.approx(0.2 * e + 0.05)
    assert d[2] == pytest.approx((0.2 + d[1] - 0.05) * e + 0.05)
    assert np.all(np.diff(d) > 0)
    assert float(recoverable_velocity(d[1], W)) == pytest.approx(W * d[1])


def test_mid_step_matches_lip_integration():
    """With the CoP held at r_max, the boundary d_1(t_r) lands the DCM exactly on l_max + r_max."""
    l_max, r_max, t_r = 0.2, 0.05, 0.13
    d1 = mid_step_capture_distance(t_r, l_max, r_max, W)
    for scale, capturable in ((0.999, True), (1.001, False)):
        xi_td = dcm_propagate(scale * d1, r_max, t_r, W)
        # capturable without further steps iff the DCM at touchdown is inside the new foot
        assert (xi_td <= l_max + r_max + 1e-12) == capturable
    assert mid_step_capture_distance(0.2, l_max, r_max, W) == pytest.approx(
        capture_distances(1, l_max, r_max, W, 0.2)[1])


def test_region_reduces_to_1d_recursion_sagittal():
    for n in (1, 2, 3):
        reg = capture_region("r", 0.2, n, CFG, cop_forward=0.05, cop_backward=0.035)
        d = capture_distances(n, CFG.reach_x, 0.05, W, CFG.step_time_min)
        assert reg.x_hi == pytest.approx(d[-1])


def test_region_lateral_inward_needs_two_steps():
    # stance right: the swing (left) foot cannot cross, so a DCM right of the ankle is not
    # capturable in one step, but two steps can catch a little
    one = capture_region("r", 0.2, 1, CFG)
    two = capture_region("r", 0.2, 2, CFG)
    assert one.y_lo > 0.0
    assert two.y_lo < 0.0


@pytest.mark.parametrize("direction", ["forward", "backward", "outward", "inward"])
def test_late_push_is_easier(direction):
    early = max_recoverable_dcm_offset(direction, 0.0)
    late = max_recoverable_dcm_offset(direction, 0.18)
    assert late.dcm_margin > early.dcm_margin > 0


def test_bounds_against_reference_ranges():
    inward = max_recoverable_dcm_offset("inward", 0.0)
    outward = max_recoverable_dcm_offset("outward", 0.0)
    forward1 = max_recoverable_dcm_offset("forward", 0.0, n_steps_max=1)
    # reference: inward 0.13-0.18 m/s at the start of single support; sagittal one step 0.4-0.6+
    assert 0.13 <= inward.velocity <= 0.18
    assert outward.velocity > inward.velocity
    assert 0.4 <= forward1.velocity <= 0.7
    assert inward.impulse == pytest.approx(total_mass() * inward.velocity)  # the model's mass by default
    assert capturable_impulse("inward", 0.0, mass=4.8) == pytest.approx(4.8 * inward.velocity)


def test_mirror_symmetry_and_angles():
    r = max_recoverable_dcm_offset("inward", 0.05, "r")
    l = max_recoverable_dcm_offset("inward", 0.05, "l")
    assert r.dcm_margin == pytest.approx(l.dcm_margin)
    # inward for a right stance foot is -y (angle -pi/2)
    a = max_recoverable_dcm_offset(-math.pi / 2, 0.05, "r")
    assert a.dcm_margin == pytest.approx(r.dcm_margin)
    with pytest.raises(ValueError, match="direction"):
        max_recoverable_dcm_offset("up", 0.0)
