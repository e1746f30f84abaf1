"""Bench building blocks without simulation: bisection, LIP bound, gait events, case ids, results file."""

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from eco_mpc.bench.bisection import bisect_max_force
from eco_mpc.bench.cases import EnergyCase, PushCase, case_id, energy_grid, push_grid, seed_for_run
from eco_mpc.bench.gait import GaitTracker, count_touchdowns
from eco_mpc.bench.lip_bound import lip_push_bound, side_label
from eco_mpc.bench.push_trigger import LiftOffPushTrigger
from eco_mpc.bench.results import ResultsExist, ResultStore, read_csv


# ---- bisection -------------------------------------------------------------------------------------

@pytest.mark.parametrize("threshold", [0.4, 1.0, 37.5, 137.42, 199.2])
def test_bisection_finds_threshold_to_one_newton(threshold):
    calls = []

    def survives(f):
        calls.append(f)
        return f <= threshold

    r = bisect_max_force(survives, 200.0, 1.0)
    assert r.max_survived_n == math.floor(threshold)
    assert r.first_fail_n == r.max_survived_n + 1
    assert r.first_fail_n - r.max_survived_n <= 1.0
    assert r.max_survived_n <= threshold < r.first_fail_n
    assert not r.at_max_force
    assert calls[0] == 0.0 and calls[1] == 200.0
    assert len(calls) <= 2 + math.ceil(math.log2(200))
    assert [p[0] for p in r.probes] == calls


def test_bisection_edges():
    r = bisect_max_force(lambda f: True, 150.0, 1.0)
    assert r.at_max_force and r.max_survived_n == 150.0 and r.first_fail_n is None
    r = bisect_max_force(lambda f: f < 0.0, 150.0, 1.0)  # falls even without a push
    assert r.max_survived_n == 0.0 and r.first_fail_n == 0.0 and len(r.probes) == 1
    r = bisect_max_force(lambda f: f <= 12.3, 100.0, 0.5, zero_checked=True)
    assert r.max_survived_n == 12.0 and r.first_fail_n == 12.5
    assert r.probes[0][0] == 100.0
    with pytest.raises(ValueError, match="resolution_n"):
        bisect_max_force(lambda f: True, 10.0, 0.0)
    with pytest.raises(ValueError, match="max_force_n"):
        bisect_max_force(lambda f: True, -1.0, 1.0)


# ---- LIP bound -------------------------------------------------------------------------------------
# omega = sqrt(9.81 / 0.365) = 5.18428 1/s; e = exp(-0.2 omega) = 0.354568 (earliest touchdown 0.20 s);
# E = exp(0.24 omega) = 3.470248; nominal lateral DCM lean at lift-off dy / (E + 1) = 0.08 / 4.470248;
# m omega = 4.45 x 5.18428. Reach: 0.20 forward/backward, lateral steps 0.04-0.20 on the swing side;
# CoP 0.050 ahead of and 0.035 behind the ankle.
OMEGA = math.sqrt(9.81 / 0.365)
E_MIN = math.exp(-0.2 * OMEGA)
M_OMEGA = 4.45 * OMEGA


def _lean(step_time):
    return 0.08 / (math.exp(OMEGA * step_time) + 1.0)


