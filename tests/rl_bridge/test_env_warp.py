"""The MuJoCo Warp back end, run on Warp's CPU device: its PD kernel is the shared actuator law, it
replays the CPU back end's trajectory to float32 accuracy, a reset leaves the other worlds
untouched, overflows are counted, and a tiny training runs end to end on it."""

import json

import numpy as np
import pytest

pytest.importorskip("mujoco_warp")

from eco_mpc.actuator import actuator_torques  # noqa: E402
from models import bruce_data as bd  # noqa: E402
from models.joint_order import mujoco_addresses  # noqa: E402
from rl_bridge.env import EnvConfig  # noqa: E402
from rl_bridge.env.batched_mujoco import MujocoCpuBackend  # noqa: E402
from rl_bridge.env.batched_warp import MujocoWarpBackend  # noqa: E402

N = 3
FIELDS = ("q", "qdot", "base_pos", "base_quat", "imu_gyro", "imu_quat", "point_pos", "contact", "contact_force",
          "non_foot_contact", "self_collisions", "tau")


def _start(n):
    return np.tile(bd.POSES["eco_default"], (n, 1)), np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))


def _gains(n):
    # stiffer than ECO's so the plant stands through the replay instead of folding up
    kp = np.tile(np.tile(bd.ECO_KP_LEG, 2), (n, 1)) * 6.0
    kd = np.tile(np.tile(bd.ECO_KD_LEG, 2), (n, 1)) * 2.0
    return kp, kd


def _targets(n, steps):
    q0 = bd.POSES["eco_default"][:bd.N_LEG]
    rng = np.random.default_rng(4)
    wobble = np.cumsum(rng.normal(0.0, 0.02, (steps, n, bd.N_LEG)), axis=0)
    return q0 + np.clip(wobble, -0.15, 0.15)


@pytest.fixture(scope="module")
def warp_backend():
    return MujocoWarpBackend(N, device="cpu")


def test_the_pd_kernel_is_the_shared_actuator_law(warp_backend):
    """The kernel on random states, targets, delays, gains and strengths against
    eco_mpc.actuator.actuator_torques on the same (float32) inputs, with clamp and arm limits hit."""
    import warp as wp

    from rl_bridge.env.batched_warp import _pd_substep

    b, law, m = warp_backend, warp_backend.actuator_config, warp_backend.base_model
    assert law.limit == "clamp" and law.clamp_nm == bd.ECO_TORQUE_CLAMP
    assert law.arm_torque_limit == bd.ARM_TORQUE_LIMIT and (law.arm_kp, law.arm_kd) == (bd.ARM_KP, bd.ARM_KD)
    n, substep, dt = 64, 4, b.physics_dt
    rng = np.random.default_rng(9)
    f32 = lambda a: np.asarray(a, dtype=np.float32)  # noqa: E731
    qpos, qvel = f32(rng.normal(0.0, 0.5, (n, m.nq))), f32(rng.normal(0.0, 3.0, (n, m.nv)))
    prev, target = f32(rng.normal(0.0, 0.5, (n, bd.N_LEG))), f32(rng.normal(0.0, 0.5, (n, bd.N_LEG)))
    delay = rng.integers(0, 10, n).astype(np.int32)
    kp = f32(np.tile(bd.ECO_KP_LEG, 2) * rng.uniform(0.5, 8.0, (n, bd.N_LEG)))
    kd = f32(np.tile(bd.ECO_KD_LEG, 2) * rng.uniform(0.5, 8.0, (n, bd.N_LEG)))
    strength = f32(rng.uniform(0.9, 1.1, n))
    with wp.ScopedDevice(b.device):
        ctrl, tau, energy = wp.zeros((n, m.nu), dtype=float), wp.zeros((n, bd.N_JOINTS), dtype=float), wp.zeros(n)
        wp.launch(_pd_substep, dim=n,
                  inputs=[wp.array(qpos), wp.array(qvel), b._qadr, b._vadr, b._act, wp.array(prev), wp.array(target),
                          wp.array(delay), wp.array(kp), wp.array(kd), wp.array(strength), b._arm_pose,
                          float(law.arm_kp), float(law.arm_kd), float(law.clamp_nm), float(law.arm_torque_limit),
                          substep, dt],
                  outputs=[ctrl, tau, energy])
        ctrl, tau, energy = ctrl.numpy(), tau.numpy(), energy.numpy()
    q, qdot = qpos[:, b.qadr].astype(float), qvel[:, b.vadr].astype(float)
    q_des = np.where(substep < delay[:, None], prev, target).astype(float)
    expected = actuator_torques(law, q, qdot, q_des=q_des, kp=kp.astype(float), kd=kd.astype(float),
                                strength=strength.astype(float)[:, None])
    np.testing.assert_allclose(tau, expected, rtol=0, atol=2e-5)
    np.testing.assert_array_equal(ctrl[:, mujoco_addresses(m)[2]], tau)
    np.testing.assert_allclose(energy, np.abs(expected[:, :bd.N_LEG] * qdot[:, :bd.N_LEG]).sum(1) * dt, rtol=1e-5)
    # the limits were exercised, and the delayed target was used somewhere
    assert np.any(np.abs(expected[:, :bd.N_LEG]) == law.clamp_nm) and np.any(np.abs(expected[:, :bd.N_LEG]) < 1.0)
    assert np.any(np.abs(expected[:, bd.N_LEG:]) == law.arm_torque_limit)
    assert np.any(substep < delay) and np.any(substep >= delay)


