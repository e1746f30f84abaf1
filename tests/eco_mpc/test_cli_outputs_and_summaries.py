"""Nothing lost (--out checked before the run, earlier runs kept unless --overwrite), exit codes that
say whether the robot fell, readable summaries, joint names in the trajectory, --version, and library
output kept off the JSON line."""

import json
import os
import time

import numpy as np
import pytest

from eco_mpc.cli import EXIT_FELL, main
from eco_mpc.report import command_tracking, library_output_to_stderr, summary_lines
from models.bruce_data import JOINT_NAMES


def run(argv, capsys):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_out_is_checked_before_the_run(tmp_path, capsys):
    a_file = tmp_path / "file"
    a_file.write_text("x")
    t0 = time.perf_counter()
    rc, out, err = run(["walk", "--duration", "5", "--out", str(a_file)], capsys)
    assert rc == 2 and "is a file" in err and str(a_file) in err
    assert "mean_speed" not in out and time.perf_counter() - t0 < 5  # refused, not simulated
    run_dir = tmp_path / "run"
    assert main(["stand", "--duration", "0.05", "--out", str(run_dir)]) == 0
    before = (run_dir / "summary.json").read_text()
    rc, _, err = run(["stand", "--duration", "0.1", "--out", str(run_dir)], capsys)
    assert rc == 2 and "already holds a run" in err and "--overwrite" in err
    assert (run_dir / "summary.json").read_text() == before
    assert main(["stand", "--duration", "0.1", "--out", str(run_dir), "--overwrite"]) == 0
    assert json.loads((run_dir / "summary.json").read_text())["duration_s"] == 0.1
    traj = np.load(run_dir / "trajectory.npz")
    assert tuple(traj["joint_names"]) == JOINT_NAMES and traj["q"].shape[1] == len(JOINT_NAMES)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes anywhere")
def test_unwritable_out_is_refused(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    rc, _, err = run(["stand", "--duration", "0.05", "--out", str(locked / "run")], capsys)
    assert rc == 2 and "not writable" in err


def test_stand_exits_3_when_the_robot_fell(tmp_path, capsys):
    rc, out, err = run(["stand", "--duration", "2", "--json", "--out", str(tmp_path / "limp"),
                        "--set", "controller.kp=[0,0,0,0,0]", "--set", "controller.kd=[0,0,0,0,0]"], capsys)
    summary = json.loads(out.strip().splitlines()[-1])
    assert rc == EXIT_FELL == 3 and summary["fell"] is True
    assert "fell" in err and "exit code 3" in err
    assert json.loads((tmp_path / "limp" / "summary.json").read_text())["fell"] is True


def test_walk_summary_reports_lateral_speed_yaw_rate_ticks_and_the_window_clamp(capsys):
    rc, out, _ = run(["walk", "--duration", "2", "--vy", "0.05", "--yaw-rate", "0.2", "--json"], capsys)
    assert rc == 0
    summary = json.loads(out.strip().splitlines()[-1])
    text = out
    assert "window_start_s           1 (clamped from 5 s to half of the 2 s run)" in text
    assert summary["window_clamped_from_s"] == 5.0 and summary["window_start_s"] == 1.0
    assert "mean_lateral_speed_mps" in text and "(commanded 0.05 m/s)" in text
    assert "mean_yaw_rate_radps" in text and "(commanded 0.2 rad/s)" in text
    assert 0.0 < summary["mean_lateral_speed_mps"] < 0.15 and 0.05 < summary["mean_yaw_rate_radps"] < 0.4
    tick = next(line for line in text.splitlines() if line.strip().startswith("wbc_tick_us"))
    assert " us" in tick and "median" in tick and "." not in tick.split("median")[1].split("us")[0]


def test_summary_lines_format():
    s = {"controller": "mpc", "fell": False, "duration_s": 2.0, "mean_speed_mps": 0.01, "cot": None,
         "controller_stats": {"wbc_tick_ms": {"n": 10, "median": 0.18535650002604598, "p99": 0.351, "max": 2.49446},
                              "inference_us_mean": 47.3},
         "command": {"vx": 0.0, "vy": 0.0, "yaw_rate": 0.0}}
    lines = "\n".join(summary_lines(s))
    assert "wbc_tick_us              median 185 us, p99 351 us, max 2494 us (10 ticks)" in lines
    assert "cot                      n/a (mean speed below 0.02 m/s)" in lines
    assert "policy_inference_us_mean 47" in lines
    assert "lateral" not in lines and "yaw_rate" not in lines  # not commanded, not shown


def test_command_tracking_on_a_synthetic_arc():
    t = np.arange(0, 2.0, 0.001)
    yaw = 0.3 * t
    traj = {"t": t, "base_quat": np.stack([np.cos(yaw / 2), 0 * t, 0 * t, np.sin(yaw / 2)], axis=1),
            "base_pos": np.stack([np.cumsum(-np.sin(yaw)) * 0.001 * 0.05, np.cumsum(np.cos(yaw)) * 0.001 * 0.05,
                                  0 * t], axis=1)}
    got = command_tracking(traj, 1.0)
    assert got == {"mean_yaw_rate_radps": pytest.approx(0.3, rel=1e-3)}


def test_version_names_the_package_and_key_dependencies(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("eco-mpc 0.1.0") and "mujoco" in out and "numpy" in out and "pinocchio" in out


def test_library_output_goes_to_stderr_and_the_json_line_stays_alone(tmp_path, capfd, monkeypatch):
    import rl_bridge.train_cli as train_cli

    def chatty_training(args):
        print("Module mujoco_warp._src.io 1a2b load on device 'cpu' took 3.21 ms  (cached)")
        os.write(1, b"a line printed by C code\n")
        return {"out": str(tmp_path / "r"), "iterations": 1}

    monkeypatch.setattr(train_cli, "run_training", chatty_training)
    assert main(["train", "--out", str(tmp_path / "r"), "--iterations", "1", "--envs", "2"]) == 0
    out, err = capfd.readouterr()
    assert out.strip().splitlines() == [json.dumps({"out": str(tmp_path / "r"), "iterations": 1})]
    assert "load on device" in err and "printed by C code" in err
    with library_output_to_stderr():
        print("inside")
    print("outside")
    out, err = capfd.readouterr()
    assert out == "outside\n" and err == "inside\n"
