"""Joint-order maps between the MuJoCo model, the Pinocchio model and the ECO policy order.

The model order (MJCF, state read-outs, actuator commands) is the ECO order: left leg (yaw, pitch,
roll, knee, ankle), right leg, right arm (shoulder pitch, roll, elbow), left arm. Pinocchio sorts sibling
joints of a URDF by name, so its arms come left first; never assume two models share an order.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from models.bruce_data import JOINT_NAMES


def permutation(source: Sequence[str], target: Sequence[str]) -> np.ndarray:
    """Index array idx with target_vector = source_vector[idx] (matching by joint name).

    Raises KeyError naming the joints of ``target`` missing from ``source``.
    """
    pos = {name: i for i, name in enumerate(source)}
    missing = [n for n in target if n not in pos]
    if missing:
        raise KeyError(f"joints {missing} are not in the source order {list(source)}")
    return np.array([pos[n] for n in target], dtype=int)


def mujoco_joint_names(model) -> list[str]:
    """Hinge/slide joint names of a MuJoCo model in qpos order (the free joint left out)."""
    import mujoco

    return [model.joint(j).name for j in range(model.njnt)
            if int(model.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))]


def mujoco_addresses(model, order: Sequence[str] = JOINT_NAMES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(qpos address, dof address, actuator index) of each joint of ``order`` in a MuJoCo model.

    ``qpos[qadr]``, ``qvel[vadr]`` read the joints in ``order``; ``ctrl[act[j]] = tau[j]`` commands them.
    Raises KeyError naming the joints missing from the model or from its actuators.
    """
    names = mujoco_joint_names(model)
    idx = permutation(names, order)
    hinge_ids = [j for j in range(model.njnt) if model.joint(j).name in names]
    joint_ids = [hinge_ids[i] for i in idx]
    act_of_joint = {int(model.actuator_trnid[a, 0]): a for a in range(model.nu)}
    unactuated = [model.joint(j).name for j in joint_ids if j not in act_of_joint]
    if unactuated:
        raise KeyError(f"joints {unactuated} have no actuator in the model")
    return (np.array([model.jnt_qposadr[j] for j in joint_ids]), np.array([model.jnt_dofadr[j] for j in joint_ids]),
            np.array([act_of_joint[j] for j in joint_ids]))


def pinocchio_joint_names(model) -> list[str]:
    """1-DoF joint names of a Pinocchio model in q order (universe and the free flyer left out)."""
    return [model.names[j] for j in range(1, model.njoints) if model.joints[j].nq == 1]


class JointOrder:
    """Maps between the model order and a Pinocchio model's order, by name."""

    def __init__(self, model_names: Sequence[str], pin_names: Sequence[str]):
        self.model_names = tuple(model_names)
        self.pin_names = tuple(pin_names)
        self.pin_from_model = permutation(self.model_names, self.pin_names)
        self.model_from_pin = permutation(self.pin_names, self.model_names)

    def to_pin(self, x_model: np.ndarray) -> np.ndarray:
        return np.asarray(x_model)[..., self.pin_from_model]

    def to_model(self, x_pin: np.ndarray) -> np.ndarray:
        return np.asarray(x_pin)[..., self.model_from_pin]
