"""Whole-body QP tasks: each one states a task quantity x(q), its Jacobian and drift, and a desired
task acceleration; the QP minimizes  sum_tasks || J vdot + Jdot v - a_des ||^2_W.

Every task follows one pattern (after the task objects of the mink IK library):

    compute_error(kin)     e = x (-) x_d            task tangent (m, rad, or N s for momentum)
    compute_jacobian(kin)  J with  d e / dt = J v   (k x nv, at a fixed target)
    compute_drift(kin)     Jdot v                   (k,)
    desired_acceleration   a_des = a_ff - Kp e - Kd (J v - xdot_d)

so a PD law acts on the task error with feed-forward a_ff. Weights are per task row (k,).
``kin`` is a :class:`wbc.kinematics.WBCKinematics` updated at the current (q, v).

The per-row arrays (weight, kp, kd, xdot_des, a_ff) are written in place by the setters, so that an
assembler (:class:`wbc.problem.WholeBodyQP`) can :meth:`Task.bind` them to its rows of one stacked
objective and evaluate every task's a_des in a few array operations (see :meth:`Task.write_terms`).
A task whose ``active`` flag is False (a swing task of a foot in stance) gets weight zero and is not
evaluated.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
import pinocchio as pin

from models.rotations import log3_drift, rot_z
from wbc.kinematics import ANKLE_FRAMES, SOLE_FRAMES


_LOCAL = pin.ReferenceFrame.LOCAL
_frame_jacobian, _frame_acceleration = pin.getFrameJacobian, pin.getFrameAcceleration


def _vec(value, dim: int, label: str) -> np.ndarray:
    """A scalar or a dim-vector as a float array of dim entries; ValueError naming ``label``."""
    arr = np.asarray(value, dtype=float)
    if arr.size not in (1, dim):
        raise ValueError(f"task {label}: expected a scalar or {dim} values, got {arr.size}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"task {label}: values must be finite and non-negative, got {arr}")
    return np.broadcast_to(arr.ravel() if arr.size == dim else arr.reshape(()), (dim,)).copy()


class Task(ABC):
    """A weighted acceleration-level task of dimension ``dim``."""

    dim: int = 0

    def __init__(self, name: str, weight, kp=0.0, kd=0.0):
        self.name = name
        self.active = True
        self.weight = _vec(weight, self.dim, f"{name}.weight")
        self.kp = _vec(kp, self.dim, f"{name}.kp")
        self.kd = _vec(kd, self.dim, f"{name}.kd")
        self.xdot_des = np.zeros(self.dim)
        self.a_ff = np.zeros(self.dim)

    @abstractmethod
    def compute_error(self, kin) -> np.ndarray:
        """e = x (-) x_d."""

    @abstractmethod
    def compute_jacobian(self, kin) -> np.ndarray:
        """J such that d x / dt = J v."""

    @abstractmethod
    def compute_drift(self, kin) -> np.ndarray:
        """Jdot v: the task acceleration at vdot = 0."""

    def bind(self, weight: np.ndarray, kp: np.ndarray, kd: np.ndarray, xdot_des: np.ndarray,
             a_ff: np.ndarray) -> None:
        """Keep the per-row arrays in the given (dim,) views (a stacked objective's rows), values kept."""
        for name, view in (("weight", weight), ("kp", kp), ("kd", kd), ("xdot_des", xdot_des), ("a_ff", a_ff)):
            view[:] = getattr(self, name)
            setattr(self, name, view)

    def setup_terms(self, jac: np.ndarray, err: np.ndarray, drift: np.ndarray) -> None:
        """Write the entries of this task's rows that never change, once (they start at zero)."""

    def write_terms(self, kin, jac: np.ndarray, err: np.ndarray, drift: np.ndarray) -> None:
        """Write J, e and Jdot v into this task's rows of a stacked objective.

        Rows the task knows to be zero (a zero error or drift) or constant (written by
        :meth:`setup_terms`) are left as they are. With them  a_des = a_ff - Kp e - Kd (J v - xdot_d)
        row by row. ``xdot_des`` may be written here too, when it depends on the state.
        """
        jac[:] = self.compute_jacobian(kin)
        err[:] = self.compute_error(kin)
        drift[:] = self.compute_drift(kin)

    def desired_acceleration(self, kin, jacobian: np.ndarray | None = None) -> np.ndarray:
        """a_des = a_ff - Kp e - Kd (J v - xdot_d)."""
        jac = self.compute_jacobian(kin) if jacobian is None else jacobian
        rate = jac @ kin.v - self.xdot_des
        return self.a_ff - self.kp * self.compute_error(kin) - self.kd * rate


class AngularMomentumTask(Task):
    """Centroidal angular momentum damping: kdot_d = -K k (k = A_g[3:] v, N m s).

    The task quantity is taken as the angular momentum itself (a velocity-level quantity), so the
    PD form reduces to a_des = -Kd (k - k_d) with Kd = K and k_d = 0 unless set.
    """

    dim = 3

    def __init__(self, damping=(10.0, 10.0, 1.0), weight=1.0):
        super().__init__("angular_momentum", weight, 0.0, damping)

    def compute_error(self, kin) -> np.ndarray:
        return np.zeros(3)

    def compute_jacobian(self, kin) -> np.ndarray:
        return kin.Ag[3:]

    def compute_drift(self, kin) -> np.ndarray:
        return kin.dAg_v[3:]

    def write_terms(self, kin, jac, err, drift) -> None:
        jac[:] = kin.Ag[3:]
        drift[:] = kin.dAg_v[3:]


class LinearMomentumTask(Task):
    """Linear momentum toward a CoM target: the task quantity is x = m c (kg m), J = A_g[:3], so

        m cddot_des = m [cddot_ff + Kp (c_d - c) + Kd (cdot_d - cdot)].
    """

    dim = 3

    def __init__(self, kp=(50.0, 50.0, 100.0), kd=(14.0, 14.0, 20.0), weight=(50.0, 50.0, 100.0)):
        super().__init__("linear_momentum", weight, kp, kd)
        self.com_des = np.zeros(3)

    def set_target(self, kin, com, com_vel=None, com_acc=None) -> None:
        """CoM target (m), its velocity (m/s) and feed-forward acceleration (m/s^2), world axes."""
        m = kin.mass
        self.com_des = np.asarray(com, dtype=float)
        if com_vel is None:
            self.xdot_des[:] = 0.0
        else:
            np.multiply(m, com_vel, out=self.xdot_des)
        if com_acc is None:
            self.a_ff[:] = 0.0
        else:
            np.multiply(m, com_acc, out=self.a_ff)

    def compute_error(self, kin) -> np.ndarray:
        return kin.mass * (kin.com - self.com_des)

    def compute_jacobian(self, kin) -> np.ndarray:
        return kin.Ag[:3]

    def compute_drift(self, kin) -> np.ndarray:
        return kin.dAg_v[:3]

    def write_terms(self, kin, jac, err, drift) -> None:
        jac[:] = kin.Ag[:3]
        np.subtract(kin.com, self.com_des, out=err)
        err *= kin.mass
        drift[:] = kin.dAg_v[:3]


class _OrientationTask(Task):
    """Shared maths of the orientation tasks, for R (world from frame) toward a target R_d.

    Error e = log3(E), E = R_d^T R: the rotation from the target to the frame, in the frame's axes
    (rad). With the frame's angular velocity w in its own axes (Rdot = R [w]x) and R_d fixed,

        de/dt   = Jlog3(E) w                                  (exact at any error)
        d2e/dt2 = Jlog3(E) wdot + Hlog3(E, w) w

    (models.rotations.jlog3 and log3_drift, which is Hlog3(E, w) w). For a target turning at w_d
    (R_d's own axes), de/dt = Jlog3(E) (w - E^T w_d): the task's xdot_des is Jlog3(E) E^T w_d.
    """

    def _set_rotation_target(self, rot_des, ang_vel_des) -> None:
        self.rot_des = np.asarray(rot_des, dtype=float)
        self.ang_vel_des = np.zeros(3) if ang_vel_des is None else np.asarray(ang_vel_des, dtype=float)
        # any() of the floats: non-zero (NaN included) as count_nonzero, without numpy's dispatch
        self._turning = any(self.ang_vel_des.tolist())

    @abstractmethod
    def _evaluate(self, kin, jac: np.ndarray, err: np.ndarray, drift: np.ndarray, xdot: np.ndarray) -> None:
        """Write J, e, Jdot v and xdot_des at the kinematics' state (the task's one implementation)."""

    def _evaluated(self, kin) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J, e, Jdot v) in new arrays."""
        jac, err, drift = np.zeros((self.dim, kin.nv)), np.zeros(self.dim), np.zeros(self.dim)
        self._evaluate(kin, jac, err, drift, np.zeros(self.dim))
        return jac, err, drift

    def compute_jacobian(self, kin) -> np.ndarray:
        return self._evaluated(kin)[0]

    def compute_drift(self, kin) -> np.ndarray:
        return self._evaluated(kin)[2]

    def write_terms(self, kin, jac, err, drift) -> None:
        self._evaluate(kin, jac, err, drift, self.xdot_des)


class BaseOrientationTask(_OrientationTask):
    """Base orientation R (world from base) toward R_d, gains per BODY axis (roll, pitch, yaw).

    e = log3(R_d^T R) (body axes, rad); the base's angular velocity w is v[3:6] (body axes) and its
    derivative vdot[3:6], so J = Jlog3(E) [0 I 0] and Jdot v = Hlog3(E, w) w (see
    :class:`_OrientationTask`). ``set_target``'s angular velocity is the target's (its own axes).
    """

    dim = 3

    def __init__(self, kp=(1000.0, 1000.0, 200.0), kd=(50.0, 50.0, 20.0), weight=10.0, nv: int = 22):
        super().__init__("base_orientation", weight, kp, kd)
        self._set_rotation_target(np.eye(3), None)
        self.nv = nv

    def set_target(self, rot_des, ang_vel_body=None) -> None:
        self._set_rotation_target(rot_des, ang_vel_body)

    def compute_error(self, kin) -> np.ndarray:
        return pin.log3(self.rot_des.T @ kin.base_rot)

    def _evaluate(self, kin, jac, err, drift, xdot) -> None:
        E = self.rot_des.T @ kin.base_rot
        e = pin.log3(E)
        err[:] = e
        jl = pin.Jlog3(E)
        jac[:, 3:6] = jl
        log3_drift(E, kin.v[3:6], e, out=drift)
        if self._turning:
            np.matmul(jl, E.T @ self.ang_vel_des, out=xdot)
        else:
            xdot[:] = 0.0


class ContactPointsTask(Task):
    """Zero acceleration of the stance contact points (4 points x 3, world axes).

    Rows of swing points get weight zero; the task keeps its size in every phase. Optional Kd
    damps any residual point velocity (a_des = -Kd J v)."""

    dim = 12

    def __init__(self, weight=1e3, kd=0.0):
        super().__init__("stance_contact", weight, 0.0, kd)
        self.nominal_weight = float(np.max(self.weight))
        self.mask = np.ones(4, dtype=bool)

    def set_mask(self, mask) -> None:
        """(4,) True for the points in stance; the others get weight zero."""
        self.mask = np.array(mask, dtype=bool)
        self.weight.reshape(4, 3)[:] = (self.mask * self.nominal_weight)[:, None]

    def compute_error(self, kin) -> np.ndarray:
        return np.zeros(12)

    def compute_jacobian(self, kin) -> np.ndarray:
        return kin.Jc

    def compute_drift(self, kin) -> np.ndarray:
        return kin.contact_drift

    def write_terms(self, kin, jac, err, drift) -> None:
        jac[:] = kin.Jc
        drift[:] = kin.contact_drift


class SwingAnklePositionTask(Task):
    """Position of one swing ankle (frame 'ankle_l' or 'ankle_r', world, m) with PD + feed-forward:
    J = the frame's linear Jacobian (world axes), Jdot v = its classical acceleration at vdot = 0."""

    dim = 3

    def __init__(self, side: str, kp=1000.0, kd=100.0, weight=50.0):
        if side not in ANKLE_FRAMES:
            raise ValueError(f"side must be 'l' or 'r', got {side!r}")
        super().__init__(f"swing_ankle_{side}", weight, kp, kd)
        self.frame = ANKLE_FRAMES[side]
        self.pos_des = np.zeros(3)

    def set_target(self, pos, vel=None, acc=None) -> None:
        self.pos_des = np.asarray(pos, dtype=float)
        self.xdot_des[:] = 0.0 if vel is None else vel
        self.a_ff[:] = 0.0 if acc is None else acc

    def compute_error(self, kin) -> np.ndarray:
        return kin.frame_placement(self.frame).translation - self.pos_des

    def compute_jacobian(self, kin) -> np.ndarray:
        return kin.frame_jacobian(self.frame)[:3]

    def compute_drift(self, kin) -> np.ndarray:
        return kin.frame_linear_drift(self.frame)

    def write_terms(self, kin, jac, err, drift) -> None:
        fid = kin.frame_id(self.frame)
        np.subtract(kin.frame_views(fid)[0], self.pos_des, out=err)
        jac[:] = pin.getFrameJacobian(kin.model, kin.data, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
        drift[:] = pin.getFrameClassicalAcceleration(kin.model, kin.data, fid, pin.LOCAL_WORLD_ALIGNED).linear


class SwingFootOrientationTask(_OrientationTask):
    """Pitch and yaw of a swing foot (frame 'sole_l/r': x forward, z up); the foot cannot roll.

    Target R_d = Rz(yaw_d) (a level foot) turning at yaw_rate about z. Rows (y, z) of the
    orientation error e = log3(R_d^T R) (foot axes, rad), of J = Jlog3(E) J_w (J_w: the LOCAL
    angular Jacobian) and of Jdot v = Jlog3(E) a_w + Hlog3(E, w) w (w = J_w v, a_w: the LOCAL
    angular acceleration at vdot = 0); see :class:`_OrientationTask`.
    """

    dim = 2

    def __init__(self, side: str, kp=300.0, kd=35.0, weight=1.0):
        if side not in SOLE_FRAMES:
            raise ValueError(f"side must be 'l' or 'r', got {side!r}")
        super().__init__(f"swing_foot_orientation_{side}", weight, kp, kd)
        self.frame = SOLE_FRAMES[side]
        self._set_rotation_target(np.eye(3), None)
        self._drift3 = np.zeros(3)  # Hlog3(E, w) w, then the whole drift, before its rows are taken

    def set_target(self, yaw: float, yaw_rate: float = 0.0) -> None:
        # an array, which _set_rotation_target takes without a conversion (this runs every tick)
        self._set_rotation_target(rot_z(yaw), np.array([0.0, 0.0, float(yaw_rate)]))

    def compute_error(self, kin) -> np.ndarray:
        return pin.log3(self.rot_des.T @ kin.frame_placement(self.frame).rotation)[1:]

    def _evaluate(self, kin, jac, err, drift, xdot) -> None:
        fid = kin.frame_id(self.frame)
        model, data = kin.model, kin.data
        jw = _frame_jacobian(model, data, fid, _LOCAL)[3:6]
        E = self.rot_des.T @ kin.frame_views(fid)[1]
        e = pin.log3(E)
        err[:] = e[1:]
        jl = pin.Jlog3(E)
        jl_yz = jl[1:]
        np.matmul(jl_yz, jw, out=jac)
        a = log3_drift(E, jw @ kin.v, e, out=self._drift3)
        a += jl @ _frame_acceleration(model, data, fid, _LOCAL).angular
        drift[:] = a[1:]
        if self._turning:
            xdot[:] = (jl @ (E.T @ self.ang_vel_des))[1:]
        else:
            xdot[:] = 0.0


class JointPostureTask(Task):
    """Joint accelerations toward a reference posture: a_des = qdd_ref + Kp (q_ref - q) + Kd (qd_ref - qdot)
    (qd_ref, qdd_ref zero for a held posture).

    ``joints`` are indices into the model joint order (models.JOINT_NAMES); the task maps them to
    Pinocchio's order by name through the kinematics' index arrays.
    """

    def __init__(self, name: str, joints, kin, kp=100.0, kd=20.0, weight=1e-2):
        self.joints = np.asarray(joints, dtype=int)
        self.dim = len(self.joints)
        super().__init__(name, weight, kp, kd)
        self._qi = kin.q_index[self.joints]
        self._vi = kin.v_index[self.joints]
        self._jac = np.zeros((self.dim, kin.nv))
        self._jac[np.arange(self.dim), self._vi] = 1.0
        self.q_ref = np.zeros(self.dim)

    def set_target(self, q_ref_model: np.ndarray, qd_ref_model: np.ndarray | None = None,
                   qdd_ref_model: np.ndarray | None = None) -> None:
        """Reference for the task's joints, taken from 16-vectors in model order: positions (rad) and,
        for a moving reference, its rates (rad/s, xdot_des) and accelerations (rad/s^2, a_ff), so that
        a_des = qdd_ref + Kp (q_ref - q) + Kd (qd_ref - qdot); None is zero."""
        self.q_ref = np.asarray(q_ref_model, dtype=float)[self.joints]
        self.xdot_des[:] = 0.0 if qd_ref_model is None else np.asarray(qd_ref_model, dtype=float)[self.joints]
        self.a_ff[:] = 0.0 if qdd_ref_model is None else np.asarray(qdd_ref_model, dtype=float)[self.joints]

    def compute_error(self, kin) -> np.ndarray:
        return kin.q[self._qi] - self.q_ref

    def compute_jacobian(self, kin) -> np.ndarray:
        return self._jac

    def compute_drift(self, kin) -> np.ndarray:
        return np.zeros(self.dim)

    def setup_terms(self, jac, err, drift) -> None:
        jac[:] = self._jac

    def write_terms(self, kin, jac, err, drift) -> None:
        np.subtract(kin.q[self._qi], self.q_ref, out=err)
