"""MuJoCo plant at 1 kHz: reset to a named pose with a seed, step on an actuator command, read out the
state, and apply pushes (force pulses on the pelvis through xfrc_applied) and base velocity kicks."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig, ActuatorInterface
from eco_mpc.contacts import read_contacts
from eco_mpc.state import RobotState
from models import bruce_data as bd
from models.joint_order import mujoco_addresses
from models.loaders import ground_base_height, load_mujoco


@dataclass
class SimConfig:
    """Plant settings. Noise figures are 1-sigma Gaussian; the seed of reset() draws them.

    init_joint_noise: std of the initial leg joint perturbation (rad).
    gyro_noise / joint_pos_noise / joint_vel_noise / euler_noise: sensor noise on the read-out.
    """

    model_path: str | None = None
    dt: float = 0.001
    init_joint_noise: float = 0.005
    gyro_noise: float = 0.0
    joint_pos_noise: float = 0.0
    joint_vel_noise: float = 0.0
    euler_noise: float = 0.0
    floor_friction: float | None = None

    def __post_init__(self):
        if abs(self.dt - 0.001) > 1e-12:
            raise ValueError(f"SimConfig.dt={self.dt}: the bench runs MuJoCo at 1 kHz (dt = 0.001)")
        for name in ("init_joint_noise", "gyro_noise", "joint_pos_noise", "joint_vel_noise", "euler_noise"):
            v = getattr(self, name)
            if not (0.0 <= v <= 1.0):
                raise ValueError(f"SimConfig.{name}={v} is outside [0, 1]")
        if self.floor_friction is not None and not (0.01 <= self.floor_friction <= 5.0):
            raise ValueError(f"SimConfig.floor_friction={self.floor_friction} is outside [0.01, 5]")


@dataclass(frozen=True)
class Push:
    """A force pulse on the pelvis: ``force`` (N, world frame) from ``start_s`` for ``duration_s``."""

    start_s: float
    duration_s: float
    force: tuple[float, float, float]

    @staticmethod
    def from_direction(start_s: float, duration_s: float, magnitude_n: float, direction_deg: float) -> "Push":
        """Horizontal push; direction 0 deg = +x (forward), 90 deg = +y (left)."""
        a = np.deg2rad(direction_deg)
        return Push(start_s, duration_s, (magnitude_n * np.cos(a), magnitude_n * np.sin(a), 0.0))

    def active(self, t: float) -> bool:
        return self.start_s <= t < self.start_s + self.duration_s - 1e-12


def total_push_force(pushes, t: float) -> np.ndarray:
    """Sum of the forces (N, world) of the pushes acting at time t."""
    f = np.zeros(3)
    for p in pushes:
        if p.active(t):
            f += p.force
    return f


@dataclass
class Simulator:
    config: SimConfig = field(default_factory=SimConfig)
    actuator_config: ActuatorConfig = field(default_factory=ActuatorConfig)

    def __post_init__(self):
        self.model = load_mujoco(self.config.model_path)
        if self.config.floor_friction is not None:
            self.model.geom_friction[:, 0] = self.config.floor_friction
        self.data = mujoco.MjData(self.model)
        self.actuators = ActuatorInterface(self.actuator_config, self.config.dt)
        self._qadr, self._vadr, self._act = mujoco_addresses(self.model)
        self._base_body = self.model.body("base_link").id
        self._floor = self.model.geom("floor").id
        self._foot_geoms = np.array([self.model.geom(n).id for n in bd.CONTACT_POINTS])
        self._foot_slot = {int(g): k for k, g in enumerate(self._foot_geoms)}
        self._gyro = self.model.sensor("imu_gyro").adr[0]
        self._acc = self.model.sensor("imu_acc").adr[0]
        self._quat = self.model.sensor("imu_quat").adr[0]
        self.pushes: list[Push] = []
        self._rng = np.random.default_rng(0)
        self._force6 = np.zeros(6)
        self._contact_f6 = np.zeros(6)
        self.nominal_base_height = 0.0
        self.reset()

    @property
    def dt(self) -> float:
        return self.config.dt

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def total_mass(self) -> float:
        return float(np.sum(self.model.body_mass))

    def reset(self, pose: str | np.ndarray = "vendor_stance", seed: int = 0) -> RobotState:
        """Put the robot at a named pose (models.POSES) or a 16-vector, feet on the floor, at rest.

        The seed draws the initial leg joint perturbation and every noise of this run.
        """
        if isinstance(pose, str):
            if pose not in bd.POSES:
                raise KeyError(f"unknown pose {pose!r}; known poses: {sorted(bd.POSES)}")
            q_joints = bd.POSES[pose].copy()
        else:
            q_joints = np.asarray(pose, dtype=float).copy()
            if q_joints.shape != (bd.N_JOINTS,):
                raise ValueError(f"pose must have {bd.N_JOINTS} joint values, got shape {q_joints.shape}")
        self._rng = np.random.default_rng(seed)
        self.actuators.reset(np.random.default_rng(self._rng.integers(2**63)))
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)
        self.data.qpos[self._qadr] = q_joints
        self.nominal_base_height = ground_base_height(self.model, self.data, self._foot_geoms)
        if self.config.init_joint_noise > 0:
            q_joints[: bd.N_LEG] += self._rng.normal(0.0, self.config.init_joint_noise, bd.N_LEG)
            self.data.qpos[self._qadr] = q_joints
        self.data.qpos[2] = 0.0
        self.data.qpos[2] = ground_base_height(self.model, self.data, self._foot_geoms)
        self.pushes = []
        mujoco.mj_forward(self.model, self.data)
        return self.read_state()

    def add_push(self, push: Push) -> None:
        self.pushes.append(push)

    def kick(self, dv_world: np.ndarray, dw_body: np.ndarray | None = None) -> None:
        """Base velocity kick: add dv (m/s, world) and optionally dw (rad/s, body) to the base twist."""
        self.data.qvel[0:3] += np.asarray(dv_world, dtype=float)
        if dw_body is not None:
            self.data.qvel[3:6] += np.asarray(dw_body, dtype=float)

    def push_force(self, t: float) -> np.ndarray:
        """Total push force (N, world) acting at time t."""
        return total_push_force(self.pushes, t)

    def step(self, command: ActuatorCommand) -> RobotState:
        """Advance one 1 kHz physics step under ``command`` and return the new read-out."""
        d = self.data
        self.actuators.submit(command)
        q = d.qpos[self._qadr]
        qdot = d.qvel[self._vadr]
        tau = self.actuators.torques(q, qdot)
        d.ctrl[self._act] = tau
        if self.pushes:
            self._force6[:3] = self.push_force(float(d.time))
        else:
            self._force6[:3] = 0.0
        d.xfrc_applied[self._base_body] = self._force6
        mujoco.mj_step(self.model, d)
        return self.read_state()

    def read_state(self) -> RobotState:
        d, m = self.data, self.model
        contact, forces, non_foot, _ = read_contacts(m, d, self._floor, self._foot_slot)
        sensors = d.sensordata
        gyro = sensors[self._gyro:self._gyro + 3].copy()
        quat = sensors[self._quat:self._quat + 4].copy()
        # fancy indexing already copies
        q = d.qpos[self._qadr]
        qdot = d.qvel[self._vadr]
        cfg = self.config
        if cfg.gyro_noise:
            gyro += self._rng.normal(0.0, cfg.gyro_noise, 3)
        if cfg.joint_pos_noise:
            q += self._rng.normal(0.0, cfg.joint_pos_noise, q.shape)
        if cfg.joint_vel_noise:
            qdot += self._rng.normal(0.0, cfg.joint_vel_noise, qdot.shape)
        if cfg.euler_noise:
            quat = _perturb_quat(quat, self._rng.normal(0.0, cfg.euler_noise, 3))
        base_q = d.qpos[0:7].copy()
        base_v = d.qvel[0:6].copy()
        return RobotState(
            t=float(d.time), q=q, qdot=qdot,
            base_pos=base_q[0:3], base_quat=base_q[3:7],
            base_lin_vel=base_v[0:3], base_ang_vel=base_v[3:6],
            imu_gyro=gyro, imu_acc=sensors[self._acc:self._acc + 3].copy(), imu_quat=quat,
            contact=contact, contact_force=forces, tau=self.actuators.last_tau.copy(),
            non_foot_contact=non_foot,
        )


def _perturb_quat(quat_wxyz: np.ndarray, rotvec: np.ndarray) -> np.ndarray:
    """Rotate an orientation by a small body-frame rotation vector (rad)."""
    angle = np.linalg.norm(rotvec)
    if angle < 1e-12:
        return quat_wxyz
    axis = rotvec / angle
    dq = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis])
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, quat_wxyz, dq)
    return out
