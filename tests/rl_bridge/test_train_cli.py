"""`eco-mpc train` / `train-search` end to end on tiny budgets: checkpoint layout, load_policy, the
bench walking with the trained file, resume, and the threshold search through the process pool."""

import csv
import json

import pytest
import torch

from eco_mpc.cli import main
from rl_bridge.policies import load_policy
from rl_bridge.train_cli import choose_limit

TINY = ["--envs", "4", "--steps-per-env", "6", "--actor-hidden", "16,16,16", "--critic-hidden", "16,16,16",
        "--no-progress", "--physics-threads", "1"]


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_train_checkpoint_loads_walks_and_resumes(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["train", "--algo", "ppo_lag", "--iterations", "2", "--save-interval", "1", "--out", str(out)]
                + TINY) == 0
    for name in ("model_0001.pt", "model_0002.pt", "latest.pt", "metrics.csv", "config.json", "summary.json"):
        assert (out / name).is_file(), name
    ckpt = torch.load(out / "latest.pt", weights_only=True)
    sd = ckpt["model_state_dict"]
    for key in ("actor.0.weight", "actor.6.bias", "critic.0.weight", "cost_critic.0.weight", "std"):
        assert key in sd, key
    assert ckpt["iter"] == 2 and "optimizer_state_dict" in ckpt and ckpt["infos"]["obs_spec"] == "eco"
    config = json.loads((out / "config.json").read_text())
    assert config["variant"]["algorithm"] == "ppo_lag"
    assert config["energy"]["limit_in_estimate_units"] == pytest.approx(60.0 / 2400)
    assert config["variant"]["config"]["costs"]["limits"] == [pytest.approx(0.025)]
    assert config["versions"]["mujoco"] and config["versions"]["torch"]
    rows = _rows(out / "metrics.csv")
    assert [r["iteration"] for r in rows] == ["1", "2"]
    for key in ("mean_reward", "episode_length", "normalized_episode_length", "J/energy", "J/mirror",
                "lambda/energy", "lambda/mirror", "kl", "fps", "mean_power_w"):
        assert rows[-1][key] != "", key

    policy = load_policy(out / "latest.pt")
    assert (policy.obs_dim, policy.action_dim) == (600, 10)

    capsys.readouterr()
    rc = main(["walk", "--controller", "policy", "--policy", str(out / "latest.pt"), "--duration", "1", "--json"])
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["controller"] == "policy" and rc == (3 if summary["fell"] else 0)

    assert main(["train", "--algo", "ppo_lag", "--iterations", "1", "--out", str(out),
                 "--resume", str(out / "latest.pt")] + TINY) == 0
    resumed = torch.load(out / "latest.pt", weights_only=True)
    assert resumed["iter"] == 3 and (out / "model_0003.pt").is_file()
    assert [r["iteration"] for r in _rows(out / "metrics.csv")] == ["1", "2", "3"]
    assert (out / "config_resume_0002.json").is_file()
    # the resumed run continued from the saved weights, not from a fresh network
    assert not torch.equal(resumed["model_state_dict"]["std"], torch.ones(10))


def test_bad_arguments_are_reported(tmp_path, capsys):
    assert main(["train", "--envs", "0", "--out", str(tmp_path / "x")]) == 2
    assert "--envs" in capsys.readouterr().err
    assert main(["train", "--out", str(tmp_path / "x"), "--resume", str(tmp_path / "missing.pt")] + TINY) == 2


def test_choose_limit_takes_the_smallest_that_reaches_the_target():
    results = [{"energy_limit_j": 20.0, "normalized_episode_length": 0.5},
               {"energy_limit_j": 60.0, "normalized_episode_length": 0.92},
               {"energy_limit_j": 40.0, "normalized_episode_length": 0.89},
               {"energy_limit_j": 80.0, "normalized_episode_length": 0.99}]
    assert choose_limit(results, 0.9) == 60.0
    assert choose_limit(results, 0.995) is None


