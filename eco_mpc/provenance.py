"""What a result needs to be reproduced: package versions and the run's configuration."""

from __future__ import annotations

import dataclasses
import json
import platform
from importlib import metadata


def package_versions() -> dict:
    """Versions of Python, the platform and every package a result can depend on (absent ones left out)."""
    out = {"python": platform.python_version(), "platform": platform.platform()}
    for dist, key in (("mujoco", "mujoco"), ("pin", "pinocchio"), ("numpy", "numpy"), ("scipy", "scipy"),
                      ("proxsuite", "proxsuite"), ("osqp", "osqp"), ("daqp", "daqp"), ("eco-mpc", "eco_mpc"),
                      ("torch", "torch"), ("onnxruntime", "onnxruntime"), ("dask", "dask"), ("tqdm", "tqdm"),
                      ("mujoco-warp", "mujoco_warp"), ("warp-lang", "warp")):
        try:
            out[key] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            continue
    return out


def to_jsonable(obj):
    """Dataclasses, numpy arrays and scalars to plain JSON types."""
    import numpy as np

    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {k: to_jsonable(v) for k, v in dataclasses.asdict(obj).items()}
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def dumps(obj) -> str:
    return json.dumps(to_jsonable(obj), sort_keys=False, allow_nan=False)


def git_commit(path=None) -> str | None:
    """The commit of the source tree this package runs from ("<sha>+dirty" with local changes), or
    None outside a git checkout."""
    import subprocess
    from pathlib import Path

    root = Path(path) if path is not None else Path(__file__).resolve().parent.parent
    try:
        sha = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True,
                             timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10, check=True).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return sha + ("+dirty" if dirty else "")
