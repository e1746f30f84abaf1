"""Timing of the viewer's parts: ``python -m benchmarks.viz_timing [--seconds S]``.

Prints: the replay track build time for an S-second stand run, the animation build time, one live
frame's drawing time (kinematics + transforms to the server), and one headless Chromium screenshot.
"""

from __future__ import annotations

import argparse
import tempfile
import time


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--seconds", type=float, default=5.0, help="length of the recorded stand run (s)")
    a = p.parse_args(argv)

    from eco_mpc.registry import make_controller
    from eco_mpc.runner import run_controller
    from eco_mpc.simulator import Push
    from eco_mpc.viz.live import LiveViewer
    from eco_mpc.viz.replay import ReplayPainter
    from eco_mpc.viz.runs import load_run
    from eco_mpc.viz.scene import RobotScene
    from eco_mpc.viz.screenshot import find_chromium, screenshot
    from eco_mpc.viz.track import build_track

    with tempfile.TemporaryDirectory() as tmp:
        result = run_controller(make_controller("stand"), a.seconds, pushes=[Push(1.0, 0.1, (0.0, 8.0, 0.0))])
        result.save(tmp)
        run = load_run(tmp)
        scene = RobotScene()
        t0 = time.perf_counter()
        track = build_track(run, scene)
        t_track = time.perf_counter() - t0
        viewer = LiveViewer(quiet=True, realtime=False)
        try:
            painter = ReplayPainter(viewer.vis, scene)
            painter.draw(track, run.label)
            t0 = time.perf_counter()
            anim = painter.animation(track)
            t_anim = time.perf_counter() - t0
            t0 = time.perf_counter()
            viewer.vis.set_animation(anim, play=False)
            t_send = time.perf_counter() - t0
            state = _state(run, len(run.t) // 2)
            n = 30
            t0 = time.perf_counter()
            for _ in range(n):
                viewer.draw(state, state.base_pos * 0)
            t_draw = (time.perf_counter() - t0) / n
            shot = None
            if find_chromium():
                t0 = time.perf_counter()
                screenshot(viewer.url, f"{tmp}/bench.png")
                shot = time.perf_counter() - t0
        finally:
            viewer.close()
    print(f"replay track, {run.t[-1]:.3g} s recorded at 1 kHz -> {len(track)} frames: {t_track * 1e3:.1f} ms")
    print(f"animation build: {t_anim * 1e3:.1f} ms, send: {t_send * 1e3:.1f} ms")
    print(f"live frame draw ({len(scene.geoms)} geoms + overlays): {t_draw * 1e3:.2f} ms")
    print(f"headless Chromium screenshot: {shot:.2f} s" if shot is not None else "screenshot: no Chromium")
    return 0


def _state(run, i):
    from eco_mpc.state import GroundTruth

    tr = run.trajectory
    return GroundTruth(t=float(tr["t"][i]), q=tr["q"][i], qdot=tr["qdot"][i], base_pos=tr["base_pos"][i],
                      base_quat=tr["base_quat"][i], base_lin_vel=tr["base_lin_vel"][i],
                      base_ang_vel=tr["base_ang_vel"][i], contact=tr["contact"][i], contact_force=tr["contact_force"][i],
                      tau=tr["tau"][i])


if __name__ == "__main__":
    raise SystemExit(main())
