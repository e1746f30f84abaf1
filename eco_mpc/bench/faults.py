"""Fault-injection matrix: controllers x fault cells x seeds, each run a walk at a forward command with
one set of plant, actuator, sensor or command faults, recording survival (no fall within the run),
the speed error (achieved forward speed along the path minus the command) and the power, from the
bench verdict (ground truth, never the noisy sensors).

A cell is a tuple of (axis, value) pairs; the empty cell is the nominal plant. An axis is a name of
:data:`AXES` (``friction``, ``payload_kg``, ``delay_s``, ``slope_deg``, ...) or a dotted config
field (``sim.X``, ``sim.sensors.X``, ``actuator.X``). :func:`one_at_a_time` builds the default layout
(the nominal cell, then each axis varied alone around it); :func:`product` the full Cartesian product.
"""

from __future__ import annotations

import dataclasses
import itertools
import time
from dataclasses import dataclass, field
from pathlib import Path

from eco_mpc.bench.cases import BenchSetup, case_id
from eco_mpc.bench.controllers import build_controller, check_controllers, controller_identity
from eco_mpc.bench.plant import configs, model_mass_kg
from eco_mpc.bench.results import ResultStore
from eco_mpc.bench.sweep import run_journalled
from eco_mpc.provenance import package_versions


@dataclass(frozen=True)
class Axis:
    """A fault axis: the config ``path`` (section.field, 'command.vx' for the speed command) it
    sets, companion settings it needs (``extra``), its unit and a description."""

    path: str
    unit: str
    about: str
    extra: tuple = ()


#: the named axes; any dotted sim/actuator/sensor field is an axis too
AXES = {
    "speed": Axis("command.vx", "m/s", "forward speed command"),
    "friction": Axis("sim.floor_friction", "", "floor sliding friction"),
    "payload_kg": Axis("sim.payload_kg", "kg", "mass added to the base"),
    "link_mass_error": Axis("sim.link_mass_error", "", "relative 1-sigma mass error per link (seeded by the run)"),
    "link_com_error": Axis("sim.link_com_error", "m", "1-sigma CoM offset per link and axis (seeded by the run)"),
    "delay_s": Axis("actuator.delay_s", "s", "actuator command delay"),
    "motor_strength": Axis("actuator.motor_strength", "", "scale on every leg torque"),
    "joint_pos_noise": Axis("sim.sensors.joint_pos_noise", "rad", "encoder position noise (1 sigma)"),
    "joint_vel_noise": Axis("sim.sensors.joint_vel_noise", "rad/s", "encoder velocity noise (1 sigma)"),
    "gyro_noise": Axis("sim.sensors.gyro_noise", "rad/s", "gyro noise (1 sigma)"),
    "euler_noise": Axis("sim.sensors.euler_noise", "rad", "orientation noise (1 sigma)"),
    "gyro_bias": Axis("sim.sensors.gyro_bias_std", "rad/s", "gyro bias (1 sigma per run)"),
    "tilt_bias": Axis("sim.sensors.tilt_bias_std", "rad", "IMU tilt bias (1 sigma per run)"),
    "slope_deg": Axis("sim.floor_slope_deg", "deg", "floor slope, rising along +x (uphill)",
                      (("sim.floor_slope_axis", "pitch"),)),
    "slope_roll_deg": Axis("sim.floor_slope_deg", "deg", "floor slope, rising to the left",
                           (("sim.floor_slope_axis", "roll"),)),
    "step_height": Axis("sim.floor_step_height", "m", "a floor step up (and down 0.5 m later) at x = 0.4 m"),
    "joint_friction_scale": Axis("sim.joint_friction_scale", "", "factor on the joints' dry friction"),
}
#: ECO's training noise levels (Table II) for the default matrix
ECO_NOISE = {"joint_pos_noise": 0.03, "joint_vel_noise": 0.6, "gyro_noise": 0.06, "euler_noise": 0.018}
#: the default matrix: each axis varied alone around the nominal plant, then the combined cells
DEFAULT_AXES = {
    "speed": (-0.15, 0.25),
    "friction": (0.2, 0.3, 0.5),
    "payload_kg": (-0.5, 0.5, 1.0),
    "link_mass_error": (0.1,),
    "delay_s": (0.005, 0.01),
    "motor_strength": (0.7, 1.2),
    "joint_pos_noise": (0.015, ECO_NOISE["joint_pos_noise"]),
    "joint_vel_noise": (ECO_NOISE["joint_vel_noise"],),
    "gyro_noise": (ECO_NOISE["gyro_noise"],),
    "euler_noise": (ECO_NOISE["euler_noise"],),
    "slope_deg": (-3.0, 3.0),
    "slope_roll_deg": (-3.0, 3.0),
    "step_height": (0.01, 0.02),
}
DEFAULT_CELLS = ((("friction", 0.2), ("speed", 0.2)),)
SECTIONS = ("sim", "sim.sensors", "actuator")


