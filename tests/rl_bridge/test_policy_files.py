"""Policy files as a user hands them over: damaged, the wrong kind, a run directory; the runtime
choice (torch or onnxruntime, the same actions within 1e-5); `policy export`; `train --resume` refusals."""

import numpy as np
import pytest
import torch

from eco_mpc.cli import main
from rl_bridge.exporters import export_onnx, export_torchscript
from rl_bridge.networks import ActorCritic
from rl_bridge.policies import RUNTIME_ATOL, CheckpointPolicy, detect_format, load_policy

TINY = ["--envs", "2", "--steps-per-env", "4", "--actor-hidden", "16,16", "--critic-hidden", "16",
        "--no-progress", "--physics-threads", "1", "--iterations", "1"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("files")
    torch.manual_seed(0)
    torch.save({"model_state_dict": ActorCritic(600, 195, 10, actor_hidden=(64, 32), critic_hidden=(32,)).state_dict()},
               d / "policy.pt")
    raw = (d / "policy.pt").read_bytes()
    (d / "truncated.pt").write_bytes(raw[: len(raw) // 2])
    (d / "notes.pt").write_text("not a policy\n")
    (d / "empty.pt").write_bytes(b"")
    export_onnx(d / "policy.pt", d / "policy.onnx")
    export_torchscript(d / "policy.pt", d / "policy.jit")
    return d


def test_damaged_and_wrong_files_are_named(files, tmp_path):
    with pytest.raises(ValueError, match="truncated or damaged"):
        load_policy(files / "truncated.pt")
    with pytest.raises(ValueError, match="unknown policy format"):
        load_policy(files / "notes.pt")
    with pytest.raises(ValueError, match="empty"):
        detect_format(files / "empty.pt")
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "latest.pt").write_bytes((files / "policy.pt").read_bytes())
    with pytest.raises(IsADirectoryError, match=r"is a directory.*e\.g\. .*latest\.pt"):
        load_policy(run_dir)


def test_cli_names_the_file_and_what_was_expected(files, capsys):
    for path, words in ((files / "truncated.pt", "truncated"), (files, "is a directory"),
                        (files / "notes.pt", "unknown policy format")):
        rc = main(["walk", "--controller", "policy", "--policy", str(path), "--duration", "0.1"])
        err = capsys.readouterr().err
        assert rc == 2 and words in err and str(path) in err and "Traceback" not in err


def test_runtimes_give_the_same_actions(files):
    obs = np.random.default_rng(3).uniform(-5, 5, (32, 600))
    ref = CheckpointPolicy(files / "policy.pt", runtime="torch")
    ort = CheckpointPolicy(files / "policy.pt", runtime="onnxruntime")
    auto = load_policy(files / "policy.pt")
    assert (ref.runtime, ort.runtime) == ("torch", "onnxruntime") and auto.runtime in ("torch", "onnxruntime")
    assert auto.metadata["runtime"] == auto.runtime and auto.metadata["runtime_max_diff"] <= RUNTIME_ATOL
    np.testing.assert_allclose(ort(obs), ref(obs), atol=RUNTIME_ATOL, rtol=0)
    np.testing.assert_allclose(auto(obs), ref(obs), atol=RUNTIME_ATOL, rtol=0)
    assert load_policy(files / "policy.pt").runtime == auto.runtime  # one choice per file and process
    with pytest.raises(ValueError, match="TorchScript file runs on torch only"):
        load_policy(files / "policy.jit", runtime="onnxruntime")
    with pytest.raises(ValueError, match="unknown policy runtime"):
        load_policy(files / "policy.pt", runtime="tensorrt")


def test_policy_export_command_checks_the_actions(files, tmp_path, capsys):
    for fmt, name in (("onnx", "p.onnx"), ("torchscript", "p.jit")):
        out = tmp_path / name
        assert main(["policy", "export", str(files / "policy.pt"), "--format", fmt, "--out", str(out)]) == 0
        assert "within" in capsys.readouterr().out
        obs = np.random.default_rng(0).uniform(-5, 5, (8, 600))
        np.testing.assert_allclose(load_policy(out)(obs), load_policy(files / "policy.pt", runtime="torch")(obs),
                                   atol=1e-5, rtol=0)
    again = ["policy", "export", str(files / "policy.pt"), "--format", "onnx", "--out", str(tmp_path / "p.onnx")]
    assert main(again) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert main(["policy", "export", str(files / "policy.onnx"), "--format", "torchscript",
                 "--out", str(tmp_path / "q.jit")]) == 2
    assert "an ONNX file" in capsys.readouterr().err
    assert main(["policy", "export", str(files / "policy.pt"), "--format", "onnx", "--out", str(tmp_path)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_train_resume_refuses_what_it_cannot_continue(files, tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["train", "--out", str(run)] + TINY) == 0
    capsys.readouterr()
    cases = ((files / "truncated.pt", "truncated or damaged"), (files / "policy.onnx", "is an ONNX file"),
             (files / "policy.jit", "is a TorchScript file"), (files / "notes.pt", "unknown policy format"),
             (files / "policy.pt", "not a training checkpoint"))
    for path, words in cases:
        rc = main(["train", "--out", str(run), "--resume", str(path)] + TINY)
        err = capsys.readouterr().err
        assert rc == 2 and words in err and "Traceback" not in err, (path, err)
    rc = main(["train", "--out", str(run), "--resume", str(run / "latest.pt")] + TINY[:4] + ["--actor-hidden", "32"]
              + TINY[6:])
    err = capsys.readouterr().err
    assert rc == 2 and "[600, 16, 16, 10]" in err and "--actor-hidden 16,16" in err
    rc = main(["train", "--out", str(run), "--resume", str(run / "latest.pt"), "--algo", "ppo"] + TINY)
    assert rc == 2 and "--algo ppo_lag" in capsys.readouterr().err
    # an earlier run is not overwritten without --overwrite (nor by --resume of another run)
    assert main(["train", "--out", str(run)] + TINY) == 2
    assert "already holds a run" in capsys.readouterr().err
