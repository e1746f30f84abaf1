"""Policy runtimes behind one interface, and ``load_policy(path)`` that picks the right one.

Three file formats run here:

* ``checkpoint`` -- an rsl_rl / ECO training checkpoint: a ``torch.save`` dict whose
  ``model_state_dict`` holds ``actor.{0,2,4,...}.{weight,bias}`` (Linear layers with ELU between
  them), ``critic.*``, optionally ``cost_critic.*``, and ``std``. Layer sizes come from the weights.
  An empirical observation normaliser saved by rsl_rl (``obs_norm_state_dict`` or
  ``actor_obs_normalizer.*`` keys: ``_mean``, ``_std``; y = (x - mean) / (std + 0.01)) is applied.
  The action is the actor's mean (deterministic).
* ``torchscript`` -- a scripted/traced module (legged_gym, humanoid-gym exports).
* ``onnx`` -- an ONNX graph run by onnxruntime (MuJoCo Playground, Isaac Lab exports, which bake
  their normaliser into the graph).

Every runtime is a :class:`Policy`: ``obs_dim``, ``action_dim``, ``format``, ``layer_sizes``
(actor widths [in, hidden..., out] where known) and ``policy(obs) -> actions`` on a (obs_dim,) or
(B, obs_dim) array. torch and onnxruntime belong to the ``[rl]`` extra and are imported only when a
file needs them.

Runtimes: a checkpoint runs on torch or, exported in memory to the same ONNX graph that
:func:`rl_bridge.exporters.export_onnx` writes, on onnxruntime. ``runtime='auto'`` (the default)
checks on load that both give the same actions within :data:`RUNTIME_ATOL` and keeps the faster one
for single observations (the bench's case); the choice is remembered per file for the process and
recorded in ``metadata['runtime']``. TorchScript runs on torch, ONNX on onnxruntime. Torch inference
runs on :data:`INFERENCE_THREADS` thread: a policy-sized MLP is slower with a thread pool, and the
pool would compete with the physics (and with other bench workers) for the cores.
"""

from __future__ import annotations

import time
import warnings
import zipfile
from pathlib import Path

import numpy as np

from rl_bridge.observations import ObservationSpec, get_spec

RL_EXTRA_HINT = "pip install 'eco-mpc[rl]'"
FORMATS = ("checkpoint", "torchscript", "onnx")
#: each format as a phrase for messages
FORMAT_NAMES = {"checkpoint": "a torch checkpoint", "torchscript": "a TorchScript file", "onnx": "an ONNX file"}
NORMALIZER_EPS = 1e-2  # rsl_rl's EmpiricalNormalization default
RUNTIMES = ("auto", "torch", "onnxruntime")
RUNTIME_ATOL = 1e-5  # largest action difference allowed between two runtimes of one policy
INFERENCE_THREADS = 1
#: runtime chosen by 'auto' per (file, size, mtime), so that every load in a process agrees
_AUTO_CHOICE: dict[tuple, str] = {}


def _import_torch():
    try:
        import torch
    except ImportError as exc:
        raise ImportError(f"running a PyTorch policy needs torch: {RL_EXTRA_HINT}") from exc
    return torch


def inference_threads(torch) -> None:
    """One torch thread for inference in this process (see the module docstring)."""
    if torch.get_num_threads() != INFERENCE_THREADS:
        torch.set_num_threads(INFERENCE_THREADS)


def _check_runtime(runtime: str, allowed: tuple, what: str) -> None:
    if runtime not in RUNTIMES:
        raise ValueError(f"unknown policy runtime {runtime!r}; choose from {RUNTIMES}")
    if runtime != "auto" and runtime not in allowed:
        raise ValueError(f"{what} runs on {' or '.join(allowed)} only, not on {runtime}")


def _import_onnxruntime():
    try:
        import onnxruntime
    except ImportError as exc:
        raise ImportError(f"running an ONNX policy needs onnxruntime: {RL_EXTRA_HINT}") from exc
    return onnxruntime


