"""Constraint estimates J_C from episodes, and cost-advantage normalization."""

import math

import pytest
import torch

from rl_bridge.constraints import CostConfig, EpisodeCostTracker, normalize_cost_advantages

torch.set_num_threads(1)


def _run_tracker(window=100):
    tr = EpisodeCostTracker(num_envs=2, num_costs=1, gamma_c=0.5, window=window)
    costs = [[1.0, 4.0], [2.0, 4.0], [3.0, 4.0]]
    dones = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
    partial_after_first = None
    for t in range(3):
        tr.step(torch.tensor(costs[t]).reshape(2, 1), torch.tensor(dones[t]))
        if t == 0:
            partial_after_first = tr.estimate("episodic_sum").item()
    return tr, partial_after_first


def test_episode_estimates_hand_computed():
    tr, partial = _run_tracker()
    # nothing completed after step 0: mean of the running sums (1 + 4) / 2
    assert partial == pytest.approx(2.5)
    # env 0 episode (1, 2): sum 3, per step 1.5, discounted 1 + 0.5 * 2 = 2
    # env 1 episode (4, 4, 4): sum 12, per step 4, discounted 4 + 2 + 1 = 7
    assert tr.num_completed() == 2
    assert tr.estimate("episodic_sum").item() == pytest.approx(7.5)
    assert tr.estimate("per_step").item() == pytest.approx(2.75)
    assert tr.estimate("discounted").item() == pytest.approx(4.5)


def test_episode_window_keeps_latest():
    tr, _ = _run_tracker(window=1)
    assert tr.estimate("episodic_sum").item() == pytest.approx(12.0)


def test_tracker_state_round_trip():
    tr, _ = _run_tracker()
    other = EpisodeCostTracker(num_envs=2, num_costs=1, gamma_c=0.5)
    other.load_state_dict(tr.state_dict())
    assert other.estimate("per_step").item() == pytest.approx(2.75)
    tr.step(torch.tensor([[5.0], [1.0]]), torch.tensor([1.0, 0.0]))
    other.step(torch.tensor([[5.0], [1.0]]), torch.tensor([1.0, 0.0]))
    # the running episode of env 0 (cost 3 at t=2, then 5) carries over: sum 8
    assert other.estimate("episodic_sum").item() == pytest.approx(tr.estimate("episodic_sum").item())
    assert other.completed("episodic_sum")[-1].item() == pytest.approx(8.0)


def test_cost_advantage_normalization():
    adv = torch.tensor([[1.0, 10.0], [2.0, 20.0], [3.0, 60.0]])
    torch.testing.assert_close(normalize_cost_advantages(adv, "none"), adv)
    centred = normalize_cost_advantages(adv, "centre")
    torch.testing.assert_close(centred, torch.tensor([[-1.0, -20.0], [0.0, -10.0], [1.0, 30.0]]))
    std = normalize_cost_advantages(adv, "standardize")
    # column 2: std = sqrt((400 + 100 + 900) / 2) = sqrt(700)
    torch.testing.assert_close(std[:, 1], torch.tensor([-20.0, -10.0, 30.0]) / math.sqrt(700.0))
    torch.testing.assert_close(std[:, 0], torch.tensor([-1.0, 0.0, 1.0]), atol=1e-6, rtol=0)
    with pytest.raises(ValueError, match="cost normalization"):
        normalize_cost_advantages(adv, "whiten")


def test_cost_config_validation():
    with pytest.raises(ValueError, match="CostConfig.names"):
        CostConfig(names=("energy",), limits=())
    with pytest.raises(ValueError, match=r"CostConfig.gamma_c must be in \[0.0, 1.0\]"):
        CostConfig(gamma_c=1.5)
    with pytest.raises(ValueError, match="CostConfig.estimate"):
        CostConfig(estimate="mean")
    with pytest.raises(ValueError, match="CostConfig.window"):
        CostConfig(window=0)
