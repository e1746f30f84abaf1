"""Constraints of the whole-body QP as objects: each one states its rows over the QP variables.

The variables are x = [vdot (nv), f (3 per contact point, world axes, N)] (:class:`VariableLayout`).
A :class:`Limit` is either

    kind EQUALITY     A x = b          (dim rows)
    kind INEQUALITY   l <= C x <= u    (dim rows; l, u may be -inf / +inf)

and writes its rows into the block of the stacked QP that the assembler (:mod:`wbc.problem`) gives
it: :meth:`Limit.setup` once (the constant entries), :meth:`Limit.write` every tick (the entries that
change with the state). Every entry a limit never writes stays zero (rows) or infinite (bounds of
an inequality), so a limit writes only what it needs. ``kin`` is a
:class:`wbc.kinematics.WBCKinematics` updated at the current (q, v).

The limits of BRUCE's QP:
    FloatingBaseDynamics   M_b vdot + h_b = J_b^T f                     (6 rows)
    FrictionPyramid        |fx| + |fy| <= mu fz per point                  (4 per point)
    NormalForceBounds      fz in [fz_min, fz_max] in stance, fz = 0 in swing   (1 per point)
    TorqueEnvelope         lo <= G (M_j vdot + h_j - J_j^T f) <= hi       (the motor envelope)
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

EQUALITY = "equality"
INEQUALITY = "inequality"


def _views(limit, kin, rows, kin_views, keep: bool = True):
    """(rows' vdot block, rows' force block, *kin_views()) for ``limit``, made on its first write and
    kept while ``kin`` and ``rows`` are the same objects. The kinematics' M, Jc and h are arrays it
    rewrites in place, so slices of them stay current; slicing them again every tick costs more than
    the write. ``keep=False`` (kin_views() makes copies, e.g. by an index array) makes them anew."""
    cached = limit.__dict__.get("_views_cache")
    if cached is not None and cached[0] is kin and cached[1] is rows:
        return cached[2]
    nv = limit._nv
    views = (rows[:, :nv], rows[:, nv:], *kin_views())
    if keep:
        limit._views_cache = (kin, rows, views)
    return views


@dataclass(frozen=True)
class VariableLayout:
    """x = [vdot (nv), f (3 n_points)]: generalized accelerations, then one 3-D force per point."""

    nv: int
    n_points: int

    @property
    def n(self) -> int:
        return self.nv + 3 * self.n_points

    @property
    def vdot(self) -> slice:
        return slice(0, self.nv)

    @property
    def force(self) -> slice:
        return slice(self.nv, self.n)

    def force_column(self, point: int, axis: int) -> int:
        """Column of force component ``axis`` (0 x, 1 y, 2 z) of contact point ``point``."""
        return self.nv + 3 * point + axis


class Limit(ABC):
    """Rows of the QP over x (see the module docstring); ``dim`` rows of kind ``kind``."""

    kind: str = INEQUALITY
    dim: int = 0
    name: str = ""

    def setup(self, layout: VariableLayout, rows: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
        """Write the constant entries into this limit's (dim, n) rows and (dim,) bounds, once.

        For an EQUALITY limit ``lower`` is the right-hand side b and ``upper`` is the same array.
        """

    @abstractmethod
    def write(self, kin, rows: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
        """Write this tick's entries (same arrays as :meth:`setup`)."""

    def compute_rows(self, kin, layout: VariableLayout) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Fresh (rows, lower, upper) at the kinematics' state: for tests and inspection."""
        rows = np.zeros((self.dim, layout.n))
        if self.kind == EQUALITY:
            lower = upper = np.zeros(self.dim)
        else:
            lower, upper = np.full(self.dim, -np.inf), np.full(self.dim, np.inf)
        self.setup(layout, rows, lower, upper)
        self.write(kin, rows, lower, upper)
        return rows, lower, upper


class FloatingBaseDynamics(Limit):
    """The unactuated rows of the equations of motion: M_b vdot - J_b^T f = -h_b (6 rows).

    M_b, h_b: the first 6 rows of the joint-space mass matrix and of the bias forces (Coriolis and
    gravity, N and N m in the base frame); J_b: the base columns of the stacked contact Jacobians.
    """

    kind = EQUALITY
    dim = 6
    name = "floating_base_dynamics"

    def setup(self, layout, rows, lower, upper) -> None:
        self._nv = layout.nv

    def write(self, kin, rows, lower, upper) -> None:
        vdot_rows, force_rows, M_b, Jc_bT, h_b = _views(self, kin, rows, lambda: (
            kin.M[:6], kin.Jc[:, :6].T, kin.h[:6]))
        vdot_rows[:] = M_b
        np.negative(Jc_bT, out=force_rows)
        np.negative(h_b, out=lower)


#: the friction pyramid's shapes: inside the cone of coefficient mu, or the square around it
PYRAMID_SHAPES = ("inscribed", "square")


