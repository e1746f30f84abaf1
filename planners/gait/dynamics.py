"""BRUCE's rigid-body dynamics as casadi expressions, written from ``models.bruce_data``.

The tree is the one the URDF and MJCF are written from: a floating base and 16 revolute joints, each
about the local z axis of its joint frame, with the figures' link inertials and joint armature. The
conventions are Pinocchio's free flyer, so every quantity compares one to one with ``pinocchio``:

* base pose: position ``p`` (world) and rotation ``R`` (world from base);
* base velocity ``vb`` = (linear, angular) spatial velocity in the BASE frame; ``ab`` its time
  derivative (the spatial acceleration, base frame);
* joints in the model order (``models.JOINT_NAMES``: left leg, right leg, right arm, left arm);
* generalised forces (base wrench in the base frame, linear first; then joint torques), with gravity
  9.81 m/s^2 along -z and ``tau_j += armature_j * qdd_j`` as Pinocchio adds it.

Algorithms: the recursive Newton-Euler algorithm with spatial vectors in body frames (Featherstone's
formulation, written here with 3-vectors); the mass matrix is the Jacobian of the RNEA with respect
to the accelerations (exact: the RNEA is affine in them); frame Jacobians are the Jacobians of the
frame velocities with respect to the generalised velocity (exact: linear).

Why symbolic casadi and not a callback around Pinocchio: the gait NLP wants exact second derivatives
(IPOPT converges in tens of iterations on them, against hundreds with a quasi-Newton Hessian), and
casadi differentiates these expressions to any order at C speed with ``expand``; a callback would cross
into Python at every evaluation and give first derivatives only. The expressions come from the same
figures as the model files, and ``tests/planners/test_gait_dynamics.py`` holds them to Pinocchio.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from models import bruce_data as bd
from models.frames import ankle_rotation_at_zero, foot_point_in_ankle_frame
from models.rotations import rpy_to_matrix

GRAVITY_VECTOR = np.array([0.0, 0.0, -bd.GRAVITY])
NQ_JOINTS = bd.N_JOINTS            # 16 joints, model order
NV = 6 + NQ_JOINTS                  # generalised velocity size (free flyer + joints)
#: Points whose position and velocity the gait problem uses: the contact sphere centres (toe, heel),
#: the ankle axis and the knee axis of each leg.
GAIT_POINTS = ("toe_l", "heel_l", "toe_r", "heel_r", "ankle_l", "ankle_r", "knee_l", "knee_r")


def _rot_z(angle):
    c, s = ca.cos(angle), ca.sin(angle)
    zero, one = ca.SX(0), ca.SX(1)
    return ca.vertcat(ca.horzcat(c, -s, zero), ca.horzcat(s, c, zero), ca.horzcat(zero, zero, one))


def _rot(axis: str, angle):
    c, s = ca.cos(angle), ca.sin(angle)
    if axis == "x":
        rows = ((1, 0, 0), (0, c, -s), (0, s, c))
    elif axis == "y":
        rows = ((c, 0, s), (0, 1, 0), (-s, 0, c))
    else:
        return _rot_z(angle)
    return ca.vertcat(*[ca.horzcat(*[ca.SX(e) if isinstance(e, (int, float)) else e for e in r]) for r in rows])


def rpy_matrix(rpy):
    """R = Rz(yaw) Ry(pitch) Rx(roll) of a casadi (roll, pitch, yaw), the URDF's fixed-axis convention."""
    return _rot("z", rpy[2]) @ _rot("y", rpy[1]) @ _rot("x", rpy[0])


def rpy_body_rate(rpy, rpy_dot):
    """Base-frame angular velocity of R(rpy(t)) for the roll-pitch-yaw rates (R' = R [w]x)."""
    rx_t = _rot("x", rpy[0]).T
    ry_t = _rot("y", rpy[1]).T
    return (ca.vertcat(rpy_dot[0], 0, 0) + rx_t @ ca.vertcat(0, rpy_dot[1], 0)
            + rx_t @ ry_t @ ca.vertcat(0, 0, rpy_dot[2]))


