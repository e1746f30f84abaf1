"""The runner-facing interface: act / process_env_step / compute_returns / update / checkpoints."""

import copy
import io
import math

import pytest
import torch

from rl_bridge.algorithms import ALGORITHMS, AlgorithmConfig, PPOConfig, ShapingConfig, make_algorithm
from rl_bridge.algorithms.warm_start import WarmStartConfig
from rl_bridge.constraints import CostConfig, MirrorConfig, MultiplierConfig, normalize_cost_advantages
from rl_bridge.networks import ActorCritic
from rl_bridge.storage import discounted_cost_returns, gae

torch.set_num_threads(1)

N, T, OBS, CRITIC_OBS, ACT = 4, 5, 3, 4, 2
COSTS = CostConfig(names=("energy", "clearance"), limits=(1.0, 0.5), window=8)


def neg(x):
    return -x


def build(name, num_costs_net=0, costs=COSTS, seed=0, **parts):
    if seed is not None:
        torch.manual_seed(seed)
    ac = ActorCritic(OBS, CRITIC_OBS, ACT, actor_hidden=(8,), critic_hidden=(8,), num_costs=num_costs_net)
    mirror = MirrorConfig(mode="penalty" if name in ("ppo", "ppo_shaped") else "constraint")
    parts.setdefault("ppo", PPOConfig(learning_rate=1e-3, num_mini_batches=2))
    if name == "ppo_shaped":
        parts.setdefault("shaping", ShapingConfig(cost_weights=(-0.1, -0.1)))
    alg = make_algorithm(name, ac, AlgorithmConfig(costs=costs, mirror=mirror, **parts), neg, neg)
    alg.init_storage(N, T, (OBS,), (CRITIC_OBS,), (ACT,))
    return alg


def rollout(alg, seed):
    """Fixed env data: episodes end at t=2 (env 0, failure) and t=4 (env 1, time-out)."""
    g = torch.Generator().manual_seed(seed)
    for t in range(T):
        obs = torch.randn(N, OBS, generator=g)
        critic_obs = torch.randn(N, CRITIC_OBS, generator=g)
        actions = alg.act(obs, critic_obs)
        rewards = -actions.square().sum(-1) + torch.randn(N, generator=g)
        costs = torch.stack([actions.abs().sum(-1), torch.rand(N, generator=g)], -1)
        dones = torch.zeros(N)
        timeouts = torch.zeros(N)
        if t == 2:
            dones[0] = 1.0
        if t == 4:
            dones[1] = timeouts[1] = 1.0
        alg.process_env_step(rewards, costs, dones, timeouts)
    alg.compute_returns(torch.randn(N, CRITIC_OBS, generator=g))


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_every_algorithm_runs_and_reports(name):
    alg = build(name)
    for it in range(2):
        rollout(alg, it)
        metrics = alg.update()
    for key in ("loss/policy", "loss/value", "entropy", "kl", "learning_rate", "action_std", "mirror_cost",
                "J/energy", "J/clearance", "J/mirror", "limit/energy", "limit/mirror"):
        assert key in metrics, key
    assert all(math.isfinite(v) for v in metrics.values())
    assert metrics["limit/clearance"] == 0.5
    if name in ("ppo_lag", "pid_lag"):
        assert {"lambda/energy", "lambda/clearance", "lambda/mirror"} <= set(metrics)
    if name in ("ipo", "ipo_eco"):
        assert "coef/mirror" in metrics
    assert alg.iteration == 2


@pytest.mark.parametrize("name", ["ppo_lag", "pid_lag", "crpo", "ipo"])
def test_checkpoint_round_trip_continues_identically(name):
    kwargs = {"multiplier": MultiplierConfig(lr=0.05)} if name == "ppo_lag" else {}
    a = build(name, **kwargs)
    for it in range(2):
        rollout(a, it)
        a.update()
    buf = io.BytesIO()
    torch.save(a.state_dict(), buf)
    buf.seek(0)
    b = build(name, **kwargs)
    b.load_state_dict(torch.load(buf, weights_only=True))
    assert set(b.state_dict()["model_state_dict"]) == set(a.actor_critic.state_dict())
    results = []
    for alg in (a, b):
        torch.manual_seed(123)
        rollout(alg, 7)
        results.append(alg.update())
    assert results[0] == results[1]
    for pa, pb in zip(a.actor_critic.parameters(), b.actor_critic.parameters()):
        torch.testing.assert_close(pa, pb, rtol=0, atol=0)
    with pytest.raises(ValueError, match="checkpoint is for algorithm"):
        build("p3o").load_state_dict(a.state_dict())


