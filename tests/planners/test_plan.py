import numpy as np
import pytest

from models.bruce_data import SOLE_DEPTH
from planners.config import StepPlannerConfig
from planners.lip import com_propagate
from planners.plan import WalkPlan, plan_offline

START_WALK_STOP = [(0.0, 0.0, 0.0, 0.0), (0.4, 0.15, 0.0, 0.0), (3.0, 0.0, 0.0, 0.0)]


@pytest.fixture(scope="module")
def walk():
    return plan_offline(START_WALK_STOP, 6.0)


def test_start_walk_stop(walk):
    t, side = walk.t, walk.stance_side
    cfg = StepPlannerConfig()
    # stands until the command, walks, then stands again at the end
    assert np.all(side[t < 0.4] == "d")
    assert np.all(side[-50:] == "d")
    walking = (side != "d")
    assert walking.sum() * 0.002 > 2.5
    # single support alternates l / r; footsteps alternate sides in time order
    assert set(np.unique(side)) == {"d", "l", "r"}
    moving = [s for s in walk.step_side]
    assert all(a != b for a, b in zip(moving[2:-2], moving[3:-1]))
    # it moved forward by about the commanded speed times the walking time (after the filter)
    assert 0.25 < walk.com[-1, 0] < 0.55
    # at rest at the end, between the feet
    assert np.linalg.norm(walk.com_vel[-1]) < 0.02
    last_l = walk.step_xy[walk.step_side == "l"][-1]
    last_r = walk.step_xy[walk.step_side == "r"][-1]
    mid = 0.5 * (last_l + last_r)
    np.testing.assert_allclose(walk.dcm[-1], mid, atol=0.02)
    # step durations within the planner's bounds, and the planner never failed
    assert np.all(walk.step_duration >= cfg.step_time_min - 1e-9)
    assert np.all(walk.step_duration <= cfg.step_time_max + 0.002 + 1e-9)
    assert walk.meta["n_failures"] == 0 and walk.meta["fell_at"] is None


def test_lip_consistency_of_samples(walk):
    """Between two samples the CoM follows the LIP closed form with the logged CoP."""
    w = StepPlannerConfig().omega
    for i in (300, 800, 1200, 2000):
        c, cd = com_propagate(walk.com[i], walk.com_vel[i], walk.cop[i], 0.002, w)
        np.testing.assert_allclose(c, walk.com[i + 1], atol=1e-12)
        np.testing.assert_allclose(cd, walk.com_vel[i + 1], atol=1e-12)
    np.testing.assert_allclose(walk.dcm, walk.com + walk.com_vel / w, atol=1e-12)


def test_swing_samples_touch_down_at_footsteps(walk):
    # at each touchdown the swing reference is at the new footstep, 2 mm below the ankle height
    starts = walk.step_t_start
    for k in range(3, len(starts) - 3):
        i = int(round(starts[k] / 0.002)) - 1
        if walk.stance_side[i] == "d":
            continue
        np.testing.assert_allclose(walk.swing_pos[i, :2], walk.step_xy[k], atol=1e-3)
    z = walk.swing_pos[:, 2]
    assert np.nanmax(z) == pytest.approx(SOLE_DEPTH + 0.035, abs=1e-6)  # ankle on flat ground + apex
    assert np.all(np.isnan(z[walk.stance_side == "d"]))


def test_save_load_round_trip(walk, tmp_path):
    path = tmp_path / "walk.npz"
    walk.save(path)
    back = WalkPlan.load(path)
    for name in ("step_side", "step_xy", "step_yaw", "step_t_start", "step_t_end", "t", "com",
                 "dcm", "cop", "stance_side", "swing_pos", "commands", "step_duration"):
        np.testing.assert_array_equal(getattr(back, name), getattr(walk, name))
    assert back.meta == walk.meta
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    with pytest.raises(ValueError, match="missing"):
        WalkPlan.load(tmp_path / "other.npz")


def test_plot_writes_png(walk, tmp_path):
    path = tmp_path / "walk.png"
    walk.plot(path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_turning_plan_turns():
    plan = plan_offline([(0.0, 0.1, 0.0, 0.5)], 4.0, stop_when_idle=False)
    # the feet yaw follows the yaw rate (after the per-step command filter) and the path curves left
    assert plan.step_yaw[-1] > 1.0
    assert plan.com[-1, 1] > 0.05
    assert plan.meta["n_failures"] == 0


def test_command_validation():
    with pytest.raises(ValueError, match="sorted"):
        plan_offline([(1.0, 0.1, 0, 0), (0.0, 0, 0, 0)], 1.0)
    with pytest.raises(ValueError, match="positive"):
        plan_offline([(0.0, 0.1, 0, 0)], -1.0)
