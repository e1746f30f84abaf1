"""GPU back end: all N plants in one MuJoCo Warp ``Data`` (``nworld = N``), PD and read-out as Warp kernels.

Per policy step the host uploads the held targets and gains once; then, on the device, ``decimation``
times: one kernel evaluates the bench's actuator law for every world (the GPU copy of
:func:`eco_mpc.actuator.actuator_torques` for the training command, in that function's order of
operations, with the gains and limits of the back end's ``actuator_config``; a test checks the
kernel against the function) into ``ctrl`` and accumulates the leg energy
``sum_j |tau_j qdot_j| dt``, and ``mujoco_warp.step`` advances every world by 1 ms. Two kernels then
bin the contacts of the last physics step into the toe/heel slots and copy the sensors, so the
read-out has the CPU back end's semantics (contacts, sensors and geom positions from the start of the
last physics step). On CUDA the whole policy step can be recorded once as a CUDA graph and replayed
(``cuda_graph=True``).

Differences from :class:`rl_bridge.env.batched_mujoco.MujocoCpuBackend`, by construction:

- MuJoCo Warp computes in float32 (the CPU back end and the bench in float64), so trajectories agree
  to float32 round-off grown by the dynamics, not bit for bit (the test bounds the gap over a replay);
- contacts and constraint rows are preallocated: ``contacts_per_env`` and ``constraints_per_env`` per
  world (a fallen robot has more); worlds that overflowed are counted in ``overflow_steps`` (and MuJoCo
  Warp prints which limit to raise);
- a reset re-evaluates every world with one ``forward`` (MuJoCo Warp has no per-world forward), about
  a tenth of a policy step's physics, once per step in which any env resets.

Physical randomization uses MuJoCo Warp's batched model fields (one row per world for body mass and
CoM, friction, contact damping ratio, joint friction loss and armature), set like the CPU back end's
per-env MjModel copies: values replace the nominal ones and derived constants are not recomputed.

The kernels also run on Warp's CPU device (``device='cpu'``), which is how the tests check this back
end on a machine without a GPU; that is for checking, not for speed.
"""

from __future__ import annotations

import mujoco
import numpy as np

from eco_mpc.actuator import ActuatorConfig
from eco_mpc.contacts import contact_slots
from models import bruce_data as bd
from models.joint_order import mujoco_addresses
from models.loaders import ground_base_height, load_mujoco
from rl_bridge.env.backend import BatchState, PhysicsBackend

try:  # the [gpu] extra
    import mujoco_warp as mjw
    import warp as wp

    wp.config.quiet = True  # no per-module compile/load lines on stdout
except ImportError:  # pragma: no cover - exercised only without the extra
    mjw = wp = None

N_LEG = bd.N_LEG
N_JOINTS = bd.N_JOINTS
N_POINTS = len(bd.CONTACT_POINTS)
# Model fields that get one row per world when the plant is randomized (see apply_params)
BATCHED_FIELDS = ("body_mass", "body_ipos", "geom_friction", "geom_solref", "dof_frictionloss", "dof_armature")


def warp_available() -> bool:
    return mjw is not None


def resolve_device(device: str) -> str:
    """``'auto'`` -> ``'cuda:0'`` when Warp sees a CUDA device, else ``'cpu'``; names are checked."""
    if not warp_available():
        raise ImportError("the mujoco_warp back end needs MuJoCo Warp: pip install 'eco-mpc[gpu]'")
    wp.init()
    if device == "auto":
        return "cuda:0" if wp.is_cuda_available() else "cpu"
    names = [str(d) for d in wp.get_devices()]
    alias = "cuda:0" if device == "cuda" else device
    if alias not in names:
        raise ValueError(f"Warp device {device!r} is not available here; devices: {names}")
    return alias


