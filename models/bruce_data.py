"""BRUCE as figures: the one source every model file and every controller constant comes from.

Units: metres, kilograms, kg m^2, radians, newton metres. Frames: base x forward, y left, z up.
Every joint rotates about the local z axis of its joint frame; a joint frame is placed in its
parent's frame by ``origin_xyz`` and the URDF fixed-axis ``origin_rpy`` (R = Rz(yaw) Ry(pitch) Rx(roll)).

The figures are those of the vendor's published model (link inertials, joint frames, limits) and the
vendor's controller constants; see the project's reference notes for their provenance.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import pi

import numpy as np


@dataclass(frozen=True)
class Link:
    """A rigid body: mass (kg), COM (m, link frame), inertia about the COM (kg m^2, link axes)."""

    name: str
    mass: float
    com: tuple[float, float, float]
    # (ixx, ixy, ixz, iyy, iyz, izz)
    inertia: tuple[float, float, float, float, float, float]


@dataclass(frozen=True)
class Joint:
    """A revolute joint about its local z axis.

    ``armature`` is the reflected motor inertia (kg m^2), ``damping`` viscous friction (N m s/rad)
    and ``frictionloss`` dry friction (N m), as the MuJoCo plant models them. Pinocchio's rigid-body
    model (the controllers' model) carries armature but neither friction term.
    """

    name: str
    parent: str
    child: str
    origin_xyz: tuple[float, float, float]
    origin_rpy: tuple[float, float, float]
    lower: float
    upper: float
    armature: float
    damping: float
    frictionloss: float


BASE = Link(
    "base_link", 1.31688922, (0.02259605, -0.00011305, 0.06140054),
    (0.0133543, -3.36e-6, 0.00182725, 0.01023631, -1.163e-5, 0.005471),
)

LINKS_RIGHT_LEG = (
    Link("hip_yaw_link_r", 0.63756264, (2.71e-6, -0.00024824, 0.00522427),
         (4.8541e-4, 1.12e-6, 1.74e-6, 1.61689e-3, -7.02e-6, 1.52129e-3)),
    Link("hip_pitch_link_r", 0.0129553, (0.0, 6.88e-6, 0.0),
         (9.1e-7, 0.0, 0.0, 9.1e-7, 0.0, 4.7e-7)),
    Link("hip_roll_link_r", 0.66351862, (0.139, 0.00037269, -0.00649),
         (4.42e-4, 7.29e-5, -2.91e-4, 1.60e-2, 1.11e-6, 1.57e-2)),
    Link("knee_pitch_link_r", 0.09566544, (0.07293079, 0.01746447, 0.00216432),
         (1.0962e-4, 5.276e-5, 1.568e-5, 1.01941e-3, -6.68e-6, 1.08317e-3)),
    Link("ankle_pitch_link_r", 0.02762647, (0.0120775, 0.0019746, 0.00029511),
         (2.043e-5, 2.87e-6, -3e-8, 6.2e-6, -2.4e-7, 2.588e-5)),
)

LINKS_LEFT_LEG = (
    Link("hip_yaw_link_l", 0.63738621, (0.0, -0.00020849, 0.00528032),
         (4.852e-4, 0.0, -1.6e-7, 1.6181e-3, -7.5e-6, 1.52105e-3)),
    Link("hip_pitch_link_l", 0.0129553, (0.0, 6.88e-6, 0.0),
         (9.1e-7, 0.0, 0.0, 9.1e-7, 0.0, 4.7e-7)),
    Link("hip_roll_link_l", 0.66351862, (0.139, -0.00037269, -0.00649),
         (4.42e-4, -7.29e-5, -2.91e-4, 1.60e-2, -1.11e-6, 1.57e-2)),
    Link("knee_pitch_link_l", 0.09526543, (0.07309957, 0.01781024, -0.00219767),
         (1.0799e-4, 5.259e-5, -1.742e-5, 1.01705e-3, 6.07e-6, 1.0792e-3)),
    Link("ankle_pitch_link_l", 0.02748291, (0.01233982, 0.00253004, -0.00030441),
         (2.042e-5, 2.91e-6, 3e-8, 6.27e-6, 2.4e-7, 2.602e-5)),
)

LINKS_RIGHT_ARM = (
    Link("shoulder_pitch_link_r", 0.04931686, (0.0, -0.00038323, -0.01413682),
         (2.507e-5, 0.0, 0.0, 2.403e-5, 1.8e-7, 8.32e-6)),
    Link("shoulder_roll_link_r", 0.024, (0.05709386, -0.00419463, 0.00093738),
         (7.75e-6, -6.9e-6, 2.62e-6, 1.2556e-4, -1.1e-7, 1.2619e-4)),
    Link("elbow_pitch_link_r", 0.05244037, (0.02178843, 0.0, 0.0003604),
         (7.53e-6, 0.0, 1.8e-7, 7.261e-5, 0.0, 7.1e-5)),
)

LINKS_LEFT_ARM = (
    Link("shoulder_pitch_link_l", 0.04931686, (0.0, 0.00038323, -0.01413682),
         (2.507e-5, 0.0, 0.0, 2.403e-5, -1.8e-7, 8.32e-6)),
    Link("shoulder_roll_link_l", 0.03136525, (0.05709387, 0.00419463, 0.00094155),
         (1.01e-5, 9.02e-6, 3.42e-6, 1.6409e-4, 1.5e-7, 1.6491e-4)),
    Link("elbow_pitch_link_l", 0.05244037, (0.02178843, 0.0, 0.0003604),
         (7.53e-6, 0.0, 1.8e-7, 7.261e-5, 0.0, 7.1e-5)),
)

# Reflected motor inertia of a 9:1 Koala BEAR (kg m^2). Differential hip and the knee-ankle linkage
# put two motors' inertia on hip pitch, hip roll and knee. MuJoCo's armature is diagonal, so the
# knee-ankle coupling term (0.00182) is not modelled.
MOTOR_INERTIA = 0.00182
LEG_ARMATURE = {"hip_yaw": MOTOR_INERTIA, "hip_pitch": 2 * MOTOR_INERTIA,
                "hip_roll": 2 * MOTOR_INERTIA, "knee_pitch": 2 * MOTOR_INERTIA,
                "ankle_pitch": MOTOR_INERTIA}
# Joint friction of a BEAR joint (third-party identification): viscous and dry. About 0.3 W of the
# MPC walker's 2.5 W at 0.1 m/s (benchmarks/power_breakdown.py), which the plant dissipates and no
# controller's model sees.
LEG_DAMPING = 0.0011
LEG_FRICTIONLOSS = 0.066
# Arms are position-mode servos: geared motors with a reflected inertia of the same order as a BEAR.
ARM_ARMATURE = MOTOR_INERTIA  # servo gearing; also keeps a 1 kHz explicit arm PD (Kd 1) stable
ARM_DAMPING = 0.05
ARM_FRICTIONLOSS = 0.0

HIP_XYZ = (0.029216, 0.075855745, -0.039765)  # left hip; the right hip mirrors y
THIGH_LENGTH = 0.204949408
SHANK_LENGTH = 0.199880614

_LEG_LIMITS = {"hip_yaw": (-pi / 2, pi / 2), "hip_pitch": (-0.40, 2.50), "hip_roll": (-pi / 4, pi / 4),
               "knee_pitch": (-2.50, 0.0), "ankle_pitch": (-1.50, 1.50)}


def _leg_joints(side: str) -> tuple[Joint, ...]:
    sy = 1.0 if side == "l" else -1.0
    links = LINKS_LEFT_LEG if side == "l" else LINKS_RIGHT_LEG
    parents = ("base_link",) + tuple(link.name for link in links[:-1])
    origins = (
        ((HIP_XYZ[0], sy * HIP_XYZ[1], HIP_XYZ[2]), (0.0, 0.0, -pi / 2)),
        ((0.0, 0.0, 0.0), (0.0, pi / 2, 0.0)),
        ((0.0, 0.0, 0.0), (-pi / 2, 0.0, 0.0)),
        ((THIGH_LENGTH, 0.0, 0.0), (pi / 2, 0.0, 0.0)),
        ((SHANK_LENGTH, 0.0, 0.0), (0.0, 0.0, 0.0)),
    )
    out = []
    for base, parent, link, (xyz, rpy) in zip(_LEG_LIMITS, parents, links, origins):
        lo, hi = _LEG_LIMITS[base]
        out.append(Joint(f"{base}_{side}", parent, link.name, xyz, rpy, lo, hi,
                         LEG_ARMATURE[base], LEG_DAMPING, LEG_FRICTIONLOSS))
    return tuple(out)


def _arm_joints(side: str) -> tuple[Joint, ...]:
    links = LINKS_LEFT_ARM if side == "l" else LINKS_RIGHT_ARM
    if side == "r":
        spec = (((0.029216, -0.12375, 0.152985), (pi / 2, -pi / 2, 0.0), (-pi, pi)),
                ((0.0, 0.0, 0.0), (pi / 2, -pi / 2, 0.0), (-pi / 2, 1.9)),
                ((0.1146, -0.005, 0.005), (pi / 2, 0.0, 0.0), (-2.3, 2.3)))
    else:
        spec = (((0.029216, 0.12375, 0.152985), (-pi / 2, pi / 2, 0.0), (-pi, pi)),
                ((0.0, 0.0, 0.0), (pi / 2, -pi / 2, 0.0), (-1.9, pi / 2)),
                ((0.1146, 0.005, 0.005), (-pi / 2, 0.0, 0.0), (-2.3, 2.3)))
    parents = ("base_link",) + tuple(link.name for link in links[:-1])
    names = ("shoulder_pitch", "shoulder_roll", "elbow_pitch")
    return tuple(
        Joint(f"{n}_{side}", parent, link.name, xyz, rpy, lim[0], lim[1],
              ARM_ARMATURE, ARM_DAMPING, ARM_FRICTIONLOSS)
        for n, parent, link, (xyz, rpy, lim) in zip(names, parents, links, spec)
    )


# Model joint order (MJCF and URDF are written in it): left leg, right leg, right arm, left arm.
# It is the ECO policy order, so an ECO action maps onto the model with the identity.
JOINTS: tuple[Joint, ...] = _leg_joints("l") + _leg_joints("r") + _arm_joints("r") + _arm_joints("l")
LINKS: tuple[Link, ...] = (BASE,) + LINKS_LEFT_LEG + LINKS_RIGHT_LEG + LINKS_RIGHT_ARM + LINKS_LEFT_ARM
JOINT_NAMES: tuple[str, ...] = tuple(j.name for j in JOINTS)
LEG_JOINT_NAMES: tuple[str, ...] = JOINT_NAMES[:10]
ARM_JOINT_NAMES: tuple[str, ...] = JOINT_NAMES[10:]
N_JOINTS = len(JOINTS)
N_LEG = 10

# Foot line contact: toe and heel sphere centres in the flat-foot frame at the ankle axis (x forward,
# z up). The sphere bottoms are 0.030 m below the ankle axis, as on the vendor's model.
TOE_XYZ = (0.050, 0.0, -0.025)
HEEL_XYZ = (-0.035, 0.0, -0.025)
CONTACT_SPHERE_RADIUS = 0.005
SOLE_DEPTH = 0.030  # ankle axis to ground when the foot is flat
# Line-foot centre-of-pressure limits along the foot's x axis, measured from the ankle axis (m): the
# CoP can move 0.050 m forward (toe) and 0.035 m back (heel); the support is the line between them.
COP_FORWARD = TOE_XYZ[0]
COP_BACKWARD = -HEEL_XYZ[0]
# Contact points in a fixed order used by every module: left toe, left heel, right toe, right heel.
CONTACT_POINTS: tuple[str, ...] = ("toe_l", "heel_l", "toe_r", "heel_r")

# Actuation (per leg motor order b1..b5 = yaw, hip A, hip B, knee, ankle).
MOTOR_PEAK_TORQUE = 10.5   # N m at the joint-side output of each 9:1 BEAR
MOTOR_TORQUE_CONSTANT = 0.35  # N m/A at the output (10.5 N m at 30 A)
ECO_TORQUE_CLAMP = 8.5     # N m, every joint, in the ECO code

# Gravity (m/s^2), as the MuJoCo model and the vendor's controller take it.
GRAVITY = 9.81
# The vendor's walking controller holds the CoM this high above the stance sole (m) and plans with a
# linear inverted pendulum of this height (older releases: 0.355 m). A controller choice, not a
# property of the robot.
VENDOR_WALKING_COM_HEIGHT = 0.365

# Named poses of the 16 joints in model order.
ARM_NOMINAL_R = (-0.7, 1.3, 2.0)
ARM_NOMINAL_L = (0.7, -1.3, -2.0)
VENDOR_STANCE_LEG_L = (0.008243, 0.469268, -0.018225, -0.947148, 0.477813)
VENDOR_STANCE_LEG_R = (-0.008243, 0.469268, 0.018225, -0.947148, 0.477813)
ECO_DEFAULT_LEG = (0.0, 0.39, 0.0, -0.64, 0.3)

POSES: dict[str, np.ndarray] = {
    "vendor_stance": np.array(VENDOR_STANCE_LEG_L + VENDOR_STANCE_LEG_R + ARM_NOMINAL_R + ARM_NOMINAL_L),
    "eco_default": np.array(ECO_DEFAULT_LEG + ECO_DEFAULT_LEG + ARM_NOMINAL_R + ARM_NOMINAL_L),
    "zero": np.zeros(16),
}

# Gains of the ECO paper: per leg (yaw, pitch, roll, knee, ankle); arms Kp 5, Kd 1.
ECO_KP_LEG = (7.0, 10.0, 7.0, 10.0, 1.5)
ECO_KD_LEG = (0.2, 0.4, 0.2, 0.4, 0.08)
# The arm hold: PD to ARM_NOMINAL_R + ARM_NOMINAL_L, torques limited to +-ARM_TORQUE_LIMIT (servo-sized).
ARM_KP = 5.0
ARM_KD = 1.0
ARM_TORQUE_LIMIT = 4.0  # N m


def total_mass() -> float:
    return float(sum(link.mass for link in LINKS))
