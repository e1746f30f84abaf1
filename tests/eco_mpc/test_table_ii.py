"""Table II randomization on the bench (SimConfig.randomization='table_ii'): one draw per reset from
the seed's own stream, applied to the plant, the actuator, the start orientation and the sensors, and
recorded in the summary; without it the bench is as it was."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig, ActuatorInterface
from eco_mpc.config import ConfigError, build
from eco_mpc.faults import build_plant
from eco_mpc.randomization import (RandomizationConfig, fixed_randomization, scaled_randomization,
                                   table_ii_draw)
from eco_mpc.registry import StandConfig, make_controller
from eco_mpc.runner import run_controller
from eco_mpc.simulator import SimConfig, Simulator
from models import bruce_data as bd
from models.rotations import quat_wxyz_to_rpy

N_LEG = bd.N_LEG


def table_ii(scale: float = 1.0, **kw) -> Simulator:
    return Simulator(SimConfig(randomization="table_ii", randomization_scale=scale, **kw))


def test_the_draw_is_reproducible_from_the_seed_and_differs_between_seeds():
    a, b = table_ii(), table_ii()
    a.reset(seed=4)
    b.reset(seed=4)
    assert a.plant_draw == b.plant_draw
    np.testing.assert_array_equal(a.model.body_mass, b.model.body_mass)
    d4 = a.plant_draw["drawn"]
    a.reset(seed=5)
    d5 = a.plant_draw["drawn"]
    for key in ("payload_kg", "friction", "damping_ratio", "motor_strength", "kp_factor", "init_euler_rad"):
        assert d4[key] != d5[key], key
    # a reset draws afresh relative to the configured plant: back to seed 4 gives seed 4's plant again
    a.reset(seed=4)
    assert a.plant_draw == b.plant_draw
    np.testing.assert_array_equal(a.model.geom_friction, b.model.geom_friction)


def test_the_draw_lies_in_the_scaled_ranges():
    for scale in (1.0, 0.5):
        cfg = scaled_randomization(scale)
        for seed in range(20):
            d = table_ii_draw(seed, scale)
            for key, r in (("payload_kg", cfg.payload_kg), ("friction", cfg.friction),
                           ("motor_strength", cfg.motor_strength), ("kp_factor", cfg.kp_factor),
                           ("kd_factor", cfg.kd_factor), ("init_euler", cfg.init_euler_rad),
                           ("com_offset_m", cfg.com_displacement_m), ("armature_add", cfg.armature)):
                assert np.all((d[key] >= r[0]) & (d[key] <= r[1])), (scale, key)
            assert 0 <= d["delay_steps"][0] <= round(10 * scale)
    # scale 0 is the neutral plant for every scaled range
    d = table_ii_draw(3, 0.0)
    neutral = fixed_randomization()
    assert d["payload_kg"][0] == 0.0 and d["friction"][0] == neutral.friction[0]
    assert d["motor_strength"][0] == 1.0 and np.all(d["kp_factor"] == 1.0) and d["delay_steps"][0] == 0


def test_the_draw_reaches_plant_actuator_start_and_sensors():
    sim = table_ii()
    truth = sim.reset("vendor_stance", seed=2)
    d, rec = sim.plant_draw["drawn"], sim.plant_draw
    base = sim.model.body("base_link").id
    nominal = build_plant(SimConfig())[0]
    assert sim.model.body_mass[base] == pytest.approx(nominal.body_mass[base] + d["payload_kg"], abs=1e-12)
    np.testing.assert_allclose(sim.model.body_ipos[base], nominal.body_ipos[base] + d["com_offset_m"], atol=1e-12)
    assert np.all(sim.model.geom_friction[:, 0] == d["friction"])
    assert np.all(sim.model.geom_solref[:, 1] == d["damping_ratio"])
    legs = sim._leg_dofs
    assert np.all(sim.model.dof_frictionloss[legs] == d["joint_friction_nm"])
    # the other bodies keep their masses; the arms keep their joint friction
    others = np.arange(sim.model.nbody) != base
    np.testing.assert_array_equal(sim.model.body_mass[others], nominal.body_mass[others])
    arm_dofs = sim._vadr[N_LEG:]
    np.testing.assert_array_equal(sim.model.dof_frictionloss[arm_dofs], nominal.dof_frictionloss[arm_dofs])
    # actuation
    act = sim.actuators.config
    assert act.motor_strength == d["motor_strength"] and act.delay_s == d["delay_s"]
    assert act.kp_factor == tuple(d["kp_factor"]) and act.kd_factor == tuple(d["kd_factor"])
    assert sim.actuator_config.motor_strength == 1.0  # the configured actuator is not changed
    # start orientation: the drawn roll, pitch and yaw
    np.testing.assert_allclose(quat_wxyz_to_rpy(truth.base_quat), d["init_euler_rad"], atol=1e-12)
    assert rec["start_quat"] == truth.base_quat.tolist()
    # sensors: Table II's observation noise levels
    r = RandomizationConfig()
    assert rec["sensor_noise"] == {"joint_pos_noise": r.obs_noise_q, "joint_vel_noise": r.obs_noise_qdot,
                                   "gyro_noise": r.obs_noise_gyro, "euler_noise": r.obs_noise_euler}
    assert sim.sensors.config.joint_vel_noise == r.obs_noise_qdot
    # what the summary records is what the model holds
    assert rec["plant"]["base_mass_kg"] == sim.model.body_mass[base]
    assert rec["plant"]["leg_armature_kgm2"] == sim.model.dof_armature[legs].tolist()


def test_actuator_factors_multiply_and_delays_add_to_the_configured_ones():
    own = ActuatorConfig(limit="clamp", motor_strength=0.5, delay_s=0.002, kp_factor=(2.0,) * N_LEG)
    sim = Simulator(SimConfig(randomization="table_ii"), own)
    sim.reset(seed=6)
    d, act = sim.plant_draw["drawn"], sim.actuators.config
    assert act.motor_strength == 0.5 * d["motor_strength"]
    assert act.delay_s == pytest.approx(0.002 + d["delay_s"], abs=1e-15)
    np.testing.assert_array_equal(act.kp_factor, 2.0 * np.array(d["kp_factor"]))
    assert act.limit == "clamp"


def test_gain_factors_scale_the_commanded_gains_by_hand():
    f_p = tuple(np.linspace(0.9, 1.1, N_LEG))
    f_d = tuple(np.linspace(1.1, 0.9, N_LEG))
    act = ActuatorInterface(ActuatorConfig(limit="clamp", clamp_nm=100.0, kp_factor=f_p, kd_factor=f_d))
    q = np.full(16, 0.1)
    qdot = np.full(16, -0.2)
    kp, kd = np.full(16, 3.0), np.full(16, 0.5)
    act.submit(ActuatorCommand(q_des=np.zeros(16), kp=kp, kd=kd))
    tau = act.torques(q, qdot)
    for j in range(N_LEG):
        assert tau[j] == pytest.approx(3.0 * f_p[j] * (0.0 - 0.1) + 0.5 * f_d[j] * (0.0 + 0.2), abs=1e-12)
    plain = ActuatorInterface(ActuatorConfig(limit="clamp", clamp_nm=100.0))
    plain.submit(ActuatorCommand(q_des=np.zeros(16), kp=kp, kd=kd))
    np.testing.assert_array_equal(plain.torques(q, qdot)[N_LEG:], tau[N_LEG:])  # the arms keep their hold


def test_without_randomization_the_bench_is_unchanged_and_the_draw_keeps_its_own_stream():
    plain = Simulator(SimConfig())
    fresh = build_plant(SimConfig())[0]
    plain.reset(seed=5)
    assert plain.plant_draw is None and plain.sensors.config is plain.config.sensors
    assert plain.actuators.config is plain.actuator_config
    for name in ("body_mass", "body_ipos", "geom_friction", "geom_solref", "dof_frictionloss", "dof_armature"):
        np.testing.assert_array_equal(getattr(plain.model, name), getattr(fresh, name))
    np.testing.assert_array_equal(plain.truth.base_quat, [1.0, 0.0, 0.0, 0.0])
    # the run's own random numbers are the same with and without the draw: the initial joint
    # perturbation and the sensors' constant errors
    rand = table_ii()
    rand.reset(seed=5)
    np.testing.assert_array_equal(rand.truth.q, plain.truth.q)
    np.testing.assert_array_equal(rand.sensors.gyro_bias, plain.sensors.gyro_bias)
    np.testing.assert_array_equal(rand.sensors.orientation_bias, plain.sensors.orientation_bias)


def test_the_summary_carries_the_draw():
    stand = make_controller("stand", stand_config=StandConfig())
    r = run_controller(stand, 0.05, seed=3, sim_config=SimConfig(randomization="table_ii",
                                                                 randomization_scale=0.5), record=False)
    rec = r.summary["randomization"]
    sim = table_ii(0.5)
    sim.reset(stand.start_pose if hasattr(stand, "start_pose") else "vendor_stance", seed=3)
    assert rec == sim.plant_draw and rec["seed"] == 3 and rec["scale"] == 0.5
    assert r.summary["mass_kg"] == pytest.approx(4.45 + rec["drawn"]["payload_kg"], abs=0.01)
    assert run_controller(stand, 0.05, seed=3, record=False).summary["randomization"] is None


def test_bad_values_give_clear_errors():
    with pytest.raises(ValueError, match="SimConfig.randomization must be one of"):
        SimConfig(randomization="table_iii")
    with pytest.raises(ValueError, match=r"SimConfig.randomization_scale=1.5 is outside \[0.0, 1.0\]"):
        SimConfig(randomization="table_ii", randomization_scale=1.5)
    with pytest.raises(ValueError, match="floor_friction cannot be combined"):
        SimConfig(randomization="table_ii", floor_friction=0.5)
    with pytest.raises(ValueError, match="joint_friction_scale cannot be combined"):
        SimConfig(randomization="table_ii", joint_friction_scale=2.0)
    with pytest.raises(ValueError, match="ActuatorConfig.kp_factor must be null or 10 factors"):
        ActuatorConfig(kp_factor=(1.0, 1.0))
    with pytest.raises(ValueError, match="ActuatorConfig.kd_factor"):
        ActuatorConfig(kd_factor=(5.0,) * N_LEG)
    with pytest.raises(ValueError, match="randomization scale"):
        scaled_randomization(-0.1)
    with pytest.raises(ValueError, match="seed must be an integer"):
        table_ii_draw(-1)
    with pytest.raises(ConfigError, match="sim"):
        build(SimConfig, {"randomization": "gaussian"}, "sim")


def test_the_config_path_reads_the_setting():
    cfg = build(SimConfig, {"randomization": "table_ii", "randomization_scale": "0.25"}, "sim")
    assert cfg.table_ii and cfg.randomization_scale == 0.25
    act = build(ActuatorConfig, {"kp_factor": ",".join(["1.05"] * N_LEG)}, "actuator")
    assert act.kp_factor == (1.05,) * N_LEG
    # the ranges shrink about the neutral values by hand: friction 1 + (0.1 - 1) / 4 .. 1 + (2 - 1) / 4
    r = scaled_randomization(0.25)
    assert r.friction == pytest.approx((0.775, 1.25)) and r.payload_kg == pytest.approx((-0.125, 0.125))
    assert r.joint_friction_nm == RandomizationConfig().joint_friction_nm  # kept at its full range


def test_the_bench_with_table_ii_imports_no_torch():
    """The bench runs without the [rl] extra: building and resetting a Table II plant loads no torch."""
    code = ("import sys; from eco_mpc.simulator import SimConfig, Simulator; "
            "Simulator(SimConfig(randomization='table_ii')).reset(seed=1); "
            "import eco_mpc.randomization, eco_mpc.runner; print('torch' in sys.modules)")
    root = Path(__file__).resolve().parents[2]  # this tree's packages, not an installed copy
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root)
    assert out.stdout.strip() == "False", out.stderr
