"""The controllers' Pinocchio model against the MuJoCo plant: mass matrix and bias forces.

Velocity maps: MuJoCo's free joint has qvel = [world linear velocity of the body origin, body
angular velocity, hinges (MJCF order)], Pinocchio v = [body linear velocity, body angular
velocity, joints (pin order)]. With qvel = T v, T = diag(R, I, P) (P the joint permutation by
name) and d/dt qvel = T vdot + Tdot v, where Tdot v = [R (omega x v_body), 0, 0]:

    M_pin = T^T M_mj T,    h_pin = T^T (h_mj + M_mj Tdot v).
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from models import bruce_data as bd
from models.joint_order import mujoco_joint_names
from models.loaders import load_mujoco


def _mujoco_maps(model):
    """qpos and dof addresses of the model-order joints in a MuJoCo model."""
    names = mujoco_joint_names(model)
    ids = {model.joint(j).name: j for j in range(model.njnt)}
    missing = [n for n in bd.JOINT_NAMES if n not in names]
    assert not missing, missing
    qadr = np.array([model.jnt_qposadr[ids[n]] for n in bd.JOINT_NAMES])
    vadr = np.array([model.jnt_dofadr[ids[n]] for n in bd.JOINT_NAMES])
    return qadr, vadr


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mass_matrix_and_bias_agree(robot, make_random_state, seed):
    pin = robot.pin
    m = load_mujoco()
    d = mujoco.MjData(m)
    qadr, vadr = _mujoco_maps(m)
    q, v = make_random_state(np.random.default_rng(seed), scale=0.5)
    # Pinocchio q: [p, quat (x, y, z, w), joints]; MuJoCo qpos: [p, quat (w, x, y, z), hinges]
    d.qpos[0:3] = q[0:3]
    d.qpos[3:7] = (q[6], q[3], q[4], q[5])
    d.qpos[qadr] = q[robot.q_index]
    rot = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    d.qvel[0:3] = rot @ v[0:3]
    d.qvel[3:6] = v[3:6]
    d.qvel[vadr] = v[robot.v_index]
    mujoco.mj_forward(m, d)
    m_mj = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, m_mj)
    t = np.zeros((m.nv, robot.nv))
    t[0:3, 0:3] = rot
    t[3:6, 3:6] = np.eye(3)
    t[vadr, robot.v_index] = 1.0
    tdot_v = np.zeros(m.nv)
    tdot_v[0:3] = rot @ np.cross(v[3:6], v[0:3])
    data = robot.model.createData()
    m_pin = pin.crba(robot.model, data, q)
    m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
    h_pin = pin.nonLinearEffects(robot.model, data, q, v)
    np.testing.assert_allclose(t.T @ m_mj @ t, m_pin, atol=1e-9)
    np.testing.assert_allclose(t.T @ (d.qfrc_bias + m_mj @ tdot_v), h_pin, atol=1e-8)
