"""Where the walking power goes: the MPC walker at 0.1 m/s, metered from 5 s to 10 s, on the plant as
modelled and with the joints' dry friction and damping turned off (``sim.joint_friction_scale``,
``sim.joint_damping_scale``), and in each run the power dissipated by joint friction, joint damping
and the floor contacts (figures to report; nothing is asserted here).

    python -m benchmarks.power_breakdown [--speed 0.1] [--duration 10] [--window-start 5] [--seeds 0,1]

Mechanical power is the bench's figure, sum |tau qdot| over the 10 leg joints; net is sum tau qdot over
all 16 joints (the work the motors put in). Dissipation is read from MuJoCo's constraint rows after each
step: -f v of the dry-friction rows (legs, arms), b qdot^2 of the damping, and -f v of the contact rows
(sliding and the soft contact's losses). Over a steady gait net ~ friction + damping + contact.
"""

from __future__ import annotations

import argparse

import mujoco
import numpy as np

from eco_mpc.energy import EnergyMeter
from eco_mpc.registry import make_controller
from eco_mpc.simulator import SimConfig, Simulator
from models import bruce_data as bd

PLANTS = {"as modelled": {}, "no dry friction": {"joint_friction_scale": 0.0},
          "no damping": {"joint_damping_scale": 0.0},
          "neither": {"joint_friction_scale": 0.0, "joint_damping_scale": 0.0}}
_CONTACT_TYPES = [int(getattr(mujoco.mjtConstraint, f"mjCNSTR_CONTACT_{kind}"))
                  for kind in ("FRICTIONLESS", "PYRAMIDAL", "ELLIPTIC")]
_FRICTION_DOF = int(mujoco.mjtConstraint.mjCNSTR_FRICTION_DOF)


def walk(sim_fields: dict, speed: float, duration_s: float, window_s: float, seed: int) -> dict:
    """One walk, metered over [window_s, duration_s]: mean powers (W) and whether it fell."""
    sim = Simulator(SimConfig(**sim_fields))
    m, d = sim.model, sim.data
    leg_dofs = np.zeros(m.nv, dtype=bool)
    leg_dofs[sim._vadr[: bd.N_LEG]] = True
    controller = make_controller("mpc")
    truth = sim.reset(controller.start_pose, seed)
    sensors = sim.sense()
    controller.reset(sensors)
    controller.set_command(speed)
    meter = EnergyMeter(dt=sim.dt)
    sums = dict.fromkeys(("net", "friction_legs", "friction_arms", "damping_legs", "damping_arms", "contact"), 0.0)
    n = 0
    for k in range(int(round(duration_s / sim.dt))):
        qvel = d.qvel.copy()  # the step's constraint rows are those of the state before it
        truth = sim.step(controller.step(sensors, sensors.t))
        sensors = sim.sense()
        if truth.t <= window_s + 1e-9:
            continue
        n += 1
        meter.update(truth.tau, truth.qdot)
        sums["net"] += float(truth.tau @ truth.qdot)
        rows = d.efc_type[: d.nefc]
        p = d.efc_force[: d.nefc] * d.efc_vel[: d.nefc]
        fr = rows == _FRICTION_DOF
        fr_dof = d.efc_id[: d.nefc][fr]
        sums["friction_legs"] -= float(p[fr][leg_dofs[fr_dof]].sum())
        sums["friction_arms"] -= float(p[fr][~leg_dofs[fr_dof]].sum())
        sums["contact"] -= float(p[np.isin(rows, _CONTACT_TYPES)].sum())
        damp = m.dof_damping * qvel * qvel
        sums["damping_legs"] += float(damp[leg_dofs].sum())
        sums["damping_arms"] += float(damp[~leg_dofs].sum())
    fell = truth.base_pos[2] < 0.6 * sim.nominal_base_height
    out = {k: v / max(n, 1) for k, v in sums.items()}
    out.update(mech=meter.summary(distance_m=0.0, mass_kg=sim.total_mass)["mech_power_w"], fell=bool(fell))
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speed", type=float, default=0.1)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--window-start", type=float, default=5.0)
    ap.add_argument("--seeds", default="0")
    args = ap.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    print(f"MPC walker at {args.speed:g} m/s, metered {args.window_start:g}-{args.duration:g} s, seeds {seeds}; W")
    print(f"{'plant':16s} {'mech |tau w|':>12s} {'net tau w':>10s} {'friction':>9s} {'(arms)':>7s} "
          f"{'damping':>8s} {'(arms)':>7s} {'contact':>8s}")
    for name, fields in PLANTS.items():
        runs = [walk(fields, args.speed, args.duration, args.window_start, s) for s in seeds]
        mean = {k: float(np.mean([r[k] for r in runs])) for k in runs[0] if k != "fell"}
        fell = sum(r["fell"] for r in runs)
        print(f"{name:16s} {mean['mech']:12.3f} {mean['net']:10.3f} {mean['friction_legs']:9.3f} "
              f"{mean['friction_arms']:7.3f} {mean['damping_legs']:8.3f} {mean['damping_arms']:7.3f} "
              f"{mean['contact']:8.3f}" + (f"  ({fell} fell)" if fell else ""))


if __name__ == "__main__":
    main()