def axis_of(name: str) -> Axis:
    """The axis ``name``: a key of :data:`AXES` or a dotted field ('sim.X', 'sim.sensors.X', 'actuator.X')."""
    if name in AXES:
        return AXES[name]
    section, _, fld = name.rpartition(".")
    if section in SECTIONS and fld:
        return Axis(name, "", f"config field {name}")
    raise ValueError(f"unknown fault axis {name!r}; known: {', '.join(AXES)}, or a dotted field "
                     f"({', '.join(s + '.FIELD' for s in SECTIONS)})")


def cell_label(cell) -> str:
    return "nominal" if not cell else ", ".join(f"{a}={v:g}" for a, v in cell)


def one_at_a_time(axes: dict, cells=()) -> list[tuple]:
    """The nominal cell, then each axis's values alone, then the given combined ``cells``."""
    out = [()] + [((a, float(v)),) for a, values in axes.items() for v in values]
    out += [tuple((a, float(v)) for a, v in c) for c in cells]
    return _unique(out)


def product(axes: dict, cells=()) -> list[tuple]:
    """Every combination of the axes' values (the nominal cell first), then the given ``cells``."""
    names = list(axes)
    out = [()] + [tuple(zip(names, (float(v) for v in combo))) for combo in itertools.product(*axes.values())]
    out += [tuple((a, float(v)) for a, v in c) for c in cells]
    return _unique(out)


def _unique(cells: list) -> list:
    seen, out = set(), []
    for c in cells:
        for a, _ in c:
            axis_of(a)
        if len({a for a, _ in c}) != len(c):
            raise ValueError(f"cell {cell_label(c)!r} sets an axis twice")
        if c not in seen:
            seen.add(c)
            out.append(c)
    return out


def _set(values: dict, path: str, value) -> None:
    *sections, name = path.split(".")
    node = values
    for s in sections:
        node = node.setdefault(s, {})
    node[name] = value


def _copy(d: dict | None) -> dict:
    return {k: _copy(v) if isinstance(v, dict) else v for k, v in (d or {}).items()}


def cell_setup(setup: BenchSetup, cell, speed: float, seed: int) -> tuple[BenchSetup, float]:
    """(the sweep's setup with the cell's faults on top, the speed command of the cell). Random
    link errors are drawn from the run's seed unless the setup names ``sim.fault_seed``."""
    values = {"sim": _copy(setup.sim), "actuator": _copy(setup.actuator)}
    for name, value in cell:
        axis = axis_of(name)
        if axis.path == "command.vx":
            speed = value
            continue
        _set(values, axis.path, value)
        for path, v in axis.extra:
            _set(values, path, v)
    sim = values["sim"]
    if (sim.get("link_mass_error") or sim.get("link_com_error")) and "fault_seed" not in (setup.sim or {}):
        sim["fault_seed"] = int(seed)
    return (dataclasses.replace(setup, sim=sim, actuator=values["actuator"] or setup.actuator), float(speed))


