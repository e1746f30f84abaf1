"""Each algorithm's policy loss on a fixed toy batch equals the hand-computed value.

Batch (B = 4), clip 0.2:
    r        = [0.5, 1.0, 1.5, 1.1]      clip(r) = [0.8, 1.0, 1.2, 1.1]
    A_R      = [1, -1, 2, -2]            min(r A, clip(r) A) = [0.5, -1, 2.4, -2.2] -> L_clip = -0.075
    A_C1     = [1, 2, -1, 0]             mean(r A_C1) = 0.25,   mean(max(r A, clip(r) A)) = 0.4
    A_C2     = [0.5, 0, 1, -1]           mean(r A_C2) = 0.1625, clipped form 0.2
    C2 (mirror cost of the batch) = 0.3
"""

import pytest
import torch

from rl_bridge.algorithms import (ALGORITHMS, AlgorithmConfig, CRPOConfig, IPOConfig, P3OConfig, PPOConfig,
                                  ShapingConfig, default_config, make_algorithm)
from rl_bridge.algorithms.losses import (clipped_surrogate_loss, cost_surrogate, gaussian_kl, value_loss)
from rl_bridge.constraints import CostConfig, MirrorConfig, MultiplierConfig
from rl_bridge.networks import ActorCritic

torch.set_num_threads(1)

RATIO = torch.tensor([0.5, 1.0, 1.5, 1.1])
ADV = torch.tensor([1.0, -1.0, 2.0, -2.0])
COST_ADV = torch.tensor([[1.0, 0.5], [2.0, 0.0], [-1.0, 1.0], [0.0, -1.0]])
MIRROR = torch.tensor(0.3)
REWARD_LOSS = 0.075


def neg(x):
    return -x


def build(name, mirror_mode="constraint", costs=None, **parts):
    ac = ActorCritic(2, 2, 2, actor_hidden=(4,), critic_hidden=(4,))
    costs = costs or CostConfig(names=("energy", "clearance"), limits=(1.0, 1.0))
    cfg = AlgorithmConfig(costs=costs, mirror=MirrorConfig(mode=mirror_mode, limit=0.05), **parts)
    return make_algorithm(name, ac, cfg, mirror_obs=neg, mirror_action=neg)


def loss_of(alg, measured):
    alg.measured = dict(measured)
    alg.before_policy_step()
    loss, _ = alg.policy_objective(RATIO, ADV, COST_ADV, MIRROR)
    return loss.item()


def test_surrogate_pieces():
    assert clipped_surrogate_loss(RATIO, ADV, 0.2).item() == pytest.approx(REWARD_LOSS)
    assert cost_surrogate(RATIO, COST_ADV, 0.2, clipped=False).tolist() == pytest.approx([0.25, 0.1625])
    assert cost_surrogate(RATIO, COST_ADV, 0.2, clipped=True).tolist() == pytest.approx([0.4, 0.2])


def test_value_loss_and_kl_hand_computed():
    v, v_old, ret = torch.tensor([1.0, 2.0]), torch.tensor([0.5, 2.5]), torch.tensor([2.0, 2.0])
    assert value_loss(v, v_old, ret, 0.2, clipped=False).item() == pytest.approx(0.5)
    # clipped values [0.7, 2.3] -> errors [1.69, 0.09]; worse of the two per sample -> mean 0.89
    assert value_loss(v, v_old, ret, 0.2, clipped=True).item() == pytest.approx(0.89)
    # KL(N(0,1) || N(1,2)) = log 2 + (1 + 1) / 8 - 1/2 per dim, two dims
    kl = gaussian_kl(torch.zeros(1, 2), torch.ones(1, 2), torch.ones(1, 2), 2 * torch.ones(1, 2))
    assert kl.item() == pytest.approx(2 * (0.693147 + 0.25 - 0.5), abs=1e-6)


def test_ppo_loss():
    alg = build("ppo", mirror_mode="off")
    assert loss_of(alg, {}) == pytest.approx(REWARD_LOSS)


def test_ppo_lagrangian_loss_eco_normalized():
    alg = build("ppo_lag")
    for mult, lam in zip(alg.multipliers, (0.5, 1.0, 2.0)):
        mult.value = lam
    alg.config.multiplier.update_timing = "after"  # keep the set multipliers for this step
    # [0.075 + 0.5 * 0.25 + 1.0 * 0.1625 + 2.0 * 0.3] / (1 + 3.5) = 0.9625 / 4.5
    assert loss_of(alg, {"energy": 2.0, "clearance": 2.0, "mirror": 1.0}) == pytest.approx(0.9625 / 4.5)


