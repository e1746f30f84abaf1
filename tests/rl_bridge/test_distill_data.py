"""The DAgger data mixture (proportions per source, mirrored samples) and a tiny distillation run
that is interrupted mid-collection and resumed (a few hundred samples, no evaluation)."""

import json

import numpy as np
import pytest

from rl_bridge.distill import pipeline
from rl_bridge.distill.dataset import MixtureSampler, ShardWriter, load_dataset, split_counts
from rl_bridge.distill.pipeline import DistillConfig
from rl_bridge.mirror import ACTION_MIRROR, ECO_OBS_MIRROR


def _source(n, offset, rng):
    return rng.normal(offset, 1.0, (n, 600)).astype(np.float32), rng.normal(offset, 1.0, (n, 10)).astype(np.float32)


def test_split_counts_keeps_the_proportions():
    assert split_counts(10, [0.3, 0.35, 0.35]).tolist() == [3, 4, 3]
    assert split_counts(512, [0.3, 0.7]).tolist() == [154, 358]
    assert split_counts(7, [1.0]).tolist() == [7]
    with pytest.raises(ValueError):
        split_counts(4, [0.0, 0.0])


def test_mixture_proportions_and_mirrored_samples():
    rng = np.random.default_rng(0)
    sources = {"bc": _source(300, 0.0, rng), "dagger_1": _source(50, 5.0, rng), "dagger_2": _source(80, -5.0, rng),
               "empty": (np.zeros((0, 600)), np.zeros((0, 10)))}
    weights = {"bc": 0.3, "dagger_1": 0.35, "dagger_2": 0.35, "empty": 1.0}
    sampler = MixtureSampler(sources, weights, mirror_fraction=0.5, seed=3)
    assert sampler.names == ["bc", "dagger_1", "dagger_2"]  # a source without samples is left out
    for batch in (20, 512):
        obs, act, info = sampler.sample(batch)
        assert obs.shape == (batch, 600) and act.shape == (batch, 10)
        counts = np.bincount(info["source"], minlength=3)
        np.testing.assert_array_equal(counts, split_counts(batch, [0.3, 0.35, 0.35]))
        for s, name in enumerate(sampler.names):
            part = info["source"] == s
            o_src, a_src = sources[name]
            i = info["index"][part]
            mirrored = info["mirrored"][part]
            # half of every source's share is mirrored ...
            assert mirrored.sum() == round(0.5 * part.sum())
            # ... through the ECO maps, the rest is the source's own samples
            np.testing.assert_array_equal(obs[part][mirrored], ECO_OBS_MIRROR(o_src[i[mirrored]]))
            np.testing.assert_array_equal(act[part][mirrored], ACTION_MIRROR(a_src[i[mirrored]]))
            np.testing.assert_array_equal(obs[part][~mirrored], o_src[i[~mirrored]])
            np.testing.assert_array_equal(act[part][~mirrored], a_src[i[~mirrored]])
    # mirroring twice is the identity, so a mirrored sample is a true one of the other side
    o, a = sources["bc"]
    np.testing.assert_array_equal(ECO_OBS_MIRROR(ECO_OBS_MIRROR(o[:3])), o[:3])
    assert not np.array_equal(ECO_OBS_MIRROR(o[:3]), o[:3])
    none = MixtureSampler(sources, weights, mirror_fraction=0.0).sample(64)[2]
    assert not none["mirrored"].any()


def test_pipeline_mixture_weights(tmp_path):
    cfg = DistillConfig(bc_weight=0.2)
    rng = np.random.default_rng(0)
    for name, n in (("bc", 40), ("dagger_1", 30), ("dagger_2", 20)):
        o, a = _source(n, 0.0, rng)
        ShardWriter(tmp_path / "data" / name).write([{"obs": o, "label": a, "executed": a,
                                                      "teacher_acted": np.ones(n, bool), "residual_nm": np.zeros(n),
                                                      "t": np.zeros(n), "command": np.zeros((n, 3)),
                                                      "meta": {"steps": n}}])
    m0 = pipeline.mixture(cfg, tmp_path, 0, seed=0)
    assert m0.names == ["bc"]
    m2 = pipeline.mixture(cfg, tmp_path, 2, seed=0)
    assert m2.names == ["bc", "dagger_1", "dagger_2"]
    np.testing.assert_allclose(m2.weights, [0.2, 0.4, 0.4])


