"""Lagrange multiplier trajectories on fixed sequences of J_C, against hand-computed values."""

import io

import pytest
import torch

from rl_bridge.constraints import (AdamMultiplier, GradientAscentMultiplier, MultiplierConfig, PIDMultiplier,
                                   make_multiplier)

torch.set_num_threads(1)
LIMIT = 1.0


def test_adam_multiplier_hand_computed():
    # loss -lambda (J - d) => g = -(J - d); Adam lr 0.1, betas (0.9, 0.999):
    # k=1 J=3:   g=-2, m=-0.2,    v=0.004,       m^=-2,        v^=4        -> step +0.1      lambda 0.1
    # k=2 J=2:   g=-1, m=-0.28,   v=0.004996,    m^=-1.473684, v^=2.499250 -> step +0.093218 lambda 0.193218
    # k=3 J=0.5: g=.5, m=-0.202,  v=0.005241004, m^=-0.745387, v^=1.748750 -> step +0.056366 lambda 0.249584
    # k=4 J=0:   g=1,  m=-0.0818, v=0.006235763, m^=-0.237860, v^=1.561281 -> step +0.019036 lambda 0.268620
    m = AdamMultiplier(MultiplierConfig(kind="adam", lr=0.1))
    got = [m.update(j, LIMIT) for j in (3.0, 2.0, 0.5, 0.0)]
    assert got == pytest.approx([0.1, 0.193218, 0.249584, 0.268620], abs=2e-6)


def test_adam_multiplier_projection_and_momentum():
    # k=1 J=0: g=+1, step -0.1 -> -0.1 projected to 0 (Adam continues from 0 with m=0.1, v=0.001)
    # k=2 J=3: g=-2, m=0.09-0.2=-0.11, v=0.000999+0.004=0.004999, m^=-0.578947, v^=2.500750 -> +0.036610
    m = AdamMultiplier(MultiplierConfig(kind="adam", lr=0.1))
    assert m.update(0.0, LIMIT) == 0.0
    assert m.update(3.0, LIMIT) == pytest.approx(0.036610, abs=2e-6)


def test_adam_steps_are_about_lr_whatever_the_violation():
    small = AdamMultiplier(MultiplierConfig(lr=1e-3))
    large = AdamMultiplier(MultiplierConfig(lr=1e-3))
    assert small.update(1.01, LIMIT) == pytest.approx(1e-3, rel=1e-5)
    assert large.update(1000.0, LIMIT) == pytest.approx(1e-3, rel=1e-5)


def test_gradient_ascent_hand_computed():
    m = GradientAscentMultiplier(MultiplierConfig(kind="gradient_ascent", lr=0.5))
    got = [m.update(j, LIMIT) for j in (3.0, 2.0, 0.0, 0.0, 0.0, 0.0)]
    # 0 + 0.5*2 = 1, + 0.5 = 1.5, - 0.5 = 1.0, 0.5, 0.0, then projected at 0 (not -0.5)
    assert got == pytest.approx([1.0, 1.5, 1.0, 0.5, 0.0, 0.0])


def test_pid_hand_computed():
    cfg = MultiplierConfig(kind="pid", kp=1.0, ki=0.5, kd=2.0, pid_delay=2, pid_p_ema=0.5, pid_d_ema=0.5)
    m = PIDMultiplier(cfg)
    got = [m.update(j, LIMIT) for j in (3.0, 1.0, 2.0, 0.0, 0.0)]
    # k  J  delta  I     P        Jbar     Jbar(k-2)  D      lambda
    # 1  3   2     1     1        1.5      0          1.5    1 + 1 + 3      = 5
    # 2  1   0     1     0.5      1.25     0          1.25   0.5 + 1 + 2.5  = 4
    # 3  2   1     1.5   0.75     1.625    1.5        0.125  0.75 + 1.5 + .25 = 2.5
    # 4  0  -1     1.0  -0.125    0.8125   1.25       0      -0.125 + 1     = 0.875
    # 5  0  -1     0.5  -0.5625   0.40625  1.625      0      max(0, -0.0625) = 0
    assert got == pytest.approx([5.0, 4.0, 2.5, 0.875, 0.0])
    assert m.integral == pytest.approx(0.5)
    m.update(0.0, LIMIT)
    m.update(0.0, LIMIT)
    assert m.integral == 0.0  # 0.5 - 0.5 - 0.5: the integral itself is kept >= 0


def test_pid_defaults_match_the_literature():
    cfg = MultiplierConfig(kind="pid")
    assert (cfg.kp, cfg.ki, cfg.kd, cfg.pid_delay) == (0.1, 0.01, 0.01, 10)


def test_max_value_caps_lambda():
    m = make_multiplier(MultiplierConfig(kind="gradient_ascent", lr=1.0, max_value=2.0))
    assert m.update(10.0, LIMIT) == 2.0


@pytest.mark.parametrize("kind", ["adam", "gradient_ascent", "pid"])
def test_state_round_trip_continues_identically(kind):
    cfg = MultiplierConfig(kind=kind, lr=0.1, pid_delay=3)
    a = make_multiplier(cfg)
    for j in (3.0, 2.0, 0.5):
        a.update(j, LIMIT)
    buf = io.BytesIO()
    torch.save(a.state_dict(), buf)
    buf.seek(0)
    b = make_multiplier(cfg)
    b.load_state_dict(torch.load(buf, weights_only=True))
    assert b.value == a.value
    assert [b.update(j, LIMIT) for j in (4.0, 0.0)] == [a.update(j, LIMIT) for j in (4.0, 0.0)]


def test_value_setter_and_kind_mismatch():
    m = make_multiplier(MultiplierConfig(kind="adam", lr=0.1))
    m.value = 0.7
    assert m.value == 0.7
    assert m.update(3.0, LIMIT) == pytest.approx(0.8, abs=1e-6)
    with pytest.raises(ValueError, match=">= 0"):
        m.value = -1.0
    with pytest.raises(ValueError, match="kind"):
        make_multiplier(MultiplierConfig(kind="pid")).load_state_dict(m.state_dict())


def test_config_validation_names_the_field():
    with pytest.raises(ValueError, match="MultiplierConfig.kind"):
        MultiplierConfig(kind="newton")
    with pytest.raises(ValueError, match="MultiplierConfig.lr"):
        MultiplierConfig(lr=0.0)
    with pytest.raises(ValueError, match="MultiplierConfig.init"):
        MultiplierConfig(init=-0.1)
    with pytest.raises(ValueError, match="MultiplierConfig.pid_delay"):
        MultiplierConfig(pid_delay=0)
    with pytest.raises(ValueError, match="MultiplierConfig.update_timing"):
        MultiplierConfig(update_timing="during")
