"""Policies shipped in the package load by name: ``load_policy('bc')``, ``policy:bc`` in the benches and
``--controller policy --policy bc`` on the command line; a file of that name wins; an unknown name is
refused with the shipped names."""

import json

import numpy as np
import pytest

from rl_bridge import policies


@pytest.fixture
def shipped(tmp_path, monkeypatch):
    """A shipped folder with one policy, 'toy' (a behaviour-cloning checkpoint at the ECO sizes)."""
    from rl_bridge.distill.bc import BCTrainer

    (tmp_path / "toy").mkdir()
    BCTrainer().save(tmp_path / "toy" / "policy.pt")
    (tmp_path / "empty").mkdir()  # a folder without a checkpoint is not a shipped policy
    monkeypatch.setattr(policies, "SHIPPED_DIR", tmp_path)
    return tmp_path


def test_load_by_name(shipped, tmp_path, monkeypatch):
    assert policies.shipped_policy_names() == ["toy"]
    assert policies.shipped_policy_path("toy") == shipped / "toy" / "policy.pt"
    p = policies.load_policy("toy")
    assert p.obs_dim == 600 and p.action_dim == 10 and p.format == "checkpoint"
    direct = policies.load_policy(shipped / "toy" / "policy.pt")
    obs = np.random.default_rng(0).normal(0, 1, 600)
    np.testing.assert_allclose(p(obs), direct(obs), atol=1e-6)
    with pytest.raises(FileNotFoundError, match="nor a shipped policy: toy"):
        policies.load_policy("nope")
    with pytest.raises(ValueError, match="no shipped policy named 'nope'; shipped: toy"):
        policies.shipped_policy_path("nope")
    with pytest.raises(ValueError, match="format"):
        policies.shipped_policy_path("toy", "pickle")
    # a file of that name in the working folder is what the user meant
    monkeypatch.chdir(tmp_path)
    (tmp_path / "toy2").write_text("")
    with pytest.raises(ValueError, match="empty"):
        policies.load_policy("toy2")


def test_bench_spec_and_command_line_take_the_name(shipped, tmp_path):
    from eco_mpc.cli import main
    from eco_mpc.registry import make_controller

    ctrl = make_controller("policy:toy")
    assert ctrl.policy.path == shipped / "toy" / "policy.pt"
    out = tmp_path / "run"
    assert main(["walk", "--controller", "policy", "--policy", "toy", "--duration", "0.05", "--out", str(out)]) == 0
    assert json.loads((out / "summary.json").read_text())["controller_config"]["policy"]["path"].endswith("toy/policy.pt")
