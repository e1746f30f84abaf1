"""A tour of the eco-mpc Python API, notebook style: run it whole, or cell by cell (``# %%`` marks the
cells for editors that run them).

    python examples/walk_and_compare.py            # about a minute
    python examples/walk_and_compare.py --quick    # short runs (what the test suite runs)
    python examples/walk_and_compare.py --policy runs/eco/latest.pt --out /tmp/tour

Every file it writes is described in docs/outputs.md.
"""

# %% Settings of this tour
import argparse
import csv
import tempfile
from pathlib import Path

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--quick", action="store_true", help="short runs")
parser.add_argument("--policy", default=None, help="a policy file to walk (default: an untrained one)")
parser.add_argument("--out", default=None, help="folder for the files (default: a new temporary folder)")
args = parser.parse_args()

T = 2.0 if args.quick else 10.0  # simulated seconds per walk
OUT = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="eco-mpc-tour-"))
OUT.mkdir(parents=True, exist_ok=True)
print(f"writing into {OUT}")

# %% 1. A walk is three lines: a controller from the registry, a command, a run.
# The run starts from the controller's own start pose and meters power, speed and CoT from
# window_start_s to the end.
from eco_mpc import CommandEvent, make_controller, run_controller

walker = make_controller("mpc")
result = run_controller(walker, T, commands=[CommandEvent(0.0, vx=0.1)], window_start_s=T / 2)

s = result.summary
print(f"MPC walker: fell {s['fell']}, {s['mean_speed_mps']:.3f} m/s, {s['mech_power_w']:.2f} W mechanical, "
      f"CoT {s['cot']:.2f}, {s['controller_stats']['steps']} steps")

# %% 2. Settings are the same sections as on the command line (`eco-mpc config show` lists them).
# build_config checks a plain dict against a section's dataclass and names any bad field; controller
# settings go straight to make_controller.
from eco_mpc import ActuatorConfig, ConfigError, build_config

delayed = build_config(ActuatorConfig, {"delay_s": 0.005}, "actuator")
low_swing = make_controller("mpc", swing={"apex_height": 0.012})
result_delayed = run_controller(low_swing, T, commands=[CommandEvent(0.0, vx=0.1)], actuator_config=delayed,
                                window_start_s=T / 2)
print(f"lower swing, 5 ms delay: fell {result_delayed.summary['fell']}, "
      f"{result_delayed.summary['mech_power_w']:.2f} W")

try:
    build_config(ActuatorConfig, {"delay_s": 2.0}, "actuator")
except ConfigError as exc:
    print(f"refused as expected: {exc}")

# %% 3. Save a run and read it back: summary.json and trajectory.npz (joint order in 'joint_names').
import numpy as np

run_dir = result.save(OUT / "walk")
traj = np.load(run_dir / "trajectory.npz")
knee = list(traj["joint_names"]).index("knee_pitch_l")
print(f"trajectory: {traj['q'].shape[0]} samples at 1 kHz; left knee from {traj['q'][0, knee]:.3f} to "
      f"{traj['q'][-1, knee]:.3f} rad")

# %% 4. A learned policy through the same interface. Without --policy this builds an untrained one
# (random weights in the ECO layout), which falls: the summary says when and why.
policy_file = args.policy
if policy_file is None:
    import torch

    from rl_bridge.networks import ActorCritic

    torch.manual_seed(0)
    net = ActorCritic(600, 195, 10, actor_hidden=(64, 64), critic_hidden=(64,))
    policy_file = OUT / "untrained.pt"
    torch.save({"model_state_dict": net.state_dict()}, policy_file)

policy = make_controller(f"policy:{policy_file}")
result_policy = run_controller(policy, T, commands=[CommandEvent(0.0, vx=0.1)], window_start_s=T / 2)
sp = result_policy.summary
print(f"policy ({policy.policy.runtime}, starts from {policy.start_pose}): fell {sp['fell']}"
      + (f" at {sp['fall_time_s']:.2f} s ({sp['fall_reason']})" if sp["fell"] else ""))

# %% 5. The energy bench from Python: controllers x speeds x seeded runs, one row per run in energy.csv.
from eco_mpc import run_energy_bench

runs, settle, metered = (2, 0.5, 1.0) if args.quick else (3, 3.0, 5.0)
run_energy_bench(["stand", "mpc"], [0.1], runs=runs, duration_s=metered, settle_s=settle,
                 out_dir=OUT / "energy", workers=1, progress=False, overwrite=True)
with open(OUT / "energy" / "energy.csv", newline="") as f:
    for row in csv.DictReader(f):
        print(f"  {row['controller']:6s} run {row['run']}: {float(row['mech_power_w']):.2f} W, "
              f"{float(row['mean_speed_mps']):.3f} m/s, fell {row['fell']}")
print(f"tables and plots: {OUT / 'energy' / 'energy.md'}, {OUT / 'energy' / 'energy_vs_speed.png'}")

# %% 6. A push sweep: the largest pelvis push survived per direction, by bisection on the force.
from eco_mpc import run_push_sweep

if args.quick:  # standing still, pushed at the settle time: a few seconds
    store = run_push_sweep("stand", OUT / "push", n_directions=2, durations=[0.1], timings=["double_stance"],
                           speed=0.0, settle_s=0.3, max_wait_s=0.3, survive_s=0.5, max_force_n=32.0,
                           progress=False, overwrite=True)
else:  # the walker, pushed at the left foot's lift-off
    store = run_push_sweep("mpc", OUT / "push", n_directions=2, durations=[0.1], timings=["left"],
                           resolution_n=2.0, survive_s=2.0, progress=False, overwrite=True)
for row in store.sorted_rows():
    print(f"  {row['direction_deg']:5.0f} deg: {row.get('max_force_n')} N survived "
          f"(LIP bound {row.get('lip_force_n') or float('nan'):.1f} N)" if row["status"] == "ok"
          else f"  {row['direction_deg']:5.0f} deg: {row['error']}")
print(f"polar plot: {OUT / 'push' / 'push_polar.png'}")
