"""``eco-mpc view RUN_DIR``: replay a recorded run, or a sweep of runs one after another, in meshcat.

RUN_DIR is a run directory (summary.json + trajectory.npz) or a sweep directory whose sub-folders are run
directories (played in sorted order, each announced on the console and on a label in the scene). The
server listens on 127.0.0.1 only and stops with the command.

Modes:
* interactive (default): prints the URL, waits for a browser, sends each case as a meshcat animation at
  ``--speed`` (scrub it in the viewer's "Animations" controls), then keeps serving until Ctrl-C or for
  ``--hold`` seconds; ``--loop`` repeats the case(s) until Ctrl-C.
* ``--screenshot PNG``: draws the frame at ``--start`` (default: the first) and writes it as a PNG through
  headless Chromium, then exits. For a sweep each case gets its own file, PNG's stem + '_' + case name.

What is drawn: the robot's MuJoCo geoms; green arrows = floor forces on the toe/heel points (5 mm/N);
magenta arrow = the push while it acts, ending at the pelvis (10 mm/N); gold sphere = CoM, cyan sphere =
DCM (c + c_dot/omega, omega = sqrt(9.81/z_c) 1/s with the run's own CoM height z_c, 0.365 m if it has none), each with a disc below it on the floor; blue/red foot
marks = left/right footsteps, actual ones (from the contact flags) appearing at touchdown, translucent
ones = planned, read from footsteps.json or plan.npz in the run directory when present (formats in
eco_mpc.viz.footsteps). The label over the robot (also printed) names the case, its push and its outcome.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

from eco_mpc.config import VIEW_SECTIONS, add_config_options, build, check_flag_conflicts, load_sections


def add_view_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("view", help="replay a run directory (or a sweep of them) in meshcat", description=__doc__)
    p.add_argument("run_dir", metavar="RUN_DIR", help="run directory, or a sweep directory of runs")
    p.add_argument("--speed", type=float, default=1.0, help="replay speed factor (default 1 = real time)")
    p.add_argument("--start", type=float, default=None, help="first simulated time shown (s)")
    p.add_argument("--end", type=float, default=None, help="last simulated time shown (s)")
    p.add_argument("--loop", action="store_true", help="repeat until Ctrl-C")
    p.add_argument("--port", type=int, default=None, help="web port on 127.0.0.1 (default: first free from 7000)")
    p.add_argument("--fps", type=float, default=30.0, help="display frames per second of the animation")
    p.add_argument("--hold", type=float, default=None,
                   help="after playing, keep serving this many seconds (default: until Ctrl-C)")
    p.add_argument("--screenshot", metavar="PNG", default=None,
                   help="write the frame at --start to PNG with headless Chromium and exit")
    p.add_argument("--size", default="800x600", help="screenshot size WIDTHxHEIGHT (default 800x600)")
    add_config_options(p, VIEW_SECTIONS, "view.force_scale=0.01")
    p.set_defaults(func=cmd_view, flag_defaults={d: p.get_default(d) for d in VIEW_FLAG_FIELDS})
    return p


#: flags that are shorthands for fields of the 'view' section
VIEW_FLAG_FIELDS = {"fps": "view.fps", "speed": "view.speed"}


def view_config(args):
    """The ViewConfig of a view command: the flags, then --config, then --set."""
    from eco_mpc.viz.track import ViewConfig

    values = load_sections(args.config, args.set, VIEW_SECTIONS)
    check_flag_conflicts(values, args, VIEW_FLAG_FIELDS, args.flag_defaults)
    return build(ViewConfig, values.get("view"), "view", base=ViewConfig(fps=args.fps, speed=args.speed))


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"--size {text!r} must look like 800x600") from None
    return w, h


def _check_args(args) -> None:
    if args.start is not None and args.end is not None and args.end < args.start:
        raise ValueError(f"--end {args.end:g} s is before --start {args.start:g} s")
    if args.start is not None and args.start < 0:
        raise ValueError(f"--start {args.start:g} s must be >= 0")
    if args.hold is not None and args.hold < 0:
        raise ValueError(f"--hold {args.hold:g} s must be >= 0")
    if args.port is not None and not (1024 <= args.port <= 65535):
        raise ValueError(f"--port {args.port} must be in [1024, 65535]")


def cmd_view(args) -> int:
    from eco_mpc.viz.runs import run_dirs

    _check_args(args)
    if args.screenshot:
        from eco_mpc.outputs import check_file_out

        check_file_out(args.screenshot, (".png",), "--screenshot")
    cases = run_dirs(args.run_dir)  # errors (missing dir, no trajectory) before any server starts
    config = view_config(args)
    size = _size(args.size)
    from eco_mpc.viz.screenshot import ScreenshotError
    from eco_mpc.viz.server import MeshcatServer, ServerError

    try:
        with MeshcatServer(args.port) as server:
            if args.screenshot:
                return _screenshots(server, cases, config, args, size)
            return _interactive(server, cases, config, args)
    except (ServerError, ScreenshotError) as exc:
        print(f"eco-mpc: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("eco-mpc view: stopped")
        return 0


def _prepare(vis, scene, path, config, args):
    from eco_mpc.viz.replay import ReplayPainter
    from eco_mpc.viz.runs import load_run
    from eco_mpc.viz.track import build_track, lip_height_of

    run = load_run(path)
    # the DCM overlay uses the LIP height of the run's own controller
    config = replace(config, lip_height=lip_height_of(run.summary, config.lip_height))
    track = build_track(run, scene, config, args.start, args.end)
    painter = ReplayPainter(vis, scene, config)
    painter.draw(track, run.label)
    return run, track, painter


def _screenshots(server, cases, config, args, size) -> int:
    from eco_mpc.viz.scene import RobotScene
    from eco_mpc.viz.screenshot import screenshot

    vis = server.visualizer()
    scene = RobotScene()
    target = Path(args.screenshot)
    for path in cases:
        run, track, painter = _prepare(vis, scene, path, config, args)
        out = target if len(cases) == 1 else target.with_name(f"{target.stem}_{path.name}{target.suffix or '.png'}")
        screenshot(server.web_url, out, *size)
        print(f"eco-mpc view: {run.label} at t = {track.times[0]:.3f} s -> {out}")
    return 0


def _interactive(server, cases, config, args) -> int:
    from eco_mpc.viz.scene import RobotScene

    vis = server.visualizer()
    scene = RobotScene()
    print(f"eco-mpc view: open {server.web_url} (waiting for a browser; Ctrl-C quits)")
    vis.wait()
    while True:
        for i, path in enumerate(cases):
            run, track, painter = _prepare(vis, scene, path, config, args)
            print(f"eco-mpc view: [{i + 1}/{len(cases)}] {run.label}  "
                  f"({track.times[0]:.2f}-{track.times[-1]:.2f} s at x{config.speed:g})")
            painter.play(track)
            time.sleep(len(track) / config.fps + 0.5)
        if not args.loop:
            break
    if args.hold is None:
        print("eco-mpc view: scrub in the viewer's Animations controls; Ctrl-C quits")
        while True:
            time.sleep(3600)
    time.sleep(args.hold)
    return 0
