"""MuJoCo and Pinocchio describe the same BRUCE: mass, CoM, kinematics, Jacobians, mass matrix."""

import mujoco
import numpy as np
import pytest

from models import bruce_data as bd
from models.pinocchio_robot import PinocchioRobot
from eco_mpc.simulator import Simulator

POINTS = ("toe_l", "heel_l", "toe_r", "heel_r", "ankle_l", "ankle_r")


@pytest.fixture(scope="module")
def pair():
    sim = Simulator()
    return sim, PinocchioRobot()


def random_configuration(rng, sim):
    """A random qpos: base pose anywhere, joints uniform inside their limits."""
    qpos = np.zeros(sim.model.nq)
    qpos[:3] = rng.uniform(-0.5, 0.5, 3)
    quat = rng.normal(size=4)
    qpos[3:7] = quat / np.linalg.norm(quat)
    lo = np.array([j.lower for j in bd.JOINTS])
    hi = np.array([j.upper for j in bd.JOINTS])
    qpos[sim._qadr] = rng.uniform(lo, hi)
    return qpos


def pin_q(robot, sim, qpos):
    q, _ = robot.configuration(qpos[:3], qpos[3:7], qpos[sim._qadr])
    return q


def velocity_map(robot, sim, qpos):
    """T with v_pin = T qvel_mujoco (MuJoCo's free joint: world linear, body angular)."""
    from models.rotations import quat_wxyz_to_matrix

    t = np.zeros((robot.nv, sim.model.nv))
    t[:3, :3] = quat_wxyz_to_matrix(qpos[3:7]).T
    t[3:6, 3:6] = np.eye(3)
    for k in range(16):
        t[robot.v_index[k], sim._vadr[k]] = 1.0
    return t


def test_total_mass_agrees(pair):
    sim, robot = pair
    assert abs(sim.total_mass - robot.mass) < 1e-6
    assert abs(robot.mass - bd.total_mass()) < 1e-9
    assert abs(robot.mass - 4.4497) < 1e-3


def test_com_agrees_at_random_configurations(pair):
    sim, robot = pair
    rng = np.random.default_rng(1)
    for _ in range(20):
        qpos = random_configuration(rng, sim)
        sim.data.qpos[:] = qpos
        mujoco.mj_kinematics(sim.model, sim.data)
        mujoco.mj_comPos(sim.model, sim.data)
        com_mj = sim.data.subtree_com[sim.model.body("base_link").id]
        np.testing.assert_allclose(robot.com(pin_q(robot, sim, qpos)), com_mj, atol=1e-6)


def test_foot_points_agree_at_random_configurations(pair):
    sim, robot = pair
    rng = np.random.default_rng(2)
    for _ in range(20):
        qpos = random_configuration(rng, sim)
        sim.data.qpos[:] = qpos
        mujoco.mj_kinematics(sim.model, sim.data)
        q = pin_q(robot, sim, qpos)
        for name in POINTS:
            np.testing.assert_allclose(robot.frame_position(q, name), sim.data.site(name).xpos, atol=1e-6,
                                       err_msg=name)


def test_jacobians_agree_with_each_other_and_finite_differences(pair):
    sim, robot = pair
    rng = np.random.default_rng(3)
    m, d = sim.model, sim.data
    eps = 1e-6
    for _ in range(5):
        qpos = random_configuration(rng, sim)
        d.qpos[:] = qpos
        mujoco.mj_forward(m, d)
        q = pin_q(robot, sim, qpos)
        tmap = velocity_map(robot, sim, qpos)
        for name in POINTS:
            jacp = np.zeros((3, m.nv))
            mujoco.mj_jacSite(m, d, jacp, None, m.site(name).id)
            j_pin = robot.frame_jacobian(q, name)[:3]
            np.testing.assert_allclose(j_pin @ tmap, jacp, atol=1e-8, err_msg=name)
            # finite differences of the Pinocchio frame position along each velocity direction
            p0 = robot.frame_position(q, name)
            fd = np.zeros((3, robot.nv))
            for i in range(robot.nv):
                dv = np.zeros(robot.nv)
                dv[i] = eps
                fd[:, i] = (robot.frame_position(robot.integrate(q, dv), name) - p0) / eps
            np.testing.assert_allclose(fd, j_pin, atol=1e-5, err_msg=name)
            # and of MuJoCo's site position along each qvel direction
            fd_mj = np.zeros((3, m.nv))
            for i in range(m.nv):
                dq = np.zeros(m.nv)
                dq[i] = 1.0
                ends = []
                for sign in (1.0, -1.0):
                    qp = qpos.copy()
                    mujoco.mj_integratePos(m, qp, dq, sign * eps)
                    d.qpos[:] = qp
                    mujoco.mj_kinematics(m, d)
                    ends.append(d.site(name).xpos.copy())
                fd_mj[:, i] = (ends[0] - ends[1]) / (2 * eps)
            d.qpos[:] = qpos
            mujoco.mj_kinematics(m, d)
            np.testing.assert_allclose(fd_mj, jacp, atol=1e-5, err_msg=name)


def test_joint_space_mass_matrix_agrees(pair):
    import pinocchio as pin

    sim, robot = pair
    rng = np.random.default_rng(4)
    m, d = sim.model, sim.data
    for _ in range(5):
        qpos = random_configuration(rng, sim)
        d.qpos[:] = qpos
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, full)
        q = pin_q(robot, sim, qpos)
        mpin = pin.crba(robot.model, robot.data, q)
        mpin = np.triu(mpin) + np.triu(mpin, 1).T
        # joint block only (the base blocks differ by the velocity convention)
        jm, jp = sim._vadr, robot.v_index
        np.testing.assert_allclose(mpin[np.ix_(jp, jp)], full[np.ix_(jm, jm)], atol=1e-9)