class Policy:
    """A deterministic policy: ``actions = policy(obs)``.

    Attributes: ``obs_dim``, ``action_dim`` (ints), ``format`` (one of FORMATS), ``layer_sizes``
    (list of actor widths or None), ``path`` (the file it came from, or None), ``metadata`` (dict).
    """

    format = "abstract"

    def __init__(self, obs_dim: int, action_dim: int, layer_sizes: list[int] | None = None,
                 path: Path | None = None, metadata: dict | None = None):
        self.obs_dim = int(obs_dim)
        self.action_dim = int(action_dim)
        self.layer_sizes = layer_sizes
        self.path = path
        self.metadata = metadata or {}

    def __call__(self, obs) -> np.ndarray:
        x = np.asarray(obs, dtype=np.float32)
        if x.ndim not in (1, 2) or x.shape[-1] != self.obs_dim:
            raise ValueError(f"observation has shape {x.shape} (size {x.shape[-1] if x.ndim else 1}); "
                             f"this policy expects {self.obs_dim} values, as (obs_dim,) or (B, obs_dim)")
        batch = x.reshape(-1, self.obs_dim)
        out = np.asarray(self._run(batch), dtype=np.float64).reshape(batch.shape[0], -1)
        if out.shape[1] != self.action_dim:
            raise RuntimeError(f"{self.format} policy returned {out.shape[1]} actions, expected {self.action_dim}")
        return out[0] if x.ndim == 1 else out

    def _run(self, batch: np.ndarray) -> np.ndarray:  # (B, obs_dim) float32 -> (B, action_dim)
        raise NotImplementedError

    def describe(self) -> dict:
        return {"format": self.format, "path": None if self.path is None else str(self.path),
                "obs_dim": self.obs_dim, "action_dim": self.action_dim, "layer_sizes": self.layer_sizes,
                **self.metadata}

    def __repr__(self) -> str:
        return f"{type(self).__name__}(obs_dim={self.obs_dim}, action_dim={self.action_dim}, format={self.format!r})"


# --- checkpoints ---------------------------------------------------------------------------------

def _mlp_layer_indices(state_dict: dict, prefix: str) -> list[int]:
    return sorted(int(k.split(".")[1]) for k in state_dict
                  if k.startswith(prefix + ".") and k.endswith(".weight") and k.split(".")[1].isdigit())


def check_checkpoint(ckpt, path: Path | str = "checkpoint") -> dict:
    """Validate the rsl_rl layout; return ``model_state_dict``. Raise KeyError naming missing keys."""
    if not isinstance(ckpt, dict):
        raise ValueError(f"{path}: a checkpoint must be a dict holding 'model_state_dict', got {type(ckpt).__name__}")
    if "model_state_dict" not in ckpt:
        raise KeyError(f"{path}: checkpoint is missing the key 'model_state_dict' "
                       f"(top-level keys: {sorted(map(str, ckpt))})")
    sd = ckpt["model_state_dict"]
    idx = _mlp_layer_indices(sd, "actor")
    if not idx:
        raise KeyError(f"{path}: 'model_state_dict' has no actor weights; missing keys: 'actor.0.weight', "
                       f"'actor.0.bias' (found: {sorted(sd)[:12]})")
    expected = [f"actor.{i}.{p}" for i in range(0, idx[-1] + 1, 2) for p in ("weight", "bias")]
    missing = [k for k in expected if k not in sd]
    if missing:
        raise KeyError(f"{path}: 'model_state_dict' is missing keys {missing}")
    return sd


def _normalizer_stats(ckpt: dict) -> tuple[np.ndarray, np.ndarray] | None:
    """(mean, std) of an rsl_rl empirical observation normaliser saved with the checkpoint, if any."""
    sources = []
    if isinstance(ckpt.get("obs_norm_state_dict"), dict):
        sources.append((ckpt["obs_norm_state_dict"], ""))
    sources.append((ckpt["model_state_dict"], "actor_obs_normalizer."))
    for sd, prefix in sources:
        if f"{prefix}_mean" in sd and f"{prefix}_std" in sd:
            mean = np.asarray(sd[f"{prefix}_mean"].detach().cpu().numpy(), dtype=np.float64).reshape(-1)
            std = np.asarray(sd[f"{prefix}_std"].detach().cpu().numpy(), dtype=np.float64).reshape(-1)
            return mean, std
    return None


