"""MuJoCo plant at 1 kHz: reset to a named pose with a seed, step on an actuator command, and give out
two read-outs: the exact :class:`GroundTruth` (for the bench) and the :class:`SensorReadout` of
BRUCE's encoders and IMU (for the controller, through :mod:`eco_mpc.sensors`). Pushes are force
pulses on the pelvis (xfrc_applied); kicks add to the base twist."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig, ActuatorInterface
from eco_mpc.config import check_ranges
from eco_mpc.contacts import read_contacts
from eco_mpc.faults import build_plant, floor_of
from eco_mpc.randomization import (PLANT_KEYS, RANDOMIZATIONS, RandomizationConfig, apply_plant_params,
                                   nominal_plant_params, plant_values, table_ii_draw)
from eco_mpc.sensors import SensorConfig, SensorModel
from eco_mpc.state import GroundTruth, SensorReadout
from models import bruce_data as bd
from models.joint_order import mujoco_addresses
from models.loaders import ground_base_height


@dataclass
class SimConfig:
    """Plant settings. The seed of reset() draws every random quantity of a run.

    init_joint_noise: std of the initial leg joint perturbation (rad).
    sensors: the sensor model (:class:`eco_mpc.sensors.SensorConfig`: datasheet noise, bias and latency
        by default, plus optional extra noise at the ECO training levels).
    floor_friction: sliding friction of every geom (None keeps the model's).

    Plant faults (:mod:`eco_mpc.faults`; the defaults leave the model as read):
    payload_kg: mass added to the base body (kg; negative takes mass off), its CoM ``payload_com``
        (m, base frame axes) from the base's own CoM.
    link_mass_scale: factor on every body's mass and inertia; link_mass_error: relative 1-sigma
        error drawn per body; link_com_error: 1-sigma CoM offset per body and axis (m); fault_seed
        draws these errors.
    floor_slope_deg: floor slope (deg) about floor_slope_axis ('pitch': rising along +x, 'roll':
        rising toward +y); floor_step_height (m): a box step on the floor from floor_step_x (m)
        along the floor for floor_step_length (m).
    joint_friction_scale, joint_damping_scale: factors on the joints' dry friction and damping.

    Domain randomization (:mod:`eco_mpc.randomization`):
    randomization: 'none' (the plant as configured) or 'table_ii': at every reset(seed) ONE draw of
        the ECO paper's Table II from the seed's own stream (the run's other random numbers do not
        move), written into the plant by the training environment's own law: base payload and COM
        offset, the friction of every geom, the contact damping ratio, the leg joints' dry friction and
        armature; the motor strength, the leg gain factors (on the gains a controller commands) and the
        action delay go to the actuator (on top of its own settings: strength and factors multiply,
        delays add); the Euler offsets tilt the start orientation; and the sensor model's extra noise
        takes Table II's observation noise levels wherever it is 0. The run's summary records the draw.
    randomization_scale: Table II's ranges shrunk about their neutral values by this factor in [0, 1]
        (:func:`eco_mpc.randomization.scaled_randomization`, as ``eco-mpc distill --randomization-scale``).
    """

    model_path: str | None = None
    dt: float = 0.001
    init_joint_noise: float = 0.005
    sensors: SensorConfig = field(default_factory=SensorConfig)
    floor_friction: float | None = None
    payload_kg: float = 0.0
    payload_com: tuple = (0.0, 0.0, 0.0)
    link_mass_scale: float = 1.0
    link_mass_error: float = 0.0
    link_com_error: float = 0.0
    fault_seed: int = 0
    floor_slope_deg: float = 0.0
    floor_slope_axis: str = "pitch"
    floor_step_height: float = 0.0
    floor_step_x: float = 0.4
    floor_step_length: float = 0.5
    joint_friction_scale: float = 1.0
    joint_damping_scale: float = 1.0
    randomization: str = "none"
    randomization_scale: float = 1.0

    def __post_init__(self):
        if abs(self.dt - 0.001) > 1e-12:
            raise ValueError(f"SimConfig.dt={self.dt}: the bench runs MuJoCo at 1 kHz (dt = 0.001)")
        if not (0.0 <= self.init_joint_noise <= 1.0):
            raise ValueError(f"SimConfig.init_joint_noise={self.init_joint_noise} is outside [0, 1]")
        if self.floor_friction is not None and not (0.01 <= self.floor_friction <= 5.0):
            raise ValueError(f"SimConfig.floor_friction={self.floor_friction} is outside [0.01, 5]")
        self._check_faults()
        self._check_randomization()

    def _check_randomization(self) -> None:
        if self.randomization not in RANDOMIZATIONS:
            raise ValueError(f"SimConfig.randomization must be one of {RANDOMIZATIONS}, got {self.randomization!r}")
        check_ranges(self, (("randomization_scale", 0.0, 1.0),))
        if self.randomization == "table_ii":
            # Table II sets these itself: a second setting would be overwritten silently
            if self.floor_friction is not None:
                raise ValueError("SimConfig.floor_friction cannot be combined with randomization='table_ii' "
                                 "(Table II draws the friction of every geom)")
            if self.joint_friction_scale != 1.0:
                raise ValueError("SimConfig.joint_friction_scale cannot be combined with randomization='table_ii' "
                                 "(Table II draws the leg joints' dry friction)")

    @property
    def table_ii(self) -> bool:
        return self.randomization == "table_ii"

    def _check_faults(self) -> None:
        from eco_mpc.faults import SLOPE_AXES

        com = tuple(float(v) for v in self.payload_com)
        if len(com) != 3 or not all(math.isfinite(v) and abs(v) <= 0.1 for v in com):
            raise ValueError(f"SimConfig.payload_com={self.payload_com}: expected 3 offsets (m), each in [-0.1, 0.1]")
        self.payload_com = com
        if self.floor_slope_axis not in SLOPE_AXES:
            raise ValueError(f"SimConfig.floor_slope_axis must be one of {SLOPE_AXES}, got {self.floor_slope_axis!r}")
        check_ranges(self, (("payload_kg", -0.5, 1.0), ("link_mass_scale", 0.5, 1.5), ("link_mass_error", 0.0, 0.3),
                            ("link_com_error", 0.0, 0.02), ("fault_seed", 0, 2**31 - 1),
                            ("floor_slope_deg", -10.0, 10.0), ("floor_step_height", 0.0, 0.05),
                            ("floor_step_x", 0.15, 100.0), ("floor_step_length", 0.05, 100.0),
                            ("joint_friction_scale", 0.0, 10.0), ("joint_damping_scale", 0.0, 10.0)))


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
        # the floor geoms: the plane, and the step of a stepped floor (eco_mpc.faults)
        self.model, self._floor = build_plant(self.config)
        self.floor = floor_of(self.config)
        if self.config.floor_friction is not None:
            self.model.geom_friction[:, 0] = self.config.floor_friction
        self.data = mujoco.MjData(self.model)
        self.actuators = ActuatorInterface(self.actuator_config, self.config.dt)
        self._qadr, self._vadr, self._act = mujoco_addresses(self.model)
        self._leg_dofs = self._vadr[: bd.N_LEG]
        # the joints' qpos / qvel blocks as slices where contiguous (views, not gathers, each tick)
        self._q_sl, self._v_sl = _as_slice(self._qadr), _as_slice(self._vadr)
        self._pushing = True  # the pelvis force was (maybe) non-zero on the last step
        self._base_body = self.model.body("base_link").id
        self._foot_geoms = np.array([self.model.geom(n).id for n in bd.CONTACT_POINTS])
        self._foot_slot = {int(g): k for k, g in enumerate(self._foot_geoms)}
        self._gyro = self.model.sensor("imu_gyro").adr[0]
        self._acc = self.model.sensor("imu_acc").adr[0]
        self._quat = self.model.sensor("imu_quat").adr[0]
        self.pushes: list[Push] = []
        self._rng = np.random.default_rng(0)
        self._force6 = np.zeros(6)
        self.sensor_config = table_ii_sensors(self.config)
        self.sensors = SensorModel(self.sensor_config, self.config.dt, bd.N_JOINTS)
        # the plant as configured (faults included): every Table II draw is applied relative to it
        self._nominal_plant = (nominal_plant_params(self.model, self._base_body, self._leg_dofs)
                               if self.config.table_ii else None)
        #: this run's Table II draw and the plant it gave (None without randomization)
        self.plant_draw: dict | None = None
        self._start_quat = np.array([1.0, 0.0, 0.0, 0.0])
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

    def reset(self, pose: str | np.ndarray = "vendor_stance", seed: int = 0) -> GroundTruth:
        """Put the robot at a named pose (models.POSES) or a 16-vector, feet on the floor, at rest.

        The seed draws the initial leg joint perturbation and every noise of this run, and with
        ``randomization='table_ii'`` the plant (from a stream of its own).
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
        if self.config.table_ii:
            self._draw_plant(seed)
        self.actuators.reset(np.random.default_rng(self._rng.integers(2**63)))
        self.sensors.reset(np.random.default_rng(self._rng.integers(2**63)))
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[3:7] = self._start_quat
        self.data.qpos[self._qadr] = q_joints
        # the base height above the floor under it; on a flat floor its z
        self.nominal_base_height = self._ground_base_height() - self.floor.height(*self.data.qpos[0:2])
        if self.config.init_joint_noise > 0:
            q_joints[: bd.N_LEG] += self._rng.normal(0.0, self.config.init_joint_noise, bd.N_LEG)
            self.data.qpos[self._qadr] = q_joints
        self.data.qpos[2] = 0.0
        self.data.qpos[2] = self._ground_base_height()
        self.pushes = []
        self._pushing = True
        mujoco.mj_forward(self.model, self.data)
        self.truth = self.ground_truth()
        return self.truth

    def _draw_plant(self, seed: int) -> None:
        """Draw this run's Table II sample and apply it: the plant by the training back end's law
        (:func:`apply_plant_params`), the actuation to a fresh actuator interface, the Euler offsets
        to the start orientation. Records it in :attr:`plant_draw`."""
        cfg, dt = self.config, self.config.dt
        p = table_ii_draw(seed, cfg.randomization_scale, dt)
        apply_plant_params(self.model, self._base_body, self._leg_dofs, self._nominal_plant,
                           {k: p[k] for k in PLANT_KEYS if k in p})
        own = self.actuator_config
        strength = float(p["motor_strength"][0])
        delay_s = round(int(p["delay_steps"][0]) * dt, 12)  # whole physics steps
        kp_f, kd_f = p["kp_factor"][0], p["kd_factor"][0]
        actuator = replace(own, motor_strength=own.motor_strength * strength, delay_s=own.delay_s + delay_s,
                           kp_factor=tuple(kp_f if own.kp_factor is None else np.multiply(own.kp_factor, kp_f)),
                           kd_factor=tuple(kd_f if own.kd_factor is None else np.multiply(own.kd_factor, kd_f)))
        self.actuators = ActuatorInterface(actuator, dt)
        self._start_quat = p["init_quat"][0].copy()
        drawn = {"payload_kg": float(p["payload_kg"][0]), "com_offset_m": p["com_offset_m"][0].tolist(),
                 "friction": float(p["friction"][0]), "damping_ratio": float(p["damping_ratio"][0]),
                 "armature_add": float(p["armature_add"][0]), "motor_strength": strength,
                 "kp_factor": kp_f.tolist(), "kd_factor": kd_f.tolist(), "delay_s": delay_s,
                 "init_euler_rad": p["init_euler"][0].tolist()}
        if "joint_friction_nm" in p:
            drawn["joint_friction_nm"] = float(p["joint_friction_nm"][0])
        sc = self.sensor_config
        self.plant_draw = {
            "kind": cfg.randomization, "scale": cfg.randomization_scale, "seed": int(seed), "drawn": drawn,
            "plant": plant_values(self.model, self._base_body, self._leg_dofs),
            "actuator": {"motor_strength": actuator.motor_strength, "delay_s": actuator.delay_s,
                         "kp_factor": list(actuator.kp_factor), "kd_factor": list(actuator.kd_factor)},
            "start_quat": self._start_quat.tolist(),
            "sensor_noise": {k: getattr(sc, k) for k in ("joint_pos_noise", "joint_vel_noise", "gyro_noise",
                                                           "euler_noise")}}

    def _ground_base_height(self) -> float:
        if self.floor.flat:
            return ground_base_height(self.model, self.data, self._foot_geoms)
        return self.floor.base_height(self.model, self.data, self._foot_geoms)

    def above_floor(self, pos: np.ndarray) -> np.ndarray:
        """``pos`` with its z measured from the floor under it (for the fall rule); on a flat floor
        ``pos`` itself."""
        if self.floor.flat:
            return pos
        out = np.array(pos, dtype=float)
        out[2] = self.floor.height_above(pos)
        return out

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

    def step(self, command: ActuatorCommand, contacts: bool = True) -> GroundTruth:
        """Advance one 1 kHz physics step under ``command``; returns (and keeps) the new ground truth.

        ``contacts=False`` skips the contact read-out (its fields are None in that truth): for a loop
        that reads the contacts only on some steps (the runner's fall rule checks every 10 ms)."""
        d = self.data
        self.actuators.submit(command)
        tau = self.actuators.torques(d.qpos[self._q_sl], d.qvel[self._v_sl])
        d.ctrl[self._act] = tau
        if self.pushes:
            self._force6[:3] = self.push_force(float(d.time))
            d.xfrc_applied[self._base_body] = self._force6
            self._pushing = True
        elif self._pushing:
            # zeroed once when the pushes end (or after a reset), not rewritten every step
            self._force6[:3] = 0.0
            d.xfrc_applied[self._base_body] = self._force6
            self._pushing = False
        mujoco.mj_step(self.model, d)
        self.truth = self.ground_truth(contacts)
        return self.truth

    def sense(self) -> SensorReadout:
        """What BRUCE's sensors read now (noise, bias and latency of :mod:`eco_mpc.sensors`); call once
        per physics step, after :meth:`step` (the sensor model keeps its own latency and
        differentiation state)."""
        sd = self.data.sensordata
        return self.sensors.read(self.truth, sd[self._gyro:self._gyro + 3], sd[self._acc:self._acc + 3],
                                 sd[self._quat:self._quat + 4])

    def ground_truth(self, contacts: bool = True) -> GroundTruth:
        """The exact state now; ``contacts=False`` leaves contact, contact_force and
        non_foot_contact None (no contact read-out)."""
        d, m = self.data, self.model
        if contacts:
            contact, forces, non_foot, _ = read_contacts(m, d, self._floor, self._foot_slot)
        else:
            contact = forces = non_foot = None
        base_q = d.qpos[0:7].copy()
        base_v = d.qvel[0:6].copy()
        return GroundTruth(
            t=float(d.time), q=d.qpos[self._q_sl].copy(), qdot=d.qvel[self._v_sl].copy(),
            base_pos=base_q[0:3], base_quat=base_q[3:7], base_lin_vel=base_v[0:3], base_ang_vel=base_v[3:6],
            contact=contact, contact_force=forces, tau=self.actuators.last_tau.copy(),
            non_foot_contact=non_foot,
        )


def table_ii_sensors(config: SimConfig) -> SensorConfig:
    """The sensor model of a run: ``config.sensors``, and under Table II its extra noises that are 0
    set to Table II's observation noise levels (the training actor's: 0.03 rad, 0.6 rad/s,
    0.06 rad/s, 0.018 rad, the full level at every scale, as in the distillation)."""
    s = config.sensors
    if not config.table_ii:
        return s
    r = RandomizationConfig()
    return replace(s, joint_pos_noise=s.joint_pos_noise or r.obs_noise_q, joint_vel_noise=s.joint_vel_noise or
                   r.obs_noise_qdot, gyro_noise=s.gyro_noise or r.obs_noise_gyro,
                   euler_noise=s.euler_noise or r.obs_noise_euler)


def _as_slice(index: np.ndarray):
    """``index`` as a slice when it is a contiguous ascending run (a view instead of a gather),
    else the index array itself."""
    lo = int(index[0])
    if np.array_equal(index, np.arange(lo, lo + len(index))):
        return slice(lo, lo + len(index))
    return index
