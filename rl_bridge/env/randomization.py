"""Draws of the Table II domain randomization and of the disturbances, per env and per episode.

:func:`sample_params` (written once in :mod:`eco_mpc.randomization`, which the bench uses too)
returns arrays over the envs being reset. Plant parameters go to the back end
(:meth:`PhysicsBackend.apply_params`); gains, motor strength and delay stay with the environment,
which applies them in its PD; the initial Euler offsets set the reset orientation.
"""

from __future__ import annotations

import numpy as np

# the Table II draw is the bench's (eco_mpc.randomization), one law for both; re-exported here
from eco_mpc.randomization import PLANT_KEYS, restitution_to_damping_ratio, sample_params  # noqa: F401


def sample_push_force(k: int, magnitude_n: float, rng: np.random.Generator) -> np.ndarray:
    """(k, 3) horizontal base forces, each component uniform in +-magnitude (N)."""
    f = np.zeros((k, 3))
    f[:, :2] = rng.uniform(-magnitude_n, magnitude_n, size=(k, 2))
    return f


def sample_kick(k: int, lin_mps: float, ang_radps: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Base velocity kicks: dv (k, 3) world, x/y uniform in +-lin; dw (k, 3) body, each in +-ang."""
    dv = np.zeros((k, 3))
    dv[:, :2] = rng.uniform(-lin_mps, lin_mps, size=(k, 2))
    dw = rng.uniform(-ang_radps, ang_radps, size=(k, 3))
    return dv, dw
