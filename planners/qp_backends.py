"""Small QP back ends with one calling convention, built once and updated in place.

Problem form (n variables, m rows, the first n_eq rows are equalities with lower == upper):

    minimize 0.5 x' H x + f' x    subject to    lower <= A x <= upper

H is fixed at setup; f, A (same structural sparsity) and the bounds change per solve.
``solve`` returns (x, ok): x is None when the back end reports anything but an optimal solution.
"""
from __future__ import annotations

import numpy as np


class QPBackend:
    """Interface: ``setup`` once, then ``solve`` with new data."""

    name = "base"

    def setup(self, H: np.ndarray, f: np.ndarray, A: np.ndarray, lower: np.ndarray,
              upper: np.ndarray, n_eq: int, A_mask: np.ndarray) -> None:
        raise NotImplementedError

    def solve(self, f: np.ndarray, A: np.ndarray, lower: np.ndarray,
              upper: np.ndarray) -> tuple[np.ndarray | None, bool]:
        raise NotImplementedError


class DaqpBackend(QPBackend):
    """DAQP native workspace (dual active set, exact); the active set carries over between solves."""

    name = "daqp"
    n_cold_retries = 0

    def setup(self, H, f, A, lower, upper, n_eq, A_mask):
        import daqp

        self._sense = np.zeros(A.shape[0], dtype=np.int32)
        self._sense[:n_eq] = 5  # equality rows
        self._model = daqp.Model()
        self._H = np.ascontiguousarray(H, dtype=float)
        self._model.setup(self._H, f.copy(), np.ascontiguousarray(A), upper.copy(), lower.copy(),
                          self._sense.copy())

    def solve(self, f, A, lower, upper):
        self._model.update(f=f, A=np.ascontiguousarray(A), bupper=upper, blower=lower)
        x, _, exitflag, _ = self._model.solve()
        if exitflag < 1:
            self.n_cold_retries += 1
            # one cold retry: a stale active set is the usual cause of a rare failure
            import daqp

            x, _, exitflag, _ = daqp.solve(self._H, f, np.ascontiguousarray(A), upper, lower,
                                           self._sense)
        return (np.array(x), True) if exitflag >= 1 else (None, False)


class QuadprogBackend(QPBackend):
    """quadprog (Goldfarb-Idnani, dense, exact); two-sided rows are split into two."""

    name = "quadprog"

    def setup(self, H, f, A, lower, upper, n_eq, A_mask):
        import quadprog

        self._qp = quadprog
        self._H = np.array(H, dtype=float)
        self._n_eq = n_eq

    def solve(self, f, A, lower, upper):
        ne = self._n_eq
        C = np.vstack((A[:ne], A[ne:], -A[ne:])).T
        b = np.concatenate((lower[:ne], lower[ne:], -upper[ne:]))
        try:
            x = self._qp.solve_qp(self._H, -f, C, b, ne)[0]
        except ValueError:
            return None, False
        return x, True


class ProxqpBackend(QPBackend):
    """ProxQP dense. Cold by default (a fresh solve per call).

    ``warm=True`` reuses one QP object through ``update`` with WARM_START_WITH_PREVIOUS_RESULT;
    on receding-horizon QPs that mode is known to report false primal infeasibility, so it is
    offered only for comparison.
    """

    def __init__(self, warm: bool = False, eps_abs: float = 1e-9):
        self.warm = warm
        self.eps_abs = eps_abs
        self.name = "proxqp_warm" if warm else "proxqp"

    def setup(self, H, f, A, lower, upper, n_eq, A_mask):
        from proxsuite import proxqp

        self._px = proxqp
        self._H = np.array(H, dtype=float)
        self._n_eq = n_eq
        self._qp = None
        if self.warm:
            n = H.shape[0]
            self._qp = proxqp.dense.QP(n, n_eq, A.shape[0] - n_eq)
            self._qp.settings.eps_abs = self.eps_abs
            self._qp.settings.eps_rel = 0.0
            self._qp.settings.verbose = False
            self._qp.init(self._H, f, A[:n_eq], lower[:n_eq], A[n_eq:], lower[n_eq:], upper[n_eq:])
            self._qp.settings.initial_guess = proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT

    def solve(self, f, A, lower, upper):
        ne = self._n_eq
        if self.warm:
            self._qp.update(g=f, A=A[:ne], b=lower[:ne], C=A[ne:], l=lower[ne:], u=upper[ne:])
            self._qp.solve()
            res = self._qp.results
        else:
            res = self._px.dense.solve(self._H, f, A[:ne], lower[:ne], A[ne:], lower[ne:], upper[ne:],
                                       eps_abs=self.eps_abs, eps_rel=0.0, verbose=False)
        ok = res.info.status == self._px.QPSolverOutput.PROXQP_SOLVED
        return (np.array(res.x), True) if ok else (None, False)


