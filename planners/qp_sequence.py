"""Recorded receding-horizon QP sequences of the DCM step planner, replayed on any QP back end.

The sequence comes from an offline LIP walk (forward, sideways and turning commands, random CoM
velocity kicks and DCM measurement noise) with the planner in the loop and no freeze window, so
every tick's QP is recorded. Each back end then solves the SAME QPs in the same order, which keeps
warm starts meaningful. The timing benchmark over them is ``python -m benchmarks.planner_qp``.
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from planners.config import StepPlannerConfig
from planners.footstep_planner import N_EQ, DCMStepPlanner
from planners.plan import plan_offline
from planners.qp import QP, make_solver

DEFAULT_SOLVERS = ("daqp", "quadprog", "proxqp", "proxqp_cold", "osqp")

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


def replay(H, sequence, solver: str, **options):
    """Solve every QP of ``sequence`` with one back end built once (``options`` go to
    :func:`planners.qp.make_solver`, the planner's tolerance by default); returns
    (X, ok, times_s, solver). The times cover copying the tick's data in and the solve."""
    n, m = H.shape[0], sequence[0][1].shape[0]
    qp = QP(n, N_EQ, m - N_EQ)
    qp.H[:] = H
    options = {"eps": StepPlannerConfig().solver_eps, **options}
    backend = make_solver(solver, qp, **options)
    X = np.full((len(sequence), n), np.nan)
    ok = np.zeros(len(sequence), dtype=bool)
    times = np.empty(len(sequence))
    for i, (f, A, lo, up) in enumerate(sequence):
        t0 = time.perf_counter()
        qp.g[:] = f
        qp.rows[:] = A
        qp.lower[:] = lo
        qp.upper[:] = up
        x, good = backend.solve()
        times[i] = time.perf_counter() - t0
        ok[i] = good
        if good:
            X[i] = x
    return X, ok, times, backend