def test_lip_bound_hand_computed():
    assert OMEGA == pytest.approx(5.184275, rel=1e-6)
    e = E_MIN
    # forward at lift-off, standing start, best of <= 2 steps: d = 0.05 + 0.20 e + 0.20 e^2 (CoP, then reach twice)
    b = lip_push_bound(0.0, "r", 0.0, 0.24)
    assert b.n_steps == 2 and b.dcm_margin == pytest.approx(0.05 + 0.2 * e + 0.2 * e * e, rel=1e-9)
    assert b.impulse == pytest.approx(M_OMEGA * (0.05 + 0.2 * e + 0.2 * e * e), rel=1e-9)
    assert b.velocity == pytest.approx(OMEGA * b.dcm_margin, rel=1e-12)
    # backward: the heel's 0.035 instead of the toe's 0.05
    assert lip_push_bound(180.0, "r", 0.0, 0.24).impulse == pytest.approx(M_OMEGA * (0.035 + 0.2 * e + 0.2 * e * e))
    # toward the swing side (90 deg with the right foot in stance): one step, 0.20 e minus the lean
    assert lip_push_bound(90.0, "r", 0.0, 0.24).impulse == pytest.approx(M_OMEGA * (0.2 * e - _lean(0.24)))
    # toward the stance side: the first step lands at least 0.04 on its own side, the second does the work
    inward = M_OMEGA * ((0.2 * e - 0.04) * e + _lean(0.24))
    assert lip_push_bound(270.0, "r", 0.0, 0.24).impulse == pytest.approx(inward)
    assert lip_push_bound(90.0, "l", 0.0, 0.24).impulse == pytest.approx(inward)  # the mirror case
    assert inward == pytest.approx(0.665733, rel=1e-5)
    # a slower measured cadence (0.28 s) leans less toward the swing side, which costs inward margin
    assert lip_push_bound(270.0, "r", 0.0, 0.28).impulse == pytest.approx(M_OMEGA * ((0.2 * e - 0.04) * e + _lean(0.28)))
    # both feet down: the foot on the push side steps out
    assert lip_push_bound(90.0, None, 0.0, 0.24).impulse == pytest.approx(M_OMEGA * (0.2 * e - _lean(0.24)))
    # walking at 0.1 m/s the forward lean 0.1 x 0.24 / (E - 1) costs forward margin
    fwd_lean = 0.1 * 0.24 / (math.exp(OMEGA * 0.24) - 1.0)
    assert lip_push_bound(0.0, "r", 0.0, 0.24, 0.1).impulse == pytest.approx(
        M_OMEGA * (0.05 + 0.2 * e + 0.2 * e * e - fwd_lean))
    # the bound scales with the mass
    assert lip_push_bound(0.0, "r", 0.0, 0.24, mass_kg=8.9).impulse == pytest.approx(2 * b.impulse)


def test_lip_bound_stance_side_rises_late_in_step_and_validates():
    early = lip_push_bound(270.0, "r", 0.0, 0.24).impulse
    late = lip_push_bound(270.0, "r", 0.75, 0.24).impulse
    assert late > early
    with pytest.raises(ValueError, match="phase"):
        lip_push_bound(0.0, "r", phase=1.5)
    with pytest.raises(ValueError, match="single_support_s"):
        lip_push_bound(0.0, "r", 0.0, -0.1)
    with pytest.raises(ValueError, match="stance_side"):
        lip_push_bound(0.0, "left")


def test_side_labels():
    # left foot lifting: the right foot is the stance foot, the swing side is +y (left)
    assert side_label(90.0, "r") == "toward swing"
    assert side_label(270.0, "r") == "toward stance"
    assert side_label(90.0, "l") == "toward stance"
    assert side_label(225.0, "l") == "toward swing"
    assert side_label(0.0, "l") == side_label(180.0, "r") == "sagittal"
    assert side_label(90.0, None) == "lateral"


# ---- gait events and the push trigger ---------------------------------------------------------------

def _walk_contacts(dt=0.001, t_end=2.0, double_s=0.06, single_s=0.24):
    """Synthetic alternating gait starting in double stance; left lifts first."""
    t = np.arange(0.0, t_end, dt)
    contact = np.ones((len(t), 4), dtype=bool)
    period = 2 * (double_s + single_s)
    for i, ti in enumerate(t):
        ph = (ti - 0.2) % period if ti >= 0.2 else -1
        if 0 <= ph - double_s < single_s:
            contact[i, 0:2] = False  # left swing
        elif 0 <= ph - (2 * double_s + single_s) < single_s:
            contact[i, 2:4] = False  # right swing
    return t, contact


def test_gait_tracker_lift_offs_and_single_support():
    t, contact = _walk_contacts()
    contact[100, 0:2] = False  # a 1 ms bounce of the left foot early in double stance is no step
    tr = GaitTracker()
    events = [e for ti, ci in zip(t, contact) for e in tr.update(float(ti), ci)]
    lifts = [e for e in events if e.kind == "lift_off"]
    assert [e.foot for e in lifts[:4]] == ["l", "r", "l", "r"]
    assert lifts[0].t == pytest.approx(0.26, abs=1.5e-3)
    assert lifts[1].t == pytest.approx(0.56, abs=1.5e-3)
    assert tr.single_support_estimate() == pytest.approx(0.24, abs=2e-3)
    assert count_touchdowns(t, contact) == sum(e.kind == "touchdown" for e in events) >= 5


