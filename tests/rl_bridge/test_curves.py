"""`eco-mpc train-curves`: joined metrics by iteration, the PNG, and named errors."""

import csv

import numpy as np
import pytest

from eco_mpc.cli import main
from rl_bridge.runners.curves import load_metrics

COLUMNS = ["iteration", "mean_reward", "episode_length", "normalized_episode_length", "J/energy", "limit/energy",
           "J/mirror", "limit/mirror", "lambda/energy", "lambda/mirror", "mean_power_w", "kl"]


def _write(path, iters, reward_offset):
    path.mkdir(parents=True)
    with open(path / "metrics.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for i in iters:
            w.writerow([i, reward_offset + 0.001 * i, 50 + i, (50 + i) / 2400, 0.2 / i, 0.025, 0.07, 0.05,
                        0.001 * i, "", 20.0 / i, 0.01])


def test_runs_are_joined_by_iteration_and_plotted(tmp_path, capsys):
    _write(tmp_path / "a", range(1, 31), 0.0)
    _write(tmp_path / "b", range(21, 61), 1.0)  # a resumption that re-ran 21..30
    m = load_metrics([tmp_path / "a", tmp_path / "b"])
    assert list(m["iteration"]) == list(range(1, 61))
    assert m["mean_reward"][19] == pytest.approx(0.020) and m["mean_reward"][20] == pytest.approx(1.021)
    assert np.isnan(m["lambda/mirror"]).all()
    out = tmp_path / "curves.png"
    assert main(["train-curves", str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(out)]) == 0
    assert out.stat().st_size > 20_000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "iteration 60" in capsys.readouterr().out


def test_bad_inputs_are_named(tmp_path, capsys):
    assert main(["train-curves", str(tmp_path / "none"), "--out", str(tmp_path / "x.png")]) == 2
    assert "no metrics.csv" in capsys.readouterr().err
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "metrics.csv").write_text("a,b\n1,2\n")
    assert main(["train-curves", str(tmp_path / "bad"), "--out", str(tmp_path / "x.png")]) == 2
    assert "not a training metrics file" in capsys.readouterr().err
