"""``eco-mpc train`` and ``eco-mpc train-search``: constrained RL for BRUCE on the bench's MuJoCo model.

Energy limit units: ``--energy-limit`` is a PER-EPISODE energy in joules over a full episode
(``--episode-s``, 24 s by default), as in the paper (60 J ~ 2.5 W x 24 s at 0.1 m/s). The per-step
cost is the leg joints' absolute mechanical work over one 10 ms policy step (J; see
:mod:`rl_bridge.env.costs`). The algorithm's J_C estimate (``--cost-estimate``, default
``per_step``: the mean cost per step over completed episodes, length-normalized so that an early
fall does not make an episode cheap) is compared with the limit converted to the same units by
:func:`rl_bridge.env.costs.energy_limit_for_estimate` (per_step: limit / 2400 steps, i.e. the same
mean power). Both numbers are written to ``config.json``.

``train-search`` runs independent trainings, one per energy limit, in a local process pool (or a
Dask LocalCluster on 127.0.0.1 with ``--backend dask``), then picks the smallest limit whose final
normalized episode length reaches ``--target`` (0.9), the paper's linear threshold search.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import signal
import sys
import threading
from pathlib import Path

from eco_mpc.config import number_list
from eco_mpc.provenance import package_versions
from rl_bridge.env.config import BACKENDS, REWARD_PRESETS

# spelled out so that building the parser does not import torch; a test keeps it equal to the registry
ALGO_NAMES = ("ppo", "ppo_shaped", "ppo_lag", "pid_lag", "p3o", "ipo", "ipo_eco", "crpo")


_int_list = number_list(int, "integers")
_float_list = number_list(float, "numbers")


def _range(text: str) -> tuple[float, float]:
    v = _float_list(text)
    if len(v) == 1:
        return v[0], v[0]
    if len(v) != 2:
        raise argparse.ArgumentTypeError(f"expected a value or low,high, got {text!r}")
    return v


def _add_training_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--algo", choices=ALGO_NAMES, default="ppo_lag", help="learning algorithm (default ppo_lag, ECO)")
    p.add_argument("--mirror-limit", type=float, default=0.05, help="mirror cost threshold b2 (default 0.05)")
    p.add_argument("--cost-estimate", choices=("per_step", "episodic_sum", "discounted"), default="per_step",
                   help="how the algorithm measures J_C; the energy limit is converted to match")
    p.add_argument("--envs", type=int, default=64, help="parallel environments")
    p.add_argument("--iterations", type=int, default=100, help="learning iterations")
    p.add_argument("--steps-per-env", type=int, default=60, help="env steps per env per iteration (ECO: 60)")
    p.add_argument("--device", default="cpu", help="torch device of the networks: cpu or cuda")
    p.add_argument("--physics-backend", choices=BACKENDS, default="mujoco_cpu",
                   help="physics: MuJoCo on CPU threads, or MuJoCo Warp (the [gpu] extra) on --physics-device")
    p.add_argument("--physics-device", default="auto",
                   help="mujoco_warp only: cuda, cuda:N, cpu (Warp's CPU device, for checking) or auto")
    p.add_argument("--cuda-graph", action="store_true",
                   help="mujoco_warp on CUDA: record each policy step once as a CUDA graph and replay it")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--episode-s", type=float, default=24.0, help="episode time limit (s)")
    p.add_argument("--vx", type=_range, default=(0.1, 0.1), help="forward command, value or low,high (m/s)")
    p.add_argument("--vy", type=_range, default=(0.0, 0.0), help="lateral command, value or low,high (m/s)")
    p.add_argument("--yaw-rate", type=_range, default=(-0.5, 0.5), 
                   help="yaw-rate command range (rad/s); write a negative low as --yaw-rate=-0.5,0.5")
    p.add_argument("--rewards", choices=REWARD_PRESETS, default="table_i",
                   help="reward terms: the paper's Table I, or Table I plus the ECO code's extra terms "
                        "(hard velocity tracking, low speed, velocity mismatch, base acceleration, feet "
                        "distance) with the total clipped at 0")
    p.add_argument("--no-randomize", action="store_true", help="no domain randomization, no observation noise")
    p.add_argument("--no-disturbances", action="store_true", help="no pushes and velocity kicks")
    p.add_argument("--learning-rate", type=float, default=1e-5, help="Adam step (ECO: 1e-5)")
    p.add_argument("--multiplier", choices=("adam", "gradient_ascent", "pid"), default=None,
                   help="Lagrange multiplier update (default: the algorithm's)")
    p.add_argument("--multiplier-lr", type=float, default=1e-3, help="multiplier step beta (ECO: 1e-3)")
    p.add_argument("--energy-weight", type=float, default=-0.01,
                   help="ppo_shaped only: reward weight mu_e on the per-step energy cost (J per step)")
    p.add_argument("--actor-hidden", type=_int_list, default=(512, 256, 128))
    p.add_argument("--critic-hidden", type=_int_list, default=(768, 256, 128))
    p.add_argument("--save-interval", type=int, default=50, help="checkpoint every N iterations")
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads")
    p.add_argument("--physics-threads", type=int, default=2, help="threads stepping MuJoCo (default 2)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def add_train_commands(subparsers) -> None:
    """Register ``train`` and ``train-search`` on an argparse subparsers object."""
    p = subparsers.add_parser("train", help="train an ECO-style policy with constrained RL (MuJoCo on CPU, or MuJoCo Warp)")
    _add_training_options(p)
    p.add_argument("--energy-limit", type=float, default=60.0,
                   help="energy threshold b1 in J PER EPISODE of --episode-s (paper: 60 J over 24 s = 2.5 W)")
    p.add_argument("--out", required=True, help="run directory: model_XXXX.pt, latest.pt, metrics.csv, config.json")
    p.add_argument("--resume", default=None, help="checkpoint to continue from")
    p.set_defaults(func=cmd_train)

    s = subparsers.add_parser("train-search", help="linear search over energy limits (parallel trainings)")
    _add_training_options(s)
    s.add_argument("--energy-limits", type=_float_list, default=(20.0, 40.0, 60.0, 80.0, 100.0),
                   help="candidate limits, J per episode (default 20,40,60,80,100)")
    s.add_argument("--target", type=float, default=0.9, help="normalized episode length to reach (default 0.9)")
    s.add_argument("--workers", type=int, default=2, help="trainings run at once")
    s.add_argument("--backend", choices=("pool", "dask"), default="pool",
                   help="local process pool, or a Dask LocalCluster on 127.0.0.1 (the [dist] extra)")
    s.add_argument("--out", required=True, help="search directory: one run per limit, search.csv, summary.json")
    s.set_defaults(func=cmd_train_search)


# --- building a run ----------------------------------------------------------------------------------

def build_env_config(args):
    from rl_bridge.env import CommandConfig, EnvConfig, fixed_randomization, no_disturbances
    from rl_bridge.env.config import DisturbanceConfig, RandomizationConfig, reward_preset

    return EnvConfig(num_envs=args.envs, episode_s=args.episode_s, seed=args.seed, randomize=not args.no_randomize,
                     physics_threads=args.physics_threads, backend=args.physics_backend,
                     physics_device=args.physics_device, cuda_graph=args.cuda_graph,
                     randomization=fixed_randomization() if args.no_randomize else RandomizationConfig(),
                     disturbances=no_disturbances() if args.no_disturbances else DisturbanceConfig(),
                     commands=CommandConfig(vx=args.vx, vy=args.vy, yaw_rate=args.yaw_rate),
                     rewards=reward_preset(args.rewards))


def build_algorithm_config(args, episode_steps: int):
    """The algorithm config of a run and the energy limit in the estimate's units."""
    import dataclasses

    from rl_bridge.algorithms import default_config
    from rl_bridge.algorithms.config import PPOConfig, ShapingConfig
    from rl_bridge.env.costs import COST_NAMES, energy_limit_for_estimate

    base = default_config(args.algo)
    limit = energy_limit_for_estimate(args.energy_limit, args.cost_estimate, episode_steps, base.costs.gamma_c)
    parts = {"ppo": PPOConfig(learning_rate=args.learning_rate, seed=args.seed),
             "costs": dataclasses.replace(base.costs, names=COST_NAMES, limits=(limit,), estimate=args.cost_estimate)}
    if base.mirror.mode != "off":
        parts["mirror"] = dataclasses.replace(base.mirror, limit=args.mirror_limit)
    kind = args.multiplier or base.multiplier.kind
    parts["multiplier"] = dataclasses.replace(base.multiplier, kind=kind, lr=args.multiplier_lr)
    if args.algo == "ppo_shaped":
        parts["shaping"] = ShapingConfig(cost_weights=(args.energy_weight,))
    return default_config(args.algo, **parts), limit


