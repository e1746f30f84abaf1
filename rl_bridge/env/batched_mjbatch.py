"""CPU back end on ``mujoco.batch``: N plants stepped by MuJoCo's C thread pool, one call per 1 ms.

:class:`MujocoBatchBackend` keeps the bench's explicit PD law. Each physics step it reads every env's
joints from the batch's live state rows, evaluates :func:`eco_mpc.actuator.actuator_torques` once
for all envs (numpy, as :class:`~rl_bridge.env.batched_mujoco.MujocoCpuBackend` does per chunk),
writes the controls, and calls ``Batch.step()``, which steps every simulation on ``num_threads``
threads with the GIL released. The per-env Python of the other back end (a ``ctrl`` write and an
``mj_step`` call per env per physics step, and a contact loop per env per read-out) is gone.

The read-out needs MuJoCo's contacts, which a batch does not expose per simulation. The back end
therefore steps the bench's MJCF with read-out-only **contact sensors** added (:func:`readout_model`):
per toe/heel sphere the number of its floor contacts and their net force, the number of robot-floor
contacts, and the number of contacts between the two legs. Sensors do not act on the dynamics, so
the trajectories are the bench's bit for bit, and the sensor's net force is the sum that
:func:`eco_mpc.contacts.read_contacts` forms with ``mj_contactForce`` (the equivalence tests compare
both to the bench and to the other back end).

Per-env plant parameters are per-simulation model fields (``Batch.expand``), written like the other
back end's per-env model copies (no ``mj_setConst``), so randomized trajectories agree with it too.

``integration_dt=0.002`` (an option, not the bench's physics) integrates with 2 ms steps, five per
10 ms policy step: the PD is evaluated every 2 ms, a new target takes effect at the first 2 ms step
at or after its delay, a base force pulse keeps its impulse, and the energy sums |tau qdot| 2 ms.
Its difference from 1 kHz on the bench is measured by ``benchmarks/train_profile.py --coarse-check``.
"""

from __future__ import annotations

import math
from time import perf_counter as _now

import mujoco
import mujoco.batch
import numpy as np

from eco_mpc.actuator import ActuatorConfig, actuator_torques
from models import bruce_data as bd
from models.joint_order import mujoco_addresses
from models.loaders import MJCF_PATH, ground_base_height
from rl_bridge.env.backend import BatchState, PhysicsBackend
from rl_bridge.env.batched_mujoco import nominal_plant_params

N_LEG = bd.N_LEG
N_JOINTS = bd.N_JOINTS
INTEGRATION_DTS = (0.001, 0.002)
#: the contact sensors of the read-out model: (toe/heel geom) -> floor (found + net force), robot ->
#: floor (found), left leg <-> right leg (found)
_FOOT_SENSOR = '<contact name="readout_{g}" geom1="{g}" geom2="floor" data="found force" reduce="netforce"/>'
_ROBOT_SENSOR = '<contact name="readout_robot_floor" subtree1="base_link" geom2="floor" data="found"/>'
_LEGS_SENSOR = ('<contact name="readout_leg_leg" subtree1="hip_yaw_link_l" subtree2="hip_yaw_link_r" '
                'data="found"/>')


def readout_model(model_path=None, integration_dt: float = 0.001) -> mujoco.MjModel:
    """The bench's MJCF with the read-out contact sensors appended to its ``<sensor>`` block (the
    model's own sensors keep their addresses; the sensors change no dynamics)."""
    path = MJCF_PATH if model_path is None else model_path
    with open(path) as f:
        xml = f.read()
    if xml.count("</sensor>") != 1:
        raise ValueError(f"{path}: the read-out model needs exactly one <sensor> block")
    sensors = "".join(_FOOT_SENSOR.format(g=g) for g in bd.CONTACT_POINTS) + _ROBOT_SENSOR + _LEGS_SENSOR
    m = mujoco.MjModel.from_xml_string(xml.replace("</sensor>", sensors + "</sensor>"))
    m.opt.timestep = float(integration_dt)
    return m


