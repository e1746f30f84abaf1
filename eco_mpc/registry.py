"""Controllers by name, so that the bench and the CLI never import a controller's internals.

Specs: 'stand' (joint PD holding the vendor stance), 'mpc' (the DCM/WBC walker), 'policy:PATH' (a learned
policy loaded by rl_bridge.load_policy).
"""

from __future__ import annotations

from dataclasses import dataclass

from models import bruce_data as bd


@dataclass
class StandConfig:
    """Joint PD gains for holding the vendor stance: per leg (yaw, pitch, roll, knee, ankle)."""

    kp: tuple = (30.0, 40.0, 40.0, 40.0, 20.0)
    kd: tuple = (1.0, 1.0, 1.0, 1.0, 0.5)
    pose: str = "vendor_stance"

    def __post_init__(self):
        if len(self.kp) != 5 or len(self.kd) != 5:
            raise ValueError("StandConfig.kp and kd need 5 values (yaw, pitch, roll, knee, ankle)")
        if any(not (0 <= g <= 500) for g in self.kp) or any(not (0 <= g <= 50) for g in self.kd):
            raise ValueError("StandConfig gains out of range: kp in [0, 500], kd in [0, 50]")
        if self.pose not in bd.POSES:
            raise ValueError(f"StandConfig.pose {self.pose!r} is not one of {sorted(bd.POSES)}")


def make_controller(spec: str, **options):
    """A controller from its spec string. ``options`` is the 'controller' config section: fields of
    StandConfig for 'stand', of WalkerConfig for 'mpc', of PolicyControllerConfig for 'policy:PATH',
    and keyword arguments of the factory for 'py:MODULE:FACTORY' (any importable callable returning an
    object that speaks the controller protocol). Specs are strings so that they travel to pool and Dask
    workers and into result files unchanged."""
    from eco_mpc.config import build

    if spec == "stand":
        cfg = options.pop("stand_config", None) or build(StandConfig, options, "controller")
        from eco_mpc.controllers.joint_pd import JointPDController

        return JointPDController(bd.POSES[cfg.pose], kp=cfg.kp, kd=cfg.kd)
    if spec == "mpc":
        from eco_mpc.controllers.walker import MPCWalker, WalkerConfig

        return MPCWalker(build(WalkerConfig, options, "controller"))
    if spec.startswith("policy:") or spec == "policy":
        path = spec.split(":", 1)[1] if ":" in spec else options.pop("policy_path", None)
        if not path:
            raise ValueError("a policy controller needs a path: 'policy:PATH' or --policy PATH")
        from rl_bridge.policies import load_policy
        from eco_mpc.controllers.policy import PolicyController

        return PolicyController(load_policy(path), **options)
    if spec.startswith("py:"):
        import importlib

        target = spec[3:]
        if ":" not in target:
            raise ValueError(f"controller spec {spec!r}: expected 'py:MODULE:FACTORY'")
        module, attr = target.split(":", 1)
        factory = getattr(importlib.import_module(module), attr, None)
        if factory is None:
            raise ValueError(f"controller spec {spec!r}: {module} has no attribute {attr!r}")
        return factory(**options)
    raise ValueError(f"unknown controller {spec!r}; use 'stand', 'mpc', 'policy:PATH' or 'py:MODULE:FACTORY'")


def start_pose(controller) -> str:
    """The pose a controller starts from (its own default_pose_name, else the vendor stance)."""
    return getattr(controller, "start_pose", "vendor_stance")
