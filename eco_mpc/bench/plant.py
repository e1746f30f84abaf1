"""Typed plant configs and model facts from a sweep's plain-dict setup (built inside each worker)."""

from __future__ import annotations

from functools import lru_cache

from eco_mpc.bench.cases import BenchSetup


def configs(setup: BenchSetup):
    """(SimConfig, actuator overrides) from the setup's 'sim' and 'actuator' sections. The actuator
    section overrides only the fields it names of the controller's own actuator settings (see
    ``eco_mpc.runner.resolve_actuator_config``); its values are checked here."""
    from eco_mpc.actuator import ActuatorConfig
    from eco_mpc.config import build
    from eco_mpc.simulator import SimConfig

    sim = build(SimConfig, setup.sim, "sim")
    overrides = dict(setup.actuator or {})
    checked = build(ActuatorConfig, overrides, "actuator")
    return sim, {k: getattr(checked, k) for k in overrides}


@lru_cache(maxsize=8)
def _mass(model_path: str | None) -> float:
    import numpy as np

    from models.loaders import load_mujoco

    return float(np.sum(load_mujoco(model_path).body_mass))


def model_mass_kg(setup: BenchSetup) -> float | None:
    """Total mass (kg) of the model the setup names; None if it cannot be loaded (the row says why)."""
    try:
        return _mass((setup.sim or {}).get("model_path"))
    except Exception:  # noqa: BLE001 - a failed row must still be written
        return None
