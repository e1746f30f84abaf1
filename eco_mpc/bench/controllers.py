"""Controllers by spec for the bench (built by :func:`eco_mpc.registry.make_controller`: 'stand', 'mpc',
'policy:PATH', 'py:MODULE:FACTORY'), their identity for result rows, and the up-front check of a list."""

from __future__ import annotations


def build_controller(spec: str, options: dict | None = None):
    """The registry's controller for ``spec`` with a copy of the sweep's controller options."""
    from eco_mpc.registry import make_controller

    return make_controller(spec, **dict(options or {}))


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


def check_controllers(specs, options: dict | None = None) -> dict[str, str]:
    """Build each controller once before a sweep, so that a bad spec or option is one clear error
    instead of a sweep of failed cases. Errors raised while running stay per-case results. Returns
    {spec: runtime} for the policy controllers (the runtime their load chose)."""
    from eco_mpc.config import ConfigError

    runtimes = {}
    for spec in specs:
        try:
            controller = build_controller(spec, options)
        except ConfigError:
            raise
        except Exception as exc:  # noqa: BLE001 - re-raised with the spec named
            raise ValueError(f"controller {spec!r} cannot be built: {type(exc).__name__}: {exc}") from exc
        runtime = getattr(getattr(controller, "policy", None), "runtime", None)
        if runtime is not None:
            runtimes[spec] = runtime
    return runtimes
