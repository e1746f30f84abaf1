"""Batched BRUCE training environment on the bench's MuJoCo model (MuJoCo on CPU, or MuJoCo Warp).

``BruceEnv(EnvConfig(...))``: ``reset() -> (obs, critic_obs)``, ``step(actions) -> (obs, critic_obs,
rewards, costs, dones, timeouts, info)``. See :mod:`rl_bridge.env.bruce_env`.
"""

from rl_bridge.env.backend import BatchState, PhysicsBackend
from rl_bridge.env.bruce_env import BruceEnv
from rl_bridge.env.config import (CommandConfig, DisturbanceConfig, EnvConfig, RandomizationConfig, RewardConfig,
                                  TABLE_I_SCALES, fixed_randomization, no_disturbances)
from rl_bridge.env.costs import COST_NAMES, energy_limit_for_estimate

__all__ = ["BatchState", "BruceEnv", "COST_NAMES", "CommandConfig", "DisturbanceConfig", "EnvConfig",
           "PhysicsBackend", "RandomizationConfig", "RewardConfig", "TABLE_I_SCALES", "energy_limit_for_estimate",
           "fixed_randomization", "no_disturbances"]
