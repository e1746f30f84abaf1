"""Fine-tuning from a given actor: the warm-up schedule and the behaviour-cloning weight by hand, the
cloning loss's value and gradient, the settings' checks, and loading an initial actor (the algorithm
in a warm-up is tested with the other algorithm tests, test_algorithms_runner.py)."""


import pytest
import torch

from rl_bridge.algorithms.warm_start import WarmStart, WarmStartConfig
from rl_bridge.networks import ActorCritic
from rl_bridge.runners.on_policy import load_actor_weights

torch.set_num_threads(1)

OBS, CRITIC_OBS, ACT = 3, 4, 2


def params(module):
    return [p.detach().clone() for p in module.parameters()]


def same(a, b):
    return all(torch.equal(x, y) for x, y in zip(a, b))


def test_schedule_by_hand():
    # warm-up 2, w0 = 1, decay 4: frozen at 0, 1; then 1, 0.75, 0.5, 0.25, 0, 0
    ws = WarmStart(torch.nn.Linear(2, 2), WarmStartConfig(critic_warmup_iterations=2, bc_weight=1.0,
                                                           bc_decay_iterations=4))
    assert [ws.critic_only(k) for k in range(4)] == [True, True, False, False]
    assert [ws.bc_weight(k) for k in range(8)] == pytest.approx([0, 0, 1.0, 0.75, 0.5, 0.25, 0, 0])
    off = WarmStart(torch.nn.Linear(2, 2), WarmStartConfig())
    assert off.reference is None and not off.critic_only(0) and off.bc_weight(0) == 0.0


def test_bc_loss_is_the_squared_distance_to_the_initial_actor():
    actor = torch.nn.Linear(2, 2)
    ws = WarmStart(actor, WarmStartConfig(bc_weight=0.5))
    obs = torch.tensor([[1.0, 0.0], [0.0, 2.0]])
    assert ws.bc_loss(actor(obs), obs).item() == 0.0
    with torch.no_grad():
        actor.bias += torch.tensor([0.1, -0.2])  # every action moves by (0.1, -0.2): 0.01 + 0.04
    loss = ws.bc_loss(actor(obs), obs)
    assert loss.item() == pytest.approx(0.05)
    loss.backward()
    assert actor.bias.grad.tolist() == pytest.approx([0.2, -0.4])  # d/db mean ||db||^2 = 2 db
    assert all(p.grad is None for p in ws.reference.parameters())


def test_bad_settings_are_rejected():
    for kw in ({"critic_warmup_iterations": -1}, {"bc_weight": -0.1}, {"bc_decay_iterations": 0},
               {"critic_warmup_iterations": 1.5}, {"bc_weight": float("nan")}):
        with pytest.raises(ValueError, match="WarmStartConfig"):
            WarmStartConfig(**kw)


def test_load_actor_weights_copies_the_actor_only(tmp_path):
    torch.manual_seed(0)
    src = ActorCritic(OBS, CRITIC_OBS, ACT, actor_hidden=(8,), critic_hidden=(8,), init_std=0.3)
    path = tmp_path / "student.pt"
    torch.save({"model_state_dict": src.state_dict()}, path)
    torch.manual_seed(1)
    dst = ActorCritic(OBS, CRITIC_OBS, ACT, actor_hidden=(8,), critic_hidden=(8,))
    critic = params(dst.critic)
    assert load_actor_weights(dst, path) == path
    assert same(params(dst.actor), params(src.actor)) and same(params(dst.critic), critic)
    assert torch.equal(dst.std.detach(), torch.ones(ACT))
    wrong = ActorCritic(OBS, CRITIC_OBS, ACT, actor_hidden=(16,), critic_hidden=(8,))
    with pytest.raises(ValueError, match=r"layers \[3, 8, 2\], this run builds \[3, 16, 2\]"):
        load_actor_weights(wrong, path)
    with pytest.raises(FileNotFoundError):
        load_actor_weights(dst, tmp_path / "missing.pt")


def test_the_shipped_student_loads_by_name_into_the_eco_actor():
    ac = ActorCritic(600, 195, 10)
    file = load_actor_weights(ac, "bc")
    saved = torch.load(file, weights_only=True)["model_state_dict"]
    assert torch.equal(ac.actor[0].weight, saved["actor.0.weight"])
