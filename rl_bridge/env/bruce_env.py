"""The batched BRUCE training environment: N bench plants, ECO observations, Table I rewards, energy cost.

One :meth:`BruceEnv.step` is one policy step (10 ms):

1. ``a = clip(action, -18, 18)``, leg targets ``q0 + 0.25 a`` (q0 = ``POSES['eco_default']``);
2. disturbances due this step (a base force pulse, a base velocity kick);
3. ten 1 kHz physics steps with the ECO PD and the 8.5 N m clamp (the new target after the env's
   action delay), accumulating the energy cost;
4. rewards, the cost, termination by the bench's fall rule (:func:`eco_mpc.falls.fall_flags`: base
   below 0.6 of its nominal height, tilt over 45 deg, a non-foot floor contact, or a non-finite
   state; checked every policy step, the rule's ``FALL_CHECK_STEPS``, as on the bench) and the time
   limit (flagged separately as a time-out);
5. envs that ended are reset (new randomization and command) and their observation is the first of
   the new episode.

Observation timing matches :class:`eco_mpc.controllers.policy.PolicyController`: the k-th
observation of an episode is taken at t = k * 10 ms with the action of step k - 1 as "previous action".
"""

from __future__ import annotations

import numpy as np

from eco_mpc.falls import FALL_CHECK_STEPS, fall_flags
from models import bruce_data as bd
from rl_bridge.env.backend import PhysicsBackend
from rl_bridge.env.batched_mujoco import MujocoCpuBackend
from rl_bridge.env.commands import sample_commands
from rl_bridge.env.config import EnvConfig
from rl_bridge.env.costs import COST_NAMES, energy_cost
from rl_bridge.env.observations_batched import (ACTOR_FRAME, CRITIC_FRAME, FrameHistory, eco_frames,
                                                quat_to_matrix_batch, quat_to_rpy_batch)
from rl_bridge.env.randomization import PLANT_KEYS, sample_kick, sample_params, sample_push_force
from rl_bridge.env.rewards import RewardInputs, compute_rewards, stance_mask
from rl_bridge.observations import ECO_SPEC

N_LEG = bd.N_LEG


def make_backend(cfg: EnvConfig) -> PhysicsBackend:
    """The physics back end ``cfg.backend`` names, on ``cfg.physics_device``."""
    if cfg.backend == "mujoco_cpu":
        return MujocoCpuBackend(cfg.num_envs, clamp_nm=cfg.clamp_nm, per_env_models=cfg.randomize,
                                decimation=cfg.decimation, num_threads=cfg.physics_threads)
    if cfg.backend == "mujoco_batch":
        from rl_bridge.env.batched_mjbatch import MujocoBatchBackend

        return MujocoBatchBackend(cfg.num_envs, clamp_nm=cfg.clamp_nm, per_env_models=cfg.randomize,
                                  decimation=cfg.decimation, num_threads=cfg.physics_threads,
                                  integration_dt=cfg.integration_dt)
    if cfg.backend == "mujoco_warp":
        from rl_bridge.env.batched_warp import MujocoWarpBackend

        return MujocoWarpBackend(cfg.num_envs, clamp_nm=cfg.clamp_nm, per_env_models=cfg.randomize,
                                 decimation=cfg.decimation, device=cfg.physics_device,
                                 cuda_graph=cfg.cuda_graph)
    raise ValueError(f"EnvConfig.backend={cfg.backend!r} is not implemented")


