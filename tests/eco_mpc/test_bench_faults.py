"""`eco-mpc bench faults`: the matrix layouts, each cell's configs, and a small matrix end to end
(rows, report, heat maps, resume)."""

import pytest

from eco_mpc.bench.cases import BenchSetup
from eco_mpc.bench.faults import (COLUMNS, DEFAULT_AXES, DEFAULT_CELLS, VOLATILE_COLUMNS, cell_label, cell_setup,
                                  one_at_a_time, product, run_fault_bench)
from eco_mpc.bench.plant import configs
from eco_mpc.bench.results import SettingsDiffer, read_csv

CONTROLLERS = ["stand", "py:eco_mpc.bench.probes:raising"]
CELLS = one_at_a_time({"friction": (0.3,), "payload_kg": (1.0,), "slope_deg": (2.0,)})
MATRIX = dict(controllers=CONTROLLERS, cells=CELLS, seeds=[0, 1], speed=0.1, duration_s=0.4, settle_s=0.1,
              progress=False)


def stable_rows(path):
    return [{k: v for k, v in r.items() if k not in VOLATILE_COLUMNS} for r in read_csv(path)]


def test_layouts():
    cells = one_at_a_time({"friction": (0.2, 0.5), "delay_s": (0.01,)}, [(("friction", 0.2), ("speed", 0.2))])
    assert [cell_label(c) for c in cells] == ["nominal", "friction=0.2", "friction=0.5", "delay_s=0.01",
                                              "friction=0.2, speed=0.2"]
    grid = product({"friction": (0.2, 0.5), "payload_kg": (0.5, 1.0)})
    assert len(grid) == 5 and grid[0] == () and (("friction", 0.5), ("payload_kg", 1.0)) in grid
    default = one_at_a_time(DEFAULT_AXES, DEFAULT_CELLS)
    assert len(default) == 1 + sum(len(v) for v in DEFAULT_AXES.values()) + len(DEFAULT_CELLS)
    with pytest.raises(ValueError, match="unknown fault axis 'frictio'"):
        one_at_a_time({"frictio": (0.2,)})
    with pytest.raises(ValueError, match="twice"):
        one_at_a_time({}, [(("friction", 0.2), ("friction", 0.3))])


def test_each_cell_sets_its_config_fields():
    base = BenchSetup(sim={"sensors": {"model": "ideal"}}, actuator={"delay_s": 0.002})
    setup, speed = cell_setup(base, (("slope_roll_deg", 3.0), ("joint_pos_noise", 0.03), ("motor_strength", 0.8),
                                     ("speed", -0.15), ("link_mass_error", 0.1)), 0.1, seed=7)
    sim, actuator = configs(setup)
    assert speed == -0.15
    assert (sim.floor_slope_deg, sim.floor_slope_axis, sim.link_mass_error, sim.fault_seed) == (3.0, "roll", 0.1, 7)
    assert sim.sensors.joint_pos_noise == 0.03 and sim.sensors.model == "ideal"
    assert actuator == {"delay_s": 0.002, "motor_strength": 0.8}
    assert base.sim == {"sensors": {"model": "ideal"}}  # the sweep's own setup is left alone
    dotted, _ = cell_setup(BenchSetup(), (("sim.sensors.acc_bias_std", 0.2),), 0.1, 0)
    assert configs(dotted)[0].sensors.acc_bias_std == 0.2


@pytest.fixture(scope="module")
def matrix(tmp_path_factory):
    out = tmp_path_factory.mktemp("faults")
    run_fault_bench(out_dir=out, workers=1, **MATRIX)
    return out


def test_rows_report_and_heat_maps(matrix):
    rows = read_csv(matrix / "faults.csv")
    assert list(rows[0]) == COLUMNS and len(rows) == 2 * len(CELLS) * 2
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) == len(CELLS) * 2 and all(r["controller"] == "stand" for r in ok)
    assert all(r["survived"] == "true" and float(r["mech_power_w"]) >= 0 for r in ok)
    heavy = [r for r in ok if r["cell"] == "payload_kg=1"]
    assert all(abs(float(r["mass_kg"]) - 5.4497) < 1e-3 and '"payload_kg":1.0' in r["sim_config"] for r in heavy)
    speed_err = {r["cell"]: float(r["speed_error_mps"]) for r in ok if r["seed"] == "0"}
    assert speed_err["nominal"] == pytest.approx(-0.1, abs=0.05)  # standing still under a 0.1 m/s command
    failed = [r for r in rows if r["status"] != "ok"]
    assert all("raised on purpose" in r["error"] for r in failed)
    md = (matrix / "faults.md").read_text()
    assert "| cell | stand survived | stand speed error (m/s) | stand power (W) |" in md
    assert "| friction=0.3 | 2/2 |" in md and "raised on purpose" in md
    for key in ("survival", "speed_error", "power"):
        png = matrix / f"faults_{key}.png"
        assert png.exists() and png.stat().st_size > 10_000


def test_resume_runs_nothing_again(matrix, tmp_path):
    journal = (matrix / "faults.jsonl").read_text()
    run_fault_bench(out_dir=matrix, workers=1, resume=True, report=False, **MATRIX)
    assert (matrix / "faults.jsonl").read_text() == journal
    run_fault_bench(out_dir=tmp_path, workers=2, report=False, **MATRIX)
    assert stable_rows(tmp_path / "faults.csv") == stable_rows(matrix / "faults.csv")
    with pytest.raises(SettingsDiffer, match="duration_s: stored 0.4, now 0.5"):
        run_fault_bench(out_dir=matrix, workers=1, resume=True, report=False, **{**MATRIX, "duration_s": 0.5})


@pytest.mark.parametrize("argv, names", [
    (["--axis", "frictio=0.2"], ["--axis", "unknown fault axis 'frictio'"]),
    (["--axis", "friction=a,b"], ["--axis", "comma-separated numbers"]),
    (["--axis", "friction=0.001"], ["friction=0.001", "floor_friction"]),
    (["--cell", "friction"], ["--cell", "NAME=V"]),
    (["--product"], ["--product needs --axis"]),
    (["--settle", "5", "--duration", "2"], ["--settle"]),
])
def test_cli_refuses_bad_matrices(argv, names, tmp_path, cli_exit):
    rc, err = cli_exit("bench", "faults", "--controllers", "stand", "--out", str(tmp_path), "--no-progress", *argv)
    assert rc == 2
    for name in names:
        assert name in err
