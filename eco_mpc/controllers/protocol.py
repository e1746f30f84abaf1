"""The controllers' common protocol: what the bench drives."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from eco_mpc.actuator import ActuatorCommand
from eco_mpc.state import SensorReadout


@runtime_checkable
class Controller(Protocol):
    """What the bench drives. A controller sees only the robot's :class:`SensorReadout` (encoders,
    IMU, motor torques) and answers with an :class:`ActuatorCommand`; it never touches the simulator.

    ``name`` identifies it in reports and ``config()`` returns a JSON-ready dict of its settings.
    ``stats()`` returns its own run statistics (solver failures, tick times); the bench files them
    under ``controller_stats``, apart from its own verdict.

    Optional members the bench looks for: ``start_pose`` (a pose name or 16 joint values),
    ``actuator_config()`` (the actuator settings the controller needs, e.g. a torque clamp),
    ``set_command(vx, vy, yaw_rate, stop=False)``, ``estimated_state()`` (its base state estimate,
    scored by the bench against the ground truth) and ``privileged`` (True only for a labelled
    ablation that receives the ground truth in ``SensorReadout.truth``).
    """

    name: str

    def reset(self, sensors: SensorReadout) -> None: ...

    def step(self, sensors: SensorReadout, t: float) -> ActuatorCommand: ...

    def config(self) -> dict: ...

    def stats(self) -> dict: ...
