"""Lagrange multiplier updaters, one object per constraint ``J_C <= d``.

Each updater holds ``lambda >= 0`` and is stepped once per learning iteration with the measured
constraint value ``J_C`` (see :mod:`rl_bridge.constraints.cost_estimators`) and the limit ``d``:

- ``adam`` (ECO): Adam on the scalar loss ``-lambda * (J_C - d)``, then ``lambda <- max(0, lambda)``.
  The gradient is ``-(J_C - d)``, so Adam moves lambda *up* when the constraint is violated. Adam's
  normalization makes every step about ``lr`` in size whatever the violation's magnitude.
- ``gradient_ascent``: ``lambda <- max(0, lambda + beta * (J_C - d))``.
- ``pid`` (Stooke, Achiam, Abbeel, ICML 2020), with ``delta = J_C - d``::

      I      <- max(0, I + K_I * delta)
      P      <- a_p * P + (1 - a_p) * delta              (EMA of delta)
      Jbar   <- a_d * Jbar + (1 - a_d) * J_C             (EMA of J_C)
      D       = max(0, Jbar - Jbar_{k - delay})          (Jbar_{<=0} = 0 until history exists)
      lambda  = max(0, K_P * P + I + K_D * D)
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import torch

from rl_bridge.constraints.checks import check_choice, check_range

MULTIPLIER_KINDS = ("adam", "gradient_ascent", "pid")
UPDATE_TIMINGS = ("before", "after")


@dataclass
class MultiplierConfig:
    """How the Lagrange multipliers are updated.

    Attributes:
        kind: ``'adam'`` (ECO), ``'gradient_ascent'`` or ``'pid'``.
        init: initial lambda (ECO: 0), >= 0.
        lr: Adam learning rate (ECO: 1e-3) or the gradient-ascent step beta, > 0.
        adam_betas, adam_eps: Adam moments' decay rates in [0, 1) and the denominator offset.
        kp, ki, kd: PID gains (defaults 0.1, 0.01, 0.01), >= 0.
        pid_delay: updates between the two smoothed ``J_C`` compared by the D term (default 10).
        pid_p_ema, pid_d_ema: EMA factors ``a`` in ``x <- a x + (1 - a) new`` for the P term's delta
            and the D term's ``J_C``, in [0, 1); 0 means no smoothing.
        max_value: optional upper bound on lambda (None: unbounded).
        update_timing: ``'before'``: update lambda from the new rollout, then take the policy step
            with it; ``'after'``: take the policy step with the previous lambda, then update it.
    """

    kind: str = "adam"
    init: float = 0.0
    lr: float = 1e-3
    adam_betas: tuple[float, float] = (0.9, 0.999)
    adam_eps: float = 1e-8
    kp: float = 0.1
    ki: float = 0.01
    kd: float = 0.01
    pid_delay: int = 10
    pid_p_ema: float = 0.95
    pid_d_ema: float = 0.95
    max_value: float | None = None
    update_timing: str = "before"

    def __post_init__(self):
        check_choice("MultiplierConfig.kind", self.kind, MULTIPLIER_KINDS)
        check_choice("MultiplierConfig.update_timing", self.update_timing, UPDATE_TIMINGS)
        check_range("MultiplierConfig.init", self.init, 0.0)
        check_range("MultiplierConfig.lr", self.lr, 0.0, low_open=True)
        for i, b in enumerate(self.adam_betas):
            check_range(f"MultiplierConfig.adam_betas[{i}]", b, 0.0, 1.0, high_open=True)
        check_range("MultiplierConfig.adam_eps", self.adam_eps, 0.0, low_open=True)
        for name in ("kp", "ki", "kd"):
            check_range(f"MultiplierConfig.{name}", getattr(self, name), 0.0)
        if isinstance(self.pid_delay, bool) or not isinstance(self.pid_delay, int) or self.pid_delay < 1:
            raise ValueError(f"MultiplierConfig.pid_delay must be an integer >= 1, got {self.pid_delay!r}")
        check_range("MultiplierConfig.pid_p_ema", self.pid_p_ema, 0.0, 1.0, high_open=True)
        check_range("MultiplierConfig.pid_d_ema", self.pid_d_ema, 0.0, 1.0, high_open=True)
        if self.max_value is not None:
            check_range("MultiplierConfig.max_value", self.max_value, self.init)


class LagrangeMultiplier:
    """Base class: ``value`` is the current lambda; ``update(j_c, limit)`` returns the new one."""

    kind = "base"

    def __init__(self, config: MultiplierConfig):
        self.config = config
        self._value = float(config.init)

    @property
    def value(self) -> float:
        return self._value

    @value.setter
    def value(self, new: float) -> None:
        """Set lambda (warm start); negative values are rejected, not projected."""
        if not new >= 0.0:
            raise ValueError(f"a Lagrange multiplier must be >= 0, got {new!r}")
        self._value = self._project(float(new))
        self._on_set()

    def _on_set(self) -> None:
        """Keep subclass state consistent with an externally set lambda."""

    def _project(self, x: float) -> float:
        x = max(0.0, x)
        return x if self.config.max_value is None else min(x, self.config.max_value)

    def update(self, j_c: float, limit: float) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def state_dict(self) -> dict:
        return {"kind": self.kind, "value": self._value}

    def load_state_dict(self, state: dict) -> None:
        if state.get("kind") != self.kind:
            raise ValueError(f"multiplier state is of kind {state.get('kind')!r}, this one is {self.kind!r}")
        self._value = float(state["value"])


class AdamMultiplier(LagrangeMultiplier):
    """Adam on ``-lambda (J_C - d)`` with projection onto ``lambda >= 0`` (ECO's update)."""

    kind = "adam"

    def __init__(self, config: MultiplierConfig):
        super().__init__(config)
        self._param = torch.nn.Parameter(torch.tensor(float(config.init), dtype=torch.float64))
        self._optim = torch.optim.Adam([self._param], lr=config.lr, betas=tuple(config.adam_betas),
                                       eps=config.adam_eps)

    def _on_set(self) -> None:
        with torch.no_grad():
            self._param.fill_(self._value)

    def update(self, j_c: float, limit: float) -> float:
        self._optim.zero_grad()
        loss = -self._param * (float(j_c) - float(limit))
        loss.backward()
        self._optim.step()
        with torch.no_grad():
            self._param.copy_(torch.tensor(self._project(float(self._param.detach()))))
        self._value = float(self._param.detach())
        return self._value

    def state_dict(self) -> dict:
        return {**super().state_dict(), "optimizer": self._optim.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        with torch.no_grad():
            self._param.fill_(self._value)
        self._optim.load_state_dict(state["optimizer"])


class GradientAscentMultiplier(LagrangeMultiplier):
    """``lambda <- max(0, lambda + beta (J_C - d))`` with ``beta = config.lr``."""

    kind = "gradient_ascent"

    def update(self, j_c: float, limit: float) -> float:
        self._value = self._project(self._value + self.config.lr * (float(j_c) - float(limit)))
        return self._value


class PIDMultiplier(LagrangeMultiplier):
    """PID-Lagrangian multiplier (Stooke et al. 2020); see the module docstring for the recursion."""

    kind = "pid"

    def __init__(self, config: MultiplierConfig):
        super().__init__(config)
        self.integral = float(config.init)
        self.p_smoothed = 0.0
        self.j_smoothed = 0.0
        # j_history[0] is the smoothed J_C from `delay` updates ago (0 before any history exists).
        self.j_history: deque[float] = deque([0.0], maxlen=config.pid_delay)

    def _on_set(self) -> None:
        # lambda = K_P P + I + K_D D: put the whole value in the integral and clear the other terms
        self.integral, self.p_smoothed = self._value, 0.0

    def update(self, j_c: float, limit: float) -> float:
        c = self.config
        delta = float(j_c) - float(limit)
        self.integral = max(0.0, self.integral + c.ki * delta)
        self.p_smoothed = c.pid_p_ema * self.p_smoothed + (1.0 - c.pid_p_ema) * delta
        self.j_smoothed = c.pid_d_ema * self.j_smoothed + (1.0 - c.pid_d_ema) * float(j_c)
        derivative = max(0.0, self.j_smoothed - self.j_history[0])
        self.j_history.append(self.j_smoothed)
        self._value = self._project(c.kp * self.p_smoothed + self.integral + c.kd * derivative)
        return self._value

    def state_dict(self) -> dict:
        return {**super().state_dict(), "integral": self.integral, "p_smoothed": self.p_smoothed,
                "j_smoothed": self.j_smoothed, "j_history": list(self.j_history)}

    def load_state_dict(self, state: dict) -> None:
        super().load_state_dict(state)
        self.integral = float(state["integral"])
        self.p_smoothed = float(state["p_smoothed"])
        self.j_smoothed = float(state["j_smoothed"])
        self.j_history = deque((float(v) for v in state["j_history"]), maxlen=self.config.pid_delay)


_KINDS = {"adam": AdamMultiplier, "gradient_ascent": GradientAscentMultiplier, "pid": PIDMultiplier}


def make_multiplier(config: MultiplierConfig) -> LagrangeMultiplier:
    """The updater named by ``config.kind``."""
    return _KINDS[config.kind](config)
