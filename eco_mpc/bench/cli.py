"""`eco-mpc bench energy` and `eco-mpc bench push`: register with :func:`add_bench_commands`."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from eco_mpc.config import RUN_SECTIONS, ConfigError, add_config_options, load_run_sections, number_list


def _setup(args, controllers):
    """The sweep's shared sections, every one validated (for each controller) before any worker starts."""
    from eco_mpc.bench.cases import BenchSetup
    from eco_mpc.bench.plant import configs
    from eco_mpc.registry import controller_settings

    values = load_run_sections(args.config, args.set)
    setup = BenchSetup(sim=dict(values.get("sim") or {}), actuator=values.get("actuator"),
                       controller_options=dict(values.get("controller") or {}))
    configs(setup)
    for spec in controllers:
        controller_settings(spec, setup.controller_options)
    return setup


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, help="output folder (results, tables, plots, saved runs)")
    p.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1),
                   help="parallel processes (local pool) or Dask LocalCluster workers; 1 runs in-process")
    p.add_argument("--backend", choices=("local", "dask"), default="local")
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (with --backend dask)")
    p.add_argument("--resume", action="store_true", help="skip the cases already in the output folder")
    p.add_argument("--retry-failed", action="store_true", help="with --resume, run failed cases again")
    p.add_argument("--overwrite", action="store_true", help="discard the results already in the output folder")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_config_options(p, RUN_SECTIONS, "actuator.delay_s=0.005")


def _check_common(args) -> None:
    if args.workers < 1:
        raise ConfigError(f"--workers {args.workers} must be >= 1")
    if args.scheduler and args.backend != "dask":
        raise ConfigError("--scheduler needs --backend dask")
    if args.resume and args.overwrite:
        raise ConfigError("--resume and --overwrite exclude each other")
    if args.retry_failed and not args.resume:
        raise ConfigError("--retry-failed needs --resume")
    if args.backend == "dask":
        from eco_mpc.bench.executor import import_dask

        import_dask()
    if Path(args.out).exists() and not Path(args.out).is_dir():
        raise ConfigError(f"--out {args.out} is a file; it names the sweep's output folder")


def _interruptible(command):
    """Ctrl-C ends a sweep with a hint instead of a traceback; the cases recorded so far are kept."""

    def run(args) -> int:
        try:
            return command(args)
        except KeyboardInterrupt:
            print(f"eco-mpc bench: interrupted; the finished cases are in {args.out}: rerun with --resume",
                  file=sys.stderr)
            return 130

    return run


def cmd_energy(args) -> int:
    from eco_mpc.bench.controllers import split_specs
    from eco_mpc.bench.energy_bench import run_energy_bench

    _check_common(args)
    controllers = split_specs(args.controllers)
    speeds = list(args.speeds)
    store = run_energy_bench(controllers, speeds, args.runs, args.duration, args.settle, args.out,
                             workers=args.workers, backend=args.backend, scheduler=args.scheduler,
                             resume=args.resume, overwrite=args.overwrite, retry_failed=args.retry_failed,
                             base_seed=args.seed, setup=_setup(args, controllers), progress=not args.no_progress,
                             report=not args.no_report)
    rows = store.sorted_rows()
    failed = sum(r.get("status") != "ok" for r in rows)
    print(f"eco-mpc bench energy: {len(rows)} runs ({failed} failed) in {args.out}: energy.csv"
          + ("" if args.no_report else ", energy.md, energy_*.png, energy_vs_speed.png"))
    return 0


