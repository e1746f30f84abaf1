"""The distillation run: teacher data, behaviour cloning, DAgger rounds; resumable stage by stage.

Stages, in order, under the run folder:

1. ``data/bc``: teacher-driven episodes (the MPC teacher acts and labels) until ``bc_samples``;
2. ``bc.pt``: ``bc_steps`` steps of behaviour cloning on them (mirrored samples mixed in);
3. per DAgger round r = 1..R: ``data/dagger_r``, episodes in which the latest student acts and the
   teacher labels (the teacher drives a policy step with probability beta_r = max(beta_min, beta0 / 2^(r-1))),
   until ``dagger_samples``; then ``dagger_r.pt``, ``dagger_steps`` more steps from the previous
   checkpoint on the aggregate: each batch takes ``bc_weight`` of its samples from the teacher data
   and the rest equally from the rounds so far, ``mirror_fraction`` of every part mirrored;
4. ``eval.json``: the final student on the bench (``run_controller`` with the PolicyController).

``progress.json`` records the finished stages; a rerun of the same command skips them, a collection
continues from the shards on disk (episode seeds follow the episode index, so a resumed collection
draws the episodes an uninterrupted one would have) and a training from its last checkpoint (saved
every ``save_every`` steps). ``config.json`` holds the run's settings; a rerun with other settings is
refused, except more DAgger rounds (the rerun continues with them), another evaluation or another
number of collection processes. Every label counts as a sample spent (``samples`` in progress.json).
"""

from __future__ import annotations

import json
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from rl_bridge.distill.dataset import MixtureSampler, ShardWriter, load_dataset, write_json
from rl_bridge.distill.teacher import TEACHER_CHANNELS, TeacherConfig
from eco_mpc.randomization import scaled_randomization  # noqa: F401 (re-exported: the bench shares it)
from rl_bridge.env.config import RandomizationConfig, check_range_pair

TEACHERS = ("mpc",)
#: settings a rerun may change: more DAgger rounds continue a finished run; the evaluation and the
#: number of collection processes do not change the data
EXTENDABLE = ("dagger_rounds", "eval_s", "eval_speeds", "workers")
#: steps cut from the end of a teacher-only episode that fell: a falling teacher demonstrates nothing
FALL_TRIM_STEPS = 20


