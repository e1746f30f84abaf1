"""Hand-computed GAE and Monte-Carlo cost returns, and the rollout buffer's bookkeeping."""

import pytest
import torch

from rl_bridge.storage import RolloutStorage, discounted_cost_returns, gae

torch.set_num_threads(1)

GAMMA, LAM = 0.9, 0.8


def _two_env_case():
    # env 0: time-out at t=1 (bootstrapped with V(s_1)); env 1: failure at t=2 (no bootstrap).
    rewards = torch.tensor([[1.0, 0.0], [2.0, 1.0], [3.0, 0.0]])
    values = torch.tensor([[0.5, 1.0], [1.0, 1.0], [1.5, 1.0]])
    dones = torch.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    timeouts = torch.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    last_values = torch.tensor([2.0, 5.0])
    return rewards, values, dones, timeouts, last_values


# env 0: r_1 <- 2 + 0.9 * 1.0 = 2.9
#   t=2: delta = 3 + 0.9 * 2.0 - 1.5 = 3.3                  A = 3.3
#   t=1: delta = 2.9 - 1.0 = 1.9 (episode ended)             A = 1.9
#   t=0: delta = 1 + 0.9 * 1.0 - 0.5 = 1.4                   A = 1.4 + 0.72 * 1.9 = 2.768
# env 1:
#   t=2: delta = 0 - 1 = -1 (failure, last value ignored)    A = -1
#   t=1: delta = 1 + 0.9 - 1 = 0.9                           A = 0.9 - 0.72 = 0.18
#   t=0: delta = 0 + 0.9 - 1 = -0.1                          A = -0.1 + 0.72 * 0.18 = 0.0296
EXPECTED_ADV = torch.tensor([[2.768, 0.0296], [1.9, 0.18], [3.3, -1.0]])


def test_gae_hand_computed_with_timeout_and_failure():
    rewards, values, dones, timeouts, last_values = _two_env_case()
    adv, ret = gae(rewards, values, dones, timeouts, last_values, GAMMA, LAM)
    torch.testing.assert_close(adv, EXPECTED_ADV, atol=1e-6, rtol=0)
    torch.testing.assert_close(ret, EXPECTED_ADV + values, atol=1e-6, rtol=0)


def test_gae_timeout_differs_from_failure():
    rewards, values, dones, _, last_values = _two_env_case()
    adv, _ = gae(rewards, values, dones, torch.zeros_like(dones), last_values, GAMMA, LAM)
    # without the time-out flag, env 0 at t=1 is a true terminal: delta = 2 - 1 = 1
    assert adv[1, 0].item() == pytest.approx(1.0, abs=1e-6)
    assert adv[0, 0].item() == pytest.approx(1.4 + 0.72 * 1.0, abs=1e-6)


def test_gae_lambda_one_gives_discounted_return_minus_value():
    rewards = torch.tensor([[1.0], [2.0], [4.0]])
    values = torch.tensor([[0.3], [0.2], [0.1]])
    zeros = torch.zeros(3, 1)
    adv, ret = gae(rewards, values, zeros, zeros, torch.tensor([10.0]), 0.5, 1.0)
    # R_0 = 1 + 0.5 * 2 + 0.25 * 4 + 0.125 * 10 = 4.25
    assert ret[0, 0].item() == pytest.approx(4.25, abs=1e-6)
    assert adv[0, 0].item() == pytest.approx(4.25 - 0.3, abs=1e-6)


def test_gae_multi_column_costs():
    rewards, values, dones, timeouts, last_values = _two_env_case()
    adv, _ = gae(torch.stack([rewards, 2 * rewards], -1), torch.stack([values, 2 * values], -1), dones,
                 timeouts, torch.stack([last_values, 2 * last_values], -1), GAMMA, LAM)
    torch.testing.assert_close(adv[..., 0], EXPECTED_ADV, atol=1e-6, rtol=0)
    torch.testing.assert_close(adv[..., 1], 2 * EXPECTED_ADV, atol=1e-5, rtol=0)


