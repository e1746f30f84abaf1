"""The documented Python API and the notebook-style example (run as the test suite's CI runs it)."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import torch

ROOT = Path(__file__).resolve().parents[1]


def test_public_names_resolve():
    import eco_mpc
    import rl_bridge

    for name in ("Simulator", "SimConfig", "ActuatorCommand", "ActuatorConfig", "ActuatorInterface", "run_controller",
                 "CommandEvent", "RunResult", "make_controller", "start_pose", "Controller", "EnergyMeter",
                 "run_energy_bench", "run_push_sweep", "build_config", "ConfigError"):
        assert name in eco_mpc.__all__ and getattr(eco_mpc, name) is not None, name
    for name in ("load_policy", "export_policy", "export_onnx", "export_torchscript", "policy_info"):
        assert getattr(rl_bridge, name) is not None, name
    assert eco_mpc.__version__ == "0.1.0"


def test_a_walk_is_three_lines_and_starts_from_the_controllers_pose(tmp_path):
    from eco_mpc import CommandEvent, make_controller, run_controller
    from models import bruce_data as bd
    from rl_bridge.networks import ActorCritic

    result = run_controller(make_controller("stand"), 0.2, commands=[CommandEvent(0.0, vx=0.0)])
    assert not result.summary["fell"]

    torch.manual_seed(0)
    torch.save({"model_state_dict": ActorCritic(600, 195, 10, actor_hidden=(16,), critic_hidden=(16,)).state_dict()},
               tmp_path / "p.pt")
    policy = make_controller(f"policy:{tmp_path / 'p.pt'}")
    result = run_controller(policy, 0.01)
    # no pose given: the run starts from the policy's training pose, not the vendor stance
    q0 = result.trajectory["q"][0]
    assert np.abs(q0[10:] - bd.POSES["eco_default"][10:]).max() < 0.01
    assert np.abs(q0[:10] - bd.POSES["eco_default"][:10]).max() < 0.05
    assert np.abs(q0[:10] - bd.POSES["vendor_stance"][:10]).max() > 0.2


def test_the_example_runs(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "walk_and_compare.py"), "--quick", "--out",
                        str(tmp_path)], capture_output=True, text=True, timeout=600, env=env, cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    for words in ("MPC walker: fell False", "refused as expected", "policy (", "polar plot"):
        assert words in p.stdout, words
    assert (tmp_path / "walk" / "trajectory.npz").is_file() and (tmp_path / "energy" / "energy.csv").is_file()
    assert (tmp_path / "push" / "push_polar.png").is_file()
