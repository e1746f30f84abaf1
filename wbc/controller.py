"""The whole-body controller: a weighted QP in generalized accelerations and contact forces.

Variables x = [vdot (nv = 22), f (4 points x 3)] = 34, the same in every phase.

    min  sum_tasks || J vdot + Jdot v - a_des ||^2_W + reg_vdot ||vdot||^2 + reg_force ||f||^2
    s.t. M_b vdot + h_b = J_b^T f                          (floating-base rows, 6)
         |fx|, |fy| <= mu fz                              (friction pyramid, 16)
         fz in [fz_min, fz_max] (stance), fz = 0 (swing)  (4)
         -peak <= A^T (M_j vdot + h_j - J_j^T f) <= peak  (motor envelope of the 10 leg joints)

M and h are Pinocchio's joint-space mass matrix and bias (Coriolis + gravity), J the stacked
contact-point Jacobians (world axes) and A the leg motor map (models.actuation). The leg torques
follow from the joint rows, tau = M_j vdot + h_j - J_j^T f. The arms get accelerations (a hold
task) but no torques: the actuator interface holds them with its own PD.
"""

from __future__ import annotations

import math
import time

import numpy as np

from eco_mpc.actuator import ActuatorCommand
from models import bruce_data as bd
from models.actuation import torque_envelope
from wbc.config import JointFeedbackConfig, WBCConfig
from wbc.feedback import JointFeedback
from wbc.kinematics import WBCKinematics
from wbc.solvers import make_backend
from wbc.targets import WBCSolution, WBCTargets
from wbc.tasks import (AngularMomentumTask, BaseOrientationTask, ContactPointsTask, JointPostureTask,
                       LinearMomentumTask, SwingAnklePositionTask, SwingFootOrientationTask)
from wbc.timing import TickTimer

N_POINTS = len(bd.CONTACT_POINTS)
N_FORCE = 3 * N_POINTS
N_EQ = 6
N_FRICTION = 4 * N_POINTS


