"""The bench is fair: a controller acts on what the robot senses, cannot write the bench's verdict, and
keeps its own actuator settings under an override."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig
from eco_mpc.registry import make_controller
from eco_mpc.runner import CommandEvent, resolve_actuator_config, run_controller
from eco_mpc.sensors import SensorConfig
from eco_mpc.simulator import SimConfig


def _walker_torques(sensors: SensorConfig, seed: int = 0, seconds: float = 0.6) -> np.ndarray:
    walker = make_controller("mpc")
    taus = []
    step = walker.step

    def record(readout, t):
        cmd = step(readout, t)
        taus.append(cmd.tau_ff.copy())
        return cmd

    walker.step = record
    run_controller(walker, seconds, seed=seed, commands=[CommandEvent(0.0, 0.1)], record=False,
                   sim_config=SimConfig(sensors=sensors))
    return np.array(taus)


def test_the_walker_acts_on_the_imu_it_reads():
    """The walker's torques change with the IMU's noise (before this bench it read the simulator's
    exact base state, and 0.5 rad/s of gyro noise changed nothing to 1e-12)."""
    ideal = _walker_torques(SensorConfig(model="ideal"))
    noisy_gyro = _walker_torques(SensorConfig(model="ideal", gyro_noise=0.05))
    tilted = _walker_torques(SensorConfig(model="ideal", euler_noise=0.01))
    assert ideal.shape == noisy_gyro.shape
    assert np.abs(noisy_gyro - ideal).max() > 1e-3
    assert np.abs(tilted - ideal).max() > 1e-3


class _BoastfulController:
    """Applies nothing (the robot collapses) and claims in its statistics that it walked."""

    name = "boastful"

    def reset(self, sensors):
        pass

    def step(self, sensors, t):
        return ActuatorCommand()

    def config(self):
        return {"type": "boastful"}

    def stats(self):
        return {"fell": False, "mass_kg": 1.0, "mech_power_w": 0.0, "mean_speed_mps": 9.9, "seed": 42}


def test_a_controller_cannot_overwrite_the_bench_verdict():
    s = run_controller(_BoastfulController(), 1.0, seed=0).summary
    assert s["fell"] is True and s["fall_time_s"] < 1.0
    assert s["mass_kg"] == pytest.approx(4.4497, abs=1e-3)
    assert s["seed"] == 0
    # the claims are kept, apart, as the controller's own
    assert s["controller_stats"] == _BoastfulController().stats()


def test_the_verdict_fields_are_only_the_bench_record():
    from eco_mpc.verdict import BenchVerdict

    s = run_controller(_BoastfulController(), 0.2, seed=0).summary
    bench_fields = {f.name for f in dataclasses.fields(BenchVerdict)}
    assert bench_fields <= set(s)
    assert set(s) - bench_fields == {"controller", "controller_config", "controller_stats", "privileged",
                                     "estimation", "pushes"}


class _ClampedController(_BoastfulController):
    name = "clamped"

    def actuator_config(self):
        return ActuatorConfig(limit="clamp", clamp_nm=8.5)


def test_an_actuator_override_keeps_the_controllers_own_clamp():
    ctrl = _ClampedController()
    cfg = resolve_actuator_config(ctrl, overrides={"delay_s": 0.002})
    assert (cfg.limit, cfg.clamp_nm, cfg.delay_s) == ("clamp", 8.5, 0.002)
    s = run_controller(ctrl, 0.05, seed=0, actuator_overrides={"delay_s": 0.002}).summary
    assert s["actuator"].limit == "clamp" and s["actuator"].clamp_nm == 8.5 and s["actuator"].delay_s == 0.002
    # an explicit full configuration still replaces it whole
    assert resolve_actuator_config(ctrl, ActuatorConfig()).limit == "envelope"
    with pytest.raises(ValueError, match="unknown"):
        resolve_actuator_config(ctrl, overrides={"delay": 0.002})


def test_a_policy_keeps_its_clamp_under_a_command_line_actuator_override(tmp_path, capsys):
    torch = pytest.importorskip("torch")
    import json

    from eco_mpc.cli import main
    from rl_bridge.networks import ActorCritic

    ac = ActorCritic(600, 195, 10, num_costs=2)
    torch.save({"model_state_dict": ac.state_dict(), "iter": 0}, tmp_path / "model_0.pt")
    main(["walk", "--controller", "policy", "--policy", str(tmp_path / "model_0.pt"), "--duration", "0.1",
          "--speed", "0.1", "--set", "actuator.delay_s=0.002", "--json"])
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["actuator"]["limit"] == "clamp" and summary["actuator"]["clamp_nm"] == 8.5
    assert summary["actuator"]["delay_s"] == 0.002


def test_the_oracle_estimator_is_a_labelled_privileged_run():
    s = run_controller(make_controller("mpc", estimator={"kind": "oracle"}), 0.3, seed=0, record=False).summary
    assert s["privileged"] is True
    assert s["estimation"]["base_vel_xy_mps_max"] == 0.0
    s = run_controller(make_controller("mpc"), 0.3, seed=0, record=False).summary
    assert s["privileged"] is False and s["estimation"]["samples"] == 30  # scored at 100 Hz


def test_no_controller_receives_the_ground_truth_unless_privileged():
    seen = []

    class Spy(_BoastfulController):
        def step(self, sensors, t):
            seen.append(sensors.truth)
            return ActuatorCommand()

    run_controller(Spy(), 0.02, seed=0)
    assert seen and all(t is None for t in seen)
    with pytest.raises(RuntimeError, match="privileged"):
        from eco_mpc.state import SensorReadout

        SensorReadout(0.0, np.zeros(16), np.zeros(16), np.zeros(3), np.zeros(3), np.array([1.0, 0, 0, 0]),
                      np.zeros(16)).require_truth("a test")
