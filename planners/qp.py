"""One dense QP layer for the step planner and the whole-body controller.

Every problem has fixed sizes (n variables, n_eq equalities, n_in inequalities) and the form

    minimize    1/2 x' H x + g' x
    subject to  A x = b,   l <= C x <= u         (entries of l, u may be -inf / +inf)

The data live in one :class:`QP` object that the caller fills in place; a solver is built once for
it (:func:`make_solver`) and reads it on every :meth:`QPSolver.solve`. The rows are stored stacked,
``rows = [A; C]`` with bounds ``lower = [b; l]`` and ``upper = [b; u]``, so the back ends that want
one constraint block (DAQP, OSQP) take it without copies.

A solve is accepted only when the back end reports success, x is finite and x satisfies the
constraints (max violation <= residual_tol (1 + |x|)); anything else is a failure: the
solver then returns its previous solution with ok = False and counts it in ``failures``. It never
raises on a numerical failure. Back ends (:data:`SOLVERS`), all through their native APIs:

    daqp         DAQP workspace (dual active set, exact) kept between solves, so the active set
                 carries over; one cold retry on a failure. The default of both controllers.
    proxqp       ProxQP dense, updated in place and warm-started from the previous result, with a
                 cold retry on a failure (warm-started ProxQP can report a feasible QP as primal
                 infeasible, and on the planner's receding-horizon QPs it often does).
    proxqp_cold  ProxQP dense, a fresh solve on every call.
    osqp         OSQP on a fixed dense sparsity pattern, set up once, values updated, warm-started.
    quadprog     Goldfarb-Idnani (exact, stateless).
    qpsolvers:<name>  any solver through the qpsolvers wrapper, for cross-checks only: it adds
                 tens to hundreds of microseconds per call and drops warm starts.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

SOLVERS = ("daqp", "proxqp", "proxqp_cold", "osqp", "quadprog")
QPSOLVERS_PREFIX = "qpsolvers:"
BIG = 1e20  # stands in for infinity where a back end wants finite bounds


def check_solver_name(name: str, owner: str = "solver") -> None:
    """ValueError naming ``owner`` unless ``name`` is one of SOLVERS or 'qpsolvers:<name>'."""
    if name in SOLVERS or (isinstance(name, str) and name.startswith(QPSOLVERS_PREFIX)
                           and len(name) > len(QPSOLVERS_PREFIX)):
        return
    raise ValueError(f"{owner}={name!r} is not one of {SOLVERS} or '{QPSOLVERS_PREFIX}<name>'")


class QP:
    """Preallocated data of one dense QP (see the module docstring).

    ``H`` (n, n), ``g`` (n,); ``A`` (n_eq, n) and ``C`` (n_in, n) are views of the stacked
    ``rows``; ``b`` is a view of ``lower[:n_eq]``, ``l`` and ``u`` of ``lower[n_eq:]`` and
    ``upper[n_eq:]``. Callers write into these arrays (never rebind them); ``upper[:n_eq]`` is set
    to b by the solver. Inequality bounds start at -inf / +inf, everything else at zero.
    """

    def __init__(self, n: int, n_eq: int, n_in: int):
        if n < 1 or n_eq < 0 or n_in < 0:
            raise ValueError(f"QP sizes must be n >= 1, n_eq >= 0, n_in >= 0; got {n}, {n_eq}, {n_in}")
        self.n, self.n_eq, self.n_in = n, n_eq, n_in
        self.H = np.zeros((n, n))
        self.g = np.zeros(n)
        self.rows = np.zeros((n_eq + n_in, n))
        self.lower = np.zeros(n_eq + n_in)
        self.upper = np.zeros(n_eq + n_in)
        self.lower[n_eq:] = -np.inf
        self.upper[n_eq:] = np.inf
        self.A = self.rows[:n_eq]
        self.C = self.rows[n_eq:]
        self.b = self.lower[:n_eq]
        self.l = self.lower[n_eq:]
        self.u = self.upper[n_eq:]

    @property
    def m(self) -> int:
        return self.n_eq + self.n_in

    def set(self, H=None, g=None, A=None, b=None, C=None, l=None, u=None) -> "QP":
        """Copy the given arrays into the problem (the others are kept); returns self."""
        for name, value in (("H", H), ("g", g), ("A", A), ("b", b), ("C", C), ("l", l), ("u", u)):
            if value is not None:
                getattr(self, name)[...] = value
        return self

    def violation(self, x: np.ndarray) -> float:
        """Max constraint violation at x (0 or less when feasible; NaN for non-finite data)."""
        if not self.m:
            return 0.0
        self.upper[: self.n_eq] = self.b
        r = self.rows @ x
        return max(float((self.lower - r).max()), float((r - self.upper).max()))


class QPSolver(ABC):
    """A back end bound to one :class:`QP`. ``solve()`` returns (x, ok); x is a view of the
    solver's solution buffer, valid until the next call (copy it to keep it)."""

    name = ""
    default_max_iter = 1000

    def __init__(self, qp: QP, eps: float = 1e-6, max_iter: int | None = None,
                 residual_tol: float | None = None):
        self.qp = qp
        self.eps = float(eps)
        self.max_iter = self.default_max_iter if max_iter is None else int(max_iter)
        self.residual_tol = max(1e-5, 10.0 * self.eps) if residual_tol is None else float(residual_tol)
        self.x = np.zeros(qp.n)
        self.failures = 0
        self.cold_retries = 0
        self._r = np.zeros(qp.m)
        self._t = np.zeros((2, qp.m))
        # its two rows as views made once: lower - C x and C x - upper
        self._t_lo, self._t_hi = self._t[0], self._t[1]

    def solve(self) -> tuple[np.ndarray, bool]:
        """Solve the bound QP as it is now: (x, True), or (the previous solution, False) on a
        failure, which is counted in ``failures``."""
        qp = self.qp
        qp.upper[: qp.n_eq] = qp.b
        # a non-finite g (a non-finite target), NaN bounds, a +inf lower or a -inf upper bound:
        # a failed solve without a solver call (NaN sums fail both comparisons)
        add = np.add.reduce
        if not (math.isfinite(float(add(qp.g))) and float(add(qp.lower)) < math.inf
                and float(add(qp.upper)) > -math.inf):
            x = None
        else:
            try:
                x = self._solve()
            except Exception:  # noqa: BLE001 - back ends raise their own error types; never raise
                x = None
        if x is None:
            self.failures += 1
            return self.x, False
        self.x[:] = x
        return self.x, True

    def accept(self, x) -> bool:
        """The failure check: x finite and within the constraints, max violation <=
        residual_tol (1 + |x|) (on preallocated buffers; NaN data fail the comparison)."""
        if x is None:
            return False
        qp = self.qp
        x = np.asarray(x)
        if x.shape != (qp.n,):
            return False
        xx = float(x @ x)
        if not math.isfinite(xx):
            return False
        if not qp.m:
            return True
        qp.upper[: qp.n_eq] = qp.b
        r = np.matmul(qp.rows, x, out=self._r)
        np.subtract(qp.lower, r, out=self._t_lo)
        np.subtract(r, qp.upper, out=self._t_hi)
        return float(np.maximum.reduce(self._t, axis=None)) <= self.residual_tol * (1.0 + math.sqrt(xx))

    @abstractmethod
    def _solve(self) -> np.ndarray | None:
        """A solution that passed :meth:`accept`, or None."""


