"""Typed settings of the batched BRUCE training environment (every field validated on construction).

Units: s, m, m/s, rad, rad/s, kg, N, N m. Ranges are closed intervals ``(low, high)``; a range with
``low == high`` fixes the value, and :func:`fixed_randomization` turns every range into its neutral
value (no randomization, no noise, no disturbances), which is what the bench-equivalence test uses.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from eco_mpc.config import check_range_pair, check_scalar  # noqa: F401 (re-exported)
# Table II lives with the bench (one law for the bench and training); re-exported here
from eco_mpc.randomization import RandomizationConfig, check_scalar_pair, fixed_randomization  # noqa: F401
from models import bruce_data as bd

Range = tuple[float, float]


@dataclass
class DisturbanceConfig:
    """Pushes of the paper: a base force pulse every ``force_interval_s`` (each horizontal component
    uniform in +-force_n, lasting ``force_duration_s``) and a base velocity kick every
    ``kick_interval_s`` (linear x/y uniform in +-kick_lin_mps, angular in +-kick_ang_radps).
    An interval of 0 disables that disturbance."""

    force_interval_s: float = 2.0
    force_n: float = 100.0
    force_duration_s: float = 0.001
    kick_interval_s: float = 4.0
    kick_lin_mps: float = 0.2
    kick_ang_radps: float = 0.4

    def __post_init__(self):
        for name, lo, hi in (("force_interval_s", 0.0, 1e3), ("force_n", 0.0, 1e3),
                             ("force_duration_s", 0.001, 0.01), ("kick_interval_s", 0.0, 1e3),
                             ("kick_lin_mps", 0.0, 5.0), ("kick_ang_radps", 0.0, 10.0)):
            setattr(self, name, check_scalar(f"DisturbanceConfig.{name}", getattr(self, name), lo, hi))


@dataclass
class CommandConfig:
    """Velocity commands, drawn per episode: vx, vy (m/s), yaw rate (rad/s), each uniform in its range.
    The paper's comparison uses vx = 0.1, vy = 0 and yaw rate within +-0.5."""

    vx: Range = (0.1, 0.1)
    vy: Range = (0.0, 0.0)
    yaw_rate: Range = (-0.5, 0.5)
    resample_s: float = 0.0  # 0: one command per episode

    def __post_init__(self):
        self.vx = check_scalar_pair(self, "vx", -1.0, 1.0)
        self.vy = check_scalar_pair(self, "vy", -1.0, 1.0)
        self.yaw_rate = check_scalar_pair(self, "yaw_rate", -2.0, 2.0)
        self.resample_s = check_scalar("CommandConfig.resample_s", self.resample_s, 0.0, 1e3)


#: Table I of the paper: reward term name -> scale.
TABLE_I_SCALES: dict[str, float] = {
    "tracking_lin_vel": 1.2, "tracking_ang_vel": 1.1, "feet_air_time": 1.0, "foot_contact_velocity": -0.05,
    "foot_clearance": 1.0, "feet_contact_number": 1.2, "orientation": 1.0, "feet_contact_forces": -0.01,
    "default_joint_pos": 0.5, "base_height": 0.2, "self_collision": -1.0, "action_smoothness": -0.002,
}


#: The ECO code's terms beyond Table I, with its scales (its knee-distance term is not implemented:
#: the read-out has no knee positions). Use with ``only_positive=True``, as that code does.
ECO_CODE_EXTRA_SCALES: dict[str, float] = {
    "track_vel_hard": 0.5, "low_speed": 0.2, "vel_mismatch_exp": 0.5, "base_acc": 0.2, "feet_distance": 0.2,
}

REWARD_PRESETS = ("table_i", "eco_code")


def reward_preset(name: str) -> "RewardConfig":
    """``'table_i'``: the paper's Table I as printed; ``'eco_code'``: Table I plus the ECO code's extra
    terms, with the total clipped at 0 from below."""
    if name == "table_i":
        return RewardConfig()
    if name == "eco_code":
        return RewardConfig(scales={**TABLE_I_SCALES, **ECO_CODE_EXTRA_SCALES}, only_positive=True)
    raise ValueError(f"unknown reward preset {name!r}; known: {REWARD_PRESETS}")


