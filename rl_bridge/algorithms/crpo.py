"""CRPO, constraint-rectified policy optimization (Xu, Liang, Lan, ICML 2021), on PPO.

Once per iteration, from the measured ``J_i``: if every ``J_i <= d_i + eta_i`` the iteration is a
reward step, minimizing ``-mean(min(r A_R, clip(r) A_R))``; otherwise one violated constraint ``k``
is drawn uniformly (seeded by ``PPOConfig.seed``) and the iteration minimizes its surrogate ``S_k``
(``mean(r A_Ck)`` or its clipped form, ``C2`` for the mirror constraint).
"""

from __future__ import annotations

import torch

from rl_bridge.algorithms.constrained import ConstrainedPPO
from rl_bridge.algorithms.losses import clipped_surrogate_loss
from rl_bridge.constraints.checks import broadcast

REWARD_STEP = -1


class CRPO(ConstrainedPPO):
    """CRPO: reward step when all constraints hold within tolerance, else a step on one violated cost."""

    name = "crpo"

    def __init__(self, actor_critic, config=None, mirror_obs=None, mirror_action=None, device="cpu"):
        super().__init__(actor_critic, config, mirror_obs, mirror_action, device)
        self.eta = broadcast("CRPOConfig.eta", self.config.crpo.eta, self.num_constraints)
        self.target = REWARD_STEP

    def choose_target(self) -> int:
        """``REWARD_STEP`` (-1) or the index of the violated constraint to reduce."""
        violated = [i for i, (j, d, e) in enumerate(zip(self.constraint_values(), self.limits, self.eta))
                    if j > d + e]
        if not violated:
            return REWARD_STEP
        pick = int(torch.randint(len(violated), (1,), generator=self.generator))
        return violated[pick]

    def before_policy_step(self) -> None:
        self.target = self.choose_target()

    def policy_objective(self, ratio, advantages, cost_advantages, mirror_cost):
        if self.target == REWARD_STEP:
            return clipped_surrogate_loss(ratio, advantages, self.config.ppo.clip_param), {}
        return self.constraint_surrogates(ratio, cost_advantages, mirror_cost)[self.target], {}

    def extra_metrics(self) -> dict[str, float]:
        out = {"crpo/reward_step": float(self.target == REWARD_STEP)}
        out.update({f"crpo/step_on/{n}": float(self.target == i) for i, n in enumerate(self.constraint_names)})
        return out

    def algorithm_state(self) -> dict:
        return {"target": self.target}

    def load_algorithm_state(self, state: dict) -> None:
        self.target = int(state.get("target", REWARD_STEP))
