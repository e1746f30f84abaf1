"""Table I reward terms on hand-made states, hand-computed; the gait schedule; the energy limit units."""

import math

import numpy as np
import pytest

from rl_bridge.env import RewardConfig, energy_limit_for_estimate
from rl_bridge.env.rewards import REWARD_TERMS, RewardInputs, compute_rewards, stance_mask

Q0 = np.array([0.0, 0.39, 0.0, -0.64, 0.3] * 2)


def _inputs(**over):
    base = dict(command=np.array([[0.1, 0.0, 0.2]]), lin_vel_body=np.array([[0.1, 0.0, 0.0]]),
                ang_vel_body=np.array([[0.0, 0.0, 0.2]]), roll_pitch=np.zeros((1, 2)),
                gravity_body=np.array([[0.0, 0.0, -1.0]]), base_height=np.array([0.45]), q_leg=Q0[None].copy(),
                q0_leg=Q0, foot_contact=np.array([[True, False]]), foot_first_contact_air_time=np.zeros((1, 2)),
                foot_speed=np.zeros((1, 2)), foot_height=np.array([[0.0, 0.03]]), foot_force=np.array([[40.0, 0.0]]),
                stance_mask=np.array([[True, False]]), self_collisions=np.array([0]), action=np.zeros((1, 10)),
                last_action=np.zeros((1, 10)), last_last_action=np.zeros((1, 10)))
    base.update(over)
    return RewardInputs(**base)


CFG = RewardConfig()


def term(name, **over):
    return float(REWARD_TERMS[name](_inputs(**over), CFG)[0])


def test_perfect_state_gets_the_maximum_of_the_bounded_terms():
    assert term("tracking_lin_vel") == 1.0
    assert term("tracking_ang_vel") == 1.0
    assert term("orientation") == 1.0
    assert term("default_joint_pos") == 1.0
    assert term("base_height") == 1.0
    assert term("feet_contact_number") == 1.0
    assert term("foot_clearance") == 1.0  # right foot swings at exactly 0.03 m
    assert term("feet_contact_forces") == 0.0
    assert term("action_smoothness") == 0.0


def test_terms_by_hand():
    # lin vel error (0.1 - 0.3, 0 - 0.1): ||e||^2 = 0.05 -> exp(-10 * 0.05)
    assert term("tracking_lin_vel", lin_vel_body=np.array([[0.3, 0.1, 5.0]])) == pytest.approx(math.exp(-0.5))
    assert term("tracking_ang_vel", ang_vel_body=np.array([[9.0, 9.0, 0.5]])) == pytest.approx(math.exp(-10 * 0.09))
    # touchdown after 0.7 s in the air pays min(0.7, 0.5)
    assert term("feet_air_time", foot_first_contact_air_time=np.array([[0.7, 0.2]])) == pytest.approx(0.7)
    assert term("foot_contact_velocity", foot_speed=np.array([[0.25, 4.0]])) == pytest.approx(0.5)
    assert term("foot_clearance", foot_height=np.array([[0.0, 0.045]])) == 0.0
    assert term("feet_contact_number", foot_contact=np.array([[True, True]])) == 0.5
    rp = np.array([[0.1, -0.2]])
    g = np.array([[0.1, 0.0, -0.99]])
    expected = 0.5 * (math.exp(-10 * 0.05) + math.exp(-20 * 0.01))
    assert term("orientation", roll_pitch=rp, gravity_body=g) == pytest.approx(expected)
    assert term("feet_contact_forces", foot_force=np.array([[70.0, 55.0]])) == pytest.approx(25.0)
    q = Q0.copy()
    q[0], q[7], q[1] = 0.1, -0.05, 1.0  # hip pitch is not part of the term
    assert term("default_joint_pos", q_leg=q[None]) == pytest.approx(math.exp(-100 * 0.0125))
    assert term("base_height", base_height=np.array([0.40])) == pytest.approx(math.exp(-100 * 0.0025))
    assert term("self_collision", self_collisions=np.array([2])) == 2.0
    a, a1, a2 = np.full((1, 10), 1.0), np.full((1, 10), 0.5), np.zeros((1, 10))
    # |a - a1|^2 = 2.5, |a - 2 a1 + a2|^2 = 0, 0.05 sum|a| = 0.5
    assert term("action_smoothness", action=a, last_action=a1, last_last_action=a2) == pytest.approx(3.0)


def test_total_is_the_scaled_sum_and_respects_config():
    x = _inputs(lin_vel_body=np.array([[0.3, 0.1, 0.0]]))
    total, terms = compute_rewards(x, CFG, 0.01)
    assert total[0] == pytest.approx(sum(v[0] for v in terms.values()))
    assert terms["tracking_lin_vel"][0] == pytest.approx(1.2 * 0.01 * math.exp(-0.5))
    only = RewardConfig(scales={"base_height": 2.0}, scale_by_dt=False)
    total, terms = compute_rewards(x, only, 0.01)
    assert list(terms) == ["base_height"] and total[0] == pytest.approx(2.0)
    neg = RewardConfig(scales={"self_collision": -1.0}, only_positive=True, scale_by_dt=False)
    assert compute_rewards(_inputs(self_collisions=np.array([3])), neg, 0.01)[0][0] == 0.0
    with pytest.raises(ValueError, match="unknown reward terms"):
        RewardConfig(scales={"walk_nicely": 1.0})


