"""A gait file replayed in meshcat: its steps as a recorded run, drawn by the run replay's painter.

:func:`gait_run` samples ``planners.gait.library.GaitReference`` (the stored step repeated, every other
step mirrored) at ``rate_hz`` into the arrays of a recorded run (runner.RunResult.save layout): base
position and quaternion (w, x, y, z) from its roll-pitch-yaw, the 16 joints (legs from the gait, arms at
their nominal pose), contact flags and the optimiser's contact forces. :func:`replay_gait` then shows it
exactly as ``eco-mpc view`` shows a run (eco_mpc.viz.track.build_track, eco_mpc.viz.replay.ReplayPainter),
on a loopback meshcat server that stops when the replay is done (or when this process ends).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from eco_mpc.viz.runs import RunData
from models import bruce_data as bd
from models.rotations import rpy_to_quat_wxyz


def gait_run(gait, steps: int = 4, rate_hz: float = 200.0, label: str = "gait") -> RunData:
    """``steps`` steps of ``gait`` as a RunData (its path names no directory: no footstep files)."""
    from planners.gait.library import GaitReference

    if steps < 1:
        raise ValueError(f"steps={steps} must be >= 1")
    if not (1.0 <= rate_hz <= 2000.0):
        raise ValueError(f"rate_hz={rate_hz} must be in [1, 2000]")
    duration = steps * gait.step_time
    t = np.arange(int(np.floor(duration * rate_hz)) + 1) / rate_hz
    s = GaitReference(gait).sample(t)
    q = np.tile(bd.POSES["vendor_stance"], (len(t), 1))
    q[:, :bd.N_LEG] = s.q
    quat = np.array([rpy_to_quat_wxyz(*rpy) for rpy in s.base_rpy])
    traj = {"t": t, "base_pos": s.base_pos, "base_quat": quat, "q": q, "contact": s.contact,
            "contact_force": s.forces, "push_force": np.zeros((len(t), 3))}
    com_height = float(np.mean(s.com[:, 2]))
    summary = {"controller": label, "controller_config": {"com_height": com_height}}
    return RunData(Path(f"<{label}>"), summary, traj)


def replay_gait(gait, label: str, steps: int = 4, hold_s: float = 10.0, screenshot_png=None,
                size: tuple[int, int] = (800, 600), port: int | None = None, speed: float = 0.5) -> str:
    """Play ``steps`` steps of ``gait`` in meshcat at ``speed`` x real time, then keep the server up
    ``hold_s`` s for scrubbing, then stop it; with ``screenshot_png`` write a headless Chromium shot of
    the first frame instead of waiting. Returns the viewer's URL (served on 127.0.0.1 only)."""
    from eco_mpc.viz.replay import ReplayPainter
    from eco_mpc.viz.scene import RobotScene
    from eco_mpc.viz.server import MeshcatServer
    from eco_mpc.viz.track import ViewConfig, build_track

    if hold_s < 0:
        raise ValueError(f"hold_s={hold_s} must be >= 0")
    run = gait_run(gait, steps, label=label)
    config = ViewConfig(speed=speed, lip_height=run.summary["controller_config"]["com_height"])
    with MeshcatServer(port) as server:
        vis = server.visualizer()
        scene = RobotScene()
        track = build_track(run, scene, config)
        painter = ReplayPainter(vis, scene, config)
        painter.draw(track, label)
        url = server.web_url
        if screenshot_png is not None:
            from eco_mpc.viz.screenshot import screenshot

            screenshot(url, screenshot_png, *size)
            return url
        print(f"eco-mpc gait show: replay at {url} ({len(track) / config.fps:.1f} s, then {hold_s:g} s to scrub)",
              flush=True)
        painter.play(track)
        time.sleep(len(track) / config.fps + hold_s)
    return url


__all__ = ["gait_run", "replay_gait"]