def test_monte_carlo_cost_advantages_in_the_pipeline():
    costs = CostConfig(names=("energy", "clearance"), limits=(1.0, 0.5), gamma_c=0.9, lam_c=0.5,
                       normalization="standardize")
    alg = build("ppo_lag", costs=costs)
    rollout(alg, 0)
    st = alg.storage
    expected = normalize_cost_advantages(discounted_cost_returns(st.costs, st.dones, 0.45), "standardize")
    torch.testing.assert_close(st.cost_advantages, expected)
    # reward advantages are standardized over the rollout
    assert st.advantages.mean().item() == pytest.approx(0.0, abs=1e-6)
    assert st.advantages.std().item() == pytest.approx(1.0, abs=1e-5)


def test_cost_critic_gae_in_the_pipeline():
    costs = CostConfig(names=("energy", "clearance"), limits=(1.0, 0.5), advantage="critic", normalization="none",
                       gamma_c=0.9, lam_c=0.8)
    alg = build("p3o", num_costs_net=2, costs=costs)
    g = torch.Generator().manual_seed(5)
    rollout(alg, 0)
    st = alg.storage
    assert st.cost_values.abs().sum() > 0  # the cost critic was queried during the rollout
    last = torch.randn(N, CRITIC_OBS, generator=g)
    alg.compute_returns(last)
    with torch.no_grad():
        expected, _ = gae(st.costs, st.cost_values, st.dones, st.timeouts, alg.actor_critic.evaluate_cost(last),
                          0.9, 0.8)
    torch.testing.assert_close(st.cost_advantages, expected)
    assert "loss/cost_value" in alg.update()


def test_shaped_rewards_are_stored():
    alg = build("ppo_shaped")
    rollout(alg, 0)
    st = alg.storage
    g = torch.Generator().manual_seed(0)
    raw = []
    for t in range(T):
        torch.randn(N, OBS, generator=g), torch.randn(N, CRITIC_OBS, generator=g)
        raw.append(-st.actions[t].square().sum(-1) + torch.randn(N, generator=g))
        torch.rand(N, generator=g)
    expected = torch.stack(raw) - 0.1 * st.costs.sum(-1)
    torch.testing.assert_close(st.rewards, expected)


def test_adaptive_learning_rate_backs_off_on_large_kl():
    alg = build("ppo", ppo=PPOConfig(learning_rate=1e-2, schedule="adaptive", desired_kl=1e-9, min_lr=1e-4,
                                     num_mini_batches=2))
    rollout(alg, 0)
    alg.update()
    # first mini-batch has KL 0 (no change), the next ones exceed 2 * desired_kl: 1e-2 / 1.5^3
    assert alg.learning_rate == pytest.approx(1e-2 / 1.5 ** 3)
    assert alg.optimizer.param_groups[0]["lr"] == alg.learning_rate


def test_call_order_and_shape_errors():
    alg = build("ppo_lag")
    with pytest.raises(RuntimeError, match="compute_returns"):
        alg.update()
    with pytest.raises(RuntimeError, match="without a preceding act"):
        alg.process_env_step(torch.zeros(N), torch.zeros(N, 2), torch.zeros(N), torch.zeros(N))
    alg.act(torch.zeros(N, OBS), torch.zeros(N, CRITIC_OBS))
    with pytest.raises(ValueError, match="costs must have shape"):
        alg.process_env_step(torch.zeros(N), torch.zeros(N, 3), torch.zeros(N), torch.zeros(N))
    with pytest.raises(ValueError, match="costs missing"):
        alg.process_env_step(torch.zeros(N), None, torch.zeros(N), torch.zeros(N))
    fresh = make_algorithm("ppo", ActorCritic(OBS, CRITIC_OBS, ACT, (8,), (8,)), AlgorithmConfig())
    with pytest.raises(RuntimeError, match="init_storage"):
        fresh.act(torch.zeros(N, OBS), torch.zeros(N, CRITIC_OBS))


