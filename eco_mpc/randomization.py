"""The ECO paper's Table II domain randomization: its ranges, one draw, and the law that writes a draw
into a MuJoCo model. Written once here and shared by the bench (:class:`eco_mpc.simulator.Simulator`
with ``SimConfig.randomization='table_ii'``) and the training environment (``rl_bridge.env``), so
that a plant drawn for training and the same draw on the bench are the same plant.

A draw (:func:`sample_params`) has two parts:

- plant parameters (:data:`PLANT_KEYS`), written into the MjModel by :func:`apply_plant_params`,
  each relative to the model's own values (:func:`nominal_plant_params`): base payload (kg, added),
  base COM offset (m, added), sliding friction of every geom (set), contact damping ratio from the
  restitution (set), leg joint dry friction (N m, set) and armature (kg m^2, added);
- actuation and start: motor strength (a factor on the leg torques before the clamp), per-joint
  factors on the commanded PD gains, an action delay in whole 1 ms steps, and initial roll, pitch
  and yaw offsets of the base.

Only numpy is needed (no torch, no MuJoCo import): the bench uses this module without the
``[rl]`` extra.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from eco_mpc.config import check_range_pair, check_scalar
from models import bruce_data as bd
from models.rotations import rpy_to_quat_wxyz

Range = tuple[float, float]

#: the bench's randomization modes (``SimConfig.randomization``)
RANDOMIZATIONS = ("none", "table_ii")
#: the spawn key of the bench's Table II stream: the draw comes from SeedSequence(seed, spawn_key=(it,)),
#: a stream of its own, so the run's other random numbers (from default_rng(seed)) do not move
TABLE_II_STREAM = 0x7AB1E2
PLANT_KEYS = ("payload_kg", "com_offset_m", "friction", "damping_ratio", "joint_friction_nm", "armature_add")


@dataclass
class RandomizationConfig:
    """Domain randomization of the ECO paper's Table II (defaults are the paper's ranges).

    Attributes (each drawn once per episode and per environment, uniform unless stated):
        payload_kg: mass added to the base link (additive).
        com_displacement_m: shift of the base link COM, per axis (additive).
        friction: floor and foot sliding friction (set; MuJoCo takes the larger of the two geoms').
        restitution: coefficient of restitution e, mapped to the contact damping ratio
            zeta = -ln(e) / sqrt(pi^2 + ln(e)^2) (zeta = 1 at e = 0, MuJoCo's default, critical damping).
        motor_strength: factor on every leg torque before the clamp (scaling).
        joint_friction_nm: dry friction (frictionloss, N m) of each leg joint (set). The table's unit
            column says "%"; the project reads the range as newton metres (the plant's own value is
            0.066 N m), see the environment's documentation.
        armature: reflected inertia added to each leg joint (additive, kg m^2).
        action_delay_s: latency of a new PD target, rounded to whole 1 ms physics steps.
        kp_factor, kd_factor: per-joint factors on the ECO PD gains (scaling).
        init_euler_rad: initial roll, pitch and yaw offsets of the base (additive).
        obs_noise_*: 1-sigma Gaussian noise on the actor's observation (joint position rad, joint
            velocity rad/s, gyro rad/s, roll/pitch rad); the critic sees the true values.
    """

    payload_kg: Range = (-0.5, 0.5)
    com_displacement_m: Range = (-0.05, 0.05)
    friction: Range = (0.1, 2.0)
    restitution: Range = (0.0, 0.5)
    motor_strength: Range = (0.9, 1.1)
    joint_friction_nm: Range = (0.02, 0.05)
    armature: Range = (0.0, 0.01)
    action_delay_s: Range = (0.0, 0.010)
    kp_factor: Range = (0.9, 1.1)
    kd_factor: Range = (0.9, 1.1)
    init_euler_rad: Range = (-0.1, 0.1)
    obs_noise_q: float = 0.03
    obs_noise_qdot: float = 0.6
    obs_noise_gyro: float = 0.06
    obs_noise_euler: float = 0.018
    randomize_joint_friction: bool = True

    def __post_init__(self):
        limits = {"payload_kg": (-2.0, 2.0), "com_displacement_m": (-0.2, 0.2), "friction": (0.01, 5.0),
                  "restitution": (0.0, 0.95), "motor_strength": (0.1, 2.0), "joint_friction_nm": (0.0, 1.0),
                  "armature": (0.0, 0.1), "action_delay_s": (0.0, 0.010),
                  "kp_factor": (0.1, 3.0), "kd_factor": (0.1, 3.0), "init_euler_rad": (-0.5, 0.5)}
        for name, (lo, hi) in limits.items():
            setattr(self, name, check_scalar_pair(self, name, lo, hi))
        for name in ("obs_noise_q", "obs_noise_qdot", "obs_noise_gyro", "obs_noise_euler"):
            setattr(self, name, check_scalar(f"RandomizationConfig.{name}", getattr(self, name), 0.0, 5.0))


def check_scalar_pair(cfg, name: str, lo: float, hi: float) -> Range:
    return check_range_pair(f"{type(cfg).__name__}.{name}", getattr(cfg, name), lo, hi)


def fixed_randomization() -> RandomizationConfig:
    """Table II with every range at its neutral value and no observation noise: the bench's plant.

    Neutral values are those of the bench model (joint friction 0.066 N m, friction 1, restitution 0),
    and joint friction is left as the model has it.
    """
    return RandomizationConfig(payload_kg=(0.0, 0.0), com_displacement_m=(0.0, 0.0), friction=(1.0, 1.0),
                               restitution=(0.0, 0.0), motor_strength=(1.0, 1.0),
                               joint_friction_nm=(0.0, 0.0), armature=(0.0, 0.0), action_delay_s=(0.0, 0.0),
                               kp_factor=(1.0, 1.0), kd_factor=(1.0, 1.0), init_euler_rad=(0.0, 0.0),
                               obs_noise_q=0.0, obs_noise_qdot=0.0, obs_noise_gyro=0.0, obs_noise_euler=0.0,
                               randomize_joint_friction=False)


def scaled_randomization(scale: float) -> RandomizationConfig:
    """Table II with every range shrunk about its neutral value by ``scale`` (1: the paper's; the
    observation noise keeps its full level, and the joint friction its full range). Measured with the
    teacher's plant knowledge: at 1, 7 of 8 five-second episodes fell within 2.7 s (disturbances off);
    at 0.5, 8 of 10 ran their 5 s with the disturbances on."""
    scale = check_scalar("randomization scale", scale, 0.0, 1.0)
    full, neutral = RandomizationConfig(), fixed_randomization()
    ranges = {}
    for f in dataclasses.fields(RandomizationConfig):
        v = getattr(full, f.name)
        if isinstance(v, tuple) and f.name != "joint_friction_nm":
            c = getattr(neutral, f.name)[0]
            ranges[f.name] = (c + (v[0] - c) * scale, c + (v[1] - c) * scale)
    return dataclasses.replace(full, **ranges)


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
                  n_leg: int = bd.N_LEG) -> dict:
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
    out["init_quat"] = np.array([rpy_to_quat_wxyz(*e) for e in euler]).reshape(k, 4)
    return out


def table_ii_draw(seed: int, scale: float = 1.0, physics_dt: float = 0.001) -> dict:
    """The bench's one Table II draw for a run seeded ``seed`` (:func:`sample_params` with k = 1 on
    :func:`scaled_randomization` ``(scale)``), from its own stream (:data:`TABLE_II_STREAM`)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"table_ii_draw: seed must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(TABLE_II_STREAM,)))
    return sample_params(scaled_randomization(scale), 1, rng, physics_dt)


