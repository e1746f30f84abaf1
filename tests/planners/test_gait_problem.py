"""The gait NLP: settings are checked, and a small problem (a coarse grid) converges from the
kinematic guess in CI time to a gait that meets its constraints, checked against Pinocchio."""

import numpy as np
import pytest

from models import bruce_data as bd
from planners.gait import GaitProblem, GaitSettings, GaitSettingsError, solution_to_gait, validate
from planners.gait.mirror import coordinate_matrix
from planners.gait.problem import boundary_contacts, initial_guess
from planners.gait.verify import verify


@pytest.mark.parametrize("change,needle", [({"clearance": 0.005}, "clearance"), ({"speed": 0.0}, "speed"),
                                           ({"weights": {"jerk": 1.0}}, "regulariser"),
                                           ({"single_time": (0.3, 0.2)}, "single_time"),
                                           ({"knee_max": 0.1}, "knee_max")])
def test_bad_settings_are_named(change, needle):
    with pytest.raises(GaitSettingsError, match=needle):
        GaitSettings(**change).check()


def test_settings_round_trip():
    s = GaitSettings(speed=0.15, n_single=12, weights={"torque_rate": 1e-6})
    again = GaitSettings.from_dict(s.to_dict())
    assert again == s
    with pytest.raises(GaitSettingsError, match="unknown"):
        GaitSettings.from_dict({"speeed": 0.1})


def test_boundary_contacts_are_the_touchdown_and_lift_off_nodes():
    s = GaitSettings(n_single=8, n_double=2)
    assert boundary_contacts(s) == [(8, 2), (8, 3), (9, 0), (9, 1)]
    # without double support the left foot lands (mirrored) at node 0 and lifts after node N-1
    assert boundary_contacts(GaitSettings(n_single=8, n_double=0)) == [(0, 0), (0, 1), (7, 0), (7, 1)]


def test_initial_guess_is_kinematically_consistent():
    s = GaitSettings(n_single=6, n_double=1)
    problem = GaitProblem(s)
    guess = initial_guess(s, problem.dyn)
    x = guess["X"]
    length = s.speed * (guess["t_single"] + guess["t_double"])
    mirrored = coordinate_matrix() @ x[:, 0]
    mirrored[0] += length
    assert np.abs(x[:, -1] - mirrored).max() < 1e-12
    pts = np.asarray(problem.dyn.points(x[:, 3])).reshape(8, 3)
    assert abs(pts[0, 0] - bd.TOE_XYZ[0]) < 1e-6 and abs(pts[0, 2] - bd.CONTACT_SPHERE_RADIUS) < 1e-6


@pytest.fixture(scope="module")
def small_gait():
    settings = GaitSettings(speed=0.1, n_single=6, n_double=1, max_iter=300)
    problem = GaitProblem(settings)
    seen = []
    solution = problem.solve(progress=lambda *a: seen.append(a), progress_every=50)
    return settings, solution, solution_to_gait(solution, problem.dyn, {"commit": "test"}), seen


def test_small_optimisation_converges(small_gait):
    settings, sol, gait, seen = small_gait
    assert sol.stats["success"], sol.stats["stages"]
    assert [st["stage"] for st in sol.stats["stages"]] == ["torque", "energy_smooth", "energy"]
    assert sol.stats["constraint_violation"] < 1e-6
    assert seen and seen[0][0] == "torque"          # the progress callback ran
    assert sol.objective > 0 and np.isfinite(sol.objective)


def test_small_gait_meets_its_constraints(small_gait):
    settings, sol, gait, _ = small_gait
    assert validate(gait) == []
    # the speed is an equality; the step and its mirror image repeat
    assert abs(gait.step_length - settings.speed * gait.step_time) < 1e-12
    assert gait.periodicity_error() < 1e-7
    # swing clearance >= 1 cm in the middle of the swing (toe and heel sphere bottoms)
    ns = settings.n_single
    window = [k for k in range(ns) if 0.3 * ns <= k <= 0.7 * ns]
    swing_bottom = gait.nodes["points"][window, 2:4, 2] - bd.CONTACT_SPHERE_RADIUS
    assert swing_bottom.min() > 0.01 - 1e-6
    assert gait.metrics["swing_apex_m"] >= 0.01 - 1e-6
    # the actuators pay at least for the joint friction (the energy balance)
    m = gait.metrics
    assert m["net_power_w"] >= m["friction_power_w"] - 1e-6
    assert m["predicted_power_w"] >= m["net_power_w"] - 1e-9
    # and Pinocchio agrees that the motion is dynamically feasible
    check = verify(gait)
    assert check["dynamics"] < 1e-6 and check["torque"] < 1e-6 and check["foothold"] < 1e-6
    assert check["friction_cone"] < 1e-5 and check["motor_envelope"] < 1e-6 and check["swing_force"] == 0.0
