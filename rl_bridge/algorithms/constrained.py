"""Common base of the constrained algorithms: the constraint list, cost advantages, measured ``J``.

Constraints, in order: one per environment cost column (``CostConfig.names`` / ``limits``), then the
mirror constraint ``C2 <= MirrorConfig.limit`` when ``MirrorConfig.mode == 'constraint'``.

For constraint ``i`` the algorithms use a *surrogate* ``S_i`` whose gradient estimates that of
``J_Ci``: for an environment cost ``S_i = mean(r A_Ci)`` (``CostConfig.surrogate='unclipped'``) or
``mean(max(r A_Ci, clip(r) A_Ci))`` (``'clipped'``); for the mirror constraint ``S = C2`` itself, the
differentiable batch mirror cost. ``J_i`` is the measured value (a float, no gradient).
"""

from __future__ import annotations

import torch

from rl_bridge.algorithms.losses import cost_surrogate
from rl_bridge.algorithms.ppo import MIRROR_NAME, PPO


class ConstrainedPPO(PPO):
    """PPO plus a list of constraints ``J_i <= d_i`` (abstract; see the subclasses)."""

    name = "constrained_ppo"
    uses_cost_advantages = True
    allowed_mirror_modes = ("off", "penalty", "constraint")

    def __init__(self, actor_critic, config=None, mirror_obs=None, mirror_action=None, device="cpu"):
        super().__init__(actor_critic, config, mirror_obs, mirror_action, device)
        cfg = self.config
        self.mirror_is_constraint = cfg.mirror.mode == "constraint"
        self.constraint_names = tuple(cfg.costs.names) + ((MIRROR_NAME,) if self.mirror_is_constraint else ())
        self.limits = tuple(cfg.costs.limits) + ((cfg.mirror.limit,) if self.mirror_is_constraint else ())
        if not self.constraint_names:
            raise ValueError(f"{self.name} needs at least one constraint: set CostConfig.names/limits "
                             f"or MirrorConfig.mode='constraint'")

    @property
    def num_constraints(self) -> int:
        return len(self.constraint_names)

    def constraint_values(self) -> list[float]:
        """Measured ``J_i`` of this iteration, in constraint order."""
        return [self.measured[name] for name in self.constraint_names]

    def constraint_surrogates(self, ratio: torch.Tensor, cost_advantages: torch.Tensor,
                              mirror_cost: torch.Tensor | None, clipped: bool | None = None) -> torch.Tensor:
        """``S_i`` per constraint, shape ``(num_constraints,)`` (see the module docstring)."""
        if clipped is None:
            clipped = self.config.costs.surrogate == "clipped"
        parts = []
        if self.num_costs:
            parts.append(cost_surrogate(ratio, cost_advantages, self.config.ppo.clip_param, clipped))
        if self.mirror_is_constraint:
            if mirror_cost is None:
                raise ValueError("the mirror constraint needs the batch mirror cost")
            parts.append(mirror_cost.reshape(1))
        return torch.cat(parts)
