"""Fine-tuning from a given actor (ECO from a distilled student): a critic warm-up and a decaying
behaviour-cloning term, composable with every algorithm.

A run that starts from a pretrained actor (``RunnerConfig.init_actor``) has a random critic, so its
first advantages are noise; and the first policy steps can undo the pretraining before the critic is
any good. Two measures, both off by default:

* **critic warm-up**: for the first ``critic_warmup_iterations`` iterations only the critics learn
  (value and cost losses); the actor, its std and the constraint multipliers are left as they are.
* **behaviour cloning toward the initial actor** (kickstarting, Schmitt et al. 2018), with a weight
  that decays linearly to zero over ``bc_decay_iterations`` iterations after the warm-up::

      L_BC = w_k mean_batch || mu_theta(s) - mu_0(s) ||^2,
      w_k = bc_weight max(0, 1 - (k - k_w) / K)   for k >= k_w (iteration k, warm-up k_w, decay K)

  ``mu_0`` is a frozen copy of the actor as it was when the algorithm was built (the distilled
  student); the squared norm sums over the action components, as the mirror cost does. Once
  ``w_k`` reaches zero the objective is the algorithm's own, unchanged.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import torch
from torch import nn

from rl_bridge.constraints.checks import check_range


@dataclass
class WarmStartConfig:
    """Attributes:
        critic_warmup_iterations: iterations at the start with the actor frozen, >= 0.
        bc_weight: initial weight of the behaviour-cloning term (1 / action unit^2), >= 0; 0 = off.
        bc_decay_iterations: iterations over which that weight falls linearly to zero, >= 1.
    """

    critic_warmup_iterations: int = 0
    bc_weight: float = 0.0
    bc_decay_iterations: int = 100

    def __post_init__(self):
        for name in ("critic_warmup_iterations", "bc_decay_iterations"):
            v = getattr(self, name)
            low = 0 if name == "critic_warmup_iterations" else 1
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ValueError(f"WarmStartConfig.{name} must be an integer >= {low}, got {v!r}")
        check_range("WarmStartConfig.bc_weight", self.bc_weight, 0.0)


class WarmStart:
    """The warm-up schedule and the behaviour-cloning term of one run.

    Args:
        actor: the actor network (``obs -> action mean``); a frozen copy becomes ``mu_0`` when the
            cloning term is on.
        config: the :class:`WarmStartConfig`.
    """

    def __init__(self, actor: nn.Module, config: WarmStartConfig | None = None):
        self.config = config or WarmStartConfig()
        self.reference: nn.Module | None = None
        if self.config.bc_weight > 0.0:
            self.reference = copy.deepcopy(actor)
            for p in self.reference.parameters():
                p.requires_grad_(False)

    def critic_only(self, iteration: int) -> bool:
        """True while the actor is frozen (iterations 0 .. critic_warmup_iterations - 1)."""
        return iteration < self.config.critic_warmup_iterations

    def bc_weight(self, iteration: int) -> float:
        """``w_k`` of the module docstring (0 during the warm-up and once decayed)."""
        c = self.config
        if self.reference is None or self.critic_only(iteration):
            return 0.0
        return c.bc_weight * max(0.0, 1.0 - (iteration - c.critic_warmup_iterations) / c.bc_decay_iterations)

    def bc_loss(self, mean: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
        """``mean_batch || mu_theta(obs) - mu_0(obs) ||^2`` (unweighted) from the actor's output ``mean``
        = mu_theta(obs) (the update has it already, its policy distribution's mean), with gradient
        through ``mean``."""
        if self.reference is None:
            raise RuntimeError("the behaviour-cloning term is off (WarmStartConfig.bc_weight = 0)")
        with torch.no_grad():
            target = self.reference(obs)
        return (mean - target).square().sum(-1).mean()

    def state_dict(self) -> dict:
        """The reference actor's weights (a resumed run clones toward the same ``mu_0``)."""
        return {} if self.reference is None else {"reference": self.reference.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        if self.reference is None:
            return
        if "reference" not in state:
            raise ValueError("the checkpoint has no behaviour-cloning reference actor, and this run clones "
                             "toward one (WarmStartConfig.bc_weight > 0); resume with the same settings")
        self.reference.load_state_dict(state["reference"])
