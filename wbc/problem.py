"""The whole-body QP assembled from Task and Limit objects: tasks sum into the objective, limits
stack their rows; neither needs code here to be added or removed.

Variables x = [vdot (nv), f (3 n_points)] (:class:`wbc.limits.VariableLayout`). With the tasks'
rows stacked (J: k x nv, weights w, r = a_des - Jdot v, see :mod:`wbc.tasks`), the QP is

    min 1/2 ( ||J vdot - r||^2_W + reg_vdot ||vdot||^2 + reg_force ||f||^2 )
    s.t. the equality and inequality rows of every limit,

i.e. H = blockdiag(J^T W J + reg_vdot I, reg_force I) and g = [-J^T W r; 0] in the form of
:class:`planners.qp.QP`. Every task is bound to views of its rows of the stacked objective and
every limit writes into its own row block of the QP, all preallocated: one tick is a pass over the
objects plus a handful of whole-array operations.
"""

from __future__ import annotations

import numpy as np

from planners.qp import QP
from wbc.limits import EQUALITY, INEQUALITY, Limit, VariableLayout
from wbc.tasks import Task


class WholeBodyQP:
    """Stacks ``tasks`` (objective) and ``limits`` (rows) into one :class:`planners.qp.QP` (``qp``).

    :meth:`assemble` writes the tick's H, g and rows at the kinematics' current state. A task whose
    ``active`` flag is False is skipped and weighted zero; its rows stay in the problem, so the
    QP's size (and a solver's warm start) is the same in every phase.
    """

    def __init__(self, layout: VariableLayout, tasks: list[Task], limits: list[Limit], reg_vdot: float,
                 reg_force: float):
        self.layout = layout
        self.tasks = list(tasks)
        self.limits = list(limits)
        nv, n = layout.nv, layout.n
        k = sum(task.dim for task in self.tasks)
        self.J = np.zeros((k, nv))
        self._r = np.zeros(k)
        self._w = np.zeros(k)
        self._rate = np.zeros(k)
        self._wj = np.zeros((k, nv))
        # views used every tick, made once
        self._JT = self.J.T
        self._w_col = self._w[:, None]
        # the stacked objective's per-row data; every task keeps views of its rows (Task.bind)
        self.err = np.zeros(k)
        self.drift = np.zeros(k)
        self.weight = np.zeros(k)
        self.kp = np.zeros(k)
        self.kd = np.zeros(k)
        self.xdot_des = np.zeros(k)
        self.a_ff = np.zeros(k)
        # 1 on the rows of active tasks, 0 on the others
        self._row_on = np.ones(k)
        self._task_blocks = []
        start = 0
        for task in self.tasks:
            sl = slice(start, start + task.dim)
            task.bind(self.weight[sl], self.kp[sl], self.kd[sl], self.xdot_des[sl], self.a_ff[sl])
            task.setup_terms(self.J[sl], self.err[sl], self.drift[sl])
            self._task_blocks.append([task, sl, self.J[sl], self.err[sl], self.drift[sl], True])
            start += task.dim
        self.reg_vdot = float(reg_vdot)

        unknown = [lim for lim in self.limits if lim.kind not in (EQUALITY, INEQUALITY)]
        if unknown:
            raise ValueError(f"limit {unknown[0].name!r} has kind {unknown[0].kind!r}; "
                             f"use {EQUALITY!r} or {INEQUALITY!r}")
        n_eq = sum(lim.dim for lim in self.limits if lim.kind == EQUALITY)
        n_in = sum(lim.dim for lim in self.limits if lim.kind == INEQUALITY)
        self.qp = qp = QP(n, n_eq, n_in)
        # the force block of the Hessian is the constant regularization; the vdot block is rebuilt
        qp.H[nv:, nv:] = np.eye(n - nv) * float(reg_force)
        self._H_vv = qp.H[:nv, :nv]
        self._g_v = qp.g[:nv]
        # a writable view of the vdot block's diagonal in H
        self._diag = np.lib.stride_tricks.as_strided(qp.H, shape=(nv,), strides=((n + 1) * qp.H.itemsize,))
        self._limit_rows = []
        self._limit_slices = {}
        eq, ineq = 0, n_eq
        for lim in self.limits:
            if lim.kind == EQUALITY:
                sl = slice(eq, eq + lim.dim)
                eq += lim.dim
                block = (lim, qp.rows[sl], qp.lower[sl], qp.lower[sl])
            else:
                sl = slice(ineq, ineq + lim.dim)
                ineq += lim.dim
                block = (lim, qp.rows[sl], qp.lower[sl], qp.upper[sl])
            lim.setup(layout, block[1], block[2], block[3])
            self._limit_rows.append(block)
            self._limit_slices[id(lim)] = sl

    def rows_of(self, item) -> slice:
        """The rows of a task in the stacked objective, or of a limit in ``qp.rows``."""
        for task, sl, *_ in self._task_blocks:
            if task is item:
                return sl
        if id(item) in self._limit_slices:
            return self._limit_slices[id(item)]
        raise KeyError(f"{item!r} is not part of this problem")

    def assemble(self, kin) -> None:
        """H, g and every limit's rows at the kinematics' current state."""
        row_on = self._row_on
        for entry in self._task_blocks:
            task, sl, jac, err, drift, was_active = entry
            if task.active:
                task.write_terms(kin, jac, err, drift)
            if task.active != was_active:
                row_on[sl] = 1.0 if task.active else 0.0
                entry[5] = task.active
        # r = a_des - Jdot v = a_ff - Kp e - Kd (J v - xdot_d) - Jdot v, all rows at once
        J, r, rate = self.J, self._r, self._rate
        np.matmul(J, kin.v, out=rate)
        rate -= self.xdot_des
        rate *= self.kd
        np.multiply(self.kp, self.err, out=r)
        r += rate
        r += self.drift
        np.subtract(self.a_ff, r, out=r)
        np.multiply(self.weight, row_on, out=self._w)
        wj = np.multiply(J, self._w_col, out=self._wj)
        np.matmul(self._JT, wj, out=self._H_vv)
        self._diag += self.reg_vdot
        np.matmul(r, wj, out=self._g_v)
        np.negative(self._g_v, out=self._g_v)
        for lim, rows, lower, upper in self._limit_rows:
            lim.write(kin, rows, lower, upper)