@dataclass(frozen=True)
class DistillConfig:
    """Settings of a distillation run (samples are policy steps, 10 ms each)."""

    teacher: str = "mpc"
    bc_samples: int = 20000
    bc_steps: int = 3000
    dagger_rounds: int = 2
    dagger_samples: int = 10000
    dagger_steps: int = 1500
    beta0: float = 0.5
    beta_min: float = 0.0
    bc_weight: float = 0.3
    mirror_fraction: float = 0.5
    batch_size: int = 512
    learning_rate: float = 1e-3
    actor_hidden: tuple[int, ...] = (512, 256, 128)
    episode_s: float = 5.0
    vx: tuple[float, float] = (0.05, 0.25)
    vy: tuple[float, float] = (-0.05, 0.05)
    yaw_rate: tuple[float, float] = (-0.3, 0.3)
    randomize: bool = True
    randomization_scale: float = 0.5
    disturbances: bool = True
    swing_apex_m: float = 0.03
    teacher_channel: str = "torque"
    teacher_noise: float = 0.0
    loss_weighting: str = "action"
    workers: int = 2
    episodes_per_task: int = 2
    save_every: int = 500
    eval_s: float = 5.0
    eval_speeds: tuple[float, ...] = (0.1, 0.15, 0.2)
    seed: int = 0

    def __post_init__(self):
        if self.teacher not in TEACHERS:
            raise ValueError(f"DistillConfig.teacher={self.teacher!r}: teachers are {TEACHERS}")
        for name in ("bc_samples", "bc_steps", "dagger_samples", "dagger_steps", "batch_size", "episodes_per_task",
                     "save_every"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"DistillConfig.{name} must be an integer >= 1, got {v!r}")
        if isinstance(self.dagger_rounds, bool) or not isinstance(self.dagger_rounds, int) or self.dagger_rounds < 0:
            raise ValueError(f"DistillConfig.dagger_rounds must be an integer >= 0, got {self.dagger_rounds!r}")
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or not 0 <= self.workers <= 64:
            raise ValueError(f"DistillConfig.workers must be an integer in [0, 64] (0: in process), got {self.workers!r}")
        for name in ("beta0", "beta_min", "bc_weight", "mirror_fraction"):
            if not (0.0 <= getattr(self, name) <= 1.0):
                raise ValueError(f"DistillConfig.{name}={getattr(self, name)} is outside [0, 1]")
        if not (0.1 <= self.episode_s <= 60.0):
            raise ValueError(f"DistillConfig.episode_s={self.episode_s} is outside [0.1, 60]")
        if self.teacher_channel not in TEACHER_CHANNELS:
            raise ValueError(f"DistillConfig.teacher_channel={self.teacher_channel!r}: channels are {TEACHER_CHANNELS}")
        if not (0.0 <= self.teacher_noise <= 5.0):
            raise ValueError(f"DistillConfig.teacher_noise={self.teacher_noise} is outside [0, 5]")
        if self.teacher_noise > 0 and self.teacher_channel != "eco_pd":
            raise ValueError("DistillConfig.teacher_noise needs teacher_channel='eco_pd'")
        if not (0.0 <= self.randomization_scale <= 1.0):
            raise ValueError(f"DistillConfig.randomization_scale={self.randomization_scale} is outside [0, 1]")
        object.__setattr__(self, "vx", check_range_pair("DistillConfig.vx", self.vx, -0.3, 0.3))
        object.__setattr__(self, "vy", check_range_pair("DistillConfig.vy", self.vy, -0.15, 0.15))
        object.__setattr__(self, "yaw_rate", check_range_pair("DistillConfig.yaw_rate", self.yaw_rate, -0.6, 0.6))
        object.__setattr__(self, "eval_speeds", tuple(float(v) for v in self.eval_speeds))
        object.__setattr__(self, "actor_hidden", tuple(int(h) for h in self.actor_hidden))

    def bc_config(self):
        from rl_bridge.distill.bc import BCConfig

        return BCConfig(learning_rate=self.learning_rate, batch_size=self.batch_size, actor_hidden=self.actor_hidden,
                        seed=self.seed, loss_weighting=self.loss_weighting)

    def teacher_config(self) -> TeacherConfig:
        return TeacherConfig(swing_apex_m=self.swing_apex_m)

    def randomization(self) -> RandomizationConfig:
        return scaled_randomization(self.randomization_scale)

    def to_json(self) -> dict:
        return json.loads(json.dumps(asdict(self)))


def dagger_beta(cfg: DistillConfig, r: int) -> float:
    """DAgger round r's chance per policy step that the teacher drives: beta0 halved each round, not
    below beta_min (a floor keeps the teacher rescuing the student from states its own hold-channel
    basin still holds; measured without one, round 3 at 0.125 lost 50 of 52 episodes)."""
    return max(cfg.beta_min, cfg.beta0 / 2 ** (r - 1))


# --- collection ----------------------------------------------------------------------------------

def episode_specs(cfg: DistillConfig, stage: int, first: int, count: int, beta: float, student) -> list:
    """Episodes ``first .. first + count - 1`` of a stage (0: teacher data, r: DAgger round r); the
    seed and the command follow (run seed, stage, episode index) only."""
    from rl_bridge.distill.rollout import EpisodeSpec

    specs = []
    for i in range(first, first + count):
        seed = int(np.random.SeedSequence([cfg.seed, stage, i]).generate_state(1)[0])
        rng = np.random.default_rng(seed)
        command = (float(rng.uniform(*cfg.vx)), float(rng.uniform(*cfg.vy)), float(rng.uniform(*cfg.yaw_rate)))
        specs.append(EpisodeSpec(seed=seed, command=command, duration_s=cfg.episode_s, randomize=cfg.randomize,
                                 disturbances=cfg.disturbances, beta=beta, student=student,
                                 teacher_channel=cfg.teacher_channel, teacher_noise=cfg.teacher_noise))
    return specs


