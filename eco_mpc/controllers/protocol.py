"""The controllers' common protocol: what the bench drives."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from eco_mpc.actuator import ActuatorCommand
from eco_mpc.state import RobotState


@runtime_checkable
class Controller(Protocol):
    """What the bench drives. A controller sees only :class:`RobotState` and answers with an
    :class:`ActuatorCommand`; it never touches the simulator.

    ``name`` identifies it in reports and ``config()`` returns a JSON-ready dict of its settings.
    ``stats()`` may return run statistics (solver failures, tick times) for the summary.
    """

    name: str

    def reset(self, state: RobotState) -> None: ...

    def step(self, state: RobotState, t: float) -> ActuatorCommand: ...

    def config(self) -> dict: ...

    def stats(self) -> dict: ...