def test_trigger_fires_at_lift_off_and_at_phase():
    t, contact = _walk_contacts()
    quat = np.array([1.0, 0.0, 0.0, 0.0])
    # at phase 0 the push starts once the lift-off is confirmed (min_lift_s = 5 ms after it)
    for phase, expect in ((0.0, 0.565), (0.5, 0.56 + 0.12)):
        trig = LiftOffPushTrigger("right", 0.5, phase, 90.0, 0.1, 50.0)
        pushes = []
        for ti, ci in zip(t, contact):
            pushes += trig(SimpleNamespace(t=float(ti), contact=ci, base_quat=quat))
        assert len(pushes) == 1
        assert pushes[0].start_s == pytest.approx(expect, abs=2.5e-3)
        assert pushes[0].force == pytest.approx((0.0, 50.0, 0.0), abs=1e-9)
        assert trig.stance_side == "l"
    # never a lift-off: never a push
    trig = LiftOffPushTrigger("left", 0.1, 0.0, 0.0, 0.1, 50.0)
    assert not any(trig(SimpleNamespace(t=k * 0.001, contact=np.ones(4, bool), base_quat=quat)) for k in range(500))


# ---- cases and results -----------------------------------------------------------------------------

def test_case_ids_and_seeds():
    assert case_id({"a": 1, "b": [1, 2]}) == case_id({"b": [1, 2], "a": 1})
    a = EnergyCase("stand", 0.1, 0, 5, 1.0, 0.5)
    assert a.id == EnergyCase("stand", 0.1, 0, 5, 1.0, 0.5, save_trajectory=True).id
    assert a.id != EnergyCase("stand", 0.15, 0, 5, 1.0, 0.5).id
    seeds = [seed_for_run(0, r) for r in range(10)]
    assert seeds == [seed_for_run(0, r) for r in range(10)] and len(set(seeds)) == 10
    assert seed_for_run(1, 0) != seed_for_run(0, 0)
    grid = energy_grid(["stand", "mpc"], [0.1, 0.2], 3, 1.0, 0.5)
    assert len(grid) == 12 and len({c.id for c in grid}) == 12
    assert sum(c.save_trajectory for c in grid) == 4
    pushes = push_grid("mpc", 8, [0.05, 0.1], ["left", "right"], [0.0, 0.5], 0.1, 0, 3, 3, 200, 1, 3)
    assert len(pushes) == 64 and sorted({p.direction_deg for p in pushes}) == [45.0 * k for k in range(8)]
    with pytest.raises(ValueError, match="timing"):
        PushCase("mpc", 0, 0.1, "middle", 0, 0.1, 0, 3, 3, 200, 1, 3)


def test_result_store_sorted_atomic_and_resumable(tmp_path):
    cols = ["case_id", "status", "x"]
    store = ResultStore(tmp_path, "r", cols, sort_key=lambda r: r["x"])
    for x in (3, 1, 2):
        store.add({"case_id": f"c{x}", "status": "ok", "x": x, "extra": {"k": [1, 2]}})
    assert [r["x"] for r in read_csv(tmp_path / "r.csv")] == ["1", "2", "3"]
    with pytest.raises(ResultsExist, match="--resume"):
        ResultStore(tmp_path, "r", cols, sort_key=lambda r: r["x"])
    # a kill in the middle of a write leaves a torn last line: it is ignored
    with open(tmp_path / "r.jsonl", "a") as f:
        f.write(json.dumps({"case_id": "c9", "status": "ok", "x": 9})[:12])
    again = ResultStore(tmp_path, "r", cols, sort_key=lambda r: r["x"], resume=True)
    assert sorted(again.rows) == ["c1", "c2", "c3"]
    assert again.done("c1") and not again.done("c9")
    fresh = ResultStore(tmp_path, "r", cols, sort_key=lambda r: r["x"], overwrite=True)
    assert fresh.rows == {} and not (tmp_path / "r.csv").exists()


# ---- command lines ----------------------------------------------------------------------------------

@pytest.mark.parametrize("argv, option", [
    (["bench", "energy", "--speeds", "0.1,fast", "--out", "x"], "--speeds"),
    (["bench", "push", "--durations", ",", "--out", "x"], "--durations"),
    (["train", "--actor-hidden", "64,sixty", "--out", "x"], "--actor-hidden"),
])
def test_bad_number_lists_are_refused_naming_the_option(argv, option, capsys):
    from eco_mpc.cli import main

    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert option in err and ("comma-separated" in err or "at least one" in err)


def test_number_list_parses():
    from eco_mpc.config import number_list

    assert number_list()("0.1, 0.2,") == (0.1, 0.2)
    assert number_list(int, "integers")("64,256") == (64, 256)
