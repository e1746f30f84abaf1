"""Typed configuration of the learning algorithms (every field validated on construction).

``AlgorithmConfig`` bundles the parts; each algorithm reads the parts it uses and logs the whole
config (``dataclasses.asdict``) with its name, so a run records exactly which variant it used.
Per-constraint parameters (``kappa``, ``eta``) take a scalar or one value per constraint, the
constraints being ordered as the environment cost columns (``CostConfig.names``) followed by the
mirror constraint when ``MirrorConfig.mode == 'constraint'``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

from rl_bridge.constraints.checks import check_choice, check_range
from rl_bridge.constraints.cost_estimators import CostConfig
from rl_bridge.constraints.mirror_loss import MirrorConfig
from rl_bridge.algorithms.warm_start import WarmStartConfig
from rl_bridge.constraints.multipliers import MultiplierConfig

LR_SCHEDULES = ("fixed", "adaptive")
P3O_VARIANTS = ("paper", "common")


def _check_int(name: str, value: int, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")


def _check_per_constraint(name: str, value, low: float, low_open: bool) -> None:
    values = (value,) if isinstance(value, (int, float)) else tuple(value)
    if not values:
        raise ValueError(f"{name} must be a number or a non-empty sequence of numbers")
    for i, v in enumerate(values):
        check_range(f"{name}[{i}]" if len(values) > 1 else name, v, low, low_open=low_open)


@dataclass
class PPOConfig:
    """PPO with GAE (Schulman et al. 2017), rsl_rl-style.

    Attributes:
        clip_param: ratio clip epsilon, ratio kept in [1 - eps, 1 + eps] (ECO: 0.2), in (0, 1).
        num_learning_epochs, num_mini_batches: passes over the rollout and splits per pass (ECO: 2, 4).
        gamma, lam: reward discount and GAE lambda in [0, 1] (ECO: gamma 0.994).
        value_loss_coef: weight of the critic loss, >= 0.
        use_clipped_value_loss: clip ``V - V_old`` to ``+-clip_param`` and take the worse of the two
            squared errors (paper eq. 25).
        entropy_coef: weight of the entropy bonus, >= 0 (ECO: 0.001).
        learning_rate: Adam step for actor and critics, > 0 (ECO: 1e-5).
        schedule: ``'fixed'`` or ``'adaptive'`` (lr / 1.5 when KL > 2 desired_kl, lr * 1.5 when
            KL < desired_kl / 2, kept in [min_lr, max_lr]).
        desired_kl, min_lr, max_lr: adaptive-schedule target and bounds.
        max_grad_norm: global gradient-norm clip, > 0.
        normalize_advantage: standardize reward advantages over the rollout.
        seed: seeds mini-batch shuffling and CRPO's choice among violated constraints.
    """

    clip_param: float = 0.2
    num_learning_epochs: int = 2
    num_mini_batches: int = 4
    gamma: float = 0.994
    lam: float = 0.95
    value_loss_coef: float = 1.0
    use_clipped_value_loss: bool = True
    entropy_coef: float = 0.001
    learning_rate: float = 1e-5
    schedule: str = "fixed"
    desired_kl: float = 0.01
    min_lr: float = 1e-6
    max_lr: float = 1e-2
    max_grad_norm: float = 1.0
    normalize_advantage: bool = True
    seed: int = 0

    def __post_init__(self):
        check_range("PPOConfig.clip_param", self.clip_param, 0.0, 1.0, low_open=True, high_open=True)
        _check_int("PPOConfig.num_learning_epochs", self.num_learning_epochs, 1)
        _check_int("PPOConfig.num_mini_batches", self.num_mini_batches, 1)
        check_range("PPOConfig.gamma", self.gamma, 0.0, 1.0)
        check_range("PPOConfig.lam", self.lam, 0.0, 1.0)
        check_range("PPOConfig.value_loss_coef", self.value_loss_coef, 0.0)
        check_range("PPOConfig.entropy_coef", self.entropy_coef, 0.0)
        check_range("PPOConfig.learning_rate", self.learning_rate, 0.0, low_open=True)
        check_choice("PPOConfig.schedule", self.schedule, LR_SCHEDULES)
        check_range("PPOConfig.desired_kl", self.desired_kl, 0.0, low_open=True)
        check_range("PPOConfig.min_lr", self.min_lr, 0.0, low_open=True)
        check_range("PPOConfig.max_lr", self.max_lr, self.min_lr)
        check_range("PPOConfig.max_grad_norm", self.max_grad_norm, 0.0, low_open=True)
        _check_int("PPOConfig.seed", self.seed, 0)


@dataclass
class ShapingConfig:
    """Reward shaping for the PPO baseline: ``r <- r + sum_i cost_weights[i] * c_i``.

    ECO's baseline uses the energy cost with ``mu_e`` in [-0.1, -0.001]; weights are signed, so a
    penalty is negative. Empty means no shaping.
    """

    cost_weights: tuple[float, ...] = ()

    def __post_init__(self):
        self.cost_weights = tuple(float(w) for w in self.cost_weights)
        for i, w in enumerate(self.cost_weights):
            check_range(f"ShapingConfig.cost_weights[{i}]", w)


@dataclass
class P3OConfig:
    """P3O penalty weight(s) ``kappa`` (ECO: 1.0), > 0, and the variant.

    ``variant='paper'`` (Zhang et al. 2022): ``max(0, mean(max(r A_C, clip(r) A_C)) + (1 - gamma_c)(J_C - d))``;
    ``variant='common'``: ``max(0, mean(r A_C) + (J_C - d))`` (no clipping, no ``1 - gamma_c``).
    """

    kappa: float | tuple[float, ...] = 1.0
    variant: str = "paper"

    def __post_init__(self):
        _check_per_constraint("P3OConfig.kappa", self.kappa, 0.0, True)
        check_choice("P3OConfig.variant", self.variant, P3O_VARIANTS)


@dataclass
class IPOConfig:
    """IPO barrier weight(s) ``kappa`` (= 1/t), > 0, and the cap on the penalty coefficient, > 0."""

    kappa: float | tuple[float, ...] = 1.0
    max_coef: float = 10.0

    def __post_init__(self):
        _check_per_constraint("IPOConfig.kappa", self.kappa, 0.0, True)
        check_range("IPOConfig.max_coef", self.max_coef, 0.0, low_open=True)


@dataclass
class CRPOConfig:
    """CRPO tolerance(s) ``eta`` >= 0: a reward step while every ``J_Ci <= d_i + eta_i``."""

    eta: float | tuple[float, ...] = 0.0

    def __post_init__(self):
        _check_per_constraint("CRPOConfig.eta", self.eta, 0.0, False)


@dataclass
class AlgorithmConfig:
    """Everything an algorithm needs; unused parts are ignored (and still logged)."""

    ppo: PPOConfig = field(default_factory=PPOConfig)
    costs: CostConfig = field(default_factory=CostConfig)
    mirror: MirrorConfig = field(default_factory=MirrorConfig)
    multiplier: MultiplierConfig = field(default_factory=MultiplierConfig)
    shaping: ShapingConfig = field(default_factory=ShapingConfig)
    p3o: P3OConfig = field(default_factory=P3OConfig)
    ipo: IPOConfig = field(default_factory=IPOConfig)
    crpo: CRPOConfig = field(default_factory=CRPOConfig)
    warm_start: WarmStartConfig = field(default_factory=WarmStartConfig)

    def __post_init__(self):
        parts = {"ppo": PPOConfig, "costs": CostConfig, "mirror": MirrorConfig,
                 "multiplier": MultiplierConfig, "shaping": ShapingConfig, "p3o": P3OConfig,
                 "ipo": IPOConfig, "crpo": CRPOConfig, "warm_start": WarmStartConfig}
        for name, cls in parts.items():
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"AlgorithmConfig.{name} must be a {cls.__name__}, "
                                 f"got {type(getattr(self, name)).__name__}")

    def to_dict(self) -> dict:
        return asdict(self)
