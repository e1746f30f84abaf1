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

Configuration: the flags set the common fields; ``--config FILE.yaml`` (sections ``env``,
``algorithm``, ``runner``) and ``--set section.field=value`` reach every field on top of them, the
domain randomization included (``--set env.randomization.friction=[0.5,1.5]``); a field given both by
a flag and by the file or ``--set`` is refused. Everything is validated before the environment is
built. ``eco-mpc config show --section env`` lists the fields.

Library log lines printed while training (MuJoCo Warp's module loads, for one) go to stderr; stdout
carries only the final JSON line.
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

from eco_mpc.config import (TRAIN_SECTIONS, ConfigError, add_config_options, build, check_flag_conflicts,
                            load_sections, number_list)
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
    p.add_argument("--algo", choices=ALGO_NAMES, default="ppo_lag", help="learning algorithm (ppo_lag: ECO)")
    p.add_argument("--mirror-limit", type=float, default=0.05, help="mirror cost threshold b2")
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
    p.add_argument("--init-actor", default="",
                   help="start from this checkpoint's actor (a path, or a shipped policy name such as bc)")
    p.add_argument("--init-std", type=float, default=1.0, help="initial action std (action units)")
    p.add_argument("--critic-warmup", type=int, default=0,
                   help="first iterations in which only the critics learn (the actor is frozen)")
    p.add_argument("--bc-weight", type=float, default=0.0,
                   help="initial weight of behaviour cloning toward the initial actor (0: off)")
    p.add_argument("--bc-decay", type=int, default=100,
                   help="iterations after the warm-up over which --bc-weight falls linearly to 0")
    p.add_argument("--save-interval", type=int, default=50, help="checkpoint every N iterations")
    p.add_argument("--threads", type=int, default=1, help="torch CPU threads")
    p.add_argument("--physics-threads", type=int, default=2, help="threads stepping MuJoCo")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--overwrite", action="store_true", help="replace the run (or search) already in --out")
    add_config_options(p, TRAIN_SECTIONS, "env.randomization.friction=[0.5,1.5]")
    p.set_defaults(flag_defaults={d: p.get_default(d) for d in FLAG_FIELDS})


#: flags that are shorthands for config fields (a field may not be given by both)
FLAG_FIELDS = {
    "envs": "env.num_envs", "episode_s": "env.episode_s", "seed": "env.seed",
    "physics_threads": "env.physics_threads", "physics_backend": "env.backend",
    "physics_device": "env.physics_device", "cuda_graph": "env.cuda_graph", "vx": "env.commands.vx",
    "vy": "env.commands.vy", "yaw_rate": "env.commands.yaw_rate", "learning_rate": "algorithm.ppo.learning_rate",
    "mirror_limit": "algorithm.mirror.limit", "multiplier": "algorithm.multiplier.kind",
    "multiplier_lr": "algorithm.multiplier.lr", "energy_weight": "algorithm.shaping.cost_weights",
    "steps_per_env": "runner.num_steps_per_env", "save_interval": "runner.save_interval",
    "actor_hidden": "runner.actor_hidden", "critic_hidden": "runner.critic_hidden", "device": "runner.device",
    "init_actor": "runner.init_actor", "init_std": "runner.init_std",
    "critic_warmup": "algorithm.warm_start.critic_warmup_iterations", "bc_weight": "algorithm.warm_start.bc_weight",
    "bc_decay": "algorithm.warm_start.bc_decay_iterations",
}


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
                   help="candidate limits, J per episode")
    s.add_argument("--target", type=float, default=0.9, help="normalized episode length to reach")
    s.add_argument("--workers", type=int, default=2, help="trainings run at once")
    s.add_argument("--backend", choices=("pool", "dask"), default="pool",
                   help="local process pool, or a Dask LocalCluster on 127.0.0.1 (the [dist] extra)")
    s.add_argument("--out", required=True, help="search directory: one run per limit, search.csv, summary.json")
    s.set_defaults(func=cmd_train_search)


