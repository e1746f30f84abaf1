"""Energy benchmark: controllers x speed commands x seeded runs on the MuJoCo bench.

Each run walks ``settle_s + duration_s`` seconds at a constant forward command and meters only the last
``duration_s`` (window_start_s = settle_s): mean absolute, positive, motor-level and electrical power (W),
CoT = P_mech / (m g v_achieved), J/m = P_mech / v_achieved, and the Joule part of the electrical
estimate, mean over the window of sum_m R (tau_m / k_t)^2 (W).

Every run that walks (fell or not) also keeps a 100 Hz series (``series/<case_id>.npz``: time, leg
power, left knee angle and torque, base height) for the plots, which draw all runs with a spread band
and mark the falls; run 0 of each controller and speed keeps its full trajectory for ``eco-mpc view``.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from eco_mpc.bench.cases import BenchSetup, EnergyCase, energy_grid
from eco_mpc.bench.controllers import build_controller, check_controllers, controller_identity
from eco_mpc.bench.executor import run_cases
from eco_mpc.bench.gait import count_touchdowns
from eco_mpc.bench.plant import configs, model_mass_kg
from eco_mpc.bench.progress import Progress
from eco_mpc.bench.results import ResultStore
from eco_mpc.provenance import package_versions

COLUMNS = [
    "case_id", "status", "error", "controller", "controller_name", "controller_config", "speed_cmd", "run",
    "seed", "settle_s", "duration_s", "mean_speed_mps", "lateral_drift_m", "mech_power_w", "positive_power_w",
    "motor_power_w", "electrical_power_w", "joule_power_w", "winding_resistance_ohm", "eco_energy_j", "cot",
    "energy_per_m_j", "fell", "fall_reason", "fall_time_s", "steps", "qp_failures", "wbc_tick_ms",
    "real_time_factor", "wall_time_s", "mass_kg", "trajectory", "series", "sim_config", "actuator_config",
    "controller_stats", "versions",
]
#: columns that depend on the machine's speed, not on the simulation: left out when comparing sweeps
VOLATILE_COLUMNS = ("wbc_tick_ms", "real_time_factor", "wall_time_s", "controller_stats")


def joule_power(tau: np.ndarray, winding_resistance: float) -> float:
    """Mean over samples of sum_m R (tau_m / k_t)^2 (W) for (n, >=10) joint torques."""
    from models.actuation import joint_to_motor_torque
    from models.bruce_data import MOTOR_TORQUE_CONSTANT, N_LEG

    if len(tau) == 0:
        return float("nan")
    tau_m = joint_to_motor_torque(np.asarray(tau)[:, :N_LEG])
    return float(np.mean(np.sum(winding_resistance * (tau_m / MOTOR_TORQUE_CONSTANT) ** 2, axis=-1)))


SERIES_DT = 0.01  # s: the plots' sample period
LEFT_KNEE = 3  # models.JOINT_NAMES index of knee_pitch_l


def plot_series(traj: dict) -> dict:
    """The plots' 100 Hz series of a run: means over each 10 ms of t (s), p_mech (W, sum |tau qdot| over
    the leg joints), q_knee_l (rad), tau_knee_l (N m) and base_z (m)."""
    from eco_mpc.energy import power_terms
    from models.bruce_data import N_LEG

    t = np.asarray(traj["t"])
    k = max(1, int(round(SERIES_DT / 0.001)))
    n = len(t) // k * k
    if n == 0:
        return {}

    def binned(x):
        return np.asarray(x[:n], dtype=float).reshape(n // k, k, *np.shape(x)[1:]).mean(axis=1)

    p = power_terms(traj["tau"][:, :N_LEG], traj["qdot"][:, :N_LEG], 0.2)[:, 0]
    return {"t": binned(t), "p_mech": binned(p), "q_knee_l": binned(traj["q"][:, LEFT_KNEE]),
            "tau_knee_l": binned(traj["tau"][:, LEFT_KNEE]), "base_z": binned(traj["base_pos"][:, 2])}


def base_row(case: EnergyCase) -> dict:
    return {"case_id": case.id, "controller": case.controller, "speed_cmd": case.speed, "run": case.run,
            "seed": case.seed, "settle_s": case.settle_s, "duration_s": case.duration_s,
            "versions": package_versions()}


def run_energy_case(case: EnergyCase) -> dict:
    """One metered run: {'row': results row, 'run': RunResult when the case keeps its trajectory}."""
    from eco_mpc.runner import CommandEvent, run_controller

    wall0 = time.perf_counter()
    sim, actuator = configs(case.setup)
    controller = build_controller(case.controller, case.setup.options_for(case.controller))
    name, config = controller_identity(controller)
    total = case.settle_s + case.duration_s
    result = run_controller(controller, total, seed=case.seed, sim_config=sim, actuator_overrides=actuator,
                            commands=[CommandEvent(0.0, case.speed)], window_start_s=case.settle_s)
    s, traj = result.summary, result.trajectory
    result.summary["command"] = {"vx": case.speed, "vy": 0.0, "yaw_rate": 0.0}
    window = traj["t"] > case.settle_s + 1e-9
    stats = controller.stats() if hasattr(controller, "stats") else {}
    row = base_row(case)
    row.update({
        "status": "ok", "controller_name": name, "controller_config": config,
        "joule_power_w": joule_power(traj["tau"][window], s.get("winding_resistance_ohm", 0.2))
        if np.any(window) else None,
        "steps": stats.get("steps", count_touchdowns(traj["t"], traj["contact"], case.settle_s)),
        "qp_failures": stats.get("qp_failures"), "wbc_tick_ms": stats.get("wbc_tick_ms"),
        "controller_stats": stats, "sim_config": s["sim"], "actuator_config": s["actuator"],
        "versions": s["versions"],
    })
    for k in ("mean_speed_mps", "lateral_drift_m", "mech_power_w", "positive_power_w", "motor_power_w",
              "electrical_power_w", "winding_resistance_ohm", "eco_energy_j", "cot", "energy_per_m_j", "fell",
              "fall_reason", "fall_time_s", "real_time_factor", "mass_kg"):
        row[k] = s.get(k)
    row["wall_time_s"] = time.perf_counter() - wall0
    return {"row": row, "run": result if case.save_trajectory else None, "series": plot_series(traj)}


def _failed_row(case: EnergyCase, reason: str) -> dict:
    row = base_row(case)
    row.update({"status": "failed", "error": reason, "mass_kg": model_mass_kg(case.setup),
                "sim_config": case.setup.sim, "actuator_config": case.setup.actuator,
                "controller_config": case.setup.controller_options})
    return row


def check_energy_settings(speeds, duration_s: float, settle_s: float) -> None:
    """The bench's times and speeds checked up front (ValueError naming the option); the grid checks
    controllers and runs, also before any controller is built."""
    from eco_mpc.walk_checks import check_command

    if not (0.0 < duration_s <= 3600.0):
        raise ValueError(f"--duration {duration_s} s must be in (0, 3600]")
    if not (0.0 <= settle_s <= 3600.0):
        raise ValueError(f"--settle {settle_s} s must be in [0, 3600]")
    for v in speeds:
        try:
            check_command(float(v), 0.0, 0.0)
        except ValueError as exc:
            raise ValueError(f"--speeds {v:g}: {exc}") from None


def energy_settings(duration_s: float, settle_s: float, base_seed: int, setup: BenchSetup) -> dict:
    """What every row of one energy bench shares (its grid axes, controllers x speeds x runs, may grow)."""
    return {"bench": "energy", "duration_s": float(duration_s), "settle_s": float(settle_s),
            "base_seed": int(base_seed), **setup.params()}


def run_energy_bench(controllers, speeds, runs: int, duration_s: float, settle_s: float, out_dir,
                     workers: int = 1, backend: str = "local", scheduler: str | None = None,
                     resume: bool = False, overwrite: bool = False, retry_failed: bool = False,
                     base_seed: int = 0, setup: BenchSetup | None = None, progress: bool = True,
                     report: bool = True) -> ResultStore:
    """Run (or resume) the grid; write energy.csv row by row, then energy.md and the plots.

    ``--resume`` may add controllers, speeds or runs; the other settings must equal the stored ones."""
    check_energy_settings(speeds, duration_s, settle_s)
    out = Path(out_dir)
    setup = setup or BenchSetup()
    cases = energy_grid(controllers, speeds, runs, duration_s, settle_s, base_seed, setup)
    runtimes = check_controllers(controllers, setup.controller_options)
    setup = dataclasses.replace(setup, runtimes=tuple(sorted(runtimes.items())))
    cases = [dataclasses.replace(c, setup=setup) for c in cases]
    store = ResultStore(out, "energy", COLUMNS, sort_key=_row_sort_key, resume=resume, overwrite=overwrite,
                        settings=energy_settings(duration_s, settle_s, base_seed, setup))
    todo = [c for c in cases if not store.done(c.id, retry_failed)]
    bar = Progress(len(cases), len(cases) - len(todo), "energy", enabled=progress)

    def on_result(case: EnergyCase, result: dict) -> None:
        if result.get("failed"):
            row = _failed_row(case, result["reason"])
        else:
            row = result["row"]
            if result.get("run") is not None:
                rel = Path("runs") / case.id
                result["run"].save(out / rel)
                row["trajectory"] = str(rel)
            if result.get("series"):
                rel = Path("series") / f"{case.id}.npz"
                (out / "series").mkdir(exist_ok=True)
                tmp = out / "series" / f".{case.id}.tmp.npz"
                np.savez_compressed(tmp, **result["series"])
                tmp.replace(out / rel)
                row["series"] = str(rel)
        store.add(row)
        bar.update(row["status"] != "ok")

    try:
        run_cases(run_energy_case, todo, on_result, workers=workers, backend=backend, scheduler=scheduler)
    finally:
        bar.close()
    store.write_csv()
    if report:
        from eco_mpc.bench.plots import energy_plots, energy_speed_plot
        from eco_mpc.bench.tables import write_energy_markdown

        rows = [r for r in store.sorted_rows() if r["case_id"] in {c.id for c in cases}]
        write_energy_markdown(rows, out / "energy.md")
        energy_plots(rows, out)
        energy_speed_plot(rows, out / "energy_vs_speed.png")
    return store


def _row_sort_key(row: dict) -> tuple:
    return (str(row.get("controller")), float(row.get("speed_cmd") or 0.0), int(row.get("run") or 0),
            str(row.get("case_id")))
