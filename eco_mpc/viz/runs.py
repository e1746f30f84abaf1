"""Reading run directories for replay: one run (summary.json + trajectory.npz) or a sweep of them.

A sweep directory holds one sub-folder per case, each a run directory; cases play in sorted folder order.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

REQUIRED_KEYS = ("t", "base_pos", "base_quat", "q")
OPTIONAL_KEYS = ("contact", "contact_force", "push_force")


class RunDirError(ValueError):
    """A directory is not a run or a sweep of runs, or its files are unusable."""


@dataclass
class RunData:
    """A recorded run: its directory, summary dict and trajectory arrays (runner.RunResult.save layout)."""

    path: Path
    summary: dict
    trajectory: dict = field(repr=False)

    @property
    def t(self) -> np.ndarray:
        return self.trajectory["t"]

    @property
    def label(self) -> str:
        return case_label(self.summary, self.path.name)


def is_run_dir(path: Path) -> bool:
    return (path / "trajectory.npz").is_file()


def load_run(path) -> RunData:
    """Load one run directory; the error names the missing file or key."""
    p = Path(path)
    if not p.exists():
        raise RunDirError(f"run directory not found: {p}")
    if not p.is_dir():
        raise RunDirError(f"not a directory: {p}")
    npz = p / "trajectory.npz"
    if not npz.is_file():
        raise RunDirError(f"{p} has no trajectory.npz (expected a run directory or a sweep of them)")
    try:
        with np.load(npz) as f:
            traj = {k: f[k] for k in f.files}
    except (OSError, ValueError) as exc:
        raise RunDirError(f"cannot read {npz}: {exc}") from exc
    missing = [k for k in REQUIRED_KEYS if k not in traj]
    if missing:
        raise RunDirError(f"{npz} lacks the arrays {missing}")
    n = len(traj["t"])
    if n == 0:
        raise RunDirError(f"{npz} holds no samples")
    for k in REQUIRED_KEYS + OPTIONAL_KEYS:
        if k in traj and len(traj[k]) != n:
            raise RunDirError(f"{npz}: '{k}' has {len(traj[k])} samples, 't' has {n}")
    summary = {}
    sj = p / "summary.json"
    if sj.is_file():
        try:
            summary = json.loads(sj.read_text())
        except json.JSONDecodeError as exc:
            raise RunDirError(f"malformed {sj}: {exc}") from exc
    return RunData(p, summary, traj)


def run_dirs(path) -> list[Path]:
    """[path] for a run directory, its case sub-folders (sorted) for a sweep; errors otherwise."""
    p = Path(path)
    if not p.exists():
        raise RunDirError(f"run directory not found: {p}")
    if not p.is_dir():
        raise RunDirError(f"not a directory: {p}")
    if is_run_dir(p):
        return [p]
    cases = sorted(c for c in p.iterdir() if c.is_dir() and is_run_dir(c))
    if not cases:
        raise RunDirError(f"{p} holds neither trajectory.npz nor case folders with one")
    return cases


def case_label(summary: dict, name: str = "") -> str:
    """A one-line label of a case from its summary: name, push (force, direction, duration, timing), fell.

    Sweep fields ``force``/``direction``/``duration``/``timing`` are used when present; otherwise the
    recorded ``pushes`` list (start_s, duration_s, force) is summarised.
    """
    parts = [name] if name else []
    named = [(k, summary[k]) for k in ("force", "direction", "duration", "timing") if summary.get(k) is not None]
    if named:
        parts += [f"{k} {_fmt(v)}" for k, v in named]
    else:
        for push in summary.get("pushes") or []:
            f = np.asarray(push.get("force", (0, 0, 0)), dtype=float)
            angle = np.degrees(np.arctan2(f[1], f[0]))
            parts.append(f"push {np.linalg.norm(f):.0f} N at {angle:.0f} deg, "
                         f"{1000 * float(push.get('duration_s', 0)):.0f} ms from {float(push.get('start_s', 0)):.2f} s")
    if "fell" in summary:
        parts.append("FELL" + (f" ({summary['fall_reason']})" if summary.get("fall_reason") else "")
                     if summary["fell"] else "stood")
    return " | ".join(parts)


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)
