"""Labelled samples on disk, and the DAgger training mixture.

A data set is a folder of shards, ``shard_00000.npz`` ..., each a batch of whole episodes written
atomically (a temporary file renamed into place), so an interrupted collection loses at most the
shard being written and resumes from the shards present. Arrays per sample: ``obs`` (600, float32),
``label`` (10, the teacher's ECO action), ``executed`` (10, the action that drove the plant),
``teacher_acted``, ``residual_nm`` (the label's torque fit), ``t``, ``command`` (3), ``episode``
(an index unique within the data set); ``meta.json`` beside the shards lists the episodes.

:class:`MixtureSampler` draws training batches from several data sets (behaviour cloning's teacher
data, then each DAgger round's) in fixed proportions, and mirrors a fixed fraction of every batch
with the ECO mirror maps (observation and action, :mod:`rl_bridge.mirror`), so that the student
sees both sides of every gait without being symmetric by construction.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from rl_bridge.mirror import ACTION_MIRROR, ECO_OBS_MIRROR

FIELDS = ("obs", "label", "executed", "teacher_acted", "residual_nm", "t", "command", "episode")


class ShardWriter:
    """Appends episodes to a data set folder; ``samples`` counts what is already on disk."""

    def __init__(self, folder: str | os.PathLike):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.meta = read_meta(self.folder)
        self.shards = sorted(self.folder.glob("shard_*.npz"))
        # episodes of a shard that did not reach the disk are forgotten
        on_disk = {s.stem for s in self.shards}
        self.meta = [m for m in self.meta if m.get("shard") in on_disk]
        self.samples = sum(m["steps"] for m in self.meta)

    @property
    def episodes(self) -> int:
        return len(self.meta)

    def write(self, episodes: list[dict]) -> Path | None:
        """Write ``episodes`` (each :func:`rl_bridge.distill.rollout.run_episode`'s output) as one shard."""
        episodes = [e for e in episodes if e["meta"]["steps"] > 0]
        if not episodes:
            return None
        name = f"shard_{len(self.shards):05d}"
        first = self.episodes
        arrays = {k: np.concatenate([e[k] for e in episodes]) for k in FIELDS if k != "episode"}
        arrays["episode"] = np.concatenate([np.full(e["meta"]["steps"], first + i, dtype=np.int32)
                                            for i, e in enumerate(episodes)])
        path = self.folder / f"{name}.npz"
        tmp = self.folder / f".{name}.tmp.npz"
        np.savez(tmp, **arrays)
        os.replace(tmp, path)
        self.shards.append(path)
        for i, e in enumerate(episodes):
            self.meta.append({**e["meta"], "shard": name, "episode": first + i})
        self.samples += int(arrays["obs"].shape[0])
        write_json(self.folder / "meta.json", self.meta)
        return path


def read_meta(folder: str | os.PathLike) -> list[dict]:
    p = Path(folder) / "meta.json"
    return json.loads(p.read_text()) if p.exists() else []


def load_dataset(folder: str | os.PathLike) -> dict[str, np.ndarray]:
    """Every shard of a data set concatenated (empty arrays if there are none)."""
    shards = sorted(Path(folder).glob("shard_*.npz"))
    if not shards:
        return {"obs": np.zeros((0, 600), np.float32), "label": np.zeros((0, 10), np.float32)}
    parts = [dict(np.load(s)) for s in shards]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def write_json(path: Path, value) -> None:
    """Write ``value`` as JSON atomically (a temporary file renamed into place)."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(value, indent=1) + "\n")
    os.replace(tmp, path)


def split_counts(total: int, weights) -> np.ndarray:
    """``total`` split in proportion to ``weights`` (largest remainders; the counts sum to total)."""
    w = np.asarray(weights, dtype=float)
    if w.ndim != 1 or w.size == 0 or np.any(w < 0) or w.sum() <= 0:
        raise ValueError(f"weights must be non-negative with a positive sum, got {weights}")
    exact = total * w / w.sum()
    counts = np.floor(exact).astype(int)
    rest = total - counts.sum()
    counts[np.argsort(-(exact - counts), kind="stable")[:rest]] += 1
    return counts


class MixtureSampler:
    """Batches from named sources in fixed proportions, a fixed fraction of each mirrored.

    ``sources``: name -> (obs (n, 600), label (n, 10)); ``weights``: name -> share of a batch (a
    source with no samples is skipped and the others' shares renormalised); ``mirror_fraction``: the
    share of each source's part of a batch that is replaced by its mirror image (obs through
    ``ECO_OBS_MIRROR``, label through ``ACTION_MIRROR``).
    """

    def __init__(self, sources: dict, weights: dict, mirror_fraction: float = 0.5, seed: int = 0):
        if not (0.0 <= mirror_fraction <= 1.0):
            raise ValueError(f"mirror_fraction={mirror_fraction} is outside [0, 1]")
        unknown = sorted(set(weights) - set(sources))
        if unknown:
            raise ValueError(f"weights name unknown sources {unknown}")
        self.names = [n for n in sources if len(sources[n][0]) and weights.get(n, 0.0) > 0]
        if not self.names:
            raise ValueError("no source has both samples and a positive weight")
        self.sources = {n: (np.asarray(sources[n][0], dtype=np.float32), np.asarray(sources[n][1], dtype=np.float32))
                        for n in self.names}
        self.weights = np.array([weights[n] for n in self.names], dtype=float)
        self.mirror_fraction = float(mirror_fraction)
        self.rng = np.random.default_rng(seed)

    def sample(self, batch_size: int) -> tuple[np.ndarray, np.ndarray, dict]:
        """(obs (B, 600), label (B, 10), info) with info: ``source`` (B,) names' indices into
        ``self.names``, ``mirrored`` (B,) bool, ``index`` (B,) the sample's row in its source."""
        counts = split_counts(batch_size, self.weights)
        obs, act, src, mir, idx = [], [], [], [], []
        for s, (name, c) in enumerate(zip(self.names, counts)):
            if c == 0:
                continue
            o, a = self.sources[name]
            i = self.rng.integers(0, len(o), c)
            bo, ba = o[i], a[i]
            m = np.zeros(c, dtype=bool)
            m[:int(round(self.mirror_fraction * c))] = True
            bo[m], ba[m] = ECO_OBS_MIRROR(bo[m]), ACTION_MIRROR(ba[m])
            obs.append(bo)
            act.append(ba)
            src.append(np.full(c, s))
            mir.append(m)
            idx.append(i)
        return (np.concatenate(obs), np.concatenate(act),
                {"source": np.concatenate(src), "mirrored": np.concatenate(mir), "index": np.concatenate(idx)})