if wp is not None:
    _N_LEG, _N_JOINTS, _N_POINTS = wp.constant(N_LEG), wp.constant(N_JOINTS), wp.constant(N_POINTS)

    @wp.kernel
    def _pd_substep(qpos: wp.array2d(dtype=float), qvel: wp.array2d(dtype=float), qadr: wp.array(dtype=int),
                    vadr: wp.array(dtype=int), act: wp.array(dtype=int), target_prev: wp.array2d(dtype=float),
                    target: wp.array2d(dtype=float), delay: wp.array(dtype=int), kp: wp.array2d(dtype=float),
                    kd: wp.array2d(dtype=float), strength: wp.array(dtype=float), arm_pose: wp.array(dtype=float),
                    arm_kp: float, arm_kd: float, clamp: float, arm_limit: float, substep: int, dt: float,
                    ctrl: wp.array2d(dtype=float), tau: wp.array2d(dtype=float), energy: wp.array(dtype=float)):
        w = wp.tid()
        e = float(0.0)
        for j in range(_N_JOINTS):
            q = qpos[w, qadr[j]]
            qd = qvel[w, vadr[j]]
            t = float(0.0)
            if j < _N_LEG:
                tgt = target[w, j]
                if substep < delay[w]:
                    tgt = target_prev[w, j]
                # the bench's order: kp (q_des - q), plus kd (0 - qdot), times strength, clip
                t = kp[w, j] * (tgt - q)
                t = t + kd[w, j] * (0.0 - qd)
                t = wp.clamp(t * strength[w], -clamp, clamp)
                e = e + wp.abs(t * qd) * dt
            else:
                t = wp.clamp(arm_kp * (arm_pose[j - _N_LEG] - q) - arm_kd * qd, -arm_limit, arm_limit)
            ctrl[w, act[j]] = t
            tau[w, j] = t
        energy[w] = energy[w] + e

    @wp.kernel
    def _set_base_force(force: wp.array2d(dtype=float), on: int, body: int,
                        xfrc: wp.array2d(dtype=wp.spatial_vector)):
        w = wp.tid()
        s = float(on)
        # MuJoCo's xfrc_applied layout: force (3) then torque (3)
        xfrc[w, body] = wp.spatial_vector(s * force[w, 0], s * force[w, 1], s * force[w, 2], 0.0, 0.0, 0.0)

    @wp.kernel
    def _zero_energy(energy: wp.array(dtype=float)):
        energy[wp.tid()] = 0.0

    @wp.kernel
    def _readout_worlds(mask: wp.array(dtype=int), sensordata: wp.array2d(dtype=float),
                        geom_xpos: wp.array2d(dtype=wp.vec3), point_geoms: wp.array(dtype=int), gyro_adr: int,
                        quat_adr: int, gyro: wp.array2d(dtype=float), quat: wp.array2d(dtype=float),
                        point_pos: wp.array2d(dtype=wp.vec3), contact: wp.array2d(dtype=int),
                        contact_force: wp.array2d(dtype=wp.vec3), non_foot: wp.array(dtype=int),
                        self_collisions: wp.array(dtype=int)):
        w = wp.tid()
        if mask[w] == 0:
            return
        for i in range(3):
            gyro[w, i] = sensordata[w, gyro_adr + i]
        for i in range(4):
            quat[w, i] = sensordata[w, quat_adr + i]
        for p in range(_N_POINTS):
            point_pos[w, p] = geom_xpos[w, point_geoms[p]]
            contact[w, p] = 0
            contact_force[w, p] = wp.vec3(0.0, 0.0, 0.0)
        non_foot[w] = 0
        self_collisions[w] = 0

    @wp.kernel
    def _readout_contacts(mask: wp.array(dtype=int), nacon: wp.array(dtype=int), worldid: wp.array(dtype=int),
                          geom: wp.array(dtype=wp.vec2i), ctype: wp.array(dtype=int),
                          force6: wp.array(dtype=wp.spatial_vector), floor: int, geom_slot: wp.array(dtype=int),
                          contact: wp.array2d(dtype=int), contact_force: wp.array2d(dtype=wp.vec3),
                          non_foot: wp.array(dtype=int), self_collisions: wp.array(dtype=int)):
        i = wp.tid()
        if i >= nacon[0]:
            return
        if (ctype[i] & 1) == 0:  # not a constraint contact (collision sensors)
            return
        w = worldid[i]
        if mask[w] == 0:
            return
        g1 = geom[i][0]
        g2 = geom[i][1]
        if g1 != floor and g2 != floor:
            wp.atomic_add(self_collisions, w, 1)
            return
        other = g1
        if g1 == floor:
            other = g2
        slot = geom_slot[other]
        if slot < 0:
            non_foot[w] = 1
            return
        # force6 is in the world frame and acts on geom[1] (normal from geom[0] to geom[1])
        f = wp.spatial_top(force6[i])
        if other == g1:
            f = -f
        wp.atomic_add(contact_force, w, slot, f)
        contact[w, slot] = 1

    @wp.kernel
    def _scatter_reset(ids: wp.array(dtype=int), qpos_new: wp.array2d(dtype=float), nq: int,
                       qpos: wp.array2d(dtype=float), tau: wp.array2d(dtype=float)):
        k = wp.tid()
        w = ids[k]
        for i in range(nq):
            qpos[w, i] = qpos_new[k, i]
        for j in range(_N_JOINTS):
            tau[w, j] = 0.0

    @wp.kernel
    def _add_base_velocity(ids: wp.array(dtype=int), dv: wp.array2d(dtype=float), qvel: wp.array2d(dtype=float)):
        k = wp.tid()
        w = ids[k]
        for i in range(6):
            qvel[w, i] = qvel[w, i] + dv[k, i]


