"""The walker's acceptance runs, printed as a table (figures to report; nothing is asserted here).

    python -m benchmarks.walker_acceptance [--workers 2] [--quick]

Runs: 20 s at vx = 0.10, 0.15, 0.20 m/s for seeds 0, 1, 2; 30 s stepping in place; start - walk -
stop - walk; 20 s turning at 10 deg/s and vx 0.05 m/s; 1 N s pushes (10 N for 0.1 s) forward,
backward, left and right while walking at 0.1 m/s.
"""

from __future__ import annotations

import argparse
import math
from multiprocessing import Pool

from eco_mpc.runner import CommandEvent, run_controller


def _case(case: dict) -> dict:
    from eco_mpc.config import apply_overrides
    from eco_mpc.registry import make_controller

    controller = make_controller("mpc", **apply_overrides({}, case.get("overrides", [])))
    triggers = None
    if "push" in case:
        from eco_mpc.bench.push_trigger import LiftOffPushTrigger

        timing, direction = case["push"]
        triggers = [LiftOffPushTrigger(timing, 5.0, 0.0, direction, 0.1, 10.0)]
    r = run_controller(controller, case["duration"], seed=case.get("seed", 0), commands=case["commands"],
                       push_triggers=triggers, window_start_s=case.get("window", 5.0), record=False)
    s = r.summary
    return {"name": case["name"], "fell": s["fell"], "fall_time_s": s["fall_time_s"],
            "speed": s["mean_speed_mps"], "lateral_drift_m": s["lateral_drift_m"],
            "yaw_change_deg": s["yaw_change_deg"], "yaw_cmd_deg": s["commanded_yaw_change_deg"],
            "yaw_drift_deg": s["yaw_drift_deg"], "mech_w": s["mech_power_w"], "pos_w": s["positive_power_w"],
            "motor_w": s["motor_power_w"], "cot": s["cot"], "steps": s.get("steps"),
            "qp_failures": s.get("qp_failures"), "wbc_ms": s.get("wbc_tick_ms"), "rtf": s["real_time_factor"],
            "command": case.get("vx")}


def cases(quick: bool = False, only: str | None = None) -> list[dict]:
    dur = 8.0 if quick else 20.0
    out = []
    for vx in (0.10, 0.15, 0.20):
        for seed in (0, 1, 2):
            out.append({"name": f"vx {vx:.2f} seed {seed}", "vx": vx, "seed": seed, "duration": dur,
                        "commands": [CommandEvent(0.0, vx)]})
    out.append({"name": "in place 30 s", "vx": 0.0, "duration": 12.0 if quick else 30.0,
                "commands": [CommandEvent(0.0, 0.0)]})
    out.append({"name": "walk-stop-walk", "vx": 0.1, "duration": 16.0, "window": 1.0,
                "commands": [CommandEvent(0.0, 0.1), CommandEvent(5.0, stop=True), CommandEvent(9.0, 0.1)]})
    out.append({"name": "turn 10 deg/s", "vx": 0.05, "duration": dur,
                "commands": [CommandEvent(0.0, 0.05, 0.0, math.radians(10.0))]})
    # 10 N for 0.1 s from the lift-off of a foot (after 5 s of walking); outward = toward the swing side
    for name, timing, direction in (("forward", "left", 0.0), ("backward", "left", 180.0),
                                    ("outward (left, at left lift-off)", "left", 90.0),
                                    ("outward (right, at right lift-off)", "right", 270.0),
                                    ("inward (right, at left lift-off)", "left", 270.0),
                                    ("inward (left, at right lift-off)", "right", 90.0)):
        out.append({"name": f"push {name} 1 N s", "vx": 0.1, "duration": 10.0,
                    "commands": [CommandEvent(0.0, 0.1)], "push": (timing, direction)})
    return [c for c in out if only is None or only in c["name"]]


def _fmt(v, spec=".3f"):
    return "-" if v is None else format(v, spec)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    ap.add_argument("--only", default=None, help="run the cases whose name contains this text")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="walker config override, e.g. --set swing.apex_height=0.02")
    args = ap.parse_args(argv)
    with Pool(args.workers) as pool:
        rows = pool.map(_case, [{**c, "overrides": args.set} for c in cases(args.quick, args.only)])
    print("| case | fell | speed m/s | lat drift m | yaw deg (cmd) | mech W | pos W | motor W | CoT | steps | "
          "QP fail | WBC ms med/p99 | RTF |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        wbc = r["wbc_ms"] or {}
        print(f"| {r['name']} | {'FELL at %.2f s' % r['fall_time_s'] if r['fell'] else 'no'} | {_fmt(r['speed'])} | "
              f"{_fmt(r['lateral_drift_m'])} | {_fmt(r['yaw_change_deg'], '.1f')} ({_fmt(r['yaw_cmd_deg'], '.1f')}) | "
              f"{_fmt(r['mech_w'], '.2f')} | {_fmt(r['pos_w'], '.2f')} | {_fmt(r['motor_w'], '.2f')} | "
              f"{_fmt(r['cot'], '.2f')} | {r['steps']} | {r['qp_failures']} | "
              f"{_fmt(wbc.get('median'), '.3f')}/{_fmt(wbc.get('p99'), '.3f')} | {_fmt(r['rtf'], '.2f')} |")


if __name__ == "__main__":
    main()