class BruceEnv:
    """N BRUCE environments on a physics back end (``EnvConfig.backend``; see the module docstring).

    Attributes: ``num_envs``, ``num_obs`` (600), ``num_critic_obs`` (195), ``num_actions`` (10),
    ``cost_names`` (('energy',)), ``max_episode_steps`` (2400 at 24 s).
    """

    def __init__(self, config: EnvConfig | None = None):
        self.cfg = cfg = config if config is not None else EnvConfig()
        if cfg.decimation != FALL_CHECK_STEPS:  # the env checks the fall rule once per policy step
            raise ValueError(f"EnvConfig.decimation={cfg.decimation}: the fall rule's period is "
                             f"{FALL_CHECK_STEPS} physics steps, one policy step")
        n = self.num_envs = cfg.num_envs
        self.backend = make_backend(cfg)
        self.physics_dt = self.backend.physics_dt
        self.policy_dt = self.physics_dt * cfg.decimation
        self.max_episode_steps = cfg.max_episode_steps
        self.num_obs = ECO_SPEC.obs_dim
        self.num_critic_obs = CRITIC_FRAME * cfg.critic_history
        self.num_actions = N_LEG
        self.cost_names = COST_NAMES
        self.rng = np.random.default_rng(cfg.seed)
        self.q0 = bd.POSES["eco_default"].copy()
        self.q0_leg = self.q0[:N_LEG].copy()
        self._kp_nominal = np.tile(np.asarray(bd.ECO_KP_LEG, dtype=float), 2)
        self._kd_nominal = np.tile(np.asarray(bd.ECO_KD_LEG, dtype=float), 2)
        self.actor_history = FrameHistory(n, ECO_SPEC.history, ACTOR_FRAME)
        self.critic_history = FrameHistory(n, cfg.critic_history, CRITIC_FRAME)
        z = np.zeros
        self.episode_step = z(n, dtype=int)
        self.commands = z((n, 3))
        self.last_action = z((n, N_LEG))
        self.last_last_action = z((n, N_LEG))
        self.target = np.tile(self.q0_leg, (n, 1))
        self.kp = np.tile(self._kp_nominal, (n, 1))
        self.kd = np.tile(self._kd_nominal, (n, 1))
        self.strength = np.ones(n)
        self.delay_steps = z(n, dtype=int)
        self.nominal_height = z(n)
        self.air_time = z((n, 2))
        self.last_foot_contact = z((n, 2), dtype=bool)
        self.foot_pos = z((n, 2, 3))
        self.push_force = z((n, 3))
        self.last_kick = z((n, 3))
        self.last_root_vel = z((n, 6))
        self.params = {"friction": np.ones(n), "payload_kg": z(n), "com_offset_m": z((n, 3))}
        self.episode_return = z(n)
        self.episode_energy = z(n)
        self.state = None

    def close(self) -> None:
        self.backend.close()

    # --- reset -----------------------------------------------------------------------------------
    def reset(self) -> tuple[np.ndarray, np.ndarray]:
        """Reset every env; return (actor obs (N, 600), critic obs (N, 195))."""
        ids = np.arange(self.num_envs)
        self._reset_envs(ids)
        self.state = self.backend.read()
        self._refresh_feet(ids, initial=True)
        return self._observe(self.state)

    def _reset_envs(self, ids: np.ndarray) -> None:
        cfg, k = self.cfg, len(ids)
        if cfg.randomize:
            p = sample_params(cfg.randomization, k, self.rng, self.physics_dt, N_LEG)
            self.backend.apply_params(ids, {key: p[key] for key in PLANT_KEYS if key in p})
            self.strength[ids] = p["motor_strength"]
            self.kp[ids] = self._kp_nominal * p["kp_factor"]
            self.kd[ids] = self._kd_nominal * p["kd_factor"]
            self.delay_steps[ids] = p["delay_steps"]
            quat = p["init_quat"]
            for key in ("friction", "payload_kg", "com_offset_m"):
                self.params[key][ids] = p[key]
        else:
            quat = np.tile([1.0, 0.0, 0.0, 0.0], (k, 1))
        self.nominal_height[ids] = self.backend.reset_envs(ids, np.tile(self.q0, (k, 1)), quat)
        self.commands[ids] = sample_commands(cfg.commands, k, self.rng)
        self.episode_step[ids] = 0
        self.last_action[ids] = 0.0
        self.last_last_action[ids] = 0.0
        self.target[ids] = self.q0_leg
        self.air_time[ids] = 0.0
        self.last_kick[ids] = 0.0
        self.last_root_vel[ids] = 0.0  # the reset state is at rest
        self.push_force[ids] = 0.0
        self.episode_return[ids] = 0.0
        self.episode_energy[ids] = 0.0
        self.actor_history.reset(ids)
        self.critic_history.reset(ids)

    def set_commands(self, commands: np.ndarray) -> None:
        """Override every env's command (N, 3) or (3,) (vx m/s, vy m/s, yaw rate rad/s)."""
        c = np.broadcast_to(np.asarray(commands, dtype=float), (self.num_envs, 3))
        if not np.all(np.isfinite(c)):
            raise ValueError(f"commands must be finite, got {commands}")
        self.commands[:] = c

    # --- step ------------------------------------------------------------------------------------
    def step(self, actions: np.ndarray):
        """Advance one policy step. Returns (obs, critic_obs, rewards (N,), costs (N, 1), dones (N,),
        timeouts (N,), info). ``info``: ``reward_terms`` (mean of each scaled term), ``episodes``
        (per finished episode: length, return, energy_j, timeout flags), ``fall_counts``."""
        cfg = self.cfg
        a = np.asarray(actions, dtype=float).reshape(self.num_envs, N_LEG)
        if not np.all(np.isfinite(a)):
            raise ValueError("BruceEnv.step: non-finite actions")
        a = np.clip(a, -cfg.action_clip, cfg.action_clip)
        target_prev = self.target.copy()
        self.target = self.q0_leg + cfg.action_scale * a
        push, push_steps = self._disturbances()
        energy = self.backend.step(target_prev, self.target, self.delay_steps, self.kp, self.kd, self.strength,
                                   push, push_steps)
        self.episode_step += 1
        self._resample_commands()
        st = self.state = self.backend.read()
        ids = np.arange(self.num_envs)
        foot_contact, first_air, foot_speed, foot_height, foot_force = self._refresh_feet(ids)
        rot = quat_to_matrix_batch(st.base_quat)
        rpy = quat_to_rpy_batch(st.base_quat)
        phase = self.episode_step * self.policy_dt / cfg.gait_period_s
        root_vel = np.concatenate([st.base_lin_vel, np.einsum("nij,nj->ni", rot, st.base_ang_vel)], axis=1)
        base_vel_change = self.last_root_vel - root_vel
        self.last_root_vel = root_vel
        inputs = RewardInputs(
            command=self.commands, lin_vel_body=np.einsum("nji,nj->ni", rot, st.base_lin_vel),
            ang_vel_body=st.base_ang_vel, roll_pitch=rpy[:, :2], gravity_body=-rot[:, 2, :],
            base_height=st.base_pos[:, 2], q_leg=st.q[:, :N_LEG], q0_leg=self.q0_leg, foot_contact=foot_contact,
            foot_first_contact_air_time=first_air, foot_speed=foot_speed, foot_height=foot_height,
            foot_force=foot_force, stance_mask=stance_mask(phase), self_collisions=st.self_collisions,
            action=a, last_action=self.last_action, last_last_action=self.last_last_action,
            foot_pos_xy=self.foot_pos[:, :, :2], base_vel_change=base_vel_change)
        rewards, terms = compute_rewards(inputs, cfg.rewards, self.policy_dt)
        costs = energy_cost(energy)
        self.episode_return += rewards
        self.episode_energy += energy
        fell, reasons = self.fall_flags(st)
        timeouts = (self.episode_step >= self.max_episode_steps) & ~fell
        dones = fell | timeouts
        self.last_last_action = self.last_action
        self.last_action = a
        info = {"reward_terms": {k: float(v.mean()) for k, v in terms.items()},
                "fall_counts": {k: int(v.sum()) for k, v in reasons.items()},
                "mean_energy_j": float(energy.mean())}
        done_ids = np.flatnonzero(dones)
        info["episodes"] = {"length": self.episode_step[done_ids].copy(),
                            "return": self.episode_return[done_ids].copy(),
                            "energy_j": self.episode_energy[done_ids].copy(),
                            "timeout": timeouts[done_ids].copy()}
        if done_ids.size:
            self._reset_envs(done_ids)
            self.state = self.backend.read()
            self._refresh_feet(done_ids, initial=True)
        obs, critic_obs = self._observe(self.state)
        return obs, critic_obs, rewards, costs, dones, timeouts, info

    def _resample_commands(self) -> None:
        """New commands mid-episode every ``CommandConfig.resample_s`` (0: one per episode)."""
        every_s = self.cfg.commands.resample_s
        if every_s <= 0:
            return
        every = max(1, int(round(every_s / self.policy_dt)))
        due = np.flatnonzero(self.episode_step % every == 0)
        if due.size:
            self.commands[due] = sample_commands(self.cfg.commands, due.size, self.rng)

    def fall_flags(self, st) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """The bench's fall rule per env (:func:`eco_mpc.falls.fall_flags`): (fell (N,), {reason: (N,)
        bool}), one reason per fallen env."""
        return fall_flags(st.base_pos, st.base_quat, st.non_foot_contact, self.nominal_height)

    def _disturbances(self) -> tuple[np.ndarray, int]:
        d, n = self.cfg.disturbances, self.num_envs
        step_next = self.episode_step + 1
        push = np.zeros((n, 3))
        if d.force_interval_s > 0 and d.force_n > 0:
            every = max(1, int(round(d.force_interval_s / self.policy_dt)))
            due = np.flatnonzero(step_next % every == 0)
            if due.size:
                push[due] = sample_push_force(due.size, d.force_n, self.rng)
        self.push_force = push
        if d.kick_interval_s > 0 and (d.kick_lin_mps > 0 or d.kick_ang_radps > 0):
            every = max(1, int(round(d.kick_interval_s / self.policy_dt)))
            due = np.flatnonzero(step_next % every == 0)
            if due.size:
                dv, dw = sample_kick(due.size, d.kick_lin_mps, d.kick_ang_radps, self.rng)
                self.backend.add_base_velocity(due, dv, dw)
                self.last_kick[due] = np.concatenate([dv[:, :2], dw[:, 2:3]], 1)
        return push, int(round(d.force_duration_s / self.physics_dt))

    def _refresh_feet(self, ids: np.ndarray, initial: bool = False):
        """Update the per-foot trackers of ``ids`` from the current read-out; on a step (not initial)
        return (contact, touchdown air time, speed, height, |force|), each (N, 2)."""
        st = self.state
        pts = st.point_pos[ids]
        pos = 0.5 * (pts[:, 0::2] + pts[:, 1::2])  # (k, 2, 3): (toe + heel) / 2 of left, right
        contact = st.contact[ids].reshape(-1, 2, 2).any(-1)
        if initial:
            self.foot_pos[ids] = pos
            self.last_foot_contact[ids] = contact
            self.air_time[ids] = 0.0
            return None
        speed = np.linalg.norm(pos - self.foot_pos, axis=-1) / self.policy_dt
        self.foot_pos[:] = pos
        self.air_time += self.policy_dt
        first = contact & ~self.last_foot_contact
        first_air = np.where(first, self.air_time, 0.0)
        self.air_time[contact] = 0.0
        self.last_foot_contact[:] = contact
        height = np.minimum(pts[:, 0::2, 2], pts[:, 1::2, 2]) - bd.CONTACT_SPHERE_RADIUS
        force = np.linalg.norm(st.contact_force.reshape(-1, 2, 2, 3).sum(2), axis=-1)
        return contact, first_air, speed, height, force

    # --- observations ----------------------------------------------------------------------------
    def _observe(self, st) -> tuple[np.ndarray, np.ndarray]:
        cfg = self.cfg
        t = self.episode_step * self.policy_dt
        q_leg, qdot_leg = st.q[:, :N_LEG], st.qdot[:, :N_LEG]
        rp_imu = quat_to_rpy_batch(st.imu_quat)[:, :2]
        true_frame = eco_frames(t, self.commands, q_leg, qdot_leg, self.last_action, st.imu_gyro, rp_imu,
                                self.q0_leg, cfg.gait_period_s)
        r = cfg.randomization
        if cfg.randomize and (r.obs_noise_q or r.obs_noise_qdot or r.obs_noise_gyro or r.obs_noise_euler):
            n, g = self.num_envs, self.rng
            actor_frame = eco_frames(t, self.commands, q_leg + g.normal(0.0, r.obs_noise_q, (n, N_LEG)),
                                     qdot_leg + g.normal(0.0, r.obs_noise_qdot, (n, N_LEG)), self.last_action,
                                     st.imu_gyro + g.normal(0.0, r.obs_noise_gyro, (n, 3)),
                                     rp_imu + g.normal(0.0, r.obs_noise_euler, (n, 2)), self.q0_leg,
                                     cfg.gait_period_s)
        else:
            actor_frame = true_frame
        obs = self.actor_history.push(actor_frame)
        critic_obs = self.critic_history.push(self._critic_frame(st, true_frame, t))
        return obs, critic_obs

    def _critic_frame(self, st, true_frame: np.ndarray, t: np.ndarray) -> np.ndarray:
        n = self.num_envs
        rot = quat_to_matrix_batch(st.base_quat)
        v_body = np.einsum("nji,nj->ni", rot, st.base_lin_vel)
        yaw = quat_to_rpy_batch(st.base_quat)[:, 2]
        contact = st.contact.reshape(n, 2, 2).any(-1)
        height = np.minimum(st.point_pos[:, 0::2, 2], st.point_pos[:, 1::2, 2]) - bd.CONTACT_SPHERE_RADIUS
        parts = [true_frame, 2.0 * v_body, yaw[:, None], self.push_force / 100.0, self.last_kick,
                 self.params["friction"][:, None], self.params["payload_kg"][:, None],
                 10.0 * self.params["com_offset_m"], self.strength[:, None],
                 stance_mask(t / self.cfg.gait_period_s).astype(float), contact.astype(float),
                 st.base_pos[:, 2:3], 10.0 * height,
                 (self.kp / self._kp_nominal).mean(1, keepdims=True),
                 (self.kd / self._kd_nominal).mean(1, keepdims=True)]
        frame = np.concatenate(parts, axis=1)
        return np.clip(np.nan_to_num(frame, nan=0.0, posinf=100.0, neginf=-100.0), -100.0, 100.0)
