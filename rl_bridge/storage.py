"""Rollout storage for on-policy learning: transitions, GAE and Monte-Carlo cost returns.

Conventions (shared with the algorithms in :mod:`rl_bridge.algorithms`):

- Tensors are time-major, shape ``(T, N, ...)`` for ``T`` steps of ``N`` parallel environments.
- ``dones[t, n] = 1`` when the episode of env ``n`` ended at step ``t`` for any reason (failure or
  time-out); ``timeouts[t, n] = 1`` marks the subset that ended only because the time limit ran out.
- A time-out is not a terminal state: the reward of that step is bootstrapped with
  ``r_t <- r_t + gamma * V(s_t)``. The post-time-out state is not stored by vectorized simulators, so
  ``V(s_t)`` stands in for ``V(s_{t+1})``; this is the rsl_rl convention.

GAE (Schulman et al. 2016), with ``m_t = 1 - done_t``::

    delta_t = r_t + gamma * m_t * V_{t+1} - V_t          (V_T = value of the last observation)
    A_t     = delta_t + gamma * lam * m_t * A_{t+1}      (A_T = 0)
    R_t     = A_t + V_t                                  (critic target)

Monte-Carlo cost return without a critic, truncated at the end of the rollout::

    G_t = c_t + kappa * m_t * G_{t+1},   G_T = 0

with ``kappa = gamma_c * lam_c``: ``lam_c = 1`` is the plain discounted Monte-Carlo return; the ECO
training code uses the "gamma-lambda" sum with ``gamma_c = 0.999``, ``lam_c = 0.9``, which is GAE with
a zero baseline.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import torch


def _mask_like(mask: torch.Tensor, like: torch.Tensor) -> torch.Tensor:
    """Broadcast a ``(T, N)`` mask against ``(T, N, ...)`` data."""
    return mask.reshape(mask.shape + (1,) * (like.dim() - mask.dim())).to(like.dtype)


def _check_time_major(name: str, x: torch.Tensor, ref: torch.Tensor) -> None:
    if x.shape[:2] != ref.shape[:2]:
        raise ValueError(f"{name} has shape {tuple(x.shape)}; its first two dims must be "
                         f"(T, N) = {tuple(ref.shape[:2])}")


def gae(rewards: torch.Tensor, values: torch.Tensor, dones: torch.Tensor, timeouts: torch.Tensor,
        last_values: torch.Tensor, gamma: float, lam: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Generalized advantage estimates and critic targets.

    Args:
        rewards: ``(T, N)`` or ``(T, N, m)`` per-step rewards (or costs, one column per cost).
        values: critic values ``V(s_t)``, same shape as ``rewards``.
        dones, timeouts: ``(T, N)`` 0/1 flags (see the module docstring).
        last_values: ``V(s_T)`` of the observation after the last step, shape ``rewards.shape[1:]``.
        gamma, lam: discount and GAE lambda, both in [0, 1].

    Returns:
        ``(advantages, returns)``, each shaped like ``rewards``; ``returns = advantages + values``.
    """
    if values.shape != rewards.shape:
        raise ValueError(f"values shape {tuple(values.shape)} != rewards shape {tuple(rewards.shape)}")
    _check_time_major("dones", dones, rewards)
    _check_time_major("timeouts", timeouts, rewards)
    if last_values.shape != rewards.shape[1:]:
        raise ValueError(f"last_values shape {tuple(last_values.shape)} != {tuple(rewards.shape[1:])}")
    not_done = 1.0 - _mask_like(dones, rewards)
    bootstrapped = rewards + gamma * values * _mask_like(timeouts, rewards)
    advantages = torch.zeros_like(rewards)
    next_adv = torch.zeros_like(last_values)
    next_values = last_values
    for t in reversed(range(rewards.shape[0])):
        delta = bootstrapped[t] + gamma * not_done[t] * next_values - values[t]
        next_adv = delta + gamma * lam * not_done[t] * next_adv
        advantages[t] = next_adv
        next_values = values[t]
    return advantages, advantages + values


def discounted_cost_returns(costs: torch.Tensor, dones: torch.Tensor, discount: float) -> torch.Tensor:
    """Monte-Carlo cost-to-go ``G_t = c_t + discount * (1 - done_t) * G_{t+1}``, ``G_T = 0``.

    No bootstrapping at time-outs or at the rollout end (there is no cost critic), so the sum is
    truncated there. ``costs`` is ``(T, N)`` or ``(T, N, m)``; ``dones`` is ``(T, N)``.
    """
    _check_time_major("dones", dones, costs)
    not_done = 1.0 - _mask_like(dones, costs)
    returns = torch.zeros_like(costs)
    running = torch.zeros_like(costs[0])
    for t in reversed(range(costs.shape[0])):
        running = costs[t] + discount * not_done[t] * running
        returns[t] = running
    return returns


