"""Draws of the Table II domain randomization and of the disturbances, per env and per episode.

:func:`sample_params` returns arrays over the envs being reset. Plant parameters go to the back end
(:meth:`PhysicsBackend.apply_params`); gains, motor strength and delay stay with the environment,
which applies them in its PD; the initial Euler offsets set the reset orientation.
"""

from __future__ import annotations

import numpy as np

from rl_bridge.env.config import RandomizationConfig
from rl_bridge.observations import rpy_to_quat

PLANT_KEYS = ("payload_kg", "com_offset_m", "friction", "damping_ratio", "joint_friction_nm", "armature_add")


def restitution_to_damping_ratio(e: np.ndarray) -> np.ndarray:
    """Damping ratio zeta of a linear spring-damper contact with restitution e in [0, 1):
    e = exp(-zeta pi / sqrt(1 - zeta^2))  <=>  zeta = -ln e / sqrt(pi^2 + ln^2 e); e = 0 gives 1."""
    e = np.asarray(e, dtype=float)
    out = np.ones_like(e)
    pos = e > 0
    le = np.log(e[pos])
    out[pos] = -le / np.sqrt(np.pi ** 2 + le ** 2)
    return out


def sample_params(cfg: RandomizationConfig, k: int, rng: np.random.Generator, physics_dt: float,
                  n_leg: int = 10) -> dict:
    """One draw for ``k`` envs. Keys: PLANT_KEYS (``joint_friction_nm`` only when randomized),
    ``motor_strength`` (k,), ``kp_factor``/``kd_factor`` (k, n_leg), ``delay_steps`` (k,) ints,
    ``init_euler`` (k, 3), ``init_quat`` (k, 4)."""
    def u(r, shape=()):
        return rng.uniform(r[0], r[1], size=(k, *shape)) if r[1] > r[0] else np.full((k, *shape), r[0])

    out = {"payload_kg": u(cfg.payload_kg), "com_offset_m": u(cfg.com_displacement_m, (3,)),
           "friction": u(cfg.friction), "damping_ratio": restitution_to_damping_ratio(u(cfg.restitution)),
           "armature_add": u(cfg.armature), "motor_strength": u(cfg.motor_strength),
           "kp_factor": u(cfg.kp_factor, (n_leg,)), "kd_factor": u(cfg.kd_factor, (n_leg,))}
    if cfg.randomize_joint_friction:
        out["joint_friction_nm"] = u(cfg.joint_friction_nm)
    delay = u(cfg.action_delay_s)
    out["delay_steps"] = np.rint(delay / physics_dt).astype(int)
    euler = u(cfg.init_euler_rad, (3,))
    out["init_euler"] = euler
    out["init_quat"] = np.array([rpy_to_quat(*e) for e in euler]).reshape(k, 4)
    return out


def sample_push_force(k: int, magnitude_n: float, rng: np.random.Generator) -> np.ndarray:
    """(k, 3) horizontal base forces, each component uniform in +-magnitude (N)."""
    f = np.zeros((k, 3))
    f[:, :2] = rng.uniform(-magnitude_n, magnitude_n, size=(k, 2))
    return f


def sample_kick(k: int, lin_mps: float, ang_radps: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Base velocity kicks: dv (k, 3) world, x/y uniform in +-lin; dw (k, 3) body, each in +-ang."""
    dv = np.zeros((k, 3))
    dv[:, :2] = rng.uniform(-lin_mps, lin_mps, size=(k, 2))
    dw = rng.uniform(-ang_radps, ang_radps, size=(k, 3))
    return dv, dw
