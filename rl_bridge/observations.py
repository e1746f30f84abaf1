"""Policy observations as a declarative spec: named terms, each with a size, a scale and an extractor.

A single observation (one *frame*) is the concatenation of its terms in order,

    frame = clip(concat_k(scale_k * extract_k(state, context)), -clip, +clip),

and the policy input is the last ``history`` frames, OLDEST first, the history starting filled with
zeros. Every extractor reads only :class:`eco_mpc.state.SensorReadout` and the controller's
:class:`ObsContext` (velocity command, previous action, time since reset, default pose). A term that
needs what the robot does not sense (the base's linear velocity, its true orientation) is marked
``privileged``; a policy with such a term runs on the bench only as a labelled privileged ablation.

Two layouts ship as configurations of the same builder:

* ``ECO_SPEC`` -- the ECO paper's policy: 40 values per frame, 15 frames (600), clip +-18:
  ``[sin, cos](2 pi t / 0.55)``, command * (2, 2, 1), (q - q0) * 1, qdot * 0.05, previous action,
  gyro * 1, (roll, pitch). The ten leg joints only, in model order (= ECO order).
* ``LEGGED_GYM_SPEC`` -- the legged_gym layout: body linear velocity * 2, body angular velocity
  * 0.25, projected gravity, command * (2, 2, 0.25), (q - q0), qdot * 0.05, previous action; one
  frame, clip +-100. legged_gym's 48 values are for 12 actuated joints; with BRUCE's 10 leg joints
  the same layout has 12 + 3 * 10 = 42 values.

Base orientation angles use the ZYX (yaw-pitch-roll) Tait-Bryan convention, R = Rz(yaw) Ry(pitch)
Rx(roll) with R rotating body vectors into the world: roll is about the body x axis, pitch about the
intermediate y axis, both in radians, roll in (-pi, pi], pitch in [-pi/2, pi/2].

Each term also names its ``mirror`` rule (see :mod:`rl_bridge.mirror`), so the symmetry maps follow
the layout instead of being written out by hand for every layout.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from math import pi

import numpy as np

from eco_mpc.state import SensorReadout
from models import bruce_data as bd
from models.rotations import quat_wxyz_to_matrix, quat_wxyz_to_rpy, rpy_to_quat_wxyz

N_LEG = bd.N_LEG
ECO_GAIT_PERIOD = 0.55  # s, the gait clock of the ECO policy


@dataclass
class ObsContext:
    """What an observation needs beyond the robot state; the controller owns and updates it.

    command: (vx m/s, vy m/s, yaw rate rad/s). last_action: the previous policy action (unscaled,
    after clipping), one per leg joint. t: simulated time since the controller's reset (s).
    default_q: the pose the joint terms are measured from (16 joints, model order, rad).
    """

    command: np.ndarray = field(default_factory=lambda: np.zeros(3))
    last_action: np.ndarray = field(default_factory=lambda: np.zeros(N_LEG))
    t: float = 0.0
    default_q: np.ndarray = field(default_factory=lambda: bd.POSES["eco_default"].copy())


Extractor = Callable[[SensorReadout, ObsContext], np.ndarray]


@dataclass(frozen=True)
class ObsTerm:
    """One block of a frame: ``size`` values from ``extract``, times ``scale`` (scalar or per value).

    ``mirror`` names the rule :mod:`rl_bridge.mirror` applies to this block. ``privileged`` marks a
    term read from the ground truth (``SensorReadout.truth``), which the robot does not sense.
    """

    name: str
    size: int
    extract: Extractor
    scale: float | tuple[float, ...] = 1.0
    mirror: str = "keep"
    privileged: bool = False

    def __post_init__(self):
        if self.size < 1:
            raise ValueError(f"ObsTerm {self.name!r}: size must be >= 1, got {self.size}")
        s = np.atleast_1d(np.asarray(self.scale, dtype=float))
        if s.size not in (1, self.size):
            raise ValueError(f"ObsTerm {self.name!r}: scale has {s.size} values, expected 1 or {self.size}")
        if not np.all(np.isfinite(s)):
            raise ValueError(f"ObsTerm {self.name!r}: scale must be finite, got {self.scale}")

    def scale_vector(self) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.scale, dtype=float), (self.size,)).copy()


@dataclass(frozen=True)
class ObservationSpec:
    """A frame layout (terms in order), the history length and the per-frame clip value."""

    name: str
    terms: tuple[ObsTerm, ...]
    history: int = 1
    clip: float = 100.0

    def __post_init__(self):
        if not self.terms:
            raise ValueError(f"ObservationSpec {self.name!r}: needs at least one term")
        if self.history < 1:
            raise ValueError(f"ObservationSpec {self.name!r}: history must be >= 1, got {self.history}")
        if not (self.clip > 0):
            raise ValueError(f"ObservationSpec {self.name!r}: clip must be > 0, got {self.clip}")
        names = [t.name for t in self.terms]
        if len(set(names)) != len(names):
            raise ValueError(f"ObservationSpec {self.name!r}: duplicate term names in {names}")

    @property
    def frame_size(self) -> int:
        return sum(t.size for t in self.terms)

    @property
    def privileged(self) -> bool:
        """True when a term reads the ground truth (the layout is then a privileged ablation)."""
        return any(t.privileged for t in self.terms)

    @property
    def obs_dim(self) -> int:
        return self.frame_size * self.history

    def slices(self) -> dict[str, slice]:
        """Where each term lies inside ONE frame."""
        out, i = {}, 0
        for term in self.terms:
            out[term.name] = slice(i, i + term.size)
            i += term.size
        return out

    def describe(self) -> dict:
        return {"name": self.name, "frame_size": self.frame_size, "history": self.history,
                "obs_dim": self.obs_dim, "clip": self.clip,
                "terms": [{"name": t.name, "size": t.size, "scale": t.scale_vector().tolist(),
                           "mirror": t.mirror} for t in self.terms]}


class ObservationBuilder:
    """Builds policy inputs from a spec, keeping the frame history (oldest first, zeros at start)."""

    def __init__(self, spec: ObservationSpec):
        self.spec = spec
        self._scale = np.concatenate([t.scale_vector() for t in spec.terms])
        self._history = np.zeros((spec.history, spec.frame_size))

    @property
    def obs_dim(self) -> int:
        return self.spec.obs_dim

    def reset(self) -> None:
        self._history[:] = 0.0

    def frame(self, state: SensorReadout, context: ObsContext) -> np.ndarray:
        """One scaled, clipped frame (frame_size,) from the state and context; history untouched."""
        parts = []
        for term in self.spec.terms:
            v = np.asarray(term.extract(state, context), dtype=float).reshape(-1)
            if v.size != term.size:
                raise ValueError(f"observation term {term.name!r} produced {v.size} values, "
                                 f"the spec says {term.size}")
            parts.append(v)
        raw = np.concatenate(parts) * self._scale
        return np.clip(raw, -self.spec.clip, self.spec.clip)

    def push(self, state: SensorReadout, context: ObsContext) -> np.ndarray:
        """Append the newest frame and return the policy input (obs_dim,), oldest frame first."""
        f = self.frame(state, context)
        self._history[:-1] = self._history[1:]
        self._history[-1] = f
        return self._history.reshape(-1).copy()

    def history(self) -> np.ndarray:
        """The frame history (history, frame_size), oldest first."""
        return self._history.copy()


# --- orientation helpers -------------------------------------------------------------------------

#: world-from-body rotation of a (w, x, y, z) quaternion, normalised (one implementation project-wide)
quat_to_matrix = quat_wxyz_to_matrix
#: ZYX Euler angles (roll, pitch, yaw) in rad of R = Rz(yaw) Ry(pitch) Rx(roll) of a (w, x, y, z) quaternion
quat_to_rpy = quat_wxyz_to_rpy
#: quaternion (w, x, y, z), w >= 0, of R = Rz(yaw) Ry(pitch) Rx(roll)
rpy_to_quat = rpy_to_quat_wxyz


# --- extractors ------------------------------------------------------------------------------------

def gait_clock(period: float) -> Extractor:
    """(sin, cos)(2 pi t / period), t the time since reset."""
    if not (period > 0):
        raise ValueError(f"gait_clock: period must be > 0 s, got {period}")

    def extract(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
        phase = 2.0 * pi * ctx.t / period
        return np.array([np.sin(phase), np.cos(phase)])
    return extract


def command(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
    return np.asarray(ctx.command, dtype=float)


def leg_q_offset(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
    return np.asarray(state.q[:N_LEG], dtype=float) - np.asarray(ctx.default_q, dtype=float)[:N_LEG]


def leg_qdot(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
    return np.asarray(state.qdot[:N_LEG], dtype=float)


def last_action(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
    return np.asarray(ctx.last_action, dtype=float)


def imu_gyro(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
    return np.asarray(state.imu_gyro, dtype=float)


def imu_roll_pitch(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
    return quat_to_rpy(state.imu_quat)[:2]


def base_lin_vel_body(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
    """Base linear velocity in the body frame: R^T v_world (true orientation and velocity: privileged)."""
    truth = state.require_truth("the base linear velocity observation")
    return quat_to_matrix(truth.base_quat).T @ np.asarray(truth.base_lin_vel, dtype=float)


def base_ang_vel_body(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
    """Base angular velocity in the body frame: the gyro."""
    return np.asarray(state.imu_gyro, dtype=float)


def projected_gravity(state: SensorReadout, ctx: ObsContext) -> np.ndarray:
    """Unit gravity direction in the body frame, R^T (0, 0, -1), from the IMU's orientation."""
    return -quat_to_matrix(state.imu_quat)[2, :]


