"""Controllers by name, so that the bench and the CLI never import a controller's internals.

Specs: 'stand' (joint PD holding the vendor stance), 'mpc' (the DCM/WBC walker), 'mpc:FIELD=VALUE[:...]'
(the walker with fields of its config section set, e.g. 'mpc:gait=library' or
'mpc:gait=library:library.posture_weight=0.5'), 'policy:PATH' (a learned policy loaded by
rl_bridge.load_policy), 'py:MODULE:FACTORY' (any importable factory).

Each kind has one typed 'controller' config section (:func:`controller_settings`), validated whole
before a controller is built: StandConfig, the walker's WalkerConfig (with its planner, swing, wbc and
feedback sub-sections) and :class:`PolicySettings`; for 'py:' specs the section is the factory's
keyword arguments, checked against its signature.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, fields

from models import bruce_data as bd

CONTROLLER_KINDS = ("stand", "mpc", "policy", "py")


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


def _policy_settings_class():
    from eco_mpc.controllers.policy import PolicyControllerConfig
    from rl_bridge.policies import RUNTIMES

    @dataclass
    class PolicySettings(PolicyControllerConfig):
        """The policy controller's settings (PolicyControllerConfig) plus the inference runtime:
        'auto' (the faster of torch and onnxruntime that gives the same actions within 1e-5),
        'torch' or 'onnxruntime'."""

        runtime: str = "auto"

        def __post_init__(self):
            super().__post_init__()
            if self.runtime not in RUNTIMES:
                raise ValueError(f"PolicySettings.runtime must be one of {RUNTIMES}, got {self.runtime!r}")

        def controller_config(self) -> PolicyControllerConfig:
            return PolicyControllerConfig(**{f.name: getattr(self, f.name) for f in fields(PolicyControllerConfig)})

    return PolicySettings


_POLICY_SETTINGS = None


def policy_settings_class():
    """:class:`PolicySettings` (built on first use: it needs rl_bridge's observation specs)."""
    global _POLICY_SETTINGS
    if _POLICY_SETTINGS is None:
        _POLICY_SETTINGS = _policy_settings_class()
    return _POLICY_SETTINGS


def controller_kind(spec: str) -> str:
    """'stand', 'mpc', 'policy' or 'py' for a spec; ValueError naming the accepted forms."""
    if spec in ("stand", "mpc"):
        return spec
    if spec.startswith("mpc:"):
        return "mpc"
    if spec == "policy" or spec.startswith("policy:"):
        return "policy"
    if spec.startswith("py:"):
        return "py"
    raise ValueError(f"unknown controller {spec!r}; use 'stand', 'mpc', 'mpc:FIELD=VALUE', 'policy:PATH' or "
                     f"'py:MODULE:FACTORY'")


def spec_items(spec: str) -> list[str]:
    """The 'FIELD=VALUE' items of an 'mpc:FIELD=VALUE[:FIELD=VALUE...]' spec (dotted names for
    sub-sections), in the form of ``--set`` overrides; [] for every other spec."""
    if not spec.startswith("mpc:"):
        return []
    from eco_mpc.config import ConfigError

    items = spec[4:].split(":")
    bad = [item for item in items if "=" not in item or not item.split("=", 1)[0].strip()]
    if bad:
        raise ConfigError(f"controller spec {spec!r}: expected 'mpc:FIELD=VALUE[:FIELD=VALUE...]', got {bad[0]!r}")
    return items


def spec_options(spec: str) -> dict:
    """The config fields an 'mpc:FIELD=VALUE[:FIELD=VALUE...]' spec sets, as a nested section
    ('mpc:gait=library:library.posture_weight=0.5' -> {'gait': 'library', 'library': {'posture_weight':
    0.5}}; YAML-typed values); {} for every other spec."""
    from eco_mpc.config import apply_overrides

    return apply_overrides({}, spec_items(spec))


def settings_class(kind: str):
    """The dataclass of the 'controller' section of a controller kind (None for 'py')."""
    if kind == "stand":
        return StandConfig
    if kind == "mpc":
        from eco_mpc.controllers.walker import WalkerConfig

        return WalkerConfig
    if kind == "policy":
        return policy_settings_class()
    if kind == "py":
        return None
    raise ValueError(f"unknown controller kind {kind!r}; known: {', '.join(CONTROLLER_KINDS)}")


def _py_factory(spec: str):
    import importlib

    target = spec[3:]
    if ":" not in target:
        raise ValueError(f"controller spec {spec!r}: expected 'py:MODULE:FACTORY'")
    module, attr = target.split(":", 1)
    factory = getattr(importlib.import_module(module), attr, None)
    if factory is None:
        raise ValueError(f"controller spec {spec!r}: {module} has no attribute {attr!r}")
    return factory


def controller_settings(spec: str, options: dict | None = None):
    """The validated 'controller' section for ``spec``: a typed config (StandConfig, WalkerConfig,
    PolicySettings) or, for 'py:' specs, the options dict once the factory's signature accepts them.
    Raises ConfigError naming the field."""
    from eco_mpc.config import ConfigError, apply_overrides, build

    # the spec's own fields are set over the options, as --set overrides are
    options = apply_overrides(dict(options or {}), spec_items(spec))
    kind = controller_kind(spec)
    if kind != "py":
        return build(settings_class(kind), options, "controller")
    factory = _py_factory(spec)
    try:
        inspect.signature(factory).bind(**options)
    except TypeError as exc:
        params = ", ".join(inspect.signature(factory).parameters) or "none"
        raise ConfigError(f"controller: {spec} does not take these options ({exc}); its parameters: "
                          f"{params}") from None
    except ValueError:  # no signature to check (a builtin): the call decides
        pass
    return options


def make_controller(spec: str, **options):
    """A controller from its spec string. ``options`` is the 'controller' config section (see
    :func:`controller_settings`); for 'stand' a built StandConfig may come as ``stand_config``. Specs
    are strings so that they travel to pool and Dask workers and into result files unchanged."""
    kind = controller_kind(spec)
    if kind == "stand":
        cfg = options.pop("stand_config", None) or controller_settings(spec, options)
        from eco_mpc.controllers.joint_pd import JointPDController

        controller = JointPDController(bd.POSES[cfg.pose], kp=cfg.kp, kd=cfg.kd)
        controller.start_pose = cfg.pose  # the run starts in the pose it holds
        return controller
    if kind == "mpc":
        from eco_mpc.controllers.walker import MPCWalker

        return MPCWalker(controller_settings(spec, options))
    if kind == "policy":
        path = spec.split(":", 1)[1] if ":" in spec else options.pop("policy_path", None)
        if not path:
            raise ValueError("a policy controller needs a path: 'policy:PATH' or --policy PATH")
        settings = controller_settings(spec, options)
        from eco_mpc.controllers.policy import PolicyController
        from rl_bridge.policies import load_policy

        policy = load_policy(path, obs_spec=settings.obs_spec, runtime=settings.runtime)
        return PolicyController(policy, config=settings.controller_config())
    return _py_factory(spec)(**controller_settings(spec, options))


def start_pose(controller) -> str:
    """The pose a controller starts from (its own ``start_pose``, else the vendor stance)."""
    return getattr(controller, "start_pose", "vendor_stance")