def test_warp_backend_replays_the_cpu_backend(warp_backend):
    steps = 40
    # friction 0.8 or more: at 0.5 with the lateral push, stick-slip grows the float32 gap to 4e-3 rad
    params = {"payload_kg": np.array([0.0, 0.3, -0.2]), "friction": np.array([1.0, 0.8, 1.5]),
              "armature_add": np.array([0.0, 0.005, 0.01]), "com_offset_m": np.array([[0, 0, 0], [0.02, 0, 0],
                                                                                      [0, -0.02, 0.01]]),
              "damping_ratio": np.array([1.0, 0.5, 0.8]), "joint_friction_nm": np.array([0.02, 0.03, 0.05])}
    cpu = MujocoCpuBackend(N, per_env_models=True)
    q0, quat = _start(N)
    quat[2] = [0.9995, 0.0, 0.0316, 0.0]  # a tilted start on one world
    quat[2] /= np.linalg.norm(quat[2])
    heights = []
    for b in (warp_backend, cpu):
        b.apply_params(np.arange(N), params)
        heights.append(b.reset_envs(np.arange(N), q0, quat))
    np.testing.assert_allclose(heights[0], heights[1], atol=1e-12)
    kp, kd = _gains(N)
    targets = _targets(N, steps)
    prev = q0[:, :bd.N_LEG]
    delay = np.array([0, 3, 7])
    strength = np.array([1.0, 0.9, 1.1])
    energy = np.zeros((2, N))
    worst = dict.fromkeys(FIELDS, 0.0)
    for k in range(steps):
        push = np.zeros((N, 3))
        if k == 15:
            push[:, 0], push[1, 1] = 30.0, -20.0
        for i, b in enumerate((warp_backend, cpu)):
            energy[i] += b.step(prev, targets[k], delay, kp, kd, strength, push, 2)
            if k == 30:
                b.add_base_velocity(np.array([1]), np.array([[0.1, 0.0, 0.0]]), np.array([[0.0, 0.0, 0.2]]))
        prev = targets[k]
        w, c = warp_backend.read(), cpu.read()
        for f in FIELDS:
            worst[f] = max(worst[f], float(np.max(np.abs(getattr(w, f).astype(float) - getattr(c, f).astype(float)))))
    assert not cpu.read().non_foot_contact.any()
    # float32 against float64 over 0.4 s of contact dynamics with a push and a kick
    assert worst["q"] < 2e-4 and worst["base_pos"] < 1e-4 and worst["base_quat"] < 1e-4, worst
    assert worst["qdot"] < 0.02 and worst["imu_gyro"] < 0.01 and worst["point_pos"] < 1e-4, worst
    assert worst["contact"] == 0 and worst["non_foot_contact"] == 0 and worst["self_collisions"] == 0, worst
    assert worst["contact_force"] < 0.2 and worst["tau"] < 0.02, worst
    np.testing.assert_allclose(energy[0], energy[1], rtol=1e-3)
    assert energy[1].min() > 0.1  # the replay did work
    assert warp_backend.overflow_steps == 0


