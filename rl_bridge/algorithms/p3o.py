"""P3O, penalized PPO (Zhang et al., IJCAI 2022), in the paper's and in the common form.

Loss minimized on each mini-batch, ``kappa_i`` fixed (``P3OConfig.kappa``)::

    -mean(min(r A_R, clip(r) A_R)) + sum_i kappa_i max(0, S_i + s (J_i - d_i))

- ``variant='paper'``: ``S_i = mean(max(r A_Ci, clip(r) A_Ci))`` and ``s = 1 - gamma_c``;
- ``variant='common'`` (as in widely used implementations): ``S_i = mean(r A_Ci)`` and ``s = 1``.

For the mirror constraint ``S = C2`` is already the constraint value, so its term is
``kappa_m max(0, C2 - d_m)`` in both variants. N-P3O's cost-advantage standardization is
``CostConfig.normalization='standardize'``.
"""

from __future__ import annotations

import torch

from rl_bridge.algorithms.constrained import ConstrainedPPO
from rl_bridge.algorithms.losses import clipped_surrogate_loss
from rl_bridge.constraints.checks import broadcast


class P3O(ConstrainedPPO):
    """P3O: clipped reward surrogate plus ReLU exact penalties on the cost surrogates."""

    name = "p3o"

    def __init__(self, actor_critic, config=None, mirror_obs=None, mirror_action=None, device="cpu"):
        super().__init__(actor_critic, config, mirror_obs, mirror_action, device)
        self.kappa = broadcast("P3OConfig.kappa", self.config.p3o.kappa, self.num_constraints)

    def policy_objective(self, ratio, advantages, cost_advantages, mirror_cost):
        cfg = self.config
        paper = cfg.p3o.variant == "paper"
        reward_loss = clipped_surrogate_loss(ratio, advantages, cfg.ppo.clip_param)
        surr = self.constraint_surrogates(ratio, cost_advantages, mirror_cost, clipped=paper)
        s = (1.0 - cfg.costs.gamma_c) if paper else 1.0
        shift = [s * (j - d) for j, d in zip(self.constraint_values()[:self.num_costs], self.limits)]
        if self.mirror_is_constraint:
            shift.append(-self.limits[-1])  # C2 is itself the constraint value: only subtract the limit
        shift = torch.tensor(shift, dtype=surr.dtype, device=surr.device)
        kappa = torch.tensor(self.kappa, dtype=surr.dtype, device=surr.device)
        penalty = (kappa * torch.relu(surr + shift)).sum()
        info = {"loss/reward_surrogate": float(reward_loss.detach()), "loss/penalty": float(penalty.detach())}
        return reward_loss + penalty, info

    def extra_metrics(self) -> dict[str, float]:
        return {f"kappa/{n}": k for n, k in zip(self.constraint_names, self.kappa)}