@dataclass(frozen=True)
class PointFrame:
    """A fixed frame on a body: ``body`` index (0 = base, i + 1 = child of JOINTS[i]), its position
    ``xyz`` and orientation ``rot`` in the body frame."""

    body: int
    xyz: np.ndarray
    rot: np.ndarray


def _point_frames() -> dict[str, PointFrame]:
    """The URDF's fixed frames (toe, heel, sole, ankle per leg; the IMU) and the knee axes."""
    body_of = {j.child: i + 1 for i, j in enumerate(bd.JOINTS)}
    frames = {"imu": PointFrame(0, np.zeros(3), np.eye(3))}
    for side in "lr":
        ankle = body_of[f"ankle_pitch_link_{side}"]
        flat = ankle_rotation_at_zero(side).T
        frames[f"ankle_{side}"] = PointFrame(ankle, np.zeros(3), np.eye(3))
        for name, xyz in (("toe", bd.TOE_XYZ), ("heel", bd.HEEL_XYZ), ("sole", (0.0, 0.0, -bd.SOLE_DEPTH))):
            frames[f"{name}_{side}"] = PointFrame(ankle, foot_point_in_ankle_frame(side, xyz), flat)
        frames[f"knee_{side}"] = PointFrame(body_of[f"knee_pitch_link_{side}"], np.zeros(3), np.eye(3))
    return frames


POINT_FRAMES: dict[str, PointFrame] = _point_frames()


