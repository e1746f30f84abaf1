"""The constraint objects against independent Pinocchio calls, and a QP grown by a task and a limit
without touching the assembler or the solver."""

from __future__ import annotations

import numpy as np
import pytest

from models import bruce_data as bd
from models.actuation import torque_envelope
from wbc.config import WBCConfig
from wbc.controller import WholeBodyController
from wbc.kinematics import WBCKinematics
from wbc.limits import (EQUALITY, FloatingBaseDynamics, FrictionPyramid, Limit, NormalForceBounds, TorqueEnvelope,
                        VariableLayout)
from wbc.targets import WBCTargets
from wbc.tasks import JointPostureTask

N_POINTS = len(bd.CONTACT_POINTS)


@pytest.fixture
def state(robot, make_random_state):
    rng = np.random.default_rng(11)
    q, v = make_random_state(rng)
    kin = WBCKinematics(robot)
    kin.update(q, v)
    x = rng.normal(0.0, 1.0, kin.nv + 3 * N_POINTS)
    return kin, VariableLayout(kin.nv, N_POINTS), q, v, x


def _inverse_dynamics(robot, kin, q, v, x):
    """rnea(q, v, vdot) - Jc^T f from a fresh Pinocchio data: every joint's generalized force."""
    pin = robot.pin
    tau = pin.rnea(robot.model, robot.model.createData(), q, v, x[: kin.nv])
    return tau - kin.Jc.T @ x[kin.nv:]


def test_floating_base_rows_are_the_unactuated_equations_of_motion(robot, state):
    kin, layout, q, v, x = state
    lim = FloatingBaseDynamics()
    rows, b, _ = lim.compute_rows(kin, layout)
    assert lim.kind == EQUALITY and rows.shape == (6, layout.n)
    # A x - b = M_b vdot + h_b - J_b^T f
    np.testing.assert_allclose(rows @ x - b, _inverse_dynamics(robot, kin, q, v, x)[:6], atol=1e-9)


def test_torque_envelope_rows_bound_the_motor_torques(robot, state):
    kin, layout, q, v, x = state
    g_env, h_env = torque_envelope()
    legs = kin.v_index[: bd.N_LEG]
    lim = TorqueEnvelope.from_one_sided(g_env, h_env, legs)
    assert lim.dim == 10  # the symmetric envelope pairs its 20 one-sided rows
    rows, lower, upper = lim.compute_rows(kin, layout)
    tau_legs = _inverse_dynamics(robot, kin, q, v, x)[legs]
    # lower <= rows x <= upper  <=>  G tau <= h for both halves of the envelope
    np.testing.assert_allclose(rows @ x - upper, g_env[:10] @ tau_legs - h_env[:10], atol=1e-9)
    np.testing.assert_allclose(lower - rows @ x, g_env[10:] @ tau_legs - h_env[10:], atol=1e-9)


def test_friction_and_normal_force_rows(state):
    kin, layout, *_ = state
    fric = FrictionPyramid(0.5, N_POINTS)
    rows, lower, upper = fric.compute_rows(kin, layout)
    f = np.zeros(layout.n)
    f[layout.force] = np.tile([3.0, -1.0, 10.0], N_POINTS)  # |fx| + |fy| = 4 <= mu fz = 5
    assert np.all(rows @ f <= upper) and np.all(np.isneginf(lower))
    f[layout.force_column(2, 0)] = 4.5  # point 2: |f_t| = 4.6 < 5 but |fx| + |fy| = 5.5: off the diamond
    # rows 4k + j are (+fx +fy, +fx -fy, -fx +fy, -fx -fy): only (+fx, -fy) of point 2 is violated
    assert np.flatnonzero(rows @ f > upper).tolist() == [9]
    np.testing.assert_allclose((rows @ f)[9], 4.5 + 1.0 - 5.0)
    f[layout.force_column(2, 0)] = 3.5  # (3.5, -1.5): |fx| + |fy| = mu fz, on that face
    f[layout.force_column(2, 1)] = -1.5
    np.testing.assert_allclose((rows @ f)[9], 0.0, atol=1e-12)
    # the square (rows +fx, -fx, +fy, -fy): (4.5, -1) at fz = 10 is inside, (5.5, -1) is out on +fx
    square = FrictionPyramid(0.5, N_POINTS, shape="square")
    rows_sq, _, upper_sq = square.compute_rows(kin, layout)
    f[layout.force_column(2, 0)], f[layout.force_column(2, 1)] = 4.5, -1.0
    assert np.all(rows_sq @ f <= upper_sq)
    f[layout.force_column(2, 0)] = 5.5
    assert np.flatnonzero(rows_sq @ f > upper_sq).tolist() == [8]
    with pytest.raises(ValueError, match="shape"):
        FrictionPyramid(0.5, N_POINTS, shape="round")
    normal = NormalForceBounds(N_POINTS, 1.0, 100.0)
    normal.set_contacts(np.array([True, True, False, False]), fz_min=np.array([0.0, 2.0, 5.0, 5.0]))
    rows, lower, upper = normal.compute_rows(kin, layout)
    np.testing.assert_array_equal(rows @ f, 10.0)
    np.testing.assert_array_equal(lower, [0.0, 2.0, 0.0, 0.0])
    np.testing.assert_array_equal(upper, [100.0, 100.0, 0.0, 0.0])


