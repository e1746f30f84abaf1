"""Receding-horizon robustness: 2000 consecutive planner QPs of a disturbed LIP walk, every back end."""
import numpy as np
import pytest

from planners.qp_sequence import WALK_COMMANDS, record_replan_sequence, replay
from planners.config import StepPlannerConfig
from planners.footstep_planner import DCMStepPlanner
from planners.plan import plan_offline

N_SOLVES = 2000


@pytest.fixture(scope="module")
def sequence():
    return record_replan_sequence(N_SOLVES, seed=0, velocity_kick_std=0.05, dcm_noise_std=0.002)


@pytest.fixture(scope="module")
def reference(sequence):
    H, seq = sequence
    return replay(H, seq, "daqp")[:3]


def test_sequence_is_realistic(sequence):
    H, seq = sequence
    assert len(seq) == N_SOLVES
    # the DCM offsets seen by the planner vary (the sigma column of the first equality rows)
    c = np.array([-A[0:2, 12] for _, A, _, _ in seq])
    assert np.ptp(c[:, 0]) > 0.01 and np.ptp(c[:, 1]) > 0.02
    # and some QPs have active reachability / timing bounds: the sequence is not all interior
    X = replay(H, seq[:400], "quadprog")[0]
    sigma = X[:, 12]
    lo = np.array([lo[12] for _, _, lo, _ in seq[:400]])
    up = np.array([up[12] for _, _, _, up in seq[:400]])
    assert np.any(np.isclose(sigma, lo, atol=1e-7) | np.isclose(sigma, up, atol=1e-7))


@pytest.mark.parametrize("solver,max_failures,tol", [
    ("daqp", 0, 0.0), ("quadprog", 0, 1e-7), ("proxqp_cold", 20, 1e-5), ("proxqp", 20, 1e-5),
    ("osqp", 20, 1e-5)])
def test_failures_per_solver(sequence, reference, solver, max_failures, tol):
    """Warm-started ProxQP ('proxqp') reports many of these feasible QPs as infeasible; its cold
    retry in the same call keeps its failures as rare as a cold ProxQP's."""
    H, seq = sequence
    X_ref, ok_ref, _ = reference
    assert ok_ref.all(), "the exact default back end must solve every QP of the sequence"
    X, ok, _, backend = replay(H, seq, solver)
    n_fail = int(np.sum(~ok))
    print(f"\n{solver}: {n_fail} failures, {backend.cold_retries} cold retries out of {len(seq)} "
          "receding-horizon QPs")
    assert n_fail <= max_failures
    assert backend.failures == n_fail
    both = ok & ok_ref
    assert np.max(np.abs(X[both] - X_ref[both])) <= tol + 1e-12


def test_planner_counts_fallbacks_in_the_loop():
    """The full loop with an OSQP back end limited to few iterations: failures are counted and
    every failed call still returns a usable plan, so the walk goes on."""
    planner = DCMStepPlanner(StepPlannerConfig(freeze_time=0.0, solver="osqp"), solver_options={"max_iter": 25})
    walk = plan_offline(WALK_COMMANDS, 2.0, planner=planner, stop_when_idle=False)
    st = planner.stats
    assert st.n_failures > 0
    assert st.n_failures + st.n_solved + st.n_frozen == st.n_calls
    assert walk.meta["n_failures"] == st.n_failures
    assert walk.meta["fell_at"] is None
