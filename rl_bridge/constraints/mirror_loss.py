"""Mirror-symmetry cost of a policy (ECO's reference-motion constraint C2, after Yu et al. 2018).

    C2 = mean_batch || sg(pi(s)) - Psi_a(pi(Psi_o(s))) ||^2

on the deterministic action ``pi(s)`` (the actor mean); ``sg`` stops the gradient, so the policy is
pulled only through the mirrored branch. ``Psi_o`` / ``Psi_a`` are the observation and action mirror
maps, supplied as callables. The squared norm sums over action components (``reduction='sum'``, as
in the paper's equation); ``reduction='mean'`` averages them instead (an MSE), which rescales the
value by ``1 / num_actions`` and so changes what a threshold such as 0.05 means.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from rl_bridge.constraints.checks import check_choice, check_range

MIRROR_MODES = ("off", "constraint", "penalty")
MIRROR_REDUCTIONS = ("sum", "mean")


@dataclass
class MirrorConfig:
    """How the mirror cost enters the policy loss.

    Attributes:
        mode: ``'off'``; ``'constraint'`` (a constraint ``C2 <= limit`` handled by the algorithm: a
            Lagrange multiplier, a P3O/IPO penalty or a CRPO step); ``'penalty'`` (fixed-weight term
            ``weight * C2`` added to the loss, the reward-shaped PPO baseline's 0.1).
        limit: threshold b2 (ECO: 0.05), >= 0.
        weight: fixed weight for ``mode='penalty'``, >= 0.
        reduction: ``'sum'`` over action components (squared norm) or ``'mean'``.
    """

    mode: str = "off"
    limit: float = 0.05
    weight: float = 0.1
    reduction: str = "sum"

    def __post_init__(self):
        check_choice("MirrorConfig.mode", self.mode, MIRROR_MODES)
        check_range("MirrorConfig.limit", self.limit, 0.0)
        check_range("MirrorConfig.weight", self.weight, 0.0)
        check_choice("MirrorConfig.reduction", self.reduction, MIRROR_REDUCTIONS)


class MirrorLoss:
    """Callable ``(actor, obs) -> C2`` (a scalar tensor with gradient through the mirrored branch).

    Args:
        mirror_obs: ``Psi_o``, maps a batch of actor observations ``(B, n_obs)`` to mirrored ones.
        mirror_action: ``Psi_a``, maps a batch of actions ``(B, n_act)`` to mirrored ones.
        config: mode, limit, weight and reduction.
    """

    def __init__(self, mirror_obs: Callable[[torch.Tensor], torch.Tensor],
                 mirror_action: Callable[[torch.Tensor], torch.Tensor], config: MirrorConfig | None = None):
        if not callable(mirror_obs) or not callable(mirror_action):
            raise TypeError("mirror_obs and mirror_action must be callables (tensor -> tensor)")
        self.mirror_obs, self.mirror_action = mirror_obs, mirror_action
        self.config = config or MirrorConfig(mode="constraint")

    @property
    def active(self) -> bool:
        return self.config.mode != "off"

    def __call__(self, actor: Callable[[torch.Tensor], torch.Tensor], obs: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            target = actor(obs)
        mirrored_obs = self.mirror_obs(obs)
        if mirrored_obs.shape != obs.shape:
            raise ValueError(f"mirror_obs changed the shape {tuple(obs.shape)} -> {tuple(mirrored_obs.shape)}")
        mirrored_action = self.mirror_action(actor(mirrored_obs))
        if mirrored_action.shape != target.shape:
            raise ValueError(f"mirror_action returned shape {tuple(mirrored_action.shape)}, "
                             f"expected {tuple(target.shape)}")
        sq = (target - mirrored_action).square()
        per_sample = sq.sum(-1) if self.config.reduction == "sum" else sq.mean(-1)
        return per_sample.mean()

    def evaluate(self, actor: Callable[[torch.Tensor], torch.Tensor], obs: torch.Tensor,
                 chunk: int = 65536) -> float:
        """``C2`` over a large batch without gradients, in chunks (for the measured ``J_C2``)."""
        if obs.shape[0] == 0:
            raise ValueError("cannot evaluate the mirror cost on an empty batch")
        total = 0.0
        with torch.no_grad():
            for start in range(0, obs.shape[0], chunk):
                part = obs[start:start + chunk]
                total += float(self(actor, part)) * part.shape[0]
        return total / obs.shape[0]
