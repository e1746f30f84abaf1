"""On-policy training loop: rollouts from a BruceEnv, algorithm updates, metrics and checkpoints.

Per iteration: ``num_steps_per_env`` env steps (act -> step -> process_env_step), then
``compute_returns`` and ``update``. Every iteration appends one row to ``metrics.csv`` (reward,
episode length and its normalized value, episode energy and mean power, every algorithm metric:
losses, KL, J and limits per constraint, multipliers or coefficients; fps), and, when the optional
``tensorboard`` package is installed, the same scalars to TensorBoard.

Checkpoints follow the rsl_rl / ECO layout read by :func:`rl_bridge.policies.load_policy`:
``{'model_state_dict': {actor.*, critic.*, cost_critic.*, std}, 'optimizer_state_dict', 'iter',
'infos', ...}`` plus the algorithm's own state (multipliers, cost tracker, generator) so that a run
resumes where it stopped. On resume the environments start fresh episodes.
"""

from __future__ import annotations

import contextlib
import csv
import math
import time
from collections import deque
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import torch

from rl_bridge.algorithms import make_algorithm
from rl_bridge.algorithms.config import AlgorithmConfig
from rl_bridge.mirror import ACTION_MIRROR, ECO_OBS_MIRROR
from rl_bridge.networks import ActorCritic


@dataclass
class RunnerConfig:
    """Runner settings: steps per env per iteration (ECO code: 60), checkpoint interval (iterations),
    output directory, torch device, episode-statistics window, progress bar on/off.

    ``init_actor``: a policy checkpoint (a path, or the name of a shipped policy such as ``bc``) whose
    actor weights the run starts from, e.g. a distilled student; its std is not taken (``init_std``
    sets it). Empty: a freshly initialised actor. See :mod:`rl_bridge.algorithms.warm_start` for the
    critic warm-up and the behaviour-cloning term that usually go with it.

    ``update_threads``: torch CPU threads during the learning update only (0: as set for the process;
    the physics threads are idle then, so the update may take every core while the rollout keeps one
    inference thread). ``update_bf16``: run the update's forward and backward passes under CPU bf16
    autocast (AMX on recent Xeons, about 4x faster matmuls here; the stored log-probabilities stay
    float32, so the PPO ratio carries bf16 rounding of the action mean, about 0.4 % of its size).
    """

    num_steps_per_env: int = 60
    save_interval: int = 50
    out_dir: str = "runs/train"
    device: str = "cpu"
    episode_window: int = 100
    progress: bool = True
    actor_hidden: tuple[int, ...] = (512, 256, 128)
    critic_hidden: tuple[int, ...] = (768, 256, 128)
    init_std: float = 1.0
    init_actor: str = ""
    update_threads: int = 0
    update_bf16: bool = False

    def __post_init__(self):
        for name in ("num_steps_per_env", "save_interval", "episode_window"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"RunnerConfig.{name} must be an integer >= 1, got {v!r}")
        if not str(self.device).startswith(("cpu", "cuda")):
            raise ValueError(f"RunnerConfig.device must be 'cpu' or 'cuda[:k]', got {self.device!r}")
        if str(self.device).startswith("cuda") and not torch.cuda.is_available():
            raise ValueError("RunnerConfig.device is cuda but torch sees no CUDA device")
        self.actor_hidden = tuple(int(h) for h in self.actor_hidden)
        self.critic_hidden = tuple(int(h) for h in self.critic_hidden)
        if not self.actor_hidden or not self.critic_hidden or min(self.actor_hidden + self.critic_hidden) < 1:
            raise ValueError("RunnerConfig.actor_hidden / critic_hidden need at least one layer of width >= 1")
        if isinstance(self.update_threads, bool) or not isinstance(self.update_threads, int) \
                or not 0 <= self.update_threads <= 256:
            raise ValueError(f"RunnerConfig.update_threads must be an integer in [0, 256], got {self.update_threads!r}")
        if not isinstance(self.update_bf16, bool):
            raise ValueError(f"RunnerConfig.update_bf16 must be true or false, got {self.update_bf16!r}")
        if not isinstance(self.init_actor, str):
            raise ValueError(f"RunnerConfig.init_actor must be a path or a shipped policy name, got {self.init_actor!r}")
        if not (0.0 < self.init_std <= 10.0):
            raise ValueError(f"RunnerConfig.init_std={self.init_std} is outside (0, 10]")


def read_actor_checkpoint(path: str | Path) -> tuple[Path, dict]:
    """The file and the ``model_state_dict`` of the training checkpoint at ``path`` (or of the shipped
    policy of that name), whose ``actor.*`` weights a run can start from. FileNotFoundError /
    IsADirectoryError for a missing path, KeyError for missing keys, ValueError for an exported
    policy or a damaged file, each naming it."""
    from rl_bridge.policies import check_checkpoint, check_policy_path, detect_format, load_checkpoint

    file = check_policy_path(path)
    if detect_format(file) != "checkpoint":
        raise ValueError(f"init actor {file}: an exported policy (TorchScript or ONNX); a run starts from the "
                         f"weights of a torch checkpoint (.pt with 'model_state_dict')")
    return file, check_checkpoint(load_checkpoint(file), file)


