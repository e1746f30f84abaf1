"""Check a gait against Pinocchio (independently of the casadi model it was optimised on).

At every node of the step, the stored coordinates, rates and accelerations are turned into Pinocchio's
free-flyer (q, v, a) and the inverse dynamics is evaluated with the stored contact forces: the base
rows must vanish (the motion is dynamically feasible) and the joint rows plus the joint friction must
equal the stored torques. The contact points must sit on their footholds, the forces inside the
friction pyramid, the torques inside the motor envelope, and the step must repeat as its mirror image.
The mirrored right-stance step is checked the same way: its base residual measures BRUCE's own
left/right asymmetry (the figures' legs differ by a few grams), which symmetry by construction ignores.
"""

from __future__ import annotations

import numpy as np

from models import bruce_data as bd
from models.actuation import torque_envelope
from models.rotations import rpy_to_matrix
from planners.gait.dynamics import JointFriction
from planners.gait.library import Gait
from planners.gait.mirror import coordinate_matrix, mirror_legs, mirror_points

SPHERE = bd.CONTACT_SPHERE_RADIUS


def body_rate(rpy, rpy_dot) -> np.ndarray:
    """Base-frame angular velocity for roll-pitch-yaw rates (R = Rz Ry Rx, R' = R [w]x)."""
    r, p, _ = rpy
    rx_t = rpy_to_matrix((r, 0.0, 0.0)).T
    ry_t = rpy_to_matrix((0.0, p, 0.0)).T
    return (np.array([rpy_dot[0], 0.0, 0.0]) + rx_t @ np.array([0.0, rpy_dot[1], 0.0])
            + rx_t @ ry_t @ np.array([0.0, 0.0, rpy_dot[2]]))


def free_flyer_state(robot, x, xd, xdd, arms=None):
    """Pinocchio (q, v, a) of gait coordinates and their rates (arms held: zero rates)."""
    arms = np.asarray(bd.ARM_NOMINAL_R + bd.ARM_NOMINAL_L) if arms is None else arms
    rot = rpy_to_matrix(x[3:6])
    w = body_rate(x[3:6], xd[3:6])
    v_lin = rot.T @ xd[0:3]
    eps = 1e-6  # d/dt of E(rpy) rpyd by a central difference along the motion (error ~1e-12)
    w_dot = body_rate(x[3:6], xdd[3:6]) + (body_rate(x[3:6] + eps * xd[3:6], xd[3:6])
                                            - body_rate(x[3:6] - eps * xd[3:6], xd[3:6])) / (2 * eps)
    a_lin = rot.T @ xdd[0:3] - np.cross(w, v_lin)
    joints = np.r_[x[6:16], arms]
    q, v = robot.configuration(x[0:3], _quat_wxyz(rot), joints, base_lin_vel_world=xd[0:3], base_ang_vel_body=w,
                               qdot_joints=np.r_[xd[6:16], np.zeros(6)])
    a = np.zeros(robot.nv)
    a[0:3], a[3:6] = a_lin, w_dot
    a[robot.v_index] = np.r_[xdd[6:16], np.zeros(6)]
    return q, v, a


def _quat_wxyz(rot):
    from models.rotations import matrix_to_quat_wxyz

    return matrix_to_quat_wxyz(rot)


def verify(gait: Gait, friction: JointFriction | None = None, mu: float | None = None) -> dict:
    """Residuals of a gait (max over the nodes): dynamics (N, N m), torques (N m), footholds (m),
    periodicity (m, rad), friction-pyramid and unilateral violations (N), motor envelope excess (N m),
    and the mirrored step's base residual (N, N m). ``friction``: the joint friction the gait's torques
    include (default: the one its provenance names, else the plant's)."""
    import pinocchio as pin

    from models.pinocchio_robot import PinocchioRobot

    prov = gait.provenance or {}
    settings = prov.get("settings", {})
    if friction is None:
        fr = (prov.get("model") or {}).get("joint_friction", "default")
        friction = JointFriction() if fr == "default" else (JointFriction(**fr) if fr else None)
    mu = settings.get("friction_coefficient", 0.5) if mu is None else mu
    robot = PinocchioRobot()
    model, data = robot.model, robot.data
    frames = [robot.frame_id(name) for name in bd.CONTACT_POINTS]
    nd = gait.nodes
    n = gait.n_single + gait.n_double
    leg_v = robot.v_index[:10]

    def residuals(x, xd, xdd, forces, tau):
        q, v, a = free_flyer_state(robot, x, xd, xdd)
        gen = pin.rnea(model, data, q, v, a).copy()
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for fid, f in zip(frames, forces):
            jac = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
            gen -= jac.T @ f
        tau_model = gen[leg_v] + (friction.torque(xd[6:16]) if friction is not None else 0.0)
        pts = np.array([data.oMf[fid].translation for fid in frames])
        return np.abs(gen[:6]).max(), np.abs(tau_model - tau).max(), pts

    dyn_res, tau_res, foothold = 0.0, 0.0, 0.0
    half, length = gait.step_width / 2, gait.step_length
    targets = np.array([[bd.TOE_XYZ[0], half, SPHERE], [bd.HEEL_XYZ[0], half, SPHERE],
                        [length + bd.TOE_XYZ[0], -half, SPHERE], [length + bd.HEEL_XYZ[0], -half, SPHERE]])
    mirror_res = 0.0
    m = coordinate_matrix()
    for k in range(n):
        d, t, pts = residuals(nd["x"][k], nd["xd"][k], nd["xdd"][k], nd["forces"][k], nd["tau"][k])
        dyn_res, tau_res = max(dyn_res, d), max(tau_res, t)
        on = nd["contact"][k]
        if on.any():
            foothold = max(foothold, float(np.abs(pts[on] - targets[on]).max()))
        # the same node of the mirrored (right-stance) step
        xm = nd["x"][k] @ m.T
        xm[0] += length
        d_m, _, _ = residuals(xm, nd["xd"][k] @ m.T, nd["xdd"][k] @ m.T, mirror_points(nd["forces"][k]),
                              mirror_legs(nd["tau"][k]))
        mirror_res = max(mirror_res, d_m)
    f = nd["forces"][:n]
    fz = f[..., 2]
    cone = np.maximum(np.abs(f[..., 0]) - mu * fz, np.abs(f[..., 1]) - mu * fz)
    swing_force = float(np.abs(f[~nd["contact"][:n]]).max()) if (~nd["contact"][:n]).any() else 0.0
    g_env, h_env = torque_envelope(settings.get("motor_peak", bd.MOTOR_PEAK_TORQUE))
    envelope = float(np.max(nd["tau"][:n] @ g_env.T - h_env))
    periodic = float(np.max(np.abs(nd["x"][-1] - (nd["x"][0] @ m.T + length * np.eye(16)[0]))))
    return {"dynamics": dyn_res, "torque": tau_res, "foothold": foothold, "periodicity": periodic,
            "friction_cone": float(max(cone.max(), 0.0)), "unilateral": float(max(-fz.min(), 0.0)),
            "swing_force": swing_force, "motor_envelope": max(envelope, 0.0), "mirrored_dynamics": mirror_res}
