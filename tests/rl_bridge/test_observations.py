"""Observation layouts against hand-computed vectors."""

from math import cos, pi, sin

import numpy as np
import pytest

from eco_mpc.state import readout_with_truth
from models import bruce_data as bd
from rl_bridge.observations import (ECO_SPEC, LEGGED_GYM_SPEC, ObservationBuilder, ObservationSpec, ObsContext,
                                    ObsTerm, get_spec, quat_to_matrix, quat_to_rpy, rpy_to_quat, specs_matching)

Q0 = bd.POSES["eco_default"]


def rx(a):
    return np.array([[1, 0, 0], [0, cos(a), -sin(a)], [0, sin(a), cos(a)]])


def ry(a):
    return np.array([[cos(a), 0, sin(a)], [0, 1, 0], [-sin(a), 0, cos(a)]])


def rz(a):
    return np.array([[cos(a), -sin(a), 0], [sin(a), cos(a), 0], [0, 0, 1]])


def make_state(t=0.0, dq=None, qdot=None, gyro=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0),
               base_rpy=None, lin_vel=(0.0, 0.0, 0.0), ang_vel=(0.0, 0.0, 0.0)):
    q = Q0.copy()
    if dq is not None:
        q[:10] += dq
    quat = rpy_to_quat(*rpy)
    return readout_with_truth(
        t=t, q=q, qdot=np.zeros(16) if qdot is None else np.r_[qdot, np.zeros(6)],
        base_pos=np.array([0.0, 0.0, 0.45]),
        base_quat=quat if base_rpy is None else rpy_to_quat(*base_rpy),
        base_lin_vel=np.asarray(lin_vel, float), base_ang_vel=np.asarray(ang_vel, float),
        imu_gyro=np.asarray(gyro, float), imu_acc=np.array([0.0, 0.0, 9.81]), imu_quat=quat,
        contact=np.ones(4, bool), contact_force=np.zeros((4, 3)), tau=np.zeros(16))


DQ = np.array([0.01, -0.02, 0.03, -0.04, 0.05, 0.06, -0.07, 0.08, -0.09, 0.10])
QDOT = np.array([1.0, -2.0, 3.0, -4.0, 5.0, -6.0, 7.0, -8.0, 9.0, -10.0])
ACT = np.array([0.5, -0.4, 0.3, -0.2, 0.1, 1.5, -1.4, 1.3, -1.2, 1.1])


def test_eco_sizes():
    assert ECO_SPEC.frame_size == 40
    assert ECO_SPEC.history == 15 and ECO_SPEC.obs_dim == 600
    assert ECO_SPEC.clip == 18.0
    s = ECO_SPEC.slices()
    assert (s["clock"], s["command"], s["q"], s["qdot"], s["last_action"], s["ang_vel"], s["roll_pitch"]) == (
        slice(0, 2), slice(2, 5), slice(5, 15), slice(15, 25), slice(25, 35), slice(35, 38), slice(38, 40))


@pytest.mark.parametrize("t, clock", [(0.0, (0.0, 1.0)), (0.1375, (1.0, 0.0)), (0.275, (0.0, -1.0))])
def test_eco_frame_hand_computed(t, clock):
    state = make_state(t=99.0, dq=DQ, qdot=QDOT, gyro=(0.3, -0.2, 0.1), rpy=(0.1, -0.2, 0.7))
    ctx = ObsContext(command=np.array([0.1, -0.05, 0.4]), last_action=ACT, t=t, default_q=Q0)
    frame = ObservationBuilder(ECO_SPEC).frame(state, ctx)
    expected = np.r_[clock, 0.2, -0.1, 0.4, DQ, 0.05 * QDOT, ACT, 0.3, -0.2, 0.1, 0.1, -0.2]
    np.testing.assert_allclose(frame, expected, atol=1e-12)


def test_clock_uses_context_time_not_state_time():
    b = ObservationBuilder(ECO_SPEC)
    f = b.frame(make_state(t=3.0), ObsContext(t=0.0))
    np.testing.assert_allclose(f[:2], [0.0, 1.0], atol=1e-12)


def test_eco_frame_is_clipped_at_18():
    state = make_state(qdot=np.full(10, 1000.0), gyro=(-50.0, 0.0, 0.0))
    frame = ObservationBuilder(ECO_SPEC).frame(state, ObsContext(last_action=np.full(10, 30.0)))
    np.testing.assert_allclose(frame[15:25], 18.0)
    np.testing.assert_allclose(frame[25:35], 18.0)
    assert frame[35] == -18.0


