"""Learning algorithms for (constrained) RL on the rsl_rl layout.

Classes share one runner interface (see :class:`rl_bridge.algorithms.ppo.PPO`):
``init_storage``, ``act``, ``process_env_step``, ``compute_returns``, ``update``, ``state_dict`` /
``load_state_dict`` and ``variant``. Build them by name with :func:`make_algorithm`.
"""

from rl_bridge.algorithms.config import (AlgorithmConfig, CRPOConfig, IPOConfig, P3OConfig, PPOConfig,
                                         ShapingConfig)
from rl_bridge.algorithms.crpo import CRPO
from rl_bridge.algorithms.ipo import IPO, IPOECO
from rl_bridge.algorithms.p3o import P3O
from rl_bridge.algorithms.ppo import PPO
from rl_bridge.algorithms.ppo_lagrangian import PIDLagrangian, PPOLagrangian
from rl_bridge.algorithms.ppo_shaped import ShapedPPO
from rl_bridge.algorithms.registry import ALGORITHMS, default_config, make_algorithm

__all__ = ["ALGORITHMS", "AlgorithmConfig", "CRPO", "CRPOConfig", "IPO", "IPOConfig", "IPOECO", "P3O",
           "P3OConfig", "PIDLagrangian", "PPO", "PPOConfig", "PPOLagrangian", "ShapedPPO", "ShapingConfig",
           "default_config", "make_algorithm"]