def actor_module(ckpt: dict, path: Path | str = "checkpoint"):
    """The deployable part of a checkpoint as a torch module: optional normaliser, then the actor.

    Returns (module, actor layer sizes, activation name, whether a normaliser is included).
    """
    torch = _import_torch()
    from rl_bridge.networks import linear_sizes, mlp

    sd = check_checkpoint(ckpt, path)
    sizes = linear_sizes(sd, "actor")
    activation = "elu"
    arch = ckpt.get("architecture")
    if isinstance(arch, dict) and isinstance(arch.get("activation"), str):
        activation = arch["activation"]
    actor = mlp(sizes[0], sizes[1:-1], sizes[-1], activation)
    actor.load_state_dict({k[len("actor."):]: v for k, v in sd.items() if k.startswith("actor.")})
    norm = _normalizer_stats(ckpt)
    if norm is not None:
        mean, std = norm
        if mean.size != sizes[0] or std.size != sizes[0]:
            raise ValueError(f"{path}: observation normaliser has {mean.size} values, the actor takes {sizes[0]}")
        module = torch.nn.Sequential(_Normalizer(torch, mean, std), actor)
    else:
        module = actor
    module.eval()
    for p in module.parameters():
        p.requires_grad_(False)
    return module, sizes, activation, norm is not None


def _Normalizer(torch, mean: np.ndarray, std: np.ndarray):
    class Normalizer(torch.nn.Module):
        """y = (x - mean) / (std + eps), rsl_rl's empirical normalisation at inference."""

        def __init__(self):
            super().__init__()
            self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32))
            self.register_buffer("denom", torch.as_tensor(std + NORMALIZER_EPS, dtype=torch.float32))

        def forward(self, x):
            return (x - self.mean) / self.denom
    return Normalizer()


def load_checkpoint(path: Path | str):
    """``torch.load`` a training checkpoint on the CPU, tensors and plain containers only."""
    torch = _import_torch()
    try:
        return torch.load(str(path), map_location="cpu", weights_only=True)
    except Exception as exc:  # the safe unpickler refuses arbitrary objects
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if zipfile.is_zipfile(path) or _looks_like_zip(path):
            raise ValueError(f"{path}: a damaged or truncated PyTorch checkpoint (torch.load: {first})") from exc
        raise ValueError(f"{path}: could not read it as a PyTorch checkpoint of tensors ({first})") from exc


class CheckpointPolicy(Policy):
    """Actor mean of an rsl_rl / ECO checkpoint, evaluated on the CPU by torch or onnxruntime.

    ``runtime``: 'torch', 'onnxruntime' (the actor exported in memory to ONNX) or 'auto' (both are
    checked to agree within RUNTIME_ATOL and the faster for one observation is kept).
    """

    format = "checkpoint"

    def __init__(self, path: Path | str, ckpt: dict | None = None, runtime: str = "auto"):
        _check_runtime(runtime, ("torch", "onnxruntime"), "a checkpoint")
        torch = _import_torch()
        inference_threads(torch)
        path = Path(path)
        ckpt = load_checkpoint(path) if ckpt is None else ckpt
        self.module, sizes, activation, normalized = actor_module(ckpt, path)
        sd = ckpt["model_state_dict"]
        meta = {"activation": activation, "obs_normalizer": normalized,
                "iteration": ckpt.get("iter") if isinstance(ckpt.get("iter"), int) else None}
        from rl_bridge.networks import linear_sizes
        for head in ("critic", "cost_critic"):
            if _mlp_layer_indices(sd, head):
                meta[f"{head}_sizes"] = linear_sizes(sd, head)
        if "std" in sd:
            std = sd["std"].detach().cpu().numpy().reshape(-1)
            if std.size != sizes[-1]:
                raise ValueError(f"{path}: 'std' has {std.size} values but the actor outputs {sizes[-1]}")
            meta["std"] = std.astype(float).tolist()
        super().__init__(sizes[0], sizes[-1], sizes, path, meta)
        self._torch = torch
        self._session = None
        self.runtime = "torch"
        if runtime != "torch":
            self._choose_runtime(runtime, sizes)
        self.metadata["runtime"] = self.runtime

    def _run_torch(self, batch):
        with self._torch.inference_mode():
            return self.module(self._torch.from_numpy(np.ascontiguousarray(batch))).numpy()

    def _run(self, batch):
        if self._session is not None:
            return self._session.run(None, {"obs": np.ascontiguousarray(batch, dtype=np.float32)})[0]
        return self._run_torch(batch)

    def _choose_runtime(self, runtime: str, sizes: list[int]) -> None:
        key = _file_key(self.path) if self.path is not None else None
        try:
            from rl_bridge.exporters import onnx_model

            session = _ort_session(onnx_model(self.module, sizes).SerializeToString(), "in-memory export")
        except ImportError:
            if runtime == "onnxruntime":
                raise
            return
        probe = np.random.default_rng(0).uniform(-5.0, 5.0, (16, sizes[0])).astype(np.float32)
        run_ort = lambda b: session.run(None, {"obs": b})[0]  # noqa: E731
        diff = float(np.max(np.abs(run_ort(probe) - self._run_torch(probe))))
        self.metadata["runtime_max_diff"] = diff
        if runtime == "onnxruntime":
            self._session, self.runtime = session, "onnxruntime"
            return
        if diff > RUNTIME_ATOL:
            return  # keep the reference runtime
        choice = _AUTO_CHOICE.get(key) if key is not None else None
        if choice is None:
            one = probe[:1]
            t_torch = _seconds_per_call(self._run_torch, one)
            t_ort = _seconds_per_call(run_ort, one)
            choice = "onnxruntime" if t_ort < t_torch else "torch"
            self.metadata["runtime_us_per_call"] = {"torch": round(1e6 * t_torch, 1),
                                                    "onnxruntime": round(1e6 * t_ort, 1)}
            if key is not None:
                _AUTO_CHOICE[key] = choice
        if choice == "onnxruntime":
            self._session, self.runtime = session, "onnxruntime"