# --- building a run ----------------------------------------------------------------------------------

def config_values(args) -> dict:
    """The env / algorithm / runner sections of --config and --set (checked against the flags)."""
    values = load_sections(getattr(args, "config", None), getattr(args, "set", None) or [], TRAIN_SECTIONS)
    check_flag_conflicts(values, args, FLAG_FIELDS, getattr(args, "flag_defaults", {}))
    return values


def build_env_config(args, values: dict | None = None):
    from rl_bridge.env import CommandConfig, EnvConfig, fixed_randomization, no_disturbances
    from rl_bridge.env.config import DisturbanceConfig, RandomizationConfig, reward_preset

    try:
        base = EnvConfig(num_envs=args.envs, episode_s=args.episode_s, seed=args.seed, randomize=not args.no_randomize,
                         physics_threads=args.physics_threads, backend=args.physics_backend,
                         physics_device=args.physics_device, cuda_graph=args.cuda_graph,
                         randomization=fixed_randomization() if args.no_randomize else RandomizationConfig(),
                         disturbances=no_disturbances() if args.no_disturbances else DisturbanceConfig(),
                         commands=CommandConfig(vx=args.vx, vy=args.vy, yaw_rate=args.yaw_rate),
                         rewards=reward_preset(args.rewards))
    except ValueError as exc:
        raise ConfigError(f"env: {exc}") from exc
    return build(EnvConfig, (values or {}).get("env"), "env", base=base)


def build_algorithm_config(args, episode_steps: int, values: dict | None = None):
    """The algorithm config of a run and the energy limit in the estimate's units."""
    import dataclasses

    from rl_bridge.algorithms import default_config
    from rl_bridge.algorithms.config import AlgorithmConfig, PPOConfig, ShapingConfig
    from rl_bridge.algorithms.warm_start import WarmStartConfig
    from rl_bridge.env.costs import COST_NAMES, energy_limit_for_estimate

    base = default_config(args.algo)
    limit = energy_limit_for_estimate(args.energy_limit, args.cost_estimate, episode_steps, base.costs.gamma_c)
    try:
        parts = {"ppo": PPOConfig(learning_rate=args.learning_rate, seed=args.seed),
                 "costs": dataclasses.replace(base.costs, names=COST_NAMES, limits=(limit,),
                                              estimate=args.cost_estimate)}
        if base.mirror.mode != "off":
            parts["mirror"] = dataclasses.replace(base.mirror, limit=args.mirror_limit)
        kind = args.multiplier or base.multiplier.kind
        parts["multiplier"] = dataclasses.replace(base.multiplier, kind=kind, lr=args.multiplier_lr)
        parts["warm_start"] = WarmStartConfig(critic_warmup_iterations=args.critic_warmup,
                                              bc_weight=args.bc_weight, bc_decay_iterations=args.bc_decay)
        if args.algo == "ppo_shaped":
            parts["shaping"] = ShapingConfig(cost_weights=(args.energy_weight,))
        cfg = default_config(args.algo, **parts)
    except ValueError as exc:
        raise ConfigError(f"algorithm: {exc}") from exc
    return build(AlgorithmConfig, (values or {}).get("algorithm"), "algorithm", base=cfg), limit


def build_runner_config(args, out: Path, values: dict | None = None):
    from rl_bridge.runners import RunnerConfig

    try:
        base = RunnerConfig(num_steps_per_env=args.steps_per_env, save_interval=args.save_interval,
                            out_dir=str(out), device=args.device, progress=not args.no_progress,
                            actor_hidden=args.actor_hidden, critic_hidden=args.critic_hidden,
                            init_std=args.init_std, init_actor=args.init_actor)
    except ValueError as exc:
        raise ConfigError(f"runner: {exc}") from exc
    runner = (values or {}).get("runner") or {}
    owned = sorted({"out_dir", "progress"} & set(runner))
    if owned:
        raise ConfigError(f"runner.{owned[0]} is set by the command line (--out, --no-progress), not by a config")
    return build(RunnerConfig, runner, "runner", base=base)


