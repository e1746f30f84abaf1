"""PID-Lagrangian (Stooke, Achiam, Abbeel, ICML 2020): :class:`PIDLagrangian` lives beside
:class:`~rl_bridge.algorithms.ppo_lagrangian.PPOLagrangian`, whose loss it shares; this module is its
import path."""

from rl_bridge.algorithms.ppo_lagrangian import PIDLagrangian

__all__ = ["PIDLagrangian"]
