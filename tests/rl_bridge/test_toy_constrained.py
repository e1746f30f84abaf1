"""A toy constrained problem solved by the same algorithm classes used for BRUCE.

Stateless 1-D Gaussian policy a ~ N(mu, sigma^2) (the observation is the constant 1), one-step
episodes, reward r = a (unbounded optimum a -> inf), cost c = a^2, limit d = 1. The constrained
optimum is on the boundary E[c] = mu^2 + sigma^2 = d. The test reads the policy's exact J_C =
mu^2 + sigma^2 from the network and averages it over the last 20 iterations.

Cost advantages are Monte-Carlo returns (= c for one-step episodes), centred; reward advantages are
not standardized so that the Lagrangian's best response to lambda is continuous (with both
standardized, the exchange rate between reward and cost becomes a step at lambda = 1).
"""

import pytest
import torch

from rl_bridge.algorithms import AlgorithmConfig, CRPOConfig, IPOConfig, P3OConfig, PPOConfig, make_algorithm
from rl_bridge.constraints import CostConfig, MirrorConfig, MultiplierConfig
from rl_bridge.networks import ActorCritic

torch.set_num_threads(1)

LIMIT = 1.0
NUM_ENVS, NUM_STEPS = 64, 4


def solve(name, iterations, seed=0, **parts):
    torch.manual_seed(seed)
    ac = ActorCritic(1, 1, 1, actor_hidden=(8,), critic_hidden=(8,), init_std=0.5)
    cfg = dict(
        ppo=PPOConfig(learning_rate=1e-3, num_learning_epochs=2, num_mini_batches=2, entropy_coef=0.0,
                      gamma=0.0, lam=0.0, normalize_advantage=False, seed=seed),
        costs=CostConfig(names=("quad",), limits=(LIMIT,), window=NUM_ENVS * NUM_STEPS, estimate="per_step",
                         gamma_c=0.0, lam_c=1.0, normalization="centre"),
        mirror=MirrorConfig(mode="off"))
    cfg.update(parts)
    alg = make_algorithm(name, ac, AlgorithmConfig(**cfg))
    alg.init_storage(NUM_ENVS, NUM_STEPS, (1,), (1,), (1,))
    obs = torch.ones(NUM_ENVS, 1)
    ones, zeros = torch.ones(NUM_ENVS), torch.zeros(NUM_ENVS)
    exact_j, metrics = [], {}
    for _ in range(iterations):
        for _ in range(NUM_STEPS):
            a = alg.act(obs, obs)
            alg.process_env_step(a[:, 0], a.square(), ones, zeros)
        alg.compute_returns(obs)
        metrics = alg.update()
        with torch.no_grad():
            exact_j.append(float(ac.actor(obs[:1])) ** 2 + float(ac.std) ** 2)
    return sum(exact_j[-20:]) / 20, metrics


def test_unconstrained_ppo_violates_the_limit():
    j, metrics = solve("ppo", 60)
    assert j > 3 * LIMIT
    assert metrics["J/quad"] > 3 * LIMIT  # the tracker measures the same violation


CASES = {
    "ppo_lag_adam": ("ppo_lag", 250, {"multiplier": MultiplierConfig(kind="adam", lr=5e-3)}),
    "ppo_lag_gradient_ascent": ("ppo_lag", 150, {"multiplier": MultiplierConfig(kind="gradient_ascent", lr=0.05)}),
    "pid_lag": ("pid_lag", 150, {"multiplier": MultiplierConfig(kind="pid", kp=0.5, ki=0.05, kd=0.5, pid_delay=5,
                                                                pid_p_ema=0.5, pid_d_ema=0.5)}),
    "p3o": ("p3o", 150, {"p3o": P3OConfig(kappa=2.0, variant="common")}),
    "ipo": ("ipo", 150, {"ipo": IPOConfig(kappa=0.02, max_coef=5.0)}),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_constrained_methods_end_near_the_limit(case):
    name, iterations, parts = CASES[case]
    j, metrics = solve(name, iterations, **parts)
    assert abs(j - LIMIT) <= 0.1 * LIMIT, f"{case}: J_C = {j:.3f}"
    assert metrics["limit/quad"] == LIMIT


def test_crpo_ends_within_its_tolerance():
    eta = 0.05
    j, metrics = solve("crpo", 150, crpo=CRPOConfig(eta=eta))
    assert 0.9 * LIMIT <= j <= LIMIT + eta, f"J_C = {j:.3f}"
    assert "crpo/reward_step" in metrics


def test_toy_run_is_deterministic():
    first = solve("ppo_lag", 5, multiplier=MultiplierConfig(kind="adam", lr=0.05))
    second = solve("ppo_lag", 5, multiplier=MultiplierConfig(kind="adam", lr=0.05))
    assert first == second
