"""Loading policies: the ECO checkpoint layout, format detection and the error messages."""

import sys

import numpy as np
import pytest
import torch

from rl_bridge.exporters import export_onnx
from rl_bridge.info import policy_info
from rl_bridge.networks import ActorCritic
from rl_bridge.observations import ECO_SPEC, LEGGED_GYM_SPEC
from rl_bridge.policies import CheckpointPolicy, detect_format, load_policy


def eco_checkpoint(path, num_actions=10, seed=0, **extra):
    """A checkpoint with the exact ECO layout and random weights, saved like the training code."""
    torch.manual_seed(seed)
    ac = ActorCritic(600, 195, num_actions, num_costs=2)
    torch.save({"model_state_dict": ac.state_dict(), "iter": 0, **extra}, path)
    return ac


def test_eco_checkpoint_loads_with_sizes_from_weights(tmp_path):
    ac = eco_checkpoint(tmp_path / "model_0.pt")
    p = load_policy(tmp_path / "model_0.pt", obs_spec=ECO_SPEC)
    assert isinstance(p, CheckpointPolicy) and p.format == "checkpoint"
    assert (p.obs_dim, p.action_dim) == (600, 10)
    assert p.layer_sizes == [600, 512, 256, 128, 10]
    assert p.metadata["critic_sizes"] == [195, 768, 256, 128, 1]
    assert p.metadata["cost_critic_sizes"] == [195, 768, 256, 128, 2]
    assert p.metadata["std"] == [1.0] * 10
    obs = np.random.default_rng(0).normal(0, 3, (8, 600))
    with torch.no_grad():
        ref = ac.act_inference(torch.as_tensor(obs, dtype=torch.float32)).numpy()
    np.testing.assert_allclose(p(obs), ref, atol=1e-6)
    single = p(obs[3])
    assert single.shape == (10,) and single.dtype == np.float64
    np.testing.assert_allclose(single, ref[3], atol=1e-6)


def test_hidden_sizes_are_read_not_assumed(tmp_path):
    ac = ActorCritic(48, 48, 10, actor_hidden=(64, 32), critic_hidden=(16,))
    torch.save({"model_state_dict": ac.state_dict()}, tmp_path / "small.pt")
    p = load_policy(tmp_path / "small.pt")
    assert p.layer_sizes == [48, 64, 32, 10]
    assert p.metadata["critic_sizes"] == [48, 16, 1]


def test_empirical_normalizer_is_applied(tmp_path):
    ac = ActorCritic(42, 42, 10, actor_hidden=(32,), critic_hidden=(32,))
    mean, std = torch.linspace(-1, 1, 42), torch.linspace(0.5, 2.0, 42)
    torch.save({"model_state_dict": ac.state_dict(),
                "obs_norm_state_dict": {"_mean": mean[None], "_var": std[None] ** 2, "_std": std[None],
                                        "count": torch.tensor(10)}}, tmp_path / "norm.pt")
    p = load_policy(tmp_path / "norm.pt", obs_spec=LEGGED_GYM_SPEC)
    assert p.metadata["obs_normalizer"] is True
    x = torch.randn(5, 42)
    with torch.no_grad():
        ref = ac.act_inference((x - mean) / (std + 0.01)).numpy()
    np.testing.assert_allclose(p(x.numpy()), ref, atol=1e-5)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_detect_format(tmp_path):
    eco_checkpoint(tmp_path / "a.pt")
    assert detect_format(tmp_path / "a.pt") == "checkpoint"
    torch.jit.script(torch.nn.Linear(3, 2)).save(str(tmp_path / "b.pt"))
    assert detect_format(tmp_path / "b.pt") == "torchscript"
    export_onnx(tmp_path / "a.pt", tmp_path / "c.bin")
    assert detect_format(tmp_path / "c.bin") == "onnx"


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="not found"):
        load_policy("/nonexistent/model_9.pt")


def test_unknown_format(tmp_path):
    f = tmp_path / "weights.txt"
    f.write_text("not a policy")
    with pytest.raises(ValueError, match="unknown policy format"):
        load_policy(f)