def test_a_reset_leaves_the_other_worlds_bitwise_alone(warp_backend):
    other = MujocoWarpBackend(N, device="cpu")
    q0, quat = _start(N)
    kp, kd = _gains(N)
    targets = _targets(N, 12)
    for b in (warp_backend, other):
        b.apply_params(np.arange(N), {"friction": np.ones(N)})
        b.reset_envs(np.arange(N), q0, quat)
    prev = q0[:, :bd.N_LEG]
    zeros, ones, no_delay = np.zeros((N, 3)), np.ones(N), np.zeros(N, dtype=int)
    for k in range(12):
        e = [b.step(prev, targets[k], no_delay, kp, kd, ones, zeros) for b in (warp_backend, other)]
        prev = targets[k]
        if k == 5:
            heights = warp_backend.reset_envs(np.array([1]), q0[:1], quat[:1])
            fresh = warp_backend.read()
            assert np.all(fresh.qdot[1] == 0.0) and fresh.base_pos[1, 2] == pytest.approx(heights[0], abs=1e-6)
            np.testing.assert_allclose(fresh.q[1], q0[0], atol=1e-6)
            # the reset world's read-out (contacts, sensors, points) is its new state's, as on the CPU
            cpu = MujocoCpuBackend(1, per_env_models=False)
            cpu.reset_envs(np.arange(1), q0[:1], quat[:1])
            ref = cpu.read()
            np.testing.assert_array_equal(fresh.contact[1], ref.contact[0])
            assert fresh.contact[1].any()
            np.testing.assert_allclose(fresh.point_pos[1], ref.point_pos[0], atol=1e-6)
            np.testing.assert_allclose(fresh.imu_quat[1], ref.imu_quat[0], atol=1e-6)
            np.testing.assert_allclose(fresh.contact_force[1], ref.contact_force[0], atol=1e-3)
        a, b = warp_backend.read(), other.read()
        for world in (0, 2):
            assert e[0][world] == e[1][world]
            for f in FIELDS:
                np.testing.assert_array_equal(getattr(a, f)[world], getattr(b, f)[world], err_msg=f"{f} step {k}")


def test_overflowing_constraint_rows_are_counted():
    tight = MujocoWarpBackend(1, device="cpu", constraints_per_env=16, per_env_models=False)
    q0, quat = _start(1)
    kp, kd = _gains(1)
    tight.reset_envs(np.arange(1), q0, quat)
    # four line-foot contacts (4 pyramid rows each) and ten leg friction-loss rows do not fit in 16
    tight.step(q0[:, :bd.N_LEG], q0[:, :bd.N_LEG], np.zeros(1, dtype=int), kp, kd, np.ones(1), np.zeros((1, 3)))
    tight.read()
    assert tight.overflow_steps > 0
    with pytest.raises(RuntimeError, match="per_env_models"):
        tight.apply_params(np.arange(1), {"friction": np.ones(1)})


def test_bad_devices_and_sizes_are_named():
    with pytest.raises(ValueError, match="physics_device"):
        EnvConfig(backend="mujoco_warp", physics_device="tpu")
    with pytest.raises(ValueError, match="cuda_graph"):
        EnvConfig(backend="mujoco_warp", cuda_graph="yes")
    with pytest.raises(ValueError, match="CPU only"):
        EnvConfig(backend="mujoco_cpu", physics_device="cuda")
    with pytest.raises(ValueError, match="not available"):
        MujocoWarpBackend(1, device="cuda:63")
    with pytest.raises(ValueError, match="contacts_per_env"):
        MujocoWarpBackend(1, device="cpu", contacts_per_env=2)


def test_tiny_training_on_the_warp_backend(tmp_path):
    from eco_mpc.cli import main
    from rl_bridge.policies import load_policy

    out = tmp_path / "run"
    assert main(["train", "--algo", "ppo_lag", "--iterations", "1", "--envs", "3", "--steps-per-env", "4",
                 "--actor-hidden", "16,16,16", "--critic-hidden", "16,16,16", "--no-progress",
                 "--physics-backend", "mujoco_warp", "--physics-device", "cpu", "--out", str(out)]) == 0
    config = json.loads((out / "config.json").read_text())
    assert config["backend"]["physics"] == "mujoco_warp" and config["backend"]["device"] == "cpu"
    assert config["env"]["backend"] == "mujoco_warp" and config["versions"]["mujoco_warp"]
    assert load_policy(out / "latest.pt").obs_dim == 600