def test_eco_sized_ppo_lagrangian_iteration_and_checkpoint_layout():
    torch.manual_seed(0)
    ac = ActorCritic(600, 195, 10)  # ECO sizes: 600 -> 512 -> 256 -> 128 -> 10, critic 195 -> 768 -> ...
    cfg = AlgorithmConfig(costs=CostConfig(names=("energy",), limits=(2.5,)),
                          mirror=MirrorConfig(mode="constraint", limit=0.05))
    alg = make_algorithm("ppo_lag", ac, cfg, mirror_obs=neg, mirror_action=neg)
    alg.init_storage(6, 3, (600,), (195,), (10,))
    for t in range(3):
        obs, critic_obs = torch.randn(6, 600), torch.randn(6, 195)
        a = alg.act(obs, critic_obs)
        alg.process_env_step(torch.ones(6), a.abs().sum(-1, keepdim=True), torch.zeros(6), torch.zeros(6))
    alg.compute_returns(torch.randn(6, 195))
    metrics = alg.update()
    # Adam on -lambda (J - d): the first step is +lr for a violated constraint, and 0 (projected) otherwise
    expected_energy = 1e-3 if metrics["J/energy"] > 2.5 else 0.0
    assert metrics["lambda/energy"] == pytest.approx(expected_energy, abs=1e-9)
    state = alg.state_dict()
    assert {"actor.0.weight", "actor.6.bias", "critic.0.weight", "std"} <= set(state["model_state_dict"])
    assert state["architecture"]["actor_hidden"] == [512, 256, 128]
    assert state["variant"]["algorithm"] == "ppo_lag"
    assert set(state["algorithm_state"]["multipliers"]) == {"energy", "mirror"}


def _params(module):
    return [p.detach().clone() for p in module.parameters()]


def _same(a, b):
    return all(torch.equal(x, y) for x, y in zip(a, b))


def test_critic_warmup_freezes_the_actor_and_the_multipliers():
    alg = build("ppo_lag", warm_start=WarmStartConfig(critic_warmup_iterations=1, bc_weight=1.0, bc_decay_iterations=2))
    actor0, std0, critic0 = _params(alg.actor_critic.actor), alg.actor_critic.std.detach().clone(), \
        _params(alg.actor_critic.critic)
    rollout(alg, 0)
    m = alg.update()
    assert m["critic_only"] == 1.0 and m["bc_weight"] == 0.0 and m["loss/bc"] == 0.0
    assert _same(_params(alg.actor_critic.actor), actor0) and torch.equal(alg.actor_critic.std.detach(), std0)
    assert not _same(_params(alg.actor_critic.critic), critic0)
    assert alg.lambdas == [0.0, 0.0, 0.0]
    rollout(alg, 1)
    m = alg.update()
    assert m["critic_only"] == 0.0 and m["bc_weight"] == 1.0
    assert not _same(_params(alg.actor_critic.actor), actor0)
    assert m["loss/bc"] > 0.0


def test_the_reference_actor_survives_a_checkpoint():
    alg = build("ppo_lag", warm_start=WarmStartConfig(bc_weight=1.0))
    ref0 = _params(alg.warm_start.reference)
    for it in range(2):
        rollout(alg, it)
        alg.update()
    state = copy.deepcopy(alg.state_dict())
    torch.manual_seed(1)  # another initial actor: its own reference differs
    resumed = build("ppo_lag", seed=None, warm_start=WarmStartConfig(bc_weight=1.0))
    assert not _same(_params(resumed.warm_start.reference), ref0)
    resumed.load_state_dict(state)
    assert _same(_params(resumed.warm_start.reference), ref0)
    assert not _same(_params(resumed.actor_critic.actor), ref0)
    plain = build("ppo_lag")
    plain.load_state_dict(state)  # a run without the term ignores the stored reference
    no_ref = dict(state, warm_start={})
    with pytest.raises(ValueError, match="reference actor"):
        build("ppo_lag", warm_start=WarmStartConfig(bc_weight=1.0)).load_state_dict(no_ref)