@dataclass(frozen=True)
class FaultCase:
    """One walk of ``duration_s`` at ``speed`` m/s (unless the cell sets it) with the cell's faults,
    metered from ``settle_s``."""

    controller: str
    cell: tuple
    cell_index: int
    seed: int
    speed: float
    duration_s: float
    settle_s: float
    save_fall: bool = False
    setup: BenchSetup = field(default_factory=BenchSetup)

    def params(self) -> dict:
        return {"controller": self.controller, "cell": [list(p) for p in self.cell], "seed": self.seed,
                "speed": self.speed, "duration_s": self.duration_s, "settle_s": self.settle_s,
                **self.setup.params()}

    @property
    def id(self) -> str:
        # the position of the cell in the matrix is not part of the case: a resumed sweep may reorder
        return case_id({"kind": "faults", **self.params()})


def fault_grid(controllers, cells, seeds, speed: float, duration_s: float, settle_s: float,
               setup: BenchSetup | None = None, save_falls: bool = False) -> list[FaultCase]:
    if not controllers or not cells or not seeds:
        raise ValueError("the fault matrix needs at least one controller, one cell and one seed")
    if not (0.0 < duration_s <= 3600.0):
        raise ValueError(f"--duration {duration_s} s must be in (0, 3600]")
    if not (0.0 <= settle_s < duration_s):
        raise ValueError(f"--settle {settle_s} s must be in [0, duration = {duration_s} s)")
    setup = setup or BenchSetup()
    return [FaultCase(c, cell, i, int(s), float(speed), float(duration_s), float(settle_s), save_falls, setup)
            for c in controllers for i, cell in enumerate(cells) for s in seeds]


def check_cells(cases) -> None:
    """Build every distinct cell's configs once, so that a bad value is one error before any run."""
    from eco_mpc.walk_checks import check_command

    seen = set()
    for case in cases:
        if case.cell in seen:
            continue
        seen.add(case.cell)
        setup, speed = cell_setup(case.setup, case.cell, case.speed, case.seed)
        try:
            check_command(speed, 0.0, 0.0)
            configs(setup)
        except ValueError as exc:
            raise ValueError(f"fault cell {cell_label(case.cell)!r}: {exc}") from exc


COLUMNS = [
    "case_id", "status", "error", "controller", "controller_name", "cell", "cell_index", "faults", "seed",
    "speed_cmd", "duration_s", "settle_s", "survived", "fell", "fall_reason", "fall_time_s", "mean_speed_mps",
    "speed_error_mps", "mean_lateral_speed_mps", "lateral_drift_m", "yaw_drift_deg", "mech_power_w",
    "positive_power_w", "cot", "energy_per_m_j", "mass_kg", "real_time_factor", "wall_time_s", "trajectory",
    "controller_config", "sim_config", "actuator_config", "versions",
]
VOLATILE_COLUMNS = ("real_time_factor", "wall_time_s")
_VERDICT_KEYS = ("fell", "fall_reason", "fall_time_s", "mean_speed_mps", "mean_lateral_speed_mps", "lateral_drift_m",
                 "yaw_drift_deg", "mech_power_w", "positive_power_w", "cot", "energy_per_m_j", "mass_kg",
                 "real_time_factor")


def _base_row(case: FaultCase, speed: float) -> dict:
    return {"case_id": case.id, "controller": case.controller, "cell": cell_label(case.cell),
            "cell_index": case.cell_index, "faults": dict(case.cell), "seed": case.seed, "speed_cmd": speed,
            "duration_s": case.duration_s, "settle_s": case.settle_s, "versions": package_versions()}


