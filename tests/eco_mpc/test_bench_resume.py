"""Kill a running `eco-mpc bench energy` with SIGKILL, resume it, and get exactly the uninterrupted rows."""

import os
import signal
import subprocess
import sys
import time

import pytest

from eco_mpc.bench.energy_bench import VOLATILE_COLUMNS, run_energy_bench
from eco_mpc.bench.results import read_csv

CONTROLLERS = "stand,py:eco_mpc.bench.probes:stand_and_sway"
ARGS = ["--controllers", CONTROLLERS, "--speeds", "0.1,0.15", "--runs", "3", "--duration", "0.8",
        "--settle", "0.2", "--no-progress"]
N_CASES = 12


def cli(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "eco_mpc.cli", "bench", "energy", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def stable_rows(path):
    return [{k: v for k, v in r.items() if k not in VOLATILE_COLUMNS} for r in read_csv(path)]


def journal_lines(path):
    try:
        with open(path) as f:
            return sum(1 for line in f if line.endswith("\n"))
    except FileNotFoundError:
        return 0


def test_kill_then_resume_gives_the_uninterrupted_rows(tmp_path):
    out = tmp_path / "killed"
    proc = cli(*ARGS, "--out", str(out), "--workers", "2", start_new_session=True)
    deadline = time.time() + 120
    while journal_lines(out / "energy.jsonl") < 3 and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    if proc.poll() is not None:
        pytest.fail(f"the sweep ended before it could be killed: {proc.communicate()[1][-2000:]}")
    os.killpg(proc.pid, signal.SIGKILL)  # the CLI and its pool workers, all of this one session
    proc.wait(timeout=30)
    done_before = journal_lines(out / "energy.jsonl")
    assert 3 <= done_before < N_CASES
    # the CSV is always whole (rewritten atomically after each journal line): at most the row whose
    # journal line had just been written is missing from it
    partial = read_csv(out / "energy.csv")
    assert done_before - 1 <= len(partial) <= done_before
    assert all(r["versions"] and r["status"] == "ok" for r in partial)

    # without --resume an existing sweep is not overwritten by mistake
    again = cli(*ARGS, "--out", str(out), "--workers", "1")
    _, err = again.communicate(timeout=120)
    assert again.returncode == 2 and "--resume" in err

    resumed = cli(*ARGS, "--out", str(out), "--workers", "2", "--resume")
    _, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err
    assert journal_lines(out / "energy.jsonl") == N_CASES  # only the missing cases ran
    print(f"killed after {done_before} of {N_CASES} cases, resumed the other {N_CASES - done_before}")

    ref = tmp_path / "ref"
    run_energy_bench(CONTROLLERS.split(","), [0.1, 0.15], 3, 0.8, 0.2, ref, workers=1, progress=False,
                     report=False)
    assert stable_rows(out / "energy.csv") == stable_rows(ref / "energy.csv")
    assert (out / "energy.md").exists() and (out / "energy_0.15mps.png").exists()


def test_cli_rejects_bad_options(tmp_path):
    for args, message in ((["--scheduler", "tcp://127.0.0.1:1"], "--scheduler needs --backend dask"),
                          (["--speeds", "fast"], "--speeds"),
                          (["--set", "sim.sensors.gyro_noise=7"], "gyro_noise"),
                          (["--controllers", "warp"], "unknown controller")):
        p = cli("--controllers", "stand", "--runs", "1", "--duration", "0.1", "--settle", "0", "--workers", "1",
                "--out", str(tmp_path / "x"), "--no-progress", *args)
        _, err = p.communicate(timeout=120)
        assert p.returncode != 0 and message in err, (args, err)