class RigidBodyTree:
    """BRUCE's kinematic tree as constant figures, evaluated on casadi SX expressions.

    ``held_arms``: None keeps all 16 joints; a 6-vector of arm angles (model order: right arm, left
    arm) welds the arms to the base at that pose (exact for arms at rest: their mass, COM and
    inertia join the base's) and leaves the 10 leg joints, about a third fewer operations.
    """

    def __init__(self, held_arms=None):
        link_index = {bd.BASE.name: 0}
        for i, joint in enumerate(bd.JOINTS):
            link_index[joint.child] = i + 1
        links = {link.name: link for link in bd.LINKS}
        self.parent = [link_index[j.parent] for j in bd.JOINTS]          # body index of each joint's parent
        self.origin_rot = [ca.DM(rpy_to_matrix(j.origin_rpy)) for j in bd.JOINTS]
        self.origin_xyz = [ca.DM(j.origin_xyz) for j in bd.JOINTS]
        self.armature = np.array([j.armature for j in bd.JOINTS])
        bodies = [bd.BASE] + [links[j.child] for j in bd.JOINTS]
        self.mass = [b.mass for b in bodies]
        self.com = [np.asarray(b.com, dtype=float) for b in bodies]
        self.inertia = []
        for b in bodies:
            ixx, ixy, ixz, iyy, iyz, izz = b.inertia
            self.inertia.append(np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]))
        self.total_mass = float(sum(self.mass))
        if held_arms is not None:
            self._weld_arms(np.asarray(held_arms, dtype=float))

    def _weld_arms(self, arms: np.ndarray) -> None:
        """Merge the arm bodies into the base at the arm angles ``arms`` (parallel-axis theorem)."""
        if arms.shape != (NQ_JOINTS - bd.N_LEG,):
            raise ValueError(f"held_arms needs {NQ_JOINTS - bd.N_LEG} angles, got shape {arms.shape}")
        q = np.r_[np.zeros(bd.N_LEG), arms]
        rots, pos = self.placements(ca.SX.zeros(3), ca.SX.eye(3), ca.SX(q))
        rots = [np.asarray(ca.evalf(r)) for r in rots]
        pos = [np.asarray(ca.evalf(x)).ravel() for x in pos]
        bodies = [0] + list(range(bd.N_LEG + 1, NQ_JOINTS + 1))
        mass = sum(self.mass[b] for b in bodies)
        coms = {b: pos[b] + rots[b] @ self.com[b] for b in bodies}
        com = sum(self.mass[b] * coms[b] for b in bodies) / mass
        inertia = np.zeros((3, 3))
        for b in bodies:
            rot = rots[b]
            d = coms[b] - com
            inertia += rot @ self.inertia[b] @ rot.T + self.mass[b] * (d @ d * np.eye(3) - np.outer(d, d))
        keep = bd.N_LEG
        self.parent = self.parent[:keep]
        self.origin_rot, self.origin_xyz = self.origin_rot[:keep], self.origin_xyz[:keep]
        self.armature = self.armature[:keep]
        self.mass = [mass] + self.mass[1:keep + 1]
        self.com = [com] + self.com[1:keep + 1]
        self.inertia = [inertia] + self.inertia[1:keep + 1]

    # -- kinematics ----------------------------------------------------------------------------
    def placements(self, p, R, q):
        """World (rotation, position) of every body: lists of casadi 3x3 and 3x1."""
        rots, pos = [R], [p]
        for i, par in enumerate(self.parent):
            rots.append(rots[par] @ (self.origin_rot[i] @ _rot_z(q[i])))
            pos.append(pos[par] + rots[par] @ self.origin_xyz[i])
        return rots, pos

    def velocities(self, q, vb, qd):
        """Body-frame (linear, angular) velocity of every body (lists of 3x1)."""
        lin, ang = [vb[0:3]], [vb[3:6]]
        z = ca.DM([0.0, 0.0, 1.0])
        for i, par in enumerate(self.parent):
            rt = (self.origin_rot[i] @ _rot_z(q[i])).T
            ang.append(rt @ ang[par] + z * qd[i])
            lin.append(rt @ (lin[par] + ca.cross(ang[par], self.origin_xyz[i])))
        return lin, ang

    def point(self, name: str, p, R, q):
        """World position and orientation of a point frame."""
        frame = POINT_FRAMES[name]
        rots, pos = self.placements(p, R, q)
        return pos[frame.body] + rots[frame.body] @ ca.DM(frame.xyz), rots[frame.body] @ ca.DM(frame.rot)

    def com_position(self, p, R, q):
        rots, pos = self.placements(p, R, q)
        total = 0
        for m, c, rot, x in zip(self.mass, self.com, rots, pos):
            total = total + m * (x + rot @ ca.DM(c))
        return total / self.total_mass

    # -- dynamics ------------------------------------------------------------------------------
    def rnea(self, p, R, q, vb, qd, ab, qdd, point_forces=None, gravity: bool = True):
        """Generalised forces (6 + 16): M(q) a + h(q, v) - sum_k J_k^T F_k.

        ``point_forces``: {frame name: world-frame force (3x1)} applied at those frames' origins
        (J_k their LOCAL_WORLD_ALIGNED linear Jacobians, as Pinocchio defines them).
        """
        rots, _ = self.placements(p, R, q)
        z = ca.DM([0.0, 0.0, 1.0])
        g_body = R.T @ ca.DM(-GRAVITY_VECTOR) if gravity else ca.DM.zeros(3)
        lin, ang = [vb[0:3]], [vb[3:6]]
        acc_lin, acc_ang = [ab[0:3] + g_body], [ab[3:6]]
        for i, par in enumerate(self.parent):
            rt = (self.origin_rot[i] @ _rot_z(q[i])).T
            r = self.origin_xyz[i]
            w = rt @ ang[par] + z * qd[i]
            v = rt @ (lin[par] + ca.cross(ang[par], r))
            ang.append(w)
            lin.append(v)
            acc_lin.append(rt @ (acc_lin[par] + ca.cross(acc_ang[par], r)) + ca.cross(v, z) * qd[i])
            acc_ang.append(rt @ acc_ang[par] + z * qdd[i] + ca.cross(w, z) * qd[i])
        f_lin, f_ang = [], []
        for b in range(len(self.mass)):
            m, c, inertia = self.mass[b], ca.DM(self.com[b]), ca.DM(self.inertia[b])
            v, w, a, alpha = lin[b], ang[b], acc_lin[b], acc_ang[b]
            h_lin = m * (v + ca.cross(w, c))
            h_ang = inertia @ w + ca.cross(c, h_lin)
            ia_lin = m * (a + ca.cross(alpha, c))
            ia_ang = inertia @ alpha + ca.cross(c, ia_lin)
            f_lin.append(ia_lin + ca.cross(w, h_lin))
            f_ang.append(ia_ang + ca.cross(w, h_ang) + ca.cross(v, h_lin))
        for name, force in (point_forces or {}).items():
            frame = POINT_FRAMES[name]
            f_body = rots[frame.body].T @ force
            f_lin[frame.body] = f_lin[frame.body] - f_body
            f_ang[frame.body] = f_ang[frame.body] - ca.cross(ca.DM(frame.xyz), f_body)
        tau = [None] * len(self.parent)
        for i in reversed(range(len(self.parent))):
            b, par = i + 1, self.parent[i]
            rot = self.origin_rot[i] @ _rot_z(q[i])
            tau[i] = f_ang[b][2] + self.armature[i] * qdd[i]
            fl = rot @ f_lin[b]
            f_lin[par] = f_lin[par] + fl
            f_ang[par] = f_ang[par] + rot @ f_ang[b] + ca.cross(self.origin_xyz[i], fl)
        return ca.vertcat(f_lin[0], f_ang[0], *tau)