def test_history_oldest_first_zero_filled():
    b = ObservationBuilder(ECO_SPEC)
    frames = []
    for k, t in enumerate((0.0, 0.1375, 0.275)):
        ctx = ObsContext(command=np.array([0.1 * (k + 1), 0.0, 0.0]), t=t)
        obs = b.push(make_state(), ctx)
        frames.append(b.frame(make_state(), ctx))
    assert obs.shape == (600,)
    assert np.all(obs[: 12 * 40] == 0.0)
    tail = obs[12 * 40:].reshape(3, 40)
    np.testing.assert_allclose(tail, np.array(frames))
    # oldest frame first: clock (0, 1) then (1, 0) then (0, -1); commands 0.2, 0.4, 0.6
    np.testing.assert_allclose(tail[:, :2], [[0, 1], [1, 0], [0, -1]], atol=1e-12)
    np.testing.assert_allclose(tail[:, 2], [0.2, 0.4, 0.6])
    b.reset()
    assert np.all(b.history() == 0.0)


def test_history_drops_the_oldest_frame():
    spec = ObservationSpec("tiny", (ObsTerm("t", 1, lambda s, c: np.array([c.t])),), history=3, clip=100.0)
    b = ObservationBuilder(spec)
    outs = [b.push(make_state(), ObsContext(t=float(k))) for k in range(1, 6)]
    np.testing.assert_allclose(outs[0], [0, 0, 1])
    np.testing.assert_allclose(outs[1], [0, 1, 2])
    np.testing.assert_allclose(outs[4], [3, 4, 5])


def test_rpy_convention_zyx():
    roll, pitch, yaw = 0.3, -0.4, 1.1
    r_hand = rz(yaw) @ ry(pitch) @ rx(roll)
    q = rpy_to_quat(roll, pitch, yaw)
    np.testing.assert_allclose(quat_to_matrix(q), r_hand, atol=1e-12)
    np.testing.assert_allclose(quat_to_rpy(q), [roll, pitch, yaw], atol=1e-12)
    # a pure rotation about x is roll, about y is pitch
    half = 0.25
    np.testing.assert_allclose(quat_to_rpy([cos(half), sin(half), 0, 0]), [0.5, 0, 0], atol=1e-12)
    np.testing.assert_allclose(quat_to_rpy([cos(half), 0, sin(half), 0]), [0, 0.5, 0], atol=1e-12)


def test_legged_gym_layout_hand_computed():
    assert LEGGED_GYM_SPEC.obs_dim == 12 + 3 * 10 and LEGGED_GYM_SPEC.history == 1
    roll, yaw = 0.2, pi / 2
    # base turned 90 deg left then rolled: world +y velocity is body +x before the roll
    # angular velocity and gravity come from the IMU (gyro, orientation estimate); the linear
    # velocity only the ground truth has, so the layout is a privileged one
    state = make_state(dq=DQ, qdot=QDOT, rpy=(roll, 0.0, yaw), base_rpy=(roll, 0.0, yaw), lin_vel=(0.0, 0.3, 0.0),
                       gyro=(0.4, -0.8, 1.2), ang_vel=(9.0, 9.0, 9.0))
    assert LEGGED_GYM_SPEC.privileged and not ECO_SPEC.privileged
    ctx = ObsContext(command=np.array([0.1, 0.2, 0.4]), last_action=ACT)
    frame = ObservationBuilder(LEGGED_GYM_SPEC).frame(state, ctx)
    # R = Rz(90 deg) Rx(roll): R^T (0, 0.3, 0) = Rx^T (0.3, 0, 0) = (0.3, 0, 0)
    expected = np.r_[0.6, 0.0, 0.0, 0.25 * np.array([0.4, -0.8, 1.2]), [0.0, -sin(roll), -cos(roll)],
                     0.2, 0.4, 0.1, DQ, 0.05 * QDOT, ACT]
    np.testing.assert_allclose(frame, expected, atol=1e-12)


def test_spec_lookup():
    assert get_spec("eco") is ECO_SPEC
    assert specs_matching(600) == ["eco"]
    assert specs_matching(42) == ["legged_gym"]
    with pytest.raises(ValueError, match="unknown observation spec"):
        get_spec("isaac")


def test_spec_validation():
    with pytest.raises(ValueError, match="scale has 2 values"):
        ObsTerm("x", 3, lambda s, c: np.zeros(3), scale=(1.0, 2.0))
    with pytest.raises(ValueError, match="history"):
        ObservationSpec("bad", ECO_SPEC.terms, history=0)
    with pytest.raises(ValueError, match="duplicate"):
        ObservationSpec("bad", ECO_SPEC.terms[:1] * 2)
    spec = ObservationSpec("bad", (ObsTerm("x", 3, lambda s, c: np.zeros(2)),))
    with pytest.raises(ValueError, match="produced 2 values"):
        ObservationBuilder(spec).frame(make_state(), ObsContext())
