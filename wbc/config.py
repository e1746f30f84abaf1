"""Typed, validated settings of the whole-body QP: task weights and gains, contact limits, solver.

Defaults are the reference design's (weights and gains of the vendor's TSID-style controller); the
few figures the reference does not give (CoM gains, swing-foot orientation gains, posture and arm
hold) are this project's choices and are marked as such. Units: gains in 1/s^2 (Kp) and 1/s (Kd),
forces in N, friction coefficient dimensionless.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from planners.qp import SOLVERS, check_solver_name
from wbc.limits import PYRAMID_SHAPES

__all__ = ["JointFeedbackConfig", "SOLVERS", "WBCConfig", "standing_wbc_config"]


def _check_range(owner: str, name: str, value, lo: float, hi: float) -> None:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if not np.all(np.isfinite(arr)) or np.any(arr < lo) or np.any(arr > hi):
        raise ValueError(f"{owner}.{name}={value} is outside [{lo}, {hi}]")


def _check_len(owner: str, name: str, value, n: int) -> None:
    if len(value) != n:
        raise ValueError(f"{owner}.{name} needs {n} values, got {len(value)}")


@dataclass
class WBCConfig:
    """Whole-body QP settings.

    Tasks (residual ||J vdot + Jdot v - a_des||^2 weighted per row):
      angular momentum: kdot_d = -diag(k_damping) k, weight w_angular_momentum.
      linear momentum: m [Kp (c_d - c) + Kd (cdot_d - cdot) + cddot_ff], weight (wl, wl, w_com_z) with
        wl = w_com_xy_double in double stance, w_com_xy_single in single stance.
      base orientation: Kp, Kd per body axis (roll, pitch, yaw), weight w_base_orientation.
      stance points: zero acceleration, weight w_stance.
      swing ankle: Kp, Kd on the ankle position, weight w_swing_ankle.
      swing foot pitch and yaw: Kp, Kd, weight w_swing_foot_orientation.
      posture (legs) and arm hold: joint PD accelerations, weights w_posture and w_arm_hold.
    Regularization: reg_vdot on every acceleration, reg_force on every force component.
    Contacts: friction pyramid |fx| + |fy| <= mu fz (friction_pyramid 'inscribed', inside the cone of
    coefficient mu) or |fx|, |fy| <= mu fz ('square'), stance normal force in [fz_min, fz_max] N.
    Solver: a planners.qp back end (one of SOLVERS, or 'qpsolvers:<name>' for cross-checks);
    solver_eps the tolerance of the iterative back ends; solver_max_iter their iteration limit
    (None: the back end's default).
    """

    # centroidal angular momentum
    k_damping: tuple = (10.0, 10.0, 1.0)
    w_angular_momentum: float = 1.0
    # linear momentum / CoM (gains: project choice, the reference gives none)
    com_kp: tuple = (50.0, 50.0, 100.0)
    com_kd: tuple = (14.0, 14.0, 20.0)
    w_com_xy_double: float = 50.0
    w_com_xy_single: float = 1.0
    w_com_z: float = 100.0
    # base orientation
    base_kp: tuple = (1000.0, 1000.0, 200.0)
    base_kd: tuple = (50.0, 50.0, 20.0)
    w_base_orientation: float = 10.0
    # contacts
    w_stance: float = 1e3
    # swing foot
    swing_kp: float = 1000.0
    swing_kd: float = 100.0
    w_swing_ankle: float = 50.0
    swing_rot_kp: float = 300.0   # project choice
    swing_rot_kd: float = 35.0    # project choice
    w_swing_foot_orientation: float = 1.0
    # posture regularization of the legs and the arm hold (project choice)
    posture_kp: float = 100.0
    posture_kd: float = 20.0
    w_posture: float = 1e-2
    arm_kp: float = 100.0
    arm_kd: float = 20.0
    w_arm_hold: float = 1e-1
    # regularization
    reg_vdot: float = 1e-4
    reg_force: float = 1e-3
    # contact limits
    mu: float = 0.5
    friction_pyramid: str = "inscribed"
    fz_min: float = 1.0
    fz_max: float = 100.0
    # torque envelope: motor peak (N m); None keeps models.actuation's figure
    motor_peak: float | None = None
    # solver: DAQP (exact active set, plain C) is the default because it is bit-for-bit reproducible;
    # dense ProxQP's results move at 1e-14 from one run to the next in the same process (Eigen's
    # alignment-dependent vector paths), which a walking loop amplifies into different footsteps
    solver: str = "daqp"
    solver_eps: float = 1e-6
    solver_max_iter: int | None = None
    timing_window: int = 200_000

    def __post_init__(self):
        o = "WBCConfig"
        for name in ("k_damping", "com_kp", "com_kd", "base_kp", "base_kd"):
            _check_len(o, name, getattr(self, name), 3)
            _check_range(o, name, getattr(self, name), 0.0, 1e5)
        for name in ("swing_kp", "swing_kd", "swing_rot_kp", "swing_rot_kd", "posture_kp", "posture_kd",
                     "arm_kp", "arm_kd"):
            _check_range(o, name, getattr(self, name), 0.0, 1e5)
        for name in ("w_angular_momentum", "w_com_xy_double", "w_com_xy_single", "w_com_z",
                     "w_base_orientation", "w_stance", "w_swing_ankle", "w_swing_foot_orientation",
                     "w_posture", "w_arm_hold"):
            _check_range(o, name, getattr(self, name), 0.0, 1e6)
        _check_range(o, "reg_vdot", self.reg_vdot, 1e-9, 1.0)
        _check_range(o, "reg_force", self.reg_force, 1e-9, 1.0)
        _check_range(o, "mu", self.mu, 0.01, 5.0)
        if self.friction_pyramid not in PYRAMID_SHAPES:
            raise ValueError(f"{o}.friction_pyramid must be one of {PYRAMID_SHAPES}, got {self.friction_pyramid!r}")
        _check_range(o, "fz_min", self.fz_min, 0.0, 1e3)
        _check_range(o, "fz_max", self.fz_max, 0.0, 1e4)
        if self.fz_min > self.fz_max:
            raise ValueError(f"{o}.fz_min={self.fz_min} must not exceed fz_max={self.fz_max}")
        if self.motor_peak is not None:
            _check_range(o, "motor_peak", self.motor_peak, 0.0, 1e3)
        check_solver_name(self.solver, f"{o}.solver")
        _check_range(o, "solver_eps", self.solver_eps, 1e-12, 1e-1)
        if self.solver_max_iter is not None:
            _check_range(o, "solver_max_iter", self.solver_max_iter, 1, 1e6)
        _check_range(o, "timing_window", self.timing_window, 1, 1e8)

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


@dataclass
class JointFeedbackConfig:
    """Optional joint PD added to the QP torques, around a desired posture integrated from the QP's
    accelerations: qdot_des <- qdot_des + vdot dt, q_des <- q_des + qdot_des dt, each pulled back to
    the measurement by ``leak`` per tick so that it cannot drift away (0 = pure integration,
    1 = measured state every tick). kp in N m/rad, kd in N m s/rad; zero gains turn it off."""

    kp: float = 0.0
    kd: float = 0.0
    leak: float = 0.05
    dt: float = 0.001

    def __post_init__(self):
        o = "JointFeedbackConfig"
        _check_range(o, "kp", self.kp, 0.0, 100.0)
        _check_range(o, "kd", self.kd, 0.0, 10.0)
        _check_range(o, "leak", self.leak, 0.0, 1.0)
        _check_range(o, "dt", self.dt, 1e-5, 0.1)


def standing_wbc_config(**overrides) -> WBCConfig:
    """The QP profile of standing push recovery (project choice, tuned in the MuJoCo bench).

    A forward push on the pelvis acts above the CoM, so it both moves the DCM (about 4 cm per N s,
    the whole forward margin of the foot) and pitches the body. With the reference's stiff base
    orientation and angular momentum damping the QP spends the CoP budget on cancelling that pitch
    and the DCM leaves the support. This profile lets the body pitch (hip strategy): base
    orientation Kp 300 / Kd 35 at weight 0.3, angular momentum damping at weight 0.05, a stiffer CoM
    (Kp 100, Kd 20) and heels allowed to unload completely (fz_min 0).
    """
    values = dict(w_angular_momentum=0.05, w_base_orientation=0.3, base_kp=(300.0, 300.0, 200.0),
                  base_kd=(35.0, 35.0, 20.0), com_kp=(100.0, 100.0, 100.0), com_kd=(20.0, 20.0, 20.0),
                  fz_min=0.0)
    values.update(overrides)
    return WBCConfig(**values)