@dataclass
class RewardConfig:
    """Reward terms by name with their scales (see :mod:`rl_bridge.env.rewards`), and their targets.

    The step reward is ``sum_i scale_i * r_i``; with ``only_positive`` it is clipped at 0 from below
    (the ECO code's choice). With ``scale_by_dt`` every scale is multiplied by the policy step (0.01 s),
    as the ECO code (legged_gym lineage) does, so an episode's return is a time integral.
    ``tracking_sigma`` is the w of phi(e, w) = exp(-w ||e||^2) for the two
    tracking terms. ``feet_distance_range_m`` (d_min, d_max) and ``low_speed_command_min`` (m/s) are
    read by the ECO code's ``feet_distance`` and ``low_speed`` terms; their values here are ours, chosen
    for BRUCE's 0.14 m stance width and the paper's 0.1 m/s command (the ECO code's own are not published).
    """

    scales: dict = field(default_factory=lambda: dict(TABLE_I_SCALES))
    base_height_target_m: float = 0.45
    max_contact_force_n: float = 50.0
    swing_height_target_m: float = 0.03
    tracking_sigma: float = 10.0
    only_positive: bool = False
    scale_by_dt: bool = True
    feet_distance_range_m: Range = (0.10, 0.25)
    low_speed_command_min: float = 0.05

    def __post_init__(self):
        from rl_bridge.env.rewards import REWARD_TERMS

        unknown = sorted(set(self.scales) - set(REWARD_TERMS))
        if unknown:
            raise ValueError(f"RewardConfig.scales: unknown reward terms {unknown}; known: {sorted(REWARD_TERMS)}")
        self.scales = {k: check_scalar(f"RewardConfig.scales[{k!r}]", v, -1e3, 1e3) for k, v in self.scales.items()}
        self.base_height_target_m = check_scalar("RewardConfig.base_height_target_m", self.base_height_target_m,
                                                 0.1, 1.0)
        self.max_contact_force_n = check_scalar("RewardConfig.max_contact_force_n", self.max_contact_force_n,
                                                0.0, 1e3)
        self.swing_height_target_m = check_scalar("RewardConfig.swing_height_target_m",
                                                  self.swing_height_target_m, 0.0, 0.2)
        self.tracking_sigma = check_scalar("RewardConfig.tracking_sigma", self.tracking_sigma, 0.0, 1e3)
        self.feet_distance_range_m = check_range_pair("RewardConfig.feet_distance_range_m",
                                                      self.feet_distance_range_m, 0.0, 1.0)
        self.low_speed_command_min = check_scalar("RewardConfig.low_speed_command_min", self.low_speed_command_min,
                                                  0.0, 1.0)


BACKENDS = ("mujoco_cpu", "mujoco_batch", "mujoco_warp")
STEPPING = ("exact",)


