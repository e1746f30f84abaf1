"""``eco-mpc gait``: optimise one periodic gait, plot a gait file, list and check the gait library.

- ``eco-mpc gait optimize --speed 0.1 --out DIR`` solves the gait NLP of :mod:`planners.gait.problem`
  (progress lines on stdout, IPOPT's status at the end) and writes ``DIR/bruce_gait_v0.100.json``;
  exit code 4 when IPOPT did not converge (the file is still written, its status recorded).
- ``eco-mpc gait show FILE`` plots a stride (two steps) of a gait: joint angles, torques, power, CoM and
  base height, contact forces; it prints the gait's metrics and its check against Pinocchio. With
  ``--viz`` it also replays the gait in meshcat (a loopback server that stops ``--hold`` s after the
  replay), with ``--screenshot PNG`` it writes a headless Chromium shot of the replay instead.
- ``eco-mpc gait list [DIR]`` tabulates a library (default: the one in the package).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from eco_mpc.config import ConfigError

EXIT_NOT_CONVERGED = 4


def gait_file_name(speed: float) -> str:
    return f"bruce_gait_v{speed:.3f}.json"


def _nodes(text: str) -> tuple[int, int]:
    try:
        single, double = (int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--nodes {text!r}: expected SINGLE,DOUBLE interval counts, e.g. 20,4")
    return single, double


def add_gait_commands(sub) -> None:
    p = sub.add_parser("gait", help="offline gait optimisation and the gait library")
    gsub = p.add_subparsers(dest="gait_command", required=True)
    o = gsub.add_parser("optimize", help="optimise one periodic gait at a speed (IPOPT)")
    o.add_argument("--speed", type=float, required=True, help="forward speed, m/s in (0, 0.5]")
    o.add_argument("--out", required=True, help="folder for the gait file")
    o.add_argument("--nodes", type=_nodes, default=(20, 4), help="single,double support intervals (default 20,4)")
    o.add_argument("--init", default=None, help="start from this gait file, or 'library' for the stored gait "
                                                "nearest in speed (default: a kinematic guess)")
    o.add_argument("--max-iter", type=int, default=600, help="IPOPT iterations per stage")
    o.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                   help="a gait setting (planners.gait.GaitSettings), e.g. single_time=0.16,0.26 or "
                        "clearance=0.02; repeatable")
    o.add_argument("--overwrite", action="store_true", help="replace an existing gait file")
    o.set_defaults(func=cmd_optimize)
    s = gsub.add_parser("show", help="plot a gait file and print its metrics and check")
    s.add_argument("path", metavar="FILE")
    s.add_argument("--out", default=None, help="PNG to write (default: FILE with .png)")
    s.add_argument("--no-check", action="store_true", help="skip the check against Pinocchio")
    s.add_argument("--viz", action="store_true", help="also replay the gait in meshcat (served on 127.0.0.1)")
    s.add_argument("--steps", type=int, default=4, help="steps replayed with --viz or --screenshot (default 4)")
    s.add_argument("--hold", type=float, default=30.0,
                   help="seconds the meshcat server stays up after the replay, for scrubbing (default 30)")
    s.add_argument("--screenshot", default=None, metavar="PNG",
                   help="write a headless Chromium screenshot of the replay's first frame (no waiting)")
    s.add_argument("--port", type=int, default=None, help="meshcat web port (default: the first free from 7000)")
    s.set_defaults(func=cmd_show)
    lst = gsub.add_parser("list", help="the gaits of a library folder")
    lst.add_argument("path", nargs="?", default=None, metavar="DIR", help="default: the package's library")
    lst.set_defaults(func=cmd_list)


def settings_overrides(items: list[str]) -> dict:
    """``--set FIELD=VALUE`` items as GaitSettings keywords (values read as YAML; lists become tuples)."""
    import dataclasses

    import yaml

    from planners.gait import GaitSettings

    flags = {"speed": "--speed", "n_single": "--nodes", "n_double": "--nodes", "max_iter": "--max-iter"}
    fields = {f.name for f in dataclasses.fields(GaitSettings)} - set(flags)
    out = {}
    for item in items:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep:
            raise ConfigError(f"--set {item!r}: expected FIELD=VALUE")
        if key in flags:
            raise ConfigError(f"--set {key}: use {flags[key]}")
        if key not in fields:
            raise ConfigError(f"--set {key}: not a gait setting; known: {', '.join(sorted(fields))}")
        bare_list = "," in text and not text.lstrip().startswith(("[", "{"))
        value = _numbers(yaml.safe_load(f"[{text}]" if bare_list else text))
        out[key] = tuple(value) if isinstance(value, list) else value
    return out


def _numbers(value):
    """YAML 1.1 reads 1e-6 as a string: such strings become floats (in lists and mappings too)."""
    if isinstance(value, list):
        return [_numbers(v) for v in value]
    if isinstance(value, dict):
        return {k: _numbers(v) for k, v in value.items()}
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def _start_gait(spec: str, speed: float):
    from planners.gait import Gait, GaitLibrary

    if spec == "library":
        lib = GaitLibrary.load()
        return min(lib.gaits, key=lambda g: abs(g.speed - speed))
    return Gait.load(spec)


def cmd_optimize(args) -> int:
    from eco_mpc.provenance import git_commit, package_versions
    from planners.gait import GaitProblem, GaitSettings, solution_to_gait
    from planners.gait.problem import guess_from_gait

    out_dir = Path(args.out)
    if out_dir.exists() and not out_dir.is_dir():
        raise ConfigError(f"--out {out_dir} is a file; it names the folder for the gait file")
    target = out_dir / gait_file_name(args.speed)
    if target.exists() and not args.overwrite:
        raise ConfigError(f"{target} already exists; pass --overwrite to replace it")
    if args.max_iter < 1:
        raise ConfigError(f"--max-iter {args.max_iter} must be >= 1")
    settings = GaitSettings(speed=args.speed, n_single=args.nodes[0], n_double=args.nodes[1], max_iter=args.max_iter,
                            **settings_overrides(args.set))
    settings.check()
    start = _start_gait(args.init, args.speed) if args.init else None
    guess = guess_from_gait(start, settings) if start is not None else None
    t0 = time.perf_counter()
    print(f"eco-mpc gait optimize: {args.speed:g} m/s, {settings.n_single}+{settings.n_double} intervals, "
          f"start {'from ' + str(args.init) if args.init else 'from a kinematic guess'}", flush=True)
    problem = GaitProblem(settings)

    def progress(stage, iteration, objective, violation):
        print(f"  [{time.perf_counter() - t0:6.1f} s] {stage:13s} iteration {iteration:4d}: objective "
              f"{objective:9.4f} J/m, infeasibility {violation:.1e}", flush=True)

    solution = problem.solve(guess, progress=progress, progress_every=25)
    elapsed = time.perf_counter() - t0
    prov = {"commit": git_commit(), "versions": package_versions(), "wall_time_s": elapsed,
            "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "started_from": str(args.init) if args.init else "kinematic guess",
            "command": (f"eco-mpc gait optimize --speed {args.speed:g} --nodes {args.nodes[0]},{args.nodes[1]} "
                        f"--max-iter {args.max_iter}" + (f" --init {args.init}" if args.init else ""))}
    try:
        import casadi

        prov["versions"]["casadi"] = casadi.__version__
    except ImportError:  # pragma: no cover
        pass
    gait = solution_to_gait(solution, problem.dyn, prov)
    gait.save(target)
    st, m = solution.stats, gait.metrics
    print(f"IPOPT status: {st['status']} ({st['iterations']} iterations, {elapsed:.1f} s, constraint violation "
          f"{st['constraint_violation']:.1e})")
    print(f"gait: step {gait.step_time:.3f} s ({gait.single_time:.3f} single + {gait.double_time:.3f} double), "
          f"length {gait.step_length:.4f} m, width {gait.step_width:.3f} m; predicted power "
          f"{m['predicted_power_w']:.3f} W ({m['energy_per_metre_j']:.2f} J/m), stance knee "
          f"{m['knee_stance_mean_rad']:.2f} rad, base height {m['base_height_mean_m']:.3f} m")
    print(f"wrote {target}")
    if not st["success"]:
        print(f"eco-mpc gait optimize: IPOPT did not converge ({st['status']}): exit code {EXIT_NOT_CONVERGED}",
              file=sys.stderr)
        return EXIT_NOT_CONVERGED
    return 0


def cmd_show(args) -> int:
    from eco_mpc.outputs import check_file_out
    from planners.gait import Gait

    gait = Gait.load(args.path)
    out = check_file_out(args.out or Path(args.path).with_suffix(".png"), (".png",))
    if args.screenshot:
        check_file_out(args.screenshot, (".png",), "--screenshot")
    if args.steps < 1:
        raise ConfigError(f"--steps {args.steps} must be >= 1")
    if args.hold < 0:
        raise ConfigError(f"--hold {args.hold:g} s must be >= 0")
    if args.port is not None and not (1024 <= args.port <= 65535):
        raise ConfigError(f"--port {args.port} must be in [1024, 65535]")
    plot_gait(gait, out, title=Path(args.path).name)
    for k, v in gait.metrics.items():
        print(f"  {k:26s} {v:.5g}" if isinstance(v, float) else f"  {k:26s} {v}")
    solver = gait.provenance.get("solver") or {}
    if solver:
        print(f"  {'solver':26s} {solver.get('status')} ({solver.get('iterations')} iterations, "
              f"{solver.get('solve_time_s', 0.0):.1f} s)")
    if not args.no_check:
        from planners.gait.verify import verify

        for k, v in verify(gait).items():
            print(f"  check {k:20s} {v:.2e}")
    print(f"wrote {out}")
    if args.viz or args.screenshot:
        return _replay(gait, args)
    return 0


def _replay(gait, args) -> int:
    from eco_mpc.viz.gait_replay import replay_gait
    from eco_mpc.viz.screenshot import ScreenshotError
    from eco_mpc.viz.server import ServerError

    try:
        replay_gait(gait, Path(args.path).name, steps=args.steps, hold_s=args.hold,
                    screenshot_png=args.screenshot, port=args.port)
    except (ServerError, ScreenshotError) as exc:
        print(f"eco-mpc: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("eco-mpc gait show: stopped")
    if args.screenshot:
        print(f"wrote {args.screenshot}")
    return 0


def cmd_list(args) -> int:
    from planners.gait import GaitLibrary

    lib = GaitLibrary.load(args.path)
    print(f"{'speed':>6s} {'power W':>8s} {'J/m':>6s} {'step s':>7s} {'length m':>9s} {'width m':>8s} "
          f"{'knee rad':>9s} {'base m':>7s} {'solve s':>8s}  status")
    for g in lib.gaits:
        m, s = g.metrics, g.provenance.get("solver") or {}
        print(f"{g.speed:6.3f} {m.get('predicted_power_w', float('nan')):8.3f} "
              f"{m.get('energy_per_metre_j', float('nan')):6.2f} {g.step_time:7.3f} {g.step_length:9.4f} "
              f"{g.step_width:8.3f} {m.get('knee_stance_mean_rad', float('nan')):9.3f} "
              f"{m.get('base_height_mean_m', float('nan')):7.3f} {s.get('solve_time_s', float('nan')):8.1f}  "
              f"{s.get('status', '?')}")
    return 0


def plot_gait(gait, out, title: str = "") -> Path:
    """A stride (two steps) of ``gait`` sampled at 1 kHz: joint angles, torques, power, heights, forces."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from models.bruce_data import CONTACT_POINTS, LEG_JOINT_NAMES
    from planners.gait import GaitReference

    ref = GaitReference(gait)
    t = np.arange(0.0, 2 * gait.step_time, 0.001)
    s = ref.sample(t)
    power = s.tau * s.qd
    fig, axes = plt.subplots(5, 1, figsize=(10, 14), sharex=True)
    colours = plt.cm.tab10(np.arange(5))
    for j, name in enumerate(LEG_JOINT_NAMES):
        style = "-" if name.endswith("_l") else "--"
        c = colours[j % 5]
        axes[0].plot(t, s.q[:, j], style, color=c, label=name)
        axes[1].plot(t, s.tau[:, j], style, color=c, label=name)
        axes[2].plot(t, power[:, j], style, color=c, lw=0.8)
    axes[2].plot(t, np.abs(power).sum(1), "k", lw=1.6, label="sum |tau qdot|")
    axes[3].plot(t, s.com[:, 2], label="CoM height")
    axes[3].plot(t, s.base_pos[:, 2], label="base height")
    for i, name in enumerate(CONTACT_POINTS):
        axes[4].plot(t, s.forces[:, i, 2], label=f"{name} fz")
    axes[4].plot(t, np.linalg.norm(s.forces[:, :, :2], axis=2).sum(1), "k:", label="sum |f tangential|")
    labels = ("joint angle (rad)", "torque (N m)", "joint power (W)", "height (m)", "contact force (N)")
    for ax, lab in zip(axes, labels):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        for td, _, _ in ref.touchdowns(t[-1]):
            ax.axvline(td, color="grey", lw=0.6, ls=":")
    axes[0].legend(ncol=5, fontsize=7, loc="upper center")
    axes[2].legend(fontsize=8)
    axes[3].legend(fontsize=8)
    axes[4].legend(ncol=5, fontsize=7)
    axes[-1].set_xlabel("time (s); dotted lines: touchdowns; solid: left leg, dashed: right leg")
    m = gait.metrics
    fig.suptitle(f"{title}\n{gait.speed:g} m/s, step {gait.step_time:.3f} s x {gait.step_length:.3f} m, width "
                 f"{gait.step_width:.3f} m; predicted {m.get('predicted_power_w', float('nan')):.3f} W, "
                 f"knee {m.get('knee_stance_mean_rad', float('nan')):.2f} rad, base "
                 f"{m.get('base_height_mean_m', float('nan')):.3f} m", fontsize=10)
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out