def check_resume(path, algo: str) -> None:
    """Refuse, before anything is built, a --resume file that is not a training checkpoint of --algo."""
    from rl_bridge.policies import FORMAT_NAMES, detect_format, load_checkpoint

    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"--resume: no checkpoint at {p}")
    try:
        kind = detect_format(p)
        state = load_checkpoint(p) if kind == "checkpoint" else None
    except (OSError, ValueError) as exc:
        raise ConfigError(f"--resume: {exc}") from None
    if kind != "checkpoint":
        raise ConfigError(f"--resume {p} is {FORMAT_NAMES[kind]} (an exported policy); training resumes from a "
                          f"training checkpoint: latest.pt or model_NNNN.pt of an eco-mpc train run")
    missing = [k for k in ("model_state_dict", "optimizer_state_dict", "algorithm") if k not in state] \
        if isinstance(state, dict) else ["model_state_dict"]
    if missing:
        raise ConfigError(f"--resume {p} is not a training checkpoint of eco-mpc train (it lacks "
                          f"{', '.join(missing)}); a policy-only checkpoint can be walked, not resumed")
    if state["algorithm"] != algo:
        raise ConfigError(f"--resume {p} was trained with --algo {state['algorithm']}; this run asks for "
                          f"--algo {algo}")


def check_resume_sizes(path, actor_critic) -> None:
    """The checkpoint's networks must be the sizes this run builds; the error names both and the flag."""
    from rl_bridge.networks import linear_sizes
    from rl_bridge.policies import load_checkpoint

    saved = load_checkpoint(path)["model_state_dict"]
    built = actor_critic.state_dict()
    for head, flag in (("actor", "--actor-hidden"), ("critic", "--critic-hidden"), ("cost_critic", "--critic-hidden")):
        has_saved = any(k.startswith(head + ".") for k in saved)
        has_built = any(k.startswith(head + ".") for k in built)
        if has_saved != has_built:
            raise ConfigError(f"--resume {path}: the checkpoint {'has' if has_saved else 'has no'} {head} "
                              f"network, this run {'builds' if has_built else 'builds none'}")
        if not has_saved:
            continue
        a, b = linear_sizes(saved, head), linear_sizes(built, head)
        if a != b:
            hint = ",".join(str(v) for v in a[1:-1])
            raise ConfigError(f"--resume {path}: the checkpoint's {head} has layers {a}, this run builds {b}; "
                              f"pass {flag} {hint} (and the same observation and cost settings)")


def check_init_actor(path, actor_hidden) -> None:
    """Refuse, before anything is built, an --init-actor that is not a checkpoint with an actor of the
    hidden sizes this run builds (the runner checks the input and output sizes again)."""
    from rl_bridge.networks import linear_sizes
    from rl_bridge.runners.on_policy import read_actor_checkpoint

    try:
        file, saved = read_actor_checkpoint(path)
        hidden = linear_sizes(saved, "actor")[1:-1]
    except (OSError, KeyError, ValueError) as exc:
        raise ConfigError(f"--init-actor: {exc}") from None
    if tuple(hidden) != tuple(actor_hidden):
        raise ConfigError(f"--init-actor {file}: its actor's hidden layers are {hidden}, this run builds "
                          f"{list(actor_hidden)}; pass --actor-hidden {','.join(map(str, hidden))}")


def check_train_out(args) -> Path:
    """--out of a training: not a file; an earlier run only with --resume (continue) or --overwrite."""
    from eco_mpc.outputs import TRAIN_FILES, check_run_dir, clear_run_files

    out = check_run_dir(args.out, overwrite=bool(args.resume or args.overwrite), files=TRAIN_FILES)
    if args.overwrite and not args.resume and out.is_dir():
        clear_run_files(out, TRAIN_FILES)
    return out