def nominal_plant_params(m, base_body: int, leg_dofs: np.ndarray) -> dict:
    """The model's own values of the fields :func:`apply_plant_params` sets (``m``: an MjModel)."""
    return {"body_mass": m.body_mass[base_body].copy(), "body_ipos": m.body_ipos[base_body].copy(),
            "geom_friction": m.geom_friction[:, 0].copy(), "geom_solref": m.geom_solref[:, 1].copy(),
            "dof_frictionloss": m.dof_frictionloss[leg_dofs].copy(), "dof_armature": m.dof_armature[leg_dofs].copy()}


def apply_plant_params(m, base_body: int, leg_dofs: np.ndarray, nominal: dict, params: dict, k: int = 0) -> None:
    """Write entry ``k`` of the plant parameters ``params`` (arrays over envs keyed by
    :data:`PLANT_KEYS`) into the MjModel ``m``, each relative to ``nominal``
    (:func:`nominal_plant_params`); a missing key restores the nominal value, so values replace,
    they do not accumulate.

    body_mass[base] = m0 + payload; body_ipos[base] = c0 + offset; geom_friction[:, 0] = friction
    (every geom); geom_solref[:, 1] = damping ratio (every geom); dof_frictionloss[legs] = joint
    friction; dof_armature[legs] = a0 + armature_add.
    """
    m.body_mass[base_body] = nominal["body_mass"] + (params["payload_kg"][k] if "payload_kg" in params else 0.0)
    m.body_ipos[base_body] = nominal["body_ipos"] + (params["com_offset_m"][k] if "com_offset_m" in params else 0.0)
    m.geom_friction[:, 0] = params["friction"][k] if "friction" in params else nominal["geom_friction"]
    m.geom_solref[:, 1] = params["damping_ratio"][k] if "damping_ratio" in params else nominal["geom_solref"]
    m.dof_frictionloss[leg_dofs] = (params["joint_friction_nm"][k] if "joint_friction_nm" in params
                                    else nominal["dof_frictionloss"])
    m.dof_armature[leg_dofs] = nominal["dof_armature"] + (params["armature_add"][k] if "armature_add" in params
                                                          else 0.0)


#: the summary's names of the fields :func:`nominal_plant_params` reads
PLANT_VALUE_NAMES = {"body_mass": "base_mass_kg", "body_ipos": "base_com_m", "geom_friction": "geom_friction",
                     "geom_solref": "contact_damping_ratio", "dof_frictionloss": "leg_frictionloss_nm",
                     "dof_armature": "leg_armature_kgm2"}


def plant_values(m, base_body: int, leg_dofs: np.ndarray) -> dict:
    """The model's values of the fields :func:`apply_plant_params` sets, as plain lists and floats
    (for a run's summary): what the plant actually ran with."""
    return {PLANT_VALUE_NAMES[k]: np.asarray(v).tolist()
            for k, v in nominal_plant_params(m, base_body, leg_dofs).items()}
