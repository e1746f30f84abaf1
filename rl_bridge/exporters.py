"""Export a training checkpoint's deterministic actor to TorchScript and to ONNX.

Both exports contain exactly what :class:`rl_bridge.policies.CheckpointPolicy` evaluates: the
optional observation normaliser, then the actor MLP, mapping (B, obs_dim) float32 observations to
(B, action_dim) actions. The ONNX graph is written directly from the weights with ``onnx.helper``
(Gemm + activation nodes, default opset 17, dynamic batch axis), which every onnxruntime since 1.12
runs, including 1.32; it needs neither the deprecated TorchScript-based exporter nor onnxscript.
Input name ``obs``, output name ``actions``.

:func:`export_policy` (``eco-mpc policy export``) writes either format and checks that the written
file gives the checkpoint's actions within :data:`rl_bridge.policies.RUNTIME_ATOL` (1e-5).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from rl_bridge.policies import (FORMAT_NAMES, RL_EXTRA_HINT, RUNTIME_ATOL, _import_torch, actor_module,
                                detect_format, load_checkpoint)

ONNX_OPSET = 17
ONNX_IR_VERSION = 8  # the IR version that goes with opset 17


def _load_actor(checkpoint: Path | str | dict):
    if isinstance(checkpoint, dict):
        return actor_module(checkpoint, "checkpoint")
    path = Path(checkpoint)
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint not found: {path}")
    return actor_module(load_checkpoint(path), path)


def export_torchscript(checkpoint: Path | str | dict, out_path: Path | str) -> Path:
    """Write the actor of ``checkpoint`` (a path or a loaded dict) as a TorchScript file; return its path."""
    torch = _import_torch()
    module, sizes, _, _ = _load_actor(checkpoint)
    # an MLP has no data-dependent control flow, so a trace is exact for every batch size
    example = torch.zeros(1, sizes[0])
    with warnings.catch_warnings():
        # torch marks TorchScript deprecated, yet it is the format legged_gym-style deployments load
        warnings.simplefilter("ignore", DeprecationWarning)
        traced = torch.jit.trace(module, example, check_trace=True)
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    traced.save(str(out))
    return out


def export_onnx(checkpoint: Path | str | dict, out_path: Path | str, opset: int = ONNX_OPSET) -> Path:
    """Write the actor of ``checkpoint`` as an ONNX file (input 'obs', output 'actions'); return its path."""
    if not (13 <= opset <= 21):
        raise ValueError(f"export_onnx: opset must be in [13, 21], got {opset}")
    module, sizes, _, _ = _load_actor(checkpoint)
    model = onnx_model(module, sizes, opset)
    import onnx

    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    onnx.save(model, str(out))
    return out


def onnx_model(module, sizes: list[int], opset: int = ONNX_OPSET):
    """The ONNX ModelProto of an actor module (as :func:`rl_bridge.policies.actor_module` builds it)."""
    try:
        import onnx
        from onnx import TensorProto, helper, numpy_helper
    except ImportError as exc:
        raise ImportError(f"ONNX export needs the onnx package: {RL_EXTRA_HINT}") from exc
    torch = _import_torch()

    nodes, inits = [], []
    x = "obs"
    layers = list(module) if isinstance(module, torch.nn.Sequential) else [module]
    flat: list = []
    for layer in layers:
        flat.extend(list(layer) if isinstance(layer, torch.nn.Sequential) else [layer])
    for k, layer in enumerate(flat):
        y = f"h{k}"
        if isinstance(layer, torch.nn.Linear):
            w, b = f"w{k}", f"b{k}"
            inits += [numpy_helper.from_array(layer.weight.detach().numpy().astype(np.float32), w),
                      numpy_helper.from_array(layer.bias.detach().numpy().astype(np.float32), b)]
            nodes.append(helper.make_node("Gemm", [x, w, b], [y], transB=1))
        elif isinstance(layer, torch.nn.ELU):
            nodes.append(helper.make_node("Elu", [x], [y], alpha=float(layer.alpha)))
        elif isinstance(layer, torch.nn.ReLU):
            nodes.append(helper.make_node("Relu", [x], [y]))
        elif isinstance(layer, torch.nn.Tanh):
            nodes.append(helper.make_node("Tanh", [x], [y]))
        elif isinstance(layer, torch.nn.LeakyReLU):
            nodes.append(helper.make_node("LeakyRelu", [x], [y], alpha=float(layer.negative_slope)))
        elif hasattr(layer, "mean") and hasattr(layer, "denom"):  # the observation normaliser
            m, d, z = f"norm_mean{k}", f"norm_denom{k}", f"centred{k}"
            inits += [numpy_helper.from_array(layer.mean.numpy().astype(np.float32), m),
                      numpy_helper.from_array(layer.denom.numpy().astype(np.float32), d)]
            nodes += [helper.make_node("Sub", [x, m], [z]), helper.make_node("Div", [z, d], [y])]
        else:
            raise ValueError(f"export_onnx: no ONNX translation for layer {type(layer).__name__}")
        x = y
    nodes.append(helper.make_node("Identity", [x], ["actions"]))
    graph = helper.make_graph(
        nodes, "actor",
        [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["batch", sizes[0]])],
        [helper.make_tensor_value_info("actions", TensorProto.FLOAT, ["batch", sizes[-1]])],
        initializer=inits)
    model = helper.make_model(graph, producer_name="eco-mpc", opset_imports=[helper.make_opsetid("", opset)])
    model.ir_version = ONNX_IR_VERSION
    onnx.checker.check_model(model)
    return model


EXPORT_FORMATS = ("onnx", "torchscript")


def export_policy(checkpoint: Path | str, fmt: str, out_path: Path | str, samples: int = 256,
                  seed: int = 0) -> dict:
    """Export a checkpoint's actor as ``fmt`` ('onnx' or 'torchscript') to ``out_path`` and check the
    file: its actions on ``samples`` random observations (uniform in +-5) must equal the checkpoint's
    (torch) within RUNTIME_ATOL. A file that fails the check is removed. Returns {'out', 'format',
    'max_abs_diff', 'samples', 'obs_dim', 'action_dim'}."""
    from rl_bridge.policies import CheckpointPolicy, load_policy

    if fmt not in EXPORT_FORMATS:
        raise ValueError(f"--format {fmt!r}: choose from {', '.join(EXPORT_FORMATS)}")
    src = Path(checkpoint)
    kind = detect_format(src)
    if kind != "checkpoint":
        raise ValueError(f"{src} is {FORMAT_NAMES[kind]}; export starts from a training checkpoint (.pt saved "
                         f"by eco-mpc train or rsl_rl)")
    out = Path(out_path)
    reference = CheckpointPolicy(src, runtime="torch")
    (export_onnx if fmt == "onnx" else export_torchscript)(src, out)
    exported = load_policy(out, action_dim=None)
    obs = np.random.default_rng(seed).uniform(-5.0, 5.0, (samples, reference.obs_dim))
    diff = float(np.max(np.abs(exported(obs) - reference(obs))))
    if not diff <= RUNTIME_ATOL:
        out.unlink(missing_ok=True)
        raise ValueError(f"the {fmt} export of {src} differs from the checkpoint by {diff:.3g} > "
                         f"{RUNTIME_ATOL:g} in its actions; nothing was written")
    return {"out": str(out), "format": fmt, "max_abs_diff": diff, "samples": samples,
            "obs_dim": reference.obs_dim, "action_dim": reference.action_dim}