def _file_key(path: Path) -> tuple:
    st = path.stat()
    return (str(path.resolve()), st.st_size, st.st_mtime_ns)


def _seconds_per_call(fn, x, calls: int = 50, repeats: int = 3) -> float:
    """Best of ``repeats`` mean wall times of ``calls`` calls of fn(x), after a warm-up."""
    for _ in range(5):
        fn(x)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn(x)
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


# --- TorchScript ---------------------------------------------------------------------------------

class TorchScriptPolicy(Policy):
    """A TorchScript module mapping (B, obs_dim) float32 to (B, action_dim)."""

    format = "torchscript"

    def __init__(self, path: Path | str, obs_dim: int | None = None, runtime: str = "auto"):
        _check_runtime(runtime, ("torch",), "a TorchScript file")
        torch = _import_torch()
        inference_threads(torch)
        path = Path(path)
        with warnings.catch_warnings():
            # deprecated in torch, still the format legged_gym / humanoid-gym policies ship in
            warnings.simplefilter("ignore", DeprecationWarning)
            self.module = torch.jit.load(str(path), map_location="cpu").eval()
        self._torch = torch
        weights = [v for v in self.module.state_dict().values() if v.ndim == 2]
        sizes = None
        if weights:
            sizes = [int(weights[0].shape[1])] + [int(w.shape[0]) for w in weights]
        if obs_dim is None:
            if sizes is None:
                raise ValueError(f"{path}: cannot tell the input size of this TorchScript module; pass obs_dim")
            obs_dim = sizes[0]
        probe = self._forward(np.zeros((1, obs_dim), dtype=np.float32))
        super().__init__(obs_dim, probe.shape[-1], sizes, path, {"runtime": "torch"})
        self.runtime = "torch"

    def _forward(self, batch):
        with self._torch.inference_mode():
            out = self.module(self._torch.from_numpy(np.ascontiguousarray(batch)))
        if isinstance(out, (tuple, list)):
            out = out[0]
        return out.numpy().reshape(batch.shape[0], -1)

    def _run(self, batch):
        return self._forward(batch)


# --- ONNX ----------------------------------------------------------------------------------------

def _onnx_layer_sizes(path: Path) -> list[int] | None:
    """Widths of the Gemm/MatMul chain from the graph's 2-D initialisers (needs the onnx package)."""
    try:
        import onnx
        from onnx import numpy_helper
    except ImportError:
        return None
    model = onnx.load(str(path))
    inits = {i.name: numpy_helper.to_array(i) for i in model.graph.initializer}
    sizes: list[int] = []
    for node in model.graph.node:
        if node.op_type not in ("Gemm", "MatMul") or len(node.input) < 2 or node.input[1] not in inits:
            continue
        w = inits[node.input[1]]
        if w.ndim != 2:
            continue
        trans_b = any(a.name == "transB" and a.i == 1 for a in node.attribute)
        n_in, n_out = (w.shape[1], w.shape[0]) if trans_b else (w.shape[0], w.shape[1])
        if not sizes:
            sizes.append(int(n_in))
        sizes.append(int(n_out))
    return sizes or None


