"""The model-based walker: DCM step-timing planner + whole-body QP behind the controller protocol."""

from eco_mpc.controllers.walker.config import WalkerConfig
from eco_mpc.controllers.walker.controller import MPCWalker

__all__ = ["MPCWalker", "WalkerConfig"]
