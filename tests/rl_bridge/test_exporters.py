"""Exports: TorchScript and ONNX give the checkpoint's actions to 1e-5."""

import numpy as np
import onnx
import pytest
import torch

from rl_bridge.exporters import ONNX_OPSET, export_onnx, export_torchscript
from rl_bridge.networks import ActorCritic
from rl_bridge.policies import OnnxPolicy, TorchScriptPolicy, load_policy


def eco_checkpoint(path, seed=0, **extra):
    torch.manual_seed(seed)
    ac = ActorCritic(600, 195, 10, num_costs=2)
    torch.save({"model_state_dict": ac.state_dict(), "iter": 0, **extra}, path)
    return ac


def random_obs(n, size=600, seed=1):
    # the policy sees clipped observations: spread the test inputs over the whole +-18 range
    return np.random.default_rng(seed).uniform(-18.0, 18.0, (n, size))


def test_three_runtimes_agree_on_eco_checkpoint(tmp_path):
    eco_checkpoint(tmp_path / "model.pt")
    ts = export_torchscript(tmp_path / "model.pt", tmp_path / "policy.jit")
    ox = export_onnx(tmp_path / "model.pt", tmp_path / "policy.onnx")
    p_ck, p_ts, p_ox = (load_policy(f) for f in (tmp_path / "model.pt", ts, ox))
    assert isinstance(p_ts, TorchScriptPolicy) and isinstance(p_ox, OnnxPolicy)
    for p in (p_ts, p_ox):
        assert (p.obs_dim, p.action_dim) == (600, 10)
        assert p.layer_sizes == [600, 512, 256, 128, 10]
    obs = random_obs(256)
    a = p_ck(obs)
    assert np.abs(a).max() > 0.1  # a meaningful comparison, not all zeros
    np.testing.assert_allclose(p_ts(obs), a, atol=1e-5, rtol=0)
    np.testing.assert_allclose(p_ox(obs), a, atol=1e-5, rtol=0)
    np.testing.assert_allclose(p_ox(obs[7]), a[7], atol=1e-5, rtol=0)


def test_onnx_file_is_valid_with_dynamic_batch(tmp_path):
    eco_checkpoint(tmp_path / "model.pt")
    export_onnx(tmp_path / "model.pt", tmp_path / "p.onnx")
    model = onnx.load(str(tmp_path / "p.onnx"))
    onnx.checker.check_model(model)
    assert model.opset_import[0].version == ONNX_OPSET
    assert [i.name for i in model.graph.input] == ["obs"]
    assert [o.name for o in model.graph.output] == ["actions"]
    dims = model.graph.input[0].type.tensor_type.shape.dim
    assert dims[0].dim_param == "batch" and dims[1].dim_value == 600


def test_exports_keep_the_normalizer(tmp_path):
    ac = ActorCritic(42, 42, 10, actor_hidden=(64, 32), critic_hidden=(32,), activation="elu")
    mean, std = torch.linspace(-2, 2, 42), torch.linspace(0.1, 3.0, 42)
    torch.save({"model_state_dict": ac.state_dict(),
                "obs_norm_state_dict": {"_mean": mean[None], "_std": std[None]}}, tmp_path / "n.pt")
    p_ck = load_policy(tmp_path / "n.pt")
    p_ts = load_policy(export_torchscript(tmp_path / "n.pt", tmp_path / "n.jit"))
    p_ox = load_policy(export_onnx(tmp_path / "n.pt", tmp_path / "n.onnx"))
    obs = random_obs(64, 42)
    a = p_ck(obs)
    np.testing.assert_allclose(p_ts(obs), a, atol=1e-5, rtol=0)
    np.testing.assert_allclose(p_ox(obs), a, atol=1e-5, rtol=0)
    assert p_ox.layer_sizes == [42, 64, 32, 10]


def test_export_from_loaded_dict_and_errors(tmp_path):
    ac = ActorCritic(600, 195, 10)
    ckpt = {"model_state_dict": ac.state_dict()}
    out = export_torchscript(ckpt, tmp_path / "sub" / "p.jit")
    assert out.is_file()
    with pytest.raises(FileNotFoundError):
        export_onnx(tmp_path / "missing.pt", tmp_path / "x.onnx")
    with pytest.raises(ValueError, match="opset"):
        export_onnx(ckpt, tmp_path / "x.onnx", opset=7)
