"""Per-step costs of the constrained problem.

Energy (constraint C1): the leg joints' absolute mechanical work over one policy step,

    c_t = sum_{k = 1..10 physics steps} sum_{j = 1..10 leg joints} |tau_j,k qdot_j,k| dt      (J)

with tau the torque applied on physics step k and qdot the joint velocity it was evaluated at (the
back end accumulates it; see :meth:`rl_bridge.env.backend.PhysicsBackend.step`). Summed over a 24 s
episode it is the ECO code's per-episode energy (their 6000 on the undiscounted 100 Hz sum of
|tau qdot| without dt equals 60 J); its mean over an episode's steps, divided by the policy step,
is the mean absolute mechanical power (W). The mirror cost C2 is computed by the algorithm's
MirrorLoss, not here.
"""

from __future__ import annotations

import numpy as np

COST_NAMES = ("energy",)


def energy_limit_for_estimate(limit_j_per_episode: float, estimate: str, episode_steps: int,
                              gamma_c: float = 0.999) -> float:
    """The threshold d in the units of the algorithm's J_C estimate, from a per-episode limit (J).

    - ``episodic_sum`` (sum_t c_t per episode): d = limit.
    - ``per_step`` (mean c_t over the episode): d = limit / episode_steps, i.e. the same average
      power (60 J over 2400 steps -> 0.025 J per step = 2.5 W).
    - ``discounted`` (sum_t gamma_c^t c_t): d = limit / T * sum_{t<T} gamma_c^t, the discounted sum
      of a constant cost with the same average power.
    """
    if not limit_j_per_episode >= 0:
        raise ValueError(f"energy limit must be >= 0 J per episode, got {limit_j_per_episode}")
    if episode_steps < 1:
        raise ValueError(f"episode_steps must be >= 1, got {episode_steps}")
    if estimate == "episodic_sum":
        return float(limit_j_per_episode)
    if estimate == "per_step":
        return float(limit_j_per_episode) / episode_steps
    if estimate == "discounted":
        weight = float(np.sum(gamma_c ** np.arange(episode_steps)))
        return float(limit_j_per_episode) / episode_steps * weight
    raise ValueError(f"unknown cost estimate {estimate!r}; use episodic_sum, per_step or discounted")


def energy_cost(energy_j: np.ndarray) -> np.ndarray:
    """(N, 1) cost columns, in :data:`COST_NAMES` order, from the back end's per-env energy (J)."""
    return np.asarray(energy_j, dtype=float).reshape(-1, 1)
