"""Linear inverted pendulum (LIP) and divergent component of motion (DCM) closed forms.

Conventions: horizontal quantities are xy vectors in metres (world frame unless said otherwise),
times in seconds, omega in 1/s. The CoM height z_com is constant and the centre of pressure (CoP)
``p`` is held constant over each interval.

    omega   = sqrt(g / z_com)
    c'' = omega^2 (c - p)
    c(t)    = p + (c0 - p) cosh(omega t) + cdot0 / omega sinh(omega t)
    cdot(t) = (c0 - p) omega sinh(omega t) + cdot0 cosh(omega t)
    xi      = c + cdot / omega                     (DCM = instantaneous capture point)
    xi(t)   = p + (xi0 - p) exp(omega t)

Nominal periodic gait (Khadiv et al. 2020) for a velocity command (vx, vy) in the heading frame,
step time Ts and foot separation dy, with E = exp(omega Ts):

    Lx = vx Ts,                 Ly = vy Ts + s dy
    bx = Lx / (E - 1),          by = vy Ts / (E - 1) + s dy / (E + 1)

where ``s = +1`` when the stance foot is the RIGHT foot (the swing foot, a left foot, lands at +dy)
and ``s = -1`` for a left stance foot. (bx, by) is the DCM offset from the stance ankle at the START
of that step; it satisfies the step transition  L + b_next = E b.

Capturability (Koolen et al. 2012) is in :mod:`planners.capturability`.
"""
from __future__ import annotations

import math

import numpy as np

from models.bruce_data import GRAVITY


def lip_omega(z_com: float, gravity: float = GRAVITY) -> float:
    """Natural frequency omega = sqrt(g / z_com) [1/s] of the LIP with CoM height z_com [m]."""
    if not (z_com > 0.0 and math.isfinite(z_com)):
        raise ValueError(f"z_com must be a positive finite height in metres, got {z_com!r}")
    if not (gravity > 0.0 and math.isfinite(gravity)):
        raise ValueError(f"gravity must be positive, got {gravity!r}")
    return math.sqrt(gravity / z_com)


def _check_omega(omega: float) -> None:
    if not (omega > 0.0 and math.isfinite(omega)):
        raise ValueError(f"omega must be positive and finite, got {omega!r}")


def com_propagate(c0, cdot0, cop, t, omega: float):
    """CoM position and velocity after time ``t`` [s] with the CoP fixed at ``cop``.

    c(t) = p + (c0 - p) cosh(omega t) + cdot0/omega sinh(omega t),
    cdot(t) = (c0 - p) omega sinh(omega t) + cdot0 cosh(omega t).

    ``c0``, ``cdot0``, ``cop`` broadcast (e.g. shape (2,)); ``t`` may be a scalar or a 1-D array of
    sample times, in which case the outputs get a leading time axis.
    Returns (c, cdot) in m and m/s.
    """
    _check_omega(omega)
    c0 = np.asarray(c0, dtype=float)
    cdot0 = np.asarray(cdot0, dtype=float)
    cop = np.asarray(cop, dtype=float)
    t = np.asarray(t, dtype=float)
    wt = omega * t
    if t.ndim > 0:
        wt = wt.reshape(wt.shape + (1,) * max(c0.ndim, cop.ndim, cdot0.ndim))
    ch, sh = np.cosh(wt), np.sinh(wt)
    dc0 = c0 - cop
    c = cop + dc0 * ch + cdot0 / omega * sh
    cdot = dc0 * omega * sh + cdot0 * ch
    return c, cdot


def dcm_from_com(c, cdot, omega: float):
    """DCM xi = c + cdot / omega [m]; in the LIP this is the instantaneous capture point."""
    _check_omega(omega)
    return np.asarray(c, dtype=float) + np.asarray(cdot, dtype=float) / omega


#: In the LIP the instantaneous capture point is the DCM; the alias keeps both names searchable.
instantaneous_capture_point = dcm_from_com