class PinocchioConventionFunctions:
    """casadi Functions of the full 16-joint model in Pinocchio's conventions (joints in model order),
    the ones the tests compare with Pinocchio: ``rnea(p, R, q, v, a)``, ``mass(p, R, q)``,
    ``placement[name](p, R, q) -> (R_frame, p_frame)``, ``jacobian[name](p, R, q) -> 6 x 22``
    (LOCAL_WORLD_ALIGNED, linear rows first) and ``com(p, R, q)``."""

    def __init__(self, tree: RigidBodyTree | None = None, frames=tuple(POINT_FRAMES)):
        self.tree = tree or RigidBodyTree()
        p, q = ca.SX.sym("p", 3), ca.SX.sym("q", NQ_JOINTS)
        R = ca.SX.sym("R", 3, 3)
        v, a = ca.SX.sym("v", NV), ca.SX.sym("a", NV)
        tau = self.tree.rnea(p, R, q, v[:6], v[6:], a[:6], a[6:])
        self.rnea = ca.Function("rnea", [p, R, q, v, a], [tau])
        self.mass = ca.Function("mass", [p, R, q], [ca.jacobian(tau, a)])
        self.com = ca.Function("com", [p, R, q], [self.tree.com_position(p, R, q)])
        rots, _ = self.tree.placements(p, R, q)
        lin, ang = self.tree.velocities(q, v[:6], v[6:])
        self.placement, self.jacobian = {}, {}
        for name in frames:
            pos, rot = self.tree.point(name, p, R, q)
            fr = POINT_FRAMES[name]
            v_world = rots[fr.body] @ (lin[fr.body] + ca.cross(ang[fr.body], ca.DM(fr.xyz)))
            w_world = rots[fr.body] @ ang[fr.body]
            self.placement[name] = ca.Function(f"placement_{name}", [p, R, q], [rot, pos])
            self.jacobian[name] = ca.Function(f"jacobian_{name}", [p, R, q],
                                              [ca.jacobian(ca.vertcat(v_world, w_world), v)])


