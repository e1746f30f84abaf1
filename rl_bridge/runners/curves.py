"""Training curves from ``metrics.csv``: ``eco-mpc train-curves RUN_DIR [RUN_DIR ...] --out curves.png``.

Several run directories (a run and its resumptions elsewhere) are joined by iteration; where two hold
the same iteration the later directory's row wins. Panels: reward per step, episode length (policy
steps, and normalized by the time limit), each cost's J_C against its limit, the mean leg power (W),
each Lagrange multiplier, and the KL divergence. Columns a run does not have (an unconstrained PPO has
no multipliers) leave their panel empty with a note.
"""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

import numpy as np


def load_metrics(run_dirs) -> dict[str, np.ndarray]:
    """Columns of the joined ``metrics.csv`` files as float arrays (NaN where a cell is empty)."""
    by_iter: dict[int, dict] = {}
    for d in run_dirs:
        path = Path(d) / "metrics.csv" if Path(d).is_dir() else Path(d)
        if not path.is_file():
            raise FileNotFoundError(f"no metrics.csv at {path}")
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        if not rows or "iteration" not in rows[0]:
            raise ValueError(f"{path}: not a training metrics file (no 'iteration' column)")
        for r in rows:
            by_iter[int(r["iteration"])] = r
    iters = sorted(by_iter)
    names = sorted({k for r in by_iter.values() for k in r})

    def num(v):
        try:
            return float(v)
        except (TypeError, ValueError):
            return math.nan

    return {k: np.array([num(by_iter[i].get(k)) for i in iters]) for k in names}


def _smooth(x: np.ndarray, n: int) -> np.ndarray:
    """Trailing moving mean over n iterations (fewer at the start, and all of a run shorter than n);
    NaN cells (a column a row lacks) stay NaN and do not spread."""
    from eco_mpc.bench.plots import moving_mean

    x = np.asarray(x, dtype=float)
    ok = np.isfinite(x)
    out = np.full_like(x, np.nan)
    if ok.any():
        out[ok] = moving_mean(x[ok], n)
    return out


def plot_curves(metrics: dict[str, np.ndarray], out: Path, title: str = "", smooth: int = 10) -> Path:
    """Write the six-panel PNG; return its path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    it = metrics["iteration"]
    fig, axes = plt.subplots(2, 3, figsize=(15, 7.5), sharex=True)

    def line(ax, key, label=None, **kw):
        if key in metrics and np.isfinite(metrics[key]).any():
            ax.plot(it, _smooth(metrics[key], smooth), label=label or key, **kw)
            return True
        return False

    def note(ax, text):
        ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="gray")

    ax = axes[0, 0]
    line(ax, "mean_reward", "reward per step")
    ax.set_title("reward")
    ax = axes[0, 1]
    line(ax, "episode_length", "episode length (steps)")
    ax.set_title("episode length")
    if "normalized_episode_length" in metrics:
        twin = ax.twinx()
        twin.plot(it, _smooth(metrics["normalized_episode_length"], smooth), color="tab:orange", alpha=0.6)
        twin.set_ylim(0, 1.05)
        twin.set_ylabel("normalized", color="tab:orange")
    for ax, cost, unit in ((axes[0, 2], "energy", " (J per step)"), (axes[1, 0], "mirror", "")):
        if line(ax, f"J/{cost}", f"J_{cost}{unit}"):
            line(ax, f"limit/{cost}", "limit", color="k", linestyle="--")
        else:
            note(ax, f"no {cost} constraint")
        ax.set_title(f"{cost} cost against its limit")
    ax = axes[1, 1]
    got = [line(ax, k, k.split("/", 1)[1]) for k in sorted(metrics) if k.startswith("lambda/")]
    if not any(got):
        note(ax, "no multipliers")
    ax.set_title("Lagrange multipliers")
    ax = axes[1, 2]
    line(ax, "mean_power_w", "mean leg power (W)")
    ax.set_title("mean |tau qdot| power")
    for a in axes.flat:
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=8, loc="best")
    for a in axes[1]:
        a.set_xlabel("iteration")
    window = min(smooth, len(it))
    fig.suptitle(title or (f"training curves ({len(it)} iterations, {window}-iteration trailing moving mean)"
                           if window > 1 else f"training curves ({len(it)} iterations, not smoothed)"))
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.tmp.png")
    fig.savefig(tmp, dpi=100)
    plt.close(fig)
    os.replace(tmp, out)
    return out


def add_curves_command(subparsers) -> None:
    p = subparsers.add_parser("train-curves", help="plot a training run's curves from its metrics.csv")
    p.add_argument("runs", nargs="+", help="run directories (or metrics.csv files), joined by iteration")
    p.add_argument("--out", required=True, help="PNG path")
    p.add_argument("--smooth", type=int, default=10, help="trailing moving-mean window, iterations")
    p.add_argument("--title", default="")
    p.set_defaults(func=_cmd_curves)


def _cmd_curves(args) -> int:
    from eco_mpc.outputs import check_file_out

    if args.smooth < 1:
        raise ValueError(f"--smooth must be >= 1, got {args.smooth}")
    check_file_out(args.out, (".png",), "--out")
    metrics = load_metrics(args.runs)
    path = plot_curves(metrics, Path(args.out), args.title, args.smooth)
    last = {k: metrics[k][-1] for k in ("iteration", "mean_reward", "episode_length", "mean_power_w")
            if k in metrics}
    print(f"wrote {path}: " + ", ".join(f"{k} {v:.4g}" for k, v in last.items()))
    return 0
