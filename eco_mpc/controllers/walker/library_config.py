"""Settings of the walker's library gait mode (``WalkerConfig.gait = 'library'``), typed and validated."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class LibraryTrackingConfig:
    """How the MPC walker tracks the offline gait library (planners.gait.library).

    directory: gait library directory; None is the library stored in the package.
    posture_weight: weight of the posture task while the library's joint references (with their rate
        and acceleration feed-forward) are its target (double support, and the swing leg's rows in
        single support); None keeps WBCConfig.w_posture (0.01). The stance leg's time-indexed sweep
        sets the walking pace against the DCM feedback when it weighs as much as the CoM: at 0.2 m/s
        (seed 2) weight 1 walked at 0.108 m/s, weight 0.1 at 0.149 (0.189 with the speed feedback
        below); weight 0.01 walks but at 3.1-3.8 W at 0.1 m/s.
    stance_posture_weight: the stance leg's rows in single support (its joints are set by the CoM and
        the foot, so a strong posture there fights the CoM task); None: posture_weight. With the
        roll gains below, 0.15 (or 0.2 with com_z_weight 1) lowers the power at 0.1 m/s (seeds 0-2,
        20 s: 1.96-2.03 W, or 1.78-1.91 W, against 2.04-2.08 W) but the sweep then holds back the pace
        at 0.2 m/s (seed 1: 0.171, or 0.158 m/s, outside 10 %), so the default keeps one weight.
    posture_kp, posture_kd: that task's gains (1/s^2, 1/s); None keeps WBCConfig's.
    track_base_attitude: the base roll and pitch references come from the gait (else level).
    track_com_height: the CoM height profile above the stance ankle comes from the gait (else the
        walker's constant com_height, held at the library's mean).
    foot_separation: the planner's nominal lateral distance between footholds (m); None takes the
        library's mean step width.
    com_height: the LIP height of the planner and the standing CoM height (m); None takes the
        library's mean CoM height above the sole.
    step_time: the planner's nominal step time (s); None takes the library's single-support time T_ss
        (0.40 s). The library step is time-scaled onto the walker's step either way (its phase
        indexes it). Default 0.28 s, the DCM walker's: without the library's 0.12 s double support,
        0.40 s single supports fell within 2-5 s in every trial at 0.1 m/s (and 0.32 s within 5 s),
        because the line feet give no lateral CoP authority and the lateral DCM grows by
        exp(omega T) = 7 per step between footholds.
    com_z_weight: the QP's CoM height weight in library mode (WBCConfig.w_com_z, 100 by default;
        None keeps it): with the straight library knee a stiff height task amplifies the estimator's
        height noise through a near-singular knee (measured at 0.1 m/s, seed 0, posture weight 1:
        2.47 W at 100, 2.19 W at 10). Lower still trades 0.2 m/s for 0.1 m/s (with the roll gains
        below, 20 s): 3 gives 1.98-2.01 W at 0.1 m/s (seeds 0-2) but fell at 0.2 m/s (seed 0); 1
        gives 1.94-1.96 W but walks 0.174 m/s at 0.2 m/s (seed 1).
    friction_pyramid: the QP's friction pyramid in library mode (None keeps WBCConfig's, 'inscribed'):
        'square', the one the gait optimiser plans the library's references with
        (planners/gait/problem.py), so that the tracked forces stay feasible. With the inscribed one
        the library walked 0.171 and 0.175 m/s at 0.2 m/s (seeds 1 and 2, 20 s), 4 of 10 energy-bench
        runs more than 10 % slow.
    roll_kp, roll_kd: the base orientation task's roll gains in library mode (1/s^2, 1/s; None keeps
        WBCConfig's base_kp[0], base_kd[0]: 1000 and 50); pitch and yaw keep theirs. The straight
        library knee leaves the lateral balance to the hip rolls, and a stiff roll task turns every
        touchdown's lateral weight transfer into hip-roll work: at 0.1 m/s (seed 0, 20 s) 2.64 W with
        1000 and 50, 2.04 W with 300 and 70 (the roll overdamped, zeta = 70 / (2 sqrt 300) = 2.0); the
        hip rolls' share fell from 1.03 to 0.70 W and the knees' from 0.73 to 0.51 W. Softer still
        walks but no better (200 and 70: 2.06 W), stiffer fell (400 and 70 at seed 1), and softening
        the pitch too costs speed and power at 0.2 m/s (300 and 70 on both: 3.11 W, pitch kept: 2.82 W).
    step_time_margin: the planner's step-time bounds around the nominal step time T:
        [T - margin, T + margin] (s).
    select_by: 'step_length' (a step tracks the gait of the step length it takes at the library's
        cadence) or 'speed' (the gait of the commanded speed, whatever its step length).
    speed_gain, speed_bias_max: the walker's step-to-step speed feedback in library mode (see
        WalkerConfig; None keeps its values, 0.3 and 0.15 m/s): the library posture's pace needs the
        larger correction.
    rise_time: the walker stands this long after its start (s) before the first weight shift, rising
        from the start pose's crouch to the library's height.
    speed_resolution: gaits are blended at speeds rounded to this step (m/s), so that the blend is
        built once per speed and not every step.
    """

    directory: str | None = None
    posture_weight: float | None = 0.1
    stance_posture_weight: float | None = None
    speed_gain: float | None = 0.5
    speed_bias_max: float | None = 0.3
    posture_kp: float | None = None
    posture_kd: float | None = None
    track_base_attitude: bool = True
    track_com_height: bool = True
    foot_separation: float | None = None
    com_height: float | None = None
    step_time: float | None = 0.28
    com_z_weight: float | None = 10.0
    roll_kp: float | None = 300.0
    roll_kd: float | None = 70.0
    friction_pyramid: str | None = "square"
    step_time_margin: float = 0.06
    select_by: str = "step_length"
    rise_time: float = 1.0
    speed_resolution: float = 0.005

    def __post_init__(self):
        o = "LibraryTrackingConfig"
        for name, lo, hi in (("posture_weight", 0.0, 1e6), ("stance_posture_weight", 0.0, 1e6),
                             ("speed_gain", 0.0, 1.0), ("speed_bias_max", 0.0, 0.3), ("posture_kp", 0.0, 1e5),
                             ("posture_kd", 0.0, 1e5),
                             ("foot_separation", 0.0, 0.3), ("com_height", 0.25, 0.45),
                             ("step_time", 0.15, 0.8), ("com_z_weight", 0.0, 1e6),
                             ("roll_kp", 0.0, 1e5), ("roll_kd", 0.0, 1e5)):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and lo <= v <= hi):
                raise ValueError(f"{o}.{name}={v} is outside [{lo}, {hi}]")
        if self.friction_pyramid not in (None, "inscribed", "square"):
            raise ValueError(f"{o}.friction_pyramid must be 'inscribed', 'square' or None, got {self.friction_pyramid!r}")
        if self.select_by not in ("step_length", "speed"):
            raise ValueError(f"{o}.select_by must be 'step_length' or 'speed', got {self.select_by!r}")
        if not (0.0 <= self.step_time_margin <= 0.2):
            raise ValueError(f"{o}.step_time_margin={self.step_time_margin} is outside [0, 0.2]")
        if not (0.0 <= self.rise_time <= 5.0):
            raise ValueError(f"{o}.rise_time={self.rise_time} is outside [0, 5]")
        if not (1e-4 <= self.speed_resolution <= 0.05):
            raise ValueError(f"{o}.speed_resolution={self.speed_resolution} is outside [0.0001, 0.05]")
