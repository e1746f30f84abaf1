"""The gait library as a reference source for the MPC walker (``WalkerConfig.gait = 'library'``).

The walker's step is the library gait's single-support phase, time-scaled: the step phase
u = (t - t_step) / T (T the planner's current step duration, which the DCM feedback adapts) indexes
the stored single support. The planner's nominal step time is LibraryTrackingConfig.step_time (0.28 s
by default; None: the library's own 0.40 s). The library's double support is not replayed: the walker
swaps stance at touchdown, as in its DCM mode.

Per step the source gives, in the stance foot's frame (x along the stance heading, origin at the
stance ankle), as functions of u with their u-derivatives (time rates are d/dt = (1 / T) d/du):

* the leg joint references q(u) (model order), the posture task's target and feed-forward;
* the CoM height above the stance ankle z_c(u);
* the base roll and pitch;
* the swing ankle's path p_sw(u), which :class:`eco_mpc.controllers.walker.library_swing.LibrarySwing`
  bends onto the measured lift-off point and the DCM planner's foothold.

Left-stance steps are the stored step; right-stance steps its sagittal mirror (planners.gait.mirror).
A step's gait is the library's at the walker's filtered speed command (GaitLibrary.at blends the two
neighbouring gaits), so starting, stopping and speed changes move through the library step by step;
speeds below the slowest gait (standing up to speed, stepping in place while stopping) and backward
commands use the slowest gait's posture, the planner setting the step length.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from eco_mpc.controllers.walker.library_config import LibraryTrackingConfig
from models.bruce_data import N_LEG, SOLE_DEPTH
from models.rotations import rot_z, rpy_to_matrix
from planners.config import StepPlannerConfig
from planners.gait.library import Gait, GaitLibrary, GaitReference
from planners.gait.mirror import mirror_legs
from wbc.targets import WBCTargets

N_PHASE = 101  # phase grid of a step table (u = 0, 0.01, ..., 1)
# columns of a step table
_Q, _Q_U, _Q_UU = slice(0, 10), slice(10, 20), slice(20, 30)
_CZ, _CZ_U, _CZ_UU = 30, 31, 32
_ATT, _ATT_U = slice(33, 35), slice(35, 37)          # base roll, pitch
_SW, _SW_U, _SW_UU = slice(37, 40), slice(40, 43), slice(43, 46)
_N_COLUMNS = 46


@dataclass
class StepSample:
    """The references at one phase (u-derivatives; the walker divides by T or T^2)."""

    q: np.ndarray          # (10,) rad
    q_u: np.ndarray        # (10,) rad per unit phase
    q_uu: np.ndarray       # (10,)
    com_z: float           # m above the stance ankle
    com_z_u: float
    com_z_uu: float
    attitude: np.ndarray   # (2,) base roll, pitch (rad)
    attitude_u: np.ndarray
    swing: np.ndarray      # (3,) swing ankle minus stance ankle, stance heading frame (m)
    swing_u: np.ndarray
    swing_uu: np.ndarray


class StepTable:
    """One gait's single-support phase on a uniform phase grid, for one stance side.

    The stored gait is sampled with :class:`planners.gait.library.GaitReference` (cubic Hermite
    between the optimiser's nodes) at u_k = k / (N_PHASE - 1) of the single support; rates are the
    sampled time rates times T_ss (d/du = T_ss d/dt), second derivatives their central differences.
    """

    def __init__(self, gait: Gait, stance: str = "l"):
        if stance not in ("l", "r"):
            raise ValueError(f"stance must be 'l' or 'r', got {stance!r}")
        self.gait, self.stance = gait, stance
        self.single_time = float(gait.single_time)
        u = np.linspace(0.0, 1.0, N_PHASE)
        s = GaitReference(gait).sample(u * self.single_time)
        ankle = s.points[0, 4]          # the stance (left) ankle at lift-off; it stays put over the step
        T = self.single_time
        tab = np.zeros((N_PHASE, _N_COLUMNS))
        tab[:, _Q] = s.q
        tab[:, _Q_U] = s.qd * T
        tab[:, _CZ] = s.com[:, 2] - ankle[2]
        tab[:, _CZ_U] = s.com_vel[:, 2] * T
        tab[:, _ATT] = s.base_rpy[:, 0:2]
        tab[:, _ATT_U] = s.base_rpy_rate[:, 0:2] * T
        tab[:, _SW] = s.points[:, 5] - ankle
        tab[:, _SW_U] = s.point_vel[:, 5] * T
        tab[:, _Q_UU] = np.gradient(tab[:, _Q_U], u, axis=0)
        tab[:, _CZ_UU] = np.gradient(tab[:, _CZ_U], u)
        tab[:, _SW_UU] = np.gradient(tab[:, _SW_U], u, axis=0)
        if stance == "r":
            for cols in (_Q, _Q_U, _Q_UU):
                tab[:, cols] = mirror_legs(tab[:, cols])
            tab[:, 33] *= -1.0   # roll
            tab[:, 35] *= -1.0   # roll rate
            for cols in (_SW, _SW_U, _SW_UU):
                tab[:, cols.start + 1] *= -1.0   # y
        self.table = tab

    def sample(self, u: float) -> StepSample:
        """Linear interpolation on the phase grid at u, clipped to [0, 1]."""
        x = min(max(float(u), 0.0), 1.0) * (N_PHASE - 1)
        k = min(int(x), N_PHASE - 2)
        a = x - k
        row = (1.0 - a) * self.table[k] + a * self.table[k + 1]
        return StepSample(row[_Q], row[_Q_U], row[_Q_UU], float(row[_CZ]), float(row[_CZ_U]), float(row[_CZ_UU]),
                          row[_ATT], row[_ATT_U], row[_SW], row[_SW_U], row[_SW_UU])

    def standing_posture(self) -> np.ndarray:
        """(10,) the legs at lift-off made symmetric: the mean of the step's first pose and its mirror."""
        q0 = self.table[0, _Q]
        return 0.5 * (q0 + mirror_legs(q0))


class LibraryGaitSource:
    """The walker's reference source in library mode: the gait per step, its tables and the planner's
    nominal settings derived from the library."""

    def __init__(self, config: LibraryTrackingConfig | None = None, library: GaitLibrary | None = None):
        self.cfg = cfg = config or LibraryTrackingConfig()
        self.library = library if library is not None else GaitLibrary.load(cfg.directory)
        gaits = self.library.gaits
        self.v_min, self.v_max = gaits[0].speed, gaits[-1].speed
        tables = [StepTable(g) for g in gaits]
        #: nominal figures of the library (means over its gaits)
        self.single_time = float(np.mean([g.single_time for g in gaits]))
        self.gait_step_time = float(np.mean([g.step_time for g in gaits]))
        self.walker_step_time = self.single_time if cfg.step_time is None else cfg.step_time
        self.step_width = float(np.mean([g.step_width for g in gaits]))
        self.com_height = float(np.mean([np.mean(t.table[:, _CZ]) for t in tables]))
        #: the configured LIP height minus the library's (m): it shifts the tracked CoM height profile
        self.com_offset = self.lip_height() - (self.com_height + SOLE_DEPTH)
        self._tables: dict[tuple[float, str], StepTable] = {}
        self.table = self.table_for(0.0, "l")
        self.set_posture_weights(1.0, 1.0)

    # ---- nominal settings ------------------------------------------------------------------------
    def planner_config(self, base: StepPlannerConfig) -> StepPlannerConfig:
        """``base`` with the library's nominal step time (its single support), step-time bounds
        around it, the foothold separation and the LIP height."""
        cfg = self.cfg
        T, m = self.walker_step_time, cfg.step_time_margin
        return replace(base, step_time=T, step_time_min=max(T - m, base.freeze_time + 1e-3),
                       step_time_max=T + m, z_com=self.lip_height(),
                       foot_separation=self.step_width if cfg.foot_separation is None else cfg.foot_separation)

    def lip_height(self) -> float:
        """CoM height above the sole (m) of the LIP and of standing: the configured one or the library's
        mean height above the stance ankle plus the ankle's height above the sole."""
        return self.cfg.com_height if self.cfg.com_height is not None else self.com_height + SOLE_DEPTH

    # ---- per step ----------------------------------------------------------------------------------
    def speed_key(self, speed: float) -> float:
        """The library speed a command maps to: |v| below the slowest gait and backward commands take
        the slowest gait; above the fastest, the fastest; rounded to ``speed_resolution``."""
        v = min(max(float(speed), self.v_min), self.v_max)
        r = self.cfg.speed_resolution
        return min(max(round(v / r) * r, self.v_min), self.v_max)

    def table_for(self, speed: float, stance: str) -> StepTable:
        key = (round(self.speed_key(speed), 9), stance)
        table = self._tables.get(key)
        if table is None:
            table = self._tables[key] = StepTable(self.library.at(key[0]), stance)
        return table

    def gait_speed(self, speed: float) -> float:
        """The library speed whose gait a step at walker speed ``speed`` (m/s) tracks. With
        ``select_by = 'step_length'`` it is the gait of the same step length at the library's cadence,
        v T_walker / T_gait (T_gait the library's mean step time, single plus double support): the
        stance leg's joint sweep and the swing path then span the step the planner takes. With
        'speed' it is ``speed`` itself."""
        if self.cfg.select_by == "speed":
            return float(speed)
        return float(speed) * self.walker_step_time / self.gait_step_time

    def begin_step(self, speed: float, stance: str, stance_ankle: np.ndarray, heading: float) -> StepTable:
        """Choose the step's gait for the walker's speed (m/s, see :meth:`gait_speed`) and remember
        its frame (stance ankle, world m; heading, rad)."""
        self.table = self.table_for(self.gait_speed(speed), stance)
        self.stance_ankle = np.asarray(stance_ankle, dtype=float).copy()
        self.rot = rot_z(heading)
        return self.table

    def set_posture_weights(self, swing: float, stance: float) -> None:
        """The posture task's weights of the swing and the stance leg's rows in single support."""
        self._posture_weights = {}
        for side, legs in (("l", (stance, swing)), ("r", (swing, stance))):
            self._posture_weights[side] = np.repeat(np.asarray(legs, dtype=float), N_LEG // 2)

    def apply(self, targets: WBCTargets, u: float, T: float, stance_ankle_z: float, yaw: float) -> WBCTargets:
        """A single-support tick's QP targets with the step's references at phase u (step duration T,
        s): the legs' posture q(u) with rates q_u / T and accelerations q_uu / T^2; the CoM height
        stance_ankle_z + z_c(u) + com_offset with its rates (if ``track_com_height``); the base attitude
        Rz(yaw) Ry(pitch(u)) Rx(roll(u)) (if ``track_base_attitude``). The CoM's horizontal
        references stay the walker's (the LIP's, which the DCM planner's footholds steer). The posture
        task's rows are weighted per leg (:meth:`set_posture_weights`)."""
        s = self.table.sample(u)
        n = N_LEG
        posture = targets.posture.copy()
        posture[:n] = s.q
        vel, acc = np.zeros_like(posture), np.zeros_like(posture)
        vel[:n], acc[:n] = s.q_u / T, s.q_uu / T**2
        targets.posture, targets.posture_vel, targets.posture_acc = posture, vel, acc
        targets.posture_weight = self._posture_weights[self.table.stance]
        if self.cfg.track_com_height:
            targets.com = targets.com.copy()
            targets.com[2] = stance_ankle_z + s.com_z + self.com_offset
            targets.com_vel = targets.com_vel.copy()
            targets.com_vel[2] = s.com_z_u / T
            targets.com_acc = targets.com_acc.copy()
            targets.com_acc[2] = s.com_z_uu / T**2
        if self.cfg.track_base_attitude:
            roll, pitch = s.attitude
            targets.base_rot = rpy_to_matrix((roll, pitch, yaw))
            rates = s.attitude_u / T
            targets.base_ang_vel = np.array([rates[0], rates[1], targets.base_ang_vel[2]])
        return targets


__all__ = ["LibraryGaitSource", "StepSample", "StepTable", "N_PHASE"]
