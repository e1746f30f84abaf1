"""Load BRUCE (or a user's own URDF/MJCF) into MuJoCo and Pinocchio, with clear errors."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from models import bruce_data as bd

ASSETS = Path(__file__).resolve().parent / "assets"
MJCF_PATH = ASSETS / "bruce.xml"
URDF_PATH = ASSETS / "bruce.urdf"


class ModelLoadError(ValueError):
    """A model file could not be read or does not describe a usable robot."""


def _check_file(path: Path, kind: str) -> str:
    if not path.exists():
        raise FileNotFoundError(f"{kind} file not found: {path}")
    if path.is_dir():
        raise ModelLoadError(f"{kind} path is a directory, not a file: {path}")
    text = path.read_text(errors="replace")
    if not text.strip():
        raise ModelLoadError(f"{kind} file is empty: {path}")
    return text


def load_mujoco(path: str | os.PathLike | None = None, require_bruce_joints: bool = True):
    """MuJoCo model of BRUCE (default: the generated models/assets/bruce.xml) or of the MJCF at ``path``.

    With ``require_bruce_joints`` the model must have a free joint and every joint of
    ``models.JOINT_NAMES``; the error lists what is missing.
    """
    import mujoco

    p = MJCF_PATH if path is None else Path(path)
    _check_file(p, "MJCF")
    try:
        model = mujoco.MjModel.from_xml_path(str(p))
    except ValueError as exc:
        raise ModelLoadError(f"malformed MJCF {p}: {exc}") from exc
    if require_bruce_joints:
        from models.joint_order import mujoco_joint_names

        names = mujoco_joint_names(model)
        missing = [n for n in bd.JOINT_NAMES if n not in names]
        if missing:
            raise ModelLoadError(f"MJCF {p} lacks BRUCE joints {missing}")
        if int(model.jnt_type[0]) != int(mujoco.mjtJoint.mjJNT_FREE):
            raise ModelLoadError(f"MJCF {p}: the first joint must be a free joint (floating base)")
    return model


def load_pinocchio(path: str | os.PathLike | None = None, require_bruce_joints: bool = True):
    """Pinocchio model with a free-flyer root (default: models/assets/bruce.urdf).

    Joint armature is set from the figures for the default model, so that the mass matrix equals
    MuJoCo's. A user URDF keeps zero armature unless ``model.armature`` is set afterwards.
    """
    import pinocchio as pin

    p = URDF_PATH if path is None else Path(path)
    text = _check_file(p, "URDF")
    try:
        model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer())
    except (ValueError, RuntimeError) as exc:
        raise ModelLoadError(f"malformed URDF {p}: {exc}") from exc
    from models.joint_order import pinocchio_joint_names

    names = pinocchio_joint_names(model)
    if require_bruce_joints:
        missing = [n for n in bd.JOINT_NAMES if n not in names]
        if missing:
            raise ModelLoadError(f"URDF {p} lacks BRUCE joints {missing}")
        missing_frames = [f for f in bd.CONTACT_POINTS if not model.existFrame(f)]
        if missing_frames:
            raise ModelLoadError(f"URDF {p} lacks the contact frames {missing_frames}")
    if path is None:
        armature = {j.name: j.armature for j in bd.JOINTS}
        arm = np.zeros(model.nv)
        for name in names:
            jid = model.getJointId(name)
            arm[model.joints[jid].idx_v] = armature[name]
        model.armature = arm
    return model


def ground_base_height(model, data, point_geoms) -> float:
    """Base height (m) at which the lowest of the contact spheres ``point_geoms`` just touches the floor,
    for the joints and base orientation already in ``data.qpos`` (the bench's rule; sets qpos[2] = 0 and
    runs the kinematics)."""
    import mujoco

    data.qpos[2] = 0.0
    mujoco.mj_kinematics(model, data)
    lowest = min(data.geom_xpos[g][2] for g in point_geoms)
    return float(-lowest + bd.CONTACT_SPHERE_RADIUS)


def write_assets() -> None:
    """Regenerate models/assets/bruce.xml and bruce.urdf from the figures."""
    from models.mjcf import build_mjcf, standing_qpos
    from models.urdf import build_urdf

    ASSETS.mkdir(exist_ok=True)
    MJCF_PATH.write_text(build_mjcf(standing_qpos()))
    URDF_PATH.write_text(build_urdf())
