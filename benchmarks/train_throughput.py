"""Throughput of the training environment: ``python -m benchmarks.train_throughput [--backend mujoco_warp]``.

Prints, for each batch size, policy steps per second (env steps, 10 ms of simulated time each) and
physics steps per second (1 kHz MuJoCo steps, ten per policy step), with the full environment
(randomized plants, observations, rewards, costs, resets) under random actions. Numbers depend on
the machine and its load; they are measurements, not guarantees.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from eco_mpc.config import number_list
from rl_bridge.env import BruceEnv, EnvConfig
from rl_bridge.env.config import BACKENDS


def measure(num_envs: int, steps: int, threads: int, seed: int = 0, backend: str = "mujoco_cpu",
            device: str = "auto", cuda_graph: bool = False) -> dict:
    """Time ``steps`` policy steps of ``num_envs`` envs after warm-up steps (two: a CUDA graph is
    recorded on the second)."""
    env = BruceEnv(EnvConfig(num_envs=num_envs, physics_threads=threads, seed=seed, backend=backend,
                             physics_device=device, cuda_graph=cuda_graph))
    rng = np.random.default_rng(seed)
    try:
        env.reset()
        for _ in range(2):
            env.step(rng.normal(0.0, 0.3, (num_envs, env.num_actions)))
        actions = rng.normal(0.0, 0.3, (steps, num_envs, env.num_actions))
        start = time.perf_counter()
        for a in actions:
            env.step(a)
        elapsed = time.perf_counter() - start
    finally:
        env.close()
    policy = num_envs * steps / elapsed
    return {"num_envs": num_envs, "threads": threads, "backend": backend,
            "device": getattr(env.backend, "device", "cpu"), "steps": steps, "seconds": elapsed,
            "policy_steps_per_s": policy, "physics_steps_per_s": policy * env.cfg.decimation}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks.train_throughput", description=__doc__.splitlines()[0])
    p.add_argument("--envs", type=number_list(int, "integers"), default=(64, 256, 1024),
                   help="comma-separated batch sizes")
    p.add_argument("--threads", type=number_list(int, "integers"), default=(1, 2),
                   help="comma-separated physics thread counts (mujoco_cpu)")
    p.add_argument("--backend", choices=BACKENDS, default="mujoco_cpu")
    p.add_argument("--device", default="auto", help="mujoco_warp: cuda, cuda:N, cpu or auto")
    p.add_argument("--cuda-graph", action="store_true", help="mujoco_warp on CUDA: replay each policy step as a graph")
    p.add_argument("--physics-steps", type=int, default=20000,
                   help="about this many physics steps per measurement (at least 2 policy steps)")
    args = p.parse_args(argv)
    sizes = list(args.envs)
    threads = list(args.threads) if args.backend == "mujoco_cpu" else [1]
    print(f"CPU cores visible: {os.cpu_count()}; load average: {os.getloadavg()[0]:.2f}")
    print(f"back end: {args.backend}" + (" (CUDA graph)" if args.cuda_graph else ""))
    print(f"{'envs':>6} {'threads':>7} {'device':>7} {'policy steps/s':>15} {'physics steps/s':>16}")
    for n in sizes:
        for t in threads:
            steps = max(2, args.physics_steps // (10 * n))
            r = measure(n, steps, t, backend=args.backend, device=args.device, cuda_graph=args.cuda_graph)
            print(f"{n:6d} {t:7d} {r['device']:>7} {r['policy_steps_per_s']:15.0f} {r['physics_steps_per_s']:16.0f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
