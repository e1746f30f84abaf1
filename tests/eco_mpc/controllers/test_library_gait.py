"""The MPC walker's library gait mode: its config and spellings, the reference tables (mirror, rates,
blending by speed), the swing path bent onto the planner's foothold, the QP's posture feed-forward,
and short closed-loop walks."""

import json

import numpy as np
import pytest

from eco_mpc.config import ConfigError
from eco_mpc.controllers.walker import WalkerConfig
from eco_mpc.controllers.walker.library_config import LibraryTrackingConfig
from eco_mpc.controllers.walker.library_mode import library_parts
from eco_mpc.controllers.walker.library_reference import LibraryGaitSource, StepTable
from eco_mpc.controllers.walker.library_swing import LibrarySwing
from eco_mpc.registry import controller_settings, make_controller, spec_options
from eco_mpc.runner import CommandEvent, run_controller
from eco_mpc.viz.track import lip_height_of
from planners.config import StepPlannerConfig
from planners.gait.library import GaitLibrary, interpolate
from planners.gait.mirror import mirror_legs


@pytest.fixture(scope="module")
def library():
    return GaitLibrary.load()


@pytest.fixture(scope="module")
def source(library):
    return LibraryGaitSource(LibraryTrackingConfig(), library)


# ---- config and spellings ------------------------------------------------------------------------
def test_gait_field_defaults_to_dcm_and_is_validated():
    assert WalkerConfig().gait == "dcm"
    assert WalkerConfig(gait="library").gait == "library"
    with pytest.raises(ValueError, match="gait"):
        WalkerConfig(gait="frost")
    with pytest.raises(ValueError, match="posture_weight"):
        LibraryTrackingConfig(posture_weight=-1.0)
    with pytest.raises(ValueError, match="select_by"):
        LibraryTrackingConfig(select_by="cadence")
    assert library_parts(WalkerConfig()) is None


def test_the_library_tracks_with_the_gait_optimisers_friction_pyramid():
    """The gait optimiser plans with the square pyramid; the library's QP uses it, the DCM gait's the
    inscribed one; None keeps the WBC's."""
    assert make_controller("mpc").wbc.friction.shape == "inscribed"
    assert make_controller("mpc:gait=library").wbc.friction.shape == "square"
    kept = library_parts(WalkerConfig(gait="library", library=LibraryTrackingConfig(friction_pyramid=None)))
    assert kept.wbc.friction_pyramid == WalkerConfig().wbc.friction_pyramid == "inscribed"
    with pytest.raises(ValueError, match="friction_pyramid"):
        LibraryTrackingConfig(friction_pyramid="round")


def test_library_roll_gains_replace_only_the_roll_of_the_base_task():
    base = WalkerConfig()
    parts = library_parts(WalkerConfig(gait="library", library=LibraryTrackingConfig(roll_kp=250.0, roll_kd=60.0)))
    assert parts.wbc.base_kp == (250.0, *base.wbc.base_kp[1:])
    assert parts.wbc.base_kd == (60.0, *base.wbc.base_kd[1:])
    kept = library_parts(WalkerConfig(gait="library", library=LibraryTrackingConfig(roll_kp=None, roll_kd=None)))
    assert kept.wbc.base_kp == base.wbc.base_kp and kept.wbc.base_kd == base.wbc.base_kd
    # the DCM walker's QP is not touched by the library's settings
    assert make_controller("mpc").wbc.config.base_kp == base.wbc.base_kp
    lib = LibraryTrackingConfig()
    assert make_controller("mpc:gait=library").wbc.config.base_kd[0] == lib.roll_kd
    with pytest.raises(ValueError, match="roll_kd"):
        LibraryTrackingConfig(roll_kd=-1.0)
    with pytest.raises(ValueError, match="roll_kp"):
        LibraryTrackingConfig(roll_kp=float("nan"))


def test_registry_spelling_sets_walker_fields():
    assert spec_options("mpc") == {}
    assert spec_options("mpc:gait=library:library.posture_weight=0.5") == {
        "gait": "library", "library": {"posture_weight": 0.5}}
    cfg = controller_settings("mpc:gait=library", {"library": {"step_time": 0.3}})
    assert cfg.gait == "library" and cfg.library.step_time == 0.3   # the spec and --set merge
    with pytest.raises(ConfigError, match="FIELD=VALUE"):
        spec_options("mpc:gait")
    with pytest.raises(ConfigError, match="gait"):
        controller_settings("mpc:gait=frost")
    walker = make_controller("mpc:gait=library")
    assert walker.cfg.gait == "library" and walker.library is not None


