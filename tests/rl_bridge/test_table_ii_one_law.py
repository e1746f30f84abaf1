"""One law for Table II: a draw applied on the bench gives the very plant the training back end
builds from the same draw, and the bench's PD with the drawn gain factors and motor strength gives
the training back end's torques."""

import numpy as np
import pytest

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig, ActuatorInterface, actuator_torques
from eco_mpc.randomization import PLANT_KEYS, table_ii_draw
from eco_mpc.simulator import SimConfig, Simulator
from models import bruce_data as bd
from rl_bridge.env.batched_mujoco import MujocoCpuBackend

N_LEG = bd.N_LEG
FIELDS = ("geom_friction", "geom_solref", "body_mass", "body_ipos", "dof_frictionloss", "dof_armature")


@pytest.mark.parametrize("seed,scale", [(0, 1.0), (7, 1.0), (3, 0.5)])
def test_the_bench_plant_after_a_draw_is_the_training_plant_after_the_same_draw(seed, scale):
    sim = Simulator(SimConfig(randomization="table_ii", randomization_scale=scale))
    sim.reset("eco_default", seed=seed)
    draw = table_ii_draw(seed, scale)
    backend = MujocoCpuBackend(2)
    backend.apply_params(np.array([1]), {k: draw[k] for k in PLANT_KEYS if k in draw})
    trained = backend.models[1]
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(sim.model, name), getattr(trained, name), err_msg=name)
    # and the draw changed the plant: env 0, left nominal, differs from it
    assert not np.array_equal(backend.models[0].body_mass, trained.body_mass)
    assert not np.array_equal(backend.models[0].geom_friction, trained.geom_friction)


def test_the_bench_pd_with_the_drawn_factors_is_the_training_pd():
    """The training env forms Kp * f and passes the strength to the law; the bench scales the gains a
    controller commands by the same factors and keeps the strength in its actuator config."""
    draw = table_ii_draw(11)
    sim = Simulator(SimConfig(randomization="table_ii"), ActuatorConfig(limit="clamp", clamp_nm=bd.ECO_TORQUE_CLAMP))
    sim.reset("eco_default", seed=11)
    bench = ActuatorInterface(sim.actuators.config)
    kp_nom = np.tile(np.asarray(bd.ECO_KP_LEG, dtype=float), 2)
    kd_nom = np.tile(np.asarray(bd.ECO_KD_LEG, dtype=float), 2)
    rng = np.random.default_rng(0)
    q0 = bd.POSES["eco_default"]
    law = MujocoCpuBackend(1).actuator_config
    for _ in range(5):
        q = q0 + rng.normal(0.0, 0.1, 16)
        qdot = rng.normal(0.0, 2.0, 16)
        target = q0[:N_LEG] + rng.normal(0.0, 0.2, N_LEG)
        bench.reset(np.random.default_rng(0))
        bench.submit(ActuatorCommand(q_des=np.concatenate([target, q0[N_LEG:]]),
                                     kp=np.concatenate([kp_nom, np.zeros(6)]),
                                     kd=np.concatenate([kd_nom, np.zeros(6)])))
        got = bench.torques(q, qdot)
        want = actuator_torques(law, q[None], qdot[None], q_des=target[None],
                                kp=(kp_nom * draw["kp_factor"][0])[None], kd=(kd_nom * draw["kd_factor"][0])[None],
                                strength=draw["motor_strength"][:, None])[0]
        np.testing.assert_array_equal(got, want)