class KneeAccelerationBound(Limit):
    """|qddot_knee| <= a_max on both knees: a limit written outside the library."""

    name = "knee_acceleration"
    dim = 2

    def __init__(self, kin, a_max: float):
        self.cols = [int(kin.v_index[bd.JOINT_NAMES.index(f"knee_pitch_{s}")]) for s in "lr"]
        self.a_max = a_max

    def setup(self, layout, rows, lower, upper):
        rows[[0, 1], self.cols] = 1.0
        lower[:] = -self.a_max
        upper[:] = self.a_max

    def write(self, kin, rows, lower, upper):
        """Constant rows."""


def test_a_task_and_a_limit_added_from_outside(robot, standing_q):
    """A QP grown by one task (knees toward a bent posture, heavily weighted) and one limit (on
    the knees' acceleration): the limit binds, and nothing but the lists changed."""
    q, v = standing_q, np.zeros(robot.nv)
    plain = WholeBodyController(robot, WBCConfig())
    plain.kin.update(q, v)
    targets = WBCTargets(contact=np.ones(4, dtype=bool), com=plain.kin.com.copy(), posture=bd.POSES["vendor_stance"])
    knees = [bd.JOINT_NAMES.index(f"knee_pitch_{s}") for s in "lr"]
    bend = JointPostureTask("bend_knees", knees, plain.kin, kp=400.0, kd=40.0, weight=1e3)
    bent = bd.POSES["vendor_stance"].copy()
    bent[knees] -= 0.5
    bend.set_target(bent)
    free = WholeBodyController(robot, WBCConfig(), extra_tasks=[bend]).solve(q, v, targets)
    assert free.ok and np.max(np.abs(free.qddot[knees])) > 50.0
    wbc = WholeBodyController(robot, WBCConfig(), extra_tasks=[bend],
                              extra_limits=[KneeAccelerationBound(plain.kin, 20.0)])
    assert wbc.qp.n_in == plain.qp.n_in + 2 and wbc.problem.rows_of(bend) == slice(47, 49)
    sol = wbc.solve(q, v, targets)
    assert sol.ok
    assert np.max(np.abs(sol.qddot[knees])) == pytest.approx(20.0, abs=1e-6)


@pytest.mark.parametrize("legs_as", ["slice", "index array"])
def test_limits_rewritten_in_place_follow_the_kinematics_across_updates(robot, make_random_state, legs_as):
    """A limit keeps its row and kinematics views between writes: after the kinematics move to a
    new state, rows written into the same arrays equal freshly computed ones, bit for bit."""
    rng = np.random.default_rng(5)
    kin = WBCKinematics(robot)
    layout = VariableLayout(kin.nv, N_POINTS)
    lo = int(kin.v_index[0])
    legs = slice(lo, lo + bd.N_LEG) if legs_as == "slice" else kin.v_index[: bd.N_LEG]
    def make():
        return FloatingBaseDynamics(), TorqueEnvelope.from_one_sided(*torque_envelope(), legs)

    for lim, fresh in zip(make(), make()):
        rows, lower, upper = np.zeros((lim.dim, layout.n)), np.zeros(lim.dim), np.zeros(lim.dim)
        lim.setup(layout, rows, lower, upper)
        for _ in range(3):
            kin.update(*make_random_state(rng))
            lim.write(kin, rows, lower, upper)
            # a twin limit, so that the one under test keeps its views of these rows
            want_rows, want_lower, want_upper = fresh.compute_rows(kin, layout)
            np.testing.assert_array_equal(rows, want_rows)
            np.testing.assert_array_equal(lower, want_lower)
            if lim.kind != EQUALITY:
                np.testing.assert_array_equal(upper, want_upper)