def test_ppo_lagrangian_clipped_cost_surrogate():
    alg = build("ppo_lag", mirror_mode="off",
                costs=CostConfig(names=("energy", "clearance"), limits=(1.0, 1.0), surrogate="clipped"),
                multiplier=MultiplierConfig(update_timing="after"))
    for mult, lam in zip(alg.multipliers, (0.5, 1.0)):
        mult.value = lam
    # [0.075 + 0.5 * 0.4 + 1.0 * 0.2] / 2.5
    assert loss_of(alg, {"energy": 0.0, "clearance": 0.0}) == pytest.approx(0.475 / 2.5)


def test_ppo_lagrangian_update_timing():
    before = build("ppo_lag", multiplier=MultiplierConfig(kind="gradient_ascent", lr=0.5, update_timing="before"))
    after = build("ppo_lag", multiplier=MultiplierConfig(kind="gradient_ascent", lr=0.5, update_timing="after"))
    measured = {"energy": 3.0, "clearance": 1.0, "mirror": 0.05}
    # "before": lambda = (1, 0, 0) already in this step; "after": the step still uses lambda = 0
    assert loss_of(before, measured) == pytest.approx((REWARD_LOSS + 0.25) / 2.0)
    assert loss_of(after, measured) == pytest.approx(REWARD_LOSS)
    after.after_policy_step()
    assert after.lambdas == pytest.approx([1.0, 0.0, 0.0])


def test_pid_lagrangian_uses_pid_multipliers():
    alg = build("pid_lag", multiplier=MultiplierConfig(kind="adam", kp=1.0, ki=0.5, kd=0.0, pid_p_ema=0.0))
    assert all(m.kind == "pid" for m in alg.multipliers)
    assert alg.variant()["config"]["multiplier"]["kind"] == "pid"
    # delta = (2, 0, -0.05): lambda = kp delta + ki delta (integral) = (1.5 * 2, 0, 0) = (3, 0, 0)
    loss = loss_of(alg, {"energy": 3.0, "clearance": 1.0, "mirror": 0.0})
    assert alg.lambdas == pytest.approx([3.0, 0.0, 0.0])
    assert loss == pytest.approx((REWARD_LOSS + 3.0 * 0.25) / 4.0)


def test_p3o_common_form():
    alg = build("p3o", p3o=P3OConfig(kappa=(1.0, 2.0, 3.0), variant="common"))
    # 0.075 + 1 relu(0.25 + 0.2) + 2 relu(0.1625 - 0.5) + 3 relu(0.3 - 0.05) = 0.075 + 0.45 + 0 + 0.75
    assert loss_of(alg, {"energy": 1.2, "clearance": 0.5, "mirror": 0.9}) == pytest.approx(1.275)


def test_p3o_paper_form():
    alg = build("p3o", p3o=P3OConfig(kappa=(1.0, 2.0, 3.0), variant="paper"),
                costs=CostConfig(names=("energy", "clearance"), limits=(1.0, 1.0), gamma_c=0.9))
    # 0.075 + relu(0.4 + 0.1 * 0.2) + 2 relu(0.2 + 0.1 * -0.5) + 3 relu(0.3 - 0.05) = 0.075 + 0.42 + 0.3 + 0.75
    assert loss_of(alg, {"energy": 1.2, "clearance": 0.5, "mirror": 0.9}) == pytest.approx(1.545)


def test_ipo_barrier_coefficients():
    alg = build("ipo", ipo=IPOConfig(kappa=(0.1, 0.1, 0.001), max_coef=10.0))
    # coefficients: 0.1 / (1 - 0.5) = 0.2; infeasible -> cap 10; 0.001 / (0.05 - 0.04) = 0.1
    loss = loss_of(alg, {"energy": 0.5, "clearance": 1.2, "mirror": 0.04})
    assert alg.coefficients == pytest.approx([0.2, 10.0, 0.1])
    assert loss == pytest.approx(0.075 + 0.2 * 0.25 + 10.0 * 0.1625 + 0.1 * 0.3)
    loss_of(alg, {"energy": 0.999, "clearance": 1.0, "mirror": 0.0})
    assert alg.coefficients == pytest.approx([10.0, 10.0, 0.02])  # 0.1 / 0.001 = 100 capped