class RolloutStorage:
    """Fixed-size buffer of ``num_steps`` transitions from ``num_envs`` environments.

    Holds actor and critic observations, actions, rewards, costs ``(T, N, num_costs)``, done and
    time-out flags, critic values (and cost-critic values when present), and the behaviour policy's
    log-probabilities, means and standard deviations (for the PPO ratio and KL).
    """

    def __init__(self, num_envs: int, num_steps: int, actor_obs_shape: Sequence[int],
                 critic_obs_shape: Sequence[int], action_shape: Sequence[int], num_costs: int = 0,
                 device: str | torch.device = "cpu"):
        for name, v in (("num_envs", num_envs), ("num_steps", num_steps)):
            if int(v) < 1:
                raise ValueError(f"{name} must be >= 1, got {v}")
        if num_costs < 0:
            raise ValueError(f"num_costs must be >= 0, got {num_costs}")
        self.num_envs, self.num_steps, self.num_costs = int(num_envs), int(num_steps), int(num_costs)
        self.device = torch.device(device)
        T, N = self.num_steps, self.num_envs

        def z(*shape):
            return torch.zeros(T, N, *shape, device=self.device)

        self.observations = z(*actor_obs_shape)
        self.critic_observations = z(*critic_obs_shape)
        self.actions = z(*action_shape)
        self.rewards = z()
        self.costs = z(num_costs)
        self.dones = z()
        self.timeouts = z()
        self.values = z()
        self.cost_values = z(num_costs)
        self.actions_log_prob = z()
        self.action_mean = z(*action_shape)
        self.action_sigma = z(*action_shape)
        self.advantages = z()
        self.returns = z()
        self.cost_advantages = z(num_costs)
        self.cost_returns = z(num_costs)
        self.step = 0

    @property
    def full(self) -> bool:
        return self.step >= self.num_steps

    def add(self, *, observations, critic_observations, actions, rewards, costs, dones, timeouts,
            values, actions_log_prob, action_mean, action_sigma, cost_values=None) -> None:
        """Store one step for all envs; ``values`` may be ``(N,)`` or ``(N, 1)``."""
        if self.full:
            raise RuntimeError(f"rollout storage is full ({self.num_steps} steps); call clear() first")
        t = self.step
        self.observations[t].copy_(observations)
        self.critic_observations[t].copy_(critic_observations)
        self.actions[t].copy_(actions)
        self.rewards[t].copy_(rewards.reshape(self.num_envs))
        if self.num_costs:
            self.costs[t].copy_(costs.reshape(self.num_envs, self.num_costs))
            if cost_values is not None:
                self.cost_values[t].copy_(cost_values.reshape(self.num_envs, self.num_costs))
        self.dones[t].copy_(dones.reshape(self.num_envs))
        self.timeouts[t].copy_(timeouts.reshape(self.num_envs))
        self.values[t].copy_(values.reshape(self.num_envs))
        self.actions_log_prob[t].copy_(actions_log_prob.reshape(self.num_envs))
        self.action_mean[t].copy_(action_mean)
        self.action_sigma[t].copy_(action_sigma)
        self.step += 1

    def clear(self) -> None:
        self.step = 0

    def _require_full(self) -> None:
        if not self.full:
            raise RuntimeError(f"rollout holds {self.step} of {self.num_steps} steps; fill it first")

    def compute_returns(self, last_values: torch.Tensor, gamma: float, lam: float) -> None:
        """Reward GAE into ``advantages`` / ``returns`` (``last_values``: ``(N,)`` or ``(N, 1)``)."""
        self._require_full()
        self.advantages, self.returns = gae(self.rewards, self.values, self.dones, self.timeouts,
                                            last_values.reshape(self.num_envs), gamma, lam)

    def compute_cost_returns_gae(self, last_cost_values: torch.Tensor, gamma: float, lam: float) -> None:
        """Cost GAE from the cost critic into ``cost_advantages`` / ``cost_returns``."""
        self._require_full()
        self.cost_advantages, self.cost_returns = gae(
            self.costs, self.cost_values, self.dones, self.timeouts,
            last_cost_values.reshape(self.num_envs, self.num_costs), gamma, lam)

    def compute_cost_returns_monte_carlo(self, gamma: float, lam: float = 1.0) -> None:
        """Truncated Monte-Carlo cost returns (discount ``gamma * lam``); advantages = returns."""
        self._require_full()
        self.cost_returns = discounted_cost_returns(self.costs, self.dones, gamma * lam)
        self.cost_advantages = self.cost_returns.clone()

    def flat(self) -> dict[str, torch.Tensor]:
        """All per-sample tensors with ``(T, N)`` merged into one batch dim of size ``T * N``."""
        names = ("observations", "critic_observations", "actions", "values", "returns", "advantages",
                 "actions_log_prob", "action_mean", "action_sigma", "cost_values", "cost_returns",
                 "cost_advantages")
        return {k: getattr(self, k).flatten(0, 1) for k in names}

    def mini_batch_generator(self, num_mini_batches: int, num_epochs: int,
                             generator: torch.Generator | None = None) -> Iterator[dict[str, torch.Tensor]]:
        """Yield ``num_epochs * num_mini_batches`` shuffled mini-batches (dicts of flat tensors).

        Each epoch is a fresh permutation; a batch size not divisible by ``num_mini_batches`` drops
        the remainder of that permutation.
        """
        batch = self.num_envs * self.num_steps
        if not 1 <= num_mini_batches <= batch:
            raise ValueError(f"num_mini_batches must be in [1, {batch}], got {num_mini_batches}")
        size = batch // num_mini_batches
        data = self.flat()
        for _ in range(num_epochs):
            perm = torch.randperm(batch, generator=generator).to(self.device)
            for i in range(num_mini_batches):
                idx = perm[i * size:(i + 1) * size]
                yield {k: v[idx] for k, v in data.items()}
