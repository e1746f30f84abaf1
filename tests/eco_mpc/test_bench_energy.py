"""Energy bench end to end on real MuJoCo runs: determinism, pool vs in-process vs Dask, failures, reports."""

import pytest

from eco_mpc.bench.energy_bench import COLUMNS, VOLATILE_COLUMNS, run_energy_bench
from eco_mpc.bench.results import read_csv

CONTROLLERS = ["stand", "py:eco_mpc.bench.probes:stand_and_sway", "py:eco_mpc.bench.probes:raising"]
GRID = dict(controllers=CONTROLLERS, speeds=[0.1], runs=2, duration_s=0.5, settle_s=0.3, progress=False)


def stable_rows(path):
    """CSV rows without the columns that depend on the machine's speed."""
    return [{k: v for k, v in r.items() if k not in VOLATILE_COLUMNS} for r in read_csv(path)]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("energy_ref")
    run_energy_bench(out_dir=out, workers=1, **GRID)
    return out


def test_rows_outputs_and_failures(reference):
    rows = read_csv(reference / "energy.csv")
    assert list(rows[0]) == COLUMNS
    assert len(rows) == 6
    assert [(r["controller"], r["run"]) for r in rows] == sorted((r["controller"], r["run"]) for r in rows)
    failed = [r for r in rows if r["status"] != "ok"]
    assert len(failed) == 2 and all(r["controller"].endswith(":raising") for r in failed)
    assert all("RuntimeError" in r["error"] and "raised on purpose" in r["error"] for r in failed)
    ok = [r for r in rows if r["status"] == "ok"]
    for r in ok:
        assert r["fell"] == "false"
        assert abs(float(r["mass_kg"]) - 4.4497) < 1e-3
        assert float(r["mech_power_w"]) >= 0 and float(r["electrical_power_w"]) >= float(r["joule_power_w"]) > 0
        assert '"mujoco"' in r["versions"] and r["controller_config"].startswith("{")
    # different seeds per run, the same seeds across controllers
    seeds = {(r["controller"], r["run"]): r["seed"] for r in rows}
    assert seeds[("stand", "0")] != seeds[("stand", "1")]
    assert seeds[("stand", "1")] == seeds[(CONTROLLERS[1], "1")]
    # swaying costs more than standing still
    power = {r["controller"]: float(r["mech_power_w"]) for r in ok if r["run"] == "0"}
    assert power[CONTROLLERS[1]] > power["stand"]
    md = (reference / "energy.md").read_text()
    assert "| controller | 0.1 m/s |" in md and "±" in md and "raised on purpose" in md
    png = reference / "energy_0.10mps.png"
    assert png.exists() and png.stat().st_size > 10_000
    assert sum(1 for r in rows if r["trajectory"]) == 2
    assert all((reference / r["trajectory"] / "trajectory.npz").exists() for r in rows if r["trajectory"])


def test_same_seed_same_results(reference, tmp_path):
    run_energy_bench(out_dir=tmp_path, workers=1, report=False, **GRID)
    assert stable_rows(tmp_path / "energy.csv") == stable_rows(reference / "energy.csv")


def test_local_pool_gives_the_same_rows(reference, tmp_path):
    run_energy_bench(out_dir=tmp_path, workers=2, report=False, **GRID)
    assert stable_rows(tmp_path / "energy.csv") == stable_rows(reference / "energy.csv")


def test_dask_local_cluster_gives_the_same_rows(reference, tmp_path):
    pytest.importorskip("dask.distributed")
    run_energy_bench(out_dir=tmp_path, workers=2, backend="dask", report=False, **GRID)
    assert stable_rows(tmp_path / "energy.csv") == stable_rows(reference / "energy.csv")


def test_dask_scheduler_address(tmp_path):
    """--scheduler ADDR: the cases go to a cluster that is already running (here a loopback one)."""
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
                                  processes=True) as cluster:
        run_energy_bench(["stand"], [0.1], 2, 0.3, 0.1, tmp_path, backend="dask", scheduler=cluster.scheduler_address,
                         progress=False, report=False)
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
    rows = read_csv(tmp_path / "energy.csv")
    assert [r["status"] for r in rows] == ["ok", "ok"] and rows[0]["seed"] != rows[1]["seed"]