def _ort_session(source, name):
    """An onnxruntime CPU session on one thread for a path or serialized model bytes."""
    ort = _import_onnxruntime()
    opts = ort.SessionOptions()
    # policies are small: one thread avoids fighting the physics loop for cores
    opts.intra_op_num_threads = INFERENCE_THREADS
    opts.inter_op_num_threads = INFERENCE_THREADS
    try:
        return ort.InferenceSession(source, opts, providers=["CPUExecutionProvider"])
    except Exception as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ValueError(f"{name}: onnxruntime could not load it as an ONNX model ({first})") from exc


class OnnxPolicy(Policy):
    """An ONNX graph run by onnxruntime on the CPU; the first input is the observation."""

    format = "onnx"

    def __init__(self, path: Path | str, obs_dim: int | None = None, runtime: str = "auto"):
        _check_runtime(runtime, ("onnxruntime",), "an ONNX file")
        path = Path(path)
        self.session = _ort_session(str(path), path)
        self.runtime = "onnxruntime"
        inp = self.session.get_inputs()[0]
        self._input_name = inp.name
        shape = list(inp.shape)
        self._fixed_batch = shape[0] if len(shape) == 2 and isinstance(shape[0], int) else None
        if obs_dim is None:
            if not (shape and isinstance(shape[-1], int)):
                raise ValueError(f"{path}: the ONNX input {inp.name!r} has no fixed size ({shape}); pass obs_dim")
            obs_dim = shape[-1]
        probe = self._forward(np.zeros((1, obs_dim), dtype=np.float32))
        super().__init__(obs_dim, probe.shape[-1], _onnx_layer_sizes(path), path,
                         {"input_name": inp.name, "runtime": "onnxruntime"})

    def _forward(self, batch):
        if self._fixed_batch is not None and batch.shape[0] != self._fixed_batch:
            # an export with a fixed batch of 1 (common): evaluate row by row
            return np.concatenate([self._forward(batch[i:i + 1]) for i in range(batch.shape[0])])
        out = self.session.run(None, {self._input_name: np.ascontiguousarray(batch, dtype=np.float32)})[0]
        return np.asarray(out).reshape(batch.shape[0], -1)

    def _run(self, batch):
        return self._forward(batch)


# --- detection and loading -----------------------------------------------------------------------

def _looks_like_zip(path: Path) -> bool:
    with open(path, "rb") as fh:
        return fh.read(4) == b"PK\x03\x04"


#: policies shipped in the package, one folder per name (policy.pt, policy.jit, policy.onnx,
#: provenance.json, curves): ``load_policy('bc')`` loads ``shipped/bc/policy.pt``
SHIPPED_DIR = Path(__file__).resolve().parent / "shipped"
#: the file of each format in a shipped policy's folder
SHIPPED_FILES = {"checkpoint": "policy.pt", "torchscript": "policy.jit", "onnx": "policy.onnx"}


def shipped_policy_names() -> list[str]:
    """Names of the policies shipped in the package (folders of :data:`SHIPPED_DIR` with a checkpoint)."""
    if not SHIPPED_DIR.is_dir():
        return []
    return sorted(d.name for d in SHIPPED_DIR.iterdir() if (d / SHIPPED_FILES["checkpoint"]).is_file())


def shipped_policy_path(name: str, format: str = "checkpoint") -> Path:
    """The file of shipped policy ``name`` in ``format``; ValueError naming the shipped policies."""
    if format not in SHIPPED_FILES:
        raise ValueError(f"unknown policy format {format!r}; choose from {FORMATS}")
    names = shipped_policy_names()
    if name not in names:
        raise ValueError(f"no shipped policy named {name!r}; shipped: {', '.join(names) or 'none'}")
    return SHIPPED_DIR / name / SHIPPED_FILES[format]


def check_policy_path(path: Path | str) -> Path:
    """``path`` as a Path if it is a file, or the checkpoint of the shipped policy of that name (where
    no such file or folder exists); FileNotFoundError / IsADirectoryError saying what to give."""
    path = Path(path)
    if not path.exists() and len(path.parts) == 1 and path.name in shipped_policy_names():
        return shipped_policy_path(path.name)
    if path.is_dir():
        files = sorted(p.name for p in path.iterdir() if p.suffix in (".pt", ".onnx", ".jit"))
        hint = ""
        if files:
            pick = "latest.pt" if "latest.pt" in files else files[-1]
            hint = f"; e.g. {path / pick} ({len(files)} policy files there)"
        raise IsADirectoryError(f"policy path {path} is a directory, not a policy file (a checkpoint .pt, "
                                f"TorchScript .pt/.jit or ONNX .onnx){hint}")
    if not path.is_file():
        names = shipped_policy_names()
        shipped = f" (nor a shipped policy: {', '.join(names)})" if names else ""
        raise FileNotFoundError(f"policy file not found: {path}{shipped}")
    return path


