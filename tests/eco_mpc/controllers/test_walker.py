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
from models import bruce_data as bd

GOLDEN = Path(__file__).parent / "golden" / "walk_vx0.10_seed0.json"


def test_walks_at_the_commanded_speed():
    r = run_controller(make_controller("mpc"), 5.0, seed=1, commands=[CommandEvent(0.0, 0.15)],
                       window_start_s=2.5, record=False)
    s = r.summary
    assert s["fell"] is False
    assert s["mean_speed_mps"] == pytest.approx(0.15, rel=0.15)
    assert abs(s["lateral_drift_m"]) < 0.05
    assert s["controller_stats"]["steps"] >= 12
    assert s["mech_power_w"] > 0.5  # it really moves its legs
    assert {"median", "p99", "max"} <= set(s["controller_stats"]["wbc_tick_ms"])
    # the estimator ran, and the bench scored it against the ground truth
    assert s["privileged"] is False
    assert s["estimation"]["base_vel_xy_mps_rms"] < 0.03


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


def test_a_seeded_walk_is_reproducible_in_one_process():
    """Two walkers, one after the other in one process, with the same seed take the same steps to the
    last bit (the estimator's thresholds would turn any round-off into different footsteps)."""
    runs = []
    for _ in range(2):
        walker = make_controller("mpc")
        runs.append(run_controller(walker, 1.2, seed=3, commands=[CommandEvent(0.0, 0.1)]).trajectory["q"])
    np.testing.assert_array_equal(runs[0], runs[1])


def test_the_qp_runs_every_wbc_period_ticks_and_on_contact_changes():
    """With wbc_period = 2 the QP solves on every other tick and on each tick the contact phase
    changes; between solves the command repeats the last solve's torques."""
    from eco_mpc.simulator import Simulator
    from eco_mpc.registry import start_pose

    walker = MPCWalker(WalkerConfig(wbc_period=2))
    sim = Simulator()
    sim.reset(start_pose(walker), 0)
    sensors = sim.sense()
    walker.reset(sensors)
    walker.set_command(0.1)
    solves_before, expected, changes = walker.wbc.solve_count, 0, 0
    prev_contact, prev_tau = None, None
    for k in range(2500):  # 2.5 s: enough steps for a phase change to fall on an odd tick
        tick = walker._tick
        cmd = walker.step(sensors, sensors.t)
        contact = walker._wbc_contact
        solved = walker.wbc.solve_count > solves_before + expected
        should = tick % 2 == 0 or contact != prev_contact
        assert solved == should, k
        if solved:
            expected += 1
            changes += tick % 2 == 1
        else:
            np.testing.assert_array_equal(cmd.tau_ff, prev_tau)
        prev_contact, prev_tau = contact, cmd.tau_ff.copy()
        sim.step(cmd)
        sensors = sim.sense()
    assert walker.steps >= 3 and changes >= 1  # it walked, and some phase changes fell on odd ticks
    assert walker.wbc.solve_count - solves_before == expected
    with pytest.raises(ValueError, match="wbc_period"):
        WalkerConfig(wbc_period=0)


def test_config_is_validated():
    with pytest.raises(ValueError, match="com_height"):
        WalkerConfig(com_height=1.0)
    cfg = WalkerConfig(com_height=0.36)
    assert cfg.planner.z_com == pytest.approx(0.36)  # one height for the LIP and the QP


@pytest.mark.parametrize("field, value, message", [
    ("cmp_offset_gain", 1.5, "cmp_offset_gain"), ("cmp_fit_delay", 0.2, "cmp_fit_delay"),
    ("land_at_planned_time", "yes", "land_at_planned_time must be true or false"),
    ("swing_pitch_compensation", 1, "swing_pitch_compensation must be true or false"),
    ("step_up_height", -0.01, "step_up_height"), ("touchdown_block", 0.0, "touchdown_block"),
    ("ground_slope_memory", 0.5, "ground_slope_memory"), ("ground_slope_max_deg", 40.0, "ground_slope_max_deg")])
def test_contact_model_settings_are_validated(field, value, message):
    with pytest.raises(ValueError, match=message):
        WalkerConfig(**{field: value})


GOLDEN_SEED, GOLDEN_DURATION_S, GOLDEN_SPEED = 0, 3.0, 0.1


def _golden_run():
    walker = make_controller("mpc")
    r = run_controller(walker, GOLDEN_DURATION_S, seed=GOLDEN_SEED, commands=[CommandEvent(0.0, GOLDEN_SPEED)],
                       record=False)
    steps = [[f["side"], round(f["x"], 5), round(f["y"], 5), round(f["t"], 3)] for f in walker.actual_footsteps]
    return steps, r.summary