# --- the shipped layouts ---------------------------------------------------------------------------

ECO_SPEC = ObservationSpec(
    name="eco",
    terms=(
        ObsTerm("clock", 2, gait_clock(ECO_GAIT_PERIOD), 1.0, mirror="phase_shift"),
        ObsTerm("command", 3, command, (2.0, 2.0, 1.0), mirror="command"),
        ObsTerm("q", N_LEG, leg_q_offset, 1.0, mirror="legs"),
        ObsTerm("qdot", N_LEG, leg_qdot, 0.05, mirror="legs"),
        ObsTerm("last_action", N_LEG, last_action, 1.0, mirror="legs"),
        ObsTerm("ang_vel", 3, imu_gyro, 1.0, mirror="axial"),
        ObsTerm("roll_pitch", 2, imu_roll_pitch, 1.0, mirror="roll_pitch"),
    ),
    history=15,
    clip=18.0,
)

LEGGED_GYM_SPEC = ObservationSpec(
    name="legged_gym",
    terms=(
        ObsTerm("lin_vel", 3, base_lin_vel_body, 2.0, mirror="polar", privileged=True),
        ObsTerm("ang_vel", 3, base_ang_vel_body, 0.25, mirror="axial"),
        ObsTerm("gravity", 3, projected_gravity, 1.0, mirror="polar"),
        ObsTerm("command", 3, command, (2.0, 2.0, 0.25), mirror="command"),
        ObsTerm("q", N_LEG, leg_q_offset, 1.0, mirror="legs"),
        ObsTerm("qdot", N_LEG, leg_qdot, 0.05, mirror="legs"),
        ObsTerm("last_action", N_LEG, last_action, 1.0, mirror="legs"),
    ),
    history=1,
    clip=100.0,
)

#: Layouts by name, for look-ups from the command line and from a policy's input size.
SPECS: dict[str, ObservationSpec] = {ECO_SPEC.name: ECO_SPEC, LEGGED_GYM_SPEC.name: LEGGED_GYM_SPEC}


def get_spec(spec: str | ObservationSpec) -> ObservationSpec:
    """A spec by name (``'eco'``, ``'legged_gym'``) or the spec itself."""
    if isinstance(spec, ObservationSpec):
        return spec
    if spec not in SPECS:
        raise ValueError(f"unknown observation spec {spec!r}; known: {sorted(SPECS)}")
    return SPECS[spec]


def specs_matching(obs_dim: int) -> list[str]:
    """Names of the shipped layouts whose input size is ``obs_dim``."""
    return [name for name, s in SPECS.items() if s.obs_dim == obs_dim]
