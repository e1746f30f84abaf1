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
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controller_config"]["policy"]["path"].endswith("toy/policy.pt")


def test_the_shipped_bc_policy_and_its_provenance():
    from rl_bridge.distill.ship import PROVENANCE_FIELDS

    assert "bc" in policies.shipped_policy_names()
    folder = policies.SHIPPED_DIR / "bc"
    assert sum(p.stat().st_size for p in folder.iterdir()) < 20e6
    prov = json.loads((folder / "provenance.json").read_text())
    assert set(PROVENANCE_FIELDS) <= set(prov)
    # every label is counted, the teacher's and each DAgger round's, and the stages lead to the checkpoint
    assert prov["total_samples"] == prov["teacher_labels"] == sum(prov["samples"].values()) > 0
    assert prov["stages"] == list(prov["samples"]) and prov["checkpoint"] == prov["stages"][-1] + ".pt"
    assert prov["config"]["teacher"] == "mpc" and prov["config"]["teacher_channel"] == "eco_pd"
    assert prov["machine"]["cores"] >= 1 and prov["total_wall_s"] > 0 and prov["command"].startswith("eco-mpc distill")
    assert prov["acceptance"] and {"speed_cmd", "seed", "fell", "mirror_cost", "passed"} <= set(prov["acceptance"][0])
    # the three files give the same actions on the same observations
    obs = np.random.default_rng(1).normal(0, 0.5, (8, 600))
    ref = policies.load_policy("bc", runtime="torch")(obs)
    for name in ("policy.jit", "policy.onnx"):
        np.testing.assert_allclose(policies.load_policy(folder / name)(obs), ref, atol=1e-4)
