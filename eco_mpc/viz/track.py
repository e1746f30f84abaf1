"""Display frames of a recorded run: geom poses, CoM, DCM, contact points and forces, push, footsteps.

The CoM is MuJoCo's subtree CoM of the base at every recorded sample in the shown window; its velocity is
the central finite difference of that track, and the DCM (capture point of the LIP) is

    xi = c_xy + c_dot_xy / omega,   omega = sqrt(g / z_c)  (1/s), g = 9.81 m/s^2, z_c = 0.365 m by default.

Display frames are taken every ``speed / fps`` seconds of simulated time from ``start_s`` to ``end_s``, so
that playing them at ``fps`` shows the run at ``speed`` times real time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from eco_mpc.viz.footsteps import Footstep, actual_footsteps, load_footstep_files
from eco_mpc.viz.runs import RunData
from eco_mpc.viz.scene import RobotScene
from models import bruce_data as bd

GRAVITY = bd.GRAVITY
LIP_HEIGHT_M = bd.VENDOR_WALKING_COM_HEIGHT  # the walker's CoM height, for runs that name none


@dataclass(frozen=True)
class ViewConfig:
    """Replay settings.

    fps: display frames per second of wall time, in [1, 120].
    speed: replay speed factor (simulated s per wall s), in [0.01, 100].
    force_scale: contact-force arrow length per newton (m/N), in (0, 0.1].
    push_scale: push arrow length per newton (m/N), in (0, 0.1].
    lip_height: CoM height of the LIP giving the DCM's omega (m), in [0.05, 2].
    """

    fps: float = 30.0
    speed: float = 1.0
    force_scale: float = 0.005
    push_scale: float = 0.01
    lip_height: float = LIP_HEIGHT_M

    def __post_init__(self):
        for name, lo, hi, open_lo in (("fps", 1.0, 120.0, False), ("speed", 0.01, 100.0, False),
                                      ("force_scale", 0.0, 0.1, True), ("push_scale", 0.0, 0.1, True),
                                      ("lip_height", 0.05, 2.0, False)):
            v = getattr(self, name)
            ok = (lo < v <= hi) if open_lo else (lo <= v <= hi)
            if not ok:
                raise ValueError(f"ViewConfig.{name}={v} is outside {'(' if open_lo else '['}{lo}, {hi}]")

    @property
    def omega(self) -> float:
        return float(np.sqrt(GRAVITY / self.lip_height))


def lip_height_of(summary: dict, default: float = LIP_HEIGHT_M) -> float:
    """The CoM height (m) a run's controller walked with, for the DCM's omega: the LIP height its
    planner ran with (``controller_stats.lip_height_m``; the library gait sets its own), else its
    configured ``com_height``, else its planner's ``z_com``; ``default`` when the summary names none
    (a policy, a stand)."""
    cfg = (summary or {}).get("controller_config") or {}
    stats = (summary or {}).get("controller_stats") or {}
    for value in (stats.get("lip_height_m"), cfg.get("com_height"), (cfg.get("planner") or {}).get("z_com")):
        if isinstance(value, (int, float)) and 0.05 <= value <= 2.0:
            return float(value)
    return default


@dataclass
class ReplayTrack:
    """Sampled display frames of one run (m frames), world frame, SI units."""

    times: np.ndarray                # (m,) simulated time of each frame (s)
    geom_poses: np.ndarray           # (m, n_geoms, 4, 4)
    base_pos: np.ndarray             # (m, 3)
    com: np.ndarray                  # (m, 3)
    dcm: np.ndarray                  # (m, 2)
    contact: np.ndarray              # (m, 4) bool
    contact_points: np.ndarray       # (m, 4, 3)
    contact_force: np.ndarray        # (m, 4, 3) N
    push_force: np.ndarray           # (m, 3) N
    planned: list[Footstep] = field(default_factory=list)
    actual: list[Footstep] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.times)

    def frame_at(self, t: float) -> int:
        """Index of the last frame at or before t (the first frame for t before the start)."""
        return int(np.clip(np.searchsorted(self.times, t + 1e-9) - 1, 0, len(self.times) - 1))


def window(t: np.ndarray, start_s: float | None, end_s: float | None) -> tuple[float, float]:
    """[start, end] clipped to the record; errors name an empty or reversed window."""
    t0, t1 = float(t[0]), float(t[-1])
    a = t0 if start_s is None else float(start_s)
    b = t1 if end_s is None else float(end_s)
    if a > t1 + 1e-9:
        raise ValueError(f"--start {a:g} s is after the end of the record ({t1:g} s)")
    if b < a:
        raise ValueError(f"--end {b:g} s is before --start {a:g} s")
    return max(a, t0), min(b, t1)


def dcm_from_com(t: np.ndarray, com: np.ndarray, omega: float) -> np.ndarray:
    """xi_xy = c_xy + c_dot_xy / omega, with c_dot from np.gradient (central differences)."""
    if len(t) < 2:
        return com[:, :2].copy()
    vel = np.gradient(com[:, :2], t, axis=0)
    return com[:, :2] + vel / omega


def build_track(run: RunData, scene: RobotScene, config: ViewConfig = ViewConfig(),
                start_s: float | None = None, end_s: float | None = None) -> ReplayTrack:
    """Kinematics over the window at the recorded rate, then display frames every speed/fps seconds."""
    tr = run.trajectory
    t = np.asarray(tr["t"], dtype=float)
    a, b = window(t, start_s, end_s)
    lo = max(int(np.searchsorted(t, a - 1e-9)) - 1, 0)
    hi = min(int(np.searchsorted(t, b + 1e-9)) + 1, len(t))
    idx_all = np.arange(lo, hi)
    kin = scene.kin
    n = len(idx_all)
    com = np.zeros((n, 3))
    points = np.zeros((n, 4, 3))
    for j, i in enumerate(idx_all):
        kin.set_frame(tr["base_pos"][i], tr["base_quat"][i], tr["q"][i])
        com[j] = kin.com()
        points[j] = kin.contact_points()
    dcm = dcm_from_com(t[idx_all], com, config.omega)
    contact = np.asarray(tr["contact"], dtype=bool) if "contact" in tr else np.zeros((len(t), 4), dtype=bool)
    forces = np.asarray(tr["contact_force"], dtype=float) if "contact_force" in tr else np.zeros((len(t), 4, 3))
    push = np.asarray(tr["push_force"], dtype=float) if "push_force" in tr else np.zeros((len(t), 3))

    step = config.speed / config.fps
    times = a + step * np.arange(int(np.floor((b - a) / step + 1e-9)) + 1)
    pick = np.clip(np.searchsorted(t[idx_all], times - 1e-9), 0, n - 1)  # local index of each frame
    rec = idx_all[pick]
    poses = np.zeros((len(times), len(scene.geoms), 4, 4))
    for k, i in enumerate(rec):
        kin.set_frame(tr["base_pos"][i], tr["base_quat"][i], tr["q"][i])
        poses[k] = np.stack(scene.poses())

    planned, actual = load_footstep_files(run.path)
    if actual is None:
        actual = actual_footsteps(t[idx_all], contact[idx_all], points)
    return ReplayTrack(times=times, geom_poses=poses, base_pos=np.asarray(tr["base_pos"], dtype=float)[rec],
                       com=com[pick], dcm=dcm[pick], contact=contact[rec], contact_points=points[pick],
                       contact_force=forces[rec], push_force=push[rec], planned=planned, actual=actual)
