"""Bench settings checked before any case runs, resumes that refuse other settings, and journals that
say how many lines they skipped."""

import json
import time

import pytest

from eco_mpc.bench.push_sweep import run_push_sweep
from eco_mpc.bench.results import ResultStore, SettingsDiffer, read_csv
from eco_mpc.cli import main

FAST = dict(speed=0.0, settle_s=0.3, max_wait_s=0.3, survive_s=0.5, progress=False, n_directions=1,
            durations=[0.1], timings=["double_stance"])


@pytest.mark.parametrize("argv, words", [
    (["push", "--max-force", "0"], ["--max-force", "positive"]),
    (["push", "--resolution", "0"], ["--resolution", "(0, max_force_n=200 N]"]),
    (["push", "--speed", "3"], ["--speed 3", "[-0.3, 0.3]"]),
    (["push", "--durations", "5"], ["push duration 5", "(0, 2]"]),
    (["push", "--phases", "120"], ["--phases"]),
    (["energy", "--speeds", "0.1,5"], ["--speeds 5", "[-0.3, 0.3]"]),
    (["energy", "--duration", "0"], ["--duration"]),
    (["energy", "--runs", "0"], ["--runs"]),
])
def test_bad_settings_exit_2_before_any_case(argv, words, tmp_path, capsys):
    kind = argv[0]
    base = ["bench", kind, "--controller" if kind == "push" else "--controllers", "stand", "--workers", "1",
            "--no-progress", "--out", str(tmp_path / "out")]
    t0 = time.perf_counter()
    assert main(base + argv[1:]) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, (w, err)
    assert time.perf_counter() - t0 < 10 and not (tmp_path / "out").exists()


def test_out_that_is_a_file_is_refused(tmp_path, capsys):
    f = tmp_path / "f"
    f.write_text("")
    assert main(["bench", "energy", "--controllers", "stand", "--out", str(f), "--no-progress"]) == 2
    assert "is a file" in capsys.readouterr().err


def test_resume_refuses_other_settings_and_names_them(tmp_path, capsys):
    out = tmp_path / "push"
    run_push_sweep("stand", out, max_force_n=24.0, **FAST)
    stored = json.loads((out / "push_settings.json").read_text())
    assert stored["max_force_n"] == 24.0 and stored["controller"] == "stand"
    with pytest.raises(SettingsDiffer, match=r"max_force_n: stored 24.0, now 16.0.*survive_s: stored 0.5, now 1.0"):
        run_push_sweep("stand", out, max_force_n=16.0, resume=True, **{**FAST, "survive_s": 1.0})
    assert len(read_csv(out / "push.csv")) == 1  # nothing mixed in
    rc = main(["bench", "push", "--controller", "stand", "--directions", "1", "--durations", "0.1", "--timings",
               "double_stance", "--speed", "0", "--settle", "0.3", "--max-wait", "0.3", "--survive", "0.5",
               "--max-force", "30", "--resume", "--workers", "1", "--no-progress", "--out", str(out)])
    assert rc == 2 and "max_force_n: stored 24.0, now 30.0" in capsys.readouterr().err
    # the same settings with more directions: a resume that adds cases
    store = run_push_sweep("stand", out, max_force_n=24.0, resume=True, **{**FAST, "n_directions": 2})
    assert len(store.sorted_rows()) == 2


def test_journal_reports_skipped_lines(tmp_path, capsys):
    cols = ["case_id", "status"]
    store = ResultStore(tmp_path, "r", cols, sort_key=lambda r: r["case_id"], settings={"a": 1})
    for k in range(3):
        store.add({"case_id": f"c{k}", "status": "ok"})
    with open(tmp_path / "r.jsonl", "a") as f:
        f.write("{not json}\n")
        f.write('["a list"]\n')
        f.write('{"case_id": "c9", "sta')  # torn by a kill
    again = ResultStore(tmp_path, "r", cols, sort_key=lambda r: r["case_id"], resume=True, settings={"a": 1})
    assert sorted(again.rows) == ["c0", "c1", "c2"] and again.skipped_lines == 3
    err = capsys.readouterr().err
    assert "skipped 3 unreadable line(s)" in err and "3 cases read" in err
