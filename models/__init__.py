"""BRUCE from one source of figures: MJCF, URDF, loaders, joint orders, poses and torque envelope."""

from models.bruce_data import (CONTACT_POINTS, JOINT_NAMES, LEG_JOINT_NAMES, N_JOINTS, N_LEG, POSES,
                               total_mass)
from models.loaders import ModelLoadError, load_mujoco, load_pinocchio
from models.actuation import saturate_motor_torque, torque_envelope
from models.joint_order import JointOrder

__all__ = ["CONTACT_POINTS", "JOINT_NAMES", "LEG_JOINT_NAMES", "N_JOINTS", "N_LEG", "POSES", "total_mass",
           "ModelLoadError", "load_mujoco", "load_pinocchio", "saturate_motor_torque", "torque_envelope",
           "JointOrder"]
