"""Push sweep on real MuJoCo runs with the standing controller: bisection per case, failures recorded."""

import json

import numpy as np
import pytest

from eco_mpc.bench.cases import BenchSetup, PushCase
from eco_mpc.bench.push_sweep import run_probe, run_push_case, run_push_sweep
from eco_mpc.bench.results import read_csv

FAST = dict(speed=0.0, settle_s=0.3, max_wait_s=0.3, survive_s=0.5, progress=False)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("push")
    run_push_sweep("stand", out, n_directions=2, durations=[0.1], timings=["left", "double_stance"],
                   max_force_n=32.0, resolution_n=1.0, workers=2, **FAST)
    return out


def test_sweep_rows_bisection_and_failures(sweep):
    rows = read_csv(sweep / "push.csv")
    assert [(r["direction_deg"], r["timing"]) for r in rows] == [
        ("0.0", "double_stance"), ("0.0", "left"), ("180.0", "double_stance"), ("180.0", "left")]
    for r in rows:
        assert r["controller"] == "stand" and abs(float(r["mass_kg"]) - 4.4497) < 1e-3 and '"numpy"' in r["versions"]
        if r["timing"] == "left":  # standing never lifts a foot: failed with the reason, no crash
            assert r["status"] == "failed" and r["error"].startswith("no lift-off")
            continue
        assert r["status"] == "ok"
        f, fail = float(r["max_force_n"]), float(r["first_fail_n"])
        assert 0 < f < 32 and fail == f + 1
        assert float(r["impulse_ns"]) == pytest.approx(f * 0.1)
        probes = json.loads(r["probes"])
        assert [f, True] in probes and [fail, False] in probes and probes[0] == [0.0, True]
        assert r["side"] == "sagittal" and float(r["lip_impulse_ns"]) > 0
    md = (sweep / "push.md").read_text()
    assert "min F (N)" in md and "no lift-off" in md
    png = sweep / "push_polar.png"
    assert png.exists() and png.stat().st_size > 10_000


def test_replay_is_the_weakest_failing_push(sweep):
    rows = {r["direction_deg"]: r for r in read_csv(sweep / "push.csv") if r["status"] == "ok"}
    for deg, folder in (("0.0", "dir_000"), ("180.0", "dir_180")):
        replay = sweep / "replays" / folder
        meta = json.loads((replay / "replay.json").read_text())
        summary = json.loads((replay / "summary.json").read_text())
        assert meta["force_n"] == float(rows[deg]["first_fail_n"])
        assert summary["fell"] is True
        assert np.linalg.norm(summary["pushes"][0]["force"]) == pytest.approx(meta["force_n"])
        traj = np.load(replay / "trajectory.npz")
        assert np.max(np.linalg.norm(traj["push_force"], axis=1)) == pytest.approx(meta["force_n"])


def test_probe_survival_brackets_the_result(sweep):
    """The bisected force survives and one newton more falls, re-simulated from scratch."""
    row = next(r for r in read_csv(sweep / "push.csv") if r["status"] == "ok" and r["direction_deg"] == "0.0")
    case = PushCase("stand", 0.0, 0.1, "double_stance", 0.0, 0.0, 0, 0.3, 0.5, 32.0, 1.0, 0.3)
    assert case.id == row["case_id"]
    assert run_probe(case, float(row["max_force_n"])).survived
    outcome = run_probe(case, float(row["first_fail_n"]))
    assert not outcome.survived and outcome.reason.startswith("fell")


def test_failing_controllers_are_recorded(tmp_path):
    # limp joints: falls without any push
    limp = BenchSetup(controller_options={"kp": [0, 0, 0, 0, 0], "kd": [0, 0, 0, 0, 0]})
    case = PushCase("stand", 90.0, 0.1, "double_stance", 0.0, 0.0, 0, 0.3, 0.5, 32.0, 1.0, 0.3, limp)
    row = run_push_case(case)["row"]
    assert row["status"] == "failed" and row["error"].startswith("falls without a push")
    # a controller that raises: the sweep records it and finishes
    store = run_push_sweep("py:eco_mpc.bench.probes:raising", tmp_path, n_directions=1, durations=[0.1],
                           timings=["double_stance"], max_force_n=32.0, **FAST)
    (only,) = store.sorted_rows()
    assert only["status"] == "failed" and "raised on purpose" in only["error"]
    assert (tmp_path / "push.md").exists()
