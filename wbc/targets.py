"""What the planner asks of the whole-body QP each tick, and what the QP answers."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from models import bruce_data as bd
from models.rotations import quat_wxyz_to_matrix


@dataclass
class SwingTarget:
    """Desired swing ankle motion (world, m, m/s, m/s^2) and foot yaw (rad, rad/s)."""

    pos: np.ndarray
    vel: np.ndarray = field(default_factory=lambda: np.zeros(3))
    acc: np.ndarray = field(default_factory=lambda: np.zeros(3))
    yaw: float = 0.0
    yaw_rate: float = 0.0


@dataclass
class WBCTargets:
    """One tick's references.

    contact: (4,) bools in models.CONTACT_POINTS order (toe_l, heel_l, toe_r, heel_r); a True point
      is in stance (zero acceleration, fz in [fz_min, fz_max]), a False one has zero force.
    com, com_vel, com_acc: desired CoM (world, m, m/s, m/s^2).
    base_rot: desired base orientation, a 3x3 world-from-base matrix or a (w, x, y, z) quaternion.
    base_ang_vel: desired base angular velocity (body axes, rad/s).
    swing: per side 'l'/'r' a SwingTarget; a side whose two points are both out of contact needs one.
    posture: (16,) joint reference in model order (rad); legs feed the posture task, arms the hold.
    posture_vel, posture_acc: optional (16,) rate and acceleration of a moving leg reference (a tracked
      gait), the posture task's xdot_des and feed-forward (rad/s, rad/s^2); None holds the posture.
    posture_weight: optional (10,) per-joint weights of the leg posture task this tick, replacing the
      config's w_posture (e.g. a swing leg tracked closely, a stance leg only regularised).
    com_xy_damped_only: single stance mode: CoM xy is damped (Kp = 0) and weighted lightly.
    fz_min, fz_max: optional (4,) per-point normal force bounds replacing the config's for stance
      points (a planner unloading a point sets fz_min to 0).
    """

    contact: np.ndarray
    com: np.ndarray
    posture: np.ndarray
    com_vel: np.ndarray = field(default_factory=lambda: np.zeros(3))
    com_acc: np.ndarray = field(default_factory=lambda: np.zeros(3))
    base_rot: np.ndarray = field(default_factory=lambda: np.eye(3))
    base_ang_vel: np.ndarray = field(default_factory=lambda: np.zeros(3))
    swing: dict = field(default_factory=dict)
    com_xy_damped_only: bool = False
    fz_min: np.ndarray | None = None
    fz_max: np.ndarray | None = None
    posture_vel: np.ndarray | None = None
    posture_acc: np.ndarray | None = None
    posture_weight: np.ndarray | None = None

    def base_rotation(self) -> np.ndarray:
        r = np.asarray(self.base_rot, dtype=float)
        if r.shape == (4,):
            return quat_wxyz_to_matrix(r)
        if r.shape != (3, 3):
            raise ValueError(f"WBCTargets.base_rot must be 3x3 or a (w, x, y, z) quaternion, got {r.shape}")
        return r

    def check_shapes(self) -> None:
        """Raise ValueError naming a field of the wrong shape (values are not judged here: a
        non-finite value is a failed tick, handled by the controller's fallback)."""
        for name, shape in (("contact", (4,)), ("com", (3,)), ("com_vel", (3,)), ("com_acc", (3,)),
                            ("base_ang_vel", (3,)), ("posture", (bd.N_JOINTS,))):
            value = getattr(self, name)
            got = value.shape if isinstance(value, np.ndarray) else np.shape(value)
            if got != shape:
                raise ValueError(f"WBCTargets.{name}: expected shape {shape}, got {got}")
        for name, shape in (("fz_min", (4,)), ("fz_max", (4,)), ("posture_vel", (bd.N_JOINTS,)),
                            ("posture_acc", (bd.N_JOINTS,)), ("posture_weight", (bd.N_LEG,))):
            v = getattr(self, name)
            if v is not None and np.shape(v) != shape:
                raise ValueError(f"WBCTargets.{name}: expected shape {shape}, got {np.shape(v)}")
        contact = np.asarray(self.contact, dtype=bool).tolist()
        for side, pts in (("l", contact[0:2]), ("r", contact[2:4])):
            if not any(pts) and side not in self.swing:
                raise ValueError(f"WBCTargets.swing: foot {side!r} has no contact point and no SwingTarget")
        for side in self.swing:
            if side not in ("l", "r"):
                raise ValueError(f"WBCTargets.swing: unknown side {side!r} (use 'l' or 'r')")


@dataclass
class WBCSolution:
    """The QP's answer: accelerations, contact forces and joint torques.

    vdot: (nv,) generalized accelerations (Pinocchio order and conventions, m/s^2 and rad/s^2).
    qddot: (16,) the joint accelerations of vdot in model order (rad/s^2).
    forces: (4, 3) contact forces on the robot (world axes, N), rows in CONTACT_POINTS order.
    tau_legs: (10,) leg torques in model order (N m); tau: (16,) model order, arms zero.
    ok: False when this tick's solve failed and the values are the previous tick's.
    """

    vdot: np.ndarray
    qddot: np.ndarray
    forces: np.ndarray
    tau_legs: np.ndarray
    tau: np.ndarray
    ok: bool
