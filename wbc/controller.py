"""The whole-body controller: a weighted QP in generalized accelerations and contact forces.

Variables x = [vdot (nv = 22), f (4 points x 3)] = 34, the same in every phase.

    min  sum_tasks || J vdot + Jdot v - a_des ||^2_W + reg_vdot ||vdot||^2 + reg_force ||f||^2
    s.t. M_b vdot + h_b = J_b^T f                          (floating-base rows, 6)
         |fx| + |fy| <= mu fz                             (friction pyramid, 16)
         fz in [fz_min, fz_max] (stance), fz = 0 (swing)  (4)
         -peak <= A^T (M_j vdot + h_j - J_j^T f) <= peak  (motor envelope of the 10 leg joints)

M and h are Pinocchio's joint-space mass matrix and bias (Coriolis + gravity), J the stacked
contact-point Jacobians (world axes) and A the leg motor map (models.actuation). The leg torques
follow from the joint rows, tau = M_j vdot + h_j - J_j^T f. The arms get accelerations (a hold
task) but no torques: the actuator interface holds them with its own PD.

The tasks (wbc.tasks) and the constraints (wbc.limits) are objects; :class:`wbc.problem.WholeBodyQP`
stacks them and a :mod:`planners.qp` back end solves the result. This module only chooses BRUCE's
set of them and maps :class:`wbc.targets.WBCTargets` onto them.
"""

from __future__ import annotations

import math
import time

import numpy as np

from models import bruce_data as bd
from models.actuation import torque_envelope
from planners.qp import make_solver
from wbc.config import WBCConfig
from wbc.kinematics import WBCKinematics
from wbc.limits import FloatingBaseDynamics, FrictionPyramid, NormalForceBounds, TorqueEnvelope, VariableLayout
from wbc.problem import WholeBodyQP
from wbc.targets import WBCSolution, WBCTargets
from wbc.tasks import (AngularMomentumTask, BaseOrientationTask, ContactPointsTask, JointPostureTask,
                       LinearMomentumTask, SwingAnklePositionTask, SwingFootOrientationTask)
from wbc.timing import TickTimer

N_POINTS = len(bd.CONTACT_POINTS)
_SIDE_POINTS = {"l": (0, 1), "r": (2, 3)}