class DAQPSolver(QPSolver):
    """DAQP's workspace, set up on the first call and updated in place (H, g, rows, bounds), so the
    previous active set warm-starts the next solve; a failure is retried once cold.

    Nearly all of an update's cost is DAQP's own refactorisation, not its Python binding (python -m
    benchmarks.daqp_update on the walker's 34-variable, 36-row QP: a full update ~22 us, of which H
    ~20 (Cholesky, R^-1 and M = rows R^-1 in plain C loops), the rows alone ~10, g and the bounds
    ~1.5 each, an update with nothing 0.1; the warm solve ~4). Factoring on this side with LAPACK and
    handing DAQP the least-distance form (identity Hessian, which it takes without factoring) was
    slower in the 1 kHz loop: the extra numpy and LAPACK calls cost more than DAQP's loops.
    """

    name = "daqp"

    def __init__(self, qp, eps=1e-6, max_iter=None, residual_tol=None):
        super().__init__(qp, eps, max_iter, residual_tol)
        import daqp

        self._daqp = daqp
        self._sense = np.zeros(qp.m, dtype=np.int32)
        self._sense[: qp.n_eq] = 5  # equality rows
        self._model = None

    def _setup(self) -> None:
        qp = self.qp
        self._model = self._daqp.Model()
        self._model.setup(qp.H.copy(), qp.g.copy(), qp.rows.copy(), qp.upper.copy(), qp.lower.copy(),
                          self._sense.copy())
        self._model.settings = {"iter_limit": self.max_iter}

    def _solve(self):
        qp = self.qp
        if self._model is None:
            self._setup()
        else:
            self._model.update(H=qp.H, f=qp.g, A=qp.rows, bupper=qp.upper, blower=qp.lower)
        x, _, exitflag, _ = self._model.solve()
        if exitflag >= 1 and self.accept(x):
            return x
        # a stale active set is the usual cause of a rare failure: solve from scratch
        self.cold_retries += 1
        self._model = None
        x, _, exitflag, _ = self._daqp.solve(qp.H, qp.g, qp.rows, qp.upper, qp.lower, self._sense,
                                             iter_limit=self.max_iter)
        return x if exitflag >= 1 and self.accept(x) else None


