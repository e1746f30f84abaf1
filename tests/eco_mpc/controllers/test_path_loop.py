"""The walker's lateral path loop: hand-computed updates, its bounds, its poles, and the walker
closing it on the bench."""

import math

import numpy as np
import pytest

from eco_mpc.controllers.walker import MPCWalker, WalkerConfig
from eco_mpc.controllers.walker.path_loop import PathLoop
from eco_mpc.runner import CommandEvent, run_controller
from eco_mpc.verdict import yaw_of

KP, KI, UMAX, TS = 0.3, 0.03, 0.1, 0.28


def test_two_touchdowns_by_hand_one_of_them_after_a_quarter_turn():
    loop = PathLoop(KP, KI, UMAX, TS)
    assert loop.touchdown([0.0, 0.0, 0.4], 0.0, 0.3, 0.1) == 0.0  # the first touchdown starts the path
    assert (loop.offset, loop.integral) == (0.0, 0.0)
    # heading 0: the left axis is +y; the midpoint went 1 cm left, no vy commanded
    u = loop.touchdown([0.04, 0.01], 0.28, 0.0, 0.0)
    assert loop.offset == pytest.approx(0.01)
    assert loop.integral == pytest.approx(0.01)
    assert u == pytest.approx(-(0.3 * 0.01 + 0.03 * 0.01) / 0.28)  # -0.0117857 m/s
    # heading pi/2: the left axis is -x; the midpoint moved (-0.02, 0.04): 2 cm left of the path, of
    # which vy = 0.05 m/s over 0.28 s commanded 1.4 cm
    u = loop.touchdown([0.02, 0.05], 0.56, math.pi / 2, 0.05)
    assert loop.offset == pytest.approx(0.01 + 0.02 - 0.014)
    assert loop.integral == pytest.approx(0.01 + 0.016)
    assert u == pytest.approx(-(0.3 * 0.016 + 0.03 * 0.026) / 0.28)  # -0.0199286 m/s
    # in the frame the planner reads it: the stance foot's heading, here 0.1 rad right of psi_ref
    ux, uy = loop.command_in(math.pi / 2 - 0.1, math.pi / 2)
    assert (ux, uy) == pytest.approx((-math.sin(0.1) * u, math.cos(0.1) * u))
    assert loop.command_in(1.0, 1.0) == pytest.approx((0.0, u))


def test_the_correction_is_bounded_and_the_integral_does_not_wind_up():
    loop = PathLoop(KP, KI, UMAX, TS)
    loop.touchdown([0.0, 0.0], 0.0, 0.0, 0.0)
    for k in range(1, 50):
        u = loop.touchdown([0.0, 1.0], 0.28 * k, 0.0, 0.0)  # held 1 m left of the path
        assert u == -UMAX
    assert loop.integral == pytest.approx(UMAX * TS / KI)  # 0.933 m, not 49 m
    # back on the path, the integral alone asks for at most u_max
    assert loop.touchdown([0.0, 0.0], 0.28 * 50, 0.0, 0.0) == pytest.approx(-UMAX)


def test_a_steady_lateral_disturbance_leaves_no_offset_at_the_documented_poles():
    """Closed on e_{k+1} = e_k + Ts (u_k + d): the offset decays at the roots of
    z^2 - (2 - k_p - k_i) z + (1 - k_p) and the integral takes up d (a P-only loop keeps Ts d / k_p)."""
    d, Ts = 0.04, TS
    offsets = {}
    for ki in (KI, 0.0):
        loop = PathLoop(KP, ki, UMAX, Ts)
        loop.touchdown([0.0, 0.0], 0.0, 0.0, 0.0)
        y, u, e = 0.0, 0.0, []
        for k in range(1, 80):
            y += Ts * (u + d)
            u = loop.touchdown([0.0, y], Ts * k, 0.0, 0.0)
            e.append(loop.offset)
        offsets[ki] = np.array(e)
    assert abs(offsets[KI][-1]) < 1e-4
    assert offsets[0.0][-1] == pytest.approx(Ts * d / KP, rel=1e-3)
    poles = np.roots([1.0, -(2.0 - KP - KI), 1.0 - KP])
    rho = np.abs(poles).max()
    assert rho == pytest.approx(math.sqrt(1.0 - KP))  # complex pair: |z|^2 = 1 - k_p
    ki_double = 2.0 - KP - 2.0 * math.sqrt(1.0 - KP)  # 0.0267: the two poles meet
    assert np.roots([1.0, -(2.0 - KP - ki_double), 1.0 - KP]) == pytest.approx([math.sqrt(1.0 - KP)] * 2, abs=1e-6)
    # the error envelope shrinks by rho per step: from step 20 to 60, by rho^40 (times the
    # oscillation's phase factor, at most a few)
    assert np.abs(offsets[KI][55:65]).max() < 5.0 * rho**40 * np.abs(offsets[KI][15:25]).max()


