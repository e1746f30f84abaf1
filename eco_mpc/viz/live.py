"""Live meshcat view of a running simulation: robot, contact forces, push arrow, CoM and DCM.

``LiveViewer.on_step(state)`` is meant to be called after every physics step. At most ``fps`` times per
wall-clock second it hands the state to a drawing thread and returns at once; the thread does the
kinematics and talks to the server, so the simulation does not wait for the viewer (a state that arrives
while the previous one is still being drawn replaces it). The DCM uses the CoM velocity differenced
between two drawn frames (simulated time), xi = c_xy + c_dot_xy / omega.
"""

from __future__ import annotations

import atexit
import threading
import time

import numpy as np

from eco_mpc.simulator import total_push_force
from eco_mpc.state import GroundTruth
from eco_mpc.viz import overlays as ov
from eco_mpc.viz.scene import RobotScene
from eco_mpc.viz.server import MeshcatServer
from eco_mpc.viz.track import ViewConfig


class LiveViewer:
    """Streams GroundTruths to a loopback meshcat server it owns.

    port: web port (None: first free from 7000). fps: redraw rate cap (Hz, in [1, 120]). pushes: the
    run's simulator.Push list, drawn as an arrow while each acts (``on_step`` may also be given the push
    force directly). realtime: hold a simulation that runs faster than real time back to real time
    (on_step sleeps), so that the motion is watchable. The server stops at ``close()``, at interpreter
    exit, or when this process dies.
    """

    def __init__(self, port: int | None = None, fps: float = 30.0, pushes=None, force_scale: float = 0.005,
                 push_scale: float = 0.01, server: MeshcatServer | None = None, quiet: bool = False,
                 realtime: bool = True):
        self.config = ViewConfig(fps=fps, force_scale=force_scale, push_scale=push_scale)
        self.pushes = list(pushes or [])
        self._own_server = server is None
        self.server = server or MeshcatServer(port).start()
        self.vis = self.server.visualizer()
        self.scene = RobotScene()
        self.frames_drawn = 0
        self._last_wall = -np.inf
        self._last_com: tuple[float, np.ndarray] | None = None
        self._closed = False
        self.realtime = realtime
        self._clock: tuple[float, float] | None = None  # (sim time, wall time) of the pacing reference
        self._draw_static()
        self._pending = None
        self._wake = threading.Condition()
        self._worker = threading.Thread(target=self._draw_loop, name="eco-mpc-live-viewer", daemon=True)
        self._worker.start()
        if not quiet:
            print(f"eco-mpc: live view at {self.server.web_url}")
        atexit.register(self.close)

    @property
    def url(self) -> str:
        return self.server.web_url

    def _draw_static(self) -> None:
        ov.add_static_scene(self.vis, self.scene)
        ov.setup_camera(self.vis)

    def push_force(self, t: float) -> np.ndarray:
        return total_push_force(self.pushes, t)

    def on_step(self, state: GroundTruth, push_force=None) -> bool:
        """Queue ``state`` for drawing if 1/fps wall seconds have passed since the last; True if queued."""
        if self._closed:
            return False
        if self.realtime:
            self._pace(state.t)
        now = time.perf_counter()
        if now - self._last_wall < 1.0 / self.config.fps:
            return False
        self._last_wall = now
        push = self.push_force(state.t) if push_force is None else np.asarray(push_force, dtype=float)
        with self._wake:
            self._pending = (state, push)
            self._wake.notify()
        return True

    def _pace(self, t: float) -> None:
        now = time.perf_counter()
        if self._clock is None or t < self._clock[0]:  # first state, or a new run from an earlier time
            self._clock = (t, now)
            return
        ahead = (t - self._clock[0]) - (now - self._clock[1])
        if ahead > 0.002:
            time.sleep(ahead)

    def _draw_loop(self) -> None:
        while True:
            with self._wake:
                while self._pending is None and not self._closed:
                    self._wake.wait()
                if self._pending is None:  # closed and nothing left to draw
                    return
                state, push = self._pending
                self._pending = None
            try:
                self.draw(state, push)
            except Exception as exc:  # a dead server must not stop the simulation
                print(f"eco-mpc: live view stopped: {exc}")
                with self._wake:
                    self._closed = True
                return

    def draw(self, state: GroundTruth, push_force: np.ndarray) -> None:
        """Draw one state now (no throttling)."""
        kin, vis, cfg = self.scene.kin, self.vis, self.config
        kin.set_frame(state.base_pos, state.base_quat, state.q)
        self.scene.show(vis)
        points = kin.contact_points()
        for i, path in enumerate(ov.CONTACT_ARROWS):
            f = state.contact_force[i] if state.contact[i] else np.zeros(3)
            vis[path].set_transform(ov.arrow_pose(points[i], f, cfg.force_scale).matrix())
        tip = state.base_pos - push_force * cfg.push_scale
        vis[ov.PUSH_ARROW].set_transform(ov.arrow_pose(tip, push_force, cfg.push_scale).matrix())
        com = kin.com()
        dcm = com[:2].copy()
        if self._last_com is not None and state.t > self._last_com[0]:
            dcm += (com[:2] - self._last_com[1][:2]) / (state.t - self._last_com[0]) / cfg.omega
        self._last_com = (state.t, com)
        vis[ov.COM_PATH].set_transform(ov.point_pose(com).matrix())
        vis[ov.COM_GROUND_PATH].set_transform(ov.point_pose((com[0], com[1], 0.001)).matrix())
        vis[ov.DCM_PATH].set_transform(ov.point_pose((dcm[0], dcm[1], com[2])).matrix())
        vis[ov.DCM_GROUND_PATH].set_transform(ov.point_pose((dcm[0], dcm[1], 0.0012)).matrix())
        vis[ov.CAMERA_RIG].set_transform(ov.camera_rig_pose(state.base_pos[:2]).matrix())
        self.frames_drawn += 1

    def close(self) -> None:
        """Draw the last queued state, stop the drawing thread and the server (idempotent)."""
        with self._wake:
            already = self._closed and not self._worker.is_alive()
            self._closed = True
            self._wake.notify()
        if already and self.server.proc is None:
            return
        self._worker.join(timeout=5.0)
        if self._own_server:
            self.server.stop()

    def __enter__(self) -> "LiveViewer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
