"""rl_bridge: learned policies on the bench and the ECO trainer.

The Python API (importable from ``rl_bridge`` directly; torch and onnxruntime load on first use)::

    from rl_bridge import export_policy, load_policy

    policy = load_policy("runs/eco/latest.pt")       # checkpoint, TorchScript or ONNX (detected)
    actions = policy(observation)                      # (obs_dim,) or (B, obs_dim) -> actions
    export_policy("runs/eco/latest.pt", "onnx", "policy.onnx")   # checked to 1e-5

- :func:`load_policy`, :class:`Policy`, :func:`detect_format`, :data:`RUNTIMES` (torch, onnxruntime,
  or 'auto': the faster that gives the same actions within 1e-5);
- :func:`policy_info` (what ``eco-mpc policy info`` prints);
- :func:`export_onnx`, :func:`export_torchscript`, :func:`export_policy` (export and check);
- observation layouts: :class:`ObservationSpec`, :data:`ECO_SPEC`, :func:`get_spec`.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "load_policy": "rl_bridge.policies", "Policy": "rl_bridge.policies", "detect_format": "rl_bridge.policies",
    "RUNTIMES": "rl_bridge.policies",
    "policy_info": "rl_bridge.info",
    "export_onnx": "rl_bridge.exporters", "export_torchscript": "rl_bridge.exporters",
    "export_policy": "rl_bridge.exporters",
    "ObservationSpec": "rl_bridge.observations", "ECO_SPEC": "rl_bridge.observations",
    "get_spec": "rl_bridge.observations",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'rl_bridge' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
