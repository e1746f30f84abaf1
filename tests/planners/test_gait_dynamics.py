"""The gait optimiser's casadi dynamics (planners.gait.dynamics) equal Pinocchio's at random states:
RNEA (with and without contact forces), mass matrix, frame placements, frame Jacobians and CoM to
1e-9; the arms-held gait coordinates to 1e-8; the mirror map is the model's kinematic symmetry."""

import numpy as np
import pinocchio as pin
import pytest

from models import bruce_data as bd
from models.pinocchio_robot import PinocchioRobot
from planners.gait.dynamics import GAIT_POINTS, NV, GaitDynamics, PinocchioConventionFunctions
from planners.gait.mirror import coordinate_matrix, mirror_points
from planners.gait.verify import free_flyer_state

TOL = 1e-9
PIN_FRAMES = ("toe_l", "heel_l", "sole_l", "ankle_l", "toe_r", "heel_r", "sole_r", "ankle_r", "imu")


@pytest.fixture(scope="module")
def models():
    return PinocchioConventionFunctions(), PinocchioRobot()


def random_states(robot, count, seed):
    """(p, R, q_model, v_model, a_model, q_pin, v_pin, a_pin, column map) with joints inside their limits."""
    rng = np.random.default_rng(seed)
    lo = np.array([j.lower for j in bd.JOINTS])
    hi = np.array([j.upper for j in bd.JOINTS])
    cols = np.r_[np.arange(6), robot.v_index]     # model-order velocity -> pinocchio velocity index
    for _ in range(count):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        p, qj = rng.uniform(-0.5, 0.5, 3), rng.uniform(lo, hi)
        q, _ = robot.configuration(p, quat, qj)
        rot = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        v, a = rng.normal(size=NV), rng.normal(size=NV) * 3
        v_pin, a_pin = np.zeros(robot.nv), np.zeros(robot.nv)
        v_pin[cols], a_pin[cols] = v, a
        yield p, rot, qj, v, a, q, v_pin, a_pin, cols


def test_rnea_matches_pinocchio(models):
    fns, robot = models
    for p, rot, qj, v, a, q, v_pin, a_pin, cols in random_states(robot, 10, 0):
        ours = np.asarray(fns.rnea(p, rot, qj, v, a)).ravel()
        ref = pin.rnea(robot.model, robot.data, q, v_pin, a_pin)[cols]
        assert np.abs(ours - ref).max() < TOL


def test_mass_matrix_matches_pinocchio(models):
    fns, robot = models
    for p, rot, qj, _, _, q, _, _, cols in random_states(robot, 10, 1):
        ref = pin.crba(robot.model, robot.data, q)
        ref = np.triu(ref) + np.triu(ref, 1).T
        assert np.abs(np.asarray(fns.mass(p, rot, qj)) - ref[np.ix_(cols, cols)]).max() < TOL


def test_frame_placements_jacobians_and_com_match_pinocchio(models):
    fns, robot = models
    model, data = robot.model, robot.data
    for p, rot, qj, _, _, q, _, _, cols in random_states(robot, 10, 2):
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        for name in PIN_FRAMES:
            fid = model.getFrameId(name)
            r_ours, p_ours = fns.placement[name](p, rot, qj)
            assert np.abs(np.asarray(p_ours).ravel() - data.oMf[fid].translation).max() < TOL
            assert np.abs(np.asarray(r_ours) - data.oMf[fid].rotation).max() < TOL
            jac = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:, cols]
            assert np.abs(np.asarray(fns.jacobian[name](p, rot, qj)) - jac).max() < TOL
        for side in "lr":  # the knee axis frames are the knee joints' placements
            _, p_knee = fns.placement[f"knee_{side}"](p, rot, qj)
            oMi = data.oMi[model.getJointId(f"knee_pitch_{side}")]
            assert np.abs(np.asarray(p_knee).ravel() - oMi.translation).max() < TOL
        assert np.abs(np.asarray(fns.com(p, rot, qj)).ravel() - pin.centerOfMass(model, data, q)).max() < TOL