def test_path_settings_are_validated():
    with pytest.raises(ValueError, match="path_gain"):
        WalkerConfig(path_gain=1.5)
    with pytest.raises(ValueError, match="path_correction_max"):
        WalkerConfig(path_correction_max=-0.1)
    with pytest.raises(ValueError, match="path_integral_gain=0.05 needs path_gain"):
        WalkerConfig(path_gain=0.0, path_integral_gain=0.05)
    with pytest.raises(ValueError, match="step_time"):
        PathLoop(KP, KI, UMAX, 0.0)
    WalkerConfig(path_gain=0.0, path_integral_gain=0.0)  # the loop off


def test_the_walker_steps_back_onto_its_path():
    """Mid-walk the loop is told the walker stands 4 cm left of its path. Against the same walk
    without that (the runs are the same up to it), 16 steps later the feet's midline is about 4 cm
    further right, in the walker's estimate and in the simulator's truth (the response overshoots:
    -5.4 cm when measured, settling back to -4.0 cm in about 30 steps), and the offset the loop sees
    is back to within 2 cm of the plain walk's: the loop has stepped the walker back onto its path.
    Without the loop neither run would move. The walker takes the floor as level here
    (ground_slope_memory = 0), so that the pair isolates the loop: the slope estimate, fed by the
    IMU's tilt bias on this seed, shifts the gait's phase, and the sample 16 steps on then falls at
    another point of the same ringing (-6.8 cm; over steps 10-42 of a 12 s pair the difference swings
    between -1.3 and -7.2 cm with the estimate on or off)."""
    shift, kicked_at = 0.04, 6
    runs = [_walk_with_offset_kick(shift if kick else 0.0, kicked_at) for kick in (False, True)]
    (plain, r_plain), (kicked, r_kicked) = runs
    assert not r_plain.summary["fell"] and not r_kicked.summary["fell"]
    assert kicked.steps >= kicked_at + 12
    psi = plain.heading_ref
    left = np.array([-math.sin(psi), math.cos(psi)])
    moved = float(left @ (_midline(kicked.actual_footsteps[-2:]) - _midline(plain.actual_footsteps[-2:])))
    assert -1.6 * shift < moved < -0.75 * shift
    assert kicked.path.offset == pytest.approx(plain.path.offset, abs=0.5 * shift)
    # the truth: the base's mean position over the last gait cycle (two steps), on the left axis of the
    # true mean heading (the estimate's frame is turned by the IMU's yaw bias)
    t = r_plain.trajectory["t"]
    last = t > t[-1] - 2 * plain.step_time
    psi_true = np.mean(np.unwrap([yaw_of(q) for q in r_plain.trajectory["base_quat"][last]]))
    left_true = np.array([-math.sin(psi_true), math.cos(psi_true)])
    base = [r.trajectory["base_pos"][last, :2].mean(axis=0) for r in (r_plain, r_kicked)]
    assert -1.6 * shift < float(left_true @ (base[1] - base[0])) < -0.75 * shift


def _walk_with_offset_kick(shift: float, at_step: int):
    """A 6 s walk at 0.1 m/s (seed 0, level floor model) whose path loop has ``shift`` (m) added to
    its offset once, on the tick its ``at_step``-th step lands."""
    walker = MPCWalker(WalkerConfig(ground_slope_memory=0.0))
    step, done = walker.step, []

    def stepping(state, t):
        if walker.steps == at_step and not done:
            walker.path.offset += shift
            done.append(t)
        return step(state, t)

    walker.step = stepping
    return walker, run_controller(walker, 6.0, seed=0, commands=[CommandEvent(0.0, 0.1)])


def _midline(footsteps) -> np.ndarray:
    return np.mean([[f["x"], f["y"]] for f in footsteps], axis=0)
