"""Plant faults in the simulator: payload, link errors, joint friction, sloped and stepped floors."""

import mujoco
import numpy as np
import pytest

from eco_mpc.config import ConfigError, apply_overrides, build
from eco_mpc.faults import Floor, build_plant
from eco_mpc.registry import make_controller
from eco_mpc.runner import run_controller
from eco_mpc.simulator import SimConfig, Simulator
from models import bruce_data as bd
from models.loaders import load_mujoco

NOMINAL = load_mujoco()
BASE = NOMINAL.body("base_link").id


def test_defaults_leave_the_model_as_read():
    model, floors = build_plant(SimConfig())
    assert floors == (model.geom("floor").id,)
    for name in ("body_mass", "body_ipos", "body_inertia", "dof_frictionloss", "dof_damping", "geom_quat"):
        np.testing.assert_array_equal(getattr(model, name), getattr(NOMINAL, name), err_msg=name)


@pytest.mark.parametrize("payload", [1.0, -0.5])
def test_payload_on_the_base(payload):
    offset = (0.02, -0.01, 0.05)
    model, _ = build_plant(SimConfig(payload_kg=payload, payload_com=offset))
    m0 = NOMINAL.body_mass[BASE]
    assert model.body_mass.sum() == pytest.approx(NOMINAL.body_mass.sum() + payload)
    # the combined CoM moves toward the payload by payload / m of its offset
    np.testing.assert_allclose(model.body_ipos[BASE], NOMINAL.body_ipos[BASE] + payload / (m0 + payload)
                               * np.array(offset), atol=1e-9)
    grows = model.body_inertia[BASE].sum() > NOMINAL.body_inertia[BASE].sum()
    assert grows == (payload > 0)
    np.testing.assert_array_equal(model.body_mass[BASE + 1:], NOMINAL.body_mass[BASE + 1:])


def test_link_errors_are_seeded_and_scales_exact():
    a, _ = build_plant(SimConfig(link_mass_error=0.1, link_com_error=0.005, fault_seed=1))
    b, _ = build_plant(SimConfig(link_mass_error=0.1, link_com_error=0.005, fault_seed=1))
    c, _ = build_plant(SimConfig(link_mass_error=0.1, link_com_error=0.005, fault_seed=2))
    np.testing.assert_array_equal(a.body_mass, b.body_mass)
    assert not np.allclose(a.body_mass, c.body_mass) and not np.allclose(a.body_ipos, c.body_ipos)
    ratio = a.body_mass[1:] / NOMINAL.body_mass[1:]
    assert np.all((ratio >= 0.5) & (ratio <= 1.5)) and np.std(ratio) > 0.02
    scaled, _ = build_plant(SimConfig(link_mass_scale=1.2, joint_friction_scale=0.0, joint_damping_scale=2.0))
    assert scaled.body_mass.sum() == pytest.approx(1.2 * NOMINAL.body_mass.sum())
    np.testing.assert_allclose(scaled.body_inertia, 1.2 * NOMINAL.body_inertia, rtol=1e-6, atol=1e-12)
    assert not scaled.dof_frictionloss.any()
    np.testing.assert_allclose(scaled.dof_damping, 2.0 * NOMINAL.dof_damping)


@pytest.mark.parametrize("override, field", [("sim.payload_kg=2", "payload_kg"),
                                             ("sim.payload_com=[0,0]", "payload_com"),
                                             ("sim.floor_slope_axis=yaw", "floor_slope_axis"),
                                             ("sim.floor_step_height=0.2", "floor_step_height"),
                                             ("sim.link_mass_error=1", "link_mass_error")])
def test_bad_fault_values_are_refused_naming_the_field(override, field):
    with pytest.raises(ConfigError, match=field):
        build(SimConfig, apply_overrides({}, [override])["sim"], "sim")


@pytest.mark.parametrize("axis", ["pitch", "roll"])
def test_the_robot_starts_resting_on_a_sloped_floor(axis):
    sim = Simulator(SimConfig(floor_slope_deg=4.0, floor_slope_axis=axis))
    n = sim.floor.rotation[:, 2]
    gaps = [n @ sim.data.geom_xpos[g] - bd.CONTACT_SPHERE_RADIUS for g in sim._foot_geoms]
    assert min(gaps) == pytest.approx(0.0, abs=1e-9)  # one sphere touches, none is below the floor
    # the floor rises along +x (pitch) or +y (roll)
    up = (0.1, 0.0) if axis == "pitch" else (0.0, 0.1)
    assert sim.floor.height(*up) == pytest.approx(0.1 * np.tan(np.radians(4.0)))
    assert sim.nominal_base_height == pytest.approx(0.43, abs=0.01)


def test_fall_rule_measures_height_above_the_floor():
    floor = Floor(slope_deg=5.0)
    sim = Simulator(SimConfig(floor_slope_deg=5.0))
    far_up = np.array([2.0, 0.0, 0.3 + floor.height(2.0, 0.0)])
    assert sim.above_floor(far_up)[2] == pytest.approx(0.3)
    assert Simulator().above_floor(far_up) is far_up


def test_feet_on_a_step_are_floor_contacts():
    sim = Simulator(SimConfig(floor_step_height=0.02, floor_step_x=0.2, floor_step_length=1.0))
    assert len(sim._floor) == 2
    d = sim.data
    d.qpos[0] = 0.6  # stand on the step
    d.qpos[2] = sim.floor.base_height(sim.model, d, sim._foot_geoms)
    mujoco.mj_forward(sim.model, d)
    pd = make_controller("stand")
    truth = sim.ground_truth()
    pd.reset(sim.sense())
    for _ in range(300):
        truth = sim.step(pd.step(sim.sense(), truth.t))
    assert truth.contact.all() and not truth.non_foot_contact
    assert truth.contact_force[:, 2].sum() == pytest.approx(sim.total_mass * 9.81, rel=0.05)
    assert sim.above_floor(truth.base_pos)[2] == pytest.approx(truth.base_pos[2] - 0.02, abs=1e-9)


def test_a_run_records_its_faults_and_mass():
    r = run_controller(make_controller("stand"), 0.3, sim_config=SimConfig(payload_kg=0.5, floor_slope_deg=1.0))
    s = r.summary
    assert s["sim"].payload_kg == 0.5 and s["sim"].floor_slope_deg == 1.0
    assert s["mass_kg"] == pytest.approx(NOMINAL.body_mass.sum() + 0.5)
    assert not s["fell"]


def test_meters_read_the_ground_truth_under_sensor_noise():
    from eco_mpc.energy import power_terms

    noisy = SimConfig(sensors=build(SimConfig, {"sensors": {"joint_vel_noise": 0.6, "joint_pos_noise": 0.03}},
                                    "sim").sensors)
    r = run_controller(make_controller("stand"), 0.3, sim_config=noisy)
    tr = r.trajectory
    truth_power = power_terms(tr["tau"][:, :bd.N_LEG], tr["qdot"][:, :bd.N_LEG], 0.2)[:, 0].mean()
    assert r.summary["mech_power_w"] == pytest.approx(truth_power, rel=1e-9)
