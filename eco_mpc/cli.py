"""The ``eco-mpc`` command line."""

from __future__ import annotations

import argparse
import dataclasses
import sys

from eco_mpc.config import ConfigError, build, load_run_sections
from eco_mpc.provenance import dumps


def _add_run_options(p: argparse.ArgumentParser, default_duration: float) -> None:
    p.add_argument("--duration", type=float, default=default_duration, help="simulated seconds")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=None, help="run directory: summary.json, trajectory.npz")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON line, last")
    p.add_argument("--config", default=None, help="YAML with sections sim, actuator, controller")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config field, e.g. --set actuator.delay_s=0.005")


WALK_DEFAULT_SPEED = 0.1


def _add_stress_options(p: argparse.ArgumentParser) -> None:
    from eco_mpc.schedules import argparse_type, parse_push, parse_schedule

    p.add_argument("--commands", type=argparse_type(parse_schedule), default=None, metavar="SCHEDULE",
                   help="a command schedule instead of --speed/--vy/--yaw-rate: '0:0.1,6:0.2,12:stop,15:0.1' "
                        "(T:VX, T:VX:VY:YAW or T:stop) or a YAML file of such events")
    p.add_argument("--push", type=argparse_type(parse_push), action="append", default=[], metavar="PUSH",
                   help="a pelvis push, repeatable: 't=6,dir=90,impulse=1.0,duration=0.1' (dir in deg in the "
                        "heading frame, 0 forward, 90 left; impulse in N s or force=N; duration in s, 0.1 default)")


def _configs(args):
    """(SimConfig, actuator overrides, controller section). The actuator section holds OVERRIDES of
    the controller's own actuator settings (a policy's torque clamp stays unless named); they are
    checked here against a default actuator so a bad value fails before any simulation."""
    from eco_mpc.actuator import ActuatorConfig
    from eco_mpc.simulator import SimConfig

    values = load_run_sections(args.config, args.set)
    sim = build(SimConfig, values.get("sim"), "sim")
    overrides = values.get("actuator") or {}
    if not isinstance(overrides, dict):
        raise ConfigError(f"actuator: expected a section of fields, got {overrides!r}")
    checked = build(ActuatorConfig, overrides, "actuator")
    return sim, {k: getattr(checked, k) for k in overrides}, values.get("controller") or {}


def _print_summary(summary: dict, as_json: bool) -> None:
    keys = ("controller", "fell", "fall_reason", "duration_s", "sim_time_s", "mean_speed_mps",
            "mean_lateral_speed_mps", "lateral_drift_m",
            "yaw_drift_deg", "mech_power_w", "positive_power_w", "motor_power_w", "cot", "energy_per_m_j",
            "base_height_m", "real_time_factor", "mass_kg", "seed", "privileged")
    stats_keys = ("steps", "qp_failures", "wbc_tick_ms")
    stats = summary.get("controller_stats") or {}
    for k, v in [(k, summary.get(k)) for k in keys] + [(k, stats.get(k)) for k in stats_keys]:
        if v is not None:
            print(f"  {k:18s} {v:.4g}" if isinstance(v, float) else f"  {k:18s} {v}")
    est = summary.get("estimation")
    if est:
        print(f"  {'estimation':18s} base velocity error {est.get('base_vel_xy_mps_rms', float('nan')):.4f} m/s rms, "
              f"tilt {est.get('tilt_deg_rms', float('nan')):.2f} deg rms")
    if as_json:
        print(dumps(summary))


def cmd_stand(args) -> int:
    from eco_mpc.registry import StandConfig, make_controller
    from eco_mpc.runner import run_controller

    sim, actuator, ctrl_values = _configs(args)
    stand = build(StandConfig, ctrl_values, "controller")
    controller = make_controller("stand", stand_config=stand)  # the pose is needed below too
    result = run_controller(controller, args.duration, seed=args.seed, pose=stand.pose, sim_config=sim,
                            actuator_overrides=actuator)
    if args.out:
        result.save(args.out)
    print(f"eco-mpc stand: {args.duration:g} s, seed {args.seed}")
    _print_summary(result.summary, args.json)
    return 0


