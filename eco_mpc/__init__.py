"""eco-mpc: a control lab for the BRUCE humanoid on one MuJoCo bench.

The Python API (everything below is importable from ``eco_mpc`` directly; modules load on first use)::

    from eco_mpc import CommandEvent, make_controller, run_controller

    walker = make_controller("mpc")                  # or "stand", "policy:FILE.pt", "py:MODULE:FACTORY"
    result = run_controller(walker, 10.0, commands=[CommandEvent(0.0, vx=0.1)], window_start_s=5.0)
    print(result.summary["mean_speed_mps"], result.summary["mech_power_w"], result.summary["fell"])

The start pose comes from the controller (a policy starts from its training pose). Pieces:

- the plant: :class:`Simulator`, :class:`SimConfig`, :class:`Push`, :class:`RobotState`;
- the one actuator interface: :class:`ActuatorCommand`, :class:`ActuatorConfig`, :class:`ActuatorInterface`;
- the runner: :func:`run_controller`, :class:`CommandEvent`, :class:`RunResult` (``.summary``,
  ``.trajectory``, ``.save(dir)``; files in docs/outputs.md);
- the controller registry: :func:`make_controller`, :func:`controller_settings`, :func:`start_pose`,
  the :class:`Controller` protocol, :class:`StandConfig`;
- meters and benches: :class:`EnergyMeter`, :func:`run_energy_bench`, :func:`run_push_sweep`,
  :func:`run_fault_bench`, :class:`BenchSetup` (the sim / actuator / controller sections a sweep shares);
- configuration: :func:`build_config` (a typed config from a dict of fields, errors naming the field),
  :class:`ConfigError`.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "Simulator": "eco_mpc.simulator", "SimConfig": "eco_mpc.simulator", "Push": "eco_mpc.simulator",
    "RobotState": "eco_mpc.state",
    "ActuatorCommand": "eco_mpc.actuator", "ActuatorConfig": "eco_mpc.actuator",
    "ActuatorInterface": "eco_mpc.actuator",
    "run_controller": "eco_mpc.runner", "CommandEvent": "eco_mpc.runner", "RunResult": "eco_mpc.runner",
    "make_controller": "eco_mpc.registry", "controller_settings": "eco_mpc.registry",
    "start_pose": "eco_mpc.registry", "StandConfig": "eco_mpc.registry",
    "Controller": "eco_mpc.controllers",
    "EnergyMeter": "eco_mpc.energy",
    "run_energy_bench": "eco_mpc.bench.energy_bench", "run_push_sweep": "eco_mpc.bench.push_sweep",
    "run_fault_bench": "eco_mpc.bench.faults",
    "BenchSetup": "eco_mpc.bench.cases",
    "build_config": "eco_mpc.config", "ConfigError": "eco_mpc.config",
}
_RENAMED = {"build_config": "build"}

__all__ = sorted(_EXPORTS) + ["__version__"]


def _version() -> str:
    from importlib import metadata

    try:
        return metadata.version("eco-mpc")
    except metadata.PackageNotFoundError:
        return "unknown"


__version__ = _version()


def __getattr__(name: str):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), _RENAMED.get(name, name))
        globals()[name] = value
        return value
    raise AttributeError(f"module 'eco_mpc' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
