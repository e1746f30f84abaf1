"""Table II ranges are respected, plants really change, disturbances and commands follow their
settings, and episodes end by the fall rule or the time limit (flagged apart)."""

import math

import mujoco
import numpy as np
import pytest

from rl_bridge.env import (BruceEnv, CommandConfig, DisturbanceConfig, EnvConfig, RandomizationConfig,
                           fixed_randomization, no_disturbances)
from rl_bridge.env.commands import sample_commands
from rl_bridge.env.randomization import restitution_to_damping_ratio, sample_params
from rl_bridge.observations import quat_to_rpy, rpy_to_quat


def test_sampled_parameters_lie_in_their_ranges():
    cfg = RandomizationConfig()
    p = sample_params(cfg, 2000, np.random.default_rng(0), 0.001)
    for key, rng in (("payload_kg", cfg.payload_kg), ("com_offset_m", cfg.com_displacement_m),
                     ("friction", cfg.friction), ("armature_add", cfg.armature),
                     ("motor_strength", cfg.motor_strength), ("joint_friction_nm", cfg.joint_friction_nm),
                     ("kp_factor", cfg.kp_factor), ("kd_factor", cfg.kd_factor), ("init_euler", cfg.init_euler_rad)):
        v = p[key]
        assert v.min() >= rng[0] and v.max() <= rng[1], key
        assert v.max() - v.min() > 0.9 * (rng[1] - rng[0]), key  # the range is used, not a point of it
    assert set(np.unique(p["delay_steps"])) == set(range(11))  # 0..10 ms in whole 1 ms steps
    z = p["damping_ratio"]
    assert z.max() <= 1.0 and z.min() >= restitution_to_damping_ratio(np.array([0.5]))[0] - 1e-12
    rpy = np.array([quat_to_rpy(q) for q in p["init_quat"][:50]])
    np.testing.assert_allclose(rpy, p["init_euler"][:50], atol=1e-12)


def test_restitution_mapping_by_hand():
    z = restitution_to_damping_ratio(np.array([0.0, 0.5, 0.2]))
    assert z[0] == 1.0
    for e, zeta in zip((0.5, 0.2), z[1:]):
        assert math.exp(-zeta * math.pi / math.sqrt(1 - zeta ** 2)) == pytest.approx(e)


def test_randomized_envs_have_their_own_plants():
    env = BruceEnv(EnvConfig(num_envs=8, seed=3))
    env.reset()
    b = env.backend
    nominal = b._nominal
    masses = np.array([m.body_mass[b.base_body] for m in b.models])
    assert np.all(np.abs(masses - nominal["body_mass"]) <= 0.5 + 1e-12) and np.ptp(masses) > 0.05
    np.testing.assert_allclose(masses - nominal["body_mass"], env.params["payload_kg"])
    frictions = np.array([m.geom_friction[b.floor, 0] for m in b.models])
    assert np.all((frictions >= 0.1) & (frictions <= 2.0)) and np.ptp(frictions) > 0.1
    fl = np.array([m.dof_frictionloss[b.leg_dofs] for m in b.models])
    assert np.all((fl >= 0.02) & (fl <= 0.05))
    arm = np.array([m.dof_armature[b.leg_dofs] - nominal["dof_armature"] for m in b.models])
    assert np.all((arm >= -1e-15) & (arm <= 0.01 + 1e-15))
    assert np.all((env.kp >= 0.9 * env._kp_nominal - 1e-12) & (env.kp <= 1.1 * env._kp_nominal + 1e-12))
    assert np.all((env.delay_steps >= 0) & (env.delay_steps <= 10))
    # the base model the bench uses is untouched
    assert b.base_model.body_mass[b.base_body] == nominal["body_mass"]


def test_config_errors_name_the_field():
    with pytest.raises(ValueError, match="RandomizationConfig.friction"):
        RandomizationConfig(friction=(2.0, 0.1))
    with pytest.raises(ValueError, match="RandomizationConfig.payload_kg"):
        RandomizationConfig(payload_kg=(-5.0, 0.0))
    with pytest.raises(ValueError, match="EnvConfig.num_envs"):
        EnvConfig(num_envs=0)
    with pytest.raises(ValueError, match="EnvConfig.backend"):
        EnvConfig(backend="mjx")
    with pytest.raises(ValueError, match="CommandConfig.vx"):
        CommandConfig(vx=(0.5, 0.1))


