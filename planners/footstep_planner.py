"""DCM step-location + step-timing planner (Khadiv et al. 2020, three steps ahead) as one small QP.

Decision variables (13), world frame:
    x = [p1, p2, p3, b1, b2, b3, sigma]
p_k: foothold k (the next one is p1), b_k: DCM offset from p_k at the START of step k,
sigma = exp(omega T_step) with T_step the TOTAL duration of the current step (tau of it has passed,
so the time left is T_step - tau = ln(sigma)/omega - tau).

Equalities (measured DCM xi, stance ankle p0 (the CoP), b_tau = xi - p0, E = exp(omega Ts)):
    p1 + b1 = p0 + b_tau exp(-omega tau) sigma
    p_{k+1} + b_{k+1} = p_k + E b_k,  k = 1, 2
Inequalities, in the heading frame of the stance foot p_k of each step (heading theta_k known):
    |R(theta_k)' (p_{k+1} - p_k)|_x <= reach_x
    lateral_min <= s_k R(theta_k)' (p_{k+1} - p_k)|_y <= lateral_max   (s_k = +1: left swing foot)
    exp(omega max(Tmin, tau)) <= sigma <= exp(omega max(Tmax, tau))
Cost:
    w_p sum_k ||p_{k+1} - p_k - dP_k||^2 + w_b sum_k ||b_k - R(theta_k) B_k||^2 + w_s (sigma - E)^2

Headings: theta_k = heading + k dpsi, dpsi = clip(yaw_rate Ts, +-max_step_yaw); they are data, not
variables, so the rotations are constant matrices and the problem stays a QP.

Nominal steps: B_k = [bx, by(s_k)] from :func:`planners.lip.nominal_dcm_offset`. The nominal step is
    dP_k = E R(theta_k) B_k - R(theta_{k+1}) B_{k+1}
which is exactly R(theta_k) [Lx, Ly(k)] when the yaw rate is zero; when turning it is the step for
which the rotated nominal DCM offsets satisfy the step transition exactly, so a DCM on the nominal
turning gait returns the nominal plan with zero cost (a plain rotation of [Lx, Ly] would not).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from models.rotations import rot2
from planners.config import StepPlannerConfig
from planners.lip import nominal_dcm_offset, side_sign
from planners.qp import QP, QPSolver, make_solver

N_STEPS = 3
N_VAR = 13
N_EQ = 6
N_ROWS = 13
_P = (0, 2, 4)   # foothold column offsets
_B = (6, 8, 10)  # DCM offset column offsets
_S = 12          # sigma column


@dataclass
class StepPlanResult:
    """Output of :meth:`DCMStepPlanner.solve`.

    footholds: (3, 2) world xy [m] of the next three footholds (p1 is the current swing foot's).
    dcm_offsets: (3, 2) world-frame DCM offsets b_k [m] at the start of each planned step.
    headings: (3,) yaw [rad] of the planned footholds.
    footholds_side: ('l'|'r', ...) side of each planned foothold.
    step_duration: total duration T_step [s] of the current step (ln(sigma)/omega).
    step_time_remaining: T_step - tau [s], never negative.
    sigma: exp(omega T_step).
    status: 'solved' (QP optimum), 'frozen' (inside the freeze window, previous plan kept) or
        'fallback' (the QP failed; previous plan shifted, or the nominal plan if there is none).
    success: False only for 'fallback'.
    """

    footholds: np.ndarray
    dcm_offsets: np.ndarray
    headings: np.ndarray
    footholds_side: tuple
    step_duration: float
    step_time_remaining: float
    sigma: float
    status: str
    success: bool
    solve_time_s: float
    stance_xy: np.ndarray
    stance_side: str
    tau: float

    @property
    def swing_side(self) -> str:
        return "l" if self.stance_side == "r" else "r"


@dataclass
class PlannerStats:
    """Counters since construction or :meth:`DCMStepPlanner.reset`."""

    n_calls: int = 0
    n_solved: int = 0
    n_frozen: int = 0
    n_failures: int = 0
    solve_times_s: list = field(default_factory=list)


def _other(side: str) -> str:
    return "l" if side == "r" else "r"


class DCMStepPlanner:
    """Receding-horizon DCM footstep + timing planner; the QP is built once and updated in place."""

    def __init__(self, config: StepPlannerConfig | None = None, solver_options: dict | None = None):
        """``solver_options`` go to :func:`planners.qp.make_solver` with ``config.solver`` (e.g.
        ``{"max_iter": 25}``); the default tolerance is ``config.solver_eps``.

        Set ``qp_log`` to a list to record (f, A, lower, upper) of every QP actually solved: the
        stacked rows [equalities; inequalities] and their bounds (lower = upper on the first N_EQ).
        """
        self.config = config or StepPlannerConfig()
        self.qp_log: list | None = None
        cfg = self.config
        self.omega = cfg.omega
        self._E = math.exp(self.omega * cfg.step_time)
        # residual map of the cost: r(x) = M x - target, weights W
        M = np.zeros((N_VAR, N_VAR))
        for k in range(N_STEPS):
            M[2 * k:2 * k + 2, _P[k]:_P[k] + 2] = np.eye(2)
            if k > 0:
                M[2 * k:2 * k + 2, _P[k - 1]:_P[k - 1] + 2] = -np.eye(2)
            M[6 + 2 * k:8 + 2 * k, _B[k]:_B[k] + 2] = np.eye(2)
        M[_S, _S] = 1.0
        w = np.array([cfg.weight_footstep] * 6 + [cfg.weight_dcm_offset] * 6 + [cfg.weight_sigma])
        # the QP's data, written in place: rows = [A; C] (equalities first), bounds lower / upper
        self._qp = qp = QP(N_VAR, N_EQ, N_ROWS - N_EQ)
        qp.H[:] = 2.0 * M.T @ (w[:, None] * M) + cfg.hessian_reg * np.eye(N_VAR)
        self._G = -2.0 * M.T * w[None, :]  # f = G @ target
        self._A, self._lower, self._upper, self._f = qp.rows, qp.lower, qp.upper, qp.g
        self._target = np.zeros(N_VAR)
        # the blocks rewritten on every solve, as views made once
        self._p0_eq = self._lower[0:2]
        self._step0_lower, self._step0_upper = self._lower[6:8], self._upper[6:8]
        self._p1_target = self._target[0:2]
        self._fill_constant_rows()
        options = {"eps": cfg.solver_eps, **(solver_options or {})}
        self._solver = make_solver(cfg.solver, qp, **options)
        self._nominal_key = None
        self.stats = PlannerStats()
        self._prev: StepPlanResult | None = None

    # ----------------------------------------------------------------------------- QP data
    def _fill_constant_rows(self) -> None:
        A, E = self._A, self._E
        for i in range(2):
            A[i, _P[0] + i] = 1.0
            A[i, _B[0] + i] = 1.0
            for k in (1, 2):
                r = 2 * k + i
                A[r, _P[k] + i] = 1.0
                A[r, _B[k] + i] = 1.0
                A[r, _P[k - 1] + i] = -1.0
                A[r, _B[k - 1] + i] = -E
        A[12, _S] = 1.0

    def _fill_heading_rows(self, thetas: np.ndarray) -> None:
        """Step k's reachability rows R(theta_k)' (p_{k+1} - p_k) for the stance headings theta_k."""
        A = self._A
        for k in range(N_STEPS):
            rt = rot2(thetas[k]).T
            rows = slice(6 + 2 * k, 8 + 2 * k)
            A[rows, _P[k]:_P[k] + 2] = rt
            if k > 0:
                A[rows, _P[k - 1]:_P[k - 1] + 2] = -rt

    def headings(self, heading: float, yaw_rate: float) -> np.ndarray:
        """Stance-foot heading of steps 0..3 (0 = current stance) [rad]."""
        cfg = self.config
        dpsi = float(np.clip(yaw_rate * cfg.step_time, -cfg.max_step_yaw, cfg.max_step_yaw))
        return heading + dpsi * np.arange(N_STEPS + 1)

    def nominal(self, stance_side: str, heading: float, command) -> tuple:
        """Nominal (heading thetas (4,), world DCM offsets B (4,2) for steps 0..3, steps dP (3,2))."""
        vx, vy, yaw_rate = command
        cfg = self.config
        thetas = self.headings(heading, yaw_rate)
        B = np.empty((N_STEPS + 1, 2))
        side = stance_side
        for k in range(N_STEPS + 1):
            B[k] = rot2(thetas[k]) @ nominal_dcm_offset(vx, vy, cfg.step_time, cfg.foot_separation,
                                                          side, self.omega)
            side = _other(side)
        dP = self._E * B[:-1] - B[1:]
        return thetas, B, dP

    def _build_nominal_data(self, p0, stance_side, tau, heading, command, xi_xy, p0_xy) -> tuple:
        """Write the QP for stance ankle p0 (array; xy floats p0_xy) and DCM xi_xy (floats)."""
        cfg, w = self.config, self.omega
        key = (stance_side, heading, command)
        if key != self._nominal_key:
            # everything that depends only on side, heading and command: rebuilt once per step
            thetas, B, dP = self.nominal(stance_side, heading, command)
            self._fill_heading_rows(thetas)
            s = side_sign(stance_side)
            for k in range(N_STEPS):
                lat = (cfg.lateral_min, cfg.lateral_max) if s > 0 else (-cfg.lateral_max, -cfg.lateral_min)
                self._lower[6 + 2 * k:8 + 2 * k] = (-cfg.reach_x, lat[0])
                self._upper[6 + 2 * k:8 + 2 * k] = (cfg.reach_x, lat[1])
                s = -s
            self._step0_bounds = (self._lower[6:8].copy(), self._upper[6:8].copy())
            self._R0T = rot2(thetas[0]).T
            self._target[2:6] = dP[1:].ravel()
            self._target[6:12] = B[1:].ravel()
            self._target[12] = self._E
            self._nominal_cache = (thetas, B, dP)
            self._nominal_key = key
        thetas, B, dP = self._nominal_cache
        # sigma column of the current step's equalities: -b_tau exp(-omega tau); their right-hand
        # side is p0 (rows 2..5 keep their zero right-hand side)
        decay = math.exp(-w * tau)
        self._A[0, _S] = -((xi_xy[0] - p0_xy[0]) * decay)
        self._A[1, _S] = -((xi_xy[1] - p0_xy[1]) * decay)
        self._p0_eq[:] = p0
        # the first step's bounds move with the stance foot
        shift = self._R0T @ p0
        np.add(self._step0_bounds[0], shift, out=self._step0_lower)
        np.add(self._step0_bounds[1], shift, out=self._step0_upper)
        self._sigma_bounds = (math.exp(w * max(cfg.step_time_min, tau)), math.exp(w * max(cfg.step_time_max, tau)))
        self._lower[12], self._upper[12] = self._sigma_bounds
        np.add(p0, dP[0], out=self._p1_target)
        np.matmul(self._G, self._target, out=self._f)
        return thetas, B, dP

    # ----------------------------------------------------------------------------- solve
    def reset(self) -> None:
        """Forget the previous plan and the counters."""
        self._prev = None
        self.stats = PlannerStats()

    def clear_plan(self) -> None:
        """Forget the previous plan (e.g. when standing), keep the counters."""
        self._prev = None

    def _same_step(self, stance_xy, stance_side, tau) -> bool:
        """Is the previous plan's step the current one (same stance foot, same place, later)?"""
        p = self._prev
        if p is None or p.stance_side != stance_side or tau < p.tau - 1e-12:
            return False
        (x0, y0), (x1, y1) = p.stance_xy.tolist(), stance_xy
        return max(abs(x0 - x1), abs(y0 - y1)) < 1e-9

    def solve(self, dcm_xy, stance_xy, stance_side: str, tau: float, heading: float = 0.0,
              command=(0.0, 0.0, 0.0)) -> StepPlanResult:
        """Plan the next three footholds and the current step's duration.

        dcm_xy: measured DCM xi [m] (world xy); stance_xy: stance ankle [m] (the CoP);
        stance_side: 'l' or 'r' (the swing foot is the other one and lands at p1);
        tau: time into the current step [s]; heading: stance foot yaw [rad];
        command: (vx [m/s], vy [m/s], yaw_rate [rad/s]) in the heading frame.
        """
        t0 = time.perf_counter()
        xi = np.asarray(dcm_xy, dtype=float).reshape(-1)
        p0 = np.array(stance_xy, dtype=float).reshape(-1)
        if xi.shape != (2,) or p0.shape != (2,):
            raise ValueError(f"dcm_xy and stance_xy must be xy pairs, got shapes {xi.shape}, {p0.shape}")
        cmd = tuple(map(float, command))
        if len(cmd) != 3:
            raise ValueError(f"command must be (vx, vy, yaw_rate), got {command!r}")
        xi_xy, p0_xy = xi.tolist(), p0.tolist()
        tau, heading = float(tau), float(heading)
        if not all(map(math.isfinite, (*xi_xy, *p0_xy, *cmd, tau, heading))):
            raise ValueError("dcm_xy, stance_xy, tau, heading and command must be finite")
        if tau < 0.0:
            raise ValueError(f"tau (time into the step) must be >= 0 s, got {tau}")
        side_sign(stance_side)
        self.stats.n_calls += 1
        cfg = self.config

        if self._same_step(p0_xy, stance_side, tau) and self._prev.step_duration - tau <= cfg.freeze_time:
            self.stats.n_frozen += 1
            res = replace(self._prev, status="frozen", success=True, tau=tau,
                          step_time_remaining=max(self._prev.step_duration - tau, 0.0),
                          solve_time_s=time.perf_counter() - t0)
            self._prev = res
            return res

        thetas, B, dP = self._build_nominal_data(p0, stance_side, tau, heading, cmd, xi_xy, p0_xy)
        if self.qp_log is not None:
            self._upper[:N_EQ] = self._lower[:N_EQ]
            self.qp_log.append((self._f.copy(), self._A.copy(), self._lower.copy(), self._upper.copy()))
        x, ok = self._solver.solve()
        if ok:
            lo, hi = self._sigma_bounds
            sigma = min(max(float(x[_S]), lo), hi)
            t_step = math.log(sigma) / self.omega
            other = _other(stance_side)
            plan = x[:12].reshape(6, 2).copy()
            res = StepPlanResult(
                footholds=plan[:3], dcm_offsets=plan[3:], headings=thetas[1:].copy(),
                footholds_side=(other, stance_side, other), step_duration=t_step,
                step_time_remaining=max(t_step - tau, 0.0), sigma=sigma, status="solved", success=True,
                solve_time_s=0.0, stance_xy=p0, stance_side=stance_side, tau=tau)
            self.stats.n_solved += 1
        else:
            self.stats.n_failures += 1
            res = self._fallback(p0, stance_side, tau, thetas, B, dP)
        res.solve_time_s = time.perf_counter() - t0
        self.stats.solve_times_s.append(res.solve_time_s)
        self._prev = res
        return res

    def _fallback(self, p0, stance_side, tau, thetas, B, dP) -> StepPlanResult:
        """Previous plan (same step: as it was; next step: shifted by one step), else nominal."""
        cfg, prev = self.config, self._prev
        sides = (_other(stance_side), stance_side, _other(stance_side))
        t_nom = max(cfg.step_time, tau)
        if prev is not None and self._same_step(p0.tolist(), stance_side, tau):
            feet, offs, heads, t_step = prev.footholds, prev.dcm_offsets, prev.headings, prev.step_duration
            t_step = max(t_step, tau)
        elif prev is not None and prev.stance_side != stance_side:
            # the previous plan's p1 has become the stance foot: drop it and move the rest with it
            shift = p0 - prev.footholds[0]
            feet = np.vstack((prev.footholds[1:], prev.footholds[2] + dP[2])) + shift
            offs = np.vstack((prev.dcm_offsets[1:], B[3]))
            heads = np.append(prev.headings[1:], prev.headings[2] + (thetas[3] - thetas[2]))
            t_step = t_nom
        else:
            feet = p0 + np.cumsum(dP, axis=0)
            offs, heads, t_step = B[1:], thetas[1:], t_nom
        return StepPlanResult(
            footholds=np.array(feet, dtype=float), dcm_offsets=np.array(offs, dtype=float),
            headings=np.array(heads, dtype=float), footholds_side=sides, step_duration=float(t_step),
            step_time_remaining=max(t_step - tau, 0.0), sigma=math.exp(self.omega * t_step),
            status="fallback", success=False, solve_time_s=0.0, stance_xy=p0.copy(),
            stance_side=stance_side, tau=float(tau))

    # ----------------------------------------------------------------------------- helpers
    @property
    def solver(self) -> QPSolver:
        """The QP back end (planners.qp); its ``failures`` and ``cold_retries`` count solves."""
        return self._solver

    def qp_data(self) -> dict:
        """Copy of the current QP (H, f, stacked rows A, lower, upper, n_eq) for cross-checks."""
        qp = self._qp
        upper = qp.upper.copy()
        upper[:N_EQ] = qp.b
        return dict(H=qp.H.copy(), f=qp.g.copy(), A=qp.rows.copy(), lower=qp.lower.copy(), upper=upper,
                    n_eq=N_EQ)

    def nominal_dcm(self, stance_xy, stance_side: str, tau: float, heading: float = 0.0,
                    command=(0.0, 0.0, 0.0)) -> np.ndarray:
        """DCM on the nominal periodic gait at time tau into a step: p0 + R B_0 exp(omega tau)."""
        _, B, _ = self.nominal(stance_side, heading, command)
        return np.asarray(stance_xy, dtype=float) + B[0] * math.exp(self.omega * tau)

    def nominal_footholds(self, stance_xy, stance_side: str, heading: float = 0.0,
                          command=(0.0, 0.0, 0.0)) -> np.ndarray:
        """(3, 2) nominal footholds p0 + cumulative dP_k."""
        _, _, dP = self.nominal(stance_side, heading, command)
        return np.asarray(stance_xy, dtype=float) + np.cumsum(dP, axis=0)
