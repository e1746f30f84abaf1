"""The MPC walker on the bench: it walks, stops, refuses bad commands, and matches its golden log."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from eco_mpc.registry import make_controller
from eco_mpc.runner import CommandEvent, run_controller
from eco_mpc.controllers.walker import MPCWalker, WalkerConfig

GOLDEN = Path(__file__).parent / "golden" / "walk_vx0.10_seed0.json"


def test_walks_at_the_commanded_speed():
    r = run_controller(make_controller("mpc"), 5.0, seed=1, commands=[CommandEvent(0.0, 0.15)],
                       window_start_s=2.5, record=False)
    s = r.summary
    assert s["fell"] is False
    assert s["mean_speed_mps"] == pytest.approx(0.15, rel=0.15)
    assert abs(s["lateral_drift_m"]) < 0.05
    assert s["steps"] >= 12
    assert s["mech_power_w"] > 0.5  # it really moves its legs
    assert {"median", "p99", "max"} <= set(s["wbc_tick_ms"])


def test_stop_command_returns_to_balance_on_both_feet():
    walker = make_controller("mpc")
    r = run_controller(walker, 4.5, seed=0, commands=[CommandEvent(0.0, 0.1), CommandEvent(1.5, stop=True)],
                       window_start_s=3.5)
    assert r.summary["fell"] is False
    assert walker.mode == "balance"
    assert [m for _, m in walker.mode_log][:3] == ["balance", "shift", "walk"]
    assert walker.mode_log[-1][1] == "balance"
    assert r.trajectory["contact"][-200:].all()
    # standing still at the end
    assert np.abs(r.trajectory["base_lin_vel"][-200:, :2]).max() < 0.05


def test_out_of_range_commands_are_refused_with_the_component_named():
    walker = MPCWalker()
    with pytest.raises(ValueError, match="vx"):
        walker.set_command(1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="yaw_rate"):
        walker.set_command(0.1, 0.0, float("nan"))


def test_config_is_validated():
    with pytest.raises(ValueError, match="com_height"):
        WalkerConfig(com_height=1.0)
    cfg = WalkerConfig(com_height=0.36)
    assert cfg.planner.z_com == pytest.approx(0.36)  # one height for the LIP and the QP


def _golden_run():
    walker = make_controller("mpc")
    run_controller(walker, 3.0, seed=0, commands=[CommandEvent(0.0, 0.1)], record=False)
    return [[f["side"], round(f["x"], 5), round(f["y"], 5), round(f["t"], 3)] for f in walker.actual_footsteps]


def test_footsteps_match_the_golden_log():
    """Regression: where the first steps of a seeded 0.1 m/s walk land. Regenerate deliberately with
    ECO_MPC_REGOLD=1 after a change that is meant to alter the gait."""
    steps = _golden_run()
    if os.environ.get("ECO_MPC_REGOLD"):
        GOLDEN.write_text(json.dumps({"footsteps": steps}, indent=1) + "\n")
    golden = json.loads(GOLDEN.read_text())["footsteps"]
    assert len(steps) == len(golden)
    for got, want in zip(steps, golden):
        assert got[0] == want[0]
        assert got[1] == pytest.approx(want[1], abs=2e-3)
        assert got[2] == pytest.approx(want[2], abs=2e-3)
        assert got[3] == pytest.approx(want[3], abs=5e-3)


def test_walk_cli_json_and_run_directory(tmp_path):
    out = tmp_path / "walk"
    p = subprocess.run([sys.executable, "-m", "eco_mpc.cli", "walk", "--controller", "mpc", "--speed", "0.1",
                        "--duration", "2", "--seed", "0", "--json", "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout.strip().splitlines()[-1])
    for key in ("command", "mean_speed_mps", "lateral_drift_m", "yaw_drift_deg", "cot", "energy_per_m_j", "steps",
                "qp_failures", "wbc_tick_ms", "fell", "mech_power_w", "mass_kg", "versions", "seed"):
        assert key in s, key
    assert s["command"] == {"vx": 0.1, "vy": 0.0, "yaw_rate": 0.0}
    steps = json.loads((out / "footsteps.json").read_text())
    assert len(steps["planned"]) == len(steps["actual"]) == s["steps"]
    assert (out / "trajectory.npz").exists() and (out / "summary.json").exists()


def test_walk_cli_rejects_out_of_range_speed():
    p = subprocess.run([sys.executable, "-m", "eco_mpc.cli", "walk", "--speed", "2.0", "--duration", "1"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert "vx" in p.stderr


@pytest.mark.parametrize("options", [{"wbc": {"solver": "proxqp"}}, {"wbc": {"solver": "quadprog"}},
                                     {"swing_curve": "bezier"}])
def test_other_back_ends_walk_the_same_gait(options):
    """QP back ends and swing bases are interchangeable: the same seed gives the same first steps."""
    reference = make_controller("mpc")
    other = make_controller("mpc", **options)
    for walker in (reference, other):
        run_controller(walker, 1.6, seed=0, commands=[CommandEvent(0.0, 0.1)], record=False)
    a = np.array([[f["x"], f["y"]] for f in reference.actual_footsteps])
    b = np.array([[f["x"], f["y"]] for f in other.actual_footsteps])
    assert len(a) == len(b) >= 4
    np.testing.assert_allclose(a, b, atol=1e-4)
    assert other.stats()["qp_failures"] == 0


def test_a_non_finite_read_out_mid_step_is_counted_not_raised():
    from dataclasses import replace

    from eco_mpc.simulator import Simulator

    walker = make_controller("mpc")
    sim = Simulator()
    state = sim.reset("vendor_stance", 0)
    walker.reset(state)
    walker.set_command(0.1)
    for _ in range(800):
        state = sim.step(walker.step(state, state.t))
    assert walker.mode == "walk"
    bad = replace(state, q=np.full(16, np.nan))
    walker.step(bad, bad.t)  # the QP falls back, the planner keeps its plan
    walker.step(bad, bad.t + 0.001)
    assert walker.stats()["qp_failures"] >= 1
    assert np.all(np.isfinite(walker.xi))
    cmd = walker.step(state, state.t + 0.002)
    assert np.all(np.isfinite(cmd.tau_ff))
