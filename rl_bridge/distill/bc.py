"""Behaviour cloning of the ECO actor on teacher labels.

The student is :class:`rl_bridge.networks.ActorCritic` at the ECO sizes (actor 600 -> 512 -> 256 ->
128 -> 10, ELU); only its actor is trained here, on the mean squared error between its mean action
and the label (per joint weighted, :func:`loss_weights`). The critic and cost critic are left at
their initialisation for the RL stage (its critic warm-up), and the action std is set to
``init_std``. Checkpoints follow the rsl_rl / ECO layout (``model_state_dict`` with ``actor.*``,
``critic.*``, ``cost_critic.*``, ``std``, plus ``architecture``), so
:func:`rl_bridge.policies.load_policy` and the bench's PolicyController run them.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from rl_bridge.networks import ActorCritic
from rl_bridge.observations import ECO_SPEC

NUM_CRITIC_OBS = 195  # the training env's critic input (3 frames x 65)
LOSS_WEIGHTINGS = ("action", "torque")


def loss_weights(kind: str) -> np.ndarray:
    """Per-joint weights (10, mean 1) of the squared action error.

    'action': equal. 'torque': (Kp_j * 0.25)^2, so that the loss is the squared error of the PD
    torque an action error causes (one action unit moves the target 0.25 rad, Kp_j N m/rad): the
    ankle (Kp 1.5) counts 44 times less than the hip pitch and knee (Kp 10), whose labels the bench
    cannot afford to miss by as much.
    """
    if kind not in LOSS_WEIGHTINGS:
        raise ValueError(f"loss weighting {kind!r}: choose from {LOSS_WEIGHTINGS}")
    if kind == "action":
        return np.ones(10)
    from rl_bridge.distill.labels import eco_gains

    w = (eco_gains()[0] * 0.25) ** 2
    return w / w.mean()


@dataclass(frozen=True)
class BCConfig:
    """Learning rate (Adam), batch size, the std stored for RL fine-tuning, network sizes, seed."""

    learning_rate: float = 1e-3
    batch_size: int = 512
    init_std: float = 0.3
    actor_hidden: tuple[int, ...] = (512, 256, 128)
    critic_hidden: tuple[int, ...] = (768, 256, 128)
    seed: int = 0
    loss_weighting: str = "action"

    def __post_init__(self):
        if self.loss_weighting not in LOSS_WEIGHTINGS:
            raise ValueError(f"BCConfig.loss_weighting={self.loss_weighting!r}: choose from {LOSS_WEIGHTINGS}")
        if not (0.0 < self.learning_rate <= 1.0):
            raise ValueError(f"BCConfig.learning_rate={self.learning_rate} is outside (0, 1]")
        if not (1 <= self.batch_size <= 1 << 16):
            raise ValueError(f"BCConfig.batch_size={self.batch_size} is outside [1, 65536]")
        if not (0.0 < self.init_std <= 10.0):
            raise ValueError(f"BCConfig.init_std={self.init_std} is outside (0, 10]")


class BCTrainer:
    """Trains the actor of an ECO ActorCritic on (observation, label) batches; resumable."""

    def __init__(self, config: BCConfig | None = None):
        self.cfg = cfg = config or BCConfig()
        torch.manual_seed(cfg.seed)
        self.net = ActorCritic(ECO_SPEC.obs_dim, NUM_CRITIC_OBS, 10, cfg.actor_hidden, cfg.critic_hidden,
                               num_costs=1, init_std=cfg.init_std)
        self.optimizer = torch.optim.Adam(self.net.actor.parameters(), lr=cfg.learning_rate)
        self.steps = 0
        self.losses: list[float] = []
        self._weights = torch.as_tensor(loss_weights(cfg.loss_weighting), dtype=torch.float32)

    def train(self, sampler, steps: int, log_every: int = 100) -> list[float]:
        """``steps`` gradient steps on batches of ``sampler.sample``; returns the mean loss of each
        ``log_every`` steps (also appended to ``self.losses``)."""
        out, acc = [], []
        self.net.train()
        for _ in range(int(steps)):
            obs, label, _ = sampler.sample(self.cfg.batch_size)
            pred = self.net.actor(torch.as_tensor(obs))
            loss = torch.mean(self._weights * (pred - torch.as_tensor(label)) ** 2)
            self.optimizer.zero_grad()
            loss.backward()
            self.optimizer.step()
            acc.append(float(loss.detach()))
            self.steps += 1
            if len(acc) == log_every:
                out.append(float(np.mean(acc)))
                acc = []
        if acc:
            out.append(float(np.mean(acc)))
        self.losses.extend(out)
        return out

    def evaluate(self, obs: np.ndarray, label: np.ndarray, batch: int = 4096) -> float:
        """Mean squared error of the actor's mean on (obs, label)."""
        self.net.eval()
        total, n = 0.0, 0
        with torch.no_grad():
            for i in range(0, len(obs), batch):
                o = torch.as_tensor(np.asarray(obs[i:i + batch], dtype=np.float32))
                err = self.net.actor(o) - torch.as_tensor(np.asarray(label[i:i + batch], dtype=np.float32))
                total += float((err ** 2).mean(-1).sum())
                n += len(o)
        return total / max(n, 1)

    def state_dict(self, infos: dict | None = None) -> dict:
        return {"model_state_dict": self.net.state_dict(), "architecture": self.net.architecture(),
                "optimizer_state_dict": self.optimizer.state_dict(), "iter": self.steps,
                "infos": dict(infos or {}), "bc": {"config": asdict(self.cfg), "losses": list(self.losses)}}

    def save(self, path: str | os.PathLike, infos: dict | None = None) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        torch.save(self.state_dict(infos), tmp)
        os.replace(tmp, path)
        return path

    def load(self, path: str | os.PathLike) -> dict:
        """Restore weights, optimizer and counters from a checkpoint; return its ``infos``."""
        state = torch.load(str(path), map_location="cpu", weights_only=True)
        self.net.load_state_dict(state["model_state_dict"])
        self.optimizer.load_state_dict(state["optimizer_state_dict"])
        self.steps = int(state["iter"])
        self.losses = list(state.get("bc", {}).get("losses", []))
        return dict(state.get("infos", {}))