class MujocoBatchBackend(PhysicsBackend):
    """N BRUCE plants in one ``mujoco.batch.Batch`` (see the module docstring).

    Args: as :class:`~rl_bridge.env.batched_mujoco.MujocoCpuBackend` (``per_env_models`` gives the
    randomized fields per-simulation values), plus ``integration_dt`` (0.001: the bench; 0.002: the
    coarse option).
    """

    def __init__(self, num_envs: int, clamp_nm: float = bd.ECO_TORQUE_CLAMP, per_env_models: bool = True,
                 model_path: str | None = None, decimation: int = 10, num_threads: int = 1,
                 integration_dt: float = 0.001):
        self.num_envs = n = int(num_envs)
        if not 1 <= int(num_threads) <= 256:
            raise ValueError(f"num_threads must be an integer in [1, 256], got {num_threads!r}")
        if not any(abs(integration_dt - v) < 1e-12 for v in INTEGRATION_DTS):
            raise ValueError(f"integration_dt={integration_dt}: one of {INTEGRATION_DTS} s")
        self.num_threads = min(int(num_threads), n)
        self.decimation = int(decimation)
        #: the env's time unit (delays, push durations) stays the bench's 1 ms step
        self.physics_dt = 0.001
        self.integration_dt = float(integration_dt)
        self.ratio = int(round(self.integration_dt / self.physics_dt))
        if self.decimation % self.ratio:
            raise ValueError(f"decimation {decimation} is not a multiple of {self.ratio} integration steps")
        self.substeps = self.decimation // self.ratio
        self.clamp_nm = float(clamp_nm)
        self.actuator_config = ActuatorConfig(limit="clamp", clamp_nm=self.clamp_nm)
        self.base_model = m = readout_model(model_path, self.integration_dt)
        self.batch = mujoco.batch.Batch(m, n, self.num_threads)
        b = self.batch
        # bind every field before the first call (a derived field bound later reads zero until a call)
        self._qpos, self._qvel, self._ctrl = b.bind("qpos"), b.bind("qvel"), b.bind("ctrl")
        self._xfrc = b.bind("xfrc_applied")
        self._sens, self._gxpos = b.bind("sensordata"), b.bind("geom_xpos")
        self.qadr, self.vadr, act = mujoco_addresses(m)
        self.ctrl_from_joint = np.argsort(act)
        self.base_body = m.body("base_link").id
        self.point_geoms = np.array([m.geom(g).id for g in bd.CONTACT_POINTS])
        self.gyro_adr = m.sensor("imu_gyro").adr[0]
        self.quat_adr = m.sensor("imu_quat").adr[0]
        feet = [m.sensor(f"readout_{g}").adr[0] for g in bd.CONTACT_POINTS]
        if np.any(np.diff(feet) != 4):
            raise RuntimeError("the read-out sensors are not laid out as expected")
        self._feet_adr = feet[0]
        self._robot_adr = m.sensor("readout_robot_floor").adr[0]
        self._legs_adr = m.sensor("readout_leg_leg").adr[0]
        self.leg_dofs = self.vadr[:N_LEG]
        self._scratch = mujoco.MjData(m)
        self._tau = np.zeros((n, N_JOINTS))
        self._nominal = nominal_plant_params(m, self.base_body, self.leg_dofs)
        self._fields = ({name: b.expand(name) for name in ("body_mass", "body_ipos", "geom_friction", "geom_solref",
                                                           "dof_frictionloss", "dof_armature")}
                        if per_env_models else None)
        #: seconds spent in Batch.step and in the rest of step() (PD, controls), when a dict
        self.profile: dict | None = None

    def close(self) -> None:
        self.batch = None

    # --- parameters ----------------------------------------------------------------------------
    def apply_params(self, env_ids: np.ndarray, params: dict) -> None:
        """As :meth:`MujocoCpuBackend.apply_params` (same keys, values replace the nominal ones)."""
        if self._fields is None:
            raise RuntimeError("apply_params needs per_env_models=True (per-simulation model fields)")
        ids = np.asarray(env_ids, dtype=int)
        f, nom, k = self._fields, self._nominal, len(ids)

        def value(key, default, shape=()):
            return np.asarray(params[key], dtype=float).reshape(k, *shape) if key in params else default

        base = self.base_body
        f["body_mass"][ids, base] = nom["body_mass"] + value("payload_kg", 0.0)
        f["body_ipos"][ids, base] = nom["body_ipos"] + value("com_offset_m", 0.0, (3,))
        f["geom_friction"][ids, :, 0] = value("friction", nom["geom_friction"], (1,))
        f["geom_solref"][ids, :, 1] = value("damping_ratio", nom["geom_solref"], (1,))
        legs = self.leg_dofs
        f["dof_frictionloss"][ids[:, None], legs] = value("joint_friction_nm", nom["dof_frictionloss"], (1,))
        f["dof_armature"][ids[:, None], legs] = nom["dof_armature"] + value("armature_add", 0.0, (1,))

    # --- reset ---------------------------------------------------------------------------------
    def reset_envs(self, env_ids, joint_pos, base_quat) -> np.ndarray:
        ids = np.asarray(env_ids, dtype=int)
        if ids.size == 0:
            return np.zeros(0)
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        d, heights = self._scratch, np.zeros(len(ids))
        for k in range(len(ids)):
            # the geometry (and so the height rule) does not depend on the randomized fields
            d.qpos[:] = self.base_model.qpos0
            d.qpos[3:7] = base_quat[k]
            d.qpos[self.qadr] = joint_pos[k]
            heights[k] = ground_base_height(self.base_model, d, self.point_geoms)
            d.qpos[2] = heights[k]
            self._qpos[ids[k]] = d.qpos
        self.batch.forward(ids)
        self._tau[ids] = 0.0
        return heights

    def add_base_velocity(self, env_ids, dv_world, dw_body) -> None:
        ids = np.asarray(env_ids, dtype=int)
        self._qvel[ids, 0:3] += dv_world
        self._qvel[ids, 3:6] += dw_body

    # --- stepping ------------------------------------------------------------------------------
    def step(self, target_prev, target, delay_steps, kp, kd, strength, push_force, push_steps: int = 1) -> np.ndarray:
        n, r = self.num_envs, self.ratio
        target_prev, target = np.asarray(target_prev, dtype=float), np.asarray(target, dtype=float)
        delay = np.asarray(delay_steps)[:, None]
        kp, kd = np.asarray(kp, dtype=float), np.asarray(kd, dtype=float)
        strength = np.asarray(strength, dtype=float)[:, None]
        push_force = np.asarray(push_force, dtype=float)
        pushed = np.flatnonzero(np.any(push_force != 0.0, axis=1))
        # a pulse of push_steps ms lasts ceil(push_steps / r) integration steps with the same impulse
        push_n = max(1, math.ceil(int(push_steps) / r))
        push_scale = int(push_steps) / (push_n * r)
        qa, va, law, dt = self.qadr, self.vadr, self.actuator_config, self.integration_dt
        energy, tau = np.zeros(n), self._tau
        prof = self.profile
        t_phys = 0.0
        t0 = _now() if prof is not None else 0.0
        for s in range(self.substeps):
            q, qdot = self._qpos[:, qa], self._qvel[:, va]
            tgt = np.where(s * r < delay, target_prev, target)
            actuator_torques(law, q, qdot, q_des=tgt, kp=kp, kd=kd, strength=strength, out=tau)
            energy += np.abs(tau[:, :N_LEG] * qdot[:, :N_LEG]).sum(1) * dt
            self._ctrl[:] = tau[:, self.ctrl_from_joint]
            if pushed.size:
                if s == 0:
                    self._xfrc[pushed, self.base_body, :3] = push_force[pushed] * push_scale
                elif s == push_n:
                    self._xfrc[pushed, self.base_body, :3] = 0.0
            if prof is not None:
                t1 = _now()
                self.batch.step()
                t_phys += _now() - t1
            else:
                self.batch.step()
        if pushed.size:
            self._xfrc[pushed, self.base_body, :3] = 0.0
        if prof is not None:
            prof["physics_s"] = prof.get("physics_s", 0.0) + t_phys
            prof["pd_s"] = prof.get("pd_s", 0.0) + (_now() - t0 - t_phys)
        return energy

    def read(self) -> BatchState:
        n = self.num_envs
        qpos, qvel, sens = self._qpos, self._qvel, self._sens
        feet = sens[:, self._feet_adr:self._feet_adr + 16].reshape(n, 4, 4)
        found = feet[:, :, 0]
        ga, qa = self.gyro_adr, self.quat_adr
        return BatchState(
            q=qpos[:, self.qadr], qdot=qvel[:, self.vadr], base_pos=qpos[:, 0:3].copy(),
            base_quat=qpos[:, 3:7].copy(), base_lin_vel=qvel[:, 0:3].copy(), base_ang_vel=qvel[:, 3:6].copy(),
            imu_gyro=sens[:, ga:ga + 3].copy(), imu_quat=sens[:, qa:qa + 4].copy(),
            point_pos=self._gxpos[:, self.point_geoms].copy(), contact=found > 0,
            # the sensor's net force has the opposite sign of the floor's force on the point
            contact_force=-feet[:, :, 1:], non_foot_contact=sens[:, self._robot_adr] > found.sum(1),
            self_collisions=sens[:, self._legs_adr].astype(int), tau=self._tau.copy())