TINY = dict(bc_samples=150, bc_steps=12, dagger_rounds=1, dagger_samples=60, dagger_steps=6, batch_size=32,
            episode_s=0.8, workers=0, episodes_per_task=1, save_every=5, eval_s=0.0, seed=4,
            actor_hidden=(32, 32))


class _Stop(Exception):
    pass


def test_tiny_run_resumes_after_an_interruption(tmp_path):
    cfg = DistillConfig(**TINY)
    whole = pipeline.run(cfg, tmp_path / "whole", log=lambda line: None)
    assert whole["done"] == ["data_bc", "bc", "data_dagger_1", "dagger_1"]
    assert whole["samples"]["bc"] >= 150 and whole["samples"]["dagger_1"] >= 60
    assert whole["total_samples"] == whole["samples"]["bc"] + whole["samples"]["dagger_1"]

    # interrupt after the first shard of the teacher data, then rerun the same settings
    out = tmp_path / "resumed"
    lines = []

    def stop_after_first_shard(line):
        lines.append(line)
        if "samples," in line:
            raise _Stop
    with pytest.raises(_Stop):
        pipeline.run(cfg, out, log=stop_after_first_shard)
    assert len(list((out / "data" / "bc").glob("shard_*.npz"))) == 1
    assert not (out / "bc.pt").exists()
    progress = pipeline.run(cfg, out, log=lines.append)
    assert progress["done"] == whole["done"]
    # the resumed collection drew the same episodes as the uninterrupted one
    a, b = load_dataset(tmp_path / "whole" / "data" / "bc"), load_dataset(out / "data" / "bc")
    np.testing.assert_array_equal(a["obs"], b["obs"])
    np.testing.assert_array_equal(a["label"], b["label"])
    assert progress["samples"] == whole["samples"]
    # a finished run reruns as a no-op; other settings are refused
    again = []
    pipeline.run(cfg, out, log=again.append)
    assert all(line.endswith(": done") for line in again)
    with pytest.raises(ValueError, match="other settings"):
        pipeline.run(DistillConfig(**{**TINY, "bc_steps": 13}), out, log=lambda line: None)
    # one more DAgger round continues the finished run
    more = pipeline.run(DistillConfig(**{**TINY, "dagger_rounds": 2}), out, log=lambda line: None)
    assert more["done"] == whole["done"] + ["data_dagger_2", "dagger_2"] and more["final"] == "dagger_2.pt"
    with pytest.raises(ValueError, match="dagger_rounds"):
        pipeline.run(cfg, out, log=lambda line: None)
    # the student loads as a bench policy
    from rl_bridge.policies import load_policy

    policy = load_policy(out / "dagger_1.pt")
    assert policy.obs_dim == 600 and policy.action_dim == 10
    assert json.loads((out / "config.json").read_text())["teacher"] == "mpc"


def test_dagger_episode_student_acts_and_teacher_labels():
    from rl_bridge.distill.rollout import EpisodeSpec, run_episode

    rng = np.random.default_rng(0)
    layers = ((rng.normal(0, 0.01, (8, 600)), np.zeros(8)), (rng.normal(0, 0.01, (10, 8)), np.zeros(10)))
    ep = run_episode(EpisodeSpec(seed=1, command=(0.1, 0.0, 0.0), duration_s=0.3, beta=0.5, student=layers))
    n = ep["meta"]["steps"]
    assert n == 30 and 0 < ep["teacher_acted"].sum() < n
    student = ~ep["teacher_acted"]
    # where the student acted, the executed action is its own, and the label still the teacher's
    assert not np.allclose(ep["executed"][student], ep["label"][student])
    np.testing.assert_array_equal(ep["executed"][~student], ep["label"][~student])
    # the previous-action input of each step is the executed action of the step before
    last = ep["obs"][1:, 560 + 25:560 + 35]
    np.testing.assert_allclose(last, np.clip(ep["executed"][:-1], -18, 18), atol=1e-6)