def test_commands_in_range():
    c = sample_commands(CommandConfig(vx=(0.1, 0.2), vy=(0.0, 0.0), yaw_rate=(-0.5, 0.5)), 500,
                        np.random.default_rng(0))
    assert c[:, 0].min() >= 0.1 and c[:, 0].max() <= 0.2 and np.all(c[:, 1] == 0)
    assert c[:, 2].min() >= -0.5 and c[:, 2].max() <= 0.5 and np.ptp(c[:, 2]) > 0.8


def _plain_env(n=2, **kw):
    return BruceEnv(EnvConfig(num_envs=n, randomize=False, randomization=fixed_randomization(),
                              disturbances=kw.pop("disturbances", no_disturbances()), **kw))


def test_time_limit_is_a_timeout_and_resets():
    env = _plain_env(episode_s=0.05)
    env.reset()
    for k in range(1, 6):
        _, _, _, _, dones, timeouts, info = env.step(np.zeros((2, 10)))
        if k < 5:
            assert not dones.any()
    assert dones.all() and timeouts.all()
    np.testing.assert_array_equal(info["episodes"]["length"], [5, 5])
    assert np.all(env.episode_step == 0)


def test_fall_rule_flags_tilt_height_and_is_not_a_timeout():
    env = _plain_env(episode_s=0.05)
    env.reset()
    b = env.backend
    d0, d1 = b.datas
    d0.qpos[3:7] = rpy_to_quat(0.0, math.radians(60.0), 0.0)
    d1.qpos[2] = 0.5 * env.nominal_height[1]
    for m, d in zip(b.models, b.datas):
        mujoco.mj_forward(m, d)
    fell, reasons = env.fall_flags(b.read())
    assert fell.all() and reasons["tilt"][0] and not reasons["tilt"][1] and reasons["height"][1]
    # falling on the last step of an episode is a fall, not a time-out
    env.reset()
    for _ in range(4):
        env.step(np.zeros((2, 10)))
    b.datas[0].qpos[3:7] = rpy_to_quat(0.0, math.radians(80.0), 0.0)
    b.datas[0].qvel[:] = 0.0
    _, _, _, _, dones, timeouts, _ = env.step(np.zeros((2, 10)))
    assert dones.all() and not timeouts[0] and timeouts[1]


def test_pushes_and_kicks_follow_their_schedule():
    dist = DisturbanceConfig(force_interval_s=0.03, force_n=100.0, kick_interval_s=0.05, kick_lin_mps=0.2,
                             kick_ang_radps=0.4)
    env = _plain_env(n=4, disturbances=dist)
    env.reset()
    pushed, kicked = [], []
    for _ in range(6):
        env.step(np.zeros((4, 10)))
        pushed.append(np.any(env.push_force != 0, axis=1).all())
        kicked.append(np.any(env.last_kick != 0))
        assert np.all(np.abs(env.push_force) <= 100.0) and np.all(env.push_force[:, 2] == 0)
    assert pushed == [False, False, True, False, False, True]
    assert kicked == [False, False, False, False, True, True]
    assert np.all(np.abs(env.last_kick[:, :2]) <= 0.2) and np.all(np.abs(env.last_kick[:, 2]) <= 0.4)


def test_commands_are_resampled_on_schedule():
    env = BruceEnv(EnvConfig(num_envs=3, randomize=False, randomization=fixed_randomization(),
                             disturbances=no_disturbances(),
                             commands=CommandConfig(vx=(0.0, 0.3), yaw_rate=(-0.5, 0.5), resample_s=0.02)))
    env.reset()
    seen = [env.commands.copy()]
    for _ in range(4):
        env.step(np.zeros((3, 10)))
        seen.append(env.commands.copy())
    changed = [not np.array_equal(a, b) for a, b in zip(seen[:-1], seen[1:])]
    assert changed == [False, True, False, True]
