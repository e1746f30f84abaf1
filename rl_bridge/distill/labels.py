"""Labels in the ECO action space for a torque-level teacher.

An ECO action a sets the leg PD target q* = q0 + 0.25 a, held for one policy step (10 physics ticks
at 1 kHz), and the bench's actuator law turns it into tau_k = Kp (q* - q_k) - Kd qdot_k at every
tick k (then the motor strength and the 8.5 N m clamp). The action that best reproduces a teacher's
torques tau_k over the hold, in least squares per joint, is

    q*_j = mean_k (q_jk + (tau_jk + Kd_j qdot_jk) / Kp_j),     a = clip((q* - q0) / 0.25, -18, 18),

since each tick's torque error is Kp_j (q*_j - q_jk - (tau_jk + Kd_j qdot_jk) / Kp_j). The states
q_k, qdot_k are the plant's true joints at each tick (what the actuator law reads), the torques the
teacher's commanded leg torques at those states (:func:`teacher_leg_torques`: its feed-forward and
joint PD, before the motor strength and the torque limit). What a constant target cannot express
(the torque's variation within the hold beyond the PD's own response) is the fit's residual,
returned as the RMS torque error over the hold and joints (N m).
"""

from __future__ import annotations

import numpy as np

from eco_mpc.actuator import ActuatorCommand, ActuatorConfig, actuator_torques
from models import bruce_data as bd

N_LEG = bd.N_LEG
#: the teacher's command evaluated by the bench's law without a torque limit or motor strength
_UNLIMITED = ActuatorConfig(limit="clamp", clamp_nm=100.0)


def eco_gains() -> tuple[np.ndarray, np.ndarray]:
    """ECO's leg PD gains (Kp, Kd), 10 values each, model order."""
    return np.tile(np.asarray(bd.ECO_KP_LEG, dtype=float), 2), np.tile(np.asarray(bd.ECO_KD_LEG, dtype=float), 2)


def teacher_leg_torques(command: ActuatorCommand, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
    """The leg torques (10,) a teacher's command asks for at joint state (q, qdot) (16 each): the
    bench's actuator law with unit motor strength and no torque limit."""
    tau = actuator_torques(_UNLIMITED, q, qdot, tau_ff=command.tau_ff, q_des=command.q_des,
                           qdot_des=command.qdot_des, kp=command.kp, kd=command.kd,
                           command_arms=command.command_arms)
    return tau[:N_LEG]


def _gains_and_pose(kp, kd, q0, owner: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Kp, Kd, leg q0), ECO's where None; every Kp must be positive (the labels divide by it)."""
    kp_d, kd_d = eco_gains()
    kp = kp_d if kp is None else np.asarray(kp, dtype=float)
    kd = kd_d if kd is None else np.asarray(kd, dtype=float)
    q0 = bd.POSES["eco_default"][:N_LEG] if q0 is None else np.asarray(q0, dtype=float)[:N_LEG]
    if np.any(kp <= 0):
        raise ValueError(f"{owner}: every Kp must be > 0")
    return kp, kd, q0


def fit_eco_action(q: np.ndarray, qdot: np.ndarray, tau: np.ndarray, kp: np.ndarray | None = None,
                   kd: np.ndarray | None = None, q0: np.ndarray | None = None, action_scale: float = 0.25,
                   action_clip: float = 18.0) -> tuple[np.ndarray, float]:
    """(ECO action (10,), residual RMS torque in N m) of one hold.

    ``q``, ``qdot``: (K, 10) true leg joint states at the hold's K ticks; ``tau``: (K, 10) the
    teacher's torques at those ticks; ``kp``, ``kd``: ECO's gains (default); ``q0``: the ECO default
    leg pose (default). The residual is that of the clipped action, without the 8.5 N m clamp.
    """
    q, qdot, tau = (np.asarray(x, dtype=float).reshape(-1, N_LEG) for x in (q, qdot, tau))
    if not (q.shape == qdot.shape == tau.shape) or q.shape[0] < 1:
        raise ValueError(f"fit_eco_action: q, qdot, tau must be (K, {N_LEG}) with K >= 1, got "
                         f"{q.shape}, {qdot.shape}, {tau.shape}")
    kp, kd, q0 = _gains_and_pose(kp, kd, q0, "fit_eco_action")
    q_star = np.mean(q + (tau + kd * qdot) / kp, axis=0)
    action = np.clip((q_star - q0) / action_scale, -action_clip, action_clip)
    q_target = q0 + action_scale * action
    reproduced = kp * (q_target - q) - kd * qdot
    return action, float(np.sqrt(np.mean((reproduced - tau) ** 2)))


#: the mean of tick k's offset k dt over a 10-tick hold at 1 kHz, (K - 1) / 2 * dt
HOLD_LEAD_S = 0.0045


def hold_action(q: np.ndarray, qdot: np.ndarray, tau: np.ndarray, kp: np.ndarray | None = None,
                kd: np.ndarray | None = None, q0: np.ndarray | None = None, action_scale: float = 0.25,
                action_clip: float = 18.0, lead_s: float = HOLD_LEAD_S) -> np.ndarray:
    """The ECO action (10,) for a hold that starts at leg state (q, qdot) (10 each) with the teacher
    asking for ``tau`` (10) there: causal, from the hold's first tick alone.

    It is :func:`fit_eco_action` with the hold's states predicted to first order, q_k = q + k dt qdot,
    qdot_k = qdot and tau_k = tau:

        q*_j = q_j + lead_s qdot_j + (tau_j + Kd_j qdot_j) / Kp_j,     lead_s = mean_k k dt,

    so the PD's torque over the hold, Kp (q* - q_k) - Kd qdot_k, is centred on the teacher's torque
    instead of starting on it and decaying by Kp qdot dt per tick. Measured with
    ``python -m benchmarks.teacher_channel --seconds 10`` (no randomization, 0.05-0.25 m/s): the
    walker acting through ECO's PD with this action walks 6 of 6 episodes; with the plain first-tick
    target (``--lead 0``) 1 of 6, the others falling at 4.1-7.5 s.
    """
    q, qdot, tau = (np.asarray(x, dtype=float).reshape(N_LEG) for x in (q, qdot, tau))
    kp, kd, q0 = _gains_and_pose(kp, kd, q0, "hold_action")
    if not (0.0 <= lead_s <= 0.1):
        raise ValueError(f"hold_action: lead_s={lead_s} is outside [0, 0.1] s")
    q_star = q + lead_s * qdot + (tau + kd * qdot) / kp
    return np.clip((q_star - q0) / action_scale, -action_clip, action_clip)