def cmd_push(args) -> int:
    from eco_mpc.bench.push_sweep import run_push_sweep

    _check_common(args)
    timings = [t.strip() for t in args.timings.split(",") if t.strip()]
    phases = [p / 100.0 for p in args.phases]
    if any(not (0.0 <= p < 1.0) for p in phases):
        raise ConfigError(f"--phases {args.phases}: percentages of single support must be in [0, 100)")
    store = run_push_sweep(args.controller, args.out, n_directions=args.directions,
                           durations=list(args.durations), timings=timings, phases=phases,
                           speed=args.speed, max_force_n=args.max_force, resolution_n=args.resolution,
                           survive_s=args.survive, settle_s=args.settle, max_wait_s=args.max_wait, seed=args.seed,
                           workers=args.workers, backend=args.backend, scheduler=args.scheduler,
                           resume=args.resume, overwrite=args.overwrite, retry_failed=args.retry_failed,
                           setup=_setup(args, [args.controller]), progress=not args.no_progress,
                           report=not args.no_report)
    rows = store.sorted_rows()
    failed = sum(r.get("status") != "ok" for r in rows)
    print(f"eco-mpc bench push: {len(rows)} cases ({failed} failed) in {args.out}: push.csv"
          + ("" if args.no_report else ", push.md, push_polar.png, replays/"))
    return 0


def add_bench_commands(subparsers) -> argparse.ArgumentParser:
    """Add `bench energy` and `bench push` to the `eco-mpc` sub-command parsers."""
    bench = subparsers.add_parser("bench", help="energy benchmark and push sweep over controllers")
    bsub = bench.add_subparsers(dest="bench_command", required=True)

    p = bsub.add_parser("energy", help="controllers x speeds x seeded runs, metered after a settle period")
    p.add_argument("--controllers", default="mpc",
                   help="comma-separated specs: mpc, mpc:FIELD=VALUE (e.g. mpc:gait=library), stand, "
                        "policy:PATH, py:MODULE:FACTORY")
    p.add_argument("--speeds", type=number_list(), default=(0.10, 0.15, 0.20), help="forward speed commands (m/s)")
    p.add_argument("--runs", type=int, default=10, help="seeded runs per controller and speed")
    p.add_argument("--duration", type=float, default=10.0, help="metered seconds after the settle period")
    p.add_argument("--settle", type=float, default=5.0, help="seconds walked before metering starts")
    p.add_argument("--seed", type=int, default=0, help="base seed; run k uses a seed hashed from (seed, k)")
    p.add_argument("--no-report", action="store_true", help="energy.csv only: no energy.md, no plots")
    _add_common(p)
    p.set_defaults(func=_interruptible(cmd_energy))

    p = bsub.add_parser("push", help="largest push survived per direction, duration and gait timing")
    p.add_argument("--controller", default="mpc", help="mpc, stand, policy:PATH or py:MODULE:FACTORY")
    p.add_argument("--directions", type=int, default=8, help="directions at 360/N deg steps from forward")
    p.add_argument("--durations", type=number_list(), default=(0.05, 0.1, 0.2), help="pulse durations (s)")
    p.add_argument("--timings", default="left,right",
                   help="left, right (at that foot's lift-off from double stance), double_stance (at the settle time)")
    p.add_argument("--phases", type=number_list(), default=(0.0,), help="percent of single support after the lift-off, e.g. 0,25,50,75")
    p.add_argument("--speed", type=float, default=0.1, help="forward speed command (m/s)")
    p.add_argument("--max-force", type=float, default=200.0, help="largest force tried (N)")
    p.add_argument("--resolution", type=float, default=1.0, help="bisection resolution (N)")
    p.add_argument("--survive", type=float, default=3.0, help="no fall for this long after the pulse (s)")
    p.add_argument("--settle", type=float, default=3.0, help="walk this long before waiting for the lift-off (s)")
    p.add_argument("--max-wait", type=float, default=3.0, help="give up if no lift-off this long after settle (s)")
    p.add_argument("--seed", type=int, default=0, help="seed of every probe")
    p.add_argument("--no-report", action="store_true", help="push.csv and replays only: no push.md, no polar plot")
    _add_common(p)
    p.set_defaults(func=_interruptible(cmd_push))

    from eco_mpc.bench.faults_cli import add_faults_command

    add_faults_command(bsub)
    return bench
