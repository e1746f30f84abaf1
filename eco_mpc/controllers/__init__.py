"""Every controller the bench can drive, behind one protocol (:class:`Controller`).

- :class:`JointPDController` (``stand``): holds a pose by joint PD.
- :class:`MPCWalker` (``mpc``): DCM step planner + whole-body QP (``eco_mpc.controllers.walker``).
- :class:`BalanceController`: standing balance on the whole-body QP.
- ``PolicyController`` (``policy:FILE``): a learned policy (``eco_mpc.controllers.policy``; needs the
  ``[rl]`` extra for torch checkpoints, so it is imported on first use).

A controller sees only what the robot senses and answers with an ``ActuatorCommand``; it never
imports the simulator (a test checks this).
"""

from eco_mpc.controllers.joint_pd import JointPDController
from eco_mpc.controllers.protocol import Controller

__all__ = ["BalanceController", "Controller", "JointPDController", "MPCWalker", "PolicyController",
           "WalkerConfig"]


def __getattr__(name):
    # the walker pulls in Pinocchio and the QP solvers, the policy controller torch: load on use
    if name in ("MPCWalker", "WalkerConfig"):
        from eco_mpc.controllers import walker

        return getattr(walker, name)
    if name == "BalanceController":
        from eco_mpc.controllers.balance import BalanceController

        return BalanceController
    if name == "PolicyController":
        from eco_mpc.controllers.policy import PolicyController

        return PolicyController
    raise AttributeError(f"module 'eco_mpc.controllers' has no attribute {name!r}")
