"""The MPC walker: a BALANCE -> SHIFT -> WALK -> STOPPING state machine over the DCM step-timing
planner (planners.DCMStepPlanner), quintic swing curves and the whole-body QP (wbc).

Each 1 kHz tick it reads only the robot's sensors (encoders, IMU, motor torques), estimates the
floating base with :class:`eco_mpc.controllers.estimation.BaseStateEstimator` (IMU + stance-leg
kinematics in a Kalman filter; stance from the gait phase, touchdown from the estimated foot force),
then the CoM and the DCM xi = c + cdot / omega on the Pinocchio model, re-plans the next footholds and the current step's duration every
``replan_period`` ticks, re-solves the swing curve toward the moving foothold, and asks the QP for
torques every ``wbc_period`` ticks and on each change of the contact phase (holding them between).
While walking the CoP is taken at the stance ankle, so the CoM feed-forward is the LIP's
cddot_xy = omega^2 (c_xy - p_stance); the CoM xy is only damped, since stepping controls it.
The floor is a plane whose slope comes from the footholds (planners.ground_slope, WalkerConfig
ground_slope_memory): the swing ankle lands at the plane's height and the touchdown height test
measures from it. The planner itself plans about the step's effective CMP, the stance ankle shifted
along the foot by the offset that the measured DCM motion of the past steps shows
(WalkerConfig.cmp_offset_gain); the swing ankle's landing height allows for the swing foot's pitch,
and a foot that is down at the planned touchdown time counts as landed
(WalkerConfig.swing_pitch_compensation, land_at_planned_time).
A stance foot that slides shows in the base filter's velocity innovation (leg odometry against the
IMU); once one is seen the swing ankle aims at the ground at the planned end of each step, where it
has stopped moving sideways (WalkerConfig.slip_sigma).

With ``gait = 'library'`` the same machine tracks the offline gait library: its step timing, foothold
separation and CoM height set the planner's nominal settings, and each single-support tick's posture,
CoM height, base attitude and swing path come from eco_mpc.controllers.walker.library_reference (see
library_mode for the parts it replaces).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import replace
from pathlib import Path
from types import MappingProxyType

import numpy as np

from eco_mpc.actuator import ActuatorCommand
from eco_mpc.walk_checks import check_command
from eco_mpc.controllers.estimation import BaseStateEstimator, MomentumObserver, foot_force
from eco_mpc.controllers.walker.blend import min_jerk
from eco_mpc.controllers.walker.config import WalkerConfig
from eco_mpc.controllers.walker.library_mode import library_parts
from eco_mpc.controllers.walker.path_loop import PathLoop
from eco_mpc.controllers.walker.slip import StanceSlipDetector
from eco_mpc.controllers.wbc_command import wbc_command
from models import bruce_data as bd
from models.pinocchio_robot import PinocchioRobot
from models.rotations import rot_z, yaw_of_matrix
from planners.footstep_planner import DCMStepPlanner
from planners.ground_slope import GroundSlope
from planners.lip import effective_cop
from planners.swing import BezierSwing, QuinticSwing
from wbc.controller import WholeBodyController
from wbc.feedback import JointFeedback
from wbc.targets import SwingTarget, WBCTargets
from wbc.timing import TickTimer

BALANCE, SHIFT, WALK = "balance", "shift", "walk"
OBSERVER_LEAD_S = 0.04  # s, the contact observer's start before the touchdown window (4 time constants)
_POINTS = {"l": slice(0, 2), "r": slice(2, 4)}
#: the contact flags (models.CONTACT_POINTS order) of single stance on each foot
_STANCE_CONTACT = {side: np.isin(np.arange(4), np.arange(4)[pts]) for side, pts in _POINTS.items()}
#: the feet planted by the gait phase (read-only: returned by MPCWalker._stance_feet every tick)
_STANCE_FEET = {side: MappingProxyType({"l": side == "l", "r": side == "r"}) for side in "lr"}
_BOTH_FEET = MappingProxyType({"l": True, "r": True})


def _other(side: str) -> str:
    return "l" if side == "r" else "r"


class MPCWalker:
    """Model-based walking controller for BRUCE (controller protocol: reset, step, config, stats)."""

    name = "mpc"
    start_pose = "vendor_stance"

    def __init__(self, config: WalkerConfig | None = None, urdf_path=None):
        self.cfg = cfg = config or WalkerConfig()
        self.robot = PinocchioRobot(urdf_path)
        # the library gait mode's reference source, planner, QP and swing settings (None: the DCM gait)
        lib = self.library = library_parts(cfg)
        self.wbc = WholeBodyController(self.robot, lib.wbc if lib else cfg.wbc)
        self.feedback = JointFeedback(cfg.feedback)
        self.estimator = BaseStateEstimator(self.robot, cfg.estimator)
        self.observer = MomentumObserver(self.robot, cfg.estimator.observer_gain)
        # the ablation that reads the simulator's state instead of the sensors says so
        self.privileged = self.estimator.oracle
        self.planner = DCMStepPlanner(lib.planner if lib else cfg.planner)
        if lib is not None:
            self.swing_curve = lib.swing
        else:
            self.swing_curve = (BezierSwing if cfg.swing_curve == "bezier" else QuinticSwing)(cfg.swing)
        self.omega = self.planner.config.omega
        self.step_time, self.com_height = self.planner.config.step_time, self.planner.config.z_com
        # the library gait stands taller than the start pose: it rises on both feet before the first step
        self.rise_time = cfg.library.rise_time if lib else 0.0
        self.speed_gain, self.speed_bias_max = (lib.speed_gain, lib.speed_bias_max) if lib else (
            cfg.speed_gain, cfg.speed_bias_max)
        self.posture = bd.POSES[cfg.posture].copy() if lib is None else lib.posture
        self.path = PathLoop(cfg.path_gain, cfg.path_integral_gain, cfg.path_correction_max, self.step_time)
        # the DCM gait's corrections of the LIP's contact model (the library gait keeps its own)
        self.cmp_offset_gain = cfg.cmp_offset_gain if lib is None else 0.0
        self.pitch_compensation = cfg.swing_pitch_compensation and lib is None
        self.land_at_planned_time = cfg.land_at_planned_time and lib is None
        # the floor's slope from the footholds (None: the floor is taken as level, a plane through the
        # stance foot): the swing foot's landing height and the touchdown height test follow it
        self.ground = (GroundSlope(cfg.ground_slope_memory, cfg.ground_slope_max_deg)
                       if cfg.ground_slope_memory > 0.0 and lib is None else None)
        # stance-slip detection and its response, the landing aimed at the ground (WalkerConfig.slip_sigma)
        self.slip = (StanceSlipDetector(cfg.slip_sigma, cfg.slip_min_duration, cfg.slip_settle,
                                        noise_sigma=cfg.slip_noise_sigma)
                     if lib is None and cfg.slip_sigma > 0.0 else None)
        self._swing_config = self.swing_curve.config if self.slip is not None else None
        self.slip_detected_s = None
        kin = self.wbc.kin
        self._ankle = {s: kin.frame_id(f"ankle_{s}") for s in "lr"}
        self._sole = {s: kin.frame_id(f"sole_{s}") for s in "lr"}
        self._leg_cols = {"l": kin.v_index[0:5], "r": kin.v_index[5:10]}
        self._leg_joints = {"l": slice(0, 5), "r": slice(5, 10)}
        self._point_rows = {"l": slice(0, 6), "r": slice(6, 12)}
        self.command = np.zeros(3)
        self.command_target = np.zeros(3)
        self.walk_requested = False
        self.stop_requested = False
        self.tick_timer = TickTimer()
        self.reset_counters()

    # ---- protocol ---------------------------------------------------------------------------
    def set_command(self, vx: float, vy: float = 0.0, yaw_rate: float = 0.0, stop: bool = False) -> None:
        """Velocity command in the heading frame (m/s, m/s, rad/s); ``stop`` returns to standing."""
        check_command(vx, vy, yaw_rate)
        if stop:
            self.stop_requested = True
            self.command_target = np.zeros(3)
        else:
            self.stop_requested = False
            self.walk_requested = True
            self.command_target = np.array([vx, vy, yaw_rate], dtype=float)

    def reset_counters(self) -> None:
        self.steps = 0
        self.forced_touchdowns = 0
        self.rejected_estimates = 0
        self.planned_footsteps: list[dict] = []
        self.actual_footsteps: list[dict] = []
        self.mode_log: list[tuple[float, str]] = []

    def reset(self, state) -> None:
        self.reset_counters()
        self.wbc.reset_stats()
        self.planner.reset()
        self.tick_timer.reset()
        if self.ground is not None:
            self.ground.reset()
        self.mode = BALANCE
        self.mode_log.append((state.t, BALANCE))
        self.command = np.zeros(3)
        self.speed_bias = np.zeros(2)
        self.cmp_offset = 0.0
        self.heading_ref = 0.0
        self._tick = 0
        self._sol = None
        self._wbc_contact = None
        self._joint_acc = None
        self._t_last = self._t_reset = state.t
        q, v = self.estimator.reset(state, self.wbc.kin)
        self.observer.reset()
        self._observer_step = None
        self.slip_detected_s = None
        if self.slip is not None:
            self.slip.reset()
            self.swing_curve.config = self._swing_config
        self._estimate(q, v, state)
        self.xi = self.dcm_meas.copy()
        self.feedback.reset(state.q, state.qdot)
        self._yaw_ref = float(np.mean([self.foot_yaw["l"], self.foot_yaw["r"]]))
        self.plan = None

    def config(self) -> dict:
        from eco_mpc.provenance import to_jsonable

        return {"type": "mpc_walker", **to_jsonable(self.cfg)}

    def stats(self) -> dict:
        w = self.wbc.stats()
        def ms(d: dict) -> dict:
            return {k.replace("_us", ""): (v * 1e-3 if k.endswith("_us") and v is not None else v)
                    for k, v in d.items()}

        return {"steps": self.steps, "qp_failures": w["qp_failures"], "wbc_solver": w["solver"],
                "wbc_tick_ms": ms(w["step_time"]), "qp_solve_ms": ms(w["solve_time"]),
                "controller_tick_ms": ms(self.tick_timer.summary()),
                "planner_failures": self.planner.stats.n_failures, "forced_touchdowns": self.forced_touchdowns,
                "rejected_estimates": self.rejected_estimates,
                "speed_bias_mps": self.speed_bias.tolist(),
                "path_offset_m": self.path.offset, "path_correction_mps": self.path.correction,
                "cmp_offset_m": float(self.cmp_offset),
                # the floor slope estimated from the footholds, along world x and y (deg)
                "ground_slope_deg": list(self.ground.slope_deg) if self.ground is not None else None,
                # when a stance-foot slip was detected (s; None: never), see WalkerConfig.slip_sigma
                "slip_detected_s": self.slip_detected_s,
                # the LIP height the planner ran with (the library gait sets its own), for the viewer's DCM
                "lip_height_m": float(self.com_height)}

    # ---- estimation -------------------------------------------------------------------------
    def _estimate(self, q: np.ndarray, v: np.ndarray, sensors) -> None:
        """CoM, CoM velocity, ankles, foot yaws, the measured DCM and the contact observer at (q, v).

        They come from the whole-body QP's kinematics, updated here once for the tick: the QP then
        finds it current at the same (q, v) and does not evaluate the model again.
        """
        kin = self.wbc.kin
        kin.update(q, v)
        self.com = kin.com.copy()
        self.vcom = kin.vcom.copy()
        # the ankles and foot yaws are read at step changes only: taken from this update on first use
        self._ankle_now = self._foot_yaw_now = None
        self._frames_update = kin.updates
        # xi = c + cdot / omega on the xy floats (the same operations as on the arrays, fewer calls)
        (cx, cy, _), (vx, vy, _) = self.com.tolist(), self.vcom.tolist()
        self.dcm_meas = np.array([cx + vx / self.omega, cy + vy / self.omega])
        if not self.privileged and self._observing(sensors.t):
            self.observer.update(q, v, kin.M, kin.h, sensors.tau)

    @property
    def ankle(self) -> dict:
        """{'l', 'r'}: ankle frame positions (world, m) at this tick's kinematics update."""
        if self._ankle_now is None:
            kin = self._tick_kinematics()
            self._ankle_now = {s: kin.frame_views(self._ankle[s])[0].copy() for s in "lr"}
        return self._ankle_now

    @property
    def foot_yaw(self) -> dict:
        """{'l', 'r'}: sole frame yaws (rad) at this tick's kinematics update."""
        if self._foot_yaw_now is None:
            kin = self._tick_kinematics()
            self._foot_yaw_now = {s: yaw_of_matrix(kin.frame_views(self._sole[s])[1]) for s in "lr"}
        return self._foot_yaw_now

    def _tick_kinematics(self):
        """The kinematics, checked to be at this tick's update (the one _estimate made)."""
        kin = self.wbc.kin
        if kin.updates != self._frames_update:
            raise RuntimeError("the walker's kinematics were updated after its estimate: ankle and foot yaw "
                               "would be read at another state")
        return kin

    # ---- one tick ---------------------------------------------------------------------------
    def estimated_state(self) -> dict:
        """The base state the walker believes (world frame), for the bench's estimation-error meter."""
        return self.estimator.estimate()

    def _stance_feet(self) -> dict:
        """Feet planted by the gait phase: both outside single support, the stance foot while walking."""
        return _STANCE_FEET[self.stance] if self.mode == WALK else _BOTH_FEET

    def _observing(self, t: float) -> bool:
        """The contact observer runs from OBSERVER_LEAD_S before a step's touchdown window opens
        (its first tick restarts it; it settles in a few 1 / observer_gain), so it costs nothing
        while no touchdown can be taken."""
        if self.mode != WALK:
            return False
        t_open = self.t_step + self.cfg.touchdown_min_fraction * self.step_time
        if t < t_open - OBSERVER_LEAD_S:
            self._observer_step = None
            return False
        if self._observer_step != self.t_step:
            self._observer_step = self.t_step
            self.observer.reset()
        return True

    def _landed(self, state, side: str) -> bool:
        """Has the swinging foot touched down? Its lowest point is within the estimator's touchdown
        height of the stance foot's (encoder kinematics), or it is held up on a step (:meth:`_held_up`),
        and the estimated normal force under it (from the leg's measured torques and the expected
        accelerations) exceeds the touchdown force. The oracle ablation reads the simulator's contact
        flags instead."""
        if self.privileged:
            return bool(state.truth.contact[_POINTS[side]].any())
        est = self.cfg.estimator
        low = self._lowest_points(on_plane=True)
        swing_low, stance_low = low[side], low[_other(side)]
        # the height above the floor plane through the stance foot's lowest point (level without a slope)
        self.swing_height = swing_low[2] - stance_low[2] - self._rise(stance_low, swing_low)
        if self.swing_height > est.touchdown_height and not self._held_up(state.t):
            return False  # still in the air by the kinematics: the force estimate is not needed
        if self.land_at_planned_time and state.t - self.t_step >= self.plan.step_duration:
            return True  # down at the planned time: a toe resting on the floor carries too little to feel
        return self._foot_loaded(side)

    def _foot_loaded(self, side: str) -> bool:
        """Does the contact observer's estimated normal force under that foot exceed the touchdown
        force (sets swing_force_z)?"""
        kin = self.wbc.kin
        self.swing_force_z = float(foot_force(kin, self.observer.r, self._point_rows[side], self._leg_cols[side])[2])
        return self.swing_force_z > self.cfg.estimator.touchdown_force

    def _lowest_points(self, on_plane: bool = False) -> dict:
        """{'l', 'r'}: [x, y, z] (world, m) of each foot's lower contact point (toe or heel) at this
        tick's kinematics (models.CONTACT_POINTS order: toe_l, heel_l, toe_r, heel_r). ``on_plane``:
        lower above the estimated floor plane (z - s . xy) instead of lower in z; on a slope along the
        foot a level foot's two ends are equally low in z and only the uphill one is down."""
        tl, hl, tr, hr = self.wbc.kin.contact_pos.tolist()
        gx, gy = self.ground.gradient.tolist() if on_plane and self.ground is not None else (0.0, 0.0)

        def lower(a: list, b: list) -> list:
            return a if a[2] - gx * a[0] - gy * a[1] <= b[2] - gx * b[0] - gy * b[1] else b

        return {"l": lower(tl, hl), "r": lower(tr, hr)}

    def _rise(self, xy_from, xy_to) -> float:
        """The estimated floor's rise (m) from xy_from to xy_to (0 with the slope estimate off)."""
        return 0.0 if self.ground is None else self.ground.rise(xy_from, xy_to)

    def _observe_ground(self, state, landed: str, planted: bool = False) -> None:
        """One ground-slope observation at this tick: the lowest points of both feet, both on the floor.
        The ``landed`` foot counts only when ``planted`` (double support) or when it carries weight: by
        the contact observer's force estimate (it runs through every touchdown window), or in the
        privileged ablation by the simulator's contact flags. A foot set down in the air at its planned
        time would read the floor as level there, so it is not taken."""
        if self.ground is None:
            return
        if not planted:
            loaded = (state.truth.contact[_POINTS[landed]].any() if self.privileged
                      else self._foot_loaded(landed))
            if not loaded:
                return
        # lower in z, not above the estimated plane: the choice must not depend on the estimate it feeds
        low = self._lowest_points()
        self.ground.observe(low[_other(landed)], low[landed])

    def _held_up(self, t: float) -> bool:
        """Is the swing foot resting on a floor higher than the stance foot's (an unseen step up)? Its
        lowest point is at most ``step_up_height`` above the stance foot's, and its ankle is at least
        ``touchdown_block`` above the swing curve's reference z_ref(t): in the air the swing task
        tracks the reference, so a foot that stays above it is held up, not decelerating."""
        cfg = self.cfg
        if self.swing_height > cfg.step_up_height:
            return False
        z_ref = float(self.swing_curve.sample(t)[0][2])
        return float(self.ankle[self.swing][2]) - z_ref >= cfg.touchdown_block

    def step(self, state, t: float) -> ActuatorCommand:
        t0 = time.perf_counter()
        # the model is evaluated once, at the predicted base state; the filter then corrects from it
        q, v = self.estimator.predict(state, self._joint_acc)
        self._estimate(q, v, state)
        self.estimator.correct(self.wbc.kin, v, self._stance_feet())
        if self.slip is not None and not self.slip.detected:
            # tested while walking; standing before it, the innovation's spread is measured (from
            # the settle after the mode's start instead of a touchdown's)
            kf = self.estimator.kf
            walking = self.mode == WALK
            tau = t - (self.t_step if walking else self.mode_log[-1][0])
            if self.slip.update(tau, kf.velocity_innovation, kf.velocity_innovation_std, walking=walking):
                self._on_slip(t)
        a = self.cfg.dcm_filter
        dx, dy = self.dcm_meas.tolist()
        if math.isfinite(dx) and math.isfinite(dy):
            x0, x1 = self.xi.tolist()
            self.xi = np.array([a * x0 + (1.0 - a) * dx, a * x1 + (1.0 - a) * dy])
        if self.mode == WALK:
            self.heading_ref += self.command[2] * (t - self._t_last)
        self._t_last = t
        if self.mode == BALANCE:
            targets = self._balance(state, t)
        elif self.mode == SHIFT:
            targets = self._shift(state, t)
        else:
            targets = self._walk(state, t)
        # the QP runs every wbc_period ticks and on a change of the contact phase; between solves
        # its torques are held (the joint feedback, if on, still follows every tick)
        contact = targets.contact.tolist()
        if self._sol is None or self._tick % self.cfg.wbc_period == 0 or contact != self._wbc_contact:
            self._sol = self.wbc.solve(q, v, targets)
            self._wbc_contact = contact
        self._joint_acc = self._sol.qddot  # the joint filter's input next tick
        cmd = wbc_command(self._sol, state.q, state.qdot, self.feedback)
        self._tick += 1
        self.tick_timer.record(time.perf_counter() - t0)
        return cmd

    def _on_slip(self, t: float) -> None:
        """The stance foot slid: from now on the swing ankle aims at the ground at the planned end of
        each step, where its horizontal motion has stopped (WalkerConfig.slip_sigma). The swing
        re-reads its settings at each re-solve, so the step under way lands that way too."""
        self.slip_detected_s = float(t)
        self.swing_curve.config = replace(self._swing_config, touchdown_depth=0.0)

    def _set_mode(self, mode: str, t: float) -> None:
        self.mode = mode
        self.mode_log.append((t, mode))

    def _ground_z(self) -> float:
        return float(min(self.ankle["l"][2], self.ankle["r"][2]) - bd.SOLE_DEPTH)

    def _base_rot(self, yaw: float) -> np.ndarray:
        return rot_z(yaw)

    def _double_stance_targets(self, com_xy, com_vel_xy, com_acc_xy) -> WBCTargets:
        z = self._ground_z() + self.com_height
        return WBCTargets(
            contact=np.ones(4, dtype=bool),
            com=np.array([com_xy[0], com_xy[1], z]),
            com_vel=np.array([com_vel_xy[0], com_vel_xy[1], 0.0]),
            com_acc=np.array([com_acc_xy[0], com_acc_xy[1], 0.0]),
            base_rot=self._base_rot(self._yaw_ref), posture=self.posture)

    def _balance(self, state, t: float) -> WBCTargets:
        mid = 0.5 * (self.ankle["l"][:2] + self.ankle["r"][:2])
        mid = mid + rot_z(self._yaw_ref)[:2, :2] @ np.array([self.cfg.stand_com_offset_x, 0.0])
        if self.walk_requested and not self.stop_requested and t - self._t_reset >= self.rise_time:
            self._start_shift(t)
            return self._shift(state, t)
        return self._double_stance_targets(mid, np.zeros(2), np.zeros(2))

    def _start_shift(self, t: float) -> None:
        side = self.cfg.first_stance
        self.stance = side
        self.command = self.cfg.command_filter * self.command_target
        heading = self.foot_yaw[side]
        self.heading_ref = heading
        self.path.reset()
        self._shift_from = self.com[:2].copy()
        self._shift_to = self.planner.nominal_dcm(self.ankle[side][:2], side, 0.0, heading, tuple(self.command))
        self._shift_t0 = t
        self._set_mode(SHIFT, t)

    def _shift(self, state, t: float) -> WBCTargets:
        T = self.cfg.shift_time
        s, ds, dds = min_jerk((t - self._shift_t0) / T)
        delta = self._shift_to - self._shift_from
        targets = self._double_stance_targets(self._shift_from + s * delta, ds / T * delta, dds / T**2 * delta)
        # the DCM leads the CoM: lift off as soon as it reaches the nominal start-of-step DCM, which is
        # the state the periodic gait starts from (the CoM is then moving with it)
        progress = float(np.dot(self.xi - self._shift_from, delta) / max(np.dot(delta, delta), 1e-12))
        if progress >= 1.0 or t - self._shift_t0 >= T:
            # both feet are planted at the end of the shift: the first look at the floor's slope
            self._observe_ground(state, _other(self.cfg.first_stance), planted=True)
            self._begin_step(t, self.cfg.first_stance)
            self._set_mode(WALK, t)
            return self._walk(state, t)
        return targets

    def _begin_step(self, t: float, stance: str) -> None:
        self.stance = stance
        self.swing = _other(stance)
        self.p_stance = self.ankle[stance][:2].copy()
        self.stance_z = float(self.ankle[stance][2])
        self.heading = self.foot_yaw[stance]
        self.t_step = t
        self._com_at_step = self.com[:2].copy()
        self._cmp_fit = None  # (t, xi) where this step's CMP fit starts, cmp_fit_delay into the step
        self._replan(0.0)
        if self.library is not None:
            self.library.source.begin_step(self.command[0], stance, self.ankle[stance], self.heading)
        target = self._swing_target()
        self.swing_curve.start(t, self.ankle[self.swing], target, t + self.plan.step_duration, self.stance_z)

    def _replan(self, tau: float) -> None:
        """Re-solve the step plan; a read-out the planner refuses (non-finite) keeps the previous
        plan and is counted, so a bad tick never ends a run from inside the controller."""
        try:
            self.plan = self.planner.solve(self.xi, self._along(self.p_stance, self.heading, self.cmp_offset),
                                           self.stance, tau, self.heading, self._plan_command())
        except ValueError:
            self.rejected_estimates += 1
            if self.plan is None:
                raise

    @staticmethod
    def _along(p: np.ndarray, heading: float, d: float) -> np.ndarray:
        """p + d [cos(heading), sin(heading)]: the point d metres along a foot of that heading (m)."""
        return np.array([p[0] + d * math.cos(heading), p[1] + d * math.sin(heading)])

    def _landing_ankle(self) -> np.ndarray:
        """The swing ankle's landing xy (m): the planner's foothold is the next step's effective CMP,
        ``cmp_offset`` ahead of its ankle along the planned heading."""
        return self._along(self.plan.footholds[0], float(self.plan.headings[0]), -self.cmp_offset)

    def _sole_drop(self) -> float:
        """How far (m) the swing foot's lowest contact point hangs below a flat sole at this tick's
        kinematics: ankle z - lowest point z - SOLE_DEPTH (0 for a flat foot, about 0.05 sin(pitch)
        with the toe down, 0.035 sin(-pitch) with the heel down)."""
        i = 0 if self.swing == "l" else 2
        z = self.wbc.kin.contact_pos[i:i + 2, 2].tolist()
        return float(self.ankle[self.swing][2]) - min(z) - bd.SOLE_DEPTH

    def _swing_target(self) -> np.ndarray:
        x, y = self._landing_ankle().tolist()
        # on the floor plane: the landing ankle's height is the stance ankle's plus the floor's rise
        drop = self._sole_drop() if self.pitch_compensation else 0.0
        z = self.stance_z + self._rise(self.p_stance, (x, y)) + drop
        return np.array([x, y, z])

    def _touchdown(self, state, t: float, forced: bool) -> None:
        self.steps += 1
        self.forced_touchdowns += int(forced)
        side = self.swing
        self._observe_ground(state, side)
        p1 = self._landing_ankle()
        self.planned_footsteps.append({"side": side, "x": float(p1[0]), "y": float(p1[1]),
                                       "yaw": float(self.plan.headings[0]), "t": float(t)})
        self.actual_footsteps.append({"side": side, "x": float(self.ankle[side][0]), "y": float(self.ankle[side][1]),
                                      "yaw": float(self.foot_yaw[side]), "t": float(t), "forced": forced})
        self._update_speed_bias(t)
        # the step that ended was walked at self.command: the path advanced sideways at its vy
        self.path.touchdown(0.5 * (self.ankle["l"][:2] + self.ankle["r"][:2]), t, self.heading_ref, self.command[1])
        self._update_cmp_offset(t)
        a = self.cfg.command_filter
        self.command = (1.0 - a) * self.command + a * self.command_target
        if self.stop_requested and np.all(np.abs(self.command) < 1e-3):
            self.walk_requested = False
            self.planner.clear_plan()
            self._yaw_ref = float(np.mean([self.foot_yaw["l"], self.foot_yaw["r"]]))
            self._set_mode(BALANCE, t)
            return
        self._begin_step(t, side)

    def _plan_command(self) -> tuple:
        """The planner's (vx, vy, yaw_rate) in the stance foot's heading frame: the command, the forward
        speed bias, the path loop's lateral correction (on the commanded heading's left axis, rotated
        into this frame) and the heading feedback."""
        cfg = self.cfg
        heading_error = math.remainder(self.heading_ref - self.heading, math.tau)
        yaw_rate = self.command[2] + cfg.heading_gain * heading_error / self.step_time
        ux, uy = self.path.command_in(self.heading, self.heading_ref)
        return (self.command[0] + self.speed_bias[0] + ux, self.command[1] + self.speed_bias[1] + uy, yaw_rate)

    def _update_speed_bias(self, t: float) -> None:
        """Integral step-to-step forward speed feedback (see WalkerConfig.speed_gain); the lateral
        channel is the path loop's (path_loop.PathLoop), so speed_bias[1] stays 0."""
        duration = t - self.t_step
        if duration <= 1e-3:
            return
        c, s = math.cos(self.heading), math.sin(self.heading)
        vx, vy = ((self.com[:2] - self._com_at_step) / duration).tolist()
        b = self.speed_bias[0] + self.speed_gain * (self.command[0] - (c * vx + s * vy))
        self.speed_bias[0] = min(max(b, -self.speed_bias_max), self.speed_bias_max)

    def _update_cmp_offset(self, t: float) -> None:
        """Per-step estimate of the effective CMP's offset along the stance foot (see
        WalkerConfig.cmp_offset_gain): the constant CoP that carried the filtered DCM from
        cmp_fit_delay into the step to now (planners.lip.effective_cop), in the stance heading frame,
        clipped to the foot."""
        if self.cmp_offset_gain == 0.0 or self._cmp_fit is None or t - self._cmp_fit[0] <= 1e-3:
            return
        t0, xi0 = self._cmp_fit
        p = effective_cop(xi0, self.xi, t - t0, self.omega) - self.p_stance
        d = math.cos(self.heading) * float(p[0]) + math.sin(self.heading) * float(p[1])
        d = min(max(d, -bd.COP_BACKWARD), bd.COP_FORWARD)
        self.cmp_offset += self.cmp_offset_gain * (d - self.cmp_offset)

    def _walk(self, state, t: float) -> WBCTargets:
        cfg = self.cfg
        tau = t - self.t_step
        t_end = self.t_step + self.plan.step_duration
        if tau >= cfg.touchdown_min_fraction * self.step_time and self._landed(state, self.swing):
            self._touchdown(state, t, forced=False)
            if self.mode != WALK:
                return self._balance(state, t)
            tau = 0.0
        elif t > t_end + cfg.late_touchdown_s:
            self._touchdown(state, t, forced=True)
            if self.mode != WALK:
                return self._balance(state, t)
            tau = 0.0
        elif self._tick % cfg.replan_period == 0:
            self._replan(tau)
            self.swing_curve.update(t, self._swing_target(), self.t_step + self.plan.step_duration)
        if self._cmp_fit is None and tau >= cfg.cmp_fit_delay:
            self._cmp_fit = (t, self.xi.copy())
        pos, vel, acc = self.swing_curve.sample(t)
        w2 = self.omega ** 2
        # plain floats for the few scalar products below (numpy scalars cost more than the math)
        cx, cy = self.com[:2].tolist()
        px, py = self.p_stance.tolist()
        vx, vy = self.vcom[:2].tolist()
        contact = _STANCE_CONTACT[self.stance].copy()
        yaw_swing = float(self.plan.headings[0])
        self._yaw_ref = 0.5 * (self.heading + yaw_swing)
        z = self.stance_z - bd.SOLE_DEPTH + self.com_height
        targets = WBCTargets(
            contact=contact,
            com=np.array([cx, cy, z]),
            com_vel=np.array([vx, vy, 0.0]),
            com_acc=np.array([w2 * (cx - px), w2 * (cy - py), 0.0]),
            base_rot=self._base_rot(self._yaw_ref),
            base_ang_vel=np.array([0.0, 0.0, self.command[2]]),
            swing={self.swing: SwingTarget(pos, vel, acc, yaw_swing, 0.0)},
            com_xy_damped_only=True, posture=self.posture)
        if self.library is None:
            return targets
        T = self.plan.step_duration
        return self.library.source.apply(targets, tau / T, T, self.stance_z, self._yaw_ref)

    # ---- run directory ----------------------------------------------------------------------
    def save_plan(self, out_dir, trajectory=None) -> Path:
        """footsteps.json: the planned foothold of each step (as planned at its touchdown) and where
        the foot actually landed, plus the mode changes."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        path = out / "footsteps.json"
        path.write_text(json.dumps({"planned": self.planned_footsteps, "actual": self.actual_footsteps,
                                    "modes": [{"t": t, "mode": m} for t, m in self.mode_log]}, indent=1))
        return path
