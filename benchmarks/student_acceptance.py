"""Issue 14's acceptance walk for a learned policy: 20 s at 0.10 / 0.15 / 0.20 m/s, seeds 0-2, on the
bench (``run_controller`` with the :class:`PolicyController`, nominal plant and the bench's sensors).

Per run it prints the fall (or not), the mean forward speed from 5 s on and its error against the
command, the mechanical power, and the mirror cost C2 = mean_s ||pi(s) - Psi_a(pi(Psi_o(s)))||^2 of
the deterministic action over the observations the run visited (ECO's threshold 0.05).

    python -m benchmarks.student_acceptance POLICY [--seconds 20] [--speeds 0.1,0.15,0.2] [--seeds 0,1,2]

With ``--table-ii`` it runs the issue's randomized check instead: the plant drawn from Table II per
seed (``SimConfig.randomization='table_ii'``, ranges scaled by ``--randomization-scale``) with the
Table II observation noise on the sensors, 20 s at 0.15 m/s, seeds 0-9 unless given; a run passes
when it does not fall, and the check needs at least 9 of 10 (``TABLE_II_REQUIRED`` of the runs).

    python -m benchmarks.student_acceptance POLICY --table-ii [--randomization-scale 1.0]
"""

from __future__ import annotations

import argparse
import json
import os

import numpy as np

from eco_mpc.report import library_output_to_stderr
from rl_bridge.mirror import ACTION_MIRROR, ECO_OBS_MIRROR

SPEED_WINDOW_S = 5.0
SPEED_TOLERANCE = 0.10
MIRROR_LIMIT = 0.05
#: issue 14: "with Table II randomization and sensor noise on, it walks 20 s at 0.15 m/s in at least
#: 9 of 10 seeds"
TABLE_II_REQUIRED = 0.9
TABLE_II_DEFAULTS = {"seconds": 20.0, "speeds": "0.15", "seeds": ",".join(str(k) for k in range(10))}


def mirror_cost(policy, observations: np.ndarray) -> float:
    """ECO's C2 over ``observations`` (N, 600): mean squared distance of pi(s) and Psi_a(pi(Psi_o(s)))."""
    obs = np.asarray(observations, dtype=np.float64)
    a = np.array([policy(o) for o in obs])
    b = np.array([ACTION_MIRROR(policy(ECO_OBS_MIRROR(o))) for o in obs])
    return float(np.mean(np.sum((a - b) ** 2, axis=-1)))


def walk(policy_path: str, speed: float, seed: int, seconds: float, sim_config=None) -> dict:
    """One bench run (on ``sim_config``'s plant, the nominal one by default); the row of the
    acceptance table."""
    from eco_mpc.controllers.policy import PolicyController
    from eco_mpc.runner import run_controller

    ctrl = PolicyController(policy_path, command=(float(speed), 0.0, 0.0))
    observations = []

    def record(_truth):  # after each tick: keep the observation of every new policy step
        if ctrl.stats()["policy_steps"] > len(observations):
            observations.append(ctrl.last_observation)

    r = run_controller(ctrl, seconds, seed=seed, record=False, window_start_s=min(SPEED_WINDOW_S, seconds / 2),
                       on_step=record, sim_config=sim_config)
    s = r.summary
    v = s.get("mean_speed_mps")
    row = {"speed_cmd": speed, "seed": seed, "fell": bool(s["fell"]), "fall_time_s": s.get("fall_time_s"),
           "mean_speed_mps": v, "speed_error": None if v is None else (v - speed) / speed,
           "mech_power_w": s.get("mech_power_w"), "mirror_cost": mirror_cost(ctrl.policy, np.array(observations))}
    row["passed"] = (not row["fell"] and v is not None and abs(row["speed_error"]) <= SPEED_TOLERANCE
                     and row["mirror_cost"] <= MIRROR_LIMIT)
    if s.get("randomization") is not None:
        row["plant_draw"] = s["randomization"]["drawn"]
    return row


def table_ii_verdict(rows: list[dict]) -> tuple[int, int, bool]:
    """(runs that did not fall, runs, whether that meets TABLE_II_REQUIRED of them): the randomized
    check counts survival alone."""
    survived = sum(not r["fell"] for r in rows)
    return survived, len(rows), survived >= TABLE_II_REQUIRED * len(rows) - 1e-9


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("policy", help="a policy file (or a shipped name) for PolicyController")
    p.add_argument("--seconds", type=float, default=None, help="simulated seconds per run (default 20)")
    p.add_argument("--speeds", default=None, help="commands, m/s (default 0.1,0.15,0.2; 0.15 with --table-ii)")
    p.add_argument("--seeds", default=None, help="seeds (default 0,1,2; 0-9 with --table-ii)")
    p.add_argument("--table-ii", action="store_true",
                   help="issue 14's randomized check: a Table II plant per seed and the Table II sensor noise; "
                        "passes with no fall in at least 9 of 10 runs")
    p.add_argument("--randomization-scale", type=float, default=1.0,
                   help="with --table-ii: Table II's ranges shrunk about their neutral values, in [0, 1]")
    p.add_argument("--json", help="write the rows here")
    args = p.parse_args(argv)
    defaults = TABLE_II_DEFAULTS if args.table_ii else {"seconds": 20.0, "speeds": "0.1,0.15,0.2", "seeds": "0,1,2"}
    for name, value in defaults.items():
        if getattr(args, name) is None:
            setattr(args, name, value)
    sim_config = None
    if args.table_ii:
        from eco_mpc.simulator import SimConfig

        try:
            sim_config = SimConfig(randomization="table_ii", randomization_scale=args.randomization_scale)
        except ValueError as exc:
            p.error(str(exc))
    elif args.randomization_scale != 1.0:
        p.error("--randomization-scale needs --table-ii")
    rows = []
    print(f"load average {os.getloadavg()[0]:.2f}"
          + (f"; Table II randomization at scale {args.randomization_scale:g}" if args.table_ii else ""))
    for v in (float(x) for x in args.speeds.split(",")):
        for seed in (int(x) for x in args.seeds.split(",")):
            with library_output_to_stderr():
                row = walk(args.policy, v, seed, args.seconds, sim_config)
            rows.append(row)
            fell = f"fell at {row['fall_time_s']:.2f} s" if row["fell"] else f"walked {args.seconds:.0f} s"
            speed = ("-" if row["mean_speed_mps"] is None
                     else f"{row['mean_speed_mps']:.3f} m/s ({100 * row['speed_error']:+.0f} %)")
            power = "-" if row["mech_power_w"] is None else f"{row['mech_power_w']:.2f} W"
            print(f"{v:.2f} m/s seed {seed}: {fell}, {speed}, {power}, mirror {row['mirror_cost']:.4f}"
                  f"{'  PASS' if row['passed'] else ''}", flush=True)
    if args.table_ii:
        survived, n, ok = table_ii_verdict(rows)
        print(f"Table II: walked {args.seconds:.0f} s in {survived} / {n} runs "
              f"(needs {TABLE_II_REQUIRED:.0%}): {'PASS' if ok else 'FAIL'}")
    else:
        print(f"passed {sum(r['passed'] for r in rows)} / {len(rows)}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
