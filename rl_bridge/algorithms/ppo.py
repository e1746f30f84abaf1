"""PPO with GAE (the base of every algorithm here) and the runner-facing interface.

Per iteration the runner calls::

    actions = alg.act(obs, critic_obs)                       # for num_steps steps
    alg.process_env_step(rewards, costs, dones, timeouts)    # costs: (N, num_costs) or None
    alg.compute_returns(last_critic_obs)
    metrics = alg.update()                                   # dict of floats

Loss minimized by plain PPO on each mini-batch::

    -mean(min(r A, clip(r) A)) + c_v L_V - c_H H [+ w_m C2 with the mirror cost as a fixed penalty]
        [+ w_k L_BC, the decaying behaviour-cloning term of a warm start]

During a warm start's critic warm-up only ``c_v L_V`` (and the cost critic's loss) is minimized
(:mod:`rl_bridge.algorithms.warm_start`).

with ``L_V`` the (clipped) critic loss and ``H`` the policy entropy. Subclasses replace the policy
term (:meth:`PPO.policy_objective`) and use the hooks :meth:`PPO.before_policy_step` /
:meth:`PPO.after_policy_step`, called once per update with the measured constraint values.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable

import torch
from torch import nn

from rl_bridge.algorithms.config import AlgorithmConfig
from rl_bridge.algorithms.losses import clipped_surrogate_loss, gaussian_kl, value_loss
from rl_bridge.algorithms.warm_start import WarmStart
from rl_bridge.constraints.cost_estimators import EpisodeCostTracker, normalize_cost_advantages
from rl_bridge.constraints.mirror_loss import MirrorLoss
from rl_bridge.storage import RolloutStorage

MIRROR_NAME = "mirror"


class PPO:
    """Proximal policy optimization (clipped surrogate, GAE, optional adaptive learning rate).

    Args:
        actor_critic: an :class:`rl_bridge.networks.ActorCritic` (or anything with its interface).
        config: the :class:`AlgorithmConfig`; defaults to ``AlgorithmConfig()``.
        mirror_obs, mirror_action: the mirror maps ``Psi_o`` and ``Psi_a``; required when
            ``config.mirror.mode != 'off'``.
        device: torch device for the network, storage and losses.
    """

    name = "ppo"
    uses_cost_advantages = False
    allowed_mirror_modes = ("off", "penalty")

    def __init__(self, actor_critic: nn.Module, config: AlgorithmConfig | None = None,
                 mirror_obs: Callable | None = None, mirror_action: Callable | None = None,
                 device: str | torch.device = "cpu"):
        self.config = config if config is not None else AlgorithmConfig()
        if not isinstance(self.config, AlgorithmConfig):
            raise TypeError(f"config must be an AlgorithmConfig, got {type(self.config).__name__}")
        cfg = self.config
        self.device = torch.device(device)
        self.actor_critic = actor_critic.to(self.device)
        self.num_costs = cfg.costs.num_costs
        if MIRROR_NAME in cfg.costs.names:
            raise ValueError(f"CostConfig.names may not contain {MIRROR_NAME!r}; that name is the mirror cost's")
        if cfg.mirror.mode not in self.allowed_mirror_modes:
            raise ValueError(f"{self.name} supports MirrorConfig.mode in {self.allowed_mirror_modes}, "
                             f"got {cfg.mirror.mode!r}")
        self.mirror: MirrorLoss | None = None
        if cfg.mirror.mode != "off":
            if mirror_obs is None or mirror_action is None:
                raise ValueError(f"MirrorConfig.mode={cfg.mirror.mode!r} needs mirror_obs and mirror_action")
            self.mirror = MirrorLoss(mirror_obs, mirror_action, cfg.mirror)
        self.use_cost_critic = self.uses_cost_advantages and cfg.costs.advantage == "critic"
        if self.use_cost_critic and getattr(actor_critic, "num_costs", 0) != self.num_costs:
            raise ValueError(f"CostConfig.advantage='critic' needs an ActorCritic with num_costs="
                             f"{self.num_costs}, got {getattr(actor_critic, 'num_costs', 0)}")
        self.warm_start = WarmStart(self.actor_critic.actor, cfg.warm_start)
        self.learning_rate = cfg.ppo.learning_rate
        self.optimizer = torch.optim.Adam(self.actor_critic.parameters(), lr=self.learning_rate)
        self.generator = torch.Generator().manual_seed(cfg.ppo.seed)
        self.storage: RolloutStorage | None = None
        self.cost_tracker: EpisodeCostTracker | None = None
        self._pending: dict | None = None
        self._returns_ready = False
        self.iteration = 0
        self.measured: dict[str, float] = {}

    # ----------------------------------------------------------------------------------- set-up
    def init_storage(self, num_envs: int, num_steps: int, actor_obs_shape, critic_obs_shape,
                     action_shape) -> None:
        """Allocate the rollout buffer and the per-env episode cost tracker."""
        self.storage = RolloutStorage(num_envs, num_steps, tuple(actor_obs_shape), tuple(critic_obs_shape),
                                      tuple(action_shape), self.num_costs, self.device)
        self.cost_tracker = EpisodeCostTracker(num_envs, self.num_costs, self.config.costs.gamma_c,
                                               self.config.costs.window, self.device)

    def variant(self) -> dict:
        """What this run is: the algorithm's name, its summary line and the full config."""
        doc = (type(self).__doc__ or "").strip().splitlines()
        return {"algorithm": self.name, "summary": doc[0] if doc else "", "config": self.config.to_dict()}

    def train_mode(self) -> None:
        self.actor_critic.train()

    def test_mode(self) -> None:
        self.actor_critic.eval()

    # ------------------------------------------------------------------------------- collection
    def _require_storage(self) -> RolloutStorage:
        if self.storage is None:
            raise RuntimeError("call init_storage(...) before collecting a rollout")
        return self.storage

    def act(self, obs: torch.Tensor, critic_obs: torch.Tensor) -> torch.Tensor:
        """Sample actions ``(N, num_actions)`` and remember what the update needs from this step."""
        self._require_storage()
        with torch.no_grad():
            dist = self.actor_critic.distribution(obs)
            actions = dist.sample()
            # copies: vectorized envs often overwrite their observation buffers in place on step()
            self._pending = {
                "observations": obs.clone(), "critic_observations": critic_obs.clone(), "actions": actions,
                "values": self.actor_critic.evaluate(critic_obs),
                "actions_log_prob": dist.log_prob(actions).sum(-1),
                "action_mean": dist.mean, "action_sigma": dist.stddev,
                "cost_values": self.actor_critic.evaluate_cost(critic_obs) if self.use_cost_critic else None,
            }
        return actions

    def shape_rewards(self, rewards: torch.Tensor, costs: torch.Tensor) -> torch.Tensor:
        """The reward the learner sees; plain PPO leaves it unchanged."""
        return rewards

    def process_env_step(self, rewards: torch.Tensor, costs: torch.Tensor | None, dones: torch.Tensor,
                         timeouts: torch.Tensor) -> None:
        """Store the step started by :meth:`act`.

        Args:
            rewards: ``(N,)``; costs: ``(N, num_costs)`` (None allowed when there are no costs);
            dones: ``(N,)`` episode ended (any reason); timeouts: ``(N,)`` ended by the time limit.
        """
        storage = self._require_storage()
        if self._pending is None:
            raise RuntimeError("process_env_step() called without a preceding act()")
        n = storage.num_envs
        if costs is None:
            if self.num_costs:
                raise ValueError(f"costs missing: this algorithm expects (N, {self.num_costs}) costs")
            costs = torch.zeros(n, 0, device=self.device)
        costs = costs.to(self.device, torch.float32)
        if costs.shape != (n, self.num_costs):
            raise ValueError(f"costs must have shape ({n}, {self.num_costs}), got {tuple(costs.shape)}")
        rewards = rewards.to(self.device, torch.float32).reshape(n)
        dones = dones.to(self.device, torch.float32).reshape(n)
        timeouts = timeouts.to(self.device, torch.float32).reshape(n)
        self.cost_tracker.step(costs, dones)
        storage.add(rewards=self.shape_rewards(rewards, costs), costs=costs, dones=dones, timeouts=timeouts,
                    **self._pending)
        self._pending = None

    def compute_returns(self, last_critic_obs: torch.Tensor) -> None:
        """Reward GAE (standardized if configured) and, for constrained algorithms, cost advantages."""
        storage = self._require_storage()
        cfg = self.config
        with torch.no_grad():
            storage.compute_returns(self.actor_critic.evaluate(last_critic_obs), cfg.ppo.gamma, cfg.ppo.lam)
            if cfg.ppo.normalize_advantage:
                adv = storage.advantages
                storage.advantages = (adv - adv.mean()) / (adv.std() + 1e-8)
            if self.uses_cost_advantages and self.num_costs:
                if self.use_cost_critic:
                    storage.compute_cost_returns_gae(self.actor_critic.evaluate_cost(last_critic_obs),
                                                     cfg.costs.gamma_c, cfg.costs.lam_c)
                else:
                    storage.compute_cost_returns_monte_carlo(cfg.costs.gamma_c, cfg.costs.lam_c)
                storage.cost_advantages = normalize_cost_advantages(storage.cost_advantages,
                                                                    cfg.costs.normalization)
        self._returns_ready = True

    # ----------------------------------------------------------------------------------- update
    def measure_constraints(self) -> dict[str, float]:
        """``J`` per environment cost (by ``CostConfig.estimate``) and the mirror cost on the rollout."""
        storage = self._require_storage()
        measured = {}
        if self.num_costs:
            est = self.cost_tracker.estimate(self.config.costs.estimate)
            measured.update({name: float(v) for name, v in zip(self.config.costs.names, est)})
        if self.mirror is not None:
            measured[MIRROR_NAME] = self.mirror.evaluate(self.actor_critic.act_inference,
                                                         storage.observations.flatten(0, 1))
        return measured

    def before_policy_step(self) -> None:
        """Hook called after :attr:`measured` is set and before the mini-batch loop."""

    def after_policy_step(self) -> None:
        """Hook called after the mini-batch loop."""

    def policy_objective(self, ratio: torch.Tensor, advantages: torch.Tensor,
                         cost_advantages: torch.Tensor, mirror_cost: torch.Tensor | None
                         ) -> tuple[torch.Tensor, dict[str, float]]:
        """Policy loss to minimize: ``-mean(min(r A, clip(r) A))``; no extra metrics."""
        return clipped_surrogate_loss(ratio, advantages, self.config.ppo.clip_param), {}

    def _adapt_learning_rate(self, kl: float) -> None:
        p = self.config.ppo
        if kl > 2.0 * p.desired_kl:
            self.learning_rate = max(p.min_lr, self.learning_rate / 1.5)
        elif 0.0 < kl < 0.5 * p.desired_kl:
            self.learning_rate = min(p.max_lr, self.learning_rate * 1.5)
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate

    def _policy_loss(self, batch: dict, adapt_lr: bool = True):
        """The policy part of one mini-batch's loss: (objective [+ mirror penalty], entropy, KL to the
        rollout's policy, the batch mirror cost or None, the objective's metrics, the action mean);
        ``adapt_lr``: let the adaptive schedule see this batch's KL."""
        p = self.config.ppo
        dist = self.actor_critic.distribution(batch["observations"])
        log_prob = dist.log_prob(batch["actions"]).sum(-1)
        entropy = dist.entropy().sum(-1).mean()
        with torch.no_grad():
            kl = float(gaussian_kl(batch["action_mean"], batch["action_sigma"], dist.mean, dist.stddev))
        if p.schedule == "adaptive" and adapt_lr:
            self._adapt_learning_rate(kl)
        ratio = torch.exp(log_prob - batch["actions_log_prob"])
        mirror_cost = (self.mirror(self.actor_critic.act_inference, batch["observations"])
                       if self.mirror is not None else None)
        policy_loss, info = self.policy_objective(ratio, batch["advantages"], batch["cost_advantages"],
                                                  mirror_cost)
        if mirror_cost is not None and self.config.mirror.mode == "penalty":
            policy_loss = policy_loss + self.config.mirror.weight * mirror_cost
        return policy_loss, entropy, kl, mirror_cost, info, dist.mean

    def update(self) -> dict[str, float]:
        """One learning iteration over the stored rollout; returns averaged metrics.

        Keys: ``loss/policy``, ``loss/value``, ``loss/cost_value`` (cost critic only), ``entropy``,
        ``kl``, ``learning_rate``, ``action_std``, ``mirror_cost`` (mirror active), ``J/<name>`` and
        ``limit/<name>`` per measured constraint, plus the algorithm's own (``lambda/<name>``, ...).
        """
        if not self._returns_ready:
            raise RuntimeError("call compute_returns(last_critic_obs) after a full rollout, before update()")
        storage = self._require_storage()
        p = self.config.ppo
        self.measured = self.measure_constraints()
        # a warm start's critic warm-up: only the critics learn; multipliers and the learning rate
        # schedule wait for the first policy step (the frozen actor's KL is zero)
        critic_only = self.warm_start.critic_only(self.iteration)
        bc_weight = self.warm_start.bc_weight(self.iteration)
        if not critic_only:
            self.before_policy_step()
        sums: dict[str, float] = defaultdict(float)
        count = 0
        for batch in storage.mini_batch_generator(p.num_mini_batches, p.num_learning_epochs, self.generator):
            # in the warm-up the policy terms are evaluated for the metrics only, without gradient
            with torch.set_grad_enabled(not critic_only):
                policy_loss, entropy, kl, mirror_cost, info, mean = self._policy_loss(batch, adapt_lr=not critic_only)
                bc = (self.warm_start.bc_loss(mean, batch["observations"])
                      if self.warm_start.reference is not None else None)
            values = self.actor_critic.evaluate(batch["critic_observations"]).reshape(-1)
            v_loss = value_loss(values, batch["values"], batch["returns"], p.clip_param,
                                p.use_clipped_value_loss)
            if critic_only:
                loss = p.value_loss_coef * v_loss
            else:
                loss = policy_loss + p.value_loss_coef * v_loss - p.entropy_coef * entropy
            if self.use_cost_critic:
                cost_values = self.actor_critic.evaluate_cost(batch["critic_observations"])
                cv_loss = value_loss(cost_values, batch["cost_values"], batch["cost_returns"], p.clip_param,
                                     p.use_clipped_value_loss)
                loss = loss + self.config.costs.value_loss_coef * cv_loss
                sums["loss/cost_value"] += float(cv_loss.detach())
            if bc is not None:
                if bc_weight > 0.0:
                    loss = loss + bc_weight * bc
                sums["loss/bc"] += float(bc.detach())
            self.optimizer.zero_grad()
            loss.backward()
            nn.utils.clip_grad_norm_(self.actor_critic.parameters(), p.max_grad_norm)
            self.optimizer.step()
            sums["loss/policy"] += float(policy_loss.detach())
            sums["loss/value"] += float(v_loss.detach())
            sums["entropy"] += float(entropy.detach())
            sums["kl"] += kl
            if mirror_cost is not None:
                sums["mirror_cost"] += float(mirror_cost.detach())
            for k, v in info.items():
                sums[k] += float(v)
            count += 1
        if not critic_only:
            self.after_policy_step()
        storage.clear()
        self._returns_ready = False
        self.iteration += 1
        metrics = {k: v / count for k, v in sums.items()}
        metrics["learning_rate"] = self.learning_rate
        metrics["bc_weight"] = bc_weight
        metrics["critic_only"] = float(critic_only)
        metrics["action_std"] = float(self.actor_critic.std.detach().mean())
        limits = dict(zip(self.config.costs.names, self.config.costs.limits))
        if self.mirror is not None:
            limits[MIRROR_NAME] = self.config.mirror.limit
        for name, value in self.measured.items():
            metrics[f"J/{name}"] = value
            metrics[f"limit/{name}"] = limits[name]
        metrics.update(self.extra_metrics())
        return metrics

    def extra_metrics(self) -> dict[str, float]:
        """Per-iteration state of the algorithm (multipliers, coefficients, chosen step)."""
        return {}

    # ------------------------------------------------------------------------------ checkpoints
    def algorithm_state(self) -> dict:
        """Algorithm-specific state (multipliers ...) saved in checkpoints."""
        return {}

    def load_algorithm_state(self, state: dict) -> None:
        pass

    def state_dict(self) -> dict:
        """Checkpoint dict; ``model_state_dict`` uses the rsl_rl / ECO key layout."""
        return {
            "algorithm": self.name,
            "variant": self.variant(),
            "model_state_dict": self.actor_critic.state_dict(),
            "architecture": (self.actor_critic.architecture()
                             if hasattr(self.actor_critic, "architecture") else None),
            "optimizer_state_dict": self.optimizer.state_dict(),
            "learning_rate": self.learning_rate,
            "iteration": self.iteration,
            "generator_state": self.generator.get_state(),
            "cost_tracker": self.cost_tracker.state_dict() if self.cost_tracker is not None else None,
            "algorithm_state": self.algorithm_state(),
            "warm_start": self.warm_start.state_dict(),
        }

    def load_state_dict(self, state: dict, load_optimizer: bool = True) -> None:
        """Restore a :meth:`state_dict`. The episode cost tracker is restored only if
        :meth:`init_storage` was called first (resuming training); the rest always is."""
        if state.get("algorithm") != self.name:
            raise ValueError(f"checkpoint is for algorithm {state.get('algorithm')!r}, this is {self.name!r}")
        self.actor_critic.load_state_dict(state["model_state_dict"])
        if load_optimizer:
            self.optimizer.load_state_dict(state["optimizer_state_dict"])
        self.learning_rate = float(state["learning_rate"])
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate
        self.iteration = int(state["iteration"])
        self.generator.set_state(state["generator_state"])
        if state.get("cost_tracker") is not None and self.cost_tracker is not None:
            self.cost_tracker.load_state_dict(state["cost_tracker"])
        self.load_algorithm_state(state.get("algorithm_state", {}))
        self.warm_start.load_state_dict(state.get("warm_start", {}))
