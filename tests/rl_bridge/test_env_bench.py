"""The training env's physics and observations are the bench's: replay one action sequence through
BruceEnv (1 env, no randomization) and through eco_mpc's Simulator driven the PolicyController way."""

import numpy as np

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig
from eco_mpc.sensors import SensorConfig
from eco_mpc.simulator import SimConfig, Simulator
from models import bruce_data as bd
from rl_bridge.env import BruceEnv, EnvConfig, fixed_randomization, no_disturbances
from rl_bridge.observations import ECO_SPEC, ObsContext, ObservationBuilder

STEPS = 40


def _actions():
    rng = np.random.default_rng(3)
    # a smooth sequence large enough to hit the 8.5 N m clamp on some joints
    base = rng.normal(0.0, 1.0, (STEPS, bd.N_LEG))
    return np.cumsum(base, axis=0) * 0.8


def _bench_run(actions, command):
    # ideal sensors: the training env adds its own (Table II) observation noise, off here
    sim = Simulator(SimConfig(init_joint_noise=0.0, sensors=SensorConfig(model="ideal")),
                    ActuatorConfig(limit="clamp", clamp_nm=bd.ECO_TORQUE_CLAMP))
    state = sim.reset("eco_default")
    sensors = sim.sense()
    q0 = bd.POSES["eco_default"].copy()
    kp = np.concatenate([np.tile(bd.ECO_KP_LEG, 2), np.zeros(6)])
    kd = np.concatenate([np.tile(bd.ECO_KD_LEG, 2), np.zeros(6)])
    builder = ObservationBuilder(ECO_SPEC)
    last = np.zeros(bd.N_LEG)
    obs, qpos, qvel, clamped, energy = [], [], [], [], []
    for k, a in enumerate(actions):
        obs.append(builder.push(sensors, ObsContext(command=command, last_action=last, t=state.t, default_q=q0)))
        a = np.clip(a, -18.0, 18.0)
        q_des = q0.copy()
        q_des[:bd.N_LEG] += 0.25 * a
        hits, work = 0, 0.0
        for _ in range(10):
            qdot_before = state.qdot[:bd.N_LEG].copy()
            state = sim.step(ActuatorCommand(q_des=q_des, kp=kp, kd=kd))
            sensors = sim.sense()
            hits += int(np.any(np.abs(state.tau[:bd.N_LEG]) >= bd.ECO_TORQUE_CLAMP - 1e-12))
            # energy by hand: |applied torque x the velocity it was computed from| x 1 ms, summed
            work += sum(abs(state.tau[j] * qdot_before[j]) for j in range(bd.N_LEG)) * 0.001
        clamped.append(hits)
        energy.append(work)
        last = a
        qpos.append(sim.data.qpos.copy())
        qvel.append(sim.data.qvel.copy())
    return np.array(obs), np.array(qpos), np.array(qvel), np.array(clamped), np.array(energy)


def test_env_replays_the_bench_trajectory():
    actions = _actions()
    command = np.array([0.1, 0.0, 0.2])
    obs_b, qpos_b, qvel_b, clamped, energy_b = _bench_run(actions, command)
    env = BruceEnv(EnvConfig(num_envs=1, randomize=False, randomization=fixed_randomization(),
                             disturbances=no_disturbances(), episode_s=10.0))
    env.reset()
    env.set_commands(command)
    # the command is drawn at reset; rebuild the first observation with the replay's command
    env.actor_history.reset(np.arange(1))
    env.critic_history.reset(np.arange(1))
    obs, _ = env._observe(env.state)
    obs_e, qpos_e, qvel_e, energy_e = [], [], [], []
    for a in actions:
        obs_e.append(obs[0].copy())
        d = env.backend.datas[0]
        obs, _, _, costs, dones, _, _ = env.step(a[None])
        energy_e.append(costs[0, 0])
        if dones[0]:  # the env has reset itself; compare up to the fall
            break
        qpos_e.append(d.qpos.copy())
        qvel_e.append(d.qvel.copy())
    k = len(qpos_e)
    assert k >= 20, f"the replay fell after {k} policy steps; too short a comparison"
    assert clamped[:k].sum() > 0, "the compared part should exercise the torque clamp"
    qpos_b, qvel_b, obs_b = qpos_b[:k], qvel_b[:k], obs_b[:k]
    obs_e = obs_e[:k]
    np.testing.assert_allclose(np.array(qpos_e), qpos_b, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.array(qvel_e), qvel_b, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.array(obs_e), obs_b, rtol=0, atol=1e-9)
    np.testing.assert_allclose(np.array(energy_e[:k]), energy_b[:k], rtol=1e-12, atol=1e-12)
    assert energy_b[:k].min() > 0
    # the robot moved: the comparison is not between two robots standing still
    assert np.ptp(qpos_b[:, 7:17], axis=0).max() > 0.05


def test_threaded_stepping_gives_the_same_trajectories():
    results = []
    for threads in (1, 2):
        env = BruceEnv(EnvConfig(num_envs=5, physics_threads=threads, seed=7))
        obs, critic = env.reset()
        rng = np.random.default_rng(1)
        for _ in range(5):
            obs, critic, rewards, costs, *_ = env.step(rng.normal(0.0, 1.0, (5, 10)))
        results.append((obs, critic, rewards, costs))
        env.close()
    for a, b in zip(*results):
        np.testing.assert_array_equal(a, b)
