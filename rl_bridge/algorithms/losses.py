"""Loss terms shared by the algorithms. Every function returns a quantity to be *minimized*.

Notation: ``r = pi(a|s) / pi_old(a|s)``, ``A`` a reward advantage, ``A_C`` a cost advantage,
``eps`` the clip parameter, ``clip(r) = clamp(r, 1 - eps, 1 + eps)``.
"""

from __future__ import annotations

import torch


def clipped_surrogate_loss(ratio: torch.Tensor, advantages: torch.Tensor, clip: float) -> torch.Tensor:
    """``-mean(min(r A, clip(r) A))``: the negative of PPO's clipped objective ``L_clip``."""
    return -torch.min(ratio * advantages, ratio.clamp(1.0 - clip, 1.0 + clip) * advantages).mean()


def cost_surrogate(ratio: torch.Tensor, cost_advantages: torch.Tensor, clip: float,
                   clipped: bool) -> torch.Tensor:
    """Per-cost surrogate of the cost increase, shape ``(m,)``, for ``cost_advantages`` ``(B, m)``.

    ``clipped=False``: ``mean(r A_C)``; ``clipped=True``: ``mean(max(r A_C, clip(r) A_C))``, the
    pessimistic (upper) bound, which is the clipped objective for a quantity being minimized.
    """
    r = ratio.unsqueeze(-1)
    surr = r * cost_advantages
    if clipped:
        surr = torch.max(surr, r.clamp(1.0 - clip, 1.0 + clip) * cost_advantages)
    return surr.mean(0)


def value_loss(values: torch.Tensor, old_values: torch.Tensor, returns: torch.Tensor, clip: float,
               clipped: bool) -> torch.Tensor:
    """Critic loss ``mean((V - R)^2)``, or with clipping
    ``mean(max((V - R)^2, (V_old + clamp(V - V_old, -eps, eps) - R)^2))``."""
    err = (values - returns).square()
    if clipped:
        v_clipped = old_values + (values - old_values).clamp(-clip, clip)
        err = torch.max(err, (v_clipped - returns).square())
    return err.mean()


def gaussian_kl(mu_old: torch.Tensor, sigma_old: torch.Tensor, mu: torch.Tensor,
                sigma: torch.Tensor) -> torch.Tensor:
    """Mean over the batch of ``KL(pi_old || pi)`` for diagonal Gaussians, summed over action dims::

        KL = sum_j log(sigma_j / sigma_old_j) + (sigma_old_j^2 + (mu_old_j - mu_j)^2) / (2 sigma_j^2) - 1/2
    """
    kl = (torch.log(sigma / sigma_old) + (sigma_old.square() + (mu_old - mu).square())
          / (2.0 * sigma.square()) - 0.5)
    return kl.sum(-1).mean()