def test_missing_keys_are_named(tmp_path):
    ac = ActorCritic(600, 195, 10)
    sd = ac.state_dict()
    del sd["actor.2.bias"]
    torch.save({"model_state_dict": sd}, tmp_path / "broken.pt")
    with pytest.raises(KeyError, match=r"actor\.2\.bias"):
        load_policy(tmp_path / "broken.pt")
    torch.save({"state_dict": ac.state_dict()}, tmp_path / "other.pt")
    with pytest.raises(KeyError, match="model_state_dict"):
        load_policy(tmp_path / "other.pt")
    torch.save({"model_state_dict": {k: v for k, v in ac.state_dict().items() if not k.startswith("actor")}},
               tmp_path / "noactor.pt")
    with pytest.raises(KeyError, match=r"actor\.0\.weight"):
        load_policy(tmp_path / "noactor.pt")


def test_obs_size_mismatch_names_both_sizes(tmp_path):
    eco_checkpoint(tmp_path / "m.pt")
    with pytest.raises(ValueError, match=r"600.*'legged_gym'.*42"):
        load_policy(tmp_path / "m.pt", obs_spec=LEGGED_GYM_SPEC)
    p = load_policy(tmp_path / "m.pt")
    with pytest.raises(ValueError, match=r"size 40\).*expects 600"):
        p(np.zeros(40))


def test_action_size_11_rejected(tmp_path):
    eco_checkpoint(tmp_path / "m11.pt", num_actions=11)
    with pytest.raises(ValueError, match="11 actions, expected 10"):
        load_policy(tmp_path / "m11.pt")
    assert load_policy(tmp_path / "m11.pt", action_dim=None).action_dim == 11


def test_missing_extra_gives_install_hint(tmp_path, monkeypatch):
    eco_checkpoint(tmp_path / "m.pt")
    export_onnx(tmp_path / "m.pt", tmp_path / "m.onnx")
    monkeypatch.setitem(sys.modules, "onnxruntime", None)  # import now raises ImportError
    with pytest.raises(ImportError, match=r"pip install 'eco-mpc\[rl\]'"):
        load_policy(tmp_path / "m.onnx")


def test_policy_info(tmp_path):
    eco_checkpoint(tmp_path / "m.pt")
    info = policy_info(tmp_path / "m.pt")
    assert info["format"] == "checkpoint"
    assert info["obs_dim"] == 600 and info["action_dim"] == 10 and info["action_ok"]
    assert info["layer_sizes"] == [600, 512, 256, 128, 10]
    assert info["obs_spec"] == "eco"
    assert {"name": "eco", "frame_size": 40, "history": 15} in info["obs_spec_candidates"]
    assert info["cost_critic_sizes"] == [195, 768, 256, 128, 2]
    ac = ActorCritic(84, 84, 11, actor_hidden=(16,), critic_hidden=(16,))
    torch.save({"model_state_dict": ac.state_dict()}, tmp_path / "lg2.pt")
    info = policy_info(tmp_path / "lg2.pt")
    assert info["obs_spec"] is None and not info["action_ok"]
    assert info["obs_spec_candidates"] == [{"name": "legged_gym", "frame_size": 42, "history": 2}]


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_scripted_actor_as_legged_gym_exports_it(tmp_path):
    ac = eco_checkpoint(tmp_path / "m.pt")
    torch.jit.script(ac.actor).save(str(tmp_path / "policy_1.pt"))
    p = load_policy(tmp_path / "policy_1.pt", obs_spec="eco")
    assert p.format == "torchscript" and p.layer_sizes == [600, 512, 256, 128, 10]
    obs = np.random.default_rng(2).normal(0, 2, (3, 600))
    np.testing.assert_allclose(p(obs), load_policy(tmp_path / "m.pt")(obs), atol=1e-5)


def test_onnx_with_a_fixed_batch_of_one(tmp_path):
    import onnx

    eco_checkpoint(tmp_path / "m.pt")
    export_onnx(tmp_path / "m.pt", tmp_path / "m.onnx")
    model = onnx.load(str(tmp_path / "m.onnx"))
    for v in (model.graph.input[0], model.graph.output[0]):
        v.type.tensor_type.shape.dim[0].dim_value = 1
    onnx.save(model, str(tmp_path / "fixed.onnx"))
    p = load_policy(tmp_path / "fixed.onnx")
    obs = np.random.default_rng(4).normal(0, 2, (5, 600))
    np.testing.assert_allclose(p(obs), load_policy(tmp_path / "m.pt")(obs), atol=1e-5)
