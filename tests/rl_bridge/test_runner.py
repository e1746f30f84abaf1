"""OnPolicyRunner with every algorithm on the BRUCE env: rollouts, updates, metrics, checkpoints."""

import argparse
import csv

import pytest
import torch

from rl_bridge.algorithms import ALGORITHMS
from rl_bridge.env import BruceEnv, EnvConfig
from rl_bridge.runners import OnPolicyRunner, RunnerConfig
from rl_bridge.train_cli import build_algorithm_config


def _args(algo, **over):
    base = dict(algo=algo, energy_limit=60.0, cost_estimate="per_step", mirror_limit=0.05, learning_rate=1e-4,
                seed=0, multiplier=None, multiplier_lr=1e-3, energy_weight=-0.01, critic_warmup=0, bc_weight=0.0,
                bc_decay=100)
    base.update(over)
    return argparse.Namespace(**base)


@pytest.mark.parametrize("algo", sorted(ALGORITHMS))
def test_every_algorithm_trains_on_the_env(algo, tmp_path):
    env = BruceEnv(EnvConfig(num_envs=3, episode_s=0.05))
    alg_cfg, limit = build_algorithm_config(_args(algo), env.max_episode_steps)
    assert limit == pytest.approx(60.0 / 5)
    runner = OnPolicyRunner(env, algo, alg_cfg, RunnerConfig(num_steps_per_env=7, out_dir=str(tmp_path),
                                                             progress=False, actor_hidden=(8, 8, 8),
                                                             critic_hidden=(8, 8, 8)))
    rows = runner.learn(2)
    assert [r["iteration"] for r in rows] == [1, 2]
    last = rows[-1]
    # 5-step episodes all end by time-out or fall inside a 7-step rollout
    assert last["episodes_completed"] > 0 and 0 < last["normalized_episode_length"] <= 1.0
    assert last["J/energy"] > 0 and last["limit/energy"] == pytest.approx(12.0)
    if algo != "ppo":
        assert "J/mirror" in last
    if algo in ("ppo_lag", "pid_lag"):
        assert "lambda/energy" in last
    ckpt = torch.load(tmp_path / "latest.pt", weights_only=True)
    assert ckpt["algorithm"] == algo and ckpt["iter"] == 2
    with open(tmp_path / "metrics.csv", newline="") as f:
        assert len(list(csv.DictReader(f))) == 2
    env.close()


def test_runner_rejects_mismatched_costs_and_bad_settings(tmp_path):
    env = BruceEnv(EnvConfig(num_envs=1))
    alg_cfg, _ = build_algorithm_config(_args("ppo_lag"), env.max_episode_steps)
    env.cost_names = ("power",)
    with pytest.raises(ValueError, match="cost names"):
        OnPolicyRunner(env, "ppo_lag", alg_cfg, RunnerConfig(out_dir=str(tmp_path), progress=False))
    with pytest.raises(ValueError, match="RunnerConfig.num_steps_per_env"):
        RunnerConfig(num_steps_per_env=0)
    with pytest.raises(ValueError, match="RunnerConfig.device"):
        RunnerConfig(device="tpu")
