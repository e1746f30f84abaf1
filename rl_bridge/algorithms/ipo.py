"""IPO, interior-point policy optimization (Liu, Ding, Liu, AAAI 2020), and ECO's code variant.

Both add fixed-coefficient cost surrogates to the clipped reward loss; minimized on each mini-batch::

    -mean(min(r A_R, clip(r) A_R)) + sum_i c_i S_i

with the coefficient ``c_i`` computed once per iteration from the measured ``J_i`` (no gradient):

- ``ipo``: the gradient of the barrier ``-kappa log(d - J)`` (``kappa = 1/t``), i.e.
  ``c = min(c_max, kappa / (d - J))`` while feasible (``J < d``) and ``c = c_max`` when infeasible;
- ``ipo_eco``: ``c = min(c_max, max(0, kappa / (J - d)))`` as in the ECO training code: zero while
  feasible, largest just past the limit, decaying with the violation (a different algorithm).

``kappa`` is ``IPOConfig.kappa`` (per constraint), ``c_max`` is ``IPOConfig.max_coef``.
"""

from __future__ import annotations

import torch

from rl_bridge.algorithms.constrained import ConstrainedPPO
from rl_bridge.algorithms.losses import clipped_surrogate_loss
from rl_bridge.constraints.checks import broadcast


def ipo_barrier_coefficient(j: float, d: float, kappa: float, max_coef: float) -> float:
    """Log-barrier penalty coefficient ``kappa / (d - J)``, capped; the cap when ``J >= d``."""
    return max_coef if j >= d else min(max_coef, kappa / (d - j))


def ipo_eco_coefficient(j: float, d: float, kappa: float, max_coef: float) -> float:
    """ECO-code coefficient ``max(0, kappa / (J - d))``, capped; the cap at ``J == d``."""
    if j == d:
        return max_coef
    return min(max_coef, max(0.0, kappa / (j - d)))


class IPO(ConstrainedPPO):
    """IPO: log-barrier on each constraint, applied as a capped penalty coefficient."""

    name = "ipo"

    def __init__(self, actor_critic, config=None, mirror_obs=None, mirror_action=None, device="cpu"):
        super().__init__(actor_critic, config, mirror_obs, mirror_action, device)
        self.kappa = broadcast("IPOConfig.kappa", self.config.ipo.kappa, self.num_constraints)
        self.coefficients = [0.0] * self.num_constraints

    @staticmethod
    def coefficient(j: float, d: float, kappa: float, max_coef: float) -> float:
        return ipo_barrier_coefficient(j, d, kappa, max_coef)

    def before_policy_step(self) -> None:
        self.coefficients = [self.coefficient(j, d, k, self.config.ipo.max_coef)
                             for j, d, k in zip(self.constraint_values(), self.limits, self.kappa)]

    def policy_objective(self, ratio, advantages, cost_advantages, mirror_cost):
        reward_loss = clipped_surrogate_loss(ratio, advantages, self.config.ppo.clip_param)
        surr = self.constraint_surrogates(ratio, cost_advantages, mirror_cost)
        coef = torch.tensor(self.coefficients, dtype=surr.dtype, device=surr.device)
        penalty = (coef * surr).sum()
        info = {"loss/reward_surrogate": float(reward_loss.detach()), "loss/penalty": float(penalty.detach())}
        return reward_loss + penalty, info

    def extra_metrics(self) -> dict[str, float]:
        return {f"coef/{n}": c for n, c in zip(self.constraint_names, self.coefficients)}


class IPOECO(IPO):
    """ECO-code IPO variant: coefficient ``kappa / (J - d)`` clamped at 0 (zero while feasible)."""

    name = "ipo_eco"

    @staticmethod
    def coefficient(j: float, d: float, kappa: float, max_coef: float) -> float:
        return ipo_eco_coefficient(j, d, kappa, max_coef)
