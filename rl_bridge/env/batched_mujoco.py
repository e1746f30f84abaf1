"""CPU back end: N MjData (one MjModel per env when randomized) stepped at 1 kHz with a numpy PD.

Per physics step the PD of a chunk of envs is ONE vectorised numpy evaluation of the bench's actuator
law (:func:`eco_mpc.actuator.actuator_torques`, the very function the bench calls), and the only
per-env Python is writing ``ctrl`` and calling ``mj_step``. With ``num_threads > 1`` each thread runs
its chunk's ten physics steps (``mj_step`` releases the GIL), synchronising once per policy step.
Joint positions and velocities are gathered with one ``np.stack`` over views of each MjData's
buffers. The contact read-out is the bench's function too (:func:`eco_mpc.contacts.read_contacts`).
Because the integrator (implicitfast), the torque law and the order of floating-point operations are
the bench's, a single env without randomization reproduces :class:`eco_mpc.simulator.Simulator` under
:class:`eco_mpc.controllers.policy.PolicyController` step for step (the equivalence test checks it to
1e-9).

MuJoCo position actuators (``nstep`` inside MuJoCo, or ``mujoco.rollout`` across threads) would be
faster but not equivalent: implicitfast integrates an actuator's velocity term implicitly, while the
bench applies Kd explicitly through motor torques.
"""

from __future__ import annotations

import copy
import time

import mujoco
import numpy as np

from eco_mpc.actuator import ActuatorConfig, actuator_torques
from eco_mpc.contacts import contact_slots, read_contacts
# the plant law of Table II is the bench's, written once (re-exported for the other back ends)
from eco_mpc.randomization import apply_plant_params, nominal_plant_params  # noqa: F401
from models import bruce_data as bd
from models.joint_order import mujoco_addresses
from models.loaders import ground_base_height, load_mujoco
from rl_bridge.env.backend import BatchState, PhysicsBackend

N_LEG = bd.N_LEG
N_JOINTS = bd.N_JOINTS


