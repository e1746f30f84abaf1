"""Walking plans as data, and an offline planner that rolls the LIP forward with the planner in the loop.

A :class:`WalkPlan` holds the footsteps (contacts), CoM / DCM / CoP reference samples and the
sampled swing-ankle curves. It saves to and loads from a single ``.npz`` file and plots to a PNG.

:func:`plan_offline` needs no simulator: between replans the CoM follows the LIP closed form with
the CoP at the stance ankle (single support) or at a DCM-tracking point inside the support
polygon (standing). Touchdown happens exactly when the planned step duration has elapsed, at the
planned foothold.
"""
from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

import numpy as np

from models.bruce_data import COP_BACKWARD, COP_FORWARD, SOLE_DEPTH
from models.rotations import rot2
from planners.config import StepPlannerConfig
from planners.footstep_planner import DCMStepPlanner
from planners.lip import com_propagate
from planners.swing import QuinticSwing, SwingConfig

_ARRAYS = ("step_side", "step_xy", "step_yaw", "step_t_start", "step_t_end",
           "t", "com", "com_vel", "dcm", "cop", "stance_side", "swing_pos", "swing_vel",
           "commands", "step_duration")


@dataclass
class WalkPlan:
    """A walking plan, all SI units, world frame.

    Footsteps (K contacts, the two initial feet first): step_side ('l'|'r'), step_xy (K, 2) ankle
    xy, step_yaw (K,), step_t_start / step_t_end (K,) contact interval [s] (t_end = duration for a
    foot still down at the end).
    Samples (N ticks): t, com, com_vel, dcm, cop (N, 2); stance_side (N,) 'l', 'r' or 'd' (double
    support); swing_pos, swing_vel (N, 3) swing-ankle reference (NaN when no foot swings).
    commands (M, 4): (t, vx, vy, yaw_rate) as given; step_duration (S,): duration of each step;
    meta: configuration and planner counters.
    """

    step_side: np.ndarray
    step_xy: np.ndarray
    step_yaw: np.ndarray
    step_t_start: np.ndarray
    step_t_end: np.ndarray
    t: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    dcm: np.ndarray
    cop: np.ndarray
    stance_side: np.ndarray
    swing_pos: np.ndarray
    swing_vel: np.ndarray
    commands: np.ndarray
    step_duration: np.ndarray
    meta: dict = field(default_factory=dict)

    def save(self, path) -> None:
        """Write every array and the JSON-encoded meta into one .npz file."""
        arrays = {name: np.asarray(getattr(self, name)) for name in _ARRAYS}
        np.savez(path, meta_json=np.array(json.dumps(self.meta)), **arrays)

    @classmethod
    def load(cls, path) -> "WalkPlan":
        with np.load(path, allow_pickle=False) as data:
            missing = [n for n in _ARRAYS + ("meta_json",) if n not in data.files]
            if missing:
                raise ValueError(f"{path}: not a WalkPlan file, missing arrays {missing}")
            kwargs = {name: data[name] for name in _ARRAYS}
            meta = json.loads(str(data["meta_json"]))
        return cls(meta=meta, **kwargs)

    def plot(self, path) -> None:
        """Top view (footsteps, CoM, DCM) and time series (x, y, swing z) to a PNG."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
        ax = axes[0]
        for side, xy, yaw in zip(self.step_side, self.step_xy, self.step_yaw):
            d = rot2(float(yaw)) @ np.array([COP_FORWARD, 0.0])
            h = rot2(float(yaw)) @ np.array([-COP_BACKWARD, 0.0])
            color = "tab:blue" if side == "l" else "tab:red"
            ax.plot([xy[0] + h[0], xy[0] + d[0]], [xy[1] + h[1], xy[1] + d[1]], color=color, lw=3)
        ax.plot(self.com[:, 0], self.com[:, 1], "k-", lw=1, label="CoM")
        ax.plot(self.dcm[:, 0], self.dcm[:, 1], "g--", lw=1, label="DCM")
        ax.plot(self.cop[:, 0], self.cop[:, 1], "m:", lw=1, label="CoP")
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title("footsteps (blue left, red right)")
        ax.legend(loc="best", fontsize=8)
        ax = axes[1]
        ax.plot(self.t, self.com[:, 0], "k-", label="CoM x")
        ax.plot(self.t, self.dcm[:, 0], "g--", label="DCM x")
        ax.plot(self.t, self.com[:, 1], "b-", label="CoM y")
        ax.plot(self.t, self.dcm[:, 1], "c--", label="DCM y")
        ax.plot(self.t, self.cop[:, 1], "m:", label="CoP y")
        ax2 = ax.twinx()
        ax2.plot(self.t, self.swing_pos[:, 2], color="0.6", lw=0.8, label="swing z")
        ax2.set_ylabel("swing ankle z [m]")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("[m]")
        ax.legend(loc="upper left", fontsize=8)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)


def _command_at(commands: np.ndarray, t: float) -> np.ndarray:
    """Piecewise-constant command (vx, vy, yaw_rate) in force at time t (zero before the first)."""
    idx = np.searchsorted(commands[:, 0], t, side="right") - 1
    return np.zeros(3) if idx < 0 else commands[idx, 1:4].copy()


def _support_box(p_a, p_b, heading):
    """Double-support CoP box in the heading frame spanned by two line feet (ankle axes p_a, p_b;
    each foot's support runs from COP_BACKWARD behind to COP_FORWARD ahead of its ankle)."""
    R = rot2(heading)
    pts = np.array([R.T @ p for p in (p_a, p_b)])
    return (pts[:, 0].min() - COP_BACKWARD, pts[:, 0].max() + COP_FORWARD, pts[:, 1].min(), pts[:, 1].max()), R


def plan_offline(commands, duration: float, config: StepPlannerConfig | None = None, *,
                 dt: float = 0.002, swing_config: SwingConfig | None = None,
                 ankle_height: float = SOLE_DEPTH, command_filter: float = 0.5,
                 standing_gain: float = 8.0, dcm_noise_std: float = 0.0, velocity_kick_std: float = 0.0,
                 kick_interval: float = 0.5, seed: int = 0, stop_when_idle: bool = True,
                 fall_distance: float = 0.5, planner: DCMStepPlanner | None = None) -> WalkPlan:
    """Plan a walk from a command sequence by rolling the LIP with the DCM planner in the loop.

    commands: sequence of (t, vx, vy, yaw_rate) [s, m/s, m/s, rad/s], each holding until the next;
        the robot stands (double support) while the command is zero and starts walking when it is not.
    duration: plan length [s]; dt: replan / sample period [s] (0.002 = 500 Hz).
    ankle_height: ankle z of a foot flat on the ground [m] (the model's SOLE_DEPTH), the swing
        curves' start and end height.
    command_filter: per-step low-pass c <- c + a (cmd - c) applied at every touchdown.
    standing_gain: DCM convergence rate [1/s] in double support (CoP = xi + gain/omega (xi - xi_ref),
        clipped to the support box).
    dcm_noise_std [m] / velocity_kick_std [m/s]: optional measurement noise on the DCM seen by the
        planner and random CoM velocity kicks every kick_interval [s] (for robustness studies).
    stop_when_idle: return to standing once the command is zero, the filtered command has decayed
        and the DCM lies inside the double-support box at a touchdown.
    fall_distance: the roll-out stops when |xi - CoP| exceeds this [m] (the LIP has fallen); the
        plan then ends there and ``meta['fell_at']`` holds the time (None when it did not fall).
    planner: reuse an existing planner (its config wins over ``config``).
    """
    cmds = np.asarray(commands, dtype=float).reshape(-1, 4)
    if np.any(np.diff(cmds[:, 0]) < 0):
        raise ValueError("commands must be sorted by time")
    if not duration > 0 or not dt > 0:
        raise ValueError(f"duration and dt must be positive, got {duration}, {dt}")
    if not 0.0 < command_filter <= 1.0:
        raise ValueError(f"command_filter must be in (0, 1], got {command_filter}")
    planner = planner or DCMStepPlanner(config)
    cfg = planner.config
    w = planner.omega
    rng = np.random.default_rng(seed)
    swing = QuinticSwing(swing_config)
    dy = cfg.foot_separation

    feet = {"l": np.array([0.0, dy / 2]), "r": np.array([0.0, -dy / 2])}
    yaw = {"l": 0.0, "r": 0.0}
    contact_start = {"l": 0.0, "r": 0.0}
    steps: list[tuple] = []
    c = np.zeros(2)
    cdot = np.zeros(2)
    cmd_f = np.zeros(3)
    mode = "stand"
    stance = "r"
    tau = 0.0
    t_step_start = 0.0
    plan = None
    walk_started_at = None
    next_kick = kick_interval
    step_durations = []
    fell_at = None
    n = int(round(duration / dt))
    log = {k: np.full((n, d), np.nan) for k, d in
           (("com", 2), ("com_vel", 2), ("dcm", 2), ("cop", 2), ("swing_pos", 3), ("swing_vel", 3))}
    stance_log = np.empty(n, dtype="<U1")
    t_log = np.arange(n) * dt

    for i in range(n):
        t = i * dt
        cmd = _command_at(cmds, t)
        xi = c + cdot / w
        if mode == "stand":
            if np.any(cmd != 0.0) and walk_started_at is None:
                walk_started_at = t
                cmd_f = command_filter * cmd
                stance = "l" if (cmd[1] < 0 or (cmd[1] == 0 and cmd[2] < 0)) else "r"
            heading = 0.5 * (yaw["l"] + yaw["r"])
            if walk_started_at is not None:
                # shift the weight: bring the DCM to the nominal start-of-step offset over the stance foot
                xi_ref = planner.nominal_dcm(feet[stance], stance, 0.0, yaw[stance], tuple(cmd_f))
            else:
                xi_ref = 0.5 * (feet["l"] + feet["r"])
            box, R = _support_box(feet["l"], feet["r"], heading)
            cop_h = R.T @ (xi + standing_gain / w * (xi - xi_ref))
            cop_h = np.array([np.clip(cop_h[0], box[0], box[1]), np.clip(cop_h[1], box[2], box[3])])
            cop = R @ cop_h
            stance_log[i] = "d"
            if walk_started_at is not None and (np.linalg.norm(xi - xi_ref) < 2e-3 or t - walk_started_at > 0.6):
                mode = "walk"
                tau = 0.0
                t_step_start = t
                swing_side = "l" if stance == "r" else "r"
                steps.append((swing_side, feet[swing_side].copy(), yaw[swing_side],
                              contact_start[swing_side], t))
                target = planner.nominal_footholds(feet[stance], stance, yaw[stance], tuple(cmd_f))[0]
                swing.start(t, np.append(feet[swing_side], ankle_height),
                            np.append(target, ankle_height), t + cfg.step_time, ankle_height)
        if mode == "walk":
            xi_meas = xi + (rng.normal(0.0, dcm_noise_std, 2) if dcm_noise_std > 0 else 0.0)
            plan = planner.solve(xi_meas, feet[stance], stance, tau, yaw[stance], tuple(cmd_f))
            swing.update(t, np.append(plan.footholds[0], ankle_height), t_step_start + plan.step_duration)
            cop = feet[stance].copy()
            stance_log[i] = stance
            sp, sv, _ = swing.sample(t)
            log["swing_pos"][i], log["swing_vel"][i] = sp, sv
        log["com"][i], log["com_vel"][i], log["dcm"][i], log["cop"][i] = c, cdot, xi, cop
        if np.linalg.norm(xi - cop) > fall_distance:
            fell_at = t
            n = i + 1
            break

        c, cdot = com_propagate(c, cdot, cop, dt, w)
        if velocity_kick_std > 0 and t + dt >= next_kick:
            cdot = cdot + rng.normal(0.0, velocity_kick_std, 2)
            next_kick += kick_interval

        if mode == "walk":
            tau += dt
            if tau >= plan.step_duration - 1e-9:
                # touchdown of the swing foot at the planned foothold
                t_td = t + dt
                swing_side = plan.swing_side
                feet[swing_side] = plan.footholds[0].copy()
                yaw[swing_side] = float(plan.headings[0])
                contact_start[swing_side] = t_td
                step_durations.append(tau)
                cmd_f = cmd_f + command_filter * (_command_at(cmds, t_td) - cmd_f)
                old_stance = stance
                stance, tau, t_step_start = swing_side, 0.0, t_td
                xi_next = c + cdot / w
                idle = np.all(_command_at(cmds, t_td) == 0.0) and np.max(np.abs(cmd_f)) < 0.01
                box, R = _support_box(feet["l"], feet["r"], 0.5 * (yaw["l"] + yaw["r"]))
                b = R.T @ xi_next
                inside = box[0] < b[0] < box[1] and box[2] + 0.005 < b[1] < box[3] - 0.005
                if stop_when_idle and idle and inside and abs(yaw["l"] - yaw["r"]) < 1e-3:
                    mode = "stand"
                    walk_started_at = None
                    cmd_f = np.zeros(3)
                    planner.clear_plan()
                    continue
                steps.append((old_stance, feet[old_stance].copy(), yaw[old_stance],
                              contact_start[old_stance], t_td))
                target = plan.footholds[1]
                swing.start(t_td, np.append(feet[old_stance], ankle_height), np.append(target, ankle_height),
                            t_td + cfg.step_time, ankle_height)

    for key in log:
        log[key] = log[key][:n]
    stance_log, t_log = stance_log[:n], t_log[:n]
    for side in ("l", "r"):
        steps.append((side, feet[side].copy(), yaw[side], contact_start[side], n * dt))
    steps.sort(key=lambda s: (s[3], s[0]))
    meta = dict(config=asdict(cfg), dt=dt, ankle_height=ankle_height, command_filter=command_filter,
                n_calls=planner.stats.n_calls, n_solved=planner.stats.n_solved,
                n_frozen=planner.stats.n_frozen, n_failures=planner.stats.n_failures, fell_at=fell_at)
    return WalkPlan(
        step_side=np.array([s[0] for s in steps], dtype="<U1"),
        step_xy=np.array([s[1] for s in steps]).reshape(-1, 2),
        step_yaw=np.array([s[2] for s in steps], dtype=float),
        step_t_start=np.array([s[3] for s in steps], dtype=float),
        step_t_end=np.array([s[4] for s in steps], dtype=float),
        t=t_log, stance_side=stance_log, commands=cmds,
        step_duration=np.array(step_durations, dtype=float), meta=meta, **log)