def run_fault_case(case: FaultCase) -> dict:
    """One walk: {'row': results row, 'run': RunResult of a fall when the case keeps falls}."""
    from eco_mpc.runner import CommandEvent, run_controller

    wall0 = time.perf_counter()
    setup, speed = cell_setup(case.setup, case.cell, case.speed, case.seed)
    sim, actuator = configs(setup)
    controller = build_controller(case.controller, setup.options_for(case.controller))
    name, config = controller_identity(controller)
    result = run_controller(controller, case.duration_s, seed=case.seed, sim_config=sim, actuator_overrides=actuator,
                            commands=[CommandEvent(0.0, speed)],
                            window_start_s=case.settle_s, record=case.save_fall)
    s = result.summary
    row = _base_row(case, speed)
    row.update({k: s.get(k) for k in _VERDICT_KEYS})
    row.update({"status": "ok", "controller_name": name, "controller_config": config, "survived": not s["fell"],
                "speed_error_mps": None if s["mean_speed_mps"] is None else s["mean_speed_mps"] - speed,
                "sim_config": s["sim"], "actuator_config": s["actuator"], "versions": s["versions"],
                "wall_time_s": time.perf_counter() - wall0})
    return {"row": row, "run": result if (case.save_fall and s["fell"]) else None}


def _failed_row(case: FaultCase, reason: str) -> dict:
    setup, speed = cell_setup(case.setup, case.cell, case.speed, case.seed)
    row = _base_row(case, speed)
    row.update({"status": "failed", "error": reason, "mass_kg": model_mass_kg(setup), "sim_config": setup.sim,
                "actuator_config": setup.actuator, "controller_config": setup.controller_options})
    return row


def _row_sort_key(row: dict) -> tuple:
    return (str(row.get("controller")), int(row.get("cell_index") or 0), int(row.get("seed") or 0),
            str(row.get("case_id")))


def fault_settings(speed: float, duration_s: float, settle_s: float, setup: BenchSetup) -> dict:
    """What every row of one fault matrix shares (its grid, controllers x cells x seeds, may grow)."""
    return {"bench": "faults", "speed": float(speed), "duration_s": float(duration_s), "settle_s": float(settle_s),
            **setup.params()}


def run_fault_bench(controllers, cells, seeds, speed: float, duration_s: float, settle_s: float, out_dir,
                    workers: int = 1, backend: str = "local", scheduler: str | None = None, resume: bool = False,
                    overwrite: bool = False, retry_failed: bool = False, setup: BenchSetup | None = None,
                    progress: bool = True, report: bool = True, save_falls: bool = False) -> ResultStore:
    """Run (or resume) the matrix; write faults.csv row by row, then faults.md and the heat maps.

    ``--resume`` may add controllers, cells or seeds; the other settings must equal the stored ones."""
    out = Path(out_dir)
    setup = setup or BenchSetup()
    cases = fault_grid(controllers, cells, seeds, speed, duration_s, settle_s, setup, save_falls)
    check_cells(cases)
    runtimes = check_controllers(controllers, setup.controller_options)
    setup = dataclasses.replace(setup, runtimes=tuple(sorted(runtimes.items())))
    cases = [dataclasses.replace(c, setup=setup) for c in cases]
    store = ResultStore(out, "faults", COLUMNS, sort_key=_row_sort_key, resume=resume, overwrite=overwrite,
                        settings=fault_settings(speed, duration_s, settle_s, setup))

    def to_row(case: FaultCase, result: dict) -> dict:
        if result.get("failed"):
            return _failed_row(case, result["reason"])
        row = result["row"]
        if result.get("run") is not None:
            rel = Path("runs") / case.id
            result["run"].save(out / rel)
            row["trajectory"] = str(rel)
        return row

    run_journalled(run_fault_case, cases, store, to_row, "faults", retry_failed=retry_failed, progress=progress,
                   workers=workers, backend=backend, scheduler=scheduler)
    if report:
        from eco_mpc.bench.fault_report import write_fault_report

        ids = {c.id: c for c in cases}
        rows = [r for r in store.sorted_rows() if r["case_id"] in ids]
        for r in rows:  # the report follows this matrix's order, also for rows of an earlier sweep
            r["cell_index"] = ids[r["case_id"]].cell_index
        write_fault_report(rows, cells, controllers, out, speed=speed, duration_s=duration_s, settle_s=settle_s,
                           seeds=seeds)
    return store
