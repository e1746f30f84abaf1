"""Benchmark of the DCM step planner's QP back ends on a realistic receding-horizon sequence.

The sequence comes from an offline LIP walk (forward, sideways and turning commands, random CoM
velocity kicks and DCM measurement noise) with the planner in the loop and no freeze window, so
every tick's QP is recorded. Each back end then solves the SAME QPs in the same order, which keeps
warm starts meaningful. Run:  python -m planners.bench_planner [--solves N] [--seed S]
"""
from __future__ import annotations

import argparse
import time
from dataclasses import replace

import numpy as np

from planners.config import StepPlannerConfig
from planners.footstep_planner import N_EQ, DCMStepPlanner
from planners.plan import plan_offline
from planners.qp_backends import make_backend

DEFAULT_SOLVERS = ("daqp", "quadprog", "proxqp", "proxqp_warm", "osqp")

#: command sequence of the recorded walk: (t, vx, vy, yaw_rate)
WALK_COMMANDS = ((0.0, 0.15, 0.0, 0.0), (1.5, 0.1, 0.08, 0.0), (2.5, 0.05, -0.05, 0.4),
                 (3.5, -0.05, 0.0, -0.3), (4.5, 0.2, 0.0, 0.0))


def record_replan_sequence(n_solves: int = 2000, seed: int = 0, velocity_kick_std: float = 0.05,
                           dcm_noise_std: float = 0.002, config: StepPlannerConfig | None = None):
    """Return (H, list of (f, A, lower, upper)) of ``n_solves`` consecutive planner QPs."""
    cfg = replace(config or StepPlannerConfig(), freeze_time=0.0, solver="daqp")
    planner = DCMStepPlanner(cfg)
    planner.qp_log = []
    dt = 0.002
    # the walk starts after a short weight shift; add margin so that n_solves QPs are recorded
    duration = n_solves * dt + 1.0
    walk = plan_offline(WALK_COMMANDS, duration, planner=planner, dt=dt, velocity_kick_std=velocity_kick_std,
                        dcm_noise_std=dcm_noise_std, kick_interval=0.3, seed=seed, stop_when_idle=False)
    if walk.meta["fell_at"] is not None:
        raise RuntimeError(f"the recorded LIP walk fell at t = {walk.meta['fell_at']:.3f} s; "
                           "use smaller disturbances")
    seq = planner.qp_log[:n_solves]
    if len(seq) < n_solves:
        raise RuntimeError(f"recorded only {len(seq)} QPs, wanted {n_solves}")
    return planner.qp_data()["H"], seq


def replay(H, sequence, solver: str):
    """Solve every QP of ``sequence`` with one back end built once; returns (X, ok, times_s)."""
    f0, A0, lo0, up0 = sequence[0]
    mask = np.zeros_like(A0, dtype=bool)
    for _, A, _, _ in sequence:
        mask |= A != 0.0
    backend = make_backend(solver)
    backend.setup(H, f0, A0, lo0, up0, N_EQ, mask)
    X = np.full((len(sequence), H.shape[0]), np.nan)
    ok = np.zeros(len(sequence), dtype=bool)
    times = np.empty(len(sequence))
    for i, (f, A, lo, up) in enumerate(sequence):
        t0 = time.perf_counter()
        x, good = backend.solve(f, A, lo, up)
        times[i] = time.perf_counter() - t0
        ok[i] = good
        if good:
            X[i] = x
    return X, ok, times


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solves", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--solvers", nargs="*", default=list(DEFAULT_SOLVERS))
    args = ap.parse_args(argv)
    H, seq = record_replan_sequence(args.solves, args.seed)
    X_ref, ok_ref, _ = replay(H, seq, "daqp")
    print(f"{len(seq)} receding-horizon QPs (13 variables, 6 equalities, 7 two-sided rows), seed {args.seed}")
    print(f"{'solver':14s} {'median us':>10s} {'p99 us':>9s} {'failures':>9s} {'max |x - x_daqp|':>17s}")
    for name in args.solvers:
        X, ok, times = replay(H, seq, name)
        both = ok & ok_ref
        err = float(np.max(np.abs(X[both] - X_ref[both]))) if np.any(both) else float("nan")
        print(f"{name:14s} {np.median(times) * 1e6:10.1f} {np.percentile(times, 99) * 1e6:9.1f} "
              f"{int(np.sum(~ok)):9d} {err:17.2e}")
    # full planner call (data update + solve + result), default back end, with the freeze window
    planner = DCMStepPlanner(StepPlannerConfig())
    plan_offline(WALK_COMMANDS, args.solves * 0.002, planner=planner, velocity_kick_std=0.05,
                 dcm_noise_std=0.002, kick_interval=0.3, seed=args.seed, stop_when_idle=False)
    st = np.array(planner.stats.solve_times_s)
    print(f"planner.solve (daqp, incl. QP update): median {np.median(st) * 1e6:.1f} us, "
          f"p99 {np.percentile(st, 99) * 1e6:.1f} us; calls {planner.stats.n_calls}, "
          f"solved {planner.stats.n_solved}, frozen {planner.stats.n_frozen}, "
          f"fallbacks {planner.stats.n_failures}")
    t0 = time.perf_counter()
    plan_offline(((0.0, 0.0, 0.0, 0.0), (0.5, 0.15, 0.0, 0.0), (6.0, 0.1, 0.0, 0.2), (8.0, 0.0, 0.0, 0.0)), 10.0)
    print(f"plan_offline of a 10 s start-walk-turn-stop sequence: {time.perf_counter() - t0:.2f} s")


if __name__ == "__main__":
    main()