def test_train_search_through_the_process_pool(tmp_path):
    out = tmp_path / "search"
    assert main(["train-search", "--energy-limits", "20,60", "--iterations", "1", "--workers", "2",
                 "--out", str(out)] + TINY) == 0
    rows = _rows(out / "search.csv")
    assert [float(r["energy_limit_j"]) for r in rows] == [20.0, 60.0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["limits_j"] == [20.0, 60.0] and "chosen_limit_j" in summary
    for lim in ("20", "60"):
        assert (out / f"limit_{lim}J" / "latest.pt").is_file()


@pytest.mark.slow
def test_train_search_through_dask(tmp_path):
    pytest.importorskip("dask.distributed")
    out = tmp_path / "search"
    assert main(["train-search", "--energy-limits", "40,80", "--iterations", "1", "--workers", "2",
                 "--backend", "dask", "--out", str(out)] + TINY) == 0
    assert len(_rows(out / "search.csv")) == 2


def test_a_terminated_training_keeps_its_last_iteration(tmp_path):
    """SIGTERM (a scheduler's kill) still writes latest.pt, which loads as a policy."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "eco_mpc.cli", "train", "--algo", "ppo", "--envs", "4",
                             "--iterations", "100000", "--steps-per-env", "5", "--no-progress", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while time.time() < deadline and not list(out.glob("metrics.csv")):
        time.sleep(0.2)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err
    from rl_bridge.policies import load_policy

    assert load_policy(out / "latest.pt").action_dim == 10


def test_cli_algorithm_names_are_the_registry_names():
    from rl_bridge.algorithms.registry import ALGORITHMS
    from rl_bridge.train_cli import ALGO_NAMES

    assert set(ALGO_NAMES) == set(ALGORITHMS)


def test_train_from_an_initial_actor_with_a_critic_warmup(tmp_path, capsys):
    first = tmp_path / "student"
    assert main(["train", "--algo", "ppo", "--iterations", "1", "--out", str(first)] + TINY) == 0
    out = tmp_path / "finetune"
    assert main(["train", "--algo", "ppo_lag", "--iterations", "2", "--out", str(out), "--init-actor",
                 str(first / "latest.pt"), "--init-std", "0.2", "--critic-warmup", "1", "--bc-weight", "0.5",
                 "--bc-decay", "4"] + TINY) == 0
    start = torch.load(first / "latest.pt", weights_only=True)["model_state_dict"]
    ckpt = torch.load(out / "latest.pt", weights_only=True)
    # the cloning reference is the initial actor, stored for a resume
    assert torch.equal(ckpt["warm_start"]["reference"]["0.weight"], start["actor.0.weight"])
    rows = _rows(out / "metrics.csv")
    assert [r["critic_only"] for r in rows] == ["1", "0"]
    assert [float(r["bc_weight"]) for r in rows] == [0.0, 0.5]
    assert float(rows[0]["action_std"]) == pytest.approx(0.2)
    config = json.loads((out / "config.json").read_text())
    assert config["runner"]["init_actor"] == str(first / "latest.pt")
    assert config["variant"]["config"]["warm_start"] == {"critic_warmup_iterations": 1, "bc_weight": 0.5,
                                                         "bc_decay_iterations": 4}
    capsys.readouterr()
    # the shipped student's actor is 512/256/128: the error names the flag that would fit it
    assert main(["train", "--out", str(tmp_path / "x"), "--init-actor", "bc"] + TINY) == 2
    assert "--actor-hidden 512,256,128" in capsys.readouterr().err
    assert main(["train", "--out", str(tmp_path / "x"), "--init-actor", str(tmp_path / "none.pt")] + TINY) == 2
    assert "--init-actor" in capsys.readouterr().err
    assert main(["train", "--out", str(tmp_path / "x"), "--critic-warmup", "-1"] + TINY) == 2
    assert "critic_warmup_iterations" in capsys.readouterr().err
