"""The ``mujoco.batch`` back end against the default CPU back end, with everything on: Table II
randomization (per-simulation model fields), pushes and kicks, falls and resets, leg-leg contacts;
and the 2 ms integration option's own bookkeeping (the bench replay at 1 kHz is in test_env_bench)."""

import numpy as np
import pytest

from rl_bridge.env import BruceEnv, EnvConfig, fixed_randomization, no_disturbances
from rl_bridge.env.batched_mjbatch import readout_model
from rl_bridge.env.config import DisturbanceConfig
from models.loaders import load_mujoco

N = 6


def _run(backend: str, actions, disturbances=None):
    env = BruceEnv(EnvConfig(num_envs=N, seed=11, backend=backend,
                             disturbances=disturbances or DisturbanceConfig(force_interval_s=0.05,
                                                                            kick_interval_s=0.07)))
    outputs, states = [env.reset()], []
    dones = 0
    for a in actions:
        obs, critic, rewards, costs, done, timeouts, info = env.step(a)
        outputs.append((obs, critic, rewards, costs, done))
        states.append(env.state)
        dones += int(done.sum())
    env.close()
    return outputs, states, dones


def _random_actions(steps=50, seed=1):
    return np.random.default_rng(seed).normal(0.0, 3.0, (steps, N, 10))


def _legs_inward(steps=40):
    a = np.zeros((steps, N, 10))
    a[:, :, 0], a[:, :, 5] = -4.0, 4.0   # hip yaw in
    a[:, :, 2], a[:, :, 7] = -6.0, 6.0   # hip roll in: the legs touch
    return a


@pytest.mark.parametrize("actions", [_random_actions(), _legs_inward()], ids=["random", "legs_inward"])
def test_batch_backend_equals_the_cpu_backend(actions):
    out_c, st_c, dones_c = _run("mujoco_cpu", actions)
    out_b, st_b, dones_b = _run("mujoco_batch", actions)
    assert dones_c == dones_b
    for a, b in zip(out_c, out_b):
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)
    for a, b in zip(st_c, st_b):
        for name in ("q", "qdot", "base_pos", "base_quat", "imu_gyro", "imu_quat", "point_pos", "contact",
                     "non_foot_contact", "self_collisions", "tau"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
        np.testing.assert_allclose(a.contact_force, b.contact_force, rtol=0, atol=1e-9)
    if actions[0, 0, 2] < 0:
        assert sum(s.self_collisions.sum() for s in st_c) > 0, "the legs should have touched"
    else:
        assert dones_c > 0, "the random actions should have made some envs fall and reset"


def test_readout_model_has_the_bench_dynamics():
    bench, readout = load_mujoco(), readout_model()
    for name in ("body_mass", "body_pos", "body_inertia", "dof_damping", "dof_armature", "dof_frictionloss",
                 "geom_size", "geom_friction", "geom_contype", "geom_conaffinity", "actuator_gear"):
        np.testing.assert_array_equal(getattr(bench, name), getattr(readout, name), err_msg=name)
    assert readout.opt.timestep == bench.opt.timestep
    # the bench's own sensors keep their addresses
    for name in ("imu_gyro", "imu_acc", "imu_quat"):
        assert bench.sensor(name).adr[0] == readout.sensor(name).adr[0]


def test_coarse_integration_keeps_the_policy_step_and_the_impulse():
    cfg = dict(num_envs=2, randomize=False, randomization=fixed_randomization(), disturbances=no_disturbances(),
               backend="mujoco_batch", seed=0)
    with pytest.raises(ValueError, match="mujoco_batch"):
        EnvConfig(num_envs=2, physics_step_ms=2)
    fine, coarse = BruceEnv(EnvConfig(**cfg)), BruceEnv(EnvConfig(**cfg, physics_step_ms=2))
    assert coarse.policy_dt == fine.policy_dt == 0.01
    assert coarse.backend.substeps == 5 and coarse.backend.base_model.opt.timestep == 0.002
    for env in (fine, coarse):
        env.reset()
    b = coarse.backend
    # a 1 ms, 100 N pulse on env 0 becomes one 2 ms step at 50 N: the same impulse
    seen = []
    original = b.batch.step

    def spy(*a, **k):
        seen.append(b._xfrc[:, b.base_body, :3].copy())
        return original(*a, **k)
    b.batch.step = spy
    push = np.zeros((2, 3))
    push[0, 0] = 100.0
    z = np.zeros((2, 10))
    energy = b.step(z + coarse.q0_leg, z + coarse.q0_leg, np.zeros(2, dtype=int), coarse.kp, coarse.kd,
                    np.ones(2), push, push_steps=1)
    assert len(seen) == 5
    np.testing.assert_allclose(seen[0][0], [50.0, 0.0, 0.0])
    assert not np.any(seen[1]) and not np.any(seen[0][1])
    assert np.all(energy >= 0)
    # standing under the default PD: both integrations stay up and close after 0.3 s
    for env in (fine, coarse):
        for _ in range(30):
            *_, dones, _, _ = env.step(np.zeros((2, 10)))
            assert not dones.any()
    assert abs(fine.state.base_pos[1, 2] - coarse.state.base_pos[1, 2]) < 2e-3
    fine.close()
    coarse.close()
