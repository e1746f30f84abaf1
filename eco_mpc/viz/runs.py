"""Reading run directories for replay: one run (summary.json + trajectory.npz) or a sweep of them.

A sweep directory holds run directories as sub-folders, or as sub-folders of its sub-folders (a push
sweep keeps them in ``replays/``); cases play in sorted path order. A case may carry a ``replay.json``
naming it (force_n, direction_deg, duration_s, timing), which its label then shows.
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
    meta: dict = field(default_factory=dict)

    @property
    def t(self) -> np.ndarray:
        return self.trajectory["t"]

    @property
    def label(self) -> str:
        return case_label(self.summary, self.path.name, self.meta)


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
    meta = {}
    rj = p / "replay.json"
    if rj.is_file():
        try:
            meta = json.loads(rj.read_text())
        except json.JSONDecodeError as exc:
            raise RunDirError(f"malformed {rj}: {exc}") from exc
    return RunData(p, summary, traj, meta if isinstance(meta, dict) else {})


def run_dirs(path) -> list[Path]:
    """[path] for a run directory, its case sub-folders (sorted) for a sweep; errors otherwise."""
    p = Path(path)
    if not p.exists():
        raise RunDirError(f"run directory not found: {p}")
    if not p.is_dir():
        raise RunDirError(f"not a directory: {p}")
    if is_run_dir(p):
        return [p]
    cases = sorted(c for c in list(p.glob("*/")) + list(p.glob("*/*/"))
                   if c.is_dir() and not c.name.endswith(".tmp") and is_run_dir(c))
    if not cases:
        raise RunDirError(f"{p} holds neither trajectory.npz nor case folders with one")
    return cases


_META_FIELDS = (("force_n", "force", "N", 1.0), ("direction_deg", "direction", "deg", 1.0),
                ("duration_s", "pulse", "ms", 1000.0), ("timing", "timing", "", 1.0))


def case_label(summary: dict, name: str = "", meta: dict | None = None) -> str:
    """A one-line label of a case: name, push (force, direction, duration, timing), fell or stood.

    The push comes from ``meta`` (a sweep's replay.json: force_n, direction_deg, duration_s, timing) when
    given, else from sweep fields ``force``/``direction``/``duration``/``timing`` in the summary, else from
    the summary's recorded ``pushes`` list (start_s, duration_s, force).
    """
    parts = [name] if name else []
    meta = meta or {}
    named = [(k, summary[k]) for k in ("force", "direction", "duration", "timing") if summary.get(k) is not None]
    from_meta = [(label, meta[k], unit, scale) for k, label, unit, scale in _META_FIELDS if meta.get(k) is not None]
    if from_meta:
        for label, v, unit, scale in from_meta:
            v = v * scale if isinstance(v, (int, float)) and not isinstance(v, bool) else v
            parts.append(f"{label} {_fmt(v)}" + (f" {unit}" if unit else ""))
    elif named:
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
    return f"{v:.4g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)