def _collect_task(specs, teacher_config, randomization) -> list[dict]:
    from rl_bridge.distill.rollout import run_episode

    out = []
    for spec in specs:
        ep = run_episode(spec, teacher_config, randomization)
        if spec.student is None and ep["meta"]["fell"]:
            keep = max(0, ep["meta"]["steps"] - FALL_TRIM_STEPS)
            ep = {k: (v if k == "meta" else v[:keep]) for k, v in ep.items()}
            ep["meta"] = {**ep["meta"], "steps": keep, "trimmed_steps": FALL_TRIM_STEPS}
        out.append(ep)
    return out


def collect(cfg: DistillConfig, folder: Path, stage: int, target: int, beta: float = 1.0, student=None,
            log=print) -> ShardWriter:
    """Episodes into ``folder`` until it holds ``target`` samples (resuming from its shards)."""
    writer = ShardWriter(folder)
    teacher, rand = cfg.teacher_config(), cfg.randomization()
    per = cfg.episodes_per_task
    t0 = time.perf_counter()
    start_samples = writer.samples
    pool = (ProcessPoolExecutor(cfg.workers, mp_context=_spawn()) if cfg.workers > 1 else None)
    try:
        while writer.samples < target:
            nxt = writer.episodes
            jobs = max(1, cfg.workers)
            tasks = [episode_specs(cfg, stage, nxt + k * per, per, beta, student) for k in range(jobs)]
            if pool is None:
                results = [_collect_task(t, teacher, rand) for t in tasks]
            else:
                results = [f.result() for f in [pool.submit(_collect_task, t, teacher, rand) for t in tasks]]
            for episodes in results:  # in episode order, so that shard k holds the same episodes on a rerun
                writer.write(episodes)
            rate = (writer.samples - start_samples) / max(time.perf_counter() - t0, 1e-9)
            log(f"  {folder.name}: {writer.samples}/{target} samples, {writer.episodes} episodes "
                f"({rate:.0f} samples/s)")
    finally:
        if pool is not None:
            pool.shutdown(wait=True)
    return writer


def _spawn():
    import multiprocessing

    # spawn, not fork: a fork after torch is loaded can deadlock the workers
    return multiprocessing.get_context("spawn")


# --- training ------------------------------------------------------------------------------------

def mixture(cfg: DistillConfig, out: Path, rounds: int, seed: int) -> MixtureSampler:
    """The training mixture after ``rounds`` DAgger rounds (0: the teacher data alone)."""
    sources = {"bc": _pairs(load_dataset(out / "data" / "bc"))}
    weights = {"bc": 1.0 if rounds == 0 else cfg.bc_weight}
    for r in range(1, rounds + 1):
        sources[f"dagger_{r}"] = _pairs(load_dataset(out / "data" / f"dagger_{r}"))
        weights[f"dagger_{r}"] = (1.0 - cfg.bc_weight) / rounds
    return MixtureSampler(sources, weights, cfg.mirror_fraction, seed=seed)


def _pairs(data: dict) -> tuple[np.ndarray, np.ndarray]:
    return data["obs"], data["label"]


def train_stage(cfg: DistillConfig, out: Path, name: str, rounds: int, steps: int, start_from: Path | None,
                log=print) -> Path:
    """Train checkpoint ``name``.pt for ``steps`` steps (resuming it, or starting from ``start_from``)."""
    import torch

    from rl_bridge.distill.bc import BCTrainer

    # one thread: the machine is shared, and the collection processes want the other core
    torch.set_num_threads(1)
    path = out / f"{name}.pt"
    trainer = BCTrainer(cfg.bc_config())
    done = 0
    if path.exists():
        done = int(trainer.load(path).get("stage_steps", 0))
    elif start_from is not None:
        trainer.load(start_from)
    sampler = mixture(cfg, out, rounds, seed=cfg.seed * 1000 + rounds * 100 + done)
    while done < steps:
        n = min(cfg.save_every, steps - done)
        losses = trainer.train(sampler, n)
        done += n
        trainer.save(path, infos={"stage": name, "stage_steps": done, "teacher": cfg.teacher})
        log(f"  {name}: {done}/{steps} steps, loss {losses[-1]:.4f}")
    return path


# --- evaluation ----------------------------------------------------------------------------------

