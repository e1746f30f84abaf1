"""Left/right mirror maps of observations and actions (reflection through the sagittal x-z plane).

A map is an index array and a sign array: ``mirrored[..., i] = sign[i] * x[..., index[i]]``. It is
its own inverse (applied twice it gives the identity). Under the reflection y -> -y:

* polar vectors (velocities, gravity): (x, y, z) -> (x, -y, z);
* axial vectors (angular velocity): (x, y, z) -> (-x, y, -z);
* orientation: roll -> -roll, pitch -> pitch (yaw -> -yaw);
* velocity command (vx, vy, yaw rate) -> (vx, -vy, -yaw rate);
* gait clock: the phase moves by half a cycle, (sin, cos) -> (-sin, -cos);
* leg joints (q, qdot, actions): the left and right 5-joint blocks swap, with hip yaw and hip roll
  negated (their axes are +z and +x on both legs); pitch, knee and ankle keep their sign.

Each observation term names its rule (``ObsTerm.mirror``); the observation map is assembled from the
spec and repeated frame by frame over the history. Maps apply to numpy arrays and torch tensors
alike, on the last axis, so the constrained-RL mirror loss can take them as plain callables.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rl_bridge.observations import ECO_SPEC, N_LEG, ObservationSpec

_LEG_SIGN = np.array([-1.0, 1.0, -1.0, 1.0, 1.0])  # yaw, pitch, roll, knee, ankle


def _legs(size: int) -> tuple[np.ndarray, np.ndarray]:
    if size != N_LEG:
        raise ValueError(f"mirror rule 'legs' needs {N_LEG} values (two 5-joint legs), got {size}")
    index = np.r_[np.arange(5, 10), np.arange(0, 5)]
    return index, np.r_[_LEG_SIGN, _LEG_SIGN]


def _fixed(signs: tuple[float, ...], rule: str):
    def rule_fn(size: int) -> tuple[np.ndarray, np.ndarray]:
        if size != len(signs):
            raise ValueError(f"mirror rule {rule!r} needs {len(signs)} values, got {size}")
        return np.arange(size), np.asarray(signs, dtype=float)
    return rule_fn


#: rule name -> function(size) -> (index, sign) within one term.
RULES = {
    "keep": lambda size: (np.arange(size), np.ones(size)),
    "negate": lambda size: (np.arange(size), -np.ones(size)),
    "phase_shift": _fixed((-1.0, -1.0), "phase_shift"),
    "command": _fixed((1.0, -1.0, -1.0), "command"),
    "polar": _fixed((1.0, -1.0, 1.0), "polar"),
    "axial": _fixed((-1.0, 1.0, -1.0), "axial"),
    "roll_pitch": _fixed((-1.0, 1.0), "roll_pitch"),
    "rpy": _fixed((-1.0, 1.0, -1.0), "rpy"),
    "legs": _legs,
}


@dataclass(frozen=True)
class MirrorMap:
    """``y[..., i] = sign[i] * x[..., index[i]]``; works on numpy arrays and torch tensors."""

    index: np.ndarray
    sign: np.ndarray

    def __post_init__(self):
        idx = np.asarray(self.index)
        if idx.shape != np.shape(self.sign) or idx.ndim != 1:
            raise ValueError(f"MirrorMap: index {idx.shape} and sign {np.shape(self.sign)} must be equal 1-D")
        if sorted(idx.tolist()) != list(range(idx.size)):
            raise ValueError("MirrorMap: index must be a permutation of 0..n-1")

    @property
    def size(self) -> int:
        return int(np.asarray(self.index).size)

    def matrix(self) -> np.ndarray:
        """The signed permutation matrix P with y = P x."""
        p = np.zeros((self.size, self.size))
        p[np.arange(self.size), self.index] = self.sign
        return p

    def __call__(self, x):
        if x.shape[-1] != self.size:
            raise ValueError(f"mirror map is for {self.size} values, got last axis {x.shape[-1]}")
        if isinstance(x, np.ndarray):
            return x[..., self.index] * self.sign.astype(x.dtype, copy=False)
        try:
            import torch
        except ImportError:  # pragma: no cover
            torch = None
        if torch is not None and isinstance(x, torch.Tensor):
            idx = torch.as_tensor(self.index, dtype=torch.long, device=x.device)
            sign = torch.as_tensor(self.sign, dtype=x.dtype, device=x.device)
            return x.index_select(-1, idx) * sign
        arr = np.asarray(x, dtype=float)
        return arr[..., self.index] * self.sign


def frame_mirror(spec: ObservationSpec) -> MirrorMap:
    """The mirror map of ONE frame of ``spec``, assembled from its terms' rules."""
    index, sign, offset = [], [], 0
    for term in spec.terms:
        if term.mirror not in RULES:
            raise ValueError(f"term {term.name!r}: unknown mirror rule {term.mirror!r}; known: {sorted(RULES)}")
        i, s = RULES[term.mirror](term.size)
        index.append(np.asarray(i) + offset)
        sign.append(np.asarray(s, dtype=float))
        offset += term.size
    return MirrorMap(np.concatenate(index).astype(np.int64), np.concatenate(sign))


def observation_mirror(spec: ObservationSpec = ECO_SPEC) -> MirrorMap:
    """The mirror map of the whole policy input: the frame map applied to every history frame."""
    f = frame_mirror(spec)
    n = spec.frame_size
    index = np.concatenate([f.index + k * n for k in range(spec.history)])
    return MirrorMap(index, np.tile(f.sign, spec.history))


def action_mirror(n_actions: int = N_LEG) -> MirrorMap:
    """The mirror map of a leg action (legs swapped, hip yaw and hip roll negated)."""
    i, s = _legs(n_actions)
    return MirrorMap(i.astype(np.int64), s)


ECO_OBS_MIRROR = observation_mirror(ECO_SPEC)
ACTION_MIRROR = action_mirror()


def mirror_observation(obs, spec: ObservationSpec = ECO_SPEC):
    """Mirror a policy input of ``spec`` (numpy or torch, last axis obs_dim)."""
    m = ECO_OBS_MIRROR if spec is ECO_SPEC else observation_mirror(spec)
    return m(obs)


def mirror_action(action):
    """Mirror a leg action (numpy or torch, last axis 10)."""
    return ACTION_MIRROR(action)
