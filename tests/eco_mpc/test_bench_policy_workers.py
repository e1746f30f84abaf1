"""Parallel benches with learned policies in every format: the pool never forks a process that has
loaded torch (the deadlock of issue 11), and each policy runs on one inference thread."""

import json
import os
import signal
import subprocess
import sys

import pytest
import torch

from eco_mpc.bench.executor import pool_context
from eco_mpc.bench.results import read_csv
from rl_bridge.exporters import export_torchscript
from rl_bridge.networks import ActorCritic


@pytest.fixture(scope="module")
def policies(tmp_path_factory):
    """An ECO-size checkpoint as the trainer's network saves it (the size that hung), and its
    TorchScript export."""
    d = tmp_path_factory.mktemp("policies")
    torch.manual_seed(0)
    net = ActorCritic(600, 195, 10, num_costs=2)
    torch.save({"model_state_dict": net.state_dict(), "iter": 0}, d / "latest.pt")
    export_torchscript(d / "latest.pt", d / "policy.jit")
    return d


def cli(*args, timeout=240):
    """The CLI in its own session; on a timeout the whole session (pool workers too) is killed."""
    proc = subprocess.Popen([sys.executable, "-m", "eco_mpc.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"eco-mpc {' '.join(args[:2])} hung for {timeout} s")
    return proc.returncode, out, err


def test_pool_never_forks():
    assert pool_context().get_start_method() in ("forkserver", "spawn")


def test_energy_bench_with_policies_and_two_workers_finishes(policies, tmp_path):
    out = tmp_path / "energy"
    specs = f"mpc,policy:{policies / 'latest.pt'},policy:{policies / 'policy.jit'}"
    rc, stdout, err = cli("bench", "energy", "--controllers", specs, "--speeds", "0.1", "--runs", "1",
                          "--duration", "0.6", "--settle", "0.2", "--workers", "2", "--no-progress", "--out", str(out))
    assert rc == 0, err
    rows = {r["controller"]: r for r in read_csv(out / "energy.csv")}
    assert len(rows) == 3 and all(r["status"] == "ok" for r in rows.values()), rows
    runtimes = {json.loads(r["controller_config"])["policy"]["runtime"] for c, r in rows.items() if c != "mpc"}
    assert runtimes <= {"torch", "onnxruntime"}
    assert (out / "energy_vs_speed.png").is_file()


def test_push_sweep_with_a_policy_and_two_workers_finishes(policies, tmp_path):
    rc, _, err = cli("bench", "push", "--controller", f"policy:{policies / 'latest.pt'}", "--directions", "2",
                     "--durations", "0.1", "--timings", "double_stance", "--speed", "0", "--settle", "0.2",
                     "--max-wait", "0.2", "--survive", "0.3", "--max-force", "16", "--workers", "2",
                     "--no-progress", "--out", str(tmp_path / "push"))
    assert rc == 0, err
    rows = read_csv(tmp_path / "push" / "push.csv")
    assert len(rows) == 2  # an untrained policy falls without a push: recorded, not hung


def test_a_loaded_policy_runs_on_one_torch_thread(policies):
    from rl_bridge.policies import load_policy

    torch.set_num_threads(2)
    load_policy(policies / "policy.jit")
    assert torch.get_num_threads() == 1