def test_walk_gait_flag_is_parsed_and_conflicts_are_refused(capsys):
    from eco_mpc.cli import main

    assert main(["walk", "--gait", "library", "--set", "controller.gait=dcm", "--duration", "0.1"]) == 2
    assert "given twice" in capsys.readouterr().err
    assert main(["walk", "--controller", "stand", "--gait", "library", "--duration", "0.1"]) == 2
    assert "--gait is for --controller mpc" in capsys.readouterr().err


# ---- reference tables ----------------------------------------------------------------------------
def test_step_table_is_the_stored_step_and_its_mirror(library):
    gait = library.at(0.1)
    left, right = StepTable(gait, "l"), StepTable(gait, "r")
    nodes = gait.nodes
    # phase 0 is node 0 (the stance ankle at the origin), phase 1 the touchdown node n_single
    a, b = left.sample(0.0), left.sample(1.0)
    np.testing.assert_allclose(a.q, nodes["x"][0, 6:16], atol=1e-12)
    np.testing.assert_allclose(b.q, nodes["x"][gait.n_single, 6:16], atol=1e-12)
    ankle = nodes["points"][0, 4]
    np.testing.assert_allclose(b.swing, nodes["points"][gait.n_single, 5] - ankle, atol=1e-12)
    assert a.com_z == pytest.approx(nodes["com"][0, 2] - ankle[2])
    for u in (0.0, 0.37, 1.0):
        sl, sr = left.sample(u), right.sample(u)
        np.testing.assert_allclose(sr.q, mirror_legs(sl.q), atol=1e-12)
        np.testing.assert_allclose(sr.swing, sl.swing * [1.0, -1.0, 1.0], atol=1e-12)
        np.testing.assert_allclose(sr.attitude, sl.attitude * [-1.0, 1.0], atol=1e-12)
        assert sr.com_z == pytest.approx(sl.com_z)
    # the swing foot lands about one step width to the side and one stride ahead of where it lifted
    assert b.swing[1] == pytest.approx(-gait.step_width, abs=0.02)
    assert b.swing[0] - a.swing[0] > gait.step_length


def test_step_table_rates_are_the_derivatives_of_its_positions(library):
    table = StepTable(library.at(0.15), "r")
    h = 1e-4
    for u in (0.2, 0.55, 0.8):
        lo, hi, mid = table.sample(u - h), table.sample(u + h), table.sample(u)
        # the tables are piecewise linear in u; the rates agree with the slope to the grid's accuracy
        np.testing.assert_allclose((hi.q - lo.q) / (2 * h), mid.q_u, atol=0.02)
        np.testing.assert_allclose((hi.swing - lo.swing) / (2 * h), mid.swing_u, atol=0.01)
        np.testing.assert_allclose((hi.q_u - lo.q_u) / (2 * h), mid.q_uu, atol=0.5)


def test_gaits_blend_by_speed(source, library):
    # a speed between two stored gaits takes their interpolation, one built per rounded speed
    t = source.table_for(0.125, "l")
    want = interpolate(library.at(0.1), library.at(0.15), 0.125)
    np.testing.assert_allclose(t.sample(0.5).q, StepTable(want, "l").sample(0.5).q, atol=1e-12)
    assert source.table_for(0.1251, "l") is t
    # below the slowest gait (starting, stopping) and backward: the slowest; above: the fastest
    assert source.speed_key(0.0) == pytest.approx(library.speeds[0])
    assert source.speed_key(-0.1) == pytest.approx(library.speeds[0])
    assert source.speed_key(0.3) == pytest.approx(library.speeds[-1])
    # the step-length match: a walker step of T = 0.28 s at 0.2 m/s is the library's gait of that length
    assert source.gait_speed(0.2) == pytest.approx(0.2 * source.walker_step_time / source.gait_step_time)


def test_planner_settings_come_from_the_library(source, library):
    p = source.planner_config(StepPlannerConfig())
    assert p.step_time == pytest.approx(source.walker_step_time)
    assert p.step_time_min < p.step_time < p.step_time_max
    assert p.foot_separation == pytest.approx(np.mean([g.step_width for g in library.gaits]))
    # the LIP height is the library's CoM height above the sole
    assert 0.38 < p.z_com < 0.44
    assert source.com_offset == pytest.approx(0.0)
    free = LibraryGaitSource(LibraryTrackingConfig(step_time=None), library)  # the library timing itself
    assert free.planner_config(StepPlannerConfig()).step_time == pytest.approx(free.single_time)


