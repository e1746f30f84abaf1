"""Summary arithmetic of the runner, by hand."""

import math

import pytest

from eco_mpc.runner import CommandEvent
from eco_mpc.verdict import _commanded_integral, _commanded_yaw_deg, yaw_of


def test_commanded_integrals_with_a_stop_in_between():
    events = [CommandEvent(0.0, 0.1, 0.02, 0.1), CommandEvent(2.0, stop=True), CommandEvent(3.0, 0.1, 0.0, 0.2)]
    # yaw over [1, 4]: 0.1 x 1 s + stop 1 s + 0.2 x 1 s
    assert _commanded_integral(events, 1.0, 4.0, "yaw_rate") == pytest.approx(0.3)
    assert _commanded_integral(events, 0.0, 5.0, "vy") == pytest.approx(0.04)
    assert _commanded_yaw_deg(events, 4.0) == pytest.approx(math.degrees(0.2 + 0.2))


def test_yaw_of_a_quaternion():
    a = 0.7
    assert yaw_of((math.cos(a / 2), 0.0, 0.0, math.sin(a / 2))) == pytest.approx(a)


def test_estimation_error_scores_tilt_and_heading_by_hand():
    import numpy as np

    from eco_mpc.sensors import perturb_quat
    from eco_mpc.verdict import _tilt_yaw_error_deg

    level = np.array([1.0, 0.0, 0.0, 0.0])
    rolled = perturb_quat(level, np.array([0.1, 0.0, 0.0]))
    assert _tilt_yaw_error_deg(rolled, level) == pytest.approx((math.degrees(0.1), 0.0), abs=1e-9)
    turned = perturb_quat(level, np.array([0.0, 0.0, -0.3]))
    assert _tilt_yaw_error_deg(turned, level) == pytest.approx((0.0, math.degrees(0.3)), abs=1e-9)
    # headings wrap: 179 deg against -179 deg is 2 deg apart
    a = np.array([math.cos(math.radians(179) / 2), 0, 0, math.sin(math.radians(179) / 2)])
    b = np.array([math.cos(math.radians(-179) / 2), 0, 0, math.sin(math.radians(-179) / 2)])
    assert _tilt_yaw_error_deg(a, b)[1] == pytest.approx(2.0, abs=1e-9)


class _Limp:
    """Zero torque on every joint (the arms keep their hold): the robot folds and falls."""

    def reset(self, sensors):
        pass

    def step(self, sensors, t):
        from eco_mpc.actuator import ActuatorCommand

        return ActuatorCommand()


def test_a_run_without_recording_reads_contacts_only_where_needed_and_gives_the_same_verdict():
    from eco_mpc.runner import run_controller

    timing = {"wall_time_s", "real_time_factor"}
    recorded = run_controller(_Limp(), 1.5, seed=3, record=True, stop_on_fall=False).summary
    seen = []
    plain = run_controller(_Limp(), 1.5, seed=3, record=False, stop_on_fall=False).summary
    watched = run_controller(_Limp(), 1.5, seed=3, record=False, stop_on_fall=False, on_step=seen.append).summary
    assert recorded["fell"] and recorded["fall_reason"]
    for other in (plain, watched):
        assert {k: v for k, v in other.items() if k not in timing} == \
            {k: v for k, v in recorded.items() if k not in timing}
    # an on_step hook sees the contact read-out on every step
    assert len(seen) == 1500 and all(s.contact is not None and s.contact_force.shape == (4, 3) for s in seen)


def test_a_step_without_the_contact_read_out_leaves_only_the_contact_fields_empty():
    import numpy as np

    from eco_mpc.actuator import ActuatorCommand
    from eco_mpc.simulator import Simulator

    a, b = Simulator(), Simulator()
    a.reset("vendor_stance", 1)
    b.reset("vendor_stance", 1)
    for _ in range(20):
        ta, tb = a.step(ActuatorCommand()), b.step(ActuatorCommand(), contacts=False)
    assert tb.contact is None and tb.contact_force is None and tb.non_foot_contact is None
    assert ta.contact.any()
    for name in ("t", "q", "qdot", "base_pos", "base_quat", "base_lin_vel", "base_ang_vel", "tau"):
        np.testing.assert_array_equal(getattr(ta, name), getattr(tb, name))
    np.testing.assert_array_equal(a.ground_truth().contact_force, b.ground_truth().contact_force)
