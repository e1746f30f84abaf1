"""meshcat visualisation of the bench: live view of a run, replay of recorded runs and sweeps, screenshots.

Everything is served on 127.0.0.1 by a server process that ends with its owner. meshcat is imported only
when a viewer is made, so ``import eco_mpc.viz`` stays cheap.
"""

from __future__ import annotations

__all__ = ["LiveViewer", "MeshcatServer", "ReplayPainter", "RobotScene", "ViewConfig", "build_track",
           "load_run", "run_dirs", "screenshot"]


def __getattr__(name):
    if name == "LiveViewer":
        from eco_mpc.viz.live import LiveViewer

        return LiveViewer
    if name == "MeshcatServer":
        from eco_mpc.viz.server import MeshcatServer

        return MeshcatServer
    if name == "ReplayPainter":
        from eco_mpc.viz.replay import ReplayPainter

        return ReplayPainter
    if name == "RobotScene":
        from eco_mpc.viz.scene import RobotScene

        return RobotScene
    if name in ("ViewConfig", "build_track"):
        from eco_mpc.viz import track

        return getattr(track, name)
    if name in ("load_run", "run_dirs"):
        from eco_mpc.viz import runs

        return getattr(runs, name)
    if name == "screenshot":
        from eco_mpc.viz.screenshot import screenshot

        return screenshot
    raise AttributeError(f"module 'eco_mpc.viz' has no attribute {name!r}")
