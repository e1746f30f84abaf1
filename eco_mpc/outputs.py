"""Output paths checked before any work starts, so that a finished run is never lost to a bad ``--out``
and an earlier run is never overwritten without ``--overwrite``. Every check raises ConfigError (exit 2)
naming the option and the path. The files themselves are documented in docs/outputs.md."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from eco_mpc.config import ConfigError

#: what `stand` and `walk` write into their run directory
RUN_FILES = ("summary.json", "trajectory.npz", "footsteps.json")
#: what `train` writes into its run directory (model_NNNN.pt too)
TRAIN_FILES = ("metrics.csv", "latest.pt", "config.json", "summary.json")


def _check_writable_parent(path: Path, flag: str) -> None:
    """The nearest existing ancestor of ``path`` must be a writable directory."""
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        raise ConfigError(f"{flag} {path}: {parent} is a file, so the folder cannot be created")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(f"{flag} {path}: {parent} is not writable")


def check_run_dir(path, overwrite: bool = False, files=RUN_FILES, flag: str = "--out") -> Path | None:
    """A run directory to be written: not a file, not an earlier run unless ``overwrite``, creatable."""
    if path is None:
        return None
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"{flag} {out} is a file; it names a run directory (the files written into it: "
                          f"{', '.join(files)})")
    if out.is_dir():
        present = existing_run_files(out, files)
        if present and not overwrite:
            raise ConfigError(f"{flag} {out} already holds a run ({', '.join(present[:3])}); pass --overwrite "
                              f"to replace it, or choose another folder")
    else:
        _check_writable_parent(out, flag)
    if out.is_dir() and not os.access(out, os.W_OK | os.X_OK):
        raise ConfigError(f"{flag} {out} is not writable")
    return out


def existing_run_files(out: Path, files) -> list[str]:
    found = [f for f in files if (out / f).exists()]
    if "latest.pt" in files:
        found += sorted(p.name for p in out.glob("model_*.pt"))
    return found


def clear_run_files(out: Path, files) -> None:
    """Remove an earlier run's files (only those named, plus model_*.pt and tensorboard/ of a training)."""
    for name in existing_run_files(out, files):
        (out / name).unlink()
    if "latest.pt" in files:
        for extra in out.glob("config_resume_*.json"):
            extra.unlink()
        if (out / "tensorboard").is_dir():
            shutil.rmtree(out / "tensorboard")


def check_file_out(path, suffixes: tuple[str, ...], flag: str = "--out", overwrite: bool = True) -> Path:
    """A single output file (a PNG, an exported policy): not a directory, one of ``suffixes`` where the
    name has a suffix, in a creatable folder; an existing file only with ``overwrite``."""
    out = Path(path)
    if out.is_dir() or str(path).endswith(os.sep):
        raise ConfigError(f"{flag} {path} is a directory; give a file name, e.g. {out / ('out' + suffixes[0])}")
    if out.suffix and out.suffix.lower() not in suffixes:
        raise ConfigError(f"{flag} {path}: expected a {' or '.join(suffixes)} file, got {out.suffix!r}")
    if out.exists() and not overwrite:
        raise ConfigError(f"{flag} {path} already exists; pass --overwrite to replace it")
    _check_writable_parent(out, flag)
    return out
