"""Small diagnostic controllers to exercise the bench itself (use as 'py:eco_mpc.bench.probes:NAME').

- :func:`raising`: holds the stance, then raises at ``raise_at_s``: a case that errors.
- :func:`stand_and_sway`: holds the stance and shifts its hip roll sinusoidally; never lifts a foot.
"""

from __future__ import annotations

import numpy as np

from eco_mpc.actuator import ActuatorCommand
from eco_mpc.controllers.joint_pd import JointPDController
from models import bruce_data as bd


class RaisingController(JointPDController):
    name = "raising"

    def __init__(self, raise_at_s: float = 0.05):
        super().__init__(bd.POSES["vendor_stance"], kp=(30.0, 40.0, 40.0, 40.0, 20.0), kd=(1.0, 1.0, 1.0, 1.0, 0.5))
        self.raise_at_s = float(raise_at_s)

    def step(self, state, t):
        if t >= self.raise_at_s:
            raise RuntimeError(f"probe controller raised on purpose at t = {t:.3f} s")
        return super().step(state, t)

    def config(self) -> dict:
        return {"type": "raising", "raise_at_s": self.raise_at_s}


def raising(raise_at_s: float = 0.05) -> RaisingController:
    return RaisingController(raise_at_s)


class SwayController(JointPDController):
    """Stance PD with hip roll offsets amp sin(2 pi f t) on both legs (rad, Hz)."""

    name = "sway"

    def __init__(self, amplitude_rad: float = 0.03, frequency_hz: float = 1.0):
        super().__init__(bd.POSES["vendor_stance"], kp=(30.0, 40.0, 40.0, 40.0, 20.0), kd=(1.0, 1.0, 1.0, 1.0, 0.5))
        self.amplitude_rad = float(amplitude_rad)
        self.frequency_hz = float(frequency_hz)
        self.speed = 0.0

    def set_command(self, vx, vy=0.0, yaw_rate=0.0, stop=False):
        self.speed = float(vx)

    def step(self, state, t):
        q = self.pose.copy()
        d = self.amplitude_rad * np.sin(2 * np.pi * self.frequency_hz * t)
        q[2] += d
        q[7] += d
        return ActuatorCommand(q_des=q, kp=self.kp, kd=self.kd)

    def config(self) -> dict:
        return {"type": "sway", "amplitude_rad": self.amplitude_rad, "frequency_hz": self.frequency_hz}

    def stats(self) -> dict:
        return {"commanded_speed": self.speed}


def stand_and_sway(amplitude_rad: float = 0.03, frequency_hz: float = 1.0) -> SwayController:
    return SwayController(amplitude_rad, frequency_hz)