def test_ipo_eco_variant():
    alg = build("ipo_eco", ipo=IPOConfig(kappa=(0.1, 0.1, 0.001), max_coef=10.0))
    # zero while feasible; 0.1 / (1.2 - 1) = 0.5 when violated
    loss = loss_of(alg, {"energy": 0.5, "clearance": 1.2, "mirror": 0.04})
    assert alg.coefficients == pytest.approx([0.0, 0.5, 0.0])
    assert loss == pytest.approx(0.075 + 0.5 * 0.1625)
    loss_of(alg, {"energy": 1.0, "clearance": 1.01, "mirror": 0.0})
    assert alg.coefficients == pytest.approx([10.0, 10.0, 0.0])  # at the limit, and 0.1/0.01 capped


def test_crpo_reward_step_within_tolerance():
    alg = build("crpo", crpo=CRPOConfig(eta=0.1))
    assert loss_of(alg, {"energy": 1.05, "clearance": 0.5, "mirror": 0.1}) == pytest.approx(REWARD_LOSS)
    assert alg.target == -1


def test_crpo_steps_on_one_violated_constraint_seeded():
    alg = build("crpo", crpo=CRPOConfig(eta=0.1), ppo=PPOConfig(seed=3))
    measured = {"energy": 1.2, "clearance": 0.5, "mirror": 0.2}  # violated: energy (0), mirror (2)
    picks, losses = [], []
    for _ in range(40):
        losses.append(loss_of(alg, measured))
        picks.append(alg.target)
    assert set(picks) == {0, 2}
    assert all(l == pytest.approx(0.25 if p == 0 else 0.3) for p, l in zip(picks, losses))
    again = build("crpo", crpo=CRPOConfig(eta=0.1), ppo=PPOConfig(seed=3))
    repeat = []
    for _ in range(40):
        loss_of(again, measured)
        repeat.append(again.target)
    assert repeat == picks


def test_shaped_ppo_reward():
    alg = build("ppo_shaped", mirror_mode="penalty", costs=CostConfig(names=("energy",), limits=(60.0,)),
                shaping=ShapingConfig(cost_weights=(-0.01,)))
    shaped = alg.shape_rewards(torch.tensor([1.0, 2.0]), torch.tensor([[10.0], [20.0]]))
    torch.testing.assert_close(shaped, torch.tensor([0.9, 1.8]))
    with pytest.raises(ValueError, match="cost_weights"):
        build("ppo_shaped", mirror_mode="penalty", shaping=ShapingConfig(cost_weights=(-0.01,)))


def test_registry_names_and_defaults():
    assert set(ALGORITHMS) == {"ppo", "ppo_shaped", "ppo_lag", "pid_lag", "p3o", "ipo", "ipo_eco", "crpo"}
    assert default_config("ppo_shaped").mirror.mode == "penalty"
    assert default_config("ppo_shaped").mirror.weight == 0.1
    assert default_config("ppo_lag").mirror.limit == 0.05
    assert default_config("ppo_lag").multiplier.lr == 1e-3
    assert default_config("pid_lag").multiplier.kind == "pid"
    with pytest.raises(ValueError, match="unknown algorithm"):
        default_config("trpo")
    with pytest.raises(ValueError, match="unknown algorithm"):
        make_algorithm("trpo", None)


def test_variant_is_logged():
    alg = build("p3o", p3o=P3OConfig(variant="common"))
    v = alg.variant()
    assert v["algorithm"] == "p3o"
    assert v["config"]["p3o"]["variant"] == "common"
    assert "P3O" in v["summary"]


def test_bad_configurations_are_rejected():
    with pytest.raises(ValueError, match="needs at least one constraint"):
        build("ppo_lag", mirror_mode="off", costs=CostConfig())
    with pytest.raises(ValueError, match="MirrorConfig.mode"):
        build("ppo", mirror_mode="constraint")
    with pytest.raises(ValueError, match="needs mirror_obs"):
        make_algorithm("ppo_lag", ActorCritic(2, 2, 2, (4,), (4,)), default_config("ppo_lag"))
    with pytest.raises(ValueError, match="num_costs"):
        build("ppo_lag", costs=CostConfig(names=("energy",), limits=(1.0,), advantage="critic"))
    with pytest.raises(ValueError, match="P3OConfig.kappa"):
        P3OConfig(kappa=0.0)
    with pytest.raises(ValueError, match="3 values"):
        build("p3o", p3o=P3OConfig(kappa=(1.0, 2.0)))
    with pytest.raises(ValueError, match="PPOConfig.clip_param"):
        PPOConfig(clip_param=1.5)
    with pytest.raises(ValueError, match="PPOConfig.schedule"):
        PPOConfig(schedule="cosine")
