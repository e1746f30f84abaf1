"""Settings of the MPC walker (planner, swing, QP, state machine), typed and validated."""

from __future__ import annotations

from dataclasses import dataclass, field

from eco_mpc.controllers.estimation import EstimatorConfig
from eco_mpc.controllers.walker.library_config import LibraryTrackingConfig
from models import bruce_data as bd
from planners.config import StepPlannerConfig
from planners.swing import SwingConfig
from wbc.config import JointFeedbackConfig, WBCConfig


def _in(owner: str, name: str, value: float, lo: float, hi: float) -> None:
    if not (lo <= value <= hi):
        raise ValueError(f"{owner}.{name}={value} is outside [{lo}, {hi}]")


def _planner_defaults() -> StepPlannerConfig:
    # The reference's Ts = 0.24 s (bounds 0.20-0.28) walks, but a slower cadence halves the swing work;
    # measured at 0.1 m/s: 6.3 W with the reference timing and 3.5 cm apex, 3.0 W with these (2 cm apex).
    return StepPlannerConfig(step_time=0.28, step_time_max=0.34)


def _swing_defaults() -> SwingConfig:
    # 1.5 cm of clearance on flat ground instead of 3.5 cm, apex at 0.13 s instead of 0.10 s: the knee
    # flexion of the swing is most of the knee's power (0.1 m/s: 3.0 W with a 2 cm apex at 0.10 s,
    # 2.4 W with these); raise it for rough terrain
    return SwingConfig(apex_height=0.015, apex_time=0.13)


GAITS = ("dcm", "library")