def test_gae_rejects_bad_shapes():
    rewards, values, dones, timeouts, last_values = _two_env_case()
    with pytest.raises(ValueError, match="last_values"):
        gae(rewards, values, dones, timeouts, last_values[:1], GAMMA, LAM)
    with pytest.raises(ValueError, match="values shape"):
        gae(rewards, values[:2], dones, timeouts, last_values, GAMMA, LAM)


def test_monte_carlo_cost_returns_hand_computed():
    costs = torch.tensor([[1.0, 4.0], [2.0, 0.0], [3.0, 2.0]])
    dones = torch.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    g = discounted_cost_returns(torch.stack([costs, 10 * costs], -1), dones, 0.5)
    # env 0: G_2 = 3, G_1 = 2 (episode ends), G_0 = 1 + 0.5 * 2 = 2
    # env 1: G_2 = 2 (truncated at the rollout end), G_1 = 0 + 1 = 1, G_0 = 4 + 0.5 = 4.5
    expected = torch.tensor([[2.0, 4.5], [2.0, 1.0], [3.0, 2.0]])
    torch.testing.assert_close(g[..., 0], expected)
    torch.testing.assert_close(g[..., 1], 10 * expected)


def _filled_storage(num_costs=1):
    rewards, values, dones, timeouts, _ = _two_env_case()
    st = RolloutStorage(2, 3, (4,), (5,), (2,), num_costs=num_costs)
    for t in range(3):
        st.add(observations=torch.full((2, 4), float(t)), critic_observations=torch.zeros(2, 5),
               actions=torch.zeros(2, 2), rewards=rewards[t], costs=rewards[t].reshape(2, 1) * 3,
               dones=dones[t], timeouts=timeouts[t], values=values[t].reshape(2, 1),
               actions_log_prob=torch.zeros(2), action_mean=torch.zeros(2, 2), action_sigma=torch.ones(2, 2))
    return st


def test_storage_returns_and_monte_carlo_costs():
    st = _filled_storage()
    assert st.full
    with pytest.raises(RuntimeError, match="full"):
        st.add(observations=None, critic_observations=None, actions=None, rewards=None, costs=None,
               dones=None, timeouts=None, values=None, actions_log_prob=None, action_mean=None,
               action_sigma=None)
    st.compute_returns(torch.tensor([[2.0], [5.0]]), GAMMA, LAM)
    torch.testing.assert_close(st.advantages, EXPECTED_ADV, atol=1e-6, rtol=0)
    st.compute_cost_returns_monte_carlo(gamma=0.625, lam=0.8)  # discount 0.5
    _, _, dones, _, _ = _two_env_case()
    torch.testing.assert_close(st.cost_returns, discounted_cost_returns(st.costs, dones, 0.5))
    torch.testing.assert_close(st.cost_advantages, st.cost_returns)


def test_storage_requires_full_rollout():
    st = RolloutStorage(2, 3, (4,), (5,), (2,))
    with pytest.raises(RuntimeError, match="fill it first"):
        st.compute_returns(torch.zeros(2), GAMMA, LAM)


def test_mini_batches_cover_each_sample_once_per_epoch():
    st = _filled_storage()
    batches = list(st.mini_batch_generator(3, 2, torch.Generator().manual_seed(1)))
    assert len(batches) == 6
    for epoch in range(2):
        seen = torch.cat([b["observations"][:, 0] for b in batches[3 * epoch:3 * epoch + 3]])
        assert sorted(seen.tolist()) == [0.0, 0.0, 1.0, 1.0, 2.0, 2.0]
    with pytest.raises(ValueError, match="num_mini_batches"):
        next(st.mini_batch_generator(7, 1))


def test_storage_rejects_bad_sizes():
    with pytest.raises(ValueError, match="num_envs"):
        RolloutStorage(0, 3, (4,), (5,), (2,))
