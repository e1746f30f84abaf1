"""Whole-body QP tasks: each one states a task quantity x(q), its Jacobian and drift, and a desired
task acceleration; the QP minimizes  sum_tasks || J vdot + Jdot v - a_des ||^2_W.

Every task follows one pattern (after the task objects of the mink IK library):

    compute_error(kin)     e = x (-) x_d            task tangent (m, rad, or N s for momentum)
    compute_jacobian(kin)  J with  d x / dt = J v   (k x nv)
    compute_drift(kin)     Jdot v                   (k,)
    desired_acceleration   a_des = a_ff - Kp e - Kd (J v - xdot_d)

so a PD law acts on the task error with feed-forward a_ff. Weights are per task row (k,).
``kin`` is a :class:`wbc.kinematics.WBCKinematics` updated at the current (q, v).

The per-row arrays (weight, kp, kd, xdot_des, a_ff) are written in place by the setters, so that a
controller can :meth:`Task.bind` them to its rows of one stacked objective and evaluate every task's
a_des in a few array operations (see :meth:`Task.write_terms`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np
import pinocchio as pin

from wbc.kinematics import ANKLE_FRAMES, SOLE_FRAMES


def _vec(value, dim: int, label: str) -> np.ndarray:
    """A scalar or a dim-vector as a float array of dim entries; ValueError naming ``label``."""
    arr = np.asarray(value, dtype=float)
    if arr.size not in (1, dim):
        raise ValueError(f"task {label}: expected a scalar or {dim} values, got {arr.size}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"task {label}: values must be finite and non-negative, got {arr}")
    return np.broadcast_to(arr.ravel() if arr.size == dim else arr.reshape(()), (dim,)).copy()


def _log3(rot: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix (rad)."""
    return pin.log3(rot)


def rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class Task(ABC):
    """A weighted acceleration-level task of dimension ``dim``."""

    dim: int = 0

    def __init__(self, name: str, weight, kp=0.0, kd=0.0):
        self.name = name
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

    def write_terms(self, kin, jac: np.ndarray, err: np.ndarray, drift: np.ndarray) -> None:
        """Write J, e and Jdot v into this task's rows of a stacked objective.

        Rows the task knows to be zero (a zero error or drift) are left as they are, so the caller
        keeps them zero. With them  a_des = a_ff - Kp e - Kd (J v - xdot_d)  row by row.
        """
        jac[:] = self.compute_jacobian(kin)
        err[:] = self.compute_error(kin)
        drift[:] = self.compute_drift(kin)

    def desired_acceleration(self, kin, jacobian: np.ndarray | None = None) -> np.ndarray:
        """a_des = a_ff - Kp e - Kd (J v - xdot_d)."""
        jac = self.compute_jacobian(kin) if jacobian is None else jacobian
        rate = jac @ kin.v - self.xdot_des
        return self.a_ff - self.kp * self.compute_error(kin) - self.kd * rate

    def residual_terms(self, kin) -> tuple[np.ndarray, np.ndarray]:
        """(J, r) with the task residual J vdot - r, r = a_des - Jdot v."""
        jac = self.compute_jacobian(kin)
        return jac, self.desired_acceleration(kin, jac) - self.compute_drift(kin)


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
        m = kin.mass
        self.com_des = np.asarray(com, dtype=float)
        self.xdot_des[:] = m * (np.zeros(3) if com_vel is None else np.asarray(com_vel, dtype=float))
        self.a_ff[:] = m * (np.zeros(3) if com_acc is None else np.asarray(com_acc, dtype=float))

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