@dataclass
class EnvConfig:
    """The whole environment: batch size, timing, episode length, and the parts above.

    physics_dt is fixed at 1 ms (the bench), decimation 10 (policy at 100 Hz). backend:
    ``'mujoco_cpu'`` (MuJoCo, float64, bitwise the bench's physics) or ``'mujoco_warp'`` (MuJoCo Warp,
    float32, for GPUs; the ``[gpu]`` extra) or ``'mujoco_batch'`` (MuJoCo's ``mujoco.batch`` thread
    pool stepping all envs in C with the same explicit PD, bitwise ``mujoco_cpu``'s trajectories). physics_device: ``'auto'``, ``'cpu'``, ``'cuda'`` or
    ``'cuda:N'``; only ``mujoco_warp`` runs anywhere but the CPU (``'auto'`` takes the first CUDA
    device there, else Warp's CPU device). cuda_graph: ``mujoco_warp`` on CUDA replays each policy step
    as a recorded CUDA graph. stepping: only ``'exact'`` (the bench's explicit PD every
    1 kHz step). physics_threads: threads stepping the envs of ``mujoco_cpu`` (MuJoCo releases the GIL
    in mj_step; results do not depend on it; for ``mujoco_batch`` the batch's C threads).
    physics_step_ms: MuJoCo's step in ms; 1 is the bench, 2 (``mujoco_batch`` only) a coarse option
    that evaluates the PD every 2 ms (see :mod:`rl_bridge.env.batched_mjbatch`). episode_s: time limit
    (24 s: 2400 policy steps); an episode that reaches it is flagged as a time-out (bootstrapped),
    one that ends by the bench's fall rule is not.
    """

    num_envs: int = 64
    episode_s: float = 24.0
    decimation: int = 10
    physics_dt: float = 0.001
    action_scale: float = 0.25
    action_clip: float = 18.0
    clamp_nm: float = bd.ECO_TORQUE_CLAMP
    gait_period_s: float = 0.55
    critic_history: int = 3
    backend: str = "mujoco_cpu"
    physics_device: str = "auto"
    cuda_graph: bool = False
    stepping: str = "exact"
    physics_threads: int = 1
    physics_step_ms: int = 1
    seed: int = 0
    randomize: bool = True
    randomization: RandomizationConfig = field(default_factory=RandomizationConfig)
    disturbances: DisturbanceConfig = field(default_factory=DisturbanceConfig)
    commands: CommandConfig = field(default_factory=CommandConfig)
    rewards: RewardConfig = field(default_factory=RewardConfig)

    def __post_init__(self):
        if isinstance(self.num_envs, bool) or not isinstance(self.num_envs, int) or not 1 <= self.num_envs <= 65536:
            raise ValueError(f"EnvConfig.num_envs must be an integer in [1, 65536], got {self.num_envs!r}")
        if abs(self.physics_dt - 0.001) > 1e-12:
            raise ValueError(f"EnvConfig.physics_dt={self.physics_dt}: the bench runs MuJoCo at 1 kHz (0.001 s)")
        if self.decimation != 10:
            raise ValueError(f"EnvConfig.decimation={self.decimation}: ECO policies run at 100 Hz (10 steps)")
        self.episode_s = check_scalar("EnvConfig.episode_s", self.episode_s, 0.01, 3600.0)
        self.action_scale = check_scalar("EnvConfig.action_scale", self.action_scale, 1e-3, 10.0)
        self.action_clip = check_scalar("EnvConfig.action_clip", self.action_clip, 1e-3, 1e3)
        self.clamp_nm = check_scalar("EnvConfig.clamp_nm", self.clamp_nm, 0.01, 100.0)
        self.gait_period_s = check_scalar("EnvConfig.gait_period_s", self.gait_period_s, 0.05, 10.0)
        if not isinstance(self.critic_history, int) or not 1 <= self.critic_history <= 50:
            raise ValueError(f"EnvConfig.critic_history must be an integer in [1, 50], got {self.critic_history!r}")
        if self.backend not in BACKENDS:
            raise ValueError(f"EnvConfig.backend={self.backend!r}: implemented back ends are {BACKENDS}")
        dev = self.physics_device
        cuda_name = isinstance(dev, str) and (dev == "cuda" or (dev.startswith("cuda:") and dev[5:].isdigit()))
        if not isinstance(dev, str) or not (dev in ("auto", "cpu") or cuda_name):
            raise ValueError(f"EnvConfig.physics_device must be 'auto', 'cpu', 'cuda' or 'cuda:N', got {dev!r}")
        if not isinstance(self.cuda_graph, bool):
            raise ValueError(f"EnvConfig.cuda_graph must be true or false, got {self.cuda_graph!r}")
        if self.backend == "mujoco_cpu" and cuda_name:
            raise ValueError(f"EnvConfig.physics_device={dev!r}: the mujoco_cpu back end runs on the CPU only "
                             f"(backend='mujoco_warp' runs on CUDA)")
        if self.stepping not in STEPPING:
            raise ValueError(f"EnvConfig.stepping must be one of {STEPPING}, got {self.stepping!r}")
        if isinstance(self.physics_threads, bool) or not isinstance(self.physics_threads, int) \
                or not 1 <= self.physics_threads <= 256:
            raise ValueError(f"EnvConfig.physics_threads must be an integer in [1, 256], got {self.physics_threads!r}")
        if isinstance(self.physics_step_ms, bool) or self.physics_step_ms not in (1, 2):
            raise ValueError(f"EnvConfig.physics_step_ms={self.physics_step_ms!r} must be an integer in [1, 2] "
                             f"(1: the bench; 2 with backend='mujoco_batch')")
        if self.physics_step_ms == 2 and self.backend != "mujoco_batch":
            raise ValueError("EnvConfig.physics_step_ms=2 is implemented by backend='mujoco_batch' only")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"EnvConfig.seed must be an integer >= 0, got {self.seed!r}")
        for name, cls in (("randomization", RandomizationConfig), ("disturbances", DisturbanceConfig),
                          ("commands", CommandConfig), ("rewards", RewardConfig)):
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"EnvConfig.{name} must be a {cls.__name__}")

    @property
    def integration_dt(self) -> float:
        """MuJoCo's step (s): 0.001, or 0.002 with ``physics_step_ms=2``."""
        return 0.001 * self.physics_step_ms

    @property
    def policy_dt(self) -> float:
        return self.physics_dt * self.decimation

    @property
    def max_episode_steps(self) -> int:
        """Policy steps in a full episode (24 s -> 2400)."""
        return int(round(self.episode_s / self.policy_dt))

    def to_dict(self) -> dict:
        return asdict(self)


def no_disturbances() -> DisturbanceConfig:
    return DisturbanceConfig(force_interval_s=0.0, kick_interval_s=0.0)
