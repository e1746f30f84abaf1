"""Shipping a distilled student: the checkpoint without optimizer state, TorchScript and ONNX files
giving its actions, the loss curves and provenance.json with every field the issue asks for, samples
counted from the run (teacher labels included)."""

import json

import numpy as np
import pytest

from rl_bridge.distill import pipeline
from rl_bridge.distill.pipeline import DistillConfig
from rl_bridge.distill.ship import PROVENANCE_FIELDS, ship, stages_of

TINY = dict(bc_samples=100, bc_steps=200, dagger_rounds=1, dagger_samples=40, dagger_steps=100, batch_size=32,
            episode_s=0.6, workers=0, episodes_per_task=1, save_every=100, eval_s=0.0, seed=5,
            actor_hidden=(32, 32))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("distill") / "run"
    progress = pipeline.run(DistillConfig(**TINY), out, log=lambda line: None)
    return out, progress


def test_ship_writes_the_package_files(run, tmp_path):
    from rl_bridge.policies import load_policy

    out, progress = run
    rows = [{"speed_cmd": 0.1, "seed": 0, "fell": True}, {"speed_cmd": 0.1, "seed": 2, "fell": True}]
    dest = ship(out, "tiny", command="eco-mpc distill --out run", acceptance=rows, dest=tmp_path / "tiny")
    names = {p.name for p in dest.iterdir()}
    assert names == {"policy.pt", "policy.jit", "policy.onnx", "curves.json", "curves.png", "provenance.json"}
    assert sum(p.stat().st_size for p in dest.iterdir()) < 20e6
    import torch

    state = torch.load(str(dest / "policy.pt"), map_location="cpu", weights_only=True)
    assert "optimizer_state_dict" not in state and "model_state_dict" in state
    obs = np.random.default_rng(0).normal(0, 1, (5, 600))
    ref = load_policy(dest / "policy.pt")(obs)
    for f in ("policy.jit", "policy.onnx"):
        np.testing.assert_allclose(load_policy(dest / f)(obs), ref, atol=1e-5)
    prov = json.loads((dest / "provenance.json").read_text())
    assert set(PROVENANCE_FIELDS) <= set(prov)
    assert prov["command"] == "eco-mpc distill --out run"
    assert prov["config"] == json.loads((out / "config.json").read_text())
    assert prov["stages"] == ["bc", "dagger_1"] and prov["checkpoint"] == "dagger_1.pt"
    # every label is a sample spent, the teacher's and the DAgger rounds'
    assert prov["samples"] == progress["samples"]
    total = progress["samples"]["bc"] + progress["samples"]["dagger_1"]
    assert prov["total_samples"] == prov["teacher_labels"] == total
    assert prov["seeds"]["run"] == 5 and prov["seeds"]["acceptance"] == [0, 2]
    assert prov["total_wall_s"] == pytest.approx(sum(progress["wall_s"][k] for k in
                                                     ("data_bc", "bc", "data_dagger_1", "dagger_1")))
    assert prov["machine"]["cores"] >= 1 and prov["commit"]
    curve = json.loads((dest / "curves.json").read_text())
    # 200 + 100 steps, a loss per 100; the stages end where their steps do
    assert len(curve["loss_every_100_steps"]) == 3 and curve["stage_end_index"] == {"bc": 2, "dagger_1": 3}


def test_ship_refuses_what_it_cannot_name(run, tmp_path):
    out, _ = run
    with pytest.raises(FileNotFoundError, match="no such checkpoint"):
        ship(out, "tiny", checkpoint="dagger_9.pt", dest=tmp_path / "x")
    with pytest.raises(ValueError, match="plain identifier"):
        ship(out, "../tiny", dest=tmp_path / "x")
    with pytest.raises(ValueError, match="not a stage"):
        stages_of({}, "latest")
    assert stages_of({}, "dagger_2") == ["bc", "dagger_1", "dagger_2"]
