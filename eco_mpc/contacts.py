"""The contact read-out, written once: the floor contacts of one MuJoCo plant binned into the four
toe/heel slots (``models.CONTACT_POINTS``), the floor's force on each in the world frame, whether
anything else touches the floor, and how many robot-robot contacts there are.

The bench (:meth:`eco_mpc.simulator.Simulator.read_state`, every 1 kHz tick) and the training
environment's CPU back end (:meth:`rl_bridge.env.batched_mujoco.MujocoCpuBackend.read`, per env) both
call :func:`read_contacts`. It loops over ``data.contact`` in plain Python on the geom pairs and calls
``mj_contactForce`` only for the toe/heel-floor rows: with the handful of contacts of a standing or
walking robot that is about twice as fast as numpy on such tiny arrays.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

import mujoco
import numpy as np

from models import bruce_data as bd

N_POINTS = len(bd.CONTACT_POINTS)


def contact_slots(model: mujoco.MjModel) -> tuple[int, dict[int, int]]:
    """(floor geom id, {toe/heel geom id: slot}) for :func:`read_contacts`, slots in
    ``models.CONTACT_POINTS`` order."""
    return model.geom("floor").id, {model.geom(name).id: k for k, name in enumerate(bd.CONTACT_POINTS)}


def read_contacts(model: mujoco.MjModel, data: mujoco.MjData, floor: int | Collection[int],
                  foot_slot: Mapping[int, int],
                  contact: np.ndarray | None = None, force: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray, bool, int]:
    """The contacts of ``data`` as (contact (4,) bool, force (4, 3) N, non_foot_contact, self_collisions).

    ``floor``: the floor geom id, or the ids of every floor geom (a plane and steps on it).
    ``contact[k]``: a contact between the floor and slot k's geom exists; ``force[k]``: the sum of
    the floor's forces on that geom, world frame; ``non_foot_contact``: a geom not in ``foot_slot``
    touches the floor; ``self_collisions``: contacts between two robot geoms (neither is the floor).
    ``contact`` and ``force`` may be given (e.g. rows of batch arrays); they are overwritten.
    """
    floors = (floor,) if isinstance(floor, (int, np.integer)) else tuple(floor)
    hits = None
    non_foot, self_collisions = False, 0
    ncon = data.ncon
    if ncon:
        con = data.contact
        frames = None
        f6 = np.empty(6)
        for i, (g1, g2) in enumerate(con.geom.tolist()):
            if g1 in floors:
                other = g2
            elif g2 in floors:
                other = g1
            else:
                self_collisions += 1
                continue
            slot = foot_slot.get(other)
            if slot is None:
                non_foot = True
                continue
            if hits is None:
                hits = [False] * N_POINTS
                acc = [[0.0, 0.0, 0.0] for _ in range(N_POINTS)]
                # every contact's frame as floats, in one call
                frames = con.frame.tolist()
            mujoco.mj_contactForce(model, data, i, f6)
            # f6 is in the contact frame (rows of ``frame``: normal, tangent, tangent, in the world)
            # and acts on geom2, the normal pointing from geom1 to geom2
            a, b, c = f6.tolist()[:3]
            if other != g2:
                a, b, c = -a, -b, -c
            r = frames[i]
            row = acc[slot]
            row[0] += a * r[0] + b * r[3] + c * r[6]
            row[1] += a * r[1] + b * r[4] + c * r[7]
            row[2] += a * r[2] + b * r[5] + c * r[8]
            hits[slot] = True
    if hits is None:
        contact = np.zeros(N_POINTS, dtype=bool) if contact is None else _fill(contact, False)
        force = np.zeros((N_POINTS, 3)) if force is None else _fill(force, 0.0)
    else:
        contact = np.array(hits) if contact is None else _fill(contact, hits)
        force = np.array(acc) if force is None else _fill(force, acc)
    return contact, force, non_foot, self_collisions


def _fill(out: np.ndarray, value) -> np.ndarray:
    out[...] = value
    return out
