"""Training loops. :class:`OnPolicyRunner` drives the algorithms of :mod:`rl_bridge.algorithms`."""

from rl_bridge.runners.on_policy import OnPolicyRunner, RunnerConfig

__all__ = ["OnPolicyRunner", "RunnerConfig"]
