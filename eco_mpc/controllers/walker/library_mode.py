"""The parts of the MPC walker that its library gait mode replaces, built from one WalkerConfig."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from eco_mpc.controllers.walker.config import WalkerConfig
from eco_mpc.controllers.walker.library_reference import LibraryGaitSource
from eco_mpc.controllers.walker.library_swing import LibrarySwing
from models import bruce_data as bd
from planners.config import StepPlannerConfig
from wbc.config import WBCConfig


@dataclass
class LibraryParts:
    """source: the per-step references; planner: the DCM planner's settings with the library's nominal
    step time, foothold separation and LIP height; wbc: the QP settings with the library posture
    task's weight and gains and the CoM height weight; swing: the swing-ankle path; posture: (16,) the standing posture (the
    library's lift-off legs made symmetric, the configured posture's arms); speed_gain,
    speed_bias_max: the step-to-step speed feedback (WalkerConfig's unless the library config names
    its own)."""

    source: LibraryGaitSource
    planner: StepPlannerConfig
    wbc: WBCConfig
    swing: LibrarySwing
    posture: np.ndarray
    speed_gain: float
    speed_bias_max: float


def library_parts(cfg: WalkerConfig) -> LibraryParts | None:
    """The library mode's parts for ``cfg`` (None when cfg.gait is 'dcm')."""
    if cfg.gait != "library":
        return None
    lib = cfg.library
    source = LibraryGaitSource(lib)
    changes = {k: v for k, v in (("w_posture", lib.posture_weight), ("posture_kp", lib.posture_kp),
                                 ("posture_kd", lib.posture_kd), ("w_com_z", lib.com_z_weight)) if v is not None}
    for gains, value in (("base_kp", lib.roll_kp), ("base_kd", lib.roll_kd)):
        if value is not None:   # roll only: pitch and yaw keep the QP's gains
            changes[gains] = (float(value), *getattr(cfg.wbc, gains)[1:])
    if lib.friction_pyramid is not None:
        changes["friction_pyramid"] = lib.friction_pyramid
    wbc = replace(cfg.wbc, **changes)
    # double support keeps the one weight (wbc.w_posture); single support weights the legs apart
    source.set_posture_weights(wbc.w_posture, wbc.w_posture if lib.stance_posture_weight is None
                               else lib.stance_posture_weight)
    posture = bd.POSES[cfg.posture].copy()
    posture[:bd.N_LEG] = source.table.standing_posture()
    return LibraryParts(source, source.planner_config(cfg.planner), wbc, LibrarySwing(source, cfg.swing), posture,
                        cfg.speed_gain if lib.speed_gain is None else lib.speed_gain,
                        cfg.speed_bias_max if lib.speed_bias_max is None else lib.speed_bias_max)


__all__ = ["LibraryParts", "library_parts"]