class BaseOrientationTask(Task):
    """Base orientation R (world from base) toward R_d, gains per BODY axis (roll, pitch, yaw).

    Error e = log3(R_d^T R) (body axes, rad); J = [0 I 0] on the body angular velocity, whose
    derivative is the body angular acceleration vdot[3:6]: the drift is zero.
    """

    dim = 3

    def __init__(self, kp=(1000.0, 1000.0, 200.0), kd=(50.0, 50.0, 20.0), weight=10.0, nv: int = 22):
        super().__init__("base_orientation", weight, kp, kd)
        self.rot_des = np.eye(3)
        self._jac = np.zeros((3, nv))
        self._jac[:, 3:6] = np.eye(3)

    def set_target(self, rot_des, ang_vel_body=None) -> None:
        self.rot_des = np.asarray(rot_des, dtype=float)
        self.xdot_des[:] = 0.0 if ang_vel_body is None else np.asarray(ang_vel_body, dtype=float)

    def compute_error(self, kin) -> np.ndarray:
        return _log3(self.rot_des.T @ kin.base_rotation())

    def compute_jacobian(self, kin) -> np.ndarray:
        return self._jac

    def compute_drift(self, kin) -> np.ndarray:
        return np.zeros(3)

    def write_terms(self, kin, jac, err, drift) -> None:
        jac[:] = self._jac
        err[:] = self.compute_error(kin)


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
        self.mask = np.asarray(mask, dtype=bool)
        self.weight.reshape(4, 3)[:] = np.where(self.mask, self.nominal_weight, 0.0)[:, None]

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
    """Position of one swing ankle (frame 'ankle_l' or 'ankle_r', world, m) with PD + feed-forward."""

    dim = 3

    def __init__(self, side: str, kp=1000.0, kd=100.0, weight=50.0):
        if side not in ANKLE_FRAMES:
            raise ValueError(f"side must be 'l' or 'r', got {side!r}")
        super().__init__(f"swing_ankle_{side}", weight, kp, kd)
        self.frame = ANKLE_FRAMES[side]
        self.pos_des = np.zeros(3)

    def set_target(self, pos, vel=None, acc=None) -> None:
        self.pos_des = np.asarray(pos, dtype=float)
        self.xdot_des[:] = 0.0 if vel is None else np.asarray(vel, dtype=float)
        self.a_ff[:] = 0.0 if acc is None else np.asarray(acc, dtype=float)

    def compute_error(self, kin) -> np.ndarray:
        return kin.frame_placement(self.frame).translation - self.pos_des

    def compute_jacobian(self, kin) -> np.ndarray:
        return kin.frame_jacobian(self.frame)[:3]

    def compute_drift(self, kin) -> np.ndarray:
        return kin.frame_linear_drift(self.frame)


class SwingFootOrientationTask(Task):
    """Pitch and yaw of a swing foot (frame 'sole_l/r': x forward, z up); the foot cannot roll.

    Desired orientation R_d = Rz(yaw_d) (a level foot). Error: rows (y, z) of log3(R_d^T R), i.e.
    the rotation expressed in the foot's own axes; J: rows (y, z) of the LOCAL angular Jacobian;
    drift: the LOCAL angular acceleration at vdot = 0.
    """

    dim = 2

    def __init__(self, side: str, kp=300.0, kd=35.0, weight=1.0):
        if side not in SOLE_FRAMES:
            raise ValueError(f"side must be 'l' or 'r', got {side!r}")
        super().__init__(f"swing_foot_orientation_{side}", weight, kp, kd)
        self.frame = SOLE_FRAMES[side]
        self.rot_des = np.eye(3)

    def set_target(self, yaw: float, yaw_rate: float = 0.0) -> None:
        self.rot_des = rot_z(float(yaw))
        self.xdot_des[0] = 0.0
        self.xdot_des[1] = float(yaw_rate)

    def compute_error(self, kin) -> np.ndarray:
        return _log3(self.rot_des.T @ kin.frame_placement(self.frame).rotation)[1:]

    def compute_jacobian(self, kin) -> np.ndarray:
        return kin.frame_jacobian(self.frame, local=True)[4:6]

    def compute_drift(self, kin) -> np.ndarray:
        return kin.frame_angular_drift(self.frame, local=True)[1:]


class JointPostureTask(Task):
    """Joint accelerations toward a reference posture: a_des = Kp (q_ref - q) - Kd qdot.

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

    def set_target(self, q_ref_model: np.ndarray) -> None:
        """Reference for the task's joints, taken from a 16-vector in model order (rad)."""
        self.q_ref = np.asarray(q_ref_model, dtype=float)[self.joints]

    def compute_error(self, kin) -> np.ndarray:
        return kin.q[self._qi] - self.q_ref

    def compute_jacobian(self, kin) -> np.ndarray:
        return self._jac

    def compute_drift(self, kin) -> np.ndarray:
        return np.zeros(self.dim)

    def write_terms(self, kin, jac, err, drift) -> None:
        jac[:] = self._jac
        np.subtract(kin.q[self._qi], self.q_ref, out=err)
