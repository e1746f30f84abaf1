"""Timing of the DCM step planner's QP back ends on a recorded receding-horizon sequence.

Run:  python -m benchmarks.planner_qp [--solves N] [--seed S] [--solvers daqp qpsolvers:daqp ...]

Times include copying each QP's data into the solver's problem; 'qpsolvers:<name>' runs a back end
through the qpsolvers wrapper, to measure its overhead against the native call.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from planners.config import StepPlannerConfig
from planners.footstep_planner import DCMStepPlanner
from planners.plan import plan_offline
from planners.qp_sequence import DEFAULT_SOLVERS, WALK_COMMANDS, record_replan_sequence, replay


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solves", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--solvers", nargs="*", default=list(DEFAULT_SOLVERS))
    args = ap.parse_args(argv)
    if args.solves < 1:
        ap.error(f"--solves must be at least 1, got {args.solves}")
    H, seq = record_replan_sequence(args.solves, args.seed)
    X_ref, ok_ref, _, _ = replay(H, seq, "daqp")
    print(f"{len(seq)} receding-horizon QPs (13 variables, 6 equalities, 7 two-sided rows), seed {args.seed}")
    print(f"{'solver':18s} {'median us':>10s} {'p99 us':>9s} {'failures':>9s} {'cold retries':>13s} "
          f"{'max |x - x_daqp|':>17s}")
    for name in args.solvers:
        X, ok, times, backend = replay(H, seq, name)
        both = ok & ok_ref
        err = float(np.max(np.abs(X[both] - X_ref[both]))) if np.any(both) else float("nan")
        print(f"{name:18s} {np.median(times) * 1e6:10.1f} {np.percentile(times, 99) * 1e6:9.1f} "
              f"{int(np.sum(~ok)):9d} {backend.cold_retries:13d} {err:17.2e}")
    # full planner call (data update + solve + result), default back end, with the freeze window
    planner = DCMStepPlanner(StepPlannerConfig())
    # at least 1 s of walking, so that a short run still replans
    plan_offline(WALK_COMMANDS, max(args.solves * 0.002, 1.0), planner=planner, velocity_kick_std=0.05,
                 dcm_noise_std=0.002, kick_interval=0.3, seed=args.seed, stop_when_idle=False)
    st = np.array(planner.stats.solve_times_s)
    if st.size == 0:
        raise SystemExit("the offline plan ran no planner solve: nothing to time")
    print(f"planner.solve (daqp, incl. QP update): median {np.median(st) * 1e6:.1f} us, "
          f"p99 {np.percentile(st, 99) * 1e6:.1f} us; calls {planner.stats.n_calls}, "
          f"solved {planner.stats.n_solved}, frozen {planner.stats.n_frozen}, "
          f"fallbacks {planner.stats.n_failures}")
    t0 = time.perf_counter()
    plan_offline(((0.0, 0.0, 0.0, 0.0), (0.5, 0.15, 0.0, 0.0), (6.0, 0.1, 0.0, 0.2), (8.0, 0.0, 0.0, 0.0)), 10.0)
    print(f"plan_offline of a 10 s start-walk-turn-stop sequence: {time.perf_counter() - t0:.2f} s")


if __name__ == "__main__":
    main()
