"""Whole-body QP timing per back end: python -m benchmarks.wbc_qp [--ticks N]

Two QP sequences of realistic states:
  double stance: the states of a closed-loop MuJoCo run of the BalanceController (standing, then a
    forward push of 1 N s), solved again with each back end in the same order;
  single stance: the same states with the left foot in swing (ankle target 2 cm above where it is,
    zero force bounds on its points), CoM xy damped only, CoM target over the right foot.
Prints median / p99 / max of the QP solve and of the whole WBC step (model update, assembly, solve,
torque recovery), in microseconds, measured with time.perf_counter, and the solver's failures and
cold retries. '--solvers qpsolvers:daqp' runs a back end through the qpsolvers wrapper, to measure its
overhead against the native call. Numbers on a shared machine move by tens of percent between runs.
"""

from __future__ import annotations

import argparse

import numpy as np

from eco_mpc.controllers.balance import BalanceController
from eco_mpc.simulator import Push, Simulator
from models.pinocchio_robot import PinocchioRobot
from planners.qp import SOLVERS, check_solver_name
from wbc.config import WBCConfig, standing_wbc_config
from wbc.controller import WholeBodyController
from wbc.targets import SwingTarget, WBCTargets


def record_states(robot, ticks: int):
    """(q, v) of a standing run with a push at 0.3 s, and the controller's standing targets."""
    sim = Simulator()
    truth = sim.reset("vendor_stance", seed=0)
    ctrl = BalanceController(robot)
    # the controller reads the sensors, as on the bench; the recorded states are the true ones
    sensors = sim.sense()
    ctrl.reset(sensors)
    sim.add_push(Push.from_direction(0.3, 0.1, 10.0, 0.0))
    states = []
    for _ in range(ticks):
        states.append(robot.from_state(truth))
        truth = sim.step(ctrl.step(sensors, sensors.t))
        sensors = sim.sense()
    return states, ctrl.targets


def single_stance_targets(wbc, q, v, stand: WBCTargets) -> WBCTargets:
    kin = wbc.kin
    kin.update(q, v)
    ankle = kin.frame_placement("ankle_l").translation.copy()
    com = stand.com.copy()
    com[:2] = kin.contact_pos[2:4, :2].mean(axis=0)
    return WBCTargets(contact=np.array([False, False, True, True]), com=com, posture=stand.posture,
                      base_rot=stand.base_rot, com_xy_damped_only=True,
                      swing={"l": SwingTarget(ankle + np.array([0.0, 0.0, 0.02]))})


def bench(robot, states, stand_targets, solver: str, single: bool) -> dict:
    cfg = WBCConfig(solver=solver) if single else standing_wbc_config(solver=solver)
    wbc = WholeBodyController(robot, cfg)
    targets = [single_stance_targets(wbc, q, v, stand_targets) for q, v in states] if single else None
    wbc.reset_stats()
    for k, (q, v) in enumerate(states):
        wbc.solve(q, v, targets[k] if single else stand_targets)
    return wbc.stats()


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ticks", type=int, default=2000, help="QP ticks per sequence (default 2000)")
    parser.add_argument("--solvers", nargs="*", default=list(SOLVERS),
                        help=f"back ends: {', '.join(SOLVERS)} or qpsolvers:<name>")
    args = parser.parse_args(argv)
    if args.ticks < 1:
        parser.error(f"--ticks must be at least 1, got {args.ticks}")
    for name in args.solvers:
        check_solver_name(name, "--solvers")
    robot = PinocchioRobot()
    states, stand = record_states(robot, args.ticks)
    qp = WholeBodyController(robot).qp
    print(f"whole-body QP: {qp.n} variables, {qp.n_eq} equalities, {qp.n_in} inequalities; "
          f"{args.ticks} ticks per sequence")
    print(f"{'sequence':<14}{'solver':<20}{'fails':>6}{'retries':>8}{'solve med':>11}{'p99':>9}{'max':>9}"
          f"{'step med':>11}{'p99':>9}{'max':>9}   (us)")
    for single in (False, True):
        for solver in args.solvers:
            s = bench(robot, states, stand, solver, single)
            so, st = s["solve_time"], s["step_time"]
            name = "single stance" if single else "double stance"
            print(f"{name:<14}{solver:<20}{s['qp_failures']:>6}{s['cold_retries']:>8}{so['median_us']:>11.0f}"
                  f"{so['p99_us']:>9.0f}{so['max_us']:>9.0f}{st['median_us']:>11.0f}{st['p99_us']:>9.0f}"
                  f"{st['max_us']:>9.0f}")


if __name__ == "__main__":
    main()
