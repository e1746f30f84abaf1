"""The joint signs of the reference hold on the generated model, and the stand keyframe is grounded."""

import mujoco
import numpy as np
import pytest

import models
from models import bruce_data as bd
from models.pinocchio_robot import PinocchioRobot

J = {n: i for i, n in enumerate(bd.JOINT_NAMES)}


@pytest.fixture(scope="module")
def robot():
    return PinocchioRobot()


def q_at(robot, joints: dict):
    qj = np.zeros(16)
    for name, value in joints.items():
        qj[J[name]] = value
    q, _ = robot.configuration(np.zeros(3), np.array([1.0, 0, 0, 0]), qj)
    return q


def foot_pitch(robot, q, side):
    """Pitch of the flat-foot (sole) frame: positive = toe up, about the base -y axis... measured as the
    angle of the heel->toe line above the horizontal."""
    toe = robot.frame_position(q, f"toe_{side}")
    heel = robot.frame_position(q, f"heel_{side}")
    d = toe - heel
    return np.arctan2(d[2], d[0])


@pytest.mark.parametrize("side", ["l", "r"])
def test_positive_hip_pitch_swings_the_foot_forward(robot, side):
    ankle0 = robot.frame_position(q_at(robot, {}), f"ankle_{side}")
    ankle1 = robot.frame_position(q_at(robot, {f"hip_pitch_{side}": 0.3}), f"ankle_{side}")
    assert ankle1[0] > ankle0[0] + 0.05


@pytest.mark.parametrize("side", ["l", "r"])
def test_knee_flexion_is_negative(robot, side):
    # bending the knee negative folds the shank backwards: the ankle moves behind and up
    ankle0 = robot.frame_position(q_at(robot, {}), f"ankle_{side}")
    ankle1 = robot.frame_position(q_at(robot, {f"knee_pitch_{side}": -0.6}), f"ankle_{side}")
    assert ankle1[0] < ankle0[0] - 0.05 and ankle1[2] > ankle0[2] + 0.02
    assert bd.JOINTS[J[f"knee_pitch_{side}"]].upper == 0.0


@pytest.mark.parametrize("side", ["l", "r"])
def test_foot_flat_when_pitch_knee_ankle_sum_to_zero(robot, side):
    rng = np.random.default_rng(0)
    for _ in range(10):
        pitch, knee = rng.uniform(0.0, 1.0), rng.uniform(-1.5, 0.0)
        q = q_at(robot, {f"hip_pitch_{side}": pitch, f"knee_pitch_{side}": knee,
                         f"ankle_pitch_{side}": -(pitch + knee)})
        assert abs(foot_pitch(robot, q, side)) < 1e-9
    # positive ankle = toe up
    q = q_at(robot, {f"ankle_pitch_{side}": 0.2})
    assert foot_pitch(robot, q, side) > 0.19


def test_axes_match_the_reference_at_zero():
    """hip yaw +z, hip pitch -y, hip roll +x, knee -y, ankle -y in the base frame at q = 0."""
    import pinocchio as pin

    robot = PinocchioRobot()
    q = q_at(robot, {})
    pin.forwardKinematics(robot.model, robot.data, q)
    expect = {"hip_yaw": (0, 0, 1), "hip_pitch": (0, -1, 0), "hip_roll": (1, 0, 0), "knee_pitch": (0, -1, 0),
              "ankle_pitch": (0, -1, 0)}
    for side in "lr":
        for joint, axis in expect.items():
            jid = robot.model.getJointId(f"{joint}_{side}")
            z = robot.data.oMi[jid].rotation[:, 2]
            np.testing.assert_allclose(z, axis, atol=1e-10, err_msg=f"{joint}_{side}")


def test_stand_keyframe_puts_both_soles_on_the_floor():
    model = models.load_mujoco()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_forward(model, data)
    for name in bd.CONTACT_POINTS:
        bottom = data.geom(name).xpos[2] - bd.CONTACT_SPHERE_RADIUS
        assert abs(bottom) < 1e-6, name
    np.testing.assert_allclose(data.qpos[7:], bd.POSES["vendor_stance"])


def test_vendor_stance_geometry():
    """The vendor stance puts the ankles at (0.03, +-0.07, -0.40) m in the base frame."""
    robot = PinocchioRobot()
    q, _ = robot.configuration(np.zeros(3), np.array([1.0, 0, 0, 0]), bd.POSES["vendor_stance"])
    np.testing.assert_allclose(robot.frame_position(q, "ankle_l"), (0.03, 0.07, -0.40), atol=2e-4)
    np.testing.assert_allclose(robot.frame_position(q, "ankle_r"), (0.03, -0.07, -0.40), atol=2e-4)


def test_pinocchio_sorts_arms_differently_and_the_map_handles_it():
    robot = PinocchioRobot()
    from models.joint_order import pinocchio_joint_names

    names = pinocchio_joint_names(robot.model)
    assert sorted(names) == sorted(bd.JOINT_NAMES)
    x = np.arange(16.0)
    np.testing.assert_array_equal(robot.order.to_model(robot.order.to_pin(x)), x)
    assert [names[i] for i in robot.order.pin_from_model] == list(bd.JOINT_NAMES)
