"""Reward-shaped PPO, ECO's baseline: costs folded into the reward, mirror loss as a fixed term.

Reward seen by the learner: ``r + sum_i w_i c_i`` with ``w = ShapingConfig.cost_weights`` (the
energy weight ``mu_e`` is negative, e.g. -0.01). The mirror cost enters the loss as
``MirrorConfig.weight * C2`` (ECO: 0.1) with ``MirrorConfig.mode = 'penalty'``. Loss minimized:
``-mean(min(r A, clip(r) A)) + w_m C2 + c_v L_V - c_H H``.
"""

from __future__ import annotations

import torch

from rl_bridge.algorithms.ppo import PPO


class ShapedPPO(PPO):
    """PPO on a cost-shaped reward with a fixed-weight mirror loss (ECO's PPO baseline)."""

    name = "ppo_shaped"

    def __init__(self, actor_critic, config=None, mirror_obs=None, mirror_action=None, device="cpu"):
        super().__init__(actor_critic, config, mirror_obs, mirror_action, device)
        weights = self.config.shaping.cost_weights
        if len(weights) != self.num_costs:
            raise ValueError(f"ShapingConfig.cost_weights needs one weight per cost "
                             f"({self.num_costs}: {self.config.costs.names}), got {len(weights)}")
        self._weights = torch.tensor(weights, dtype=torch.float32, device=self.device)

    def shape_rewards(self, rewards: torch.Tensor, costs: torch.Tensor) -> torch.Tensor:
        return rewards + costs @ self._weights if self.num_costs else rewards