class WholeBodyController:
    """TSID-style inverse-dynamics QP on the Pinocchio model of BRUCE.

    Usage: ``wbc = WholeBodyController(robot, WBCConfig())``; ``sol = wbc.solve(q, v, targets)``
    with (q, v) in Pinocchio conventions (``robot.configuration(...)``). The solution holds
    accelerations, contact forces and leg torques (:class:`wbc.targets.WBCSolution`). A failed or
    non-finite tick returns the previous solution with ``ok = False`` and increments
    ``qp_failures``; it never raises.

    ``solve`` evaluates the model (``self.kin.update``) unless it is already current at exactly
    (q, v): an estimator that reads the same kinematics first (the walker) pays for it once per tick,
    and the step timer then covers the QP work only.

    ``extra_tasks`` / ``extra_limits``: more :class:`wbc.tasks.Task` / :class:`wbc.limits.Limit`
    objects for the QP beside BRUCE's own (their targets are the caller's to set between ticks).
    """

    def __init__(self, robot, config: WBCConfig | None = None, extra_tasks=(), extra_limits=()):
        self.config = config = config if config is not None else WBCConfig()
        self.robot = robot
        self.kin = kin = WBCKinematics(robot)
        nv = kin.nv
        self.nv = nv
        self.layout = layout = VariableLayout(nv, N_POINTS)
        self.n = layout.n
        self._leg_v = kin.v_index[: bd.N_LEG]
        self._joint_v = kin.v_index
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
                      self.posture, self.arm_hold, *extra_tasks]
        # linear momentum gains and weights of the two phases (xy damped only in single stance)
        self._com_kp = {False: np.asarray(config.com_kp, dtype=float),
                        True: np.array([0.0, 0.0, config.com_kp[2]])}
        self._com_weight = {False: np.array([config.w_com_xy_double, config.w_com_xy_double, config.w_com_z]),
                            True: np.array([config.w_com_xy_single, config.w_com_xy_single, config.w_com_z])}

        # constraints
        peak = {} if config.motor_peak is None else {"peak": config.motor_peak}
        self.dynamics = FloatingBaseDynamics()
        self.friction = FrictionPyramid(config.mu, N_POINTS, config.friction_pyramid)
        self.normal_force = NormalForceBounds(N_POINTS, config.fz_min, config.fz_max)
        self.torque_envelope = TorqueEnvelope.from_one_sided(*torque_envelope(**peak), self._leg)
        self.limits = [self.dynamics, self.friction, self.normal_force, self.torque_envelope, *extra_limits]

        self.problem = WholeBodyQP(layout, self.tasks, self.limits, config.reg_vdot, config.reg_force)
        self.qp = self.problem.qp
        self.solver = make_solver(config.solver, self.qp, config.solver_eps, config.solver_max_iter)
        self.qp_failures = 0
        self.solve_count = 0
        self.solve_timer = TickTimer(config.timing_window)
        self.step_timer = TickTimer(config.timing_window)
        self._tau = np.zeros(nv)
        self._contact_key = None
        self._swinging = []
        self._damped = None
        self._posture_weighted = True  # the first tick writes the posture weights
        self.last = WBCSolution(np.zeros(nv), np.zeros(bd.N_JOINTS), np.zeros((N_POINTS, 3)), np.zeros(bd.N_LEG),
                                np.zeros(bd.N_JOINTS), False)

    # ---- targets -----------------------------------------------------------------------------
    def _set_targets(self, t: WBCTargets) -> None:
        kin = self.kin
        mask = np.asarray(t.contact, dtype=bool)
        key = tuple(mask.tolist())
        # the contact phase changes a few times per second: its rows are rewritten only then
        if key != self._contact_key or t.fz_min is not None or t.fz_max is not None:
            self.stance.set_mask(mask)
            self.normal_force.set_contacts(mask, t.fz_min, t.fz_max)
            swinging = {side: not (key[a] or key[b]) for side, (a, b) in _SIDE_POINTS.items()}
            for side, on in swinging.items():
                self.swing_ankle[side].active = self.swing_foot[side].active = on
            self._swinging = [side for side, on in swinging.items() if on]
            self._contact_key = None if t.fz_min is not None or t.fz_max is not None else key
        lm = self.linear_momentum
        lm.set_target(kin, t.com, t.com_vel, t.com_acc)
        damped = bool(t.com_xy_damped_only)
        if damped is not self._damped:
            lm.kp[:] = self._com_kp[damped]
            lm.weight[:] = self._com_weight[damped]
            self._damped = damped
        self.base_orientation.set_target(t.base_rotation(), t.base_ang_vel)
        self.posture.set_target(t.posture, t.posture_vel, t.posture_acc)
        # the configured weights stay in place until a tick brings its own (and after it, return)
        if t.posture_weight is not None or self._posture_weighted:
            self.posture.weight[:] = self.config.w_posture if t.posture_weight is None else t.posture_weight
            self._posture_weighted = t.posture_weight is not None
        self.arm_hold.set_target(t.posture)
        for side in self._swinging:
            st = t.swing[side]
            self.swing_ankle[side].set_target(st.pos, st.vel, st.acc)
            self.swing_foot[side].set_target(st.yaw, st.yaw_rate)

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
        if math.isfinite(float(q @ q) + float(v @ v)):
            # a caller that already updated the kinematics at this (q, v) (an estimator) is not redone
            if not self.kin.is_current(q, v):
                self.kin.update(q, v)
            try:
                self._set_targets(targets)
                self.problem.assemble(self.kin)
                assembled = True
            except (ValueError, FloatingPointError, np.linalg.LinAlgError):
                assembled = False
            if assembled:
                ts = time.perf_counter()
                x, ok = self.solver.solve()
                self.solve_timer.record(time.perf_counter() - ts)
        if ok:
            sol = self._solution(x)
        else:
            self.qp_failures += 1
            prev = self.last
            sol = WBCSolution(prev.vdot, prev.qddot, prev.forces, prev.tau_legs, prev.tau, False)
        self.last = sol
        self.step_timer.record(time.perf_counter() - t0)
        return sol

    def _solution(self, x: np.ndarray) -> WBCSolution:
        kin, nv = self.kin, self.nv
        vdot = x[:nv].copy()
        f = x[nv:].copy()
        # tau = M vdot + h - Jc^T f, of which the leg rows are the motor torques
        tau_pin = np.matmul(kin.M, vdot, out=self._tau)
        tau_pin += kin.h
        tau_pin -= f @ kin.Jc
        tau = np.zeros(bd.N_JOINTS)
        tau[: bd.N_LEG] = tau_pin[self._leg_v]
        return WBCSolution(vdot, vdot[self._joint_v], f.reshape(N_POINTS, 3), tau[: bd.N_LEG].copy(), tau, True)

    def reset_stats(self) -> None:
        self.qp_failures = 0
        self.solve_count = 0
        self.solve_timer.reset()
        self.step_timer.reset()

    def stats(self) -> dict:
        return {"solver": self.config.solver, "ticks": self.solve_count, "qp_failures": self.qp_failures,
                "cold_retries": int(self.solver.cold_retries),
                "solve_time": self.solve_timer.summary(), "step_time": self.step_timer.summary()}