def _provenance(summary) -> dict:
    from eco_mpc.provenance import git_commit, to_jsonable

    return {"seed": GOLDEN_SEED, "duration_s": GOLDEN_DURATION_S, "command_vx": GOLDEN_SPEED,
            "controller_config": to_jsonable(summary["controller_config"]), "sim": to_jsonable(summary["sim"]),
            "actuator": to_jsonable(summary["actuator"]), "versions": summary["versions"],
            "commit": git_commit(), "mass_kg": summary["mass_kg"]}


def test_footsteps_match_the_golden_log():
    """Regression: where the first steps of a seeded 0.1 m/s walk land. After a change that is meant to
    alter the gait, run with ECO_MPC_REGOLD=1: it writes the new log beside the old one (``*.new.json``)
    for a reviewer to diff and move into place; the test never overwrites its own reference."""
    steps, summary = _golden_run()
    if os.environ.get("ECO_MPC_REGOLD"):
        new = GOLDEN.with_suffix(".new.json")
        new.write_text(json.dumps({"provenance": _provenance(summary), "footsteps": steps}, indent=1) + "\n")
        pytest.fail(f"wrote {new}; diff it against {GOLDEN.name} and move it into place if the change is intended")
    golden = json.loads(GOLDEN.read_text())
    prov = golden["provenance"]
    # the log is only a reference for the settings it was made with
    assert prov["seed"] == GOLDEN_SEED and prov["command_vx"] == GOLDEN_SPEED
    assert prov["mass_kg"] == pytest.approx(summary["mass_kg"])
    assert set(prov["controller_config"]) == set(_provenance(summary)["controller_config"])
    golden = golden["footsteps"]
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
    for key in ("command", "mean_speed_mps", "lateral_drift_m", "yaw_drift_deg", "cot", "energy_per_m_j",
                "fell", "mech_power_w", "mass_kg", "versions", "seed", "estimation", "privileged"):
        assert key in s, key
    for key in ("steps", "qp_failures", "wbc_tick_ms"):
        assert key in s["controller_stats"], key
    assert s["command"] == {"vx": 0.1, "vy": 0.0, "yaw_rate": 0.0}
    steps = json.loads((out / "footsteps.json").read_text())
    assert len(steps["planned"]) == len(steps["actual"]) == s["controller_stats"]["steps"]
    assert (out / "trajectory.npz").exists() and (out / "summary.json").exists()