class OsqpBackend(QPBackend):
    """OSQP native API: sparse pattern fixed at setup, values updated through Ax, warm-started."""

    name = "osqp"

    def __init__(self, eps: float = 1e-7, max_iter: int = 20000):
        self.eps = eps
        self.max_iter = max_iter

    def setup(self, H, f, A, lower, upper, n_eq, A_mask):
        import osqp
        import scipy.sparse as sp

        self._osqp = osqp
        pattern = sp.csc_matrix(A_mask.astype(float))
        pattern.sort_indices()
        self._rows, self._cols = self._csc_coords(pattern)
        A_csc = sp.csc_matrix((A[self._rows, self._cols], pattern.indices, pattern.indptr), shape=A.shape)
        P = sp.triu(sp.csc_matrix(H), format="csc")
        self._prob = osqp.OSQP()
        self._prob.setup(P=P, q=f.copy(), A=A_csc, l=lower.copy(), u=upper.copy(), verbose=False,
                         eps_abs=self.eps, eps_rel=self.eps, polishing=True, warm_starting=True,
                         max_iter=self.max_iter)

    @staticmethod
    def _csc_coords(m):
        cols = np.repeat(np.arange(m.shape[1]), np.diff(m.indptr))
        return m.indices.copy(), cols

    def solve(self, f, A, lower, upper):
        self._prob.update(q=f, l=lower, u=upper, Ax=A[self._rows, self._cols])
        res = self._prob.solve(raise_error=False)
        ok = res.info.status_val == self._osqp.SolverStatus.OSQP_SOLVED
        return (np.array(res.x), True) if ok else (None, False)


class QpsolversBackend(QPBackend):
    """Any back end through the qpsolvers wrapper (slower; handy for cross-checks)."""

    def __init__(self, solver: str):
        self.solver = solver
        self.name = f"qpsolvers:{solver}"

    def setup(self, H, f, A, lower, upper, n_eq, A_mask):
        import qpsolvers

        if self.solver not in qpsolvers.available_solvers:
            raise ValueError(f"qpsolvers back end {self.solver!r} is not installed "
                             f"(available: {qpsolvers.available_solvers})")
        self._qps = qpsolvers
        self._H = np.array(H, dtype=float)
        self._n_eq = n_eq

    def solve(self, f, A, lower, upper):
        ne = self._n_eq
        G = np.vstack((A[ne:], -A[ne:]))
        h = np.concatenate((upper[ne:], -lower[ne:]))
        kwargs = {}
        if self.solver == "osqp":
            kwargs = dict(eps_abs=1e-7, eps_rel=1e-7, polishing=True, max_iter=20000)
        elif self.solver == "proxqp":
            kwargs = dict(eps_abs=1e-9, eps_rel=0.0)
        try:
            x = self._qps.solve_qp(self._H, f, G, h, A[:ne], lower[:ne], solver=self.solver, **kwargs)
        except Exception:  # back ends raise their own error types on failure
            return None, False
        return (np.asarray(x), True) if x is not None else (None, False)


def make_backend(name: str) -> QPBackend:
    """Back end by name: daqp, quadprog, proxqp, proxqp_warm, osqp or qpsolvers:<solver>."""
    if name == "daqp":
        return DaqpBackend()
    if name == "quadprog":
        return QuadprogBackend()
    if name == "proxqp":
        return ProxqpBackend(warm=False)
    if name == "proxqp_warm":
        return ProxqpBackend(warm=True)
    if name == "osqp":
        return OsqpBackend()
    if name.startswith("qpsolvers:"):
        return QpsolversBackend(name.split(":", 1)[1])
    raise ValueError(f"unknown QP back end {name!r}")
