"""Batched ECO observations equal ObservationBuilder's, frame by frame and across the history."""

import numpy as np
import pytest

from eco_mpc.state import readout_with_truth
from models import bruce_data as bd
from rl_bridge.env.observations_batched import (FrameHistory, eco_frames, quat_to_matrix_batch,
                                                quat_to_rpy_batch)
from rl_bridge.observations import ECO_SPEC, ObsContext, ObservationBuilder, quat_to_matrix, quat_to_rpy, rpy_to_quat

N = 6


def _states(rng, n):
    states = []
    for _ in range(n):
        quat = rpy_to_quat(*rng.uniform([-0.6, -0.6, -3.0], [0.6, 0.6, 3.0]))
        quat = quat * rng.uniform(0.9, 1.1)  # not normalized, as a noisy estimate might be
        states.append(readout_with_truth(
            t=0.0, q=rng.normal(0, 0.5, 16), qdot=rng.normal(0, 20.0, 16), base_pos=rng.normal(0, 1, 3),
            base_quat=quat, base_lin_vel=rng.normal(0, 1, 3), base_ang_vel=rng.normal(0, 1, 3),
            imu_gyro=rng.normal(0, 25.0, 3), imu_acc=np.zeros(3), imu_quat=quat, contact=np.zeros(4, bool),
            contact_force=np.zeros((4, 3)), tau=np.zeros(16)))
    return states


def test_batched_frames_and_history_match_the_builder():
    rng = np.random.default_rng(0)
    q0 = bd.POSES["eco_default"]
    builders = [ObservationBuilder(ECO_SPEC) for _ in range(N)]
    history = FrameHistory(N, ECO_SPEC.history, ECO_SPEC.frame_size)
    for step in range(ECO_SPEC.history + 3):  # past a full history, so old frames drop out
        states = _states(rng, N)
        t = rng.uniform(0, 30, N)
        cmd = rng.normal(0, 5.0, (N, 3))   # large enough that some values hit the +-18 clip
        last = rng.normal(0, 10.0, (N, 10))
        expected = np.array([b.push(s, ObsContext(command=cmd[i], last_action=last[i], t=t[i], default_q=q0))
                             for i, (b, s) in enumerate(zip(builders, states))])
        rp = quat_to_rpy_batch(np.array([s.imu_quat for s in states]))[:, :2]
        frames = eco_frames(t, cmd, np.array([s.q[:10] for s in states]), np.array([s.qdot[:10] for s in states]),
                            last, np.array([s.imu_gyro for s in states]), rp, q0[:10])
        got = history.push(frames)
        assert got.shape == (N, 600)
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-12)
    assert np.any(np.abs(got) == ECO_SPEC.clip)


def test_batched_orientation_helpers_match_the_single_ones():
    rng = np.random.default_rng(1)
    quats = rng.normal(size=(20, 4))
    np.testing.assert_allclose(quat_to_matrix_batch(quats), [quat_to_matrix(q) for q in quats], atol=1e-14)
    np.testing.assert_allclose(quat_to_rpy_batch(quats), [quat_to_rpy(q) for q in quats], atol=1e-12)


def test_history_reset_clears_only_the_given_envs():
    h = FrameHistory(3, 2, 4)
    h.push(np.ones((3, 4)))
    h.push(2 * np.ones((3, 4)))
    h.reset(np.array([1]))
    out = h.push(3 * np.ones((3, 4)))
    np.testing.assert_array_equal(out[0], [2] * 4 + [3] * 4)
    np.testing.assert_array_equal(out[1], [0] * 4 + [3] * 4)


def test_env_observation_sizes():
    from rl_bridge.env import BruceEnv, EnvConfig

    env = BruceEnv(EnvConfig(num_envs=2))
    obs0, critic = env.reset()
    obs = obs0
    assert obs.shape == (2, 600) and critic.shape == (2, 195)
    assert np.all(obs[:, :-40] == 0) and np.all(critic[:, :-65] == 0)  # zero-filled history at reset
    obs, critic, *_ = env.step(np.zeros((2, 10)))
    assert np.all(np.isfinite(obs)) and np.all(np.isfinite(critic))
    np.testing.assert_array_equal(obs[:, -80:-40], obs0[:, -40:])  # the history shifted by one frame
    # the newest critic frame starts with the noise-free actor frame; its clock is the actor's
    np.testing.assert_allclose(critic[:, -65:-63], obs[:, -40:-38], atol=1e-12)
    with pytest.raises(ValueError, match="non-finite"):
        env.step(np.full((2, 10), np.nan))