class MujocoWarpBackend(PhysicsBackend):
    """N BRUCE plants in MuJoCo Warp (see the module docstring).

    Args:
        num_envs: batch size (worlds).
        clamp_nm: leg torque clamp (ECO: 8.5 N m).
        per_env_models: one row per world of the randomized model fields (needed by ``apply_params``).
        model_path: MJCF (default: the bench's ``models/assets/bruce.xml``).
        device: Warp device: ``'cuda:0'``, ``'cpu'`` or ``'auto'``.
        contacts_per_env, constraints_per_env: preallocated contacts and constraint rows per world.
        cuda_graph: record the policy step as a CUDA graph and replay it (CUDA devices only; off by
            default: that path has not yet run on a GPU here, the plain launches have, on Warp's CPU device).
    """

    def __init__(self, num_envs: int, clamp_nm: float = bd.ECO_TORQUE_CLAMP, per_env_models: bool = True,
                 model_path: str | None = None, decimation: int = 10, device: str = "auto",
                 contacts_per_env: int = 32, constraints_per_env: int = 128, cuda_graph: bool = False):
        self.device = resolve_device(device)
        for name, v, lo, hi in (("num_envs", num_envs, 1, 1 << 20), ("contacts_per_env", contacts_per_env, 8, 4096),
                                ("constraints_per_env", constraints_per_env, 16, 16384)):
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
                raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {v!r}")
        self.num_envs = n = int(num_envs)
        self.decimation = int(decimation)
        self.clamp_nm = float(clamp_nm)
        # the bench's actuator settings with the training clamp, as the CPU back end: the kernel's
        # gains, pose and limits come from here
        self.actuator_config = ActuatorConfig(limit="clamp", clamp_nm=self.clamp_nm)
        self.per_env_models = bool(per_env_models)
        self.base_model = m = load_mujoco(model_path)
        self.physics_dt = float(m.opt.timestep)
        self._scratch = mujoco.MjData(m)
        self.qadr, self.vadr, act = mujoco_addresses(m)
        self.base_body = m.body("base_link").id
        self.floor, foot_slot = contact_slots(m)
        self.point_geoms = np.array(list(foot_slot))
        geom_slot = -np.ones(m.ngeom, dtype=np.int32)
        geom_slot[self.point_geoms] = list(foot_slot.values())
        self.gyro_adr = int(m.sensor("imu_gyro").adr[0])
        self.quat_adr = int(m.sensor("imu_quat").adr[0])
        self.leg_dofs = self.vadr[:N_LEG]
        self.cuda_graph = bool(cuda_graph) and self.device.startswith("cuda")
        self._graphs: dict[int, object] = {}
        self._graph_warm: set[int] = set()
        self.overflow_steps = 0
        f32, i32 = np.float32, np.int32
        with wp.ScopedDevice(self.device):
            batch = {f: n for f in BATCHED_FIELDS} if self.per_env_models else None
            self.model = mjw.put_model(m, batch_sizes=batch)
            # solver-iteration notices would print every step of a stiff contact; overflows stay loud
            self.model.opt.warn_overflow = int(mjw.OverflowType.NEFC | mjw.OverflowType.NARROWPHASE
                                               | mjw.OverflowType.BROADPHASE)
            self.data = mjw.put_data(m, self._scratch, nworld=n, nconmax=int(contacts_per_env),
                                     njmax=int(constraints_per_env))
            arr = lambda a, dt: wp.array(np.ascontiguousarray(a, dtype=dt))  # noqa: E731
            self._qadr, self._vadr, self._act = arr(self.qadr, i32), arr(self.vadr, i32), arr(act, i32)
            self._point_geoms, self._geom_slot = arr(self.point_geoms, i32), arr(geom_slot, i32)
            self._arm_pose = arr(np.asarray(self.actuator_config.arm_pose), f32)
            zeros = lambda shape, dt=float: wp.zeros(shape, dtype=dt)  # noqa: E731
            self._target_prev, self._target = zeros((n, N_LEG)), zeros((n, N_LEG))
            self._kp, self._kd = zeros((n, N_LEG)), zeros((n, N_LEG))
            self._delay, self._strength = zeros(n, int), zeros(n)
            self._push = zeros((n, 3))
            self._energy, self._tau = zeros(n), zeros((n, N_JOINTS))
            self._gyro, self._quat = zeros((n, 3)), zeros((n, 4))
            self._point_pos = zeros((n, N_POINTS), wp.vec3)
            self._contact = zeros((n, N_POINTS), int)
            self._contact_force = zeros((n, N_POINTS), wp.vec3)
            self._non_foot, self._self_collisions = zeros(n, int), zeros(n, int)
            self._all_worlds = arr(np.ones(n), i32)
            naconmax = self.data.naconmax
            self._contact_ids = arr(np.arange(naconmax), i32)
            self._force6 = zeros(naconmax, wp.spatial_vector)
        # host mirrors of the batched model fields (float32, one row per world)
        self._nominal = {f: getattr(m, f).copy() for f in BATCHED_FIELDS}
        self._host_fields = ({f: np.repeat(self._nominal[f][None].astype(f32), n, axis=0) for f in BATCHED_FIELDS}
                             if self.per_env_models else None)
        self.reset_envs(np.arange(n), np.tile(bd.POSES["eco_default"], (n, 1)), np.tile([1.0, 0, 0, 0], (n, 1)))

    def close(self) -> None:
        self._graphs.clear()

    # --- parameters ----------------------------------------------------------------------------
    def apply_params(self, env_ids: np.ndarray, params: dict) -> None:
        """As :meth:`MujocoCpuBackend.apply_params` (same keys, values replace the nominal ones)."""
        if not self.per_env_models:
            raise RuntimeError("apply_params needs per_env_models=True (one row per world of the model fields)")
        ids = np.asarray(env_ids, dtype=int)
        nom, hf, k = self._nominal, self._host_fields, len(ids)
        b, dofs = self.base_body, self.leg_dofs
        get = lambda key, shape=(): np.asarray(params[key], dtype=float).reshape(k, *shape) if key in params else None  # noqa: E731
        payload, com, fric = get("payload_kg"), get("com_offset_m", (3,)), get("friction")
        zeta, jf, arm = get("damping_ratio"), get("joint_friction_nm"), get("armature_add")
        hf["body_mass"][ids, b] = nom["body_mass"][b] + (payload if payload is not None else 0.0)
        hf["body_ipos"][ids, b] = nom["body_ipos"][b] + (com if com is not None else 0.0)
        hf["geom_friction"][ids, :, 0] = fric[:, None] if fric is not None else nom["geom_friction"][:, 0]
        hf["geom_solref"][ids, :, 1] = zeta[:, None] if zeta is not None else nom["geom_solref"][:, 1]
        hf["dof_frictionloss"][ids[:, None], dofs] = (jf[:, None] if jf is not None else nom["dof_frictionloss"][dofs])
        hf["dof_armature"][ids[:, None], dofs] = nom["dof_armature"][dofs] + (arm[:, None] if arm is not None else 0.0)
        for f in BATCHED_FIELDS:
            getattr(self.model, f).assign(hf[f])

    # --- reset ---------------------------------------------------------------------------------
    def reset_envs(self, env_ids, joint_pos, base_quat) -> np.ndarray:
        """Reset the worlds ``env_ids`` (see :class:`PhysicsBackend`). The ground height is found on the
        host (the bench's rule); every world is then re-evaluated by ``forward``, which touches no state
        that integration reads (MuJoCo Warp copies the warm start in its integrator only), and only the
        reset worlds' read-out is refreshed."""
        ids = np.asarray(env_ids, dtype=int)
        m, d = self.base_model, self._scratch
        qpos_new = np.zeros((len(ids), m.nq))
        heights = np.zeros(len(ids))
        for k in range(len(ids)):
            d.qpos[:] = m.qpos0
            d.qpos[3:7] = base_quat[k]
            d.qpos[self.qadr] = joint_pos[k]
            heights[k] = ground_base_height(m, d, self.point_geoms)
            d.qpos[2] = heights[k]
            qpos_new[k] = d.qpos
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[ids] = True
        with wp.ScopedDevice(self.device):
            mjw.reset_data(self.model, self.data, reset=wp.array(mask, dtype=bool))
            wp.launch(_scatter_reset, dim=len(ids), inputs=[wp.array(ids.astype(np.int32)),
                      wp.array(qpos_new.astype(np.float32)), m.nq], outputs=[self.data.qpos, self._tau])
            mjw.forward(self.model, self.data)
            self._launch_readout(wp.array(mask.astype(np.int32)))
        return heights

    def add_base_velocity(self, env_ids, dv_world, dw_body) -> None:
        ids = np.asarray(env_ids, dtype=np.int32)
        dv = np.concatenate([np.asarray(dv_world, dtype=float), np.asarray(dw_body, dtype=float)], axis=1)
        with wp.ScopedDevice(self.device):
            wp.launch(_add_base_velocity, dim=len(ids), inputs=[wp.array(ids), wp.array(dv.astype(np.float32))],
                      outputs=[self.data.qvel])

    # --- stepping ------------------------------------------------------------------------------
    def step(self, target_prev, target, delay_steps, kp, kd, strength, push_force, push_steps: int = 1) -> np.ndarray:
        f32 = np.float32
        self._target_prev.assign(np.asarray(target_prev, dtype=f32))
        self._target.assign(np.asarray(target, dtype=f32))
        self._delay.assign(np.asarray(delay_steps, dtype=np.int32))
        self._kp.assign(np.asarray(kp, dtype=f32))
        self._kd.assign(np.asarray(kd, dtype=f32))
        self._strength.assign(np.asarray(strength, dtype=f32))
        self._push.assign(np.asarray(push_force, dtype=f32))
        push_steps = int(push_steps)
        with wp.ScopedDevice(self.device):
            if not self.cuda_graph:
                self._policy_step(push_steps)
            elif push_steps in self._graphs:
                wp.capture_launch(self._graphs[push_steps])
            elif push_steps in self._graph_warm:
                # the kernels are compiled (a graph may not record a first launch): record, then replay
                with wp.ScopedCapture() as capture:
                    self._policy_step(push_steps)
                self._graphs[push_steps] = capture.graph
                wp.capture_launch(capture.graph)
            else:
                self._policy_step(push_steps)
                self._graph_warm.add(push_steps)
        energy = self._energy.numpy().astype(float)
        return energy

    def _policy_step(self, push_steps: int) -> None:
        """Every kernel of one policy step, in order (recorded as is into the CUDA graph)."""
        d, n = self.data, self.num_envs
        wp.launch(_zero_energy, dim=n, outputs=[self._energy])
        for s in range(self.decimation):
            if s == 0:
                wp.launch(_set_base_force, dim=n, inputs=[self._push, 1, self.base_body], outputs=[d.xfrc_applied])
            elif s == push_steps:
                wp.launch(_set_base_force, dim=n, inputs=[self._push, 0, self.base_body], outputs=[d.xfrc_applied])
            self._launch_pd(s)
            mjw.step(self.model, d)
        wp.launch(_set_base_force, dim=n, inputs=[self._push, 0, self.base_body], outputs=[d.xfrc_applied])
        self._launch_readout(self._all_worlds)

    def _launch_pd(self, substep: int) -> None:
        """The actuator law at physics step ``substep`` of the policy step, into ``ctrl``, ``tau`` and the energy."""
        d, law = self.data, self.actuator_config
        wp.launch(_pd_substep, dim=self.num_envs,
                  inputs=[d.qpos, d.qvel, self._qadr, self._vadr, self._act, self._target_prev, self._target,
                          self._delay, self._kp, self._kd, self._strength, self._arm_pose, float(law.arm_kp),
                          float(law.arm_kd), float(law.clamp_nm), float(law.arm_torque_limit), int(substep),
                          self.physics_dt],
                  outputs=[d.ctrl, self._tau, self._energy])

    def _launch_readout(self, mask) -> None:
        d, n = self.data, self.num_envs
        wp.launch(_readout_worlds, dim=n,
                  inputs=[mask, d.sensordata, d.geom_xpos, self._point_geoms, self.gyro_adr, self.quat_adr],
                  outputs=[self._gyro, self._quat, self._point_pos, self._contact, self._contact_force,
                           self._non_foot, self._self_collisions])
        mjw.contact_force(self.model, d, self._contact_ids, True, self._force6)
        wp.launch(_readout_contacts, dim=d.naconmax,
                  inputs=[mask, d.nacon, d.contact.worldid, d.contact.geom, d.contact.type, self._force6,
                          self.floor, self._geom_slot],
                  outputs=[self._contact, self._contact_force, self._non_foot, self._self_collisions])

    def read(self) -> BatchState:
        qpos = self.data.qpos.numpy().astype(float)
        qvel = self.data.qvel.numpy().astype(float)
        overflow = self.data.overflow.numpy() if hasattr(self.data, "overflow") else None
        if overflow is not None:
            self.overflow_steps += int(np.count_nonzero(overflow & int(self.model.opt.warn_overflow)))
        return BatchState(
            q=qpos[:, self.qadr], qdot=qvel[:, self.vadr], base_pos=qpos[:, 0:3], base_quat=qpos[:, 3:7],
            base_lin_vel=qvel[:, 0:3], base_ang_vel=qvel[:, 3:6], imu_gyro=self._gyro.numpy().astype(float),
            imu_quat=self._quat.numpy().astype(float), point_pos=self._point_pos.numpy().astype(float),
            contact=self._contact.numpy().astype(bool), contact_force=self._contact_force.numpy().astype(float),
            non_foot_contact=self._non_foot.numpy().astype(bool),
            self_collisions=self._self_collisions.numpy().astype(int), tau=self._tau.numpy().astype(float))
