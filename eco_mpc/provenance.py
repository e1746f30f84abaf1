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
