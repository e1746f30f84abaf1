"""The shared QP layer: every back end on a small QP, the failure check and the counted fallback."""

import numpy as np
import pytest

from planners.qp import QP, SOLVERS, QPSolver, check_solver_name, make_solver


def _box_qp() -> QP:
    """min 1/2 |x - (2, 1)|^2  s.t.  x0 + x1 = 1,  0.1 <= x1 <= 0.25: the line's nearest point
    (1, 0) is below the bound, so x = (0.9, 0.1)."""
    qp = QP(2, 1, 1)
    return qp.set(H=np.eye(2), g=[-2.0, -1.0], A=[[1.0, 1.0]], b=[1.0], C=[[0.0, 1.0]], l=[0.1], u=[0.25])


@pytest.mark.parametrize("name", SOLVERS + ("qpsolvers:daqp", "qpsolvers:quadprog"))
def test_every_back_end_solves_and_warm_solves(name):
    qp = _box_qp()
    solver = make_solver(name, qp, eps=1e-9)
    for _ in range(3):  # persistent back ends: the second and third calls update in place
        x, ok = solver.solve()
        assert ok
        np.testing.assert_allclose(x, [0.9, 0.1], atol=1e-6)
        assert qp.violation(x) <= 1e-6
    qp.g[:] = [0.0, -3.0]  # new data, same structure: the nearest point (-1, 2) is above the bound
    qp.l[:] = 0.5
    qp.u[:] = 0.6
    x, ok = solver.solve()
    assert ok
    np.testing.assert_allclose(x, [0.4, 0.6], atol=1e-6)
    assert solver.failures == 0


def test_views_share_the_stacked_storage():
    qp = QP(3, 2, 4)
    assert qp.A.base is qp.rows and qp.C.base is qp.rows
    assert np.shares_memory(qp.b, qp.lower) and np.shares_memory(qp.l, qp.lower)
    assert np.all(np.isneginf(qp.l)) and np.all(np.isposinf(qp.u))


def test_the_failure_check_rejects_a_solution_that_violates_the_constraints():
    qp = _box_qp()
    solver = make_solver("daqp", qp)
    assert solver.accept(np.array([0.75, 0.25]))
    assert not solver.accept(np.array([0.70, 0.25]))   # A x = b off by 0.05
    assert not solver.accept(np.array([0.0, 1.0]))     # x1 above its bound
    assert qp.violation(np.array([0.0, 1.0])) == pytest.approx(0.75)
    assert not solver.accept(np.array([np.nan, 0.25]))
    assert not solver.accept(None)


class _Garbage(QPSolver):
    """A back end that reports success with a point that satisfies nothing."""

    name = "garbage"

    def _solve(self):
        x = np.array([50.0, -3.0])
        return x if self.accept(x) else None


def test_a_rejected_solve_returns_the_previous_solution_and_is_counted():
    qp = _box_qp()
    good = make_solver("daqp", qp)
    x_good, _ = good.solve()
    bad = _Garbage(qp)
    bad.x[:] = x_good
    x, ok = bad.solve()
    assert not ok and bad.failures == 1
    np.testing.assert_array_equal(x, x_good)


@pytest.mark.parametrize("name", SOLVERS)
def test_infinite_or_nan_data_fail_without_a_solver_call(name):
    qp = _box_qp()
    solver = make_solver(name, qp)
    qp.l[:] = np.inf  # an infeasible lower bound
    assert solver.solve()[1] is False
    qp.l[:] = 0.1
    qp.b[:] = np.nan
    assert solver.solve()[1] is False
    qp.b[:] = 1.0
    assert solver.solve()[1] is True
    assert solver.failures == 2


def test_solver_names_are_checked():
    check_solver_name("qpsolvers:piqp")
    for bad in ("cplex", "qpsolvers:", "proxqp_warm"):
        with pytest.raises(ValueError, match="qpsolvers"):
            check_solver_name(bad)
    with pytest.raises(ValueError, match="not installed"):
        make_solver("qpsolvers:nope", _box_qp())
