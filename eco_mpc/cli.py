"""The ``eco-mpc`` command line.

Exit codes: 0 done; 2 a bad argument, config value, input file or output path (the message names it
and what was expected; nothing was simulated); 3 ``stand`` or ``walk`` finished and the robot fell
(the summary and the run directory are still written); 130 interrupted.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

from eco_mpc.config import (RUN_SECTIONS, ConfigError, add_config_options, build, command_parser_class,
                            load_run_sections)
from eco_mpc.provenance import dumps

EXIT_OK = 0
EXIT_ERROR = 2
EXIT_FELL = 3
WALK_DEFAULT_SPEED = 0.1


def _add_run_options(p: argparse.ArgumentParser, default_duration: float) -> None:
    p.add_argument("--duration", type=float, default=default_duration, help="simulated seconds")
    p.add_argument("--seed", type=int, default=0, help="seed of the initial perturbation and noises")
    p.add_argument("--out", default=None, help="run directory: summary.json, trajectory.npz (docs/outputs.md)")
    p.add_argument("--overwrite", action="store_true", help="replace the run already in --out")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON line, last on stdout")
    add_config_options(p, RUN_SECTIONS, "actuator.delay_s=0.005")


def _add_stress_options(p: argparse.ArgumentParser) -> None:
    from eco_mpc.schedules import argparse_type, parse_push, parse_schedule

    p.add_argument("--commands", type=argparse_type(parse_schedule), default=None, metavar="SCHEDULE",
                   help="a command schedule instead of --speed/--vy/--yaw-rate: '0:0.1,6:0.2,12:stop,15:0.1' "
                        "(T:VX, T:VX:VY:YAW or T:stop) or a YAML file of such events")
    p.add_argument("--push", type=argparse_type(parse_push), action="append", default=[], metavar="PUSH",
                   help="a pelvis push, repeatable: 't=6,dir=90,impulse=1.0,duration=0.1' (dir in deg in the "
                        "heading frame, 0 forward, 90 left; impulse in N s or force=N; duration in s, 0.1 default)")


def _stress_options(args):
    """(command events or None, push triggers) from --commands and --push, checked against the run."""
    from eco_mpc.schedules import TimedPushTrigger, check_pushes, check_schedule

    commands = None
    if args.commands:
        given = [name for name, value, default in (("--speed", args.speed, WALK_DEFAULT_SPEED),
                                                   ("--vy", args.vy, 0.0), ("--yaw-rate", args.yaw_rate, 0.0))
                 if value != default]
        if given:
            raise ConfigError(f"--commands gives the whole command: drop {', '.join(given)}")
        check_schedule(args.commands, args.duration)
        commands = args.commands
    check_pushes(args.push, args.duration)
    return commands, [TimedPushTrigger(args.push)] if args.push else []


def _schedule_text(events) -> str:
    return ",".join(f"{e.t_s:g}:stop" if e.stop else f"{e.t_s:g}:{e.vx:g}:{e.vy:g}:{e.yaw_rate:g}" for e in events)


def _configs(args, spec: str):
    """(SimConfig, actuator overrides, the validated controller section) from --config/--set. The
    actuator section holds OVERRIDES of the controller's own actuator settings (a policy's torque
    clamp stays unless named); they are checked here so a bad value fails before any simulation."""
    from eco_mpc.actuator import ActuatorConfig
    from eco_mpc.registry import controller_settings
    from eco_mpc.simulator import SimConfig

    values = load_run_sections(args.config, args.set)
    sim = build(SimConfig, values.get("sim"), "sim")
    overrides = values.get("actuator") or {}
    if not isinstance(overrides, dict):
        raise ConfigError(f"actuator: expected a section of fields, got {overrides!r}")
    checked = build(ActuatorConfig, overrides, "actuator")
    options = values.get("controller") or {}
    controller_settings(spec, options)
    return sim, {k: getattr(checked, k) for k in overrides}, options


def _check_duration(duration: float) -> None:
    if not (0.0 < duration <= 3600.0):
        raise ConfigError(f"--duration {duration:g} s must be in (0, 3600]")


def _quiet_stdout(args):
    """With --json, whatever a library prints during the run goes to stderr, off the JSON line."""
    import contextlib

    from eco_mpc.report import library_output_to_stderr

    return library_output_to_stderr() if args.json else contextlib.nullcontext()


def _finish(command: str, result, args) -> int:
    """Print the summary (and the JSON line last); the exit code says whether the robot fell."""
    from eco_mpc.report import summary_lines

    for line in summary_lines(result.summary):
        print(line)
    if args.json:
        print(dumps(result.summary))
    s = result.summary
    if s.get("fell"):
        print(f"eco-mpc {command}: the robot fell ({s.get('fall_reason')}) at {s.get('fall_time_s') or 0.0:.3f} s: "
              f"exit code {EXIT_FELL}", file=sys.stderr)
        return EXIT_FELL
    return EXIT_OK


def cmd_stand(args) -> int:
    from eco_mpc.outputs import check_run_dir
    from eco_mpc.registry import make_controller
    from eco_mpc.runner import run_controller

    _check_duration(args.duration)
    check_run_dir(args.out, args.overwrite)
    sim, actuator, ctrl_values = _configs(args, "stand")
    controller = make_controller("stand", **ctrl_values)
    with _quiet_stdout(args):
        result = run_controller(controller, args.duration, seed=args.seed, sim_config=sim, actuator_overrides=actuator)
    if args.out:
        result.save(args.out)
    print(f"eco-mpc stand: {args.duration:g} s, seed {args.seed}")
    return _finish("stand", result, args)


def _with_gait(args, spec: str, options: dict) -> dict:
    """The controller section with --gait's walker gait (the MPC walker only; refused where --config,
    --set or the spec also name it)."""
    from eco_mpc.registry import controller_kind, controller_settings, spec_options

    if args.gait is None:
        return options
    if controller_kind(spec) != "mpc":
        raise ConfigError(f"--gait is for --controller mpc, not {args.controller!r}")
    if "gait" in options or "gait" in spec_options(spec):
        raise ConfigError("controller.gait is given twice, by --gait and by --config/--set or the spec; give it once")
    options = {**options, "gait": args.gait}
    controller_settings(spec, options)
    return options


def cmd_walk(args) -> int:
    from eco_mpc.outputs import check_run_dir
    from eco_mpc.registry import make_controller
    from eco_mpc.report import command_tracking
    from eco_mpc.runner import CommandEvent, run_controller
    from eco_mpc.walk_checks import check_command

    _check_duration(args.duration)
    commands, pushes = _stress_options(args)
    check_command(args.speed, args.vy, args.yaw_rate)
    if args.window_start < 0:
        raise ConfigError(f"--window-start {args.window_start:g} s must be >= 0")
    check_run_dir(args.out, args.overwrite)
    spec = args.controller
    if spec == "policy":
        if not args.policy:
            raise ConfigError("--controller policy needs --policy PATH")
        spec = f"policy:{args.policy}"
    elif args.policy:
        raise ConfigError(f"--policy is for --controller policy, not {args.controller!r}")
    sim, actuator, options = _configs(args, spec)
    options = _with_gait(args, spec, options)
    controller = make_controller(spec, **options)
    commands = commands or [CommandEvent(0.0, args.speed, args.vy, args.yaw_rate)]
    window = min(args.window_start, args.duration / 2)
    viewer = None
    if args.viz:
        from eco_mpc.viz import LiveViewer

        viewer = LiveViewer()
    try:
        with _quiet_stdout(args):
            result = run_controller(controller, args.duration, seed=args.seed, sim_config=sim,
                                    actuator_overrides=actuator, commands=commands, window_start_s=window,
                                    on_step=viewer.on_step if viewer else None, push_triggers=pushes)
    finally:
        if viewer is not None:
            viewer.close()
    s = result.summary
    s["command"] = None if args.commands else {"vx": args.speed, "vy": args.vy, "yaw_rate": args.yaw_rate}
    s["commands"] = [dataclasses.asdict(e) for e in commands]
    s["window_clamped_from_s"] = args.window_start if window < args.window_start else None
    s.update(command_tracking(result.trajectory, window))
    if args.out:
        result.save(args.out)
        extra = getattr(controller, "save_plan", None)
        if extra is not None:
            extra(args.out, result.trajectory)
    what = (f"commands {_schedule_text(commands)}" if args.commands else
            f"vx {args.speed:g} m/s, vy {args.vy:g} m/s, yaw rate {args.yaw_rate:g} rad/s")
    print(f"eco-mpc walk: controller {args.controller}, {what}, {args.duration:g} s, seed {args.seed}"
          + "".join(f", push t={p.t_s:g} s dir={p.direction_deg:g} deg {p.impulse_ns:g} N s" for p in args.push))
    return _finish("walk", result, args)


def cmd_policy_info(args) -> int:
    from rl_bridge.info import policy_info

    info = policy_info(args.path)
    for k, v in info.items():
        print(f"  {k:18s} {v}")
    return 0


def cmd_policy_export(args) -> int:
    from eco_mpc.outputs import check_file_out
    from rl_bridge.exporters import export_policy
    from rl_bridge.policies import detect_format

    suffixes = (".onnx",) if args.format == "onnx" else (".pt", ".jit")
    detect_format(args.path)  # a missing or unreadable input is refused before anything is written
    out = check_file_out(args.out, suffixes, "--out", overwrite=args.overwrite)
    report = export_policy(args.path, args.format, out)
    print(f"eco-mpc policy export: {args.path} -> {report['out']} ({args.format}); actions equal to the "
          f"checkpoint's within {report['max_abs_diff']:.2g} (limit 1e-05) on {report['samples']} observations")
    return 0


def cmd_config_show(args) -> int:
    from eco_mpc.config_show import show

    print(show(controller=args.controller, section=args.section, algo=args.algo, config_path=args.config,
               overrides=args.set, as_json=args.json))
    return 0


class _VersionAction(argparse.Action):
    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        print(version_text())
        parser.exit()


def version_text() -> str:
    """'eco-mpc 0.1.0' and the versions of Python and of the key dependencies (absent ones left out)."""
    from eco_mpc.provenance import package_versions

    v = package_versions()
    head = f"eco-mpc {v.pop('eco_mpc', 'unknown')}"
    return head + "\n" + "\n".join(f"  {k:12s} {val}" for k, val in v.items())


EPILOG = ("exit codes: 0 done; 2 bad argument, config value, input or output path (nothing simulated); "
          "3 stand/walk: the robot fell; 130 interrupted. `eco-mpc config show` lists every config field.")


def build_parser() -> argparse.ArgumentParser:
    parser = command_parser_class()(prog="eco-mpc", description="BRUCE control lab: MPC walking, learned "
                                    "policies, energy and push-recovery benchmarks in MuJoCo.", epilog=EPILOG)
    parser.add_argument("--version", action=_VersionAction, help="package and key dependency versions")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("stand", help="hold the vendor stance by joint PD", epilog=EPILOG)
    _add_run_options(p, 10.0)
    p.set_defaults(func=cmd_stand)

    p = sub.add_parser("walk", help="walk with a controller at a velocity command", epilog=EPILOG)
    p.add_argument("--controller", default="mpc", help="mpc | policy | stand | py:MODULE:FACTORY")
    p.add_argument("--policy", default=None, help="policy file (ECO/rsl_rl checkpoint, TorchScript, ONNX)")
    p.add_argument("--speed", type=float, default=WALK_DEFAULT_SPEED,
                   help="forward speed command vx, m/s in [-0.3, 0.3]")
    p.add_argument("--vy", type=float, default=0.0, help="lateral speed command, m/s in [-0.15, 0.15]")
    p.add_argument("--yaw-rate", type=float, default=0.0, help="yaw rate command, rad/s in [-0.6, 0.6]")
    p.add_argument("--window-start", type=float, default=5.0,
                   help="speed and power are averaged from this time to the end, s (at most half the run)")
    p.add_argument("--gait", choices=("dcm", "library"), default=None,
                   help="the MPC walker's gait (controller.gait): dcm (the DCM planner's steps, the default) or "
                        "library (the offline gait library tracked under the DCM feedback)")
    p.add_argument("--viz", action="store_true", help="stream the run to meshcat")
    _add_stress_options(p)
    _add_run_options(p, 10.0)
    p.set_defaults(func=cmd_walk)

    from eco_mpc.viz.cli import add_view_parser

    add_view_parser(sub)

    p = sub.add_parser("policy", help="inspect and export learned policies")
    psub = p.add_subparsers(dest="policy_command", required=True)
    pi = psub.add_parser("info", help="format, layer sizes, observation spec and action size")
    pi.add_argument("path")
    pi.set_defaults(func=cmd_policy_info)
    pe = psub.add_parser("export", help="a training checkpoint's actor as ONNX or TorchScript, checked to "
                                        "give the same actions within 1e-5")
    pe.add_argument("path", metavar="FILE", help="training checkpoint (.pt)")
    pe.add_argument("--format", choices=("onnx", "torchscript"), required=True)
    pe.add_argument("--out", required=True, metavar="PATH", help="file to write (.onnx, or .pt/.jit)")
    pe.add_argument("--overwrite", action="store_true", help="replace an existing --out file")
    pe.set_defaults(func=cmd_policy_export)

    p = sub.add_parser("config", help="every config field with its default, unit and range")
    csub = p.add_subparsers(dest="config_command", required=True)
    cs = csub.add_parser("show", help="print every field of every section (or one controller's, one section's)")
    cs.add_argument("--controller", default=None, help="stand | mpc | policy: only this controller's section")
    cs.add_argument("--section", default=None, help="only this section, e.g. sim, controller, env.randomization")
    cs.add_argument("--algo", default="ppo_lag", help="the training algorithm whose settings the algorithm "
                                                     "section shows")
    cs.add_argument("--json", action="store_true", help="one JSON list of fields instead of the table")
    add_config_options(cs, RUN_SECTIONS + ("env", "algorithm", "runner", "view"), "sim.gyro_noise=0.01")
    cs.set_defaults(func=cmd_config_show)

    from eco_mpc.bench.cli import add_bench_commands

    add_bench_commands(sub)

    from rl_bridge.train_cli import add_train_commands

    add_train_commands(sub)

    from rl_bridge.distill.cli import add_distill_command

    add_distill_command(sub)

    from rl_bridge.runners.curves import add_curves_command

    add_curves_command(sub)

    from eco_mpc.gait_cli import add_gait_commands

    add_gait_commands(sub)
    return parser


def error_message(exc: BaseException) -> str:
    """An exception as one line for the user (a KeyError without its quotes)."""
    if isinstance(exc, KeyError) and exc.args:
        return str(exc.args[0])
    return str(exc) or type(exc).__name__


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ConfigError, ValueError, KeyError, OSError, ImportError) as exc:
        print(f"eco-mpc: error: {error_message(exc)}", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":
    sys.exit(main())
