"""Constraint machinery for constrained RL: Lagrange multipliers, ``J_C`` estimators, mirror cost."""

from rl_bridge.constraints.cost_estimators import (COST_ADVANTAGES, COST_ESTIMATES, COST_NORMALIZATIONS,
                                                   COST_SURROGATES, CostConfig, EpisodeCostTracker,
                                                   normalize_cost_advantages)
from rl_bridge.constraints.mirror_loss import MIRROR_MODES, MirrorConfig, MirrorLoss
from rl_bridge.constraints.multipliers import (MULTIPLIER_KINDS, AdamMultiplier, GradientAscentMultiplier,
                                               LagrangeMultiplier, MultiplierConfig, PIDMultiplier,
                                               make_multiplier)

__all__ = [
    "COST_ADVANTAGES", "COST_ESTIMATES", "COST_NORMALIZATIONS", "COST_SURROGATES", "CostConfig",
    "EpisodeCostTracker", "normalize_cost_advantages", "MIRROR_MODES", "MirrorConfig", "MirrorLoss",
    "MULTIPLIER_KINDS", "AdamMultiplier", "GradientAscentMultiplier", "LagrangeMultiplier",
    "MultiplierConfig", "PIDMultiplier", "make_multiplier",
]
