"""The plots people read: every run with a spread band and falls marked, power and CoT against
speed one line per controller, the polar plot's LIP bound and title, smoothing of short training runs."""

import numpy as np
import pytest

import eco_mpc.bench.plots as plots
from eco_mpc.bench.energy_bench import run_energy_bench
from eco_mpc.bench.results import read_csv


@pytest.fixture()
def figures(monkeypatch):
    """The figures the plot functions save (they stay inspectable after being closed)."""
    saved = {}
    original = plots._save

    def keep(fig, path):
        saved[path.name] = fig
        return original(fig, path)

    monkeypatch.setattr(plots, "_save", keep)
    return saved


def test_energy_plots_show_every_run_a_band_and_the_falls(tmp_path, figures):
    controllers = ["stand", "py:eco_mpc.bench.probes:stand_and_sway"]
    run_energy_bench(controllers, [0.0, 0.1], 3, 0.4, 0.1, tmp_path, progress=False)
    rows = read_csv(tmp_path / "energy.csv")
    assert all(r["series"] and (tmp_path / r["series"]).is_file() for r in rows)
    fig = figures["energy_0.10mps.png"]
    power = fig.axes[0]
    labels = [line.get_label() for line in power.lines]
    assert "stand (3 runs)" in labels and any(lab.startswith("py:eco_mpc") for lab in labels)
    assert len(power.collections) == 2  # one +-1 std band per controller
    assert sum(1 for line in power.lines if line.get_alpha() == 0.35) == 6  # every run drawn
    speed_fig = figures["energy_vs_speed.png"]
    assert [ax.get_ylabel() for ax in speed_fig.axes] == ["achieved speed (m/s)", "mech. power (W)", "CoT"]
    curves = {c.get_label(): c.lines[0] for c in speed_fig.axes[1].containers}
    assert sorted(curves) == sorted(controllers) and all(len(line.get_xdata()) == 2 for line in curves.values())


def test_falls_are_marked(tmp_path, figures):
    rows = []
    for run, fell in ((0, False), (1, True)):
        t = np.arange(0.005, 1.0 if not fell else 0.5, 0.01)
        series = {"t": t, "p_mech": np.ones_like(t), "q_knee_l": t, "tau_knee_l": t, "base_z": 0.4 + 0 * t}
        (tmp_path / "series").mkdir(exist_ok=True)
        np.savez(tmp_path / "series" / f"{run}.npz", **series)
        rows.append({"status": "ok", "controller": "c", "speed_cmd": 0.1, "run": run, "settle_s": 0.2,
                     "fell": fell, "series": f"series/{run}.npz", "mech_power_w": 1.0, "mean_speed_mps": 0.1,
                     "cot": 1.0})
    plots.energy_plots(rows, tmp_path)
    ax = figures["energy_0.10mps.png"].axes[0]
    marks = [line for line in ax.lines if line.get_marker() == "x"]
    assert len(marks) == 1 and marks[0].get_xdata()[0] == pytest.approx(0.495)
    assert "c (2 runs, 1 fell)" in [line.get_label() for line in ax.lines]
    plots.energy_speed_plot(rows, tmp_path / "energy_vs_speed.png")
    texts = [t.get_text() for t in figures["energy_vs_speed.png"].axes[1].texts]
    assert texts == ["1 fell"]


def test_polar_plot_draws_the_lip_bound_with_one_direction_and_names_the_case(tmp_path, figures):
    summary = [{"direction_deg": 0.0, "duration_s": 0.1, "phase": 0.0, "min_force_n": 15.0, "lip_force_n": 33.7}]
    plots.push_polar_plot(summary, tmp_path / "push_polar.png", controller="mpc", timings=["left", "right"])
    fig = figures["push_polar.png"]
    lip = [line for line in fig.axes[0].lines if line.get_label().startswith("LIP bound")]
    assert len(lip) == 1 and lip[0].get_marker() == "D" and list(lip[0].get_ydata()) == [33.7]
    title = fig._suptitle.get_text()
    assert "mpc" in title and "100 ms" in title and "left, right" in title


def test_moving_mean_smooths_series_shorter_than_the_window():
    x = np.array([0.0, 10.0, 0.0, 10.0])
    np.testing.assert_allclose(plots.moving_mean(x, 10), [0.0, 5.0, 10 / 3, 5.0])
    np.testing.assert_allclose(plots.moving_mean(x, 2, centred=True), [0.0, 5.0, 5.0, 5.0])
    np.testing.assert_allclose(plots.moving_mean(x, 1), x)


def test_train_curves_smooth_short_runs(tmp_path):
    from rl_bridge.runners.curves import _smooth

    noisy = np.array([0.0, 1.0, 0.0, 1.0, 0.0, np.nan])
    smooth = _smooth(noisy, 10)
    assert np.isnan(smooth[-1]) and np.ptp(smooth[1:5]) < np.ptp(noisy[1:5])