class FrictionPyramid(Limit):
    """Linearized friction cones, inscribed: +-fx +-fy - mu fz <= 0 per point (4 rows per point, in
    world axes: the ground is taken flat). Constant rows.

    The four faces are those of the pyramid spanned by the edges fz (e_z +- mu e_x) and fz (e_z +- mu
    e_y), which is MuJoCo's pyramidal cone for a condim-3 contact, and which lies inside the circular
    cone |f_t| <= mu fz (it reaches it on the axes, mu / sqrt(2) on the diagonals). The square
    |fx|, |fy| <= mu fz would admit sqrt(2) mu on the diagonals, a tangential force the floor cannot
    give: the QP then plans a stance foot that slides. ``shape='square'`` builds that square
    (fx -+ mu fz <= 0, the same in y) for references planned with it (the gait optimiser's)."""

    name = "friction_pyramid"

    def __init__(self, mu: float, n_points: int, shape: str = "inscribed"):
        if not mu > 0.0:
            raise ValueError(f"friction coefficient mu must be positive, got {mu}")
        if shape not in PYRAMID_SHAPES:
            raise ValueError(f"friction pyramid shape must be one of {PYRAMID_SHAPES}, got {shape!r}")
        self.shape = shape
        self.mu = float(mu)
        self.n_points = int(n_points)
        self.dim = 4 * self.n_points

    def setup(self, layout, rows, lower, upper) -> None:
        for k in range(self.n_points):
            fz = layout.force_column(k, 2)
            faces = (((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)) if self.shape == "inscribed"
                     else ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)))
            for j, (sx, sy) in enumerate(faces):
                rows[4 * k + j, layout.force_column(k, 0)] = sx
                rows[4 * k + j, layout.force_column(k, 1)] = sy
                rows[4 * k + j, fz] = -self.mu
        upper[:] = 0.0

    def write(self, kin, rows, lower, upper) -> None:
        """Constant rows: nothing changes per tick."""


class NormalForceBounds(Limit):
    """fz_k in [fz_min_k, fz_max_k] for a point in stance, fz_k = 0 for a point in swing (N).

    :meth:`set_contacts` chooses the phase; the QP keeps its size in every phase."""

    name = "normal_force_bounds"

    def __init__(self, n_points: int, fz_min: float, fz_max: float):
        self.n_points = self.dim = int(n_points)
        self.fz_min = np.full(self.n_points, float(fz_min))
        self.fz_max = np.full(self.n_points, float(fz_max))
        self._lo = self.fz_min.copy()
        self._hi = self.fz_max.copy()

    def set_contacts(self, mask, fz_min=None, fz_max=None) -> None:
        """mask: (n_points,) True for a stance point; fz_min / fz_max: optional (n_points,) bounds
        replacing the defaults for this tick's stance points."""
        lo = self.fz_min if fz_min is None else fz_min
        hi = self.fz_max if fz_max is None else fz_max
        np.copyto(self._lo, np.where(mask, lo, 0.0))
        np.copyto(self._hi, np.where(mask, hi, 0.0))

    def setup(self, layout, rows, lower, upper) -> None:
        for k in range(self.n_points):
            rows[k, layout.force_column(k, 2)] = 1.0

    def write(self, kin, rows, lower, upper) -> None:
        lower[:] = self._lo
        upper[:] = self._hi


class TorqueEnvelope(Limit):
    """A polytope on the actuated joints' torques, lo <= G tau <= hi, through inverse dynamics

        tau = M_j vdot + h_j - J_j^T f

    (M_j, h_j: the rows of the actuated joints; J_j: their columns of the contact Jacobians).
    ``joints_v``: the joints' indices in v (in the order of G's columns), an index array or slice.
    :meth:`from_one_sided` takes G tau <= h (models.actuation.torque_envelope) and pairs the rows
    of a symmetric envelope (h's second half is the first's mirror) into two-sided ones.
    """

    name = "torque_envelope"

    def __init__(self, G: np.ndarray, lo: np.ndarray, hi: np.ndarray, joints_v):
        self.G = np.asarray(G, dtype=float)
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.dim = self.G.shape[0]
        self.joints_v = joints_v
        self._G_neg = -self.G
        self._gh = np.zeros(self.dim)

    @classmethod
    def from_one_sided(cls, G: np.ndarray, h: np.ndarray, joints_v) -> "TorqueEnvelope":
        G, h = np.asarray(G, dtype=float), np.asarray(h, dtype=float)
        half = len(h) // 2
        if len(h) % 2 == 0 and np.allclose(G[half:], -G[:half]):
            return cls(G[:half], -h[half:], h[:half], joints_v)
        return cls(G, np.full(len(h), -np.inf), h, joints_v)

    def setup(self, layout, rows, lower, upper) -> None:
        self._nv = layout.nv

    def write(self, kin, rows, lower, upper) -> None:
        j = self.joints_v
        vdot_rows, force_rows, M_j, Jc_jT, h_j = _views(self, kin, rows, lambda: (
            kin.M[j], kin.Jc[:, j].T, kin.h[j]), keep=isinstance(j, slice))
        np.matmul(self.G, M_j, out=vdot_rows)
        np.matmul(self._G_neg, Jc_jT, out=force_rows)
        gh = np.matmul(self.G, h_j, out=self._gh)
        np.subtract(self.lo, gh, out=lower)
        np.subtract(self.hi, gh, out=upper)
