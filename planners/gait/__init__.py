"""Offline gait optimisation for BRUCE and the gait library it fills.

- :mod:`planners.gait.dynamics`: the model's rigid-body dynamics as casadi expressions (RNEA, mass
  matrix, frame placements and Jacobians), written from ``models.bruce_data`` and held to Pinocchio;
- :mod:`planners.gait.problem`: the periodic one-step gait as an NLP (IPOPT through casadi);
- :mod:`planners.gait.library`: gait files with provenance, validation, interpolation by speed and
  time-indexed references; :mod:`planners.gait.verify`: a gait checked against Pinocchio;
- :mod:`planners.gait.mirror`: the sagittal mirror of gait quantities.
"""

from planners.gait.library import (Gait, GaitFileError, GaitLibrary, GaitReference, GaitSample, LIBRARY_DIR,
                                   interpolate, validate)
from planners.gait.problem import (GaitProblem, GaitSettings, GaitSettingsError, GaitSolution, gait_metrics,
                                   initial_guess, solution_to_gait)

__all__ = ["Gait", "GaitFileError", "GaitLibrary", "GaitProblem", "GaitReference", "GaitSample", "GaitSettings",
           "GaitSettingsError", "GaitSolution", "LIBRARY_DIR", "gait_metrics", "initial_guess", "interpolate",
           "solution_to_gait", "validate"]
