"""The stored gait library: every gait loads, validates and meets its constraints (periodicity and
mirror to solver tolerance, dynamics against Pinocchio); interpolation by speed; references over
many steps; bad files give errors that name the field."""

import json

import numpy as np
import pytest

from planners.gait import Gait, GaitFileError, GaitLibrary, GaitReference, LIBRARY_DIR, interpolate
from planners.gait.mirror import coordinate_matrix, mirror_legs
from planners.gait.verify import verify

LIBRARY_SPEEDS = [0.05, 0.10, 0.15, 0.20, 0.25]


@pytest.fixture(scope="module")
def library():
    return GaitLibrary.load()


def test_the_library_holds_the_issue_speeds(library):
    assert library.speeds == pytest.approx(LIBRARY_SPEEDS)
    for g in library.gaits:
        assert g.provenance["solver"]["success"], (g.speed, g.provenance["solver"]["status"])
        for key in ("settings", "solver", "objective_j_per_m", "commit", "model"):
            assert key in g.provenance
        assert g.metrics["predicted_power_w"] > 0


@pytest.mark.parametrize("speed", LIBRARY_SPEEDS)
def test_stored_gait_meets_periodicity_mirror_and_dynamics(library, speed):
    g = library.at(speed)
    m = coordinate_matrix()
    # x_N = mirror(x_0) + L: the periodicity constraint, to solver tolerance
    assert g.periodicity_error() < 1e-7
    # the node after the step is node 0 mirrored: rates and torques too
    assert np.abs(g.nodes["xd"][-1] - m @ g.nodes["xd"][0]).max() < 1e-9
    assert np.abs(g.nodes["tau"][-1] - mirror_legs(g.nodes["tau"][0])).max() < 1e-9
    assert abs(g.step_length - g.speed * g.step_time) < 1e-12
    check = verify(g)
    assert check["dynamics"] < 1e-6, check          # N, N m: base rows of M a + h - J^T f
    assert check["torque"] < 1e-6, check
    assert check["foothold"] < 1e-6 and check["periodicity"] < 1e-7
    assert check["friction_cone"] < 1e-5 and check["unilateral"] < 1e-6 and check["motor_envelope"] < 1e-6
    # the mirrored step on BRUCE's slightly asymmetric legs: a residual well below 1 % of the weight
    assert check["mirrored_dynamics"] < 0.5
    assert g.metrics["swing_apex_m"] >= 0.01 - 1e-6


def test_interpolation_by_speed(library):
    g = library.at(0.125)
    lo, hi = library.at(0.10), library.at(0.15)
    assert g.speed == 0.125
    assert abs(g.step_length - g.speed * g.step_time) < 1e-12
    assert g.periodicity_error() < 1e-12
    assert min(lo.step_length, hi.step_length) <= g.step_length <= max(lo.step_length, hi.step_length)
    assert np.all(np.diff(g.nodes["t"]) > 0) and abs(g.nodes["t"][-1] - g.step_time) < 1e-12
    assert g.provenance["interpolated_from"]
    with pytest.raises(ValueError, match="outside the library"):
        library.at(0.3)
    with pytest.raises(ValueError, match="node grids"):
        coarse = Gait(**{**_fields(lo), "n_single": 3, "n_double": 0})
        interpolate(lo, coarse, 0.12)


def _fields(g):
    return {k: getattr(g, k) for k in ("speed", "step_time", "single_time", "double_time", "step_length",
                                       "step_width", "n_single", "n_double", "nodes")}


def test_reference_repeats_the_step_mirrored(library):
    g = library.at(0.1)
    ref = GaitReference(g)
    t = np.arange(0.0, 4 * g.step_time, 0.001)                 # 1 kHz over four steps
    s = ref.sample(t)
    assert s.q.shape == (t.size, 10) and s.points.shape == (t.size, 6, 3)
    # continuous across the step boundaries (the mirror maps the end of one step onto the next)
    jumps = np.abs(np.diff(s.q, axis=0)).max()
    assert jumps < 0.02
    assert np.abs(np.diff(s.base_pos, axis=0)).max() < 1e-3
    # the base advances by one step length per step, on average at the speed
    one = ref.sample([0.0, g.step_time, 2 * g.step_time])
    assert np.allclose(np.diff(one.base_pos[:, 0]), g.step_length)
    assert abs(np.polyfit(t, s.com[:, 0], 1)[0] - g.speed) < 0.01 * g.speed + 1e-3
    # contact schedule: left stance, then right, alternating; never both feet in the air
    left, right = s.contact[:, 0], s.contact[:, 2]
    assert np.all(left | right)
    tds = ref.touchdowns(4 * g.step_time)
    assert [foot for _, foot, _ in tds[:3]] == ["r", "l", "r"]
    assert tds[0][2][0] == pytest.approx(g.step_length, abs=1e-6)
    # a stance foot stays on its foothold: at the nodes exactly, between them within 1 mm (the splines
    # use the nodes' finite-difference rates, which see the lift-off next to it)
    stance = s.points[s.contact[:, 0] & (t < g.step_time), 0]
    assert np.ptp(stance[:, 0]) < 1e-3 and np.ptp(stance[:, 2]) < 1e-3


def _write(tmp_path, d, name="g.json"):
    p = tmp_path / name
    p.write_text(json.dumps(d))
    return p


@pytest.fixture()
def stored_dict(library):
    return json.loads((LIBRARY_DIR / "bruce_gait_v0.100.json").read_text())


@pytest.mark.parametrize("edit,needle", [
    (lambda d: d.update(format="something"), "format"),
    (lambda d: d.update(version=99), "version"),
    (lambda d: d.pop("step_time"), "missing"),
    (lambda d: d["nodes"].pop("tau"), "nodes: missing arrays"),
    (lambda d: d["nodes"].update(x=d["nodes"]["x"][:-1]), "nodes.x: shape"),
    (lambda d: d["nodes"]["tau"][0].__setitem__(0, None), "nodes.tau"),
    (lambda d: d.update(speed="fast"), "speed: expected a finite number"),
    (lambda d: d["nodes"]["x"][-1].__setitem__(0, d["nodes"]["x"][-1][0] + 0.01), "periodicity"),
    (lambda d: d["nodes"]["contact"][0].__setitem__(2, True), "contact"),
    (lambda d: d.update(step_length=d["step_length"] * 2), "step_length"),
])
def test_bad_gait_files_give_clear_errors(tmp_path, stored_dict, edit, needle):
    edit(stored_dict)
    path = _write(tmp_path, stored_dict)
    with pytest.raises(GaitFileError, match=needle) as info:
        Gait.load(path)
    assert str(path) in str(info.value)


def test_unreadable_gait_files(tmp_path):
    with pytest.raises(GaitFileError, match="no such gait file"):
        Gait.load(tmp_path / "none.json")
    with pytest.raises(GaitFileError, match="directory"):
        Gait.load(tmp_path)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(GaitFileError, match="not valid JSON"):
        Gait.load(bad)
    with pytest.raises(GaitFileError, match="holds no gait files"):
        GaitLibrary.load(tmp_path / "empty" if (tmp_path / "empty").mkdir() is None else None)


def test_save_and_load_round_trip(tmp_path, library):
    g = library.at(0.15)
    again = Gait.load(g.save(tmp_path / "copy.json"))
    for k, v in g.nodes.items():
        assert np.array_equal(again.nodes[k], v)
    assert again.metrics == g.metrics and again.step_time == g.step_time
