"""Write BRUCE's URDF (Pinocchio) from models.bruce_data.

Same kinematic tree, inertials and joint order as the MJCF. Fixed, massless frames mark the points
the controllers use: toe_*, heel_* (contact sphere centres), sole_* (under the ankle, flat-foot
orientation), ankle_* and imu. Geometry is left out: Pinocchio is the controllers' dynamics model.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from models import bruce_data as bd
from models.actuation import joint_torque_bounds
from models.frames import fmt, foot_point_in_ankle_frame
from models.mjcf import foot_point_frame
from models.rotations import matrix_to_rpy

JOINT_VELOCITY_LIMIT = 30.0  # rad/s; not published, used only as a URDF field


def _link(root: ET.Element, link: bd.Link | None, name: str) -> None:
    el = ET.SubElement(root, "link", name=name)
    if link is None:
        return
    inertial = ET.SubElement(el, "inertial")
    ET.SubElement(inertial, "origin", xyz=fmt(link.com), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=f"{link.mass:.9g}")
    ixx, ixy, ixz, iyy, iyz, izz = link.inertia
    ET.SubElement(inertial, "inertia", ixx=f"{ixx:.9g}", ixy=f"{ixy:.9g}", ixz=f"{ixz:.9g}",
                  iyy=f"{iyy:.9g}", iyz=f"{iyz:.9g}", izz=f"{izz:.9g}")


def _fixed(root: ET.Element, name: str, parent: str, xyz, rpy=(0.0, 0.0, 0.0)) -> None:
    _link(root, None, name)
    j = ET.SubElement(root, "joint", name=f"{name}_fixed", type="fixed")
    ET.SubElement(j, "origin", xyz=fmt(xyz), rpy=fmt(rpy))
    ET.SubElement(j, "parent", link=parent)
    ET.SubElement(j, "child", link=name)


def _rpy_of(rot) -> tuple[float, float, float]:
    roll, pitch, yaw = matrix_to_rpy(rot)
    return roll, pitch, yaw


def build_urdf() -> str:
    root = ET.Element("robot", name="bruce")
    links = {link.name: link for link in bd.LINKS}
    _link(root, bd.BASE, "base_link")
    effort = joint_torque_bounds()
    for joint, eff in zip(bd.JOINTS, effort):
        _link(root, links[joint.child], joint.child)
        j = ET.SubElement(root, "joint", name=joint.name, type="revolute")
        ET.SubElement(j, "origin", xyz=fmt(joint.origin_xyz), rpy=fmt(joint.origin_rpy))
        ET.SubElement(j, "parent", link=joint.parent)
        ET.SubElement(j, "child", link=joint.child)
        ET.SubElement(j, "axis", xyz="0 0 1")
        ET.SubElement(j, "limit", lower=f"{joint.lower:.9g}", upper=f"{joint.upper:.9g}",
                      effort=f"{eff:.9g}", velocity=f"{JOINT_VELOCITY_LIMIT:.9g}")
        ET.SubElement(j, "dynamics", damping=f"{joint.damping:.9g}", friction=f"{joint.frictionloss:.9g}")
    _fixed(root, "imu", "base_link", (0.0, 0.0, 0.0))
    for side in "lr":
        ankle = f"ankle_pitch_link_{side}"
        _fixed(root, f"ankle_{side}", ankle, (0.0, 0.0, 0.0))
        flat = _rpy_of(foot_point_frame(side))
        for point, xyz in (("toe", bd.TOE_XYZ), ("heel", bd.HEEL_XYZ)):
            _fixed(root, f"{point}_{side}", ankle, foot_point_in_ankle_frame(side, xyz), flat)
        _fixed(root, f"sole_{side}", ankle, foot_point_in_ankle_frame(side, (0.0, 0.0, -bd.SOLE_DEPTH)), flat)
    ET.indent(root, space="  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


__all__ = ["build_urdf"]