def evaluate(checkpoint: Path, speeds, seconds: float, seed: int = 0) -> list[dict]:
    """The student on the bench, from the ECO default pose: one run per forward speed."""
    from eco_mpc.controllers.policy import PolicyController
    from eco_mpc.runner import run_controller

    rows = []
    for v in speeds:
        ctrl = PolicyController(str(checkpoint), command=(float(v), 0.0, 0.0))
        r = run_controller(ctrl, seconds, seed=seed, record=False, window_start_s=min(1.0, seconds / 2))
        s = r.summary
        rows.append({"speed_cmd": float(v), "fell": bool(s["fell"]), "fall_time_s": s.get("fall_time_s"),
                     "fall_reason": s.get("fall_reason"), "mean_speed_mps": s.get("mean_speed_mps"),
                     "mech_power_w": s.get("mech_power_w"), "seconds": seconds})
    return rows


# --- the run -------------------------------------------------------------------------------------

def run(cfg: DistillConfig, out: str | os.PathLike, log=print) -> dict:
    """Run (or resume) every stage; return progress.json's content."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg_path, prog_path = out / "config.json", out / "progress.json"
    if cfg_path.exists():
        # a setting added after the run was written reads as its default there
        old = {**DistillConfig().to_json(), **json.loads(cfg_path.read_text())}
        changed = sorted(k for k in set(old) | set(cfg.to_json()) if old.get(k) != cfg.to_json().get(k))
        refused = [k for k in changed if k not in EXTENDABLE or (k == "dagger_rounds" and cfg.dagger_rounds < old[k])]
        if refused:
            raise ValueError(f"{out} holds a run with other settings ({', '.join(refused)}); "
                             "use another folder or --overwrite")
    write_json(cfg_path, cfg.to_json())
    progress = json.loads(prog_path.read_text()) if prog_path.exists() else {"done": [], "samples": {}, "wall_s": {}}

    def stage(name, fn):
        if name in progress["done"]:
            log(f"{name}: done")
            return
        log(f"{name}:")
        t = time.perf_counter()
        fn()
        progress["wall_s"][name] = progress["wall_s"].get(name, 0.0) + time.perf_counter() - t
        progress["done"].append(name)
        write_json(prog_path, progress)

    def data(r):
        def fn():
            student = None
            beta = 1.0
            if r > 0:
                from rl_bridge.distill.bc import BCTrainer
                from rl_bridge.distill.rollout import actor_layers

                trainer = BCTrainer(cfg.bc_config())
                trainer.load(out / (f"dagger_{r - 1}.pt" if r > 1 else "bc.pt"))
                student = actor_layers(trainer.net.actor)
                beta = dagger_beta(cfg, r)
            folder = out / "data" / ("bc" if r == 0 else f"dagger_{r}")
            w = collect(cfg, folder, r, cfg.bc_samples if r == 0 else cfg.dagger_samples, beta, student, log)
            progress["samples"][folder.name] = w.samples
            fell = sum(m["fell"] for m in w.meta)
            log(f"  {folder.name}: {w.samples} samples in {w.episodes} episodes, {fell} ended by a fall")
        return fn

    stage("data_bc", data(0))
    stage("bc", lambda: train_stage(cfg, out, "bc", 0, cfg.bc_steps, None, log))
    for r in range(1, cfg.dagger_rounds + 1):
        stage(f"data_dagger_{r}", data(r))
        prev = out / (f"dagger_{r - 1}.pt" if r > 1 else "bc.pt")
        stage(f"dagger_{r}", lambda r=r, prev=prev: train_stage(cfg, out, f"dagger_{r}", r, cfg.dagger_steps, prev, log))
    final = out / (f"dagger_{cfg.dagger_rounds}.pt" if cfg.dagger_rounds else "bc.pt")
    progress["final"] = final.name
    if cfg.eval_s > 0:
        def ev():
            rows = evaluate(final, cfg.eval_speeds, cfg.eval_s, cfg.seed)
            write_json(out / "eval.json", rows)
            for row in rows:
                log(f"  {row['speed_cmd']:.2f} m/s: " + (f"fell at {row['fall_time_s']:.2f} s ({row['fall_reason']})"
                                                          if row["fell"] else
                                                          f"walked {row['seconds']:.0f} s, {row['mean_speed_mps']:.3f} m/s"))
        stage(f"eval_{final.stem}", ev)
    progress["total_samples"] = int(sum(progress["samples"].values()))
    write_json(prog_path, progress)
    return progress