def test_walk_cli_rejects_out_of_range_speed():
    p = subprocess.run([sys.executable, "-m", "eco_mpc.cli", "walk", "--speed", "2.0", "--duration", "1"],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert "vx" in p.stderr


@pytest.mark.parametrize("options", [{"wbc": {"solver": "proxqp"}}, {"wbc": {"solver": "quadprog"}},
                                     {"swing_curve": "bezier"}])
def test_other_back_ends_walk_the_same_gait(options):
    """QP back ends and swing bases are interchangeable: the same seed gives the same first steps. The
    state comes from the oracle and ideal sensors here, so that what is compared is the QP and the
    swing curve alone (with the estimator a solver's round-off may move a touchdown by a tick)."""
    from eco_mpc.sensors import SensorConfig
    from eco_mpc.simulator import SimConfig

    oracle = {"estimator": {"kind": "oracle"}}
    reference = make_controller("mpc", **oracle)
    other = make_controller("mpc", **options, **oracle)
    for walker in (reference, other):
        run_controller(walker, 1.6, seed=0, commands=[CommandEvent(0.0, 0.1)], record=False,
                       sim_config=SimConfig(sensors=SensorConfig(model="ideal")))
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
    sim.reset("vendor_stance", 0)
    state = sim.sense()
    walker.reset(state)
    walker.set_command(0.1)
    for _ in range(800):
        sim.step(walker.step(state, state.t))
        state = sim.sense()
    assert walker.mode == "walk"
    bad = replace(state, q=np.full(16, np.nan))
    walker.step(bad, bad.t)  # the QP falls back, the planner keeps its plan
    walker.step(bad, bad.t + 0.001)
    assert walker.stats()["qp_failures"] >= 1
    assert np.all(np.isfinite(walker.xi))
    cmd = walker.step(state, state.t + 0.002)
    assert np.all(np.isfinite(cmd.tau_ff))


def test_ankles_and_foot_yaws_are_read_from_the_ticks_own_kinematics():
    from eco_mpc.simulator import Simulator
    from models.rotations import yaw_of_matrix

    sim = Simulator()
    sim.reset("vendor_stance", 0)
    walker = MPCWalker()
    walker.reset(sim.sense())
    kin = walker.wbc.kin
    for side in "lr":
        np.testing.assert_array_equal(walker.ankle[side], kin.data.oMf[kin.frame_id(f"ankle_{side}")].translation)
        assert walker.foot_yaw[side] == yaw_of_matrix(kin.data.oMf[kin.frame_id(f"sole_{side}")].rotation)
    kept = {s: a.copy() for s, a in walker.ankle.items()}
    q, v = kin.q.copy(), kin.v.copy()
    q[7:] += 0.1
    kin.update(q, v)  # someone moves the kinematics after the walker's estimate
    np.testing.assert_array_equal(walker.ankle["l"], kept["l"])  # read before: kept as it was
    walker._ankle_now = None
    with pytest.raises(RuntimeError, match="updated after its estimate"):
        walker.ankle  # noqa: B018 - a read at another state refuses


def test_swing_target_is_the_planned_cmp_less_the_offset_raised_by_the_sole_drop():
    """The planner's foothold is the next step's effective CMP: the ankle lands cmp_offset behind it
    along the planned heading, and its height is raised by the drop of the foot's lowest point."""
    from eco_mpc.simulator import Simulator

    sim = Simulator()
    sim.reset("vendor_stance", 0)
    walker = MPCWalker()
    walker.reset(sim.sense())
    walker._begin_step(0.0, "r")  # standing flat: the left foot is the swing foot
    assert abs(walker._sole_drop()) < 1e-3  # flat sole: the contact points are SOLE_DEPTH below the ankle
    walker.cmp_offset = -0.006
    h = float(walker.plan.headings[0])
    p1 = walker.plan.footholds[0]
    target = walker._swing_target()
    assert target[0] == pytest.approx(p1[0] + 0.006 * np.cos(h), abs=1e-12)
    assert target[1] == pytest.approx(p1[1] + 0.006 * np.sin(h), abs=1e-12)
    z = walker.wbc.kin.contact_pos[0:2, 2]
    drop = walker.ankle["l"][2] - z.min() - bd.SOLE_DEPTH
    assert target[2] == pytest.approx(walker.stance_z + drop, abs=1e-12)


def test_a_swing_foot_held_above_its_curve_on_a_step_up_may_touch_down():
    """_held_up: the swing ankle at least touchdown_block above the swing curve's reference, its lowest
    point at most step_up_height above the stance foot's. Standing flat with the left foot as the swing
    foot, the ankle rests where the curve starts: at the apex the reference is apex_height above it (not
    held up); 50 ms after the curve's end the late search (0.05 m/s speeding up at 10 m/s^2 to 0.3 m/s,
    reached after s1 = 25 ms) has taken the reference touchdown_depth + 0.05 s1 + 10 s1^2 / 2 + 0.3 (0.05
    - s1) = 2 + 4.375 + 7.5 mm below the target (held up: the floor stops the foot)."""
    from eco_mpc.simulator import Simulator
    from planners.swing import late_descent

    sim = Simulator()
    sim.reset("vendor_stance", 0)
    walker = MPCWalker()
    walker.reset(sim.sense())
    walker._begin_step(0.0, "r")
    walker.swing_height = 0.0
    cfg = walker.swing_curve.config
    ankle_z = float(walker.ankle["l"][2])
    assert walker.swing_curve.sample(cfg.apex_time)[0][2] - ankle_z > cfg.apex_height - 2e-3
    assert not walker._held_up(cfg.apex_time)
    t_late = walker.swing_curve.t_end + 0.05
    z_ref = late_descent(cfg, walker.swing_curve.target[2] - cfg.touchdown_depth, 0.05)[0]
    assert z_ref == pytest.approx(walker.swing_curve.target[2] - 0.002 - 0.004375 - 0.0075, abs=1e-12)
    assert ankle_z - z_ref > walker.cfg.touchdown_block + 5e-3
    assert walker._held_up(t_late)
    walker.swing_height = walker.cfg.step_up_height + 1e-3  # higher than a step the walker expects
    assert not walker._held_up(t_late)
    flat_only = MPCWalker(WalkerConfig(step_up_height=0.0))
    flat_only.reset(sim.sense())
    flat_only._begin_step(0.0, "r")
    flat_only.swing_height = 1e-3
    assert not flat_only._held_up(t_late)


@pytest.mark.slow
def test_walks_up_and_down_a_1cm_floor_step():
    """Seed 0 at 0.1 m/s over the bench's 1 cm step (up at x = 0.4 m, down at 0.9 m): before the held-up
    touchdown the right foot landed on the step 9 mm above the stance foot, out of the touchdown
    height, the late search pushed it on down until the forced touchdown and the walker fell at 5.1 s."""
    from eco_mpc.simulator import SimConfig

    walker = make_controller("mpc")
    r = run_controller(walker, 11.0, seed=0, commands=[CommandEvent(0.0, 0.1)], window_start_s=3.0,
                       sim_config=SimConfig(floor_step_height=0.01), record=False)
    s = r.summary
    assert s["fell"] is False
    assert walker.actual_footsteps[-1]["x"] > 0.95  # past the step down
    assert s["controller_stats"]["forced_touchdowns"] == 0
    assert s["mean_speed_mps"] == pytest.approx(0.1, rel=0.10)


def test_swing_target_and_touchdown_height_follow_the_estimated_floor_slope():
    """With a floor gradient s the swing ankle aims at stance_z + s . (target - stance ankle), and the
    touchdown height test measures the swing foot's lowest point from the plane through the stance
    foot's lowest point."""
    from eco_mpc.simulator import Simulator

    sim = Simulator()
    sim.reset("vendor_stance", 0)
    walker = MPCWalker()
    walker.reset(sim.sense())
    walker._begin_step(0.0, "r")  # the left foot swings
    level = walker._swing_target()
    walker.ground.gradient = np.array([0.01, 0.05])  # as if the footholds had shown this plane
    target = walker._swing_target()
    rise = 0.01 * (target[0] - walker.p_stance[0]) + 0.05 * (target[1] - walker.p_stance[1])
    assert target[:2] == pytest.approx(level[:2], abs=1e-12)
    assert target[2] == pytest.approx(level[2] + rise, abs=1e-12)
    walker.t_step = -1.0  # past the planned end: only the height test decides
    walker._landed(sim.sense(), "l")
    # each foot's point nearer the plane: the lower z - s . xy (toe_l, heel_l, toe_r, heel_r)
    above = walker.wbc.kin.contact_pos[:, 2] - walker.wbc.kin.contact_pos[:, :2] @ np.array([0.01, 0.05])
    assert walker.swing_height == pytest.approx(min(above[0:2]) - min(above[2:4]), abs=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("slope_deg", [3.0, -3.0])
def test_walks_across_a_sideways_slope(slope_deg):
    """Seed 0 across a floor rising 3 deg to one side. Taken as level, the uphill foot met the floor
    4-6 mm above its target and was pressed into it as a swing foot until the late touchdown (4
    forced touchdowns and a fall at 2.6 s on +3 deg); with the slope estimated from the footholds
    every touchdown is on time and the walk holds its speed."""
    from eco_mpc.simulator import SimConfig

    sim = SimConfig(floor_slope_deg=slope_deg, floor_slope_axis="roll")
    walker = make_controller("mpc")
    r = run_controller(walker, 10.0, seed=0, sim_config=sim, commands=[CommandEvent(0.0, 0.1)],
                       window_start_s=5.0, record=False)
    s = r.summary
    assert s["fell"] is False
    assert s["mean_speed_mps"] == pytest.approx(0.1, rel=0.10)
    assert s["controller_stats"]["forced_touchdowns"] == 0
    # the estimate is in the walker's own (IMU) frame: the tilt bias (0.5 deg, 1 sigma) adds to it
    assert s["controller_stats"]["ground_slope_deg"][1] == pytest.approx(slope_deg, abs=1.0)


@pytest.mark.slow
def test_walks_backward_at_the_commanded_speed():
    """Seed 1 at -0.15 m/s: without the effective-CMP offset and the planned-time landing it walked at
    -0.129 m/s with 0.058 m of lateral drift over this window (and fell at 7.4 s before the swing's
    search descent); it now holds the speed within 10 %."""
    walker = make_controller("mpc")
    r = run_controller(walker, 10.0, seed=1, commands=[CommandEvent(0.0, -0.15)], window_start_s=4.0,
                       record=False)
    s = r.summary
    assert s["fell"] is False
    assert s["mean_speed_mps"] == pytest.approx(-0.15, rel=0.10)
    assert abs(s["lateral_drift_m"]) < 0.05
    assert s["controller_stats"]["forced_touchdowns"] == 0
    assert -bd.COP_BACKWARD <= s["controller_stats"]["cmp_offset_m"] <= bd.COP_FORWARD  # on the foot
