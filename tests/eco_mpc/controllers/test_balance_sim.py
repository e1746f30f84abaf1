"""BalanceController on the MuJoCo bench: stands 3 s and survives a forward push of 1 N s."""

from __future__ import annotations

import numpy as np

from eco_mpc.controllers.protocol import Controller
from eco_mpc.falls import detect_fall
from eco_mpc.simulator import Push, Simulator
from eco_mpc.controllers.balance import BalanceController


def _run(robot, seconds: float, push: Push | None = None, seed: int = 0):
    sim = Simulator()
    state = sim.reset("vendor_stance", seed=seed)
    ctrl = BalanceController(robot)
    ctrl.reset(sim.sense())
    if push is not None:
        sim.add_push(push)
    com_err = []
    sensors = None
    for _ in range(int(round(seconds / sim.dt))):
        sensors = sim.sense()
        state = sim.step(ctrl.step(sensors, sensors.t))
        fall = detect_fall(state, sim.nominal_base_height)
        if fall is not None:
            return ctrl, fall, com_err
        com_err.append(np.linalg.norm(ctrl.wbc.kin.com[:2] - ctrl.targets.com[:2]))
    return ctrl, None, com_err


def test_balance_controller_follows_the_protocol(robot):
    ctrl = BalanceController(robot)
    assert isinstance(ctrl, Controller)
    assert ctrl.config()["type"] == "wbc_balance"


def test_stands_three_seconds_without_qp_failures(robot):
    ctrl, fall, com_err = _run(robot, 3.0)
    assert fall is None
    stats = ctrl.stats()
    assert stats["qp_failures"] == 0
    assert stats["ticks"] == 3000
    # the CoM settles over the support centre (it starts about 8 mm off it)
    assert com_err[-1] < 2e-3


def test_recovers_a_small_forward_push(robot):
    ctrl, fall, com_err = _run(robot, 3.0, Push.from_direction(0.5, 0.1, 10.0, 0.0), seed=1)
    assert fall is None
    assert ctrl.stats()["qp_failures"] == 0
    assert max(com_err) > 0.01, "the push did not move the CoM"
    assert com_err[-1] < 5e-3