@dataclass(frozen=True)
class JointFriction:
    """The plant's joint friction that the actuators must overcome (MuJoCo's damping and friction loss
    on every leg joint): tau_act = tau_rigid + damping qdot + frictionloss tanh(qdot / smoothing)."""

    damping: float = bd.LEG_DAMPING
    frictionloss: float = bd.LEG_FRICTIONLOSS
    smoothing: float = 0.05  # rad/s: the width of the smoothed sign

    def torque(self, qdot):
        tanh = ca.tanh if isinstance(qdot, (ca.SX, ca.MX, ca.DM)) else np.tanh
        return self.damping * qdot + self.frictionloss * tanh(qdot / self.smoothing)


class GaitDynamics:
    """The model in gait coordinates: x = (base position, base roll-pitch-yaw, 10 leg joints), arms
    held at their nominal pose (their mass and inertia included, their rates zero).

    casadi Functions (one column per node):

    * ``points(x) -> (24,)``: world positions of :data:`GAIT_POINTS` (3 rows each), and ``com(x)``;
    * ``point_velocities(x, xd) -> (24,)`` and ``com_velocity(x, xd)``;
    * ``inverse_dynamics(x, xd, xdd, forces) -> (base residual (6), leg torques (10))`` where
      ``forces`` (12) are the world-frame forces at toe_l, heel_l, toe_r, heel_r; the base residual is
      the free-flyer rows of M a + h - J^T f (zero for a feasible motion) and the leg torques include
      the joint friction ``friction`` (None: rigid body only).
    """

    CONTACTS = bd.CONTACT_POINTS

    def __init__(self, friction: JointFriction | None = JointFriction(), tree: RigidBodyTree | None = None):
        arms = np.asarray(bd.ARM_NOMINAL_R + bd.ARM_NOMINAL_L, dtype=float)
        self.tree = tree or RigidBodyTree(held_arms=arms)
        self.friction = friction
        x, xd, xdd = ca.SX.sym("x", 16), ca.SX.sym("xd", 16), ca.SX.sym("xdd", 16)
        forces = ca.SX.sym("f", 12)
        p, rpy, legs = x[0:3], x[3:6], x[6:16]
        R = rpy_matrix(rpy)
        q = legs
        w = rpy_body_rate(rpy, xd[3:6])
        v_lin = R.T @ xd[0:3]
        vb = ca.vertcat(v_lin, w)
        # d/dt of the base-frame velocity: R^T pdd - w x (R^T pd); E(rpy) rpydd + (dE/dt) rpyd
        ab = ca.vertcat(R.T @ xdd[0:3] - ca.cross(w, v_lin),
                        rpy_body_rate(rpy, xdd[3:6]) + ca.jtimes(w, rpy, xd[3:6]))
        point_forces = {name: forces[3 * i:3 * i + 3] for i, name in enumerate(self.CONTACTS)}
        gen = self.tree.rnea(p, R, q, vb, xd[6:16], ab, xdd[6:16], point_forces=point_forces)
        tau = gen[6:16]
        if friction is not None:
            tau = tau + friction.torque(xd[6:16])
        pts = ca.vertcat(*[self.tree.point(name, p, R, q)[0] for name in GAIT_POINTS])
        com = self.tree.com_position(p, R, q)
        cse = {"cse": True}
        self.points = ca.Function("points", [x], [pts], cse)
        self.com = ca.Function("com", [x], [com], cse)
        self.point_velocities = ca.Function("point_velocities", [x, xd], [ca.jtimes(pts, x, xd)], cse)
        self.com_velocity = ca.Function("com_velocity", [x, xd], [ca.jtimes(com, x, xd)], cse)
        self.points_jacobian = ca.Function("points_jacobian", [x], [ca.jacobian(pts, x)], cse)
        self.inverse_dynamics = ca.Function("inverse_dynamics", [x, xd, xdd, forces], [gen[0:6], tau], cse)
        self.mass = self.tree.total_mass

    @staticmethod
    def point_index(name: str) -> slice:
        i = GAIT_POINTS.index(name)
        return slice(3 * i, 3 * i + 3)
