"""Mirror cost C2 = mean_b ||sg(pi(s)) - Psi_a(pi(Psi_o(s)))||^2 on a linear policy, by hand."""

import pytest
import torch
from torch import nn

from rl_bridge.constraints import MirrorConfig, MirrorLoss

torch.set_num_threads(1)


def swap(o):
    return o.flip(-1)


def negate(a):
    return -a


def linear_actor():
    actor = nn.Linear(2, 2, bias=False)
    with torch.no_grad():
        actor.weight.copy_(torch.tensor([[1.0, 2.0], [3.0, 4.0]]))
    return actor


OBS = torch.eye(2)


def test_mirror_cost_value():
    # s = (1, 0): pi = (1, 3); Psi_o s = (0, 1) -> pi = (2, 4) -> Psi_a = (-2, -4); diff (3, 7) -> 58
    # s = (0, 1): pi = (2, 4); mirrored branch (-1, -3); diff (3, 7) -> 58
    actor = linear_actor()
    assert MirrorLoss(swap, negate, MirrorConfig(mode="constraint"))(actor, OBS).item() == pytest.approx(58.0)
    assert MirrorLoss(swap, negate, MirrorConfig(mode="constraint", reduction="mean"))(actor, OBS).item() \
        == pytest.approx(29.0)
    assert MirrorLoss(swap, negate).evaluate(actor, OBS, chunk=1) == pytest.approx(58.0)


def test_mirror_gradient_only_through_mirrored_branch():
    # dC2/dW = mean_b 2 (t_b + W m_b) m_b^T with t_b = pi(s_b) held fixed, m_b = Psi_o(s_b):
    # b=0: 2 (3, 7)^T (0, 1); b=1: 2 (3, 7)^T (1, 0) -> mean [[3, 3], [7, 7]]
    actor = linear_actor()
    MirrorLoss(swap, negate)(actor, OBS).backward()
    torch.testing.assert_close(actor.weight.grad, torch.tensor([[3.0, 3.0], [7.0, 7.0]]))


def test_symmetric_policy_has_zero_cost():
    actor = nn.Linear(2, 2, bias=False)
    with torch.no_grad():
        # pi(swap(s)) = -pi(s) for W = [[1, -1], [2, -2]]
        actor.weight.copy_(torch.tensor([[1.0, -1.0], [2.0, -2.0]]))
    assert MirrorLoss(swap, negate)(actor, torch.randn(8, 2)).item() == pytest.approx(0.0, abs=1e-10)


def test_mirror_errors():
    actor = linear_actor()
    with pytest.raises(ValueError, match="mirror_action returned shape"):
        MirrorLoss(swap, lambda a: a[:, :1])(actor, OBS)
    with pytest.raises(TypeError, match="callables"):
        MirrorLoss(None, negate)
    with pytest.raises(ValueError, match="MirrorConfig.mode"):
        MirrorConfig(mode="soft")
    with pytest.raises(ValueError, match="MirrorConfig.limit"):
        MirrorConfig(limit=-1.0)
