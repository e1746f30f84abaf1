"""Timing of the MPC walker's whole 1 kHz loop: python -m benchmarks.walker_loop [--speed V] [--duration S]

One seeded walk on the MuJoCo bench (the loop of ``eco-mpc walk``, without recording), then:
  whole loop: real-time factor = simulated seconds / wall seconds of run_controller;
  controller tick: MPCWalker.step (estimation, planning, swing curve, WBC, command), median and p99;
  WBC tick: WholeBodyController.solve (assembly, QP, torques), median and p99, and how many ticks ran
    it (the walker solves the QP every WalkerConfig.wbc_period ticks and holds its torques between);
  QP solve: the back end's solve call alone, median and p99;
  planner solve: DCMStepPlanner.solve calls that ran the QP, median;
  simulator step: Simulator.step (actuator model, MuJoCo step, state read-out), median, timed on a
    replay of the run's own commands on a fresh simulator (the same states: the plant is deterministic);
  per tick: the loop's CPU time per 1 ms tick, and how its wall time divides (shares of the mean
    tick, which add up; shares rather than times, since on a shared machine the wall-clock means
    carry the other processes' time): the controller tick (its WBC solves, of which the QP, and the
    planner's solves, each spread over every tick; the rest: estimation, kinematics, swing curve,
    targets, command) and the loop outside the controller (simulator step, sensor model, meters,
    fall rule, runner).
Times are wall-clock (time.perf_counter) in microseconds. On a shared machine they move by tens of
percent with the load, which is printed with them: compare figures from one session, back to back.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from eco_mpc.config import ConfigError
from eco_mpc.registry import make_controller, start_pose
from eco_mpc.runner import CommandEvent, run_controller
from eco_mpc.simulator import Simulator


class _CommandLog:
    """The walker, with every command it returns kept for the simulator replay."""

    def __init__(self, controller):
        self._controller = controller
        self.commands = []

    def __getattr__(self, name):
        return getattr(self._controller, name)

    def step(self, state, t):
        cmd = self._controller.step(state, t)
        self.commands.append(cmd)
        return cmd


def _us(seconds) -> np.ndarray:
    return np.asarray(seconds, dtype=float) * 1e6


def _replay_step_times(commands, pose, seed: int) -> np.ndarray:
    sim = Simulator()
    sim.reset(pose, seed)
    times = np.zeros(len(commands))
    for k, cmd in enumerate(commands):
        t0 = time.perf_counter()
        sim.step(cmd)
        times[k] = time.perf_counter() - t0
    return times


def run(speed: float = 0.1, duration: float = 10.0, seed: int = 0, estimator: str = "kalman",
        filter_sensors: bool = True, wbc_period: int = 1) -> dict:
    """Run the benchmark; returns the figures it prints (microseconds, real-time factor).
    ``filter_sensors`` and ``wbc_period`` set the walker's fields of those names (the read-out filters,
    the QP's period in ticks)."""
    walker = make_controller("mpc", estimator={"kind": estimator, "filter_sensors": filter_sensors},
                             wbc_period=wbc_period)
    log = _CommandLog(walker)
    pose = start_pose(walker)
    cpu0 = time.process_time()
    result = run_controller(log, duration, seed=seed, pose=pose, commands=[CommandEvent(0.0, speed)],
                            window_start_s=min(5.0, duration / 2), record=False)
    cpu = time.process_time() - cpu0
    s = result.summary
    wbc = walker.wbc.stats()
    planner_us = _us(walker.planner.stats.solve_times_s)
    sim_us = _us(_replay_step_times(log.commands, pose, seed))
    ctrl = walker.tick_timer.summary()
    n_ticks = max(walker.tick_timer.count, 1)
    loop_us = s["wall_time_s"] * 1e6 / n_ticks
    ctrl_mean = walker.tick_timer.mean_us()
    # the QP runs on some ticks only (WalkerConfig.wbc_period): its time spread over every tick
    per_tick = {name: timer.mean_us() * timer.count / n_ticks
                for name, timer in (("wbc", walker.wbc.step_timer), ("qp", walker.wbc.solve_timer))}
    return {
        "tick_mean_us": loop_us, "controller_mean_us": ctrl_mean, "wbc_mean_us": per_tick["wbc"],
        "qp_mean_us": per_tick["qp"], "wbc_solves": walker.wbc.step_timer.count,
        "planner_per_tick_us": float(np.sum(planner_us)) / n_ticks, "outside_controller_us": loop_us - ctrl_mean,
        "steps_ticks": n_ticks, "sim_time_s": s["sim_time_s"], "wall_time_s": s["wall_time_s"], "real_time_factor": s["real_time_factor"],
        "cpu_time_s": cpu, "cpu_real_time_factor": s["sim_time_s"] / cpu if cpu > 0 else float("nan"),
        "fell": s["fell"], "steps": s["controller_stats"]["steps"], "qp_failures": s["controller_stats"]["qp_failures"],
        "estimation": s["estimation"],
        "controller_median_us": ctrl["median_us"], "controller_p99_us": ctrl["p99_us"],
        "wbc_median_us": wbc["step_time"]["median_us"], "wbc_p99_us": wbc["step_time"]["p99_us"],
        "qp_median_us": wbc["solve_time"]["median_us"], "qp_p99_us": wbc["solve_time"]["p99_us"],
        "planner_median_us": float(np.median(planner_us)) if len(planner_us) else float("nan"),
        "planner_solves": int(len(planner_us)),
        "sim_median_us": float(np.median(sim_us)),
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--speed", type=float, default=0.1, help="forward speed command (m/s, default 0.1)")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds (default 10)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--estimator", choices=("kalman", "oracle"), default="kalman",
                        help="the walker's base-state estimator (default kalman; oracle = the privileged ablation)")
    parser.add_argument("--no-filters", action="store_true",
                        help="switch the estimator's noise-matched read-out filters off (estimator.filter_sensors=false)")
    parser.add_argument("--wbc-period", type=int, default=1,
                        help="ticks between whole-body QP solves (default 1 = 1 kHz, the walker's default)")
    args = parser.parse_args(argv)
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    try:
        r = run(args.speed, args.duration, args.seed, args.estimator, not args.no_filters, args.wbc_period)
    except (ValueError, ConfigError) as exc:  # an out-of-range setting, named by the config
        parser.error(str(exc))
    print(f"MPC walker loop: {args.duration:g} s walk at vx {args.speed:g} m/s, seed {args.seed}, estimator "
          f"{args.estimator}, read-out filters {'off' if args.no_filters else 'on'}, QP every {args.wbc_period} "
          f"tick(s) (load average {load}, {os.cpu_count()} CPUs)")
    print(f"  whole loop       real-time factor per CPU second {r['cpu_real_time_factor']:.2f}  "
          f"({r['sim_time_s']:.2f} s simulated in {r['cpu_time_s']:.2f} s of this process's CPU time; the wall-clock "
          f"figure below counts time other processes took)")
    print(f"  whole loop       real-time factor {r['real_time_factor']:.2f}  "
          f"({r['sim_time_s']:.2f} s simulated in {r['wall_time_s']:.2f} s wall; {r['steps']} steps, "
          f"fell {r['fell']}, QP failures {r['qp_failures']})")
    print(f"  controller tick  median {r['controller_median_us']:7.1f} us   p99 {r['controller_p99_us']:7.1f} us")
    print(f"  WBC tick         median {r['wbc_median_us']:7.1f} us   p99 {r['wbc_p99_us']:7.1f} us   "
          f"({r['wbc_solves']} solves in {r['steps_ticks']} ticks)")
    print(f"  QP solve         median {r['qp_median_us']:7.1f} us   p99 {r['qp_p99_us']:7.1f} us")
    print(f"  planner solve    median {r['planner_median_us']:7.1f} us   ({r['planner_solves']} solves)")
    print(f"  simulator step   median {r['sim_median_us']:7.1f} us   (replay of the run's commands)")
    tick = r["tick_mean_us"]
    share = {k: 100.0 * r[k] / tick for k in ("controller_mean_us", "wbc_mean_us", "qp_mean_us",
                                                "planner_per_tick_us", "outside_controller_us")}
    rest = share["controller_mean_us"] - share["wbc_mean_us"] - share["planner_per_tick_us"]
    print(f"  per tick         {r['cpu_time_s'] * 1e6 / (r['sim_time_s'] * 1e3):.0f} us of CPU; of the wall time: "
          f"controller {share['controller_mean_us']:.0f} % (WBC {share['wbc_mean_us']:.0f} %, of which QP "
          f"{share['qp_mean_us']:.0f} %; planner {share['planner_per_tick_us']:.0f} %; estimation, kinematics, swing, "
          f"targets, command {rest:.0f} %), outside the controller {share['outside_controller_us']:.0f} % "
          f"(simulator, sensors, meters, fall rule, runner)")


if __name__ == "__main__":
    main()