class ProxQPSolver(QPSolver):
    """ProxQP dense. ``warm``: one QP object updated in place and warm-started from the previous
    result, a failed warm solve retried cold in the same call; otherwise a fresh solve each call."""

    def __init__(self, qp, eps=1e-6, max_iter=None, residual_tol=None, warm: bool = True):
        super().__init__(qp, eps, max_iter, residual_tol)
        from proxsuite import proxqp

        self._proxqp = proxqp
        self.warm = warm
        self.name = "proxqp" if warm else "proxqp_cold"
        self._qp = None
        self._l = np.zeros(qp.n_in)
        self._u = np.zeros(qp.n_in)
        self._solved = proxqp.QPSolverOutput.PROXQP_SOLVED

    def _new(self):
        qp = self.qp
        solver = self._proxqp.dense.QP(qp.n, qp.n_eq, qp.n_in)
        s = solver.settings
        s.eps_abs = self.eps
        s.eps_rel = 0.0
        s.max_iter = self.max_iter
        s.verbose = False
        return solver

    def _result(self, solver):
        res = solver.results
        return res.x if res.info.status == self._solved and self.accept(res.x) else None

    def _cold(self):
        qp = self.qp
        solver = self._new()
        # warm-starting before there is a previous result crashes proxsuite 0.8: init is cold
        solver.settings.initial_guess = self._proxqp.InitialGuess.EQUALITY_CONSTRAINED_INITIAL_GUESS
        solver.init(qp.H, qp.g, qp.A, qp.b, qp.C, self._l, self._u)
        solver.solve()
        x = self._result(solver)
        if self.warm:
            solver.settings.initial_guess = self._proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            self._qp = solver if x is not None else None
        return x

    def _solve(self):
        qp = self.qp
        np.maximum(qp.l, -BIG, out=self._l)
        np.minimum(qp.u, BIG, out=self._u)
        if self._qp is not None:
            self._qp.update(qp.H, qp.g, qp.A, qp.b, qp.C, self._l, self._u)
            self._qp.solve()
            x = self._result(self._qp)
            if x is not None:
                return x
            self.cold_retries += 1
        return self._cold()


class OSQPSolver(QPSolver):
    """OSQP on a fully dense sparsity pattern, set up once; each call writes the dense values into
    the fixed CSC data arrays (P upper triangle, A = rows) and updates them in place."""

    name = "osqp"
    default_max_iter = 20000

    def __init__(self, qp, eps=1e-6, max_iter=None, residual_tol=None, polish: bool = True):
        super().__init__(qp, eps, max_iter, residual_tol)
        import osqp
        import scipy.sparse as sp

        self._osqp = osqp
        n, m = qp.n, qp.m
        # CSC order of a dense upper triangle: column by column, rows 0..j
        self._p_cols = np.concatenate([np.full(j + 1, j) for j in range(n)])
        self._p_rows = np.concatenate([np.arange(j + 1) for j in range(n)])
        indptr_p = np.concatenate([[0], np.cumsum(np.arange(1, n + 1))])
        self._P = sp.csc_matrix((np.ones(len(self._p_rows)), self._p_rows, indptr_p), shape=(n, n))
        self._A = sp.csc_matrix((np.ones(m * n), np.tile(np.arange(m), n), np.arange(0, m * n + 1, m)),
                                shape=(m, n))
        inf = osqp.constant("OSQP_INFTY")
        self._inf = inf
        self._lb = np.zeros(m)
        self._ub = np.zeros(m)
        self._solver = None
        self._settings = dict(eps_abs=self.eps, eps_rel=self.eps, max_iter=self.max_iter, polishing=polish,
                              verbose=False, warm_starting=True)

    def _solve(self):
        qp = self.qp
        np.clip(qp.lower, -self._inf, self._inf, out=self._lb)
        np.clip(qp.upper, -self._inf, self._inf, out=self._ub)
        px = qp.H[self._p_rows, self._p_cols]
        ax = qp.rows.ravel(order="F")
        if self._solver is None:
            self._P.data[:] = px
            self._A.data[:] = ax
            self._solver = self._osqp.OSQP()
            self._solver.setup(self._P, qp.g, self._A, self._lb, self._ub, **self._settings)
        else:
            self._solver.update(Px=px, Ax=ax, q=qp.g, l=self._lb, u=self._ub)
        res = self._solver.solve(raise_error=False)
        if res.info.status_val != self._osqp.SolverStatus.OSQP_SOLVED or res.x is None:
            return None
        return res.x if self.accept(res.x) else None


