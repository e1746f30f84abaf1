"""The MuJoCo bench: reset, determinism, read-out, pushes, kicks, falls."""

import numpy as np
import pytest

from eco_mpc.actuator import ActuatorCommand
from eco_mpc.controllers.joint_pd import JointPDController
from eco_mpc.falls import detect_fall, tilt_deg
from eco_mpc.registry import StandConfig, make_controller
from eco_mpc.runner import run_controller
from eco_mpc.simulator import Push, SimConfig, Simulator
from models import bruce_data as bd


def stand():
    return make_controller("stand", stand_config=StandConfig())


def test_reset_puts_the_robot_on_its_feet():
    sim = Simulator()
    s = sim.reset("vendor_stance", seed=3)
    assert s.t == 0.0
    assert sim.nominal_base_height == pytest.approx(0.43, abs=0.005)
    assert not np.allclose(s.q[:10], bd.POSES["vendor_stance"][:10])  # seeded perturbation
    assert np.abs(s.q[:10] - bd.POSES["vendor_stance"][:10]).max() < 0.05


def test_same_seed_same_run_other_seed_other_run():
    a = run_controller(stand(), 0.5, seed=7).trajectory
    b = run_controller(stand(), 0.5, seed=7).trajectory
    c = run_controller(stand(), 0.5, seed=8).trajectory
    np.testing.assert_array_equal(a["q"], b["q"])
    assert not np.array_equal(a["q"], c["q"])


def test_contact_forces_carry_the_weight_when_standing():
    r = run_controller(stand(), 2.0, seed=0)
    f = r.trajectory["contact_force"][-500:].sum(axis=1).mean(axis=0)
    assert f[2] == pytest.approx(r.summary["mass_kg"] * 9.81, rel=0.01)
    assert np.all(r.trajectory["contact"][-1])
    assert not r.summary["fell"]


def test_push_moves_the_pelvis_the_right_way():
    sim = Simulator()
    s = sim.reset(seed=0)
    ctrl = stand()
    sim.add_push(Push.from_direction(0.1, 0.05, 20.0, 90.0))  # leftward
    for _ in range(150):
        s = sim.step(ctrl.step(sim.sense(), s.t))
    assert s.base_lin_vel[1] > 0.05
    np.testing.assert_allclose(sim.push_force(0.12), [0.0, 20.0, 0.0], atol=1e-9)
    assert not sim.push_force(0.2).any()


def test_kick_adds_base_velocity():
    sim = Simulator()
    sim.reset(seed=0)
    sim.kick(np.array([0.2, 0.0, 0.0]))
    s = sim.step(ActuatorCommand())
    assert s.base_lin_vel[0] > 0.15


def test_unpowered_robot_falls_and_the_run_says_so():
    class Limp:
        name = "limp"

        def reset(self, state):
            pass

        def step(self, state, t):
            return ActuatorCommand()

        def config(self):
            return {}

        def stats(self):
            return {}

    r = run_controller(Limp(), 3.0, seed=0)
    assert r.summary["fell"] is True
    assert r.summary["fall_time_s"] < 3.0
    assert r.summary["fall_reason"]


def test_fall_rule_thresholds():
    sim = Simulator()
    s = sim.reset(seed=0)
    assert detect_fall(s, sim.nominal_base_height) is None
    low = s.__class__(**{**s.__dict__, "base_pos": np.array([0, 0, 0.59 * sim.nominal_base_height])})
    assert "height" in detect_fall(low, sim.nominal_base_height)
    a = np.deg2rad(46) / 2
    tilted = s.__class__(**{**s.__dict__, "base_quat": np.array([np.cos(a), np.sin(a), 0, 0])})
    assert tilt_deg(tilted.base_quat) == pytest.approx(46)
    assert "tilt" in detect_fall(tilted, sim.nominal_base_height)
    touch = s.__class__(**{**s.__dict__, "non_foot_contact": True})
    assert "non-foot" in detect_fall(touch, sim.nominal_base_height)


def test_bad_reset_and_config():
    sim = Simulator()
    with pytest.raises(KeyError, match="unknown pose"):
        sim.reset("crouch")
    with pytest.raises(ValueError, match="16"):
        sim.reset(np.zeros(3))
    with pytest.raises(ValueError, match="1 kHz"):
        SimConfig(dt=0.002)


def test_pd_controller_checks_gains():
    with pytest.raises(ValueError, match="kp"):
        JointPDController(np.zeros(16), kp=[1, 2, 3], kd=1.0)
