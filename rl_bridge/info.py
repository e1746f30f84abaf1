"""What a policy file is: format, sizes, and which observation layout it fits (``eco-mpc policy info``)."""

from __future__ import annotations

from pathlib import Path

from rl_bridge.observations import SPECS
from rl_bridge.policies import detect_format, load_policy


def policy_info(path: Path | str) -> dict:
    """Describe the policy at ``path`` as a JSON-ready dict.

    Keys: path, format, obs_dim, action_dim, layer_sizes (actor widths or None), obs_spec (the name
    of the shipped layout whose input size matches, or None), obs_spec_candidates (every layout
    whose frame size divides obs_dim, with the history length that would give it), action_ok (10 leg
    actions), plus what the file reveals (critic_sizes, cost_critic_sizes, std, iteration, ...).
    """
    path = Path(path)
    fmt = detect_format(path)
    policy = load_policy(path, format=fmt, action_dim=None)
    info = policy.describe()
    exact = [name for name, s in SPECS.items() if s.obs_dim == policy.obs_dim]
    info["obs_spec"] = exact[0] if exact else None
    info["obs_spec_candidates"] = [
        {"name": name, "frame_size": s.frame_size, "history": policy.obs_dim // s.frame_size}
        for name, s in SPECS.items() if policy.obs_dim % s.frame_size == 0
    ]
    info["action_ok"] = policy.action_dim == 10
    return info
