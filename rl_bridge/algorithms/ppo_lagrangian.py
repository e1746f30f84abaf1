"""PPO-Lagrangian in ECO's form (Ray et al. 2019; Huang et al., ECO).

Policy loss minimized on each mini-batch, with multipliers ``lambda_i >= 0`` held fixed::

    [ -mean(min(r A_R, clip(r) A_R)) + sum_i lambda_i S_i ] / (1 + sum_i lambda_i)

where ``S_i`` is ``mean(r A_Ci)`` for an environment cost and ``C2`` (the batch mirror cost) for the
mirror constraint (so the mirror multiplier is ``lambda_m`` in ``lambda_m L_mirror``), and the sum in
the denominator runs over all multipliers, mirror included. The normalization keeps the step size
bounded as the multipliers grow. Each multiplier is updated once per iteration from the measured
``J_i`` (see :mod:`rl_bridge.constraints.multipliers`), before or after the policy step
(``MultiplierConfig.update_timing``).
"""

from __future__ import annotations

import dataclasses

import torch

from rl_bridge.algorithms.constrained import ConstrainedPPO
from rl_bridge.algorithms.losses import clipped_surrogate_loss
from rl_bridge.constraints.multipliers import make_multiplier


class PPOLagrangian(ConstrainedPPO):
    """PPO-Lagrangian, ECO's normalized form; multipliers by Adam, gradient ascent or PID."""

    name = "ppo_lag"

    def __init__(self, actor_critic, config=None, mirror_obs=None, mirror_action=None, device="cpu"):
        super().__init__(actor_critic, config, mirror_obs, mirror_action, device)
        self.multipliers = [make_multiplier(self.multiplier_config()) for _ in self.constraint_names]

    def multiplier_config(self):
        return self.config.multiplier

    @property
    def lambdas(self) -> list[float]:
        return [m.value for m in self.multipliers]

    def update_multipliers(self) -> None:
        for mult, j, d in zip(self.multipliers, self.constraint_values(), self.limits):
            mult.update(j, d)

    def before_policy_step(self) -> None:
        if self.multiplier_config().update_timing == "before":
            self.update_multipliers()

    def after_policy_step(self) -> None:
        if self.multiplier_config().update_timing == "after":
            self.update_multipliers()

    def policy_objective(self, ratio, advantages, cost_advantages, mirror_cost):
        reward_loss = clipped_surrogate_loss(ratio, advantages, self.config.ppo.clip_param)
        lam = torch.tensor(self.lambdas, dtype=ratio.dtype, device=ratio.device)
        penalty = (lam * self.constraint_surrogates(ratio, cost_advantages, mirror_cost)).sum()
        return (reward_loss + penalty) / (1.0 + lam.sum()), {"loss/reward_surrogate": float(reward_loss.detach())}

    def extra_metrics(self) -> dict[str, float]:
        return {f"lambda/{n}": v for n, v in zip(self.constraint_names, self.lambdas)}

    def algorithm_state(self) -> dict:
        return {"multipliers": {n: m.state_dict() for n, m in zip(self.constraint_names, self.multipliers)}}

    def load_algorithm_state(self, state: dict) -> None:
        saved = state.get("multipliers", {})
        if set(saved) != set(self.constraint_names):
            raise ValueError(f"checkpoint multipliers {sorted(saved)} do not match the constraints "
                             f"{sorted(self.constraint_names)}")
        for n, m in zip(self.constraint_names, self.multipliers):
            m.load_state_dict(saved[n])


class PIDLagrangian(PPOLagrangian):
    """PPO-Lagrangian with PID multipliers (Stooke et al. 2020); ``MultiplierConfig.kind`` forced to 'pid'.

    The gains, delay and EMA factors come from ``MultiplierConfig`` (kp, ki, kd, pid_delay,
    pid_p_ema, pid_d_ema); the loss is that of :class:`PPOLagrangian`.
    """

    name = "pid_lag"

    def multiplier_config(self):
        return dataclasses.replace(self.config.multiplier, kind="pid")

    def variant(self) -> dict:
        v = super().variant()
        v["config"]["multiplier"]["kind"] = "pid"
        return v
