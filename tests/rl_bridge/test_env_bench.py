"""The training env's physics, read-out, observations and falls are the bench's: replay one action
sequence through BruceEnv (1 env, no randomization) and through eco_mpc's Simulator driven the
PolicyController way, with the bench's fall monitor stepped every 1 ms. Both CPU back ends: the
default ``mujoco_cpu`` and ``mujoco_batch`` (``mujoco.batch``, read-out from contact sensors)."""

import numpy as np
import pytest

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig
from eco_mpc.sensors import SensorConfig
from eco_mpc.falls import FallMonitor
from eco_mpc.simulator import SimConfig, Simulator
from models import bruce_data as bd
from rl_bridge.env import BruceEnv, EnvConfig, fixed_randomization, no_disturbances
from rl_bridge.observations import ECO_SPEC, ObsContext, ObservationBuilder

STEPS = 40
_REASON_TEXT = {"non_finite": "non-finite", "height": "base height", "tilt": "tilt", "non_foot_contact": "non-foot"}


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
    monitor = FallMonitor(sim.nominal_base_height)
    last = np.zeros(bd.N_LEG)
    obs, qpos, qvel, clamped, energy, readout = [], [], [], [], [], []
    fall, physics_steps = None, 0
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
            physics_steps += 1
            reason = monitor.update(physics_steps, state.base_pos, state.base_quat, state.non_foot_contact)
            if reason is not None and fall is None:
                fall = (physics_steps, reason)
            hits += int(np.any(np.abs(state.tau[:bd.N_LEG]) >= bd.ECO_TORQUE_CLAMP - 1e-12))
            # energy by hand: |applied torque x the velocity it was computed from| x 1 ms, summed
            work += sum(abs(state.tau[j] * qdot_before[j]) for j in range(bd.N_LEG)) * 0.001
        clamped.append(hits)
        energy.append(work)
        last = a
        qpos.append(sim.data.qpos.copy())
        qvel.append(sim.data.qvel.copy())
        readout.append({"contact": state.contact, "contact_force": state.contact_force,
                        "non_foot_contact": state.non_foot_contact, "tau": state.tau})
    return np.array(obs), np.array(qpos), np.array(qvel), np.array(clamped), np.array(energy), readout, fall


def _plant_state(env) -> tuple[np.ndarray, np.ndarray]:
    """(qpos, qvel) of env 0, copied, from either CPU back end."""
    b = env.backend
    if hasattr(b, "datas"):
        return b.datas[0].qpos.copy(), b.datas[0].qvel.copy()
    return b.batch.bind("qpos")[0].copy(), b.batch.bind("qvel")[0].copy()


@pytest.mark.parametrize("backend", ["mujoco_cpu", "mujoco_batch"])
def test_env_replays_the_bench_trajectory(backend):
    actions = _actions()
    command = np.array([0.1, 0.0, 0.2])
    obs_b, qpos_b, qvel_b, clamped, energy_b, readout_b, fall_b = _bench_run(actions, command)
    env = BruceEnv(EnvConfig(num_envs=1, randomize=False, randomization=fixed_randomization(),
                             disturbances=no_disturbances(), episode_s=10.0, backend=backend))
    env.reset()
    env.set_commands(command)
    # the command is drawn at reset; rebuild the first observation with the replay's command
    env.actor_history.reset(np.arange(1))
    env.critic_history.reset(np.arange(1))
    obs, _ = env._observe(env.state)
    obs_e, qpos_e, qvel_e, energy_e, readout_e = [], [], [], [], []
    fall_e = None
    for a in actions:
        obs_e.append(obs[0].copy())
        obs, _, _, costs, dones, timeouts, info = env.step(a[None])
        energy_e.append(costs[0, 0])
        if dones[0]:  # the env has reset itself; compare up to the fall
            fall_e = (len(qpos_e) + 1, [r for r, c in info["fall_counts"].items() if c])
            assert not timeouts[0]
            break
        qpos, qvel = _plant_state(env)
        qpos_e.append(qpos)
        qvel_e.append(qvel)
        st = env.state
        readout_e.append({"contact": st.contact[0], "contact_force": st.contact_force[0],
                          "non_foot_contact": st.non_foot_contact[0], "tau": st.tau[0]})
    k = len(qpos_e)
    assert k >= 20, f"the replay fell after {k} policy steps; too short a comparison"
    # the same fall at the same physics step: the bench's monitor fires after the env's policy step
    assert fall_b is not None and fall_e is not None, (fall_b, fall_e)
    assert fall_b[0] == 10 * fall_e[0], (fall_b, fall_e)
    # one reason, the same one
    assert len(fall_e[1]) == 1 and fall_b[1].startswith(_REASON_TEXT[fall_e[1][0]]), (fall_b, fall_e)
    # the read-out after each policy step: contacts binned and forces in the world frame, the torques
    for b, e in zip(readout_b[:k], readout_e):
        np.testing.assert_array_equal(e["contact"], b["contact"])
        assert e["non_foot_contact"] == b["non_foot_contact"]
        np.testing.assert_allclose(e["contact_force"], b["contact_force"], rtol=0, atol=1e-6)
        np.testing.assert_allclose(e["tau"], b["tau"], rtol=0, atol=1e-9)
    assert sum(b["contact"].sum() for b in readout_b[:k]) > k  # feet were on the floor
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


@pytest.mark.parametrize("backend", ["mujoco_cpu", "mujoco_batch"])
def test_threaded_stepping_gives_the_same_trajectories(backend):
    results = []
    for threads in (1, 2):
        env = BruceEnv(EnvConfig(num_envs=5, physics_threads=threads, seed=7, backend=backend))
        obs, critic = env.reset()
        rng = np.random.default_rng(1)
        for _ in range(5):
            obs, critic, rewards, costs, *_ = env.step(rng.normal(0.0, 1.0, (5, 10)))
        results.append((obs, critic, rewards, costs))
        env.close()
    for a, b in zip(*results):
        np.testing.assert_array_equal(a, b)
