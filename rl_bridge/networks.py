"""Actor-critic networks in the rsl_rl / ECO checkpoint layout.

State-dict keys: ``actor.{0,2,4,6}.{weight,bias}`` (Linear layers between ELU activations),
``critic.*``, optionally ``cost_critic.*`` (one output per constraint), and ``std`` (a learned,
state-independent action standard deviation, one per action). The deterministic action is the actor's
mean. ECO sizes: actor 600 -> 512 -> 256 -> 128 -> 10; critic 195 -> 768 -> 256 -> 128 -> 1.
"""

from __future__ import annotations

from collections.abc import Sequence

try:
    import torch
    from torch import nn
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise ImportError("rl_bridge.networks needs PyTorch: pip install 'eco-mpc[rl]'") from exc

_ACTIVATIONS = {"elu": nn.ELU, "relu": nn.ReLU, "tanh": nn.Tanh, "leaky_relu": nn.LeakyReLU}


def mlp(n_in: int, hidden: Sequence[int], n_out: int, activation: str = "elu") -> nn.Sequential:
    """Linear/activation stack; Linear layers land at even indices (0, 2, 4, ...) as in rsl_rl."""
    if activation not in _ACTIVATIONS:
        raise ValueError(f"unknown activation {activation!r}; choose from {sorted(_ACTIVATIONS)}")
    layers: list[nn.Module] = []
    sizes = [n_in, *hidden]
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [nn.Linear(a, b), _ACTIVATIONS[activation]()]
    layers.append(nn.Linear(sizes[-1], n_out))
    return nn.Sequential(*layers)


class ActorCritic(nn.Module):
    """Gaussian policy with a value critic and an optional cost critic (one head per cost)."""

    def __init__(self, num_actor_obs: int, num_critic_obs: int, num_actions: int,
                 actor_hidden: Sequence[int] = (512, 256, 128),
                 critic_hidden: Sequence[int] = (768, 256, 128),
                 num_costs: int = 0, activation: str = "elu", init_std: float = 1.0):
        super().__init__()
        self.num_actor_obs, self.num_critic_obs, self.num_actions = num_actor_obs, num_critic_obs, num_actions
        self.num_costs = num_costs
        self.activation = activation
        self.actor = mlp(num_actor_obs, actor_hidden, num_actions, activation)
        self.critic = mlp(num_critic_obs, critic_hidden, 1, activation)
        self.cost_critic = mlp(num_critic_obs, critic_hidden, num_costs, activation) if num_costs else None
        self.std = nn.Parameter(init_std * torch.ones(num_actions))

    def distribution(self, obs: torch.Tensor) -> torch.distributions.Normal:
        mean = self.actor(obs)
        return torch.distributions.Normal(mean, self.std.clamp_min(1e-6).expand_as(mean))

    def act(self, obs: torch.Tensor) -> torch.Tensor:
        return self.distribution(obs).sample()

    def act_inference(self, obs: torch.Tensor) -> torch.Tensor:
        return self.actor(obs)

    def evaluate(self, critic_obs: torch.Tensor) -> torch.Tensor:
        return self.critic(critic_obs)

    def evaluate_cost(self, critic_obs: torch.Tensor) -> torch.Tensor:
        if self.cost_critic is None:
            raise RuntimeError("this ActorCritic was built without a cost critic (num_costs=0)")
        return self.cost_critic(critic_obs)

    def architecture(self) -> dict:
        """The sizes needed to rebuild this network; stored in checkpoints beside the weights."""
        def hidden(seq: nn.Sequential) -> list[int]:
            return [m.out_features for m in seq if isinstance(m, nn.Linear)][:-1]
        return {"num_actor_obs": self.num_actor_obs, "num_critic_obs": self.num_critic_obs,
                "num_actions": self.num_actions, "actor_hidden": hidden(self.actor),
                "critic_hidden": hidden(self.critic), "num_costs": self.num_costs,
                "activation": self.activation}


def linear_sizes(state_dict: dict, prefix: str) -> list[int]:
    """Layer widths [in, h1, ..., out] of an rsl_rl MLP read from its weights, e.g. prefix 'actor'."""
    idx = sorted(int(k.split(".")[1]) for k in state_dict
                 if k.startswith(prefix + ".") and k.endswith(".weight"))
    if not idx:
        raise KeyError(f"no '{prefix}.N.weight' keys in the state dict")
    ws = [state_dict[f"{prefix}.{i}.weight"] for i in idx]
    return [int(ws[0].shape[1])] + [int(w.shape[0]) for w in ws]