def check_training(args):
    """Every setting of a training checked before anything is built: (env, algorithm and runner
    configs, the energy limit in the estimate's units). ConfigError names the flag or field."""
    for name, low in (("envs", 1), ("iterations", 1), ("steps_per_env", 1), ("save_interval", 1), ("threads", 1)):
        if getattr(args, name) < low:
            raise ConfigError(f"--{name.replace('_', '-')} must be >= {low}, got {getattr(args, name)}")
    if not args.energy_limit >= 0:
        raise ConfigError(f"--energy-limit must be >= 0 J per episode, got {args.energy_limit}")
    values = config_values(args)
    env_cfg = build_env_config(args, values)
    alg_cfg, limit = build_algorithm_config(args, env_cfg.max_episode_steps, values)
    runner_cfg = build_runner_config(args, Path(args.out), values)
    if args.resume:
        check_resume(args.resume, args.algo)
    if runner_cfg.init_actor:
        check_init_actor(runner_cfg.init_actor, runner_cfg.actor_hidden)
    return env_cfg, alg_cfg, runner_cfg, limit


def run_training(args) -> dict:
    """Train as ``args`` say; return a summary of the final iteration."""
    import torch

    from rl_bridge.env import BruceEnv
    from rl_bridge.runners import OnPolicyRunner

    env_cfg, alg_cfg, runner_cfg, limit = check_training(args)
    out = Path(args.out)
    torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    out.mkdir(parents=True, exist_ok=True)
    energy = {"limit_j_per_episode": args.energy_limit, "episode_s": env_cfg.episode_s,
              "episode_steps": env_cfg.max_episode_steps,
              "limit_mean_power_w": args.energy_limit / env_cfg.episode_s,
              "cost_estimate": args.cost_estimate, "limit_in_estimate_units": limit,
              "cost_per_step": "sum over 10 physics steps of sum_j |tau_j qdot_j| dt over the 10 leg joints (J)"}
    infos = {"obs_spec": "eco", "env_config": env_cfg.to_dict(), "energy": energy, "algorithm": args.algo}
    env = BruceEnv(env_cfg)
    try:
        runner = OnPolicyRunner(env, args.algo, alg_cfg, runner_cfg, infos=infos)
        start_iter = 0
        if args.resume:
            check_resume_sizes(args.resume, runner.actor_critic)
            start_iter = runner.load(args.resume)
    except BaseException:
        env.close()
        raise
    config = {"command": "train", "args": {k: (list(v) if isinstance(v, tuple) else v) for k, v in vars(args).items()
                                          if k not in ("func", "flag_defaults")},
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
    from eco_mpc.report import library_output_to_stderr

    check_training(args)
    check_train_out(args)
    try:
        with library_output_to_stderr():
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
    from eco_mpc.outputs import check_run_dir
    from eco_mpc.report import library_output_to_stderr

    if args.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {args.workers}")
    if not 0.0 < args.target <= 1.0:
        raise ConfigError(f"--target must lie in (0, 1], got {args.target}")
    limits = sorted(set(args.energy_limits))
    search_files = ("search.csv", "summary.json") + tuple(f"limit_{lim:g}J" for lim in limits)
    out = check_run_dir(args.out, args.overwrite, files=search_files)
    base = {k: v for k, v in vars(args).items()
            if k not in ("func", "energy_limits", "target", "workers", "backend", "out", "command")}
    base["no_progress"] = True
    jobs = [dict(base, energy_limit=lim, out=str(out / f"limit_{lim:g}J"), resume=None) for lim in limits]
    for job in jobs:  # every training's settings checked before any worker starts
        check_training(argparse.Namespace(**job))
    for job in jobs:
        check_train_out(argparse.Namespace(**job))
    out.mkdir(parents=True, exist_ok=True)
    with library_output_to_stderr():
        results = _run_search(args, jobs)
    return _report_search(args, out, limits, results)


def _run_search(args, jobs: list[dict]) -> list[dict]:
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
    return results


def _report_search(args, out: Path, limits: list[float], results: list[dict]) -> int:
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
    from eco_mpc.config import command_parser_class

    parser = command_parser_class()(prog="rl_bridge.train_cli")
    add_train_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