def test_rnea_with_contact_forces_matches_pinocchio(models):
    """tau = M a + h - sum_k J_k^T f_k with world-frame forces at the toe and heel frames."""
    import casadi as ca

    from planners.gait.dynamics import RigidBodyTree

    fns, robot = models
    tree = RigidBodyTree()
    sp, sq, sv, sa = ca.SX.sym("p", 3), ca.SX.sym("q", 16), ca.SX.sym("v", NV), ca.SX.sym("a", NV)
    sr, sf = ca.SX.sym("R", 3, 3), ca.SX.sym("f", 12)
    forces = {name: sf[3 * i:3 * i + 3] for i, name in enumerate(bd.CONTACT_POINTS)}
    fn = ca.Function("rnea_f", [sp, sr, sq, sv, sa, sf],
                     [tree.rnea(sp, sr, sq, sv[:6], sv[6:], sa[:6], sa[6:], point_forces=forces)])
    rng = np.random.default_rng(3)
    model, data = robot.model, robot.data
    for p, rot, qj, v, a, q, v_pin, a_pin, cols in random_states(robot, 5, 3):
        f = rng.normal(size=12) * 20
        ref = pin.rnea(model, data, q, v_pin, a_pin).copy()
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for i, name in enumerate(bd.CONTACT_POINTS):
            jac = pin.getFrameJacobian(model, data, model.getFrameId(name), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            ref -= jac[:3].T @ f[3 * i:3 * i + 3]
        assert np.abs(np.asarray(fn(p, rot, qj, v, a, f)).ravel() - ref[cols]).max() < TOL


def test_gait_coordinates_with_arms_held_match_pinocchio():
    """The optimiser's model (roll-pitch-yaw base, arms welded at the nominal pose, no friction):
    base residual and leg torques equal Pinocchio's with the arms at rest there."""
    dyn = GaitDynamics(friction=None)
    robot = PinocchioRobot()
    model, data = robot.model, robot.data
    rng = np.random.default_rng(4)
    lo = np.array([j.lower for j in bd.JOINTS[:10]])
    hi = np.array([j.upper for j in bd.JOINTS[:10]])
    for _ in range(8):
        x = np.r_[rng.uniform(-0.3, 0.3, 3), rng.uniform(-0.4, 0.4, 3), rng.uniform(lo, hi)]
        xd, xdd, f = rng.normal(size=16), rng.normal(size=16) * 3, rng.normal(size=12) * 20
        base, tau = (np.asarray(o).ravel() for o in dyn.inverse_dynamics(x, xd, xdd, f))
        q, v, a = free_flyer_state(robot, x, xd, xdd)
        ref = pin.rnea(model, data, q, v, a).copy()
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        for i, name in enumerate(bd.CONTACT_POINTS):
            jac = pin.getFrameJacobian(model, data, model.getFrameId(name), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            ref -= jac[:3].T @ f[3 * i:3 * i + 3]
        assert np.abs(base - ref[:6]).max() < 1e-8
        assert np.abs(tau - ref[robot.v_index[:10]]).max() < 1e-8
        pts = np.asarray(dyn.points(x)).reshape(8, 3)
        for i, name in enumerate(GAIT_POINTS[:6]):
            assert np.abs(pts[i] - data.oMf[model.getFrameId(name)].translation).max() < TOL
        assert np.abs(np.asarray(dyn.com(x)).ravel() - pin.centerOfMass(model, data, q)).max() < TOL
        # rates: the point velocities are J v of the free-flyer state
        vel = np.asarray(dyn.point_velocities(x, xd)).reshape(8, 3)
        jac = pin.getFrameJacobian(model, data, model.getFrameId("toe_r"), pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        assert np.abs(vel[2] - jac[:3] @ v).max() < 1e-8


def test_mirror_map_is_the_kinematic_symmetry():
    """points(mirror(x)) = mirror(points(x)): the signs of the base and leg mirror are right."""
    dyn = GaitDynamics(friction=None)
    m = coordinate_matrix()
    assert np.allclose(m @ m, np.eye(16))
    rng = np.random.default_rng(5)
    for _ in range(5):
        x = np.r_[rng.uniform(-0.3, 0.3, 6), rng.uniform(-0.5, 0.5, 10)]
        pts = np.asarray(dyn.points(x)).reshape(8, 3)[:4]
        pts_m = np.asarray(dyn.points(m @ x)).reshape(8, 3)[:4]
        assert np.abs(pts_m - mirror_points(pts)).max() < 1e-12