def run_training(args) -> dict:
    """Train as ``args`` say; return a summary of the final iteration."""
    import torch

    from rl_bridge.env import BruceEnv
    from rl_bridge.runners import OnPolicyRunner, RunnerConfig

    for name, low in (("envs", 1), ("iterations", 1), ("steps_per_env", 1), ("save_interval", 1), ("threads", 1)):
        if getattr(args, name) < low:
            raise ValueError(f"--{name.replace('_', '-')} must be >= {low}, got {getattr(args, name)}")
    if not args.energy_limit >= 0:
        raise ValueError(f"--energy-limit must be >= 0 J per episode, got {args.energy_limit}")
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    env_cfg = build_env_config(args)
    alg_cfg, limit = build_algorithm_config(args, env_cfg.max_episode_steps)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    energy = {"limit_j_per_episode": args.energy_limit, "episode_s": env_cfg.episode_s,
              "episode_steps": env_cfg.max_episode_steps,
              "limit_mean_power_w": args.energy_limit / env_cfg.episode_s,
              "cost_estimate": args.cost_estimate, "limit_in_estimate_units": limit,
              "cost_per_step": "sum over 10 physics steps of sum_j |tau_j qdot_j| dt over the 10 leg joints (J)"}
    runner_cfg = RunnerConfig(num_steps_per_env=args.steps_per_env, save_interval=args.save_interval,
                              out_dir=str(out), device=args.device, progress=not args.no_progress,
                              actor_hidden=args.actor_hidden, critic_hidden=args.critic_hidden)
    infos = {"obs_spec": "eco", "env_config": env_cfg.to_dict(), "energy": energy, "algorithm": args.algo}
    env = BruceEnv(env_cfg)
    runner = OnPolicyRunner(env, args.algo, alg_cfg, runner_cfg, infos=infos)
    start_iter = 0
    if args.resume:
        if not Path(args.resume).is_file():
            raise FileNotFoundError(f"--resume: no checkpoint at {args.resume}")
        start_iter = runner.load(args.resume)
    config = {"command": "train", "args": {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(args).items()
                                          if k != "func"},
              "resumed_from": args.resume, "start_iteration": start_iter, "energy": energy,
              "env": env_cfg.to_dict(), "variant": runner.alg.variant(), "runner": runner.describe()["runner"],
              "versions": package_versions(),
              "backend": {"physics": env_cfg.backend, "device": getattr(env.backend, "device", "cpu"),
                          "pd": "the bench's explicit PD at every 1 kHz physics step"}}
    name = "config.json" if not (out / "config.json").exists() else f"config_resume_{start_iter:04d}.json"
    (out / name).write_text(json.dumps(config, indent=2, default=str))
    with _sigterm_as_interrupt():
        try:
            rows = runner.learn(args.iterations)
        finally:
            env.close()
    last = rows[-1]
    summary = {"out": str(out), "algorithm": args.algo, "energy_limit_j": args.energy_limit,
               "iterations": int(last["iteration"]), "checkpoint": str(out / "latest.pt"),
               "normalized_episode_length": last["normalized_episode_length"],
               "episode_length": last["episode_length"], "mean_reward": last["mean_reward"],
               "episode_energy_j": last["episode_energy_j"], "mean_power_w": last["mean_power_w"],
               "mirror_cost": last.get("J/mirror"), "fps": last["fps"]}
    summary = {k: (None if isinstance(v, float) and v != v else v) for k, v in summary.items()}
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    return summary


