"""Where the DAQP back end's time goes on the walker's whole-body QPs: python -m benchmarks.daqp_update

Records the whole-body QP of every tick of a short MPC walk (the kalman walker at 0.1 m/s), then
replays the sequence through one ``daqp.Model`` (as planners.qp.DAQPSolver holds it) and times, per
QP, in microseconds (best of --repeats passes over the sequence, time.perf_counter):

  update(H, f, A, bounds)   what DAQPSolver calls every tick (DAQP refactors H: Cholesky, R^-1 and
                            M = A R^-1, then v = R^-T f and the shifted bounds, in its C loops);
  update(H) / (A) / (f) / (bounds) alone, and update() with nothing (the binding's own cost);
  solve()                   the warm-started solve after a full update;
  numpy Cholesky of H       for scale.

The parts show how much of an update is the binding (array checks, the buffers' memoryviews) and
how much DAQP's own refactorisation. Times are isolated (warm caches): in the 1 kHz loop the same
calls take up to about twice as long. The load average is printed with them.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from eco_mpc.registry import make_controller, start_pose
from eco_mpc.runner import CommandEvent, run_controller


def record(duration: float, seed: int = 0):
    """(problems, sense) of a walk's whole-body QPs; sense marks the equality rows as DAQPSolver does."""
    walker = make_controller("mpc", estimator={"kind": "kalman"})
    solver = walker.wbc.solver
    qp, solve, problems = solver.qp, solver.solve, []

    def solve_and_keep():
        # a copy of the problem data as the back end is about to read it
        problems.append((qp.H.copy(), qp.g.copy(), qp.rows.copy(), qp.upper.copy(), qp.lower.copy()))
        return solve()

    solver.solve = solve_and_keep
    run_controller(walker, duration, seed=seed, pose=start_pose(walker), commands=[CommandEvent(0.0, 0.1)],
                   record=False)
    sense = np.zeros(qp.m, dtype=np.int32)
    sense[: qp.n_eq] = 5
    return problems, sense, qp


def _best_us(problems, call, repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for p in problems:
            call(*p)
        best = min(best, time.perf_counter() - t0)
    return best / len(problems) * 1e6


def run(duration: float = 1.5, repeats: int = 5) -> dict:
    import daqp

    problems, sense, qp = record(duration)
    H, g, A, u, l = problems[0]
    model = daqp.Model()
    model.setup(H.copy(), g.copy(), A.copy(), u.copy(), l.copy(), sense.copy())

    def full(H, g, A, u, l):
        model.update(H=H, f=g, A=A, bupper=u, blower=l)

    def full_solve(H, g, A, u, l):
        model.update(H=H, f=g, A=A, bupper=u, blower=l)
        model.solve()

    parts = {
        "update(H, f, A, bounds)": full,
        "update(H)": lambda H, g, A, u, l: model.update(H=H),
        "update(A)": lambda H, g, A, u, l: model.update(A=A),
        "update(f)": lambda H, g, A, u, l: model.update(f=g),
        "update(bounds)": lambda H, g, A, u, l: model.update(bupper=u, blower=l),
        "update() (binding only)": lambda H, g, A, u, l: model.update(),
        "update + solve": full_solve,
        "numpy Cholesky of H": lambda H, g, A, u, l: np.linalg.cholesky(H),
    }
    times = {name: _best_us(problems, call, repeats) for name, call in parts.items()}
    times["solve() (warm)"] = times["update + solve"] - times["update(H, f, A, bounds)"]
    return {"n": qp.n, "m": qp.m, "n_eq": qp.n_eq, "count": len(problems), "times_us": times}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=1.5, help="seconds of walking recorded (default 1.5)")
    parser.add_argument("--repeats", type=int, default=5, help="passes over the sequence; the best counts")
    args = parser.parse_args(argv)
    if args.duration <= 0 or args.repeats < 1:
        parser.error("--duration must be > 0 and --repeats >= 1")
    r = run(args.duration, args.repeats)
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"DAQP on the walker's whole-body QP: {r['n']} variables, {r['m']} rows ({r['n_eq']} equalities), "
          f"{r['count']} QPs (load average {load}, {os.cpu_count()} CPUs)")
    for name, us in r["times_us"].items():
        print(f"  {name:<26}{us:8.2f} us")


if __name__ == "__main__":
    main()