@dataclass
class WalkerConfig:
    """State machine BALANCE -> SHIFT -> WALK -> (STOPPING) -> BALANCE.

    estimator: the floating-base state estimator (``estimator.kind='oracle'`` is the privileged
        ablation that reads the simulator's ground truth).
    com_height: CoM height above the stance sole held while walking and standing (m); the planner's
        LIP uses the same height, so omega = sqrt(g / com_height).
    shift_time: double-support weight shift onto the first stance foot before the first step (s).
    dcm_filter: low-pass on the measured DCM per 1 kHz tick, xi <- a xi + (1 - a) xi_meas.
    replan_period: ticks between planner solves (10 = 100 Hz). The DCM diverges with the time constant
        1 / omega = 0.19 s, so 10 ms between solves is 5 % of it (an estimate error grows by
        exp(0.05) - 1 = 5 % before the next solve) and a 0.28 s step is re-planned 28 times; the
        swing curve is re-solved toward the new foothold at the same rate and sampled every tick.
    wbc_period: ticks between whole-body QP solves (1 = every tick, the project's 1 kHz WBC; 2 =
        500 Hz, the vendor controller's QP rate). With a period above 1 the QP's torques are held in
        between, and a change of the contact phase (a touchdown, a lift-off) is solved on its own
        tick; the estimator, the contact observer and the state machine still run every tick. A
        2 ms hold is 1 % of the DCM time constant and short against the 0.28 s step; 20 s at 0.1 and
        0.2 m/s (seed 0): 2.32 and 3.51 W, against 2.31 and 3.50 W with the QP every tick.
    command_filter: per-step blend of the velocity command, v <- (1 - a) v + a v_cmd.
    touchdown_min_fraction: a swing foot contact ends the step only after this fraction of the
        nominal step time (s / s), so that lift-off scuffs are not taken for touchdowns.
    late_touchdown_s: the step is forced to end this long after its planned end if no contact came.
    first_stance: 'r' (the left foot swings first) or 'l'.
    swing_curve: 'quintic' (power basis) or 'bezier' (Bernstein basis; the same curves for the same
        boundary data, with control points that bound the clearance).
    speed_gain: step-to-step integral gain on the forward velocity error (per step, dimensionless):
        the forward command handed to the planner is vx_cmd + b with b <- b + speed_gain (vx_cmd -
        vx_step), vx_step the CoM's mean velocity over the last step along the stance foot's heading.
        It removes the steady speed error that the swing legs' mass and the QP's CoP choices cause in
        the LIP's step sizes. The lateral channel is the path loop's (path_gain).
    speed_bias_max: bound on |b| (m/s).
    path_gain, path_integral_gain: k_p and k_i (per step, dimensionless) of the lateral path loop
        (eco_mpc.controllers.walker.path_loop): the planner's lateral command gets u = -(k_p e + k_i
        sum e) / Ts, e the cross-track offset of the ankles' midpoint from the commanded path (a line
        from the first touchdown along the commanded heading, moving sideways at vy_cmd), taken at
        each touchdown from the walker's own estimate. The feet land a few tenths of a degree off
        their planned yaw and the heading loop's proportional gain leaves that offset, so a lateral
        feedback in the stance foot's frame walks along the feet (60 s at 0.15 m/s, seeds 0-2: -0.40,
        +0.43 and -0.33 deg off the commanded heading, by the estimate and by the truth alike); on
        the path it does not. Poles: z^2 - (2 - k_p - k_i) z + (1 - k_p), a double pole at
        k_i = 2 - k_p - 2 sqrt(1 - k_p) (0.027 at k_p = 0.3); path_gain = 0 turns the loop off.
    path_correction_max: bound on |u| (m/s).
    gait: 'dcm' (the DCM planner's steps with quintic swing curves around a held posture) or
        'library' (the offline gait library's joint, CoM, attitude and swing references tracked under
        the same DCM foothold and timing feedback; see ``library`` and
        eco_mpc.controllers.walker.library_reference).
    library: the library mode's settings (used when gait = 'library').
    cmp_offset_gain: per-step low-pass gain (0: off) of the effective CMP offset d along the stance foot.
        The planner's LIP takes the CoP at the stance ankle; the DCM measured over each step says where it
        really was: p = (xi_end - xi_0 E) / (1 - E), E = exp(omega T), from xi_0 at cmp_fit_delay into the
        step to xi_end at its touchdown, T apart (planners.lip.effective_cop), and
        d <- d + gain (d_step - d), d_step the heading-frame x of
        p - p_ankle clipped to the foot's support [-COP_BACKWARD, COP_FORWARD] (models.bruce_data). The
        planner then plans about p_ankle + R(heading) [d, 0] and the swing ankle lands at the planned
        point - R(heading_1) [d, 0], so each step's DCM divergence is taken about the point it actually
        diverges from. Measured in the MuJoCo bench: d = -2 to -9 mm (behind the ankle), which speeds a
        forward walk and slows a backward one by d (E - 1) / T = 0.02-0.1 m/s.
    cmp_fit_delay: how long after a touchdown the fit starts (s): the weight moves onto the new foot and
        the impact settles first; a fit from the touchdown itself weighs that transient by E / (E - 1) =
        1.3 and read -15 mm at 0.3 m/s, where the planner needed about -4 mm (0.25 m/s instead of 0.30).
    swing_pitch_compensation: the swing ankle's touchdown height is raised by the drop of the foot's lowest
        contact point below a flat sole (ankle z - lowest point z - SOLE_DEPTH, from the kinematics at each
        re-plan), so that the lowest point and not a flat
        sole reaches the ground at the planned time; the swing foot's pitch lags by 2-4 deg (toe up
        forward, toe down backward), which otherwise puts the heel down early or the toe down early
        and lightly.
    land_at_planned_time: from the planned end of the step on, a swing foot whose lowest point is within
        the estimator's touchdown height of the stance foot's counts as landed without the force test (the
        force test rejects scuffs before the planned touchdown; after it, a foot resting on the ground
        with its toe unloaded would otherwise stay a swing foot while the DCM runs on, up to the late
        touchdown). The three apply to the DCM gait; the library gait keeps its own swing and timing.
    step_up_height: how far (m) above the stance foot's lowest point a swing foot may touch down on an
        unseen step up (0: only within the estimator's touchdown height, as on flat ground). Above the
        touchdown height the foot must also be held up: see ``touchdown_block``.
    touchdown_block: a swing foot whose ankle is this far (m) above its swing curve's reference is held
        up by the floor (the QP's swing task tracks to about a millimetre in the air: 3 mm at most in
        30 s of flat walking at -0.15, 0.1 and 0.2 m/s, seeds 0-2). Such a foot, up to step_up_height
        above the stance foot, takes the force test (or lands at the planned time) like a foot within
        the touchdown height; without it the late search drives a foot that has landed on a step
        further down, which lifts the robot by the leg until the forced touchdown.
    ground_slope_memory: the floor's slope is estimated from the footholds (planners.ground_slope: a
        least-squares plane through the feet's lowest contact points, from both feet at the end of the
        weight shift and at each touchdown whose foot the contact observer finds loaded, older pairs
        forgotten with lambda = 1 - 1 / memory per step); 0 takes the floor as level. The swing ankle
        then lands at the stance ankle's height plus the plane's rise to the landing point, and the
        touchdown height test (estimator.touchdown_height) measures from the plane (each foot's toe or
        heel, whichever is nearer the plane, not lower in z: a level foot on a slope along it touches
        with its uphill end only; by the lower z, seed 1 fell at 6.7 s walking down 3 deg): on a sideways
        slope of 3 deg the uphill foot lands 4-6 mm above the stance foot and, with a level floor
        assumed, failed the height test: it was pressed into the ground as a swing foot for 40-60 % of
        the step (12-17 N, the CoP 1.5-5 cm uphill of the stance ankle) until the late touchdown, 80 ms
        after the planned one (seed 0: 4 such steps and a fall at 2.6 s).
    ground_slope_max_deg: the steepest slope the estimate takes (deg); a foothold pair rising more
        steeply is a step edge and is left out. Both apply to the DCM gait, as the three above.
    slip_sigma: stance-slip detection (eco_mpc.controllers.walker.slip; 0 turns it off): a slip is
        declared when the base filter's horizontal velocity innovation exceeds slip_sigma times its
        predicted 1-sigma (dimensionless), and slip_noise_sigma times its measured 1-sigma (the median
        absolute innovation over windows of 100 tested ticks, standing before the walk included) on every tick for slip_min_duration (s), from slip_settle (s)
        after each touchdown on. Measured after the settle: at most 1.6 sigma on friction 1.0
        (0.2 and -0.15 m/s), 3.3-6 sigma at every step on friction 0.2, in spikes of a few ticks:
        one tick above 3 sigma (the default) finds it in the first step (0.29-0.32 s at 0.2 m/s),
        five in a row only after 1.6 s, too late at 0.2 m/s. The response (DCM gait only): the swing ankle then aims at the ground
        itself at the step's planned end (the swing's touchdown_depth becomes 0), where the horizontal
        curve has stopped, instead of touchdown_depth below it. An impact at tangential and normal
        speeds (v_t, v_n) needs impulses in the ratio v_t / v_n, inside the friction cone only if
        v_t <= mu v_n: aimed 2 mm below the ground, the foot meets it 13-37 ms early at v_t = 30-250
        mm/s and v_n = 60-100 mm/s (0.2 m/s, seed 0), which on friction 0.2 slides at every
        touchdown and falls at 1.9-2.0 s; aimed at the ground, it lands at v_t = 0. On a floor that holds
        (no detection) nothing changes: aiming at the ground there lands the feet while still up to
        the touchdown height above it and walks 5-10 % too fast forward and up to 60 % too fast
        backward (-0.24 m/s at -0.15 m/s, seed 1), so the 2 mm depth stays the default.
    heading_gain: the planner's yaw rate is yaw_rate_cmd + heading_gain (psi_ref - psi) / Ts, with psi_ref
        the integral of the commanded yaw rate and psi the stance foot's yaw (1/step), so that the feet's
        yaw tracking lag does not accumulate into a heading error.
    """

    planner: StepPlannerConfig = field(default_factory=_planner_defaults)
    swing: SwingConfig = field(default_factory=_swing_defaults)
    wbc: WBCConfig = field(default_factory=WBCConfig)
    feedback: JointFeedbackConfig = field(default_factory=JointFeedbackConfig)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    com_height: float = bd.VENDOR_WALKING_COM_HEIGHT
    shift_time: float = 0.5
    dcm_filter: float = 0.9
    replan_period: int = 10
    wbc_period: int = 1
    command_filter: float = 0.5
    touchdown_min_fraction: float = 0.5
    late_touchdown_s: float = 0.08
    first_stance: str = "r"
    swing_curve: str = "quintic"
    speed_gain: float = 0.3
    speed_bias_max: float = 0.15
    heading_gain: float = 0.5
    path_gain: float = 0.3
    path_integral_gain: float = 0.03
    path_correction_max: float = 0.1
    cmp_offset_gain: float = 0.3
    cmp_fit_delay: float = 0.06
    swing_pitch_compensation: bool = True
    land_at_planned_time: bool = True
    step_up_height: float = 0.03
    touchdown_block: float = 0.004
    ground_slope_memory: float = 4.0
    ground_slope_max_deg: float = 6.0
    slip_sigma: float = 3.0
    slip_min_duration: float = 0.001
    slip_settle: float = 0.06
    slip_noise_sigma: float = 5.0
    stand_com_offset_x: float = 0.0
    posture: str = "vendor_stance"
    gait: str = "dcm"
    library: LibraryTrackingConfig = field(default_factory=LibraryTrackingConfig)

    def __post_init__(self):
        o = "WalkerConfig"
        _in(o, "com_height", self.com_height, 0.25, 0.42)
        _in(o, "shift_time", self.shift_time, 0.05, 3.0)
        _in(o, "dcm_filter", self.dcm_filter, 0.0, 0.99)
        _in(o, "replan_period", self.replan_period, 1, 100)
        _in(o, "wbc_period", self.wbc_period, 1, 10)
        _in(o, "command_filter", self.command_filter, 0.01, 1.0)
        _in(o, "touchdown_min_fraction", self.touchdown_min_fraction, 0.0, 1.0)
        _in(o, "late_touchdown_s", self.late_touchdown_s, 0.0, 0.5)
        _in(o, "stand_com_offset_x", self.stand_com_offset_x, -0.05, 0.05)
        _in(o, "speed_gain", self.speed_gain, 0.0, 1.0)
        _in(o, "speed_bias_max", self.speed_bias_max, 0.0, 0.3)
        _in(o, "heading_gain", self.heading_gain, 0.0, 1.0)
        _in(o, "path_gain", self.path_gain, 0.0, 1.0)
        _in(o, "path_integral_gain", self.path_integral_gain, 0.0, 0.2)
        _in(o, "path_correction_max", self.path_correction_max, 0.0, 0.3)
        if self.path_integral_gain > 0.0 and self.path_gain == 0.0:
            # z^2 - (2 - k_i) z + 1: poles on the unit circle, an undamped oscillation of the offset
            raise ValueError(f"{o}.path_integral_gain={self.path_integral_gain} needs path_gain > 0 "
                             "(an integral-only path loop does not damp)")
        _in(o, "cmp_offset_gain", self.cmp_offset_gain, 0.0, 1.0)
        _in(o, "cmp_fit_delay", self.cmp_fit_delay, 0.0, 0.1)
        _in(o, "step_up_height", self.step_up_height, 0.0, 0.1)
        _in(o, "touchdown_block", self.touchdown_block, 0.001, 0.05)
        if self.ground_slope_memory != 0.0:
            _in(o, "ground_slope_memory", self.ground_slope_memory, 1.0, 100.0)
        _in(o, "ground_slope_max_deg", self.ground_slope_max_deg, 0.5, 30.0)
        _in(o, "slip_sigma", self.slip_sigma, 0.0, 20.0)
        _in(o, "slip_min_duration", self.slip_min_duration, 0.001, 0.1)
        _in(o, "slip_settle", self.slip_settle, 0.0, 0.2)
        _in(o, "slip_noise_sigma", self.slip_noise_sigma, 1.0, 20.0)
        for name in ("swing_pitch_compensation", "land_at_planned_time"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{o}.{name} must be true or false, got {getattr(self, name)!r}")
        if self.swing_curve not in ("quintic", "bezier"):
            raise ValueError(f"{o}.swing_curve must be 'quintic' or 'bezier', got {self.swing_curve!r}")
        if self.gait not in GAITS:
            raise ValueError(f"{o}.gait must be one of {GAITS}, got {self.gait!r}")
        if self.first_stance not in ("l", "r"):
            raise ValueError(f"{o}.first_stance must be 'l' or 'r', got {self.first_stance!r}")
        if abs(self.planner.z_com - self.com_height) > 1e-9:
            # one height for the LIP and the QP; keep them equal
            object.__setattr__(self, "planner", _with_z(self.planner, self.com_height))


def _with_z(planner: StepPlannerConfig, z: float) -> StepPlannerConfig:
    from dataclasses import replace

    return replace(planner, z_com=z)
