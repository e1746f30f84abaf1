"""From a whole-body QP solution to an actuator command: the one adapter between ``wbc`` and the
bench's actuator interface, used by the MPC walker and the QP balance controller.

    tau_ff = the QP's leg torques (arms zero: the actuator interface holds them)
    q_des, qdot_des, kp, kd = the optional joint PD of wbc.feedback.JointFeedback around the posture
        integrated from the QP's joint accelerations (legs only)
"""

from __future__ import annotations

import numpy as np

from eco_mpc.actuator import ActuatorCommand
from wbc.feedback import JointFeedback
from wbc.targets import WBCSolution


def wbc_command(sol: WBCSolution, q: np.ndarray, qdot: np.ndarray,
                feedback: JointFeedback | None = None) -> ActuatorCommand:
    """ActuatorCommand of a QP solution at the measured joints (q, qdot: (16,), model order, rad and
    rad/s). With an enabled ``feedback`` the command carries its PD targets and gains, advanced by
    one tick with the solution's joint accelerations; without one, the torques alone."""
    if feedback is None or not feedback.enabled:
        return ActuatorCommand(tau_ff=sol.tau.copy())
    q_des, qdot_des = feedback.update(q, qdot, sol.qddot)
    return ActuatorCommand(tau_ff=sol.tau.copy(), q_des=q_des.copy(), qdot_des=qdot_des.copy(),
                           kp=feedback.kp, kd=feedback.kd)