def dcm_propagate(xi0, cop, t, omega: float):
    """DCM after time ``t`` [s] with the CoP fixed at ``cop``: xi(t) = p + (xi0 - p) exp(omega t)."""
    _check_omega(omega)
    xi0 = np.asarray(xi0, dtype=float)
    cop = np.asarray(cop, dtype=float)
    t = np.asarray(t, dtype=float)
    wt = omega * t
    if t.ndim > 0:
        wt = wt.reshape(wt.shape + (1,) * max(xi0.ndim, cop.ndim))
    return cop + (xi0 - cop) * np.exp(wt)


def effective_cop(xi0, xi1, t, omega: float):
    """The constant CoP [m] that carries the DCM from ``xi0`` to ``xi1`` in ``t`` seconds.

    Inverting xi(t) = p + (xi0 - p) exp(omega t) for p:

        p = (xi1 - xi0 E) / (1 - E),   E = exp(omega t)

    On a real robot this is the effective centroidal moment pivot of the interval: the CoP plus
    what the swing leg's and the trunk's angular momentum add to it, i.e. the point the LIP must use
    to reproduce the measured DCM motion. An error e in xi1 moves p by e / (E - 1), so the interval
    must be long against 1 / omega (a 0.28 s step at omega = 5.2 gives E - 1 = 3.3).
    """
    _check_omega(omega)
    t = float(t)
    if not (t > 0.0 and math.isfinite(t)):
        raise ValueError(f"t must be a positive duration in seconds, got {t!r}")
    e = math.exp(omega * t)
    return (np.asarray(xi1, dtype=float) - np.asarray(xi0, dtype=float) * e) / (1.0 - e)


def dcm_jump_from_impulse(impulse, mass: float, omega: float):
    """DCM jump [m] from a horizontal impulse J [N s] at the CoM: dv = J/m, d xi = J / (m omega)."""
    _check_omega(omega)
    if not mass > 0.0:
        raise ValueError(f"mass must be positive (kg), got {mass!r}")
    return np.asarray(impulse, dtype=float) / (mass * omega)


def impulse_from_dcm_jump(dcm_jump, mass: float, omega: float):
    """Inverse of :func:`dcm_jump_from_impulse`: J = m omega d xi [N s]."""
    _check_omega(omega)
    if not mass > 0.0:
        raise ValueError(f"mass must be positive (kg), got {mass!r}")
    return np.asarray(dcm_jump, dtype=float) * mass * omega


def side_sign(stance_side: str) -> float:
    """+1 for a right stance foot (the next foothold is a left foot at +y), -1 for a left one."""
    if stance_side == "r":
        return 1.0
    if stance_side == "l":
        return -1.0
    raise ValueError(f"stance_side must be 'l' or 'r', got {stance_side!r}")


def nominal_step(vx: float, vy: float, step_time: float, foot_separation: float,
                 stance_side: str) -> np.ndarray:
    """Nominal step [Lx, Ly] in the stance heading frame: (vx Ts, vy Ts + s dy), s = side_sign."""
    s = side_sign(stance_side)
    return np.array([vx * step_time, vy * step_time + s * foot_separation])


def nominal_dcm_offset(vx: float, vy: float, step_time: float, foot_separation: float,
                       stance_side: str, omega: float) -> np.ndarray:
    """Nominal DCM offset [bx, by] from the stance ankle at the start of a step, heading frame.

    bx = vx Ts / (E - 1), by = vy Ts / (E - 1) + s dy / (E + 1), E = exp(omega Ts), s = side_sign.
    """
    _check_omega(omega)
    if not step_time > 0.0:
        raise ValueError(f"step_time must be positive (s), got {step_time!r}")
    s = side_sign(stance_side)
    e = math.exp(omega * step_time)
    return np.array([vx * step_time / (e - 1.0),
                     vy * step_time / (e - 1.0) + s * foot_separation / (e + 1.0)])

