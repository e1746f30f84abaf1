"""`eco-mpc gait optimize | show | list`: progress and status lines, the plot, clear errors."""

import json

from eco_mpc.cli import main
from eco_mpc.gait_cli import EXIT_NOT_CONVERGED, gait_file_name
from planners.gait import Gait, LIBRARY_DIR


def test_optimize_prints_progress_and_status_and_writes_the_gait(tmp_path, capsys):
    # a few iterations on a coarse grid: not converged (exit 4), but the file and its provenance are there
    rc = main(["gait", "optimize", "--speed", "0.1", "--out", str(tmp_path), "--nodes", "4,1", "--max-iter", "3"])
    out = capsys.readouterr()
    assert rc == EXIT_NOT_CONVERGED
    assert "iteration    0: objective" in out.out and "IPOPT status: Maximum_Iterations_Exceeded" in out.out
    assert "did not converge" in out.err
    path = tmp_path / gait_file_name(0.1)
    d = json.loads(path.read_text())
    assert d["provenance"]["solver"]["status"] == "Maximum_Iterations_Exceeded"
    assert d["provenance"]["settings"]["n_single"] == 4 and "commit" in d["provenance"]
    # a second run refuses to overwrite
    assert main(["gait", "optimize", "--speed", "0.1", "--out", str(tmp_path), "--nodes", "4,1"]) == 2
    assert "--overwrite" in capsys.readouterr().err


def test_optimize_rejects_bad_settings(tmp_path, capsys):
    assert main(["gait", "optimize", "--speed", "0.9", "--out", str(tmp_path)]) == 2
    assert "speed" in capsys.readouterr().err
    assert main(["gait", "optimize", "--speed", "0.1", "--out", str(tmp_path), "--init", str(tmp_path / "x.json")]) == 2
    assert "no such gait file" in capsys.readouterr().err


def test_settings_overrides_are_read_and_checked(tmp_path, capsys):
    from eco_mpc.gait_cli import settings_overrides

    assert settings_overrides(["single_time=0.16,0.26", "clearance=0.02", "weights={torque_rate: 1e-6}"]) == {
        "single_time": (0.16, 0.26), "clearance": 0.02, "weights": {"torque_rate": 1e-6}}
    assert main(["gait", "optimize", "--speed", "0.1", "--out", str(tmp_path), "--set", "clearence=0.02"]) == 2
    assert "not a gait setting" in capsys.readouterr().err
    assert main(["gait", "optimize", "--speed", "0.1", "--out", str(tmp_path), "--set", "clearance=0.005"]) == 2
    assert "at least 0.01 m" in capsys.readouterr().err


def test_show_plots_a_stored_gait_and_checks_it(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path / "mpl"))
    png = tmp_path / "gait.png"
    assert main(["gait", "show", str(LIBRARY_DIR / gait_file_name(0.1)), "--out", str(png)]) == 0
    out = capsys.readouterr().out
    assert png.stat().st_size > 10_000
    assert "predicted_power_w" in out and "check dynamics" in out


def test_show_names_a_bad_file(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "eco-mpc-gait", "version": 1}))
    assert main(["gait", "show", str(bad), "--out", str(tmp_path / "x.png")]) == 2
    assert "missing" in capsys.readouterr().err


def test_list_tabulates_the_library(capsys):
    assert main(["gait", "list"]) == 0
    out = capsys.readouterr().out
    assert len(out.strip().splitlines()) == 1 + len(list(LIBRARY_DIR.glob("*.json")))
    assert Gait.load(LIBRARY_DIR / gait_file_name(0.25)).speed == 0.25