def detect_format(path: Path | str) -> str:
    """'checkpoint', 'torchscript' or 'onnx' from the file's content (then its suffix)."""
    path = check_policy_path(path)
    if path.stat().st_size == 0:
        raise ValueError(f"{path}: the file is empty; expected a policy (a torch checkpoint .pt, a TorchScript "
                         f"file or an ONNX file)")
    if zipfile.is_zipfile(path):
        try:
            with zipfile.ZipFile(path) as zf:
                names = zf.namelist()
        except zipfile.BadZipFile as exc:
            raise ValueError(f"{path}: a damaged zip archive, not a readable torch file ({exc})") from exc
        # torch.jit.save writes the module's code and constants; torch.save only data.pkl
        if any("/code/" in n or n.endswith("constants.pkl") for n in names):
            return "torchscript"
        if any(n.endswith("data.pkl") for n in names):
            return "checkpoint"
        raise ValueError(f"{path}: a zip archive that is neither a torch checkpoint nor TorchScript")
    if _looks_like_zip(path):
        raise ValueError(f"{path}: a truncated or damaged torch file (it starts like torch.save's zip archive "
                         f"but its directory cannot be read); copy or save it again")
    with open(path, "rb") as fh:
        head = fh.read(2)
    if head[:1] == b"\x80":  # a pickle (torch.save with the legacy serialisation)
        return "checkpoint"
    if path.suffix.lower() == ".onnx" or head[:1] == b"\x08":  # ModelProto field 1 (ir_version)
        return "onnx"
    raise ValueError(f"{path}: unknown policy format; expected a torch checkpoint (.pt), a TorchScript "
                     f"file (.pt/.jit) or an ONNX file (.onnx)")


def load_policy(path: Path | str, *, format: str | None = None,
                obs_spec: ObservationSpec | str | None = None, action_dim: int | None = 10,
                obs_dim: int | None = None, runtime: str = "auto") -> Policy:
    """Load a policy file as a :class:`Policy`.

    format: force 'checkpoint' | 'torchscript' | 'onnx' (default: detected from the file).
    obs_spec: if given, the policy's input size must equal the spec's ``obs_dim``.
    action_dim: required action size (10 leg joints); None skips the check.
    obs_dim: input size for TorchScript/ONNX files that do not reveal it.
    runtime: 'auto' (default), 'torch' or 'onnxruntime'; see the module docstring.
    Raises FileNotFoundError, IsADirectoryError, KeyError (missing checkpoint keys), ValueError
    (unknown or damaged format, size mismatches, a runtime the format has not), ImportError
    (torch/onnxruntime missing).
    """
    path = check_policy_path(path)
    fmt = detect_format(path) if format is None else format
    if fmt not in FORMATS:
        raise ValueError(f"unknown policy format {fmt!r}; choose from {FORMATS}")
    if fmt == "checkpoint":
        policy: Policy = CheckpointPolicy(path, runtime=runtime)
    elif fmt == "torchscript":
        policy = TorchScriptPolicy(path, obs_dim, runtime=runtime)
    else:
        policy = OnnxPolicy(path, obs_dim, runtime=runtime)
    if obs_spec is not None:
        check_obs_size(policy, obs_spec)
    if action_dim is not None and policy.action_dim != action_dim:
        raise ValueError(f"{path}: policy outputs {policy.action_dim} actions, expected {action_dim} "
                         f"(one per leg joint)")
    return policy


def check_obs_size(policy: Policy, obs_spec: ObservationSpec | str) -> None:
    """Raise ValueError naming both sizes when the policy input does not fit the observation spec."""
    spec = get_spec(obs_spec)
    if policy.obs_dim != spec.obs_dim:
        raise ValueError(f"policy input size {policy.obs_dim} does not match observation spec "
                         f"{spec.name!r} of size {spec.obs_dim} ({spec.frame_size} x {spec.history} frames)")
