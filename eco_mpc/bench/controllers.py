"""Controllers by spec for the bench: everything :func:`eco_mpc.registry.make_controller` knows
('stand', 'mpc', 'policy:PATH') plus 'py:MODULE:FACTORY', any importable factory returning an object that
speaks the controller protocol (reset, step, and optionally name, config, stats, set_command).

The spec is a string so that it travels to pool and Dask workers and into the results unchanged.
"""

from __future__ import annotations

import importlib

from eco_mpc.config import build


def build_controller(spec: str, options: dict | None = None):
    options = dict(options or {})
    if spec.startswith("py:"):
        target = spec[3:]
        if ":" not in target:
            raise ValueError(f"controller spec {spec!r}: expected 'py:MODULE:FACTORY'")
        module, attr = target.split(":", 1)
        factory = getattr(importlib.import_module(module), attr, None)
        if factory is None:
            raise ValueError(f"controller spec {spec!r}: {module} has no attribute {attr!r}")
        return factory(**options)
    from eco_mpc.registry import StandConfig, make_controller

    if spec == "stand":
        stand = options.pop("stand_config", None)
        if stand is None:
            stand = build(StandConfig, options, "controller")
        return make_controller("stand", stand_config=stand)
    return make_controller(spec, **options)


def controller_identity(controller) -> tuple[str, dict]:
    """(name, JSON-ready configuration) of a built controller."""
    name = getattr(controller, "name", type(controller).__name__)
    config = controller.config() if hasattr(controller, "config") else {}
    return str(name), config


def split_specs(text: str) -> list[str]:
    """'mpc,policy:a.pt,stand' -> ['mpc', 'policy:a.pt', 'stand'] (no empty items, order kept)."""
    specs = [s.strip() for s in text.split(",") if s.strip()]
    if not specs:
        raise ValueError("no controller given: e.g. --controllers mpc,policy:PATH")
    if len(set(specs)) != len(specs):
        raise ValueError(f"controller list {text!r} names a controller twice")
    return specs


def check_controllers(specs, options: dict | None = None) -> None:
    """Build each controller once before a sweep, so that a bad spec or option is one clear error
    instead of a sweep of failed cases. Errors raised while running stay per-case results."""
    for spec in specs:
        try:
            build_controller(spec, options)
        except Exception as exc:  # noqa: BLE001 - re-raised with the spec named
            raise ValueError(f"controller {spec!r} cannot be built: {type(exc).__name__}: {exc}") from exc
