"""Where a training iteration's time goes: ``python -m benchmarks.train_profile [--backends mujoco_cpu,mujoco_batch]``.

Runs ECO's learner (``ppo_lag``, the ECO network sizes, Table II randomization, disturbances) for a
few iterations of ``--envs`` x ``--steps`` through :class:`rl_bridge.runners.OnPolicyRunner` itself,
with timers on its parts, and prints for each back end, per iteration:

* physics: MuJoCo stepping (``mj_step`` loops, or ``Batch.step``; per thread on average for the
  threaded ``mujoco_cpu``);
* PD and read-out: the vectorised actuator law, the state gathers and control writes of each 1 ms
  step, plus the batch read-out after each policy step (joints, IMU, contacts);
* observations: the rest of ``BruceEnv.step`` (observations, rewards, costs, falls, resets);
* inference: the policy's actions and values (``alg.act``) and the storage of each step;
* update: returns and the learning update;

and end-to-end policy steps per second (collection plus update, as the runner's ``fps``). Back ends
run back to back in one process, so that they meet the same machine load; rerun to see the spread.
``--coarse-check`` also measures how the 2 ms integration option differs from 1 kHz on the bench
(see :func:`coarse_difference`).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import tempfile
import time

import numpy as np

from eco_mpc.config import number_list

PARTS = ("physics", "pd_readout", "observations", "inference", "update")


def _timed(obj, name: str, acc: dict, key: str):
    """Replace ``obj.name`` by a wrapper that adds its wall time to ``acc[key]``."""
    fn = getattr(obj, name)

    def wrapper(*a, **k):
        t = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            acc[key] = acc.get(key, 0.0) + time.perf_counter() - t
    setattr(obj, name, wrapper)


def profile_backend(backend: str, num_envs: int, steps: int, iterations: int, threads: int,
                    torch_threads: int = 1, integration_dt: float = 0.001, seed: int = 0,
                    update_threads: int = 0, update_bf16: bool = False) -> dict:
    """Median seconds per iteration of each part, and end-to-end policy steps per second."""
    import torch

    from rl_bridge.algorithms import default_config
    from rl_bridge.env import BruceEnv, EnvConfig
    from rl_bridge.env.costs import COST_NAMES
    from rl_bridge.runners import OnPolicyRunner, RunnerConfig

    torch.set_num_threads(torch_threads)
    env = BruceEnv(EnvConfig(num_envs=num_envs, physics_threads=threads, seed=seed, backend=backend,
                             physics_step_ms=int(round(integration_dt * 1000))))
    base = default_config("ppo_lag")
    alg_cfg = default_config("ppo_lag", costs=dataclasses.replace(base.costs, names=COST_NAMES, limits=(0.025,)))
    with tempfile.TemporaryDirectory() as out:
        runner = OnPolicyRunner(env, "ppo_lag", alg_cfg,
                                RunnerConfig(num_steps_per_env=steps, save_interval=10**6, out_dir=out,
                                             progress=False, update_threads=update_threads,
                                             update_bf16=update_bf16))
        acc: dict = {}
        env.backend.profile = prof = {}
        _timed(env, "step", acc, "env_step")
        _timed(env.backend, "step", acc, "backend_step")
        _timed(env.backend, "read", acc, "read")
        alg = runner.alg
        for name in ("act", "process_env_step"):
            _timed(alg, name, acc, "inference")
        for name in ("compute_returns", "update"):
            _timed(alg, name, acc, "update")
        runner._open_tensorboard = lambda: None  # no TensorBoard files from a benchmark
        runner.learn(iterations + 1)
        rows = list(runner.rows)
    env.close()
    total_iters = iterations + 1
    per = {"physics": prof.get("physics_s", 0.0), "pd_readout": prof.get("pd_s", 0.0) + acc.get("read", 0.0),
           "observations": acc["env_step"] - acc["backend_step"] - acc.get("read", 0.0),
           "inference": acc["inference"], "update": acc["update"]}
    per = {k: v / total_iters for k, v in per.items()}
    measured = rows[1:]  # the first iteration warms up (allocations, torch kernels)
    fps = float(np.median([r["fps"] for r in measured]))
    return {"backend": backend, "envs": num_envs, "steps": steps, "threads": threads,
            "integration_dt": integration_dt, "parts_s": per, "fps": fps,
            "env_steps_per_s": float(np.median([r["env_steps_per_s"] for r in measured]))}


def coarse_difference(seconds: float = 2.0, seed: int = 0, policy=None, command=(0.15, 0.0, 0.0)) -> dict:
    """How far the 2 ms integration option moves the plant from the bench's 1 kHz.

    One env without randomization, both runs on the batch back end (at 1 ms bitwise the bench).
    Open loop (``policy`` None): a smooth random action sequence about the ECO default pose, the same
    in both runs; closed loop: ``policy`` (a loaded :class:`rl_bridge.policies.Policy`) acts on each
    run's own observations at ``command``. Returned: the policy steps before either fell, each run's
    fall step, the largest base-height, base-tilt and leg-joint differences over the common steps,
    the mean leg energy per policy step and the mean forward speed of each, and the share of steps
    whose contact flags differ.
    """
    from rl_bridge.env import BruceEnv, EnvConfig, fixed_randomization, no_disturbances

    steps = int(round(seconds / 0.01))
    rng = np.random.default_rng(seed)
    actions = np.cumsum(rng.normal(0.0, 0.3, (steps, 10)), axis=0) * 0.15
    actions -= np.linspace(0.0, 1.0, steps)[:, None] * actions[-1]  # drift back to the default pose
    runs = {}
    for dt in (0.001, 0.002):
        env = BruceEnv(EnvConfig(num_envs=1, randomize=False, randomization=fixed_randomization(),
                                 disturbances=no_disturbances(), backend="mujoco_batch",
                                 physics_step_ms=int(round(dt * 1000)),
                                 episode_s=seconds + 1.0, seed=seed))
        obs, _ = env.reset()
        env.set_commands(np.asarray(command, dtype=float))
        env.actor_history.reset(np.arange(1))
        env.critic_history.reset(np.arange(1))
        obs, _ = env._observe(env.state)
        rec = {"height": [], "tilt": [], "q": [], "energy": [], "contact": [], "x": [], "fell_at": None}
        for k in range(steps):
            a = actions[k] if policy is None else np.asarray(policy(obs[0]), dtype=float)
            obs, _, _, costs, dones, _, _ = env.step(a[None])
            if dones[0]:
                rec["fell_at"] = k + 1
                break
            st = env.state
            rec["height"].append(st.base_pos[0, 2])
            rec["x"].append(st.base_pos[0, 0])
            w, x, y, z = st.base_quat[0]
            rec["tilt"].append(np.degrees(np.arccos(np.clip(1 - 2 * (x * x + y * y), -1, 1))))
            rec["q"].append(st.q[0, :10].copy())
            rec["energy"].append(costs[0, 0])
            rec["contact"].append(st.contact[0].copy())
        env.close()
        runs[dt] = {k: (np.array(v) if isinstance(v, list) else v) for k, v in rec.items()}
    a, b = runs[0.001], runs[0.002]
    k = min(len(a["height"]), len(b["height"]))
    speed = {dt: float((r["x"][-1] - r["x"][0]) / (0.01 * max(len(r["x"]) - 1, 1))) if len(r["x"]) > 1 else 0.0
             for dt, r in runs.items()}
    return {"loop": "open" if policy is None else "closed", "policy_steps": k,
            "fell_step_1ms": a["fell_at"], "fell_step_2ms": b["fell_at"],
            "max_height_diff_mm": 1e3 * float(np.abs(a["height"][:k] - b["height"][:k]).max()),
            "max_tilt_diff_deg": float(np.abs(a["tilt"][:k] - b["tilt"][:k]).max()),
            "max_joint_diff_rad": float(np.abs(a["q"][:k] - b["q"][:k]).max()),
            "energy_per_step_1ms_j": float(a["energy"][:k].mean()),
            "energy_per_step_2ms_j": float(b["energy"][:k].mean()),
            "speed_1ms_mps": speed[0.001], "speed_2ms_mps": speed[0.002],
            "contact_disagreement": float(np.mean(a["contact"][:k] != b["contact"][:k]))}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks.train_profile", description=__doc__.splitlines()[0])
    p.add_argument("--backends", default="mujoco_cpu,mujoco_batch", help="comma-separated back ends, run back to back")
    p.add_argument("--envs", type=int, default=256)
    p.add_argument("--steps", type=int, default=24, help="env steps per env per iteration (ECO: 60)")
    p.add_argument("--iterations", type=int, default=2, help="measured iterations (after one warm-up)")
    p.add_argument("--threads", type=number_list(int, "integers"), default=(2,), help="physics threads")
    p.add_argument("--torch-threads", type=int, default=1)
    p.add_argument("--update-threads", type=int, default=0,
                   help="with --bf16 / --coarse: torch threads of the update (0: --torch-threads)")
    p.add_argument("--bf16", action="store_true", help="also profile mujoco_batch with a bf16-autocast update")
    p.add_argument("--coarse", action="store_true", help="also profile mujoco_batch with 2 ms integration")
    p.add_argument("--coarse-check", action="store_true",
                   help="measure the 2 ms option's difference from 1 kHz (one env, a few seconds)")
    p.add_argument("--coarse-policy", default=None,
                   help="with --coarse-check: also compare closed loop under this policy file (0.15 m/s)")
    args = p.parse_args(argv)
    print(f"CPU cores visible: {os.cpu_count()}; load average before: {os.getloadavg()[0]:.2f}")
    print(f"{args.envs} envs x {args.steps} steps per iteration, ppo_lag (ECO sizes), torch threads "
          f"{args.torch_threads}; seconds per iteration:")
    head = f"{'back end':>24} {'thr':>3} " + " ".join(f"{k:>12}" for k in PARTS) + f" {'policy steps/s':>15}"
    print(head)
    # today's settings for the named back ends; the options (bf16 update, its own thread count, 2 ms)
    # on mujoco_batch only
    runs = [(b, 0.001, False, 0) for b in args.backends.split(",") if b]
    if args.bf16:
        runs.append(("mujoco_batch", 0.001, True, args.update_threads))
    if args.coarse:
        runs.append(("mujoco_batch", 0.002, args.bf16, args.update_threads))
    for backend, dt, bf16, update_threads in runs:
        for t in args.threads:
            r = profile_backend(backend, args.envs, args.steps, args.iterations, t, args.torch_threads, dt,
                                update_threads=update_threads, update_bf16=bf16)
            name = (backend + (" 2ms" if dt > 0.0015 else "") + (" bf16" if bf16 else "")
                    + (f" u{update_threads}" if update_threads else ""))
            print(f"{name:>24} {t:3d} " + " ".join(f"{r['parts_s'][k]:12.3f}" for k in PARTS)
                  + f" {r['fps']:15.0f}", flush=True)
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    if args.coarse_check:
        checks = [coarse_difference(2.0, seed=s) for s in range(3)]
        if args.coarse_policy:
            from rl_bridge.policies import load_policy

            policy = load_policy(args.coarse_policy)
            checks += [coarse_difference(5.0, seed=0, policy=policy)]
        print("2 ms integration against 1 kHz (one env, no randomization; open loop: the same actions):")
        for d in checks:
            print("  " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in d.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
