"""Constraint values ``J_C`` from completed episodes, and cost-advantage normalization.

Estimates of ``J_C`` (one per cost column), averaged over the last ``window`` completed episodes:

- ``episodic_sum``:  ``sum_t c_t`` per episode (ECO code: undiscounted sum over a 24 s episode).
- ``per_step``:      ``(1/T) sum_t c_t`` per episode, i.e. length-normalized (paper eq. 6). Early
  termination cannot make an episode look cheap under this estimate.
- ``discounted``:    ``sum_t gamma_c^t c_t`` per episode (paper eq. 5 / 15).

Before any episode has finished, the running (partial) values of the episodes in progress are used;
they under-estimate sums, so the first multiplier steps err on the lenient side.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from rl_bridge.constraints.checks import check_choice, check_range

COST_ADVANTAGES = ("monte_carlo", "critic")
COST_NORMALIZATIONS = ("none", "centre", "standardize")
COST_ESTIMATES = ("episodic_sum", "per_step", "discounted")
COST_SURROGATES = ("unclipped", "clipped")


@dataclass
class CostConfig:
    """The environment costs (columns of ``costs``) and how they are turned into constraints.

    Attributes:
        names: one name per cost column, e.g. ``('energy',)``; used in logged metrics.
        limits: threshold ``d_i`` per cost, in the units of the chosen ``estimate``.
        advantage: ``'monte_carlo'`` (paper: no cost critic) or ``'critic'`` (cost critic + GAE).
        gamma_c, lam_c: cost discount and lambda in [0, 1] (ECO code: 0.999, 0.9). Monte-Carlo
            returns use the discount ``gamma_c * lam_c``.
        normalization: cost advantages ``'none'``, ``'centre'`` (minus batch mean) or
            ``'standardize'`` (minus mean, over std), per cost column over the whole rollout.
        estimate: ``J_C`` estimator, see the module docstring.
        window: number of completed episodes averaged in ``J_C``, >= 1.
        value_loss_coef: weight of the cost critic loss (only with ``advantage='critic'``), >= 0.
        surrogate: cost surrogate used by PPO-Lag, IPO and CRPO: ``'unclipped'``
            ``mean(r A_C)`` (ECO form) or ``'clipped'`` ``mean(max(r A_C, clip(r) A_C))``.
    """

    names: tuple[str, ...] = ()
    limits: tuple[float, ...] = ()
    advantage: str = "monte_carlo"
    gamma_c: float = 0.999
    lam_c: float = 0.9
    normalization: str = "standardize"
    estimate: str = "per_step"
    window: int = 100
    value_loss_coef: float = 1.0
    surrogate: str = "unclipped"

    def __post_init__(self):
        self.names = tuple(self.names)
        self.limits = tuple(float(v) for v in self.limits)
        if len(self.names) != len(self.limits):
            raise ValueError(f"CostConfig.names ({len(self.names)}) and CostConfig.limits "
                             f"({len(self.limits)}) must have one entry per cost")
        if len(set(self.names)) != len(self.names):
            raise ValueError(f"CostConfig.names must be unique, got {self.names}")
        for i, d in enumerate(self.limits):
            check_range(f"CostConfig.limits[{i}]", d)
        check_choice("CostConfig.advantage", self.advantage, COST_ADVANTAGES)
        check_range("CostConfig.gamma_c", self.gamma_c, 0.0, 1.0)
        check_range("CostConfig.lam_c", self.lam_c, 0.0, 1.0)
        check_choice("CostConfig.normalization", self.normalization, COST_NORMALIZATIONS)
        check_choice("CostConfig.estimate", self.estimate, COST_ESTIMATES)
        if isinstance(self.window, bool) or not isinstance(self.window, int) or self.window < 1:
            raise ValueError(f"CostConfig.window must be an integer >= 1, got {self.window!r}")
        check_range("CostConfig.value_loss_coef", self.value_loss_coef, 0.0)
        check_choice("CostConfig.surrogate", self.surrogate, COST_SURROGATES)

    @property
    def num_costs(self) -> int:
        return len(self.names)


def normalize_cost_advantages(adv: torch.Tensor, mode: str, eps: float = 1e-8) -> torch.Tensor:
    """Normalize ``adv`` ``(..., m)`` per cost column over all leading dims.

    ``none``: unchanged; ``centre``: ``A - mean(A)``; ``standardize``: ``(A - mean(A)) / (std(A) + eps)``
    (unbiased std, as ``torch.std``).
    """
    check_choice("cost normalization", mode, COST_NORMALIZATIONS)
    if mode == "none" or adv.numel() == 0:
        return adv
    flat = adv.reshape(-1, adv.shape[-1])
    centred = flat - flat.mean(0)
    if mode == "standardize":
        centred = centred / (flat.std(0) + eps)
    return centred.reshape(adv.shape)


class EpisodeCostTracker:
    """Per-env running cost sums and a ring buffer of the last ``window`` completed episodes.

    Args:
        num_envs, num_costs: batch size and number of cost columns.
        gamma_c: discount of the ``discounted`` estimate, in [0, 1].
        window: completed episodes averaged in :meth:`estimate`, >= 1.
    """

    def __init__(self, num_envs: int, num_costs: int, gamma_c: float = 0.999, window: int = 100,
                 device: str | torch.device = "cpu"):
        if num_envs < 1 or num_costs < 0:
            raise ValueError(f"EpisodeCostTracker needs num_envs >= 1 and num_costs >= 0, got "
                             f"{num_envs}, {num_costs}")
        check_range("EpisodeCostTracker.gamma_c", gamma_c, 0.0, 1.0)
        if window < 1:
            raise ValueError(f"EpisodeCostTracker.window must be >= 1, got {window}")
        self.num_envs, self.num_costs, self.gamma_c, self.window = num_envs, num_costs, gamma_c, window
        self.device = torch.device(device)
        self.reset()

    def reset(self) -> None:
        n, m = self.num_envs, self.num_costs
        self._sum = torch.zeros(n, m, device=self.device)
        self._discounted = torch.zeros(n, m, device=self.device)
        self._discount_now = torch.ones(n, 1, device=self.device)
        self._length = torch.zeros(n, 1, device=self.device)
        # one row of completed-episode values per estimate mode, in COST_ESTIMATES order
        self._completed = torch.zeros(len(COST_ESTIMATES), self.window, m, device=self.device)
        self._next = 0
        self._filled = 0

    def step(self, costs: torch.Tensor, dones: torch.Tensor) -> None:
        """Accumulate one step of ``costs`` ``(N, m)``; close the episodes flagged in ``dones``."""
        costs = costs.reshape(self.num_envs, self.num_costs).to(self._sum)
        self._sum += costs
        self._discounted += self._discount_now * costs
        self._discount_now *= self.gamma_c
        self._length += 1
        ended = dones.reshape(-1).bool().nonzero().flatten()
        k = int(ended.numel())
        if k == 0:
            return
        values = torch.stack([self._sum[ended], self._sum[ended] / self._length[ended],
                              self._discounted[ended]])
        if k > self.window:
            values, k = values[:, -self.window:], self.window
        rows = (self._next + torch.arange(k, device=self.device)) % self.window
        self._completed[:, rows] = values
        self._next = (self._next + k) % self.window
        self._filled = min(self.window, self._filled + k)
        self._sum[ended] = 0.0
        self._discounted[ended] = 0.0
        self._discount_now[ended] = 1.0
        self._length[ended] = 0.0

    def num_completed(self) -> int:
        """Completed episodes held (at most ``window``)."""
        return self._filled

    def completed(self, mode: str) -> torch.Tensor:
        """The held completed-episode values ``(num_completed, m)`` for ``mode`` (ring order)."""
        check_choice("cost estimate", mode, COST_ESTIMATES)
        return self._completed[COST_ESTIMATES.index(mode), :self._filled]

    def estimate(self, mode: str) -> torch.Tensor:
        """``J_C`` per cost, shape ``(m,)``, by ``mode`` (see the module docstring)."""
        done = self.completed(mode)
        if self._filled:
            return done.mean(0)
        if mode == "episodic_sum":
            return self._sum.mean(0)
        if mode == "discounted":
            return self._discounted.mean(0)
        return (self._sum / self._length.clamp_min(1.0)).mean(0)

    def state_dict(self) -> dict:
        return {"sum": self._sum.clone(), "discounted": self._discounted.clone(),
                "discount_now": self._discount_now.clone(), "length": self._length.clone(),
                "completed": self._completed.clone(), "next": self._next, "filled": self._filled}

    def load_state_dict(self, state: dict) -> None:
        if state["sum"].shape != self._sum.shape or state["completed"].shape != self._completed.shape:
            raise ValueError(f"cost tracker state is for {tuple(state['sum'].shape)} envs x costs and "
                             f"window {state['completed'].shape[1]}; this tracker has "
                             f"{tuple(self._sum.shape)} and window {self.window}")
        self._sum.copy_(state["sum"])
        self._discounted.copy_(state["discounted"])
        self._discount_now.copy_(state["discount_now"])
        self._length.copy_(state["length"])
        self._completed.copy_(state["completed"])
        self._next, self._filled = int(state["next"]), int(state["filled"])
