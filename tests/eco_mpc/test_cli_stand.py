"""`eco-mpc stand` end to end, as a user runs it."""

import json
import subprocess
import sys

import numpy as np


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "eco_mpc.cli", *args], capture_output=True, text=True,
                          timeout=300)


def test_stand_ten_seconds_json_and_files(tmp_path):
    out = tmp_path / "run"
    p = run_cli("stand", "--duration", "10", "--seed", "0", "--json", "--out", str(out))
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout.strip().splitlines()[-1])
    for key in ("controller", "duration_s", "fell", "mech_power_w", "positive_power_w", "motor_power_w",
                "base_height_m", "sim_time_s", "wall_time_s", "real_time_factor", "mass_kg", "seed", "versions"):
        assert key in summary, key
    assert summary["fell"] is False
    assert summary["sim_time_s"] >= 9.999
    assert abs(summary["mass_kg"] - 4.4497) < 1e-3
    assert {"mujoco", "pinocchio", "numpy"} <= set(summary["versions"])
    saved = json.loads((out / "summary.json").read_text())
    assert saved["seed"] == 0 and saved["fell"] is False
    traj = np.load(out / "trajectory.npz")
    assert traj["q"].shape == (10000, 16)


def test_bad_override_is_a_clear_error():
    p = run_cli("stand", "--duration", "1", "--set", "actuator.delay_s=2")
    assert p.returncode == 2
    assert "delay_s" in p.stderr