def test_stance_schedule():
    m = stance_mask(np.array([0.25, 0.75, 0.0, 0.5]))
    np.testing.assert_array_equal(m, [[True, False], [False, True], [True, True], [True, True]])


def test_energy_limit_units():
    assert energy_limit_for_estimate(60.0, "episodic_sum", 2400) == 60.0
    assert energy_limit_for_estimate(60.0, "per_step", 2400) == pytest.approx(0.025)  # 2.5 W x 10 ms
    g = 0.9
    assert energy_limit_for_estimate(60.0, "discounted", 3, g) == pytest.approx(20.0 * (1 + g + g * g))
    with pytest.raises(ValueError, match="unknown cost estimate"):
        energy_limit_for_estimate(60.0, "mean", 2400)
    with pytest.raises(ValueError, match="energy limit"):
        energy_limit_for_estimate(-1.0, "per_step", 2400)


def test_eco_code_extra_terms_by_hand():
    from rl_bridge.env.config import ECO_CODE_EXTRA_SCALES, TABLE_I_SCALES, reward_preset

    # track_vel_hard: e_v = |(0.1, 0) - (0.0, 0.0)| = 0.1, e_w = |0.2 - 0.0| = 0.2
    still = dict(lin_vel_body=np.zeros((1, 3)), ang_vel_body=np.zeros((1, 3)))
    expected = 0.5 * (math.exp(-1.0) + math.exp(-2.0)) - 0.2 * 0.3
    assert term("track_vel_hard", **still) == pytest.approx(expected)
    assert term("track_vel_hard") == pytest.approx(1.0)
    # low_speed under a 0.1 m/s command: 0.04 m/s too slow -1, 0.06 in band +1.2, 0.15 too fast 0, backwards -2
    assert term("low_speed", **still) == -2.0  # sign(0) != sign(0.1): the ECO code counts standing as a mismatch
    assert term("low_speed", lin_vel_body=np.array([[0.04, 0.0, 0.0]])) == -1.0
    assert term("low_speed", lin_vel_body=np.array([[0.06, 0.0, 0.0]])) == 1.2
    assert term("low_speed", lin_vel_body=np.array([[0.15, 0.0, 0.0]])) == 0.0
    assert term("low_speed", lin_vel_body=np.array([[-0.1, 0.0, 0.0]])) == -2.0
    assert term("low_speed", command=np.array([[0.04, 0.0, 0.0]]), **still) == 0.0  # below the command floor
    # vel_mismatch_exp: v_z 0.2, w_xy (0.3, 0.4) -> (exp(-0.4) + exp(-2.5)) / 2
    assert term("vel_mismatch_exp", lin_vel_body=np.array([[0.1, 0.0, 0.2]]),
                ang_vel_body=np.array([[0.3, 0.4, 0.2]])) == pytest.approx(0.5 * (math.exp(-0.4) + math.exp(-2.5)))
    # base_acc: |(0.3, 0, 0, 0, 0.4, 0)| = 0.5 -> exp(-1.5)
    assert term("base_acc", base_vel_change=np.array([[0.3, 0, 0, 0, 0.4, 0]])) == pytest.approx(math.exp(-1.5))
    # feet_distance with (0.10, 0.25): 0.14 apart is inside; 0.06 apart is 0.04 short; 0.30 apart 0.05 long
    feet = lambda d: np.array([[[0.0, d / 2], [0.0, -d / 2]]])  # noqa: E731
    assert term("feet_distance", foot_pos_xy=feet(0.14)) == pytest.approx(1.0)
    assert term("feet_distance", foot_pos_xy=feet(0.06)) == pytest.approx(0.5 * (math.exp(-4.0) + 1.0))
    assert term("feet_distance", foot_pos_xy=feet(0.30)) == pytest.approx(0.5 * (1.0 + math.exp(-5.0)))
    with pytest.raises(ValueError, match="foot_pos_xy"):
        term("feet_distance")
    eco = reward_preset("eco_code")
    assert eco.only_positive and eco.scales == {**TABLE_I_SCALES, **ECO_CODE_EXTRA_SCALES}
    assert reward_preset("table_i").scales == TABLE_I_SCALES and not reward_preset("table_i").only_positive
    with pytest.raises(ValueError, match="unknown reward preset"):
        reward_preset("mine")
    with pytest.raises(ValueError, match="feet_distance_range_m"):
        RewardConfig(feet_distance_range_m=(0.3, 0.1))


def test_the_env_feeds_the_eco_code_terms():
    from rl_bridge.env import BruceEnv, EnvConfig
    from rl_bridge.env.config import ECO_CODE_EXTRA_SCALES, reward_preset

    env = BruceEnv(EnvConfig(num_envs=2, rewards=reward_preset("eco_code"), seed=1))
    env.reset()
    for _ in range(3):
        _, _, rewards, _, _, _, info = env.step(np.zeros((2, 10)))
        assert np.all(rewards >= 0.0) and set(ECO_CODE_EXTRA_SCALES) <= set(info["reward_terms"])
    # a zero-action robot under a 0.1 m/s command is too slow (-1) or going backwards (-2), each scaled
    # by 0.2 and the 10 ms step
    assert -2.0 * 0.002 - 1e-12 <= info["reward_terms"]["low_speed"] <= -1.0 * 0.002 + 1e-12
    env.close()
