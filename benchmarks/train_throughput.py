"""Throughput of the training environment: ``python -m benchmarks.train_throughput [--backend mujoco_batch,mujoco_cpu]``.

Prints, for each batch size, policy steps per second (env steps, 10 ms of simulated time each) and
physics steps per second (1 kHz MuJoCo steps, ten per policy step), with the full environment
(randomized plants, observations, rewards, costs, resets) under random actions. Numbers depend on
the machine and its load; they are measurements, not guarantees. Several back ends given as a comma
list run in turn for each batch size and thread count, so that they meet the same load. The split of a
training iteration (physics, PD and read-out, observations, inference, update) is printed by
``python -m benchmarks.train_profile``.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from eco_mpc.config import number_list
from rl_bridge.env import BruceEnv, EnvConfig
from rl_bridge.env.config import BACKENDS

CPU_BACKENDS = ("mujoco_cpu", "mujoco_batch")


def _backends(text: str) -> tuple[str, ...]:
    names = tuple(b for b in text.split(",") if b)
    unknown = [b for b in names if b not in BACKENDS]
    if not names or unknown:
        raise argparse.ArgumentTypeError(f"unknown back end(s) {unknown or text!r}; choose from {BACKENDS}")
    return names


def measure(num_envs: int, steps: int, threads: int, seed: int = 0, backend: str = "mujoco_cpu",
            device: str = "auto", cuda_graph: bool = False, integration_dt: float = 0.001) -> dict:
    """Time ``steps`` policy steps of ``num_envs`` envs after warm-up steps (two: a CUDA graph is
    recorded on the second)."""
    env = BruceEnv(EnvConfig(num_envs=num_envs, physics_threads=threads, seed=seed, backend=backend,
                             physics_device=device, cuda_graph=cuda_graph,
                             physics_step_ms=int(round(integration_dt * 1000))))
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
                   help="comma-separated physics thread counts (mujoco_cpu, mujoco_batch)")
    p.add_argument("--backend", type=_backends, default=("mujoco_cpu",),
                   help=f"comma-separated back ends, run in turn: {', '.join(BACKENDS)}")
    p.add_argument("--integration-dt", type=float, default=0.001,
                   help="mujoco_batch: MuJoCo's step, 0.001 (the bench) or 0.002 s (the coarse option)")
    p.add_argument("--device", default="auto", help="mujoco_warp: cuda, cuda:N, cpu or auto")
    p.add_argument("--cuda-graph", action="store_true", help="mujoco_warp on CUDA: replay each policy step as a graph")
    p.add_argument("--physics-steps", type=int, default=20000,
                   help="about this many physics steps per measurement (at least 2 policy steps)")
    args = p.parse_args(argv)
    sizes = list(args.envs)
    print(f"CPU cores visible: {os.cpu_count()}; load average: {os.getloadavg()[0]:.2f}")
    print(f"{'back end':>14} {'envs':>6} {'threads':>7} {'device':>7} {'policy steps/s':>15} {'physics steps/s':>16}")
    for n in sizes:
        for t in args.threads:
            for backend in args.backend:
                if backend not in CPU_BACKENDS and t != args.threads[0]:
                    continue
                steps = max(2, args.physics_steps // (10 * n))
                dt = args.integration_dt if backend == "mujoco_batch" else 0.001
                r = measure(n, steps, t if backend in CPU_BACKENDS else 1, backend=backend, device=args.device,
                            cuda_graph=args.cuda_graph, integration_dt=dt)
                graph = args.cuda_graph and backend == "mujoco_warp"
                name = backend + (" (2 ms)" if dt > 0.0015 else "") + (" (CUDA graph)" if graph else "")
                print(f"{name:>14} {n:6d} {r['threads']:7d} {r['device']:>7} {r['policy_steps_per_s']:15.0f} "
                      f"{r['physics_steps_per_s']:16.0f}")
    print(f"load average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
