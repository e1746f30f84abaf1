"""`eco-mpc bench faults`: the fault-injection matrix on the command line (see :mod:`eco_mpc.bench.faults`)."""

from __future__ import annotations

import argparse

from eco_mpc.config import ConfigError, number_list

AXIS_FORM = "NAME=V1,V2,... (e.g. friction=0.2,0.3)"
CELL_FORM = "NAME=V,NAME=V (e.g. friction=0.2,speed=0.2)"


def _axis_item(item: str, form: str) -> tuple[str, str]:
    """(axis name, value text) of ``NAME=VALUE``; the name must be a known axis."""
    from eco_mpc.bench.faults import axis_of

    name, sep, raw = (part.strip() for part in item.partition("="))
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"bad item {item!r}: expected {form}")
    try:
        axis_of(name)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return name, raw


def parse_axis(text: str) -> tuple[str, tuple[float, ...]]:
    """``"friction=0.2,0.3"`` -> ('friction', (0.2, 0.3))."""
    name, values = _axis_item(text, AXIS_FORM)
    try:
        return name, number_list()(values)
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"bad axis {text!r}: the values must be comma-separated numbers; "
                                         f"expected {AXIS_FORM}") from None


def parse_cell(text: str) -> tuple[tuple[str, float], ...]:
    """``"friction=0.2,speed=0.2"`` -> (('friction', 0.2), ('speed', 0.2))."""
    cell = []
    for item in (i.strip() for i in text.split(",") if i.strip()):
        name, value = _axis_item(item, CELL_FORM)
        try:
            cell.append((name, float(value)))
        except ValueError:
            raise argparse.ArgumentTypeError(f"bad cell item {item!r} in {text!r}: {value!r} is not a number; "
                                             f"expected {CELL_FORM}") from None
    if not cell:
        raise argparse.ArgumentTypeError(f"empty cell {text!r}: expected {CELL_FORM}")
    return tuple(cell)


def matrix_cells(args) -> list[tuple]:
    """The cells of the CLI's matrix: the default one unless axes are given (then only they vary)."""
    from eco_mpc.bench.faults import DEFAULT_AXES, DEFAULT_CELLS, one_at_a_time, product

    if args.axis:
        axes = {}
        for name, values in args.axis:
            if name in axes:
                raise ConfigError(f"--axis {name} is given twice")
            axes[name] = values
        cells = list(args.cell)
    else:
        if args.product:
            raise ConfigError("--product needs --axis: the default matrix varies one axis at a time")
        axes, cells = DEFAULT_AXES, list(DEFAULT_CELLS) + list(args.cell)
    build = product if args.product else one_at_a_time
    return build(axes, cells)


def cmd_faults(args) -> int:
    from eco_mpc.bench.cli import _check_common, _setup
    from eco_mpc.bench.controllers import split_specs
    from eco_mpc.bench.faults import run_fault_bench

    _check_common(args)
    controllers = split_specs(args.controllers)
    seeds = list(dict.fromkeys(args.seeds))
    cells = matrix_cells(args)
    store = run_fault_bench(controllers, cells, seeds, args.speed, args.duration, args.settle, args.out,
                            workers=args.workers, backend=args.backend, scheduler=args.scheduler,
                            resume=args.resume, overwrite=args.overwrite, retry_failed=args.retry_failed,
                            setup=_setup(args, controllers), progress=not args.no_progress, report=not args.no_report,
                            save_falls=args.save_falls)
    rows = store.sorted_rows()
    failed = sum(r.get("status") != "ok" for r in rows)
    fell = sum(r.get("status") == "ok" and not r.get("survived") for r in rows)
    print(f"eco-mpc bench faults: {len(cells)} cells x {len(controllers)} controllers x {len(seeds)} seeds, "
          f"{len(rows)} runs ({fell} fell, {failed} failed) in {args.out}: faults.csv"
          + ("" if args.no_report else ", faults.md, faults_survival.png, faults_speed_error.png, faults_power.png"))
    if not args.no_report:
        print((store.out / "faults.md").read_text())
    return 0


def add_faults_command(bsub) -> argparse.ArgumentParser:
    """Add `bench faults` to the `eco-mpc bench` sub-command parsers."""
    from eco_mpc.bench.cli import _add_common, _interruptible
    from eco_mpc.bench.faults import AXES

    axes = "; ".join(f"{n} ({a.about}{', ' + a.unit if a.unit else ''})" for n, a in AXES.items())
    p = bsub.add_parser("faults", help="fault-injection matrix: survival, speed error and power per fault cell",
                        description="Walk each controller under each fault cell at several seeds. Axes: " + axes
                        + "; or any dotted field sim.X, sim.sensors.X, actuator.X.")
    p.add_argument("--controllers", default="mpc",
                   help="comma-separated specs: mpc, mpc:FIELD=VALUE (e.g. mpc:gait=library), stand, "
                        "policy:PATH, py:MODULE:FACTORY")
    p.add_argument("--axis", type=parse_axis, action="append", default=[], metavar="NAME=V1,V2",
                   help="a fault axis and its values, repeatable; given axes replace the default matrix")
    p.add_argument("--cell", type=parse_cell, action="append", default=[], metavar="NAME=V,NAME=V",
                   help="an extra cell combining several faults, repeatable, e.g. friction=0.2,speed=0.2")
    p.add_argument("--product", action="store_true",
                   help="every combination of the --axis values instead of one axis at a time")
    p.add_argument("--seeds", type=number_list(int, "integers"), default=(0, 1, 2), help="run seeds, e.g. 0,1,2")
    p.add_argument("--speed", type=float, default=0.1, help="forward speed command (m/s) unless a cell sets it")
    p.add_argument("--duration", type=float, default=20.0, help="simulated seconds per run")
    p.add_argument("--settle", type=float, default=5.0, help="speed and power are metered from this time (s)")
    p.add_argument("--save-falls", action="store_true", help="keep the runs that fell under runs/ (for eco-mpc view)")
    p.add_argument("--no-report", action="store_true", help="faults.csv only: no faults.md, no heat maps")
    _add_common(p)
    p.set_defaults(func=_interruptible(cmd_faults))
    return p