def cmd_walk(args) -> int:
    from eco_mpc.registry import make_controller, start_pose
    from eco_mpc.runner import CommandEvent, run_controller
    from eco_mpc.walk_checks import check_command

    sim, actuator, ctrl_values = _configs(args)
    commands, pushes = _stress_options(args)
    check_command(args.speed, args.vy, args.yaw_rate)
    spec = args.controller
    options = dict(ctrl_values)
    if spec == "policy":
        if not args.policy:
            raise ConfigError("--controller policy needs --policy PATH")
        spec = f"policy:{args.policy}"
    controller = make_controller(spec, **options)
    commands = commands or [CommandEvent(0.0, args.speed, args.vy, args.yaw_rate)]
    viewer = None
    if args.viz:
        from eco_mpc.viz import LiveViewer

        viewer = LiveViewer()
    try:
        result = run_controller(controller, args.duration, seed=args.seed, pose=start_pose(controller),
                                sim_config=sim, actuator_overrides=actuator, commands=commands,
                                window_start_s=min(args.window_start, args.duration / 2),
                                on_step=viewer.on_step if viewer else None, push_triggers=pushes)
    finally:
        if viewer is not None:
            viewer.close()
    result.summary["command"] = (None if args.commands else
                                 {"vx": args.speed, "vy": args.vy, "yaw_rate": args.yaw_rate})
    result.summary["commands"] = [dataclasses.asdict(e) for e in commands]
    if args.out:
        result.save(args.out)
        extra = getattr(controller, "save_plan", None)
        if extra is not None:
            extra(args.out, result.trajectory)
    what = (f"commands {_schedule_text(commands)}" if args.commands else
            f"vx {args.speed:g} m/s, vy {args.vy:g} m/s, yaw rate {args.yaw_rate:g} rad/s")
    print(f"eco-mpc walk: controller {args.controller}, {what}, {args.duration:g} s, seed {args.seed}"
          + "".join(f", push t={p.t_s:g} s dir={p.direction_deg:g} deg {p.impulse_ns:g} N s" for p in args.push))
    _print_summary(result.summary, args.json)
    return 0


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


def cmd_policy_info(args) -> int:
    from rl_bridge.info import policy_info

    info = policy_info(args.path)
    for k, v in info.items():
        print(f"  {k:18s} {v}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="eco-mpc", description="BRUCE control lab: MPC walking, learned "
                                     "policies, energy and push-recovery benchmarks in MuJoCo.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("stand", help="hold the vendor stance by joint PD")
    _add_run_options(p, 10.0)
    p.set_defaults(func=cmd_stand)

    p = sub.add_parser("walk", help="walk with a controller at a velocity command")
    p.add_argument("--controller", default="mpc", help="mpc | policy | stand")
    p.add_argument("--policy", default=None, help="policy file (ECO/rsl_rl checkpoint, TorchScript, ONNX)")
    p.add_argument("--speed", type=float, default=WALK_DEFAULT_SPEED, help="forward speed command vx (m/s)")
    p.add_argument("--vy", type=float, default=0.0, help="lateral speed command (m/s)")
    p.add_argument("--yaw-rate", type=float, default=0.0, help="yaw rate command (rad/s)")
    p.add_argument("--window-start", type=float, default=5.0,
                   help="speed and power are averaged from this time to the end (s)")
    p.add_argument("--viz", action="store_true", help="stream the run to meshcat")
    _add_stress_options(p)
    _add_run_options(p, 10.0)
    p.set_defaults(func=cmd_walk)

    from eco_mpc.viz.cli import add_view_parser

    add_view_parser(sub)

    p = sub.add_parser("policy", help="inspect learned policies")
    psub = p.add_subparsers(dest="policy_command", required=True)
    pi = psub.add_parser("info", help="format, layer sizes, observation spec and action size")
    pi.add_argument("path")
    pi.set_defaults(func=cmd_policy_info)

    from eco_mpc.bench.cli import add_bench_commands

    add_bench_commands(sub)

    from rl_bridge.train_cli import add_train_commands

    add_train_commands(sub)

    from rl_bridge.runners.curves import add_curves_command

    add_curves_command(sub)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ConfigError, ValueError, KeyError, FileNotFoundError, ImportError) as exc:
        print(f"eco-mpc: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