class WholeBodyController:
    """TSID-style inverse-dynamics QP on the Pinocchio model of BRUCE.

    Usage: ``wbc = WholeBodyController(robot, WBCConfig())``; ``sol = wbc.solve(q, v, targets)``
    with (q, v) in Pinocchio conventions (``robot.from_state(state)``); ``wbc.command(sol, state)``
    turns a solution into an ActuatorCommand. A failed or non-finite tick returns the previous
    solution with ``ok = False`` and increments ``qp_failures``; it never raises.

    ``solve`` evaluates the model (``self.kin.update``) unless it is already current at exactly
    (q, v): an estimator that reads the same kinematics first (the walker) pays for it once per tick,
    and the step timer then covers the QP work only.
    """

    def __init__(self, robot, config: WBCConfig | None = None,
                 feedback: JointFeedbackConfig | None = None):
        self.config = config = config if config is not None else WBCConfig()
        self.robot = robot
        self.kin = kin = WBCKinematics(robot)
        nv = kin.nv
        self.nv = nv
        self.n = nv + N_FORCE
        self._leg_v = kin.v_index[: bd.N_LEG]
        # the leg velocity indices as a slice where they are contiguous (views, not copies, of M rows)
        lo = int(self._leg_v[0])
        contiguous = np.array_equal(self._leg_v, np.arange(lo, lo + bd.N_LEG))
        self._leg = slice(lo, lo + bd.N_LEG) if contiguous else self._leg_v

        # tasks
        self.angular_momentum = AngularMomentumTask(config.k_damping, config.w_angular_momentum)
        self.linear_momentum = LinearMomentumTask(config.com_kp, config.com_kd,
                                                  (config.w_com_xy_double, config.w_com_xy_double, config.w_com_z))
        self.base_orientation = BaseOrientationTask(config.base_kp, config.base_kd, config.w_base_orientation, nv)
        self.stance = ContactPointsTask(config.w_stance)
        self.swing_ankle = {s: SwingAnklePositionTask(s, config.swing_kp, config.swing_kd, config.w_swing_ankle)
                            for s in ("l", "r")}
        self.swing_foot = {s: SwingFootOrientationTask(s, config.swing_rot_kp, config.swing_rot_kd,
                                                       config.w_swing_foot_orientation) for s in ("l", "r")}
        self.posture = JointPostureTask("posture", range(bd.N_LEG), kin, config.posture_kp, config.posture_kd,
                                        config.w_posture)
        self.arm_hold = JointPostureTask("arm_hold", range(bd.N_LEG, bd.N_JOINTS), kin, config.arm_kp,
                                         config.arm_kd, config.w_arm_hold)
        self.tasks = [self.angular_momentum, self.linear_momentum, self.base_orientation, self.stance,
                      self.swing_ankle["l"], self.swing_ankle["r"], self.swing_foot["l"], self.swing_foot["r"],
                      self.posture, self.arm_hold]
        side_of = {id(self.swing_ankle[s]): s for s in ("l", "r")}
        side_of.update({id(self.swing_foot[s]): s for s in ("l", "r")})
        rows, start = [], 0
        for task in self.tasks:
            rows.append((task, slice(start, start + task.dim), side_of.get(id(task))))
            start += task.dim
        # (task, its rows in the stacked objective, the swing side it belongs to or None)
        self._task_rows = rows
        self._J = np.zeros((start, nv))
        self._r = np.zeros(start)
        self._w = np.zeros(start)
        # the stacked objective's per-row data: every task keeps views of its rows (Task.bind), so
        # a_des of all rows is a few array operations per tick
        self._err = np.zeros(start)
        self._drift = np.zeros(start)
        self._w_task = np.zeros(start)
        self._kp = np.zeros(start)
        self._kd = np.zeros(start)
        self._xdot_des = np.zeros(start)
        self._a_ff = np.zeros(start)
        # 1 on the rows in use this tick, 0 on the rows of a foot that is not swinging
        self._row_on = np.ones(start)
        self._swing_rows = {"l": [], "r": []}
        self._task_views = []
        for task, sl, side in rows:
            task.bind(self._w_task[sl], self._kp[sl], self._kd[sl], self._xdot_des[sl], self._a_ff[sl])
            self._task_views.append((task, self._J[sl], self._err[sl], self._drift[sl], side))
            if side is not None:
                self._swing_rows[side].extend(range(sl.start, sl.stop))
        self._swing_rows = {side: np.array(idx) for side, idx in self._swing_rows.items()}
        self._swinging = {"l": True, "r": True}
        # linear momentum gains and weights of the two phases (xy damped only in single stance)
        self._com_kp = {False: np.asarray(config.com_kp, dtype=float),
                        True: np.array([0.0, 0.0, config.com_kp[2]])}
        self._com_weight = {False: np.array([config.w_com_xy_double, config.w_com_xy_double, config.w_com_z]),
                            True: np.array([config.w_com_xy_single, config.w_com_xy_single, config.w_com_z])}
        self._fz_lo = np.full(N_POINTS, config.fz_min)
        self._fz_hi = np.full(N_POINTS, config.fz_max)

        # constraints, fixed structure
        peak = {} if config.motor_peak is None else {"peak": config.motor_peak}
        g_env, h_env = torque_envelope(**peak)
        half = len(h_env) // 2
        if np.allclose(g_env[half:], -g_env[:half]):
            self._env_G = g_env[:half]
            self._env_u = h_env[:half].copy()
            self._env_l = -h_env[half:]
        else:  # a general envelope: one-sided rows
            self._env_G = g_env
            self._env_u = h_env.copy()
            self._env_l = np.full(len(h_env), -np.inf)
        self._env_G_neg = -self._env_G
        n_env = len(self._env_u)
        self.n_in = N_FRICTION + N_POINTS + n_env
        self.H = np.zeros((self.n, self.n))
        # the force block of the Hessian is the constant regularization; the vdot block is rebuilt
        self.H[nv:, nv:] = np.eye(N_FORCE) * config.reg_force
        self.g = np.zeros(self.n)
        self.A = np.zeros((N_EQ, self.n))
        self.b = np.zeros(N_EQ)
        self.C = np.zeros((self.n_in, self.n))
        self.l = np.full(self.n_in, -np.inf)
        self.u = np.zeros(self.n_in)
        mu = config.mu
        for k in range(N_POINTS):
            fx, fy, fz = nv + 3 * k, nv + 3 * k + 1, nv + 3 * k + 2
            for j, (col, sign) in enumerate(((fx, 1.0), (fx, -1.0), (fy, 1.0), (fy, -1.0))):
                row = 4 * k + j
                self.C[row, col] = sign
                self.C[row, fz] = -mu
            self.C[N_FRICTION + k, fz] = 1.0
        self._fz_rows = slice(N_FRICTION, N_FRICTION + N_POINTS)
        self._env_rows = slice(N_FRICTION + N_POINTS, self.n_in)
        self._C_env = self.C[self._env_rows]

        self.solver = make_backend(config.solver, self.n, N_EQ, self.n_in, config.solver_eps,
                                   config.solver_max_iter)
        self.qp_failures = 0
        self.solve_count = 0
        self.solve_timer = TickTimer(config.timing_window)
        self.step_timer = TickTimer(config.timing_window)
        self.feedback = JointFeedback(feedback if feedback is not None else JointFeedbackConfig())
        self.last = WBCSolution(np.zeros(nv), np.zeros((N_POINTS, 3)), np.zeros(bd.N_LEG),
                                np.zeros(bd.N_JOINTS), False)

    # ---- assembly ----------------------------------------------------------------------------
    def _set_targets(self, t: WBCTargets) -> None:
        kin = self.kin
        mask = np.asarray(t.contact, dtype=bool)
        self.stance.set_mask(mask)
        lm = self.linear_momentum
        lm.set_target(kin, t.com, t.com_vel, t.com_acc)
        damped = bool(t.com_xy_damped_only)
        lm.kp[:] = self._com_kp[damped]
        lm.weight[:] = self._com_weight[damped]
        self.base_orientation.set_target(t.base_rotation(), t.base_ang_vel)
        self.posture.set_target(t.posture)
        self.arm_hold.set_target(t.posture)
        now = {"l": not (mask[0] or mask[1]), "r": not (mask[2] or mask[3])}
        for side, swinging in now.items():
            if swinging != self._swinging[side]:
                self._row_on[self._swing_rows[side]] = 1.0 if swinging else 0.0
                self._swinging[side] = swinging
            if swinging:
                st = t.swing[side]
                self.swing_ankle[side].set_target(st.pos, st.vel, st.acc)
                self.swing_foot[side].set_target(st.yaw, st.yaw_rate)
        fz_lo = self._fz_lo if t.fz_min is None else np.asarray(t.fz_min, dtype=float)
        fz_hi = self._fz_hi if t.fz_max is None else np.asarray(t.fz_max, dtype=float)
        self.l[self._fz_rows] = np.where(mask, fz_lo, 0.0)
        self.u[self._fz_rows] = np.where(mask, fz_hi, 0.0)

    def _assemble(self) -> None:
        kin, nv = self.kin, self.nv
        J, err, drift = self._J, self._err, self._drift
        swinging = self._swinging
        for task, jac, e, d, side in self._task_views:
            if side is None or swinging[side]:
                task.write_terms(kin, jac, e, d)
        # r = a_des - Jdot v = a_ff - Kp e - Kd (J v - xdot_d) - Jdot v, all rows at once
        rate = J @ kin.v - self._xdot_des
        r = self._r
        r[:] = self._a_ff - self._kp * err - self._kd * rate - drift
        w = self._w
        np.multiply(self._w_task, self._row_on, out=w)
        wj = J * w[:, None]
        cfg = self.config
        H = self.H
        Hv = J.T @ wj
        Hv.flat[::nv + 1] += cfg.reg_vdot
        H[:nv, :nv] = Hv
        self.g[:nv] = -(wj.T @ r)
        # floating-base rows: M_b vdot - J_b^T f = -h_b
        M, Jc, h = kin.M, kin.Jc, kin.h
        self.A[:, :nv] = M[:6]
        np.negative(Jc[:, :6].T, out=self.A[:, nv:])
        np.negative(h[:6], out=self.b)
        # torque envelope on tau_legs = M_j vdot + h_j - J_j^T f
        leg = self._leg
        C_env = self._C_env
        np.matmul(self._env_G, M[leg], out=C_env[:, :nv])
        np.matmul(self._env_G_neg, Jc[:, leg].T, out=C_env[:, nv:])
        gh = self._env_G @ h[leg]
        np.subtract(self._env_l, gh, out=self.l[self._env_rows])
        np.subtract(self._env_u, gh, out=self.u[self._env_rows])

    def _problem_finite(self) -> bool:
        """Non-finite targets reach g, l or u; the matrices depend on the (finite) model only, so
        their checks are a cheap trace and one row sum."""
        s = self.g.sum() + self.b.sum() + self.H.trace() + self.A.sum() + self._C_env.sum()
        # a NaN bound fails l <= u as well
        return bool(math.isfinite(s) and (self.l <= self.u).all())

    # ---- public API --------------------------------------------------------------------------
    def solve(self, q: np.ndarray, v: np.ndarray, targets: WBCTargets) -> WBCSolution:
        """One QP tick at (q, v) (Pinocchio conventions) toward ``targets``.

        Raises ValueError only for targets of the wrong shape; numerical trouble (non-finite input,
        infeasible bounds, a solver failure) returns the previous solution with ok = False.
        """
        t0 = time.perf_counter()
        targets.check_shapes()
        self.solve_count += 1
        ok = False
        if np.isfinite(q).all() and np.isfinite(v).all():
            # a caller that already updated the kinematics at this (q, v) (an estimator) is not redone
            if not self.kin.is_current(q, v):
                self.kin.update(q, v)
            try:
                self._set_targets(targets)
                self._assemble()
                finite = self._problem_finite()
            except (ValueError, FloatingPointError, np.linalg.LinAlgError):
                finite = False
            if finite:
                ts = time.perf_counter()
                x, ok = self.solver.solve(self.H, self.g, self.A, self.b, self.C, self.l, self.u)
                self.solve_timer.record(time.perf_counter() - ts)
        if ok:
            sol = self._solution(x)
        else:
            self.qp_failures += 1
            prev = self.last
            sol = WBCSolution(prev.vdot, prev.forces, prev.tau_legs, prev.tau, False)
        self.last = sol
        self.step_timer.record(time.perf_counter() - t0)
        return sol

    def _solution(self, x: np.ndarray) -> WBCSolution:
        kin, nv = self.kin, self.nv
        vdot = x[:nv].copy()
        f = x[nv:].copy()
        tau_pin = kin.M @ vdot + kin.h - kin.Jc.T @ f
        tau_legs = tau_pin[self._leg_v]
        tau = np.zeros(bd.N_JOINTS)
        tau[: bd.N_LEG] = tau_legs
        return WBCSolution(vdot, f.reshape(N_POINTS, 3), tau_legs, tau, True)

    def command(self, sol: WBCSolution, state) -> ActuatorCommand:
        """ActuatorCommand from a solution: tau_ff = the QP leg torques (arms left to the actuator's
        hold), plus the optional joint PD of :class:`wbc.feedback.JointFeedback` on the legs."""
        if not self.feedback.enabled:
            return ActuatorCommand(tau_ff=sol.tau.copy())
        qddot = sol.vdot[self.kin.v_index]
        q_des, qdot_des = self.feedback.update(state.q, state.qdot, qddot)
        return ActuatorCommand(tau_ff=sol.tau.copy(), q_des=q_des.copy(), qdot_des=qdot_des.copy(),
                               kp=self.feedback.kp, kd=self.feedback.kd)

    def reset_stats(self) -> None:
        self.qp_failures = 0
        self.solve_count = 0
        self.solve_timer.reset()
        self.step_timer.reset()

    def stats(self) -> dict:
        return {"solver": self.config.solver, "ticks": self.solve_count, "qp_failures": self.qp_failures,
                "cold_retries": int(getattr(self.solver, "cold_retries", 0)),
                "solve_time": self.solve_timer.summary(), "step_time": self.step_timer.summary()}