def test_eco_pd_teacher_acts_through_the_policy_channel():
    from rl_bridge.distill.rollout import EpisodeSpec, run_episode

    spec = dict(seed=2, command=(0.15, 0.0, 0.0), duration_s=0.3, randomize=False, disturbances=False)
    ep = run_episode(EpisodeSpec(**spec, teacher_channel="eco_pd"))
    n = ep["meta"]["steps"]
    assert n == 30 and ep["teacher_acted"].all() and ep["meta"]["teacher_channel"] == "eco_pd"
    # the teacher's hold action is what drove the plant, and is the label
    np.testing.assert_array_equal(ep["executed"], ep["label"])
    torque = run_episode(EpisodeSpec(**spec))
    # the same first observation; the labels differ from the torque channel's fitted ones, a little
    np.testing.assert_array_equal(ep["obs"][0], torque["obs"][0])
    assert 0 < np.abs(ep["label"][0] - torque["label"][0]).max() < 1.0
    # with DART noise the executed action leaves the label, the label stays the teacher's hold action
    noisy = run_episode(EpisodeSpec(**spec, teacher_channel="eco_pd", teacher_noise=0.2))
    dev = noisy["executed"] - noisy["label"]
    assert 0.1 < dev.std() < 0.3
    last = noisy["obs"][1:, 560 + 25:560 + 35]
    np.testing.assert_allclose(last, noisy["executed"][:-1], atol=1e-6)
    with pytest.raises(ValueError, match="teacher_channel"):
        EpisodeSpec(**spec, teacher_channel="pd")
    with pytest.raises(ValueError, match="eco_pd"):
        EpisodeSpec(**spec, teacher_noise=0.1)
    with pytest.raises(ValueError, match="hold_lead_s"):
        EpisodeSpec(**spec, teacher_channel="eco_pd", hold_lead_s=0.2)


def test_torque_weighted_cloning_loss_by_hand():
    import torch

    from rl_bridge.distill.bc import BCConfig, BCTrainer, loss_weights

    w = loss_weights("torque")
    # (Kp * 0.25)^2 per joint, scaled to mean 1: the ankle (Kp 1.5) counts (10 / 1.5)^2 less than the knee
    kp = np.tile([7.0, 10.0, 7.0, 10.0, 1.5], 2)
    np.testing.assert_allclose(w, kp ** 2 / np.mean(kp ** 2), rtol=1e-12)
    assert w[3] / w[4] == pytest.approx((10 / 1.5) ** 2)
    np.testing.assert_array_equal(loss_weights("action"), np.ones(10))
    with pytest.raises(ValueError, match="loss weighting"):
        loss_weights("force")
    with pytest.raises(ValueError, match="loss_weighting"):
        BCConfig(loss_weighting="force")

    class OneBatch:
        def __init__(self, obs, label):
            self.obs, self.label = obs, label

        def sample(self, n):
            return self.obs, self.label, None

    rng = np.random.default_rng(0)
    obs, label = rng.normal(0, 1, (4, 600)).astype(np.float32), rng.normal(0, 1, (4, 10)).astype(np.float32)
    trainer = BCTrainer(BCConfig(loss_weighting="torque", learning_rate=1e-9))
    with torch.no_grad():
        pred = trainer.net.actor(torch.as_tensor(obs)).numpy()
    loss = trainer.train(OneBatch(obs, label), 1)[0]
    assert loss == pytest.approx(float(np.mean(w * (pred - label) ** 2)), rel=1e-5)


def test_dagger_beta_halves_down_to_its_floor():
    cfg = DistillConfig(beta0=0.5)
    assert [pipeline.dagger_beta(cfg, r) for r in (1, 2, 3, 4)] == [0.5, 0.25, 0.125, 0.0625]
    floored = DistillConfig(beta0=0.5, beta_min=0.2)
    assert [pipeline.dagger_beta(floored, r) for r in (1, 2, 3, 4)] == [0.5, 0.25, 0.2, 0.2]
    with pytest.raises(ValueError, match="beta_min"):
        DistillConfig(beta_min=1.5)
