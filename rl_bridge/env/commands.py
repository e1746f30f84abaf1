"""Velocity commands (vx m/s, vy m/s, yaw rate rad/s), each uniform in its configured range."""

from __future__ import annotations

import numpy as np

from rl_bridge.env.config import CommandConfig


def sample_commands(cfg: CommandConfig, k: int, rng: np.random.Generator) -> np.ndarray:
    """(k, 3) commands."""
    out = np.empty((k, 3))
    for j, r in enumerate((cfg.vx, cfg.vy, cfg.yaw_rate)):
        out[:, j] = rng.uniform(r[0], r[1], size=k) if r[1] > r[0] else r[0]
    return out