# ---- swing path ----------------------------------------------------------------------------------
def test_library_swing_starts_at_lift_off_and_lands_on_the_target(source):
    src = LibraryGaitSource(LibraryTrackingConfig(), source.library)
    src.begin_step(0.1, "l", np.array([0.3, 0.1, 0.03]), heading=0.2)
    swing = LibrarySwing(src)
    lift, target = np.array([0.28, -0.06, 0.03]), np.array([0.36, -0.07, 0.03])
    swing.start(1.0, lift, target, 1.28, 0.03)
    p0, _, _ = swing.sample(1.0)
    np.testing.assert_allclose(p0, lift, atol=1e-12)
    p1, _, _ = swing.sample(1.28 - 1e-9)
    np.testing.assert_allclose(p1, target - [0, 0, swing.cfg.touchdown_depth], atol=1e-6)
    # clearance in between, and velocities that are the positions' time derivative
    assert max(swing.sample(t)[0][2] for t in np.linspace(1.05, 1.2, 7)) > 0.035
    h = 1e-5
    for t in (1.07, 1.15, 1.22):
        d = (swing.sample(t + h)[0] - swing.sample(t - h)[0]) / (2 * h)
        np.testing.assert_allclose(d, swing.sample(t)[1], atol=5e-3)
        dv = (swing.sample(t + h)[1] - swing.sample(t - h)[1]) / (2 * h)
        np.testing.assert_allclose(dv, swing.sample(t)[2], atol=0.5)
    # a late contact: the target held and the foot descending
    late, vel, _ = swing.sample(1.30)
    assert late[2] < p1[2] and vel[2] < 0


# ---- closed loop ---------------------------------------------------------------------------------
def test_library_gait_walks_a_few_steps_on_the_bench():
    walker = make_controller("mpc:gait=library")
    r = run_controller(walker, 3.5, seed=0, commands=[CommandEvent(0.0, 0.15)], window_start_s=2.0, record=False)
    s = r.summary
    assert s["fell"] is False
    assert s["privileged"] is False
    # it rises for rise_time (1 s) on both feet, then steps about every 0.28 s
    assert [m for _, m in walker.mode_log][:3] == ["balance", "shift", "walk"]
    assert walker.mode_log[1][0] == pytest.approx(walker.cfg.library.rise_time, abs=2e-3)
    assert walker.steps >= 7
    assert s["mean_speed_mps"] > 0.05
    # it walks tall: the library's CoM height, not the DCM walker's crouch (base about 0.42 m)
    assert s["base_height_m"] > 0.45
    # the summary states the LIP height the planner ran with, which the viewer's DCM overlay reads
    assert s["controller_stats"]["lip_height_m"] == pytest.approx(walker.planner.config.z_com)
    assert lip_height_of(s) == pytest.approx(walker.planner.config.z_com)
    assert lip_height_of(s) > walker.cfg.com_height + 0.02


@pytest.mark.slow
def test_library_gait_changes_speed_and_stops():
    walker = make_controller("mpc:gait=library")
    r = run_controller(walker, 8.0, seed=0, window_start_s=4.0,
                       commands=[CommandEvent(0.0, 0.1), CommandEvent(2.5, 0.2), CommandEvent(5.0, stop=True)])
    assert r.summary["fell"] is False
    assert walker.mode == "balance"
    assert r.trajectory["contact"][-200:].all()


def test_energy_bench_gives_both_gaits_their_own_rows(tmp_path):
    from eco_mpc.bench.energy_bench import run_energy_bench
    from eco_mpc.bench.results import read_csv

    out = tmp_path / "energy"
    run_energy_bench(out_dir=out, workers=1, controllers=["mpc", "mpc:gait=library"], speeds=[0.1], runs=1,
                     duration_s=0.3, settle_s=0.2, progress=False)
    rows = read_csv(out / "energy.csv")
    assert sorted(r["controller"] for r in rows) == ["mpc", "mpc:gait=library"]
    assert all(r["status"] == "ok" for r in rows)
    gaits = {r["controller"]: json.loads(r["controller_config"])["gait"] == "library" for r in rows}
    assert gaits == {"mpc": False, "mpc:gait=library": True}
    md = (out / "energy.md").read_text()
    assert "| mpc |" in md and "| mpc:gait=library |" in md
