"""Mirror maps: involutions, leg-slot placement and consistency with a hand-mirrored robot state."""

import numpy as np
import pytest
import torch

from eco_mpc.state import SensorReadout, readout_with_truth
from models import bruce_data as bd
from rl_bridge.mirror import (ACTION_MIRROR, ECO_OBS_MIRROR, MirrorMap, action_mirror, frame_mirror,
                              mirror_action, mirror_observation, observation_mirror)
from rl_bridge.observations import (ECO_GAIT_PERIOD, ECO_SPEC, LEGGED_GYM_SPEC, ObservationBuilder,
                                    ObsContext, quat_to_rpy, rpy_to_quat)

Q0 = bd.POSES["eco_default"]
RNG = np.random.default_rng(3)


def mirror_legs_by_hand(v):
    """Swap the left and right 5-joint blocks, negating hip yaw (0) and hip roll (2)."""
    left, right = np.array(v[:5], float), np.array(v[5:10], float)
    for blk in (left, right):
        blk[[0, 2]] *= -1
    return np.r_[right, left]


def make_state(q_legs, qdot_legs, gyro, rpy, lin_vel, ang_vel, t=0.0):
    quat = rpy_to_quat(*rpy)
    return readout_with_truth(
        t=t, q=np.r_[q_legs, Q0[10:]], qdot=np.r_[qdot_legs, np.zeros(6)],
        base_pos=np.array([0.0, 0.0, 0.45]), base_quat=quat,
        base_lin_vel=np.asarray(lin_vel, float), base_ang_vel=np.asarray(ang_vel, float),
        imu_gyro=np.asarray(gyro, float), imu_acc=np.array([0.0, 0.0, 9.81]), imu_quat=quat,
        contact=np.ones(4, bool), contact_force=np.zeros((4, 3)), tau=np.zeros(16))


def mirrored_state(s: SensorReadout) -> SensorReadout:
    """The robot reflected through its sagittal plane, written out term by term."""
    roll, pitch, yaw = quat_to_rpy(s.imu_quat)
    q = s.q.copy()
    q[:10] = mirror_legs_by_hand(s.q[:10] - Q0[:10]) + Q0[:10]  # q0 is itself symmetric
    wx, wy, wz = s.imu_gyro
    vx, vy, vz = s.truth.base_lin_vel
    bx, by, bz = s.truth.base_ang_vel
    return make_state(q[:10], mirror_legs_by_hand(s.qdot[:10]), (-wx, wy, -wz), (-roll, pitch, -yaw),
                      (vx, -vy, vz), (-bx, by, -bz), s.t)


def random_state(t=0.0):
    return make_state(Q0[:10] + RNG.normal(0, 0.2, 10), RNG.normal(0, 2.0, 10), RNG.normal(0, 1.0, 3),
                      RNG.normal(0, 0.2, 3), RNG.normal(0, 0.3, 3), RNG.normal(0, 1.0, 3), t)


@pytest.mark.parametrize("m", [ECO_OBS_MIRROR, observation_mirror(LEGGED_GYM_SPEC), ACTION_MIRROR,
                               frame_mirror(ECO_SPEC)])
def test_each_map_twice_is_identity(m):
    x = RNG.normal(size=(7, m.size))
    np.testing.assert_array_equal(m(m(x)), x)
    xt = torch.as_tensor(x, dtype=torch.float32)
    assert torch.equal(m(m(xt)), xt)
    p = m.matrix()
    np.testing.assert_array_equal(p @ p, np.eye(m.size))


def test_action_left_leg_lands_on_right_slots():
    a = np.arange(1.0, 11.0)
    np.testing.assert_array_equal(mirror_action(a), [-6, 7, -8, 9, 10, -1, 2, -3, 4, 5])
    assert ACTION_MIRROR.index.tolist() == [5, 6, 7, 8, 9, 0, 1, 2, 3, 4]
    assert ACTION_MIRROR.sign.tolist() == [-1, 1, -1, 1, 1] * 2


def test_eco_frame_map_signs_and_slots():
    f = frame_mirror(ECO_SPEC)
    x = np.arange(1.0, 41.0)
    y = f(x)
    np.testing.assert_array_equal(y[0:2], [-1, -2])                  # clock, half a cycle on
    np.testing.assert_array_equal(y[2:5], [3, -4, -5])                # vx kept, vy and yaw rate negated
    for blk in (slice(5, 15), slice(15, 25), slice(25, 35)):          # q, qdot, previous action
        np.testing.assert_array_equal(y[blk], mirror_legs_by_hand(x[blk]))
    np.testing.assert_array_equal(y[35:38], [-36, 37, -38])           # (-wx, wy, -wz)
    np.testing.assert_array_equal(y[38:40], [-39, 40])                # roll negated, pitch kept


def test_history_mirrored_frame_by_frame():
    obs = RNG.normal(size=600)
    f = frame_mirror(ECO_SPEC)
    expected = np.concatenate([f(obs[40 * k:40 * (k + 1)]) for k in range(15)])
    np.testing.assert_array_equal(mirror_observation(obs), expected)
    # left hip yaw of the oldest frame goes, negated, to the right hip yaw slot of that frame
    assert mirror_observation(obs)[10] == -obs[5]


def test_numpy_and_torch_agree():
    obs = RNG.normal(size=(4, 600))
    t = torch.as_tensor(obs)
    np.testing.assert_allclose(mirror_observation(t).numpy(), mirror_observation(obs))
    np.testing.assert_allclose(mirror_action(t[:, :10]).numpy(), mirror_action(obs[:, :10]))
    assert mirror_observation(t).dtype == torch.float64


def test_mirrored_state_gives_mirrored_observation_eco():
    b, bm = ObservationBuilder(ECO_SPEC), ObservationBuilder(ECO_SPEC)
    half = ECO_GAIT_PERIOD / 2
    for k in range(3):
        s = random_state()
        cmd, act = np.array([0.15, 0.05, -0.3]), RNG.normal(0, 1.0, 10)
        t = 0.01 * k
        obs = b.push(s, ObsContext(command=cmd, last_action=act, t=t, default_q=Q0))
        ctx_m = ObsContext(command=cmd * [1, -1, -1], last_action=mirror_legs_by_hand(act), t=t + half,
                           default_q=Q0)
        obs_m = bm.push(mirrored_state(s), ctx_m)
    np.testing.assert_allclose(obs_m, mirror_observation(obs), atol=1e-9)
    np.testing.assert_allclose(mirror_observation(obs_m), obs, atol=1e-9)


def test_mirrored_state_gives_mirrored_observation_legged_gym():
    s = random_state()
    cmd, act = np.array([0.2, -0.1, 0.5]), RNG.normal(0, 1.0, 10)
    b = ObservationBuilder(LEGGED_GYM_SPEC)
    obs = b.frame(s, ObsContext(command=cmd, last_action=act))
    obs_m = b.frame(mirrored_state(s), ObsContext(command=cmd * [1, -1, -1], last_action=mirror_legs_by_hand(act)))
    np.testing.assert_allclose(obs_m, mirror_observation(obs, LEGGED_GYM_SPEC), atol=1e-9)


def test_bad_maps_rejected():
    with pytest.raises(ValueError, match="permutation"):
        MirrorMap(np.array([0, 0]), np.array([1.0, 1.0]))
    with pytest.raises(ValueError, match="needs 10 values"):
        action_mirror(12)
    with pytest.raises(ValueError, match="last axis"):
        ACTION_MIRROR(np.zeros(9))