class QuadprogSolver(QPSolver):
    """quadprog (Goldfarb-Idnani, exact): C^T x >= b form, equalities first. Rows of l <= C x <= u
    with l = u join the equalities (two opposite inequalities would be degenerate); the others give
    one row per finite bound, relaxed by ``slack`` so that pairs of rows that pin a variable together
    with an equality (friction rows of a point whose normal force is fixed at 0) are not active at
    once: Goldfarb-Idnani gives up on linearly dependent active sets. It keeps no state."""

    name = "quadprog"
    slack = 1e-9

    def __init__(self, qp, eps=1e-6, max_iter=None, residual_tol=None):
        super().__init__(qp, eps, max_iter, residual_tol)
        import quadprog

        self._quadprog = quadprog

    def _solve(self):
        qp = self.qp
        l, u, C = qp.l, qp.u, qp.C
        fixed = l == u
        up = np.flatnonzero(np.isfinite(u) & ~fixed)
        lo = np.flatnonzero(np.isfinite(l) & ~fixed)
        cq = np.vstack([qp.A, C[fixed], -C[up], C[lo]])
        bq = np.concatenate([qp.b, l[fixed], -u[up] - self.slack, l[lo] - self.slack])
        x = self._quadprog.solve_qp(qp.H, -qp.g, cq.T, bq, qp.n_eq + int(fixed.sum()))[0]
        return x if self.accept(x) else None


class QpsolversSolver(QPSolver):
    """Any back end through the qpsolvers wrapper (slower, no warm start; for cross-checks)."""

    def __init__(self, qp, solver: str, eps=1e-6, max_iter=None, residual_tol=None):
        super().__init__(qp, eps, max_iter, residual_tol)
        import qpsolvers

        if solver not in qpsolvers.available_solvers:
            raise ValueError(f"qpsolvers back end {solver!r} is not installed "
                             f"(available: {qpsolvers.available_solvers})")
        self._qps = qpsolvers
        self.solver = solver
        self.name = QPSOLVERS_PREFIX + solver
        self._kwargs = {"osqp": dict(eps_abs=self.eps, eps_rel=self.eps, polishing=True, max_iter=20000),
                        "proxqp": dict(eps_abs=self.eps, eps_rel=0.0)}.get(solver, {})

    def _solve(self):
        qp = self.qp
        C, l, u = qp.C, qp.l, qp.u
        up, lo = np.isfinite(u), np.isfinite(l)
        G = np.vstack((C[up], -C[lo]))
        h = np.concatenate((u[up], -l[lo]))
        try:
            x = self._qps.solve_qp(qp.H, qp.g, G, h, qp.A, qp.b, solver=self.solver, **self._kwargs)
        except Exception:  # back ends raise their own error types on failure
            return None
        return x if self.accept(x) else None


def make_solver(name: str, qp: QP, eps: float = 1e-6, max_iter: int | None = None,
                residual_tol: float | None = None) -> QPSolver:
    """The back end ``name`` (see :data:`SOLVERS`, or 'qpsolvers:<name>') bound to ``qp``.

    eps: absolute tolerance of the iterative back ends (ProxQP, OSQP; OSQP's relative one too);
    max_iter: iteration limit (None: the back end's default, 1000, OSQP 20000); residual_tol: the
    acceptance test's relative constraint tolerance (default max(1e-5, 10 eps)).
    """
    check_solver_name(name)
    if name == "daqp":
        return DAQPSolver(qp, eps, max_iter, residual_tol)
    if name in ("proxqp", "proxqp_cold"):
        return ProxQPSolver(qp, eps, max_iter, residual_tol, warm=name == "proxqp")
    if name == "osqp":
        return OSQPSolver(qp, eps, max_iter, residual_tol)
    if name == "quadprog":
        return QuadprogSolver(qp, eps, max_iter, residual_tol)
    return QpsolversSolver(qp, name[len(QPSOLVERS_PREFIX):], eps, max_iter, residual_tol)
