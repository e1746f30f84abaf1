"""Push sweep: for each case (direction, pulse duration, timing, phase) the largest force on the pelvis
the controller survives, found by bisection on the magnitude (each probe a full simulation).

A probe walks at the speed command from rest, the push trigger fires at the chosen gait event, and the
probe survives when the robot is walking again ``survive_s`` after the pulse ends: no fall
(eco_mpc.falls), steps continuing and the speed back within 50 % of the command
(:mod:`eco_mpc.bench.recovery`). The 0 N
probe runs first: a controller that falls without a push, or never lifts the timed foot within
``max_wait_s`` after the settle time, fails the case with that reason. Impulse J = F x duration.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import time
from pathlib import Path

from eco_mpc.bench.bisection import bisect_max_force, check_bisection
from eco_mpc.bench.cases import BenchSetup, PushCase, push_grid
from eco_mpc.bench.controllers import build_controller, check_controllers, controller_identity
from eco_mpc.bench.executor import run_cases
from eco_mpc.bench.lip_bound import lip_push_bound, side_label
from eco_mpc.bench.plant import configs, model_mass_kg
from eco_mpc.bench.progress import Progress
from eco_mpc.bench.push_trigger import LiftOffPushTrigger
from eco_mpc.bench.recovery import RecoveryMonitor
from eco_mpc.bench.results import ResultStore, atomic_write_text
from eco_mpc.provenance import package_versions

COLUMNS = [
    "case_id", "status", "error", "controller", "controller_name", "controller_config", "direction_deg",
    "duration_s", "timing", "phase", "speed_cmd", "seed", "max_force_n", "impulse_ns", "at_max_force",
    "first_fail_n", "n_probes", "push_time_s", "lift_off_s", "single_support_s", "stance_side", "side",
    "lip_impulse_ns", "lip_force_n", "lip_velocity_mps", "settle_s", "survive_s", "max_force_cap_n",
    "resolution_n", "max_wait_s", "probes", "wall_time_s", "mass_kg", "sim_config", "actuator_config",
    "versions",
]
VOLATILE_COLUMNS = ("wall_time_s",)
#: longest single support the scheduling of a phased push waits for (s)
_MAX_SINGLE_SUPPORT_S = 1.0


class _WindowOver(Exception):
    """The survival window after the push ended without a fall."""


class _NoLiftOff(Exception):
    """No lift-off of the timed foot within max_wait_s after the settle time."""


@dataclasses.dataclass
class ProbeOutcome:
    survived: bool
    reason: str | None
    trigger: LiftOffPushTrigger
    result: object | None  # RunResult of a probe that ended in a fall
    mass_kg: float | None = None


def run_probe(case: PushCase, force_n: float, sim=None, actuator=None) -> ProbeOutcome:
    """One simulation of ``case`` with a ``force_n`` pulse."""
    from eco_mpc.runner import CommandEvent, run_controller

    if sim is None:
        sim, actuator = configs(case.setup)
    controller = build_controller(case.controller, case.setup.options_for(case.controller))
    trigger = LiftOffPushTrigger(case.timing, case.settle_s, case.phase, case.direction_deg, case.duration_s,
                                 force_n)
    wait_end = case.settle_s + case.max_wait_s
    recovery = []

    def on_step(state):
        if trigger.fired_t is not None:
            end = trigger.fired_t + case.duration_s + case.survive_s
            if not recovery:
                recovery.append(RecoveryMonitor(case.speed, end))
            recovery[0].update(state)
            if state.t >= end - 1e-9:
                raise _WindowOver
        elif not trigger.waiting and state.t > wait_end:
            raise _NoLiftOff

    horizon = wait_end + _MAX_SINGLE_SUPPORT_S + case.duration_s + case.survive_s + 0.01
    try:
        result = run_controller(controller, horizon, seed=case.seed, sim_config=sim, actuator_overrides=actuator,
                                commands=[CommandEvent(0.0, case.speed)], push_triggers=[trigger],
                                on_step=on_step, stop_on_fall=True)
    except _WindowOver:
        walking, why = recovery[0].verdict()
        return ProbeOutcome(walking, why, trigger, None)
    except _NoLiftOff:
        what = "double-stance push time" if case.timing == "double_stance" else f"{case.timing}-foot lift-off"
        return ProbeOutcome(False, f"no lift-off: no {what} seen within {case.max_wait_s:g} s after the "
                            f"{case.settle_s:g} s settle time", trigger, None)
    s = result.summary
    if s["fell"]:
        if trigger.fired_t is None or s["fall_time_s"] < trigger.fired_t:
            return ProbeOutcome(False, f"fell before the push: {s['fall_reason']} at {s['fall_time_s']:.3f} s",
                                trigger, result, s["mass_kg"])
        return ProbeOutcome(False, f"fell: {s['fall_reason']}", trigger, result, s["mass_kg"])
    return ProbeOutcome(False, "the push never started within the run", trigger, None, s["mass_kg"])


def _base_row(case: PushCase) -> dict:
    return {"case_id": case.id, "controller": case.controller, "direction_deg": case.direction_deg,
            "duration_s": case.duration_s, "timing": case.timing, "phase": case.phase, "speed_cmd": case.speed,
            "seed": case.seed, "settle_s": case.settle_s, "survive_s": case.survive_s,
            "max_force_cap_n": case.max_force_n, "resolution_n": case.resolution_n,
            "max_wait_s": case.max_wait_s, "sim_config": case.setup.sim, "actuator_config": case.setup.actuator,
            "versions": package_versions()}


def lip_columns(direction_deg: float, stance_side: str | None, phase: float, single_support_s: float | None,
                speed: float, duration_s: float, mass_kg: float | None) -> dict:
    b = lip_push_bound(direction_deg, stance_side, phase, single_support_s, speed,
                       mass_kg if mass_kg else 4.45)
    return {"lip_impulse_ns": b.impulse, "lip_force_n": b.impulse / duration_s, "lip_velocity_mps": b.velocity}


def run_push_case(case: PushCase) -> dict:
    """Bisect one case: {'row': results row, 'fail_run': RunResult of the weakest failing probe}."""
    wall0 = time.perf_counter()
    sim, actuator = configs(case.setup)
    name, config = controller_identity(build_controller(case.controller, case.setup.options_for(case.controller)))
    outcomes = {}

    def survives(force):
        o = run_probe(case, force, sim, actuator)
        outcomes[force] = o
        return o.survived

    row = _base_row(case)
    row.update({"controller_name": name, "controller_config": config})
    baseline = run_probe(case, 0.0, sim, actuator)
    outcomes[0.0] = baseline
    trig = baseline.trigger
    row.update({"stance_side": trig.stance_side, "side": side_label(case.direction_deg, trig.stance_side),
                "push_time_s": trig.fired_t, "lift_off_s": trig.lift_t, "single_support_s": trig.single_support_s,
                "mass_kg": baseline.mass_kg or model_mass_kg(case.setup)})
    if not baseline.survived:
        reason = baseline.reason
        if reason.startswith("fell"):
            reason = "falls without a push: " + reason
        row.update({"status": "failed", "error": reason, "n_probes": 1, "probes": [[0.0, False]],
                    "wall_time_s": time.perf_counter() - wall0})
        return {"row": row, "fail_run": None}
    search = bisect_max_force(survives, case.max_force_n, case.resolution_n, zero_checked=True)
    row.update({"status": "ok", "max_force_n": search.max_survived_n,
                "impulse_ns": search.max_survived_n * case.duration_s, "at_max_force": search.at_max_force,
                "first_fail_n": search.first_fail_n, "n_probes": len(search.probes) + 1,
                "probes": [[0.0, True]] + [list(p) for p in search.probes]})
    row.update(lip_columns(case.direction_deg, trig.stance_side, case.phase, trig.single_support_s,
                           case.speed, case.duration_s, row["mass_kg"]))
    fail = outcomes.get(search.first_fail_n) if search.first_fail_n is not None else None
    row["wall_time_s"] = time.perf_counter() - wall0
    return {"row": row, "fail_run": fail.result if fail is not None else None}


def _failed_row(case: PushCase, reason: str) -> dict:
    row = _base_row(case)
    row.update({"status": "failed", "error": reason, "mass_kg": model_mass_kg(case.setup),
                "controller_config": case.setup.controller_options,
                "side": side_label(case.direction_deg, {"left": "r", "right": "l"}.get(case.timing))})
    return row


def _replay_rank(row: dict) -> tuple:
    return (float(row["first_fail_n"]), float(row["duration_s"]), str(row["timing"]), float(row["phase"]))


def save_replay(out: Path, row: dict, run) -> bool:
    """Keep, per direction, the weakest push that made the controller fall (summary.json, trajectory.npz
    and replay.json naming the case); replaced only by a weaker one, so the choice does not depend on
    the order in which cases finish."""
    folder = out / "replays" / f"dir_{int(round(row['direction_deg'])):03d}"
    meta_path = folder / "replay.json"
    if meta_path.exists():
        old = json.loads(meta_path.read_text())
        if tuple(old["rank"]) <= _replay_rank(row):
            return False
    tmp = folder.with_name(folder.name + ".tmp")
    if tmp.exists():
        shutil.rmtree(tmp)
    run.save(tmp)
    meta = {"case_id": row["case_id"], "rank": list(_replay_rank(row)), "force_n": row["first_fail_n"],
            "direction_deg": row["direction_deg"], "duration_s": row["duration_s"], "timing": row["timing"],
            "phase": row["phase"], "push_time_s": row["push_time_s"], "controller": row["controller"]}
    atomic_write_text(tmp / "replay.json", json.dumps(meta, indent=2) + "\n")
    if folder.exists():
        shutil.rmtree(folder)
    tmp.rename(folder)
    return True


def check_push_settings(speed: float, max_force_n: float, resolution_n: float, settle_s: float,
                        max_wait_s: float) -> None:
    """The sweep's settings checked up front (ValueError naming the option), before any case runs; the
    grid checks durations, timings, phases and directions."""
    from eco_mpc.walk_checks import check_command

    check_bisection(max_force_n, resolution_n)
    try:
        check_command(float(speed), 0.0, 0.0)
    except ValueError as exc:
        raise ValueError(f"--speed {speed:g}: {exc}") from None
    if not (0.0 <= settle_s <= 600.0):
        raise ValueError(f"--settle {settle_s} s must be in [0, 600]")
    if not (0.0 < max_wait_s <= 600.0):
        raise ValueError(f"--max-wait {max_wait_s} s must be in (0, 600]")


def push_settings(controller: str, speed: float, seed: int, settle_s: float, survive_s: float,
                  max_force_n: float, resolution_n: float, max_wait_s: float, setup: BenchSetup) -> dict:
    """What every row of one push sweep shares (directions, durations, timings and phases may grow)."""
    return {"bench": "push", "controller": controller, "speed": float(speed), "seed": int(seed),
            "settle_s": float(settle_s), "survive_s": float(survive_s), "max_force_n": float(max_force_n),
            "resolution_n": float(resolution_n), "max_wait_s": float(max_wait_s), **setup.params()}


def run_push_sweep(controller: str, out_dir, n_directions: int = 8, durations=(0.05, 0.1, 0.2),
                   timings=("left", "right"), phases=(0.0,), speed: float = 0.1, max_force_n: float = 200.0,
                   resolution_n: float = 1.0, survive_s: float = 3.0, settle_s: float = 3.0,
                   max_wait_s: float = 3.0, seed: int = 0, workers: int = 1, backend: str = "local",
                   scheduler: str | None = None, resume: bool = False, overwrite: bool = False,
                   retry_failed: bool = False, setup: BenchSetup | None = None, progress: bool = True,
                   report: bool = True) -> ResultStore:
    """Run (or resume) the sweep; push.csv row by row, replays, then push.md and the polar plot.

    ``--resume`` may add directions, durations, timings or phases; the other settings must equal the
    stored ones."""
    check_push_settings(speed, max_force_n, resolution_n, settle_s, max_wait_s)
    out = Path(out_dir)
    setup = setup or BenchSetup()
    cases = push_grid(controller, n_directions, durations, timings, phases, speed, seed, settle_s, survive_s,
                      max_force_n, resolution_n, max_wait_s, setup)  # each case checks itself here
    runtimes = check_controllers([controller], setup.controller_options)
    setup = dataclasses.replace(setup, runtimes=tuple(sorted(runtimes.items())))
    cases = [dataclasses.replace(c, setup=setup) for c in cases]
    store = ResultStore(out, "push", COLUMNS, sort_key=_row_sort_key, resume=resume, overwrite=overwrite,
                        settings=push_settings(controller, speed, seed, settle_s, survive_s, max_force_n,
                                               resolution_n, max_wait_s, setup))
    todo = [c for c in cases if not store.done(c.id, retry_failed)]
    bar = Progress(len(cases), len(cases) - len(todo), "push", enabled=progress)

    def on_result(case: PushCase, result: dict) -> None:
        row = _failed_row(case, result["reason"]) if result.get("failed") else result["row"]
        if not result.get("failed") and result.get("fail_run") is not None:
            save_replay(out, row, result["fail_run"])
        store.add(row)
        bar.update(row["status"] != "ok")

    try:
        run_cases(run_push_case, todo, on_result, workers=workers, backend=backend, scheduler=scheduler)
    finally:
        bar.close()
    store.write_csv()
    if report:
        from eco_mpc.bench.plots import push_polar_plot
        from eco_mpc.bench.tables import push_summary, write_push_markdown

        ids = {c.id for c in cases}
        rows = [r for r in store.sorted_rows() if r["case_id"] in ids]
        summary = push_summary(rows)
        write_push_markdown(rows, summary, out / "push.md")
        push_polar_plot(summary, out / "push_polar.png", controller=controller, timings=timings)
    return store


def _row_sort_key(row: dict) -> tuple:
    return (str(row.get("controller")), float(row.get("direction_deg") or 0.0), float(row.get("duration_s") or 0.0),
            str(row.get("timing")), float(row.get("phase") or 0.0), str(row.get("case_id")))