class MujocoCpuBackend(PhysicsBackend):
    """N BRUCE plants on the CPU.

    Args:
        num_envs: batch size.
        clamp_nm: leg torque clamp (ECO: 8.5 N m).
        per_env_models: give every env its own MjModel copy (needed for physical randomization).
        model_path: MJCF (default: the bench's ``models/assets/bruce.xml``).
    """

    def __init__(self, num_envs: int, clamp_nm: float = bd.ECO_TORQUE_CLAMP, per_env_models: bool = True,
                 model_path: str | None = None, decimation: int = 10, num_threads: int = 1):
        self.num_envs = int(num_envs)
        if not 1 <= int(num_threads) <= 256:
            raise ValueError(f"num_threads must be an integer in [1, 256], got {num_threads!r}")
        self.num_threads = min(int(num_threads), self.num_envs)
        self.decimation = int(decimation)
        self.clamp_nm = float(clamp_nm)
        # the bench's actuator settings with the training clamp: PD, clamp and arm hold
        self.actuator_config = ActuatorConfig(limit="clamp", clamp_nm=self.clamp_nm)
        self.base_model = load_mujoco(model_path)
        self.physics_dt = float(self.base_model.opt.timestep)
        m = self.base_model
        self.models = ([copy.copy(m) for _ in range(self.num_envs)] if per_env_models
                       else [m] * self.num_envs)
        self.datas = [mujoco.MjData(mi) for mi in self.models]
        self.qadr, self.vadr, act = mujoco_addresses(m)
        # ctrl[act[j]] = tau[j]  <=>  ctrl = tau[ctrl_from_joint]
        self.ctrl_from_joint = np.argsort(act)
        self.base_body = m.body("base_link").id
        self.floor, self.foot_slot = contact_slots(m)
        self.point_geoms = np.array(list(self.foot_slot))
        self.gyro_adr = m.sensor("imu_gyro").adr[0]
        self.quat_adr = m.sensor("imu_quat").adr[0]
        self.leg_dofs = self.vadr[:N_LEG]
        self._nominal = nominal_plant_params(m, self.base_body, self.leg_dofs)
        self._qpos = [d.qpos for d in self.datas]
        self._qvel = [d.qvel for d in self.datas]
        self._tau = np.zeros((self.num_envs, N_JOINTS))
        # mj_step releases the GIL, so a thread per chunk of envs runs that chunk's whole policy step
        # (PD and physics) in parallel with the others; each env's trajectory is independent of the
        # chunking
        self._pool = None
        self._chunks = [slice(0, self.num_envs)]
        if self.num_threads > 1:
            from concurrent.futures import ThreadPoolExecutor

            bounds = np.linspace(0, self.num_envs, self.num_threads + 1).astype(int)
            self._chunks = [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:])]
            self._pool = ThreadPoolExecutor(self.num_threads)
        #: seconds spent in the mj_step loops (mean over threads) and in the rest of step(), when a dict
        self.profile: dict | None = None

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None

    # --- parameters ----------------------------------------------------------------------------
    def apply_params(self, env_ids: np.ndarray, params: dict) -> None:
        """Per-env parameters, each an array over ``env_ids``; missing keys keep the nominal value.

        Keys: ``payload_kg`` (k,), ``com_offset_m`` (k, 3), ``friction`` (k,), ``damping_ratio`` (k,),
        ``joint_friction_nm`` (k,) or absent, ``armature_add`` (k,). Values replace, they do not
        accumulate: each is applied to the nominal model.
        """
        for k, i in enumerate(np.asarray(env_ids, dtype=int)):
            if self.models[i] is self.base_model:
                raise RuntimeError("apply_params needs per_env_models=True (each env its own MjModel)")
            apply_plant_params(self.models[i], self.base_body, self.leg_dofs, self._nominal, params, k)

    # --- reset ---------------------------------------------------------------------------------
    def reset_envs(self, env_ids, joint_pos, base_quat) -> np.ndarray:
        env_ids = np.asarray(env_ids, dtype=int)
        heights = np.zeros(len(env_ids))
        for k, i in enumerate(env_ids):
            m, d = self.models[i], self.datas[i]
            mujoco.mj_resetData(m, d)
            d.qpos[3:7] = base_quat[k]
            d.qpos[self.qadr] = joint_pos[k]
            heights[k] = ground_base_height(m, d, self.point_geoms)
            d.qpos[2] = heights[k]
            mujoco.mj_forward(m, d)
            self._tau[i] = 0.0
        return heights

    def add_base_velocity(self, env_ids, dv_world, dw_body) -> None:
        for k, i in enumerate(np.asarray(env_ids, dtype=int)):
            self.datas[i].qvel[0:3] += dv_world[k]
            self.datas[i].qvel[3:6] += dw_body[k]

    # --- stepping ------------------------------------------------------------------------------
    def step(self, target_prev, target, delay_steps, kp, kd, strength, push_force, push_steps: int = 1) -> np.ndarray:
        n = self.num_envs
        energy = np.zeros(n)
        args = (np.asarray(target_prev, dtype=float), np.asarray(target, dtype=float),
                np.asarray(delay_steps)[:, None], np.asarray(kp, dtype=float), np.asarray(kd, dtype=float),
                np.asarray(strength, dtype=float)[:, None], np.asarray(push_force, dtype=float), int(push_steps))
        start = time.perf_counter()
        if self._pool is None:
            energy[:], physics_s = self._policy_step_chunk(self._chunks[0], *args)
        else:
            futures = [(c, self._pool.submit(self._policy_step_chunk, c, *args)) for c in self._chunks]
            physics_s = 0.0
            for c, f in futures:
                energy[c], t = f.result()
                physics_s += t / len(futures)
        if self.profile is not None:
            self.profile["physics_s"] = self.profile.get("physics_s", 0.0) + physics_s
            self.profile["pd_s"] = self.profile.get("pd_s", 0.0) + time.perf_counter() - start - physics_s
        return energy

    def _policy_step_chunk(self, chunk: slice, target_prev, target, delay_steps, kp, kd, strength, push_force,
                           push_steps) -> tuple[np.ndarray, float]:
        """All physics steps of one policy step for the envs in ``chunk`` (a thread's share); returns
        the energy and the seconds spent in the ``mj_step`` loops."""
        models, datas = self.models[chunk], self.datas[chunk]
        qpos_views, qvel_views = self._qpos[chunk], self._qvel[chunk]
        target_prev, target, delay_steps = target_prev[chunk], target[chunk], delay_steps[chunk]
        kp, kd, strength, push_force = kp[chunk], kd[chunk], strength[chunk], push_force[chunk]
        qa, va, law = self.qadr, self.vadr, self.actuator_config
        k = len(datas)
        energy = np.zeros(k)
        pushed = np.flatnonzero(np.any(push_force != 0.0, axis=1))
        tau = np.empty((k, N_JOINTS))
        physics_s = 0.0
        for s in range(self.decimation):
            qpos = np.stack(qpos_views)
            qvel = np.stack(qvel_views)
            q, qdot = qpos[:, qa], qvel[:, va]
            tgt = np.where(s < delay_steps, target_prev, target)
            actuator_torques(law, q, qdot, q_des=tgt, kp=kp, kd=kd, strength=strength, out=tau)
            energy += np.abs(tau[:, :N_LEG] * qdot[:, :N_LEG]).sum(1) * self.physics_dt
            ctrl = tau[:, self.ctrl_from_joint]
            if s == 0:
                for i in pushed:
                    datas[i].xfrc_applied[self.base_body, :3] = push_force[i]
            elif s == push_steps:
                for i in pushed:
                    datas[i].xfrc_applied[self.base_body, :3] = 0.0
            t0 = time.perf_counter()
            for m, d, c in zip(models, datas, ctrl):
                d.ctrl[:] = c
                mujoco.mj_step(m, d)
            physics_s += time.perf_counter() - t0
        for i in pushed:
            datas[i].xfrc_applied[self.base_body, :3] = 0.0
        self._tau[chunk] = tau
        return energy, physics_s

    def read(self) -> BatchState:
        n = self.num_envs
        qpos = np.stack(self._qpos)
        qvel = np.stack(self._qvel)
        sens = np.stack([d.sensordata for d in self.datas])
        gxpos = np.stack([d.geom_xpos for d in self.datas])
        contact = np.zeros((n, 4), dtype=bool)
        force = np.zeros((n, 4, 3))
        non_foot = np.zeros(n, dtype=bool)
        selfc = np.zeros(n, dtype=int)
        floor, slots = self.floor, self.foot_slot
        for i, (m, d) in enumerate(zip(self.models, self.datas)):
            if d.ncon:
                _, _, non_foot[i], selfc[i] = read_contacts(m, d, floor, slots, contact[i], force[i])
        ga, qa = self.gyro_adr, self.quat_adr
        return BatchState(
            q=qpos[:, self.qadr], qdot=qvel[:, self.vadr], base_pos=qpos[:, 0:3], base_quat=qpos[:, 3:7],
            base_lin_vel=qvel[:, 0:3], base_ang_vel=qvel[:, 3:6], imu_gyro=sens[:, ga:ga + 3],
            imu_quat=sens[:, qa:qa + 4], point_pos=gxpos[:, self.point_geoms], contact=contact,
            contact_force=force, non_foot_contact=non_foot, self_collisions=selfc, tau=self._tau.copy())