def load_actor_weights(actor_critic: ActorCritic, path: str | Path) -> Path:
    """Copy the ``actor.*`` weights of the checkpoint at ``path`` (:func:`read_actor_checkpoint`) into
    ``actor_critic``; returns the file read. ValueError naming both layer lists when the sizes differ;
    the critics and the std are left as they are."""
    from rl_bridge.networks import linear_sizes

    file, saved = read_actor_checkpoint(path)
    actor = {k[len("actor."):]: v for k, v in saved.items() if k.startswith("actor.")}
    built = linear_sizes(actor_critic.state_dict(), "actor")
    have = linear_sizes(saved, "actor")
    if have != built:
        raise ValueError(f"init actor {file}: its actor has layers {have}, this run builds {built} (observation "
                         f"size, --actor-hidden and the action size must match)")
    actor_critic.actor.load_state_dict(actor)
    return file


class OnPolicyRunner:
    """Trains ``algorithm`` (a name of :data:`rl_bridge.algorithms.ALGORITHMS`) on ``env``.

    ``infos`` is stored in every checkpoint (plain values only: it must survive
    ``torch.load(weights_only=True)``).
    """

    def __init__(self, env, algorithm: str, alg_config: AlgorithmConfig, config: RunnerConfig | None = None,
                 infos: dict | None = None):
        self.env = env
        self.cfg = cfg = config if config is not None else RunnerConfig()
        self.device = torch.device(cfg.device)
        self.out_dir = Path(cfg.out_dir)
        self.infos = dict(infos or {})
        num_costs = len(env.cost_names)
        if tuple(alg_config.costs.names) != tuple(env.cost_names):
            raise ValueError(f"the algorithm's cost names {alg_config.costs.names} must be the env's "
                             f"{env.cost_names}")
        self.actor_critic = ActorCritic(env.num_obs, env.num_critic_obs, env.num_actions, cfg.actor_hidden,
                                        cfg.critic_hidden, num_costs=num_costs, init_std=cfg.init_std)
        if cfg.init_actor:
            # before the algorithm is built: a warm start's behaviour-cloning reference is this actor
            load_actor_weights(self.actor_critic, cfg.init_actor)
        self.alg = make_algorithm(algorithm, self.actor_critic, alg_config, ECO_OBS_MIRROR, ACTION_MIRROR,
                                  self.device)
        self.alg.init_storage(env.num_envs, cfg.num_steps_per_env, (env.num_obs,), (env.num_critic_obs,),
                              (env.num_actions,))
        w = cfg.episode_window
        self.ep_length, self.ep_return, self.ep_energy = deque(maxlen=w), deque(maxlen=w), deque(maxlen=w)
        self.ep_timeout = deque(maxlen=w)
        self.rows: list[dict] = []
        self._writer = None

    # --- checkpoints --------------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        state = self.alg.state_dict()
        state["iter"] = int(self.alg.iteration)
        state["infos"] = self.infos
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + ".tmp")
        torch.save(state, tmp)
        tmp.replace(path)
        return path

    def load(self, path: str | Path) -> int:
        """Resume from a checkpoint of this algorithm; returns its iteration."""
        state = torch.load(str(path), map_location=self.device, weights_only=True)
        self.alg.load_state_dict(state)
        return int(self.alg.iteration)

    # --- training -----------------------------------------------------------------------------------
    def learn(self, num_iterations: int) -> list[dict]:
        """Run ``num_iterations`` more iterations; write metrics and checkpoints; return the rows."""
        if isinstance(num_iterations, bool) or not isinstance(num_iterations, int) or num_iterations < 1:
            raise ValueError(f"num_iterations must be an integer >= 1, got {num_iterations!r}")
        env, alg, cfg = self.env, self.alg, self.cfg
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self._open_tensorboard()
        obs_np, critic_np = env.reset()
        obs, critic_obs = self._t(obs_np), self._t(critic_np)
        bar = self._progress(num_iterations)
        alg.train_mode()
        try:
            for _ in range(num_iterations):
                start = time.perf_counter()
                reward_sum, cost_sum, terms_sum, falls = 0.0, 0.0, {}, {}
                env_time = 0.0
                for _step in range(cfg.num_steps_per_env):
                    actions = alg.act(obs, critic_obs)
                    t_env = time.perf_counter()
                    obs_np, critic_np, rewards, costs, dones, timeouts, info = env.step(actions.cpu().numpy())
                    env_time += time.perf_counter() - t_env
                    obs, critic_obs = self._t(obs_np), self._t(critic_np)
                    alg.process_env_step(self._t(rewards), self._t(costs), self._t(dones), self._t(timeouts))
                    reward_sum += float(rewards.mean())
                    cost_sum += float(costs[:, 0].mean())
                    for k, v in info["reward_terms"].items():
                        terms_sum[k] = terms_sum.get(k, 0.0) + v
                    for k, v in info["fall_counts"].items():
                        falls[k] = falls.get(k, 0) + v
                    ep = info["episodes"]
                    self.ep_length.extend(ep["length"].tolist())
                    self.ep_return.extend(ep["return"].tolist())
                    self.ep_energy.extend(ep["energy_j"].tolist())
                    self.ep_timeout.extend(ep["timeout"].tolist())
                collect_s = time.perf_counter() - start
                alg.compute_returns(critic_obs)
                t_learn = time.perf_counter()
                with self._update_context():
                    metrics = alg.update()
                learn_s = time.perf_counter() - t_learn
                steps = cfg.num_steps_per_env
                row = self._row(metrics, reward_sum / steps, cost_sum / steps, {k: v / steps for k, v in terms_sum.items()},
                                falls, collect_s, learn_s, env_time)
                self.rows.append(row)
                self._log(row)
                if bar is not None:
                    bar.set_postfix(fps=f"{row['fps']:.0f}", reward=f"{row['mean_reward']:.3g}",
                                    ep_len=f"{row['normalized_episode_length']:.2f}")
                    bar.update(1)
                if alg.iteration % cfg.save_interval == 0:
                    self.save(self.out_dir / f"model_{alg.iteration:04d}.pt")
        finally:
            # an interrupted run (Ctrl-C, SIGTERM from the CLI) keeps its last completed iteration
            if bar is not None:
                bar.close()
            self.save(self.out_dir / f"model_{alg.iteration:04d}.pt")
            self.save(self.out_dir / "latest.pt")
        if self._writer is not None:
            self._writer.flush()
        return self.rows

    @contextlib.contextmanager
    def _update_context(self):
        """The update's thread count and bf16 autocast (RunnerConfig.update_threads / update_bf16)."""
        threads = torch.get_num_threads()
        if self.cfg.update_threads:
            torch.set_num_threads(self.cfg.update_threads)
        bf16 = self.cfg.update_bf16 and self.device.type == "cpu"
        try:
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                yield
        finally:
            torch.set_num_threads(threads)

    def _t(self, x: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.asarray(x, dtype=np.float32), device=self.device)

    def _row(self, metrics, mean_reward, mean_cost, terms, falls, collect_s, learn_s, env_s) -> dict:
        env = self.env
        n_steps = env.num_envs * self.cfg.num_steps_per_env
        if self.ep_length:
            lengths = np.asarray(self.ep_length, dtype=float)
            ep_len, completed = float(lengths.mean()), len(lengths)
            energy = np.asarray(self.ep_energy, dtype=float)
            power = float(np.mean(energy / (lengths * env.policy_dt)))
            ep_energy, ep_return = float(energy.mean()), float(np.mean(self.ep_return))
            timeout_frac = float(np.mean(self.ep_timeout))
        else:
            # no episode has ended yet: the running episodes' lengths are a lower bound
            ep_len, completed = float(env.episode_step.mean()), 0
            power, ep_energy, ep_return, timeout_frac = (float("nan"),) * 4
        row = {"iteration": int(self.alg.iteration), "fps": n_steps / max(collect_s + learn_s, 1e-9),
               "env_steps_per_s": n_steps / max(env_s, 1e-9),
               "physics_steps_per_s": n_steps * env.cfg.decimation / max(env_s, 1e-9),
               "collect_s": collect_s, "learn_s": learn_s, "mean_reward": mean_reward,
               "mean_energy_per_step_j": mean_cost, "mean_power_w": mean_cost / env.policy_dt,
               "episode_length": ep_len, "normalized_episode_length": ep_len / env.max_episode_steps,
               "episodes_completed": completed, "episode_return": ep_return, "episode_energy_j": ep_energy,
               "episode_power_w": power, "timeout_fraction": timeout_frac}
        row.update({k: float(v) for k, v in metrics.items()})
        row.update({f"reward/{k}": v for k, v in terms.items()})
        row.update({f"falls/{k}": v for k, v in falls.items()})
        return row

    # --- logging ------------------------------------------------------------------------------------
    def _log(self, row: dict) -> None:
        path = self.out_dir / "metrics.csv"
        header = None
        if path.exists() and path.stat().st_size:
            with path.open(newline="") as f:
                header = next(csv.reader(f), None)
        new_file = header is None
        if new_file:
            header = list(row)
        with path.open("a", newline="") as f:
            w = csv.DictWriter(f, fieldnames=header, extrasaction="ignore", restval="")
            if new_file:
                w.writeheader()
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) and math.isfinite(v) else v) for k, v in row.items()})
        if self._writer is not None:
            for k, v in row.items():
                if isinstance(v, (int, float)) and math.isfinite(v):
                    self._writer.add_scalar(k, v, row["iteration"])

    def _open_tensorboard(self) -> None:
        if self._writer is not None:
            return
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError:  # tensorboard is optional
            return
        self._writer = SummaryWriter(str(self.out_dir / "tensorboard"))

    def _progress(self, total: int):
        if not self.cfg.progress:
            return None
        try:
            from tqdm import tqdm
        except ImportError:
            return None
        return tqdm(total=total, desc=f"train {self.alg.name}", unit="it", dynamic_ncols=True)

    def describe(self) -> dict:
        return {"runner": asdict(self.cfg), "variant": self.alg.variant()}
