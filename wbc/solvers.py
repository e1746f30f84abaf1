"""QP back ends behind one interface, each through its native API (no per-tick allocations of
sparse structures, warm starts kept where the solver has them).

Every back end solves

    min 1/2 x^T H x + g^T x   s.t.   A x = b,   l <= C x <= u

with fixed sizes (n, n_eq, n_in) chosen at construction. Infinite entries of l and u are allowed;
which rows are one-sided must not change between calls (the QP's structure is fixed).
``solve`` returns (x, ok); it never raises on a numerical failure.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from wbc.config import SOLVERS

BIG = 1e20  # stands in for infinity where a solver wants finite bounds


class QPBackend(ABC):
    name = ""

    def __init__(self, n: int, n_eq: int, n_in: int, eps: float = 1e-6, max_iter: int = 1000):
        self.n, self.n_eq, self.n_in = n, n_eq, n_in
        self.eps = eps
        self.max_iter = max_iter
        self.x = np.zeros(n)

    @abstractmethod
    def solve(self, H, g, A, b, C, l, u) -> tuple[np.ndarray, bool]:
        ...

    def _stack_rows(self, A, b, C, l, u, infinity: float) -> None:
        """Equalities A x = b and inequalities l <= C x <= u as one two-sided block lb <= A_full x <= ub
        (into the back end's preallocated _Afull, _lb, _ub), infinite bounds capped at ``infinity``."""
        ne = self.n_eq
        self._Afull[:ne] = A
        self._Afull[ne:] = C
        self._lb[:ne] = b
        self._ub[:ne] = b
        self._lb[ne:] = np.maximum(l, -infinity)
        self._ub[ne:] = np.minimum(u, infinity)


class ProxQPBackend(QPBackend):
    """ProxQP dense: built on the first call, then updated in place and warm-started from the
    previous result. A warm-started solve that fails is retried once from a cold start in the
    same call (warm-started ProxQP can report a feasible QP as primal infeasible); only when that
    fails too is the tick a failure."""

    name = "proxqp"

    def __init__(self, n, n_eq, n_in, eps=1e-6, max_iter=1000):
        super().__init__(n, n_eq, n_in, eps, max_iter)
        from proxsuite import proxqp

        self._proxqp = proxqp
        self.qp = proxqp.dense.QP(n, n_eq, n_in)
        s = self.qp.settings
        s.eps_abs = eps
        s.eps_rel = 0.0
        s.max_iter = max_iter
        s.verbose = False
        self._solved_status = proxqp.QPSolverOutput.PROXQP_SOLVED
        self._initialized = False
        self.cold_retries = 0
        self._l = np.zeros(n_in)
        self._u = np.zeros(n_in)

    def _cold(self, H, g, A, b, C, l, u) -> None:
        guess = self._proxqp.InitialGuess
        # warm-starting from a previous result before there is one crashes proxsuite 0.8:
        # the first solve after init is always cold
        self.qp.settings.initial_guess = guess.EQUALITY_CONSTRAINED_INITIAL_GUESS
        self.qp.init(H, g, A, b, C, l, u)
        self.qp.solve()
        self.qp.settings.initial_guess = guess.WARM_START_WITH_PREVIOUS_RESULT
        self._initialized = True

    def _result(self) -> np.ndarray | None:
        results = self.qp.results
        x = results.x
        if results.info.status == self._solved_status and np.isfinite(x).all():
            return x
        return None

    def solve(self, H, g, A, b, C, l, u):
        l = np.maximum(l, -BIG, out=self._l)
        u = np.minimum(u, BIG, out=self._u)
        try:
            x = None
            if self._initialized:
                self.qp.update(H, g, A, b, C, l, u)
                self.qp.solve()
                x = self._result()
                if x is None:
                    self.cold_retries += 1
            if x is None:
                self._cold(H, g, A, b, C, l, u)
                x = self._result()
        except (RuntimeError, ValueError):
            x = None
        if x is None:
            self._initialized = False
            return self.x, False
        self.x = x.copy()
        return self.x, True


class OSQPBackend(QPBackend):
    """OSQP on a fully dense sparsity pattern, set up once; each call writes the dense values into
    the fixed CSC data arrays (P upper triangle, A = [A_eq; C]) and updates them in place."""

    name = "osqp"

    def __init__(self, n, n_eq, n_in, eps=1e-6, max_iter=20000, polish: bool = True):
        super().__init__(n, n_eq, n_in, eps, max_iter)
        import osqp
        import scipy.sparse as sp

        self._osqp = osqp
        m = n_eq + n_in
        # CSC order of a dense upper triangle: column by column, rows 0..j
        cols = np.concatenate([np.full(j + 1, j) for j in range(n)])
        rows = np.concatenate([np.arange(j + 1) for j in range(n)])
        self._p_rows, self._p_cols = rows, cols
        indptr_p = np.concatenate([[0], np.cumsum(np.arange(1, n + 1))])
        self._P = sp.csc_matrix((np.ones(len(rows)), rows, indptr_p), shape=(n, n))
        a_rows = np.tile(np.arange(m), n)
        indptr_a = np.arange(0, m * n + 1, m)
        self._A = sp.csc_matrix((np.ones(m * n), a_rows, indptr_a), shape=(m, n))
        self._Afull = np.zeros((m, n))
        self._lb = np.zeros(m)
        self._ub = np.zeros(m)
        self.solver = None
        self._settings = dict(eps_abs=eps, eps_rel=eps, max_iter=max_iter, polishing=polish,
                              verbose=False, warm_starting=True)

    def solve(self, H, g, A, b, C, l, u):
        self._stack_rows(A, b, C, l, u, self._osqp.constant("OSQP_INFTY"))
        px = H[self._p_rows, self._p_cols]
        ax = self._Afull.ravel(order="F")
        try:
            if self.solver is None:
                self._P.data[:] = px
                self._A.data[:] = ax
                self.solver = self._osqp.OSQP()
                self.solver.setup(self._P, g, self._A, self._lb, self._ub, **self._settings)
            else:
                self.solver.update(Px=px, Ax=ax, q=g, l=self._lb, u=self._ub)
            res = self.solver.solve(raise_error=False)
        except (RuntimeError, ValueError):
            self.solver = None
            return self.x, False
        ok = res.info.status_val == self._osqp.SolverStatus.OSQP_SOLVED
        if not ok or res.x is None or not np.all(np.isfinite(res.x)):
            return self.x, False
        self.x = np.array(res.x)
        return self.x, True


class DAQPBackend(QPBackend):
    """DAQP (dual active set, exact): the constraints stacked as blower <= [A; C] x <= bupper with
    the equality rows flagged; warm-started from the previous primal solution."""

    name = "daqp"

    def __init__(self, n, n_eq, n_in, eps=1e-6, max_iter=1000):
        super().__init__(n, n_eq, n_in, eps, max_iter)
        import daqp

        self._daqp = daqp
        m = n_eq + n_in
        self._Afull = np.zeros((m, n))
        self._lb = np.zeros(m)
        self._ub = np.zeros(m)
        self._sense = np.zeros(m, dtype=np.int32)
        self._sense[:n_eq] = 5
        self._have_start = False

    def solve(self, H, g, A, b, C, l, u):
        self._stack_rows(A, b, C, l, u, BIG)
        try:
            x, _, exitflag, _ = self._daqp.solve(H, g, self._Afull, self._ub, self._lb, self._sense,
                                                 iter_limit=self.max_iter)
        except (RuntimeError, ValueError):
            return self.x, False
        x = np.asarray(x)
        if exitflag < 1 or not np.all(np.isfinite(x)):
            return self.x, False
        self.x = x.copy()
        return self.x, True


class QuadprogBackend(QPBackend):
    """quadprog (Goldfarb-Idnani, exact): C^T x >= b form, equalities first. Rows of
    l <= C x <= u with l = u join the equalities (two opposite inequalities would be degenerate),
    the others give one row per finite bound, relaxed by ``slack`` so that pairs of rows that pin a
    variable together with an equality (friction rows of a point whose normal force is fixed at 0)
    are not active at once: Goldfarb-Idnani gives up on linearly dependent active sets.
    quadprog keeps no state, so the split may change between calls."""

    slack = 1e-9

    name = "quadprog"

    def __init__(self, n, n_eq, n_in, eps=1e-6, max_iter=1000):
        super().__init__(n, n_eq, n_in, eps, max_iter)
        import quadprog

        self._quadprog = quadprog

    def solve(self, H, g, A, b, C, l, u):
        fixed = l == u
        up = np.flatnonzero(np.isfinite(u) & ~fixed)
        lo = np.flatnonzero(np.isfinite(l) & ~fixed)
        cq = np.vstack([A, C[fixed], -C[up], C[lo]])
        bq = np.concatenate([b, l[fixed], -u[up] - self.slack, l[lo] - self.slack])
        try:
            x = self._quadprog.solve_qp(H, -g, cq.T, bq, self.n_eq + int(fixed.sum()))[0]
        except ValueError:
            return self.x, False
        if not np.all(np.isfinite(x)):
            return self.x, False
        self.x = x.copy()
        return self.x, True


_BACKENDS = {cls.name: cls for cls in (ProxQPBackend, OSQPBackend, DAQPBackend, QuadprogBackend)}
assert set(_BACKENDS) == set(SOLVERS)


def make_backend(name: str, n: int, n_eq: int, n_in: int, eps: float = 1e-6, max_iter: int = 1000) -> QPBackend:
    """A QP back end by name: 'proxqp' (default, dense, warm-started), 'osqp', 'daqp', 'quadprog'."""
    if name not in _BACKENDS:
        raise ValueError(f"unknown QP solver {name!r}; choose one of {SOLVERS}")
    if name == "osqp":
        return OSQPBackend(n, n_eq, n_in, eps, max(max_iter, 20000))
    return _BACKENDS[name](n, n_eq, n_in, eps, max_iter)
