"""The shared contact read-out on posed plants: one toe on the floor, a body on the floor, crossed legs."""

import mujoco
import numpy as np
import pytest

from eco_mpc.contacts import contact_slots, read_contacts
from models import bruce_data as bd
from models.joint_order import mujoco_addresses
from models.loaders import load_mujoco


@pytest.fixture(scope="module")
def plant():
    m = load_mujoco()
    return m, mujoco.MjData(m), mujoco_addresses(m)[0]


def _pose(plant, joints, pitch=0.0, roll=0.0, base_z=None, penetration=0.001):
    """Joints and a base tilt; the base lowered until the lowest toe/heel sphere sinks ``penetration``
    into the floor, or put at ``base_z``."""
    m, d, qadr = plant
    mujoco.mj_resetData(m, d)
    quat = np.zeros(4)
    mujoco.mju_euler2Quat(quat, np.array([roll, pitch, 0.0]), "xyz")
    d.qpos[3:7] = quat
    d.qpos[qadr] = joints
    d.qpos[2] = 0.5 if base_z is None else base_z
    if base_z is None:
        mujoco.mj_kinematics(m, d)
        _, slots = contact_slots(m)
        d.qpos[2] -= min(d.geom_xpos[g][2] for g in slots) - bd.CONTACT_SPHERE_RADIUS + penetration
    mujoco.mj_forward(m, d)
    return m, d


def test_slots_follow_contact_points(plant):
    m = plant[0]
    floor, slots = contact_slots(m)
    assert m.geom(floor).name == "floor"
    assert [m.geom(g).name for g in slots] == list(bd.CONTACT_POINTS) and list(slots.values()) == [0, 1, 2, 3]


def test_one_toe_on_the_floor(plant):
    # nose down and rolled to the left: the left toe is the lowest point, the others 4 mm or more higher
    m, d = _pose(plant, bd.POSES["eco_default"], pitch=0.1, roll=-0.1)
    floor, slots = contact_slots(m)
    assert d.ncon == 1 and sorted(d.contact.geom[0].tolist()) == [floor, m.geom("toe_l").id]
    contact, force, non_foot, self_collisions = read_contacts(m, d, floor, slots)
    np.testing.assert_array_equal(contact, [True, False, False, False])
    assert not non_foot and self_collisions == 0
    # by hand: the contact-frame force (normal, tangent 1, tangent 2) rotated to the world by the frame's
    # rows; MuJoCo's contact is floor (geom1) -> toe (geom2), so the force acts on the toe as reported
    f6 = np.zeros(6)
    mujoco.mj_contactForce(m, d, 0, f6)
    frame = d.contact.frame[0]
    expected = f6[0] * frame[0:3] + f6[1] * frame[3:6] + f6[2] * frame[6:9]
    np.testing.assert_allclose(force[0], expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(force[1:], 0.0)
    np.testing.assert_allclose(frame[0:3], [0.0, 0.0, 1.0])
    assert force[0, 2] > 1.0  # the floor pushes the toe up
    # into given rows of batch arrays, overwriting what they held
    rows_c, rows_f = np.ones((2, 4), dtype=bool), np.full((2, 4, 3), 7.0)
    read_contacts(m, d, floor, slots, rows_c[1], rows_f[1])
    np.testing.assert_array_equal(rows_c[1], contact)
    np.testing.assert_array_equal(rows_f[1], force)
    assert rows_c[0].all() and np.all(rows_f[0] == 7.0)
    # the same contact with the geoms the other way round: the force on the robot flips
    d.contact.geom[0] = d.contact.geom[0][::-1].copy()
    _, flipped, _, _ = read_contacts(m, d, floor, slots)
    np.testing.assert_array_equal(flipped[0], -force[0])


def test_a_body_on_the_floor_is_a_non_foot_contact(plant):
    m, d = _pose(plant, bd.POSES["eco_default"], base_z=0.05)
    floor, slots = contact_slots(m)
    contact, force, non_foot, self_collisions = read_contacts(m, d, floor, slots)
    assert non_foot and self_collisions == 0
    assert contact.all() and np.all(force[:, 2] > 0.0)


def test_crossed_legs_are_self_collisions_and_no_contact_is_zeros(plant):
    joints = bd.POSES["eco_default"].copy()
    joints[bd.JOINT_NAMES.index("hip_roll_l")], joints[bd.JOINT_NAMES.index("hip_roll_r")] = -0.5, 0.5
    m, d = _pose(plant, joints, base_z=0.6)  # in the air, the thighs through each other
    floor, slots = contact_slots(m)
    contact, force, non_foot, self_collisions = read_contacts(m, d, floor, slots)
    assert self_collisions == d.ncon >= 1 and not non_foot
    assert not contact.any() and np.all(force == 0.0)