@contextlib.contextmanager
def _sigterm_as_interrupt():
    """SIGTERM (a scheduler's or `timeout`'s kill) ends training like Ctrl-C, so the runner still
    writes its last completed iteration to latest.pt. Only the main thread can own a signal handler."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def _raise(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, _raise)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def cmd_train(args) -> int:
    try:
        summary = run_training(args)
    except KeyboardInterrupt:
        print(f"eco-mpc train: interrupted; the last completed iteration is in {Path(args.out) / 'latest.pt'}",
              file=sys.stderr)
        return 130
    print(json.dumps(summary, default=str))
    return 0


# --- threshold search --------------------------------------------------------------------------------

def _search_job(kwargs: dict) -> dict:
    """One training of the search, from plain keyword values (picklable for the pools)."""
    args = argparse.Namespace(**kwargs)
    return run_training(args)


def choose_limit(results: list[dict], target: float) -> float | None:
    """The smallest energy limit whose normalized episode length reaches ``target``, or None."""
    ok = [r["energy_limit_j"] for r in results
          if r.get("normalized_episode_length") is not None and r["normalized_episode_length"] >= target]
    return min(ok) if ok else None


def cmd_train_search(args) -> int:
    if args.workers < 1:
        raise ValueError(f"--workers must be >= 1, got {args.workers}")
    if not 0.0 < args.target <= 1.0:
        raise ValueError(f"--target must lie in (0, 1], got {args.target}")
    limits = sorted(set(args.energy_limits))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = {k: v for k, v in vars(args).items()
            if k not in ("func", "energy_limits", "target", "workers", "backend", "out", "command")}
    base["no_progress"] = True
    jobs = [dict(base, energy_limit=lim, out=str(out / f"limit_{lim:g}J"), resume=None) for lim in limits]
    if args.backend == "dask":
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError as exc:
            raise ImportError("--backend dask needs dask.distributed: pip install 'eco-mpc[dist]'") from exc
        with LocalCluster(n_workers=min(args.workers, len(jobs)), threads_per_worker=1, processes=True,
                          host="127.0.0.1", dashboard_address=None) as cluster, Client(cluster) as client:
            results = client.gather(client.map(_search_job, jobs, pure=False))
    else:
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        with ctx.Pool(min(args.workers, len(jobs))) as pool:
            results = pool.map(_search_job, jobs)
    chosen = choose_limit(results, args.target)
    fields = ["energy_limit_j", "normalized_episode_length", "episode_length", "mean_reward", "episode_energy_j",
              "mean_power_w", "mirror_cost", "iterations", "out"]
    with (out / "search.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in sorted(results, key=lambda r: r["energy_limit_j"]):
            w.writerow(r)
    summary = {"algorithm": args.algo, "limits_j": limits, "target_normalized_episode_length": args.target,
               "iterations": args.iterations, "chosen_limit_j": chosen, "backend": args.backend,
               "results": sorted(results, key=lambda r: r["energy_limit_j"])}
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    print(json.dumps({"chosen_limit_j": chosen, "limits_j": limits, "out": str(out)}))
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="rl_bridge.train_cli")
    add_train_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
