"""The MPC teacher: the bench's walker with its steps locked to the ECO gait clock.

An ECO policy reads the clock (sin, cos)(2 pi t / 0.55 s), t the time since its reset, and its
rewards expect the left foot in stance while sin >= 0 and the right foot while sin < 0
(:func:`rl_bridge.env.rewards.stance_mask`). The teacher's labels must agree with that clock, or
the clock input contradicts them. :class:`ClockedWalker` therefore **locks the walker's step time
to the clock** (the option of deriving the clock from the teacher's phase would give the student
an input it cannot compute at deployment, where :class:`~eco_mpc.controllers.policy.PolicyController`
counts time from its reset):

* every step lasts exactly half a gait period, 275 ticks at 1 kHz: the planner's step time is fixed
  (min = max, 0.5 ms under 0.275 s so that the forced touchdown falls on the 275th tick, never the
  276th), and a touchdown, detected or forced, is taken only at the step's end;
* the first lift-off falls on the first clock boundary at which the first stance foot's half begins
  (the right foot's, at t = 0.275 s + k * 0.55 s): the walker stands until the boundary less
  ``shift_s``, then runs its own double-support weight shift, whose natural lift-off (the DCM reaching
  the nominal start-of-step DCM) comes 0.22-0.23 s after its start on the bench at 0.05-0.25 m/s;
  the shift's targets are held for the few milliseconds left to the boundary, and a shift that has
  not reached its end by then lifts off at the boundary all the same. (Stretching the shift's
  minimum-jerk motion to end on the boundary instead made the walker fall within three steps.)

so that from the first lift-off on, the right foot swings while sin(2 pi t / 0.55) >= 0 and the
left foot while it is < 0, step for step, for the whole episode (``clock_error`` checks it). The
clock runs from the controller's reset, as the policy's does; the first 0.04 s are standing.

The teacher may read the ground truth (``privileged``: the walker's oracle estimator, and contact
flags for touchdown); the student never does.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from eco_mpc.controllers.estimation import EstimatorConfig
from eco_mpc.controllers.walker import MPCWalker, WalkerConfig
from eco_mpc.controllers.walker.blend import min_jerk
from eco_mpc.controllers.walker.controller import BALANCE, WALK
from rl_bridge.observations import ECO_GAIT_PERIOD

#: the planner's fixed step time sits this far under half a gait period (see the module docstring)
STEP_TIME_MARGIN_S = 0.0005
#: how the teacher drives when it acts (:mod:`rl_bridge.distill.rollout`): its own torques every tick,
#: or its hold action through ECO's PD as a policy would
TEACHER_CHANNELS = ("torque", "eco_pd")


@dataclass(frozen=True)
class TeacherConfig:
    """The teacher's settings (s, m).

    gait_period_s: the ECO clock's period; a step lasts half of it. oracle: the walker's privileged
    estimator (ground-truth base state). swing_apex_m: swing clearance (Table I rewards 3 cm; the
    walker's own default is 1.5 cm). shift_s: the weight shift's time before the first lift-off
    (a little over the walker's natural 0.22-0.23 s). first_stance: the foot that carries the first
    step ('r': the right stance half of the ECO schedule starts at phase 0.5).
    """

    gait_period_s: float = ECO_GAIT_PERIOD
    oracle: bool = True
    swing_apex_m: float = 0.03
    shift_s: float = 0.235
    first_stance: str = "r"

    def __post_init__(self):
        if not (0.2 <= self.gait_period_s <= 2.0):
            raise ValueError(f"TeacherConfig.gait_period_s={self.gait_period_s} is outside [0.2, 2]")
        if not (0.005 <= self.swing_apex_m <= 0.08):
            raise ValueError(f"TeacherConfig.swing_apex_m={self.swing_apex_m} is outside [0.005, 0.08]")
        if not (0.05 <= self.shift_s <= 1.0):
            raise ValueError(f"TeacherConfig.shift_s={self.shift_s} is outside [0.05, 1]")
        if self.first_stance not in ("l", "r"):
            raise ValueError(f"TeacherConfig.first_stance must be 'l' or 'r', got {self.first_stance!r}")

    def walker_config(self) -> WalkerConfig:
        """The walker's settings for a clock-locked step time."""
        base = WalkerConfig()
        step = self.gait_period_s / 2.0 - STEP_TIME_MARGIN_S
        planner = dataclasses.replace(base.planner, step_time=step, step_time_min=step, step_time_max=step)
        swing = dataclasses.replace(base.swing, apex_height=self.swing_apex_m)
        return dataclasses.replace(base, planner=planner, swing=swing, first_stance=self.first_stance,
                                   touchdown_min_fraction=1.0, late_touchdown_s=0.0,
                                   estimator=EstimatorConfig(kind="oracle" if self.oracle else "kalman"))


def stance_phase_start(first_stance: str) -> float:
    """Phase (in periods) at which ``first_stance``'s stance half of the ECO schedule begins."""
    return 0.0 if first_stance == "l" else 0.5


class ClockedWalker(MPCWalker):
    """The MPC walker, stepping on the ECO clock (see the module docstring)."""

    name = "mpc_teacher"

    def __init__(self, config: TeacherConfig | None = None, urdf_path=None):
        self.teacher_cfg = config or TeacherConfig()
        super().__init__(self.teacher_cfg.walker_config(), urdf_path)
        self._nominal_base: dict = {}

    def config(self) -> dict:
        return {**super().config(), "type": "mpc_teacher", "teacher": dataclasses.asdict(self.teacher_cfg)}

    def know_plant(self, payload_kg: float = 0.0, com_offset_m=(0.0, 0.0, 0.0), armature_add: float = 0.0) -> None:
        """Privileged model knowledge: the base link's mass and COM and the leg joints' armature in
        the walker's models (its robot and its whole-body QP's copy) become the randomized plant's
        (Table II payload, COM displacement, armature; unknown to it, a 5 cm COM shift or the
        armature range makes the walker fall)."""
        import pinocchio as pin

        legs = self.robot.v_index[:10]
        for model in (self.robot.model, self.wbc.kin.model):
            nominal = self._nominal_base.get(id(model))
            if nominal is None:
                nominal = self._nominal_base[id(model)] = (model.inertias[1].copy(), model.armature.copy())
            inertia, armature = nominal
            model.inertias[1] = pin.Inertia(inertia.mass + float(payload_kg),
                                            inertia.lever + np.asarray(com_offset_m, dtype=float), inertia.inertia)
            arm = armature.copy()
            arm[legs] += float(armature_add)
            model.armature = arm
        self.robot.mass = float(sum(i.mass for i in self.robot.model.inertias))
        self.wbc.kin.mass = float(sum(i.mass for i in self.wbc.kin.model.inertias))

    def liftoff_time(self, t_request: float) -> float:
        """The first clock boundary of the first stance foot's half at least ``shift_s`` after
        ``t_request`` (controller time since reset)."""
        tc, period = self.teacher_cfg, self.teacher_cfg.gait_period_s
        start = stance_phase_start(tc.first_stance) * period
        k = math.ceil((t_request + tc.shift_s - start) / period - 1e-9)
        return start + max(k, 0) * period

    def reset(self, state) -> None:
        self._t0 = float(state.t)
        self._liftoff_t = None
        super().reset(state)

    def _set_mode(self, mode: str, t: float) -> None:
        if mode == BALANCE:
            self._liftoff_t = None
        super()._set_mode(mode, t)

    def _balance(self, state, t: float):
        # stand until the shift's start before the lift-off boundary
        if self.walk_requested and not self.stop_requested:
            if self._liftoff_t is None:
                self._liftoff_t = self._t0 + self.liftoff_time(t - self._t0)
            if t < self._liftoff_t - self.teacher_cfg.shift_s - 0.5e-3:
                self.walk_requested = False
                try:
                    return super()._balance(state, t)
                finally:
                    self.walk_requested = True
        return super()._balance(state, t)

    def _shift(self, state, t: float):
        # the walker's shift, its lift-off moved onto the clock boundary
        if t >= self._liftoff_t - 0.5e-3:
            self._begin_step(t, self.cfg.first_stance)
            self._set_mode(WALK, t)
            return self._walk(state, t)
        T = self.cfg.shift_time
        s, ds, dds = min_jerk((t - self._shift_t0) / T)
        delta = self._shift_to - self._shift_from
        return self._double_stance_targets(self._shift_from + s * delta, ds / T * delta, dds / T**2 * delta)

    def clock_error(self) -> float:
        """Largest distance (s) of a step start from its clock boundary so far (0 before walking)."""
        period = self.teacher_cfg.gait_period_s
        starts = [t - self._t0 for t, mode in self.mode_log if mode == WALK][:1]
        starts += [s["t"] - self._t0 for s in self.actual_footsteps]
        err = 0.0
        for t in starts:
            half = period / 2.0
            err = max(err, abs(t / half - round(t / half)) * half)
        return err
