"""Write BRUCE's MJCF (MuJoCo) from models.bruce_data.

The model has a free base, 10 leg and 6 arm hinge joints (every axis the local z of its joint frame),
primitive collision/visual geometry, a toe and a heel contact sphere per foot, armature, damping and
friction loss per joint, torque actuators on every joint (the actuator interface limits them), an IMU
site with gyro, accelerometer and orientation sensors, a floor, and a standing keyframe.

Collision groups (contype/conaffinity bits): floor 1; left leg 2, right leg 4 (so the legs collide with
each other and the floor); base and arms 8 (floor only). Only the toe/heel spheres are feet: any other
geom touching the floor is a fall.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from models import bruce_data as bd
from models.frames import fmt, foot_point_in_ankle_frame
from models.rotations import matrix_to_quat_wxyz, rpy_to_matrix

TIMESTEP = 0.001
FLOOR_FRICTION = (1.0, 0.005, 0.0001)

# (contype, conaffinity) per group
_GROUP = {"l": (2, 1 | 4), "r": (4, 1 | 2), "body": (8, 1)}


def _geom(parent: ET.Element, group: str | None, **attrs) -> ET.Element:
    if group is None:  # visual only
        attrs.update(contype="0", conaffinity="0", group="1", density="0")
    else:
        ct, ca = _GROUP[group]
        attrs.update(contype=str(ct), conaffinity=str(ca), group="3", density="0")
    return ET.SubElement(parent, "geom", attrs)


def _link_geoms(body: ET.Element, link_name: str) -> None:
    side = link_name[-1]
    if link_name == "base_link":
        _geom(body, "body", name="pelvis", type="box", pos="0.02 0 0.06", size="0.055 0.085 0.075",
              rgba="0.75 0.75 0.8 1")
        return
    grp = side if ("hip" in link_name or "knee" in link_name or "ankle" in link_name) else "body"
    if link_name.startswith("hip_yaw"):
        _geom(body, None, type="cylinder", pos="0 0 0.02", size="0.025 0.02", rgba="0.3 0.3 0.35 1")
    elif link_name.startswith("hip_roll"):
        _geom(body, grp, name=f"thigh_{side}", type="capsule",
              fromto=fmt((0.03, 0, 0, bd.THIGH_LENGTH - 0.025, 0, 0)), size="0.022", rgba="0.85 0.45 0.1 1")
    elif link_name.startswith("knee"):
        _geom(body, grp, name=f"shank_{side}", type="capsule",
              fromto=fmt((0.025, 0, 0, bd.SHANK_LENGTH - 0.03, 0, 0)), size="0.016", rgba="0.3 0.3 0.35 1")
    elif link_name.startswith("ankle"):
        centre = foot_point_in_ankle_frame(side, (0.0075, 0.0, -0.015))
        rot = np.eye(3)  # the box is axis-aligned with the flat-foot frame
        quat = matrix_to_quat_wxyz(foot_point_frame(side) @ rot)
        _geom(body, None, type="box", pos=fmt(centre), quat=fmt(quat), size="0.0475 0.012 0.008",
              rgba="0.2 0.2 0.25 1")
        for point, xyz in (("toe", bd.TOE_XYZ), ("heel", bd.HEEL_XYZ)):
            p = foot_point_in_ankle_frame(side, xyz)
            _geom(body, side, name=f"{point}_{side}", type="sphere", pos=fmt(p),
                  size=f"{bd.CONTACT_SPHERE_RADIUS}", rgba="0.9 0.1 0.1 1", condim="3",
                  friction=fmt(FLOOR_FRICTION))
            ET.SubElement(body, "site", name=f"{point}_{side}", pos=fmt(p), size="0.004")
        ET.SubElement(body, "site", name=f"ankle_{side}", pos="0 0 0", size="0.004")
        sole = foot_point_in_ankle_frame(side, (0.0, 0.0, -bd.SOLE_DEPTH))
        ET.SubElement(body, "site", name=f"sole_{side}", pos=fmt(sole), quat=fmt(matrix_to_quat_wxyz(foot_point_frame(side))),
                      size="0.004")
    elif link_name.startswith("shoulder_roll"):
        _geom(body, "body", type="capsule", fromto="0.01 0 0 0.1 0 0", size="0.015", rgba="0.75 0.75 0.8 1")
    elif link_name.startswith("elbow"):
        _geom(body, "body", type="capsule", fromto="0.01 0 0 0.1 0 0", size="0.014", rgba="0.85 0.45 0.1 1")


def foot_point_frame(side: str) -> np.ndarray:
    """Rotation from the flat-foot frame to the ankle_pitch_link frame (constant)."""
    from models.frames import ankle_rotation_at_zero

    return ankle_rotation_at_zero(side).T


def _inertial(body: ET.Element, link: bd.Link) -> None:
    ixx, ixy, ixz, iyy, iyz, izz = link.inertia
    ET.SubElement(body, "inertial", pos=fmt(link.com), mass=f"{link.mass:.9g}",
                  fullinertia=fmt((ixx, iyy, izz, ixy, ixz, iyz)))


def build_mjcf(stand_qpos: np.ndarray | None = None) -> str:
    """The BRUCE MJCF as text. ``stand_qpos`` (7 + 16) fills the 'stand' keyframe when given."""
    root = ET.Element("mujoco", model="bruce")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep=f"{TIMESTEP}", integrator="implicitfast", cone="pyramidal")
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", solref="0.005 1", solimp="0.9 0.95 0.001")
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth="800", offheight="600")
    asset = ET.SubElement(root, "asset")
    ET.SubElement(asset, "texture", name="grid", type="2d", builtin="checker", rgb1="0.55 0.6 0.65",
                  rgb2="0.45 0.5 0.55", width="256", height="256")
    ET.SubElement(asset, "material", name="grid", texture="grid", texrepeat="8 8")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 -1 3", dir="0 0.3 -1", directional="true")
    ET.SubElement(world, "geom", name="floor", type="plane", size="0 0 0.05", material="grid",
                  contype="1", conaffinity="1", friction=fmt(FLOOR_FRICTION), condim="3")
    base = ET.SubElement(world, "body", name="base_link", pos="0 0 0.45")
    ET.SubElement(base, "freejoint", name="root")
    _inertial(base, bd.BASE)
    _link_geoms(base, "base_link")
    ET.SubElement(base, "site", name="imu", pos="0 0 0", size="0.01")
    bodies = {"base_link": base}
    links = {link.name: link for link in bd.LINKS}
    for joint in bd.JOINTS:
        quat = matrix_to_quat_wxyz(rpy_to_matrix(joint.origin_rpy))
        body = ET.SubElement(bodies[joint.parent], "body", name=joint.child,
                             pos=fmt(joint.origin_xyz), quat=fmt(quat))
        _inertial(body, links[joint.child])
        ET.SubElement(body, "joint", name=joint.name, type="hinge", axis="0 0 1",
                      range=fmt((joint.lower, joint.upper)), armature=f"{joint.armature:.9g}",
                      damping=f"{joint.damping:.9g}", frictionloss=f"{joint.frictionloss:.9g}")
        _link_geoms(body, joint.child)
        bodies[joint.child] = body
    act = ET.SubElement(root, "actuator")
    for joint in bd.JOINTS:
        # wide range: torque limits belong to the actuator interface, not to the plant
        ET.SubElement(act, "motor", name=joint.name, joint=joint.name, ctrlrange="-50 50")
    sensor = ET.SubElement(root, "sensor")
    ET.SubElement(sensor, "gyro", name="imu_gyro", site="imu")
    ET.SubElement(sensor, "accelerometer", name="imu_acc", site="imu")
    ET.SubElement(sensor, "framequat", name="imu_quat", objtype="site", objname="imu")
    if stand_qpos is not None:
        kf = ET.SubElement(root, "keyframe")
        ET.SubElement(kf, "key", name="stand", qpos=fmt(stand_qpos))
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def standing_qpos(pose: str = "vendor_stance") -> np.ndarray:
    """qpos with the named pose and the base height that puts the lower sole on the floor."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(build_mjcf())
    data = mujoco.MjData(model)
    qpos = np.zeros(model.nq)
    qpos[3] = 1.0
    qpos[7:] = bd.POSES[pose]
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    lowest = min(data.site(f"{p}_{s}").xpos[2] for p in ("toe", "heel") for s in "lr")
    qpos[2] = -lowest + bd.CONTACT_SPHERE_RADIUS
    return qpos
