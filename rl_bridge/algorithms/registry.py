"""Name -> algorithm class, default configs per name, and the constructor the CLI calls.

``eco-mpc train --algo NAME`` resolves NAME here. Names: ``ppo``, ``ppo_shaped``, ``ppo_lag``,
``pid_lag``, ``p3o``, ``ipo``, ``ipo_eco``, ``crpo``.
"""

from __future__ import annotations

import dataclasses

from rl_bridge.algorithms.config import AlgorithmConfig
from rl_bridge.algorithms.crpo import CRPO
from rl_bridge.algorithms.ipo import IPO, IPOECO
from rl_bridge.algorithms.p3o import P3O
from rl_bridge.algorithms.ppo import PPO
from rl_bridge.algorithms.ppo_lagrangian import PIDLagrangian, PPOLagrangian
from rl_bridge.algorithms.ppo_shaped import ShapedPPO
from rl_bridge.constraints.mirror_loss import MirrorConfig
from rl_bridge.constraints.multipliers import MultiplierConfig

ALGORITHMS: dict[str, type[PPO]] = {cls.name: cls for cls in
                                    (PPO, ShapedPPO, PPOLagrangian, PIDLagrangian, P3O, IPO, IPOECO, CRPO)}


def default_config(name: str, **parts) -> AlgorithmConfig:
    """The config a run of ``name`` starts from; ``parts`` replace whole sub-configs (``costs=...``).

    ``ppo_shaped`` defaults to the mirror loss as a fixed 0.1-weight penalty; the constrained
    algorithms default to the mirror cost as a constraint with limit 0.05; ``pid_lag`` to PID
    multipliers; ``ppo`` to no mirror term.
    """
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}; choose from {sorted(ALGORITHMS)}")
    base = AlgorithmConfig()
    if name == "ppo_shaped":
        base = dataclasses.replace(base, mirror=MirrorConfig(mode="penalty", weight=0.1))
    elif name != "ppo":
        base = dataclasses.replace(base, mirror=MirrorConfig(mode="constraint", limit=0.05))
    if name == "pid_lag":
        base = dataclasses.replace(base, multiplier=MultiplierConfig(kind="pid"))
    unknown = set(parts) - {f.name for f in dataclasses.fields(AlgorithmConfig)}
    if unknown:
        raise ValueError(f"unknown config parts {sorted(unknown)}")
    return dataclasses.replace(base, **parts)


def make_algorithm(name: str, actor_critic, config: AlgorithmConfig | None = None, mirror_obs=None,
                   mirror_action=None, device="cpu") -> PPO:
    """Build algorithm ``name`` (``config`` defaults to :func:`default_config` of ``name``)."""
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}; choose from {sorted(ALGORITHMS)}")
    return ALGORITHMS[name](actor_critic, config if config is not None else default_config(name),
                            mirror_obs=mirror_obs, mirror_action=mirror_action, device=device)
