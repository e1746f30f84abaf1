"""The periodic gait as a nonlinear program: full rigid-body dynamics, line-foot contacts, one step
mirrored onto the other leg, the metered mechanical energy per metre as the objective; IPOPT solves it.

The cycle is one step with the LEFT foot in stance: a single-support phase (the right leg swings),
then a double-support phase; the next step is this one mirrored (:mod:`planners.gait.mirror`) and
moved forward by the step length L, so the gait is symmetric by construction.

Transcription. The decision variables are the gait coordinates x_k (base position, base roll-pitch-yaw,
10 leg joints; arms held at the nominal pose) at nodes k = 0..N, the contact forces at the nodes, the
single- and double-support durations and the step width. Rates and accelerations are the three-point
finite differences on the (non-uniform) node grid, second-order accurate, so the contact constraints
at position level carry their velocity and acceleration consistency with them. The node before node 0
is the mirror of node N-1 moved back by L (the previous step), so every node's dynamics is evaluated
on the periodic motion. Node N is free and held to x_N = mirror(x_0) + L (the periodicity constraint).

Constraints at every node:
- dynamics: the free-flyer rows of M(x) a + h(x, v) = J^T f (the joint rows give the torques);
- stance contacts: toe and heel sphere centres at their footholds (flat foot, roll about the foot
  line free), forces unilateral inside the friction pyramid |fx|, |fy| <= mu fz, fz <= fz_max;
  swing points carry no force;
- joint limits (the figures', the knee kept off full extension) and the motor torque envelope
  |A^T tau| <= 10.5 N m per motor (:mod:`models.actuation`);
- swing foot: toe and heel above the floor by a margin, by ``clearance`` (>= 1 cm) in the middle of
  the swing, arriving at the touchdown slower than ``touchdown_speed``; the knees and ankles of the
  two legs laterally apart by ``lateral_gap`` (no leg crossing);
- the speed as an equality: L = speed (T_ss + T_ds);
- the floor does no positive work where a contact begins or ends (f . v <= 0 there);
- the energy balance of the cycle: sum_k w_k qd_k . tau_rigid,k + (the floor's work at those nodes)
  = 0, which the continuous dynamics meet exactly on a periodic motion and the finite differences
  only to O(h^2): without it the optimiser harvests the discretisation error as free energy (a
  near-passive gait whose actuators supply less than the joint friction dissipates).

Free: step time (both phase durations), step length (through the speed), step width, the base and
CoM height profile, the knee bend and the swing height.

Objective (per metre walked): [sum_k w_k sum_j s(tau_jk qdot_jk) + regularisers] / L with the smooth
absolute value s(p) = sqrt(p^2 + eps^2) - eps (W) and w_k the node's quadrature weight; the
regularisers (weights in :class:`GaitSettings`) are ``torque_rate`` (sum h |dtau/dt|^2),
``joint_acceleration`` (sum w |qdd|^2), ``contact_force`` (sum w |f|^2) and ``base_attitude``
(sum w |rpy|^2).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from models import bruce_data as bd
from models.actuation import torque_envelope
from planners.gait.dynamics import GAIT_POINTS, GaitDynamics, JointFriction
from planners.gait.library import expected_contacts
from planners.gait.mirror import coordinate_matrix, leg_matrix, mirror_legs, mirror_points

SPHERE = bd.CONTACT_SPHERE_RADIUS           # toe/heel sphere centre height when touching (m)
ANKLE_HEIGHT = bd.SOLE_DEPTH                # ankle axis above the floor, foot flat (m)
TOE_X, HEEL_X = bd.TOE_XYZ[0], bd.HEEL_XYZ[0]

TORQUE_HOMOTOPY_WEIGHT = 0.1  # J/(N^2 m^2 s): the first stage's sum w |tau|^2 weight
DEFAULT_WEIGHTS = {"torque_rate": 2e-6, "joint_acceleration": 1e-6, "contact_force": 1e-6, "base_attitude": 0.05}


class GaitSettingsError(ValueError):
    """A gait setting is out of its range."""


@dataclass
class GaitSettings:
    """Everything that defines one gait problem (stored with the gait as its provenance)."""

    speed: float = 0.1                          # m/s, the average forward speed (an equality)
    n_single: int = 16                          # intervals in single support
    n_double: int = 3                           # intervals in double support (0: instantaneous exchange)
    single_time: tuple[float, float] = (0.16, 0.40)   # s, bounds of the single-support duration
    double_time: tuple[float, float] = (0.02, 0.12)   # s, bounds of the double-support duration
    step_width: tuple[float, float] = (0.08, 0.20)    # m, ankle-to-ankle lateral distance
    clearance: float = 0.01                     # m, swing toe and heel above the floor mid-swing
    clearance_window: tuple[float, float] = (0.3, 0.7)  # fraction of the swing that clearance holds
    swing_margin: float = 0.002                 # m, swing points above the floor elsewhere (after node 0)
    touchdown_speed: float = 0.1                # m/s, swing toe and heel speed at the last swing node
    friction_coefficient: float = 0.5           # friction pyramid |ft| <= mu fz per axis
    max_normal_force: float = 120.0             # N per contact point
    lateral_gap: float = 0.05                   # m, knees and ankles of the two legs apart in y
    knee_max: float = -0.05                     # rad, the knee stays at least this bent
    base_height: tuple[float, float] = (0.28, 0.48)  # m, base origin above the floor
    base_tilt: float = 0.3                      # rad, bound on base roll and pitch
    yaw_bound: float = 0.1                      # rad, bound on base yaw and the hip yaw joints
    motor_peak: float = bd.MOTOR_PEAK_TORQUE    # N m per motor (the envelope of models.actuation)
    joint_friction: bool = True                 # include the plant's joint damping and friction loss
    energy_balance: bool = True                 # hold the cycle's work balance (see the constraints)
    smooth_abs: float = 0.002                   # W, eps of the smooth absolute value
    weights: dict = field(default_factory=lambda: dict(DEFAULT_WEIGHTS))
    max_iter: int = 500
    tol: float = 1e-6                           # IPOPT tol; constr_viol_tol is tol / 10
    # the initial guess when no gait is given to start from
    initial_step_time: float = 0.30
    initial_width: float = 0.12
    initial_base_height: float = 0.41
    initial_swing_height: float = 0.03

    def __post_init__(self):
        self.weights = {**DEFAULT_WEIGHTS, **(self.weights or {})}

    def check(self) -> None:
        def need(ok, text):
            if not ok:
                raise GaitSettingsError(text)

        need(0.0 < self.speed <= 0.5, f"speed {self.speed} m/s must be in (0, 0.5]")
        need(self.n_single >= 4, f"n_single {self.n_single} must be >= 4")
        need(self.n_double >= 0, f"n_double {self.n_double} must be >= 0")
        for name in ("single_time", "double_time", "step_width", "base_height", "clearance_window"):
            lo, hi = getattr(self, name)
            need(0.0 <= lo <= hi, f"{name} {getattr(self, name)} must be an interval (lo <= hi, lo >= 0)")
        need(self.single_time[0] > 0.0, "single_time must be positive")
        need(self.n_double == 0 or self.double_time[0] > 0.0, "double_time must be positive with n_double > 0")
        need(self.clearance >= 0.01, f"clearance {self.clearance} m must be at least 0.01 m (the issue's floor)")
        need(self.clearance_window[1] <= 1.0, "clearance_window must lie inside [0, 1]")
        need(0.0 < self.friction_coefficient <= 2.0, "friction_coefficient must be in (0, 2]")
        need(self.smooth_abs > 0.0, "smooth_abs must be positive")
        need(self.knee_max <= 0.0, "knee_max must be <= 0 (knee flexion is negative)")
        unknown = set(self.weights) - set(DEFAULT_WEIGHTS)
        need(not unknown, f"unknown regulariser weights {sorted(unknown)}; known: {sorted(DEFAULT_WEIGHTS)}")
        need(all(w >= 0.0 for w in self.weights.values()), "regulariser weights must be >= 0")

    @property
    def n_intervals(self) -> int:
        return self.n_single + self.n_double

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}

    @classmethod
    def from_dict(cls, d: dict) -> "GaitSettings":
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise GaitSettingsError(f"unknown gait settings {sorted(unknown)}")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


def smooth_abs(p, eps: float):
    return ca.sqrt(p * p + eps * eps) - eps


def boundary_contacts(settings: GaitSettings) -> list[tuple[int, int]]:
    """(node, contact point) pairs in contact at a node whose previous or next node (periodically:
    node -1 is the mirrored node N-1) has that point off the floor."""
    n = settings.n_intervals
    c = expected_contacts(settings.n_single, settings.n_double)
    before = c[n - 1][[2, 3, 0, 1]]           # node -1: node N-1 mirrored
    out = []
    for k in range(n):
        prev = before if k == 0 else c[k - 1]
        for p in range(4):
            if c[k, p] and (not prev[p] or not c[k + 1, p]):
                out.append((k, p))
    return out


def interval_durations(t_single, t_double, settings: GaitSettings):
    """Durations of the N intervals (casadi or numpy)."""
    ns, nd = settings.n_single, settings.n_double
    if isinstance(t_single, (ca.MX, ca.SX)):
        return ca.vertcat(*[t_single / ns * ca.DM.ones(ns)] + ([t_double / nd * ca.DM.ones(nd)] if nd else []))
    return np.r_[np.full(ns, t_single / ns), np.full(nd, t_double / nd if nd else 0.0)]


def finite_differences(x_prev, x, x_next, h_back, h_fwd):
    """Three-point first and second derivatives on a non-uniform grid (columns are nodes)."""
    den = h_back * h_fwd * (h_back + h_fwd)
    d_fwd, d_back = x_next - x, x - x_prev
    xd = (h_back ** 2 * d_fwd + h_fwd ** 2 * d_back) / den
    xdd = 2.0 * (h_back * d_fwd - h_fwd * d_back) / den
    return xd, xdd


@dataclass
class GaitSolution:
    """What the solver returned, as node arrays (nodes 0..N, node N the mirrored node 0)."""

    settings: GaitSettings
    x: np.ndarray          # (N + 1, 16)
    xd: np.ndarray         # (N + 1, 16)
    xdd: np.ndarray        # (N + 1, 16)
    tau: np.ndarray        # (N + 1, 10) leg actuator torques
    forces: np.ndarray     # (N + 1, 4, 3) world-frame contact forces
    contact: np.ndarray    # (N + 1, 4)
    t: np.ndarray          # (N + 1,)
    single_time: float
    double_time: float
    step_width: float
    objective: float       # J/m, what IPOPT minimised
    energy_terms: dict     # J/m per named term
    stats: dict            # IPOPT status, iterations, time, constraint violation

    @property
    def step_time(self) -> float:
        return self.single_time + self.double_time

    @property
    def step_length(self) -> float:
        return self.settings.speed * self.step_time


class _Progress(ca.Callback):
    """IPOPT iteration callback: hands (iteration, objective, infeasibility) to ``report``."""

    def __init__(self, nx, ng, lbg, ubg, report):
        ca.Callback.__init__(self)
        self.nx, self.ng = nx, ng
        self.lbg, self.ubg = np.asarray(lbg), np.asarray(ubg)
        self.report, self.iteration = report, -1
        self.construct("gait_progress", {})

    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        name = ca.nlpsol_out(i)
        if name in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if name in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        if name == "f":
            return ca.Sparsity.dense(1)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        self.iteration += 1
        g = np.asarray(arg[ca.nlpsol_out().index("g")]).ravel()
        viol = float(np.max(np.r_[0.0, self.lbg - g, g - self.ubg]))
        self.report(self.iteration, float(arg[ca.nlpsol_out().index("f")]), viol)
        return [0]


class GaitProblem:
    """Builds the NLP of :mod:`planners.gait.problem` once; :meth:`solve` runs IPOPT from a guess."""

    def __init__(self, settings: GaitSettings, dynamics: GaitDynamics | None = None):
        settings.check()
        self.settings = s = settings
        self.dyn = dynamics or GaitDynamics(JointFriction() if s.joint_friction else None)
        n, ns, nd = s.n_intervals, s.n_single, s.n_double
        self.n = n
        # -- variables: [t_single, t_double, width, X (16 x N+1), FL (6 x N), FR (6 x nd)]
        self._layout = {}
        sizes = (("t_single", 1, 1), ("t_double", 1, 1), ("width", 1, 1), ("X", 16, n + 1),
                 ("FL", 6, n), ("FR", 6, nd))
        offset = 0
        for name, rows, cols in sizes:
            self._layout[name] = (offset, rows, cols)
            offset += rows * cols
        self.nz = offset
        z = ca.MX.sym("z", self.nz)
        v = {name: ca.reshape(z[o:o + r * c], r, c) for name, (o, r, c) in self._layout.items()}
        t_single, t_double, width, X = v["t_single"], v["t_double"], v["width"], v["X"]
        if nd == 0:
            t_double = ca.MX(0)
        step_time = t_single + t_double
        length = s.speed * step_time
        h = interval_durations(t_single, t_double, s)            # (N,)
        mirror = ca.DM(coordinate_matrix())
        ex = ca.DM.zeros(16)
        ex[0] = 1.0
        x_before = mirror @ X[:, n - 1] - length * ex            # node -1: the previous (mirrored) step
        x_prev = ca.horzcat(x_before, X[:, 0:n - 1])
        x_node, x_next = X[:, 0:n], X[:, 1:n + 1]
        h_fwd = h.T
        h_back = ca.horzcat(h[n - 1], h[0:n - 1].T)
        xd, xdd = finite_differences(x_prev, x_node, x_next, ca.repmat(h_back, 16, 1), ca.repmat(h_fwd, 16, 1))
        # forces are decision variables in units of the robot's weight (scaling for IPOPT)
        self.force_unit = force_unit = self.dyn.mass * bd.GRAVITY
        fl, fr = force_unit * v["FL"], force_unit * v["FR"]
        fr_full = ca.horzcat(ca.MX.zeros(6, ns), fr) if nd else ca.MX.zeros(6, n)
        forces = ca.vertcat(fl, fr_full)                         # (12, N), N
        base_res, tau = self.dyn.inverse_dynamics.map(n)(x_node, xd, xdd, forces)
        pts = self.dyn.points.map(n + 1)(X)                      # (24, N+1)
        pvel = self.dyn.point_velocities.map(n)(x_node, xd)      # (24, N)
        g, lbg, ubg = [], [], []

        def add(expr, lo, hi):
            expr = ca.vec(expr)
            g.append(expr)
            lbg.append(np.broadcast_to(lo, expr.shape[0]).astype(float))
            ubg.append(np.broadcast_to(hi, expr.shape[0]).astype(float))

        def rows(name):
            i = GAIT_POINTS.index(name)
            return slice(3 * i, 3 * i + 3)

        # dynamics
        add(base_res, 0.0, 0.0)
        # periodicity: x_N = mirror(x_0) + L e_x
        add(X[:, n] - (mirror @ X[:, 0] + length * ex), 0.0, 0.0)
        # stance footholds: left foot at x = 0, y = +w/2 (nodes 0..N-1); right foot at x = L, y = -w/2 (DS)
        # (toe x, y, z and heel y, z: the toe-heel distance is rigid, so heel x would be redundant)
        half = width / 2

        def foothold(side, x0, y0, nodes):
            toe, heel = pts[rows(f"toe_{side}"), nodes], pts[rows(f"heel_{side}"), nodes]
            count = toe.shape[1]
            add(toe - ca.repmat(ca.vertcat(x0 + TOE_X, y0, SPHERE), 1, count), 0.0, 0.0)
            add(heel[1:3, :] - ca.repmat(ca.vertcat(y0, SPHERE), 1, count), 0.0, 0.0)

        foothold("l", 0.0, half, slice(0, n))
        if nd:
            foothold("r", length, -half, slice(ns, n))
        for name in ("toe_r", "heel_r"):
            # swing: above the floor; clearance in the middle of the swing
            z_swing = pts[rows(name).start + 2, 0:ns]
            lo = np.full(ns, SPHERE + s.swing_margin)
            lo[0] = SPHERE
            window = [k for k in range(ns) if s.clearance_window[0] * ns <= k <= s.clearance_window[1] * ns]
            lo[window] = SPHERE + s.clearance
            add(z_swing, lo, np.inf)
            # touchdown: the last swing node moves slower than touchdown_speed along each axis
            add(pvel[rows(name), ns - 1], -s.touchdown_speed, s.touchdown_speed)
        # no leg crossing
        for a, b in (("ankle_l", "ankle_r"), ("knee_l", "knee_r")):
            add(pts[rows(a).start + 1, :] - pts[rows(b).start + 1, :], s.lateral_gap, np.inf)
        # friction pyramids (fz >= 0 is a bound below)
        mu = s.friction_coefficient
        for f in (v["FL"], v["FR"]):
            for p in range(f.shape[0] // 3):
                fx, fy, fz = f[3 * p, :], f[3 * p + 1, :], f[3 * p + 2, :]
                add(ca.vertcat(mu * fz - fx, mu * fz + fx, mu * fz - fy, mu * fz + fy), 0.0, np.inf)
        # motor torque envelope
        gm, hm = torque_envelope(s.motor_peak)
        add(ca.DM(gm) @ tau, -np.inf, np.repeat(hm, n))
        # the floor does no positive work: at the nodes where a contact begins or ends (its finite-
        # difference velocity sees the neighbour off the floor), f . v <= 0
        w_node = (h_back + h_fwd) / 2                            # (1, N) quadrature weights
        contact_vel = ca.vertcat(*[pvel[rows(name), :] for name in GaitDynamics.CONTACTS])
        floor_work = 0
        for node, point in boundary_contacts(s):
            r = slice(3 * point, 3 * point + 3)
            floor_power = ca.dot(forces[r, node], contact_vel[r, node])
            add(floor_power, -np.inf, 0.0)
            floor_work = floor_work + w_node[node] * floor_power
        # energy balance over the cycle: on a periodic motion the joints' rigid-body work and the floor's
        # work (only where a contact begins or ends: a foot in stance does not move) sum to zero, so the
        # actuators supply what the joint friction and the touchdowns dissipate. The finite differences
        # meet this only to O(h^2); without it the optimiser would harvest that error as free energy.
        friction_tau = self.dyn.friction.torque(xd[6:16, :]) if self.dyn.friction is not None else 0.0
        balance = ca.sum2(ca.sum1(xd[6:16, :] * (tau - friction_tau)) * w_node) + floor_work
        if s.energy_balance:
            add(balance, 0.0, 0.0)
        self.g = ca.vertcat(*g)
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)

        # -- objective; parameters (eps of the smooth |.|, energy weight, torque-squared weight) let the
        # same solver run the homotopy of :meth:`solve`
        par = ca.MX.sym("par", 3)
        eps, w_energy, w_torque = par[0], par[1], par[2]
        qd_legs = xd[6:16, :]
        power = tau * qd_legs
        tau_next = ca.horzcat(tau[:, 1:n], ca.DM(leg_matrix()) @ tau[:, 0])   # node N: node 0 mirrored
        wt = s.weights
        terms = {
            "energy": w_energy * ca.sum2(ca.sum1(smooth_abs(power, eps)) * w_node),
            "torque_squared": w_torque * ca.sum2(ca.sum1(tau ** 2) * w_node),
            "torque_rate": wt["torque_rate"] * ca.sum2(ca.sum1((tau_next - tau) ** 2) / h_fwd),
            "joint_acceleration": wt["joint_acceleration"] * ca.sum2(ca.sum1(xdd[6:16, :] ** 2) * w_node),
            "contact_force": wt["contact_force"] * ca.sum2(ca.sum1(forces ** 2) * w_node),
            "base_attitude": wt["base_attitude"] * ca.sum2(ca.sum1(x_node[3:6, :] ** 2) * w_node),
        }
        self.objective = sum(terms.values()) / length
        z_out = {"h": h, "xd": xd, "xdd": xdd, "tau": tau, "forces": forces, "power": power, "balance": balance}
        self._outputs = ca.Function("outputs", [z, par], [z_out[k] for k in z_out] + [terms[k] / length for k in terms])
        self._output_names = list(z_out)
        self._term_names = list(terms)

        # -- bounds on the variables
        lbz, ubz = np.full(self.nz, -np.inf), np.full(self.nz, np.inf)
        self._bound(lbz, ubz, "t_single", *s.single_time)
        self._bound(lbz, ubz, "t_double", *(s.double_time if nd else (0.0, 0.0)))
        self._bound(lbz, ubz, "width", *s.step_width)
        lo_x, hi_x = np.full(16, -np.inf), np.full(16, np.inf)
        lo_x[2], hi_x[2] = s.base_height
        lo_x[3:5], hi_x[3:5] = -s.base_tilt, s.base_tilt
        lo_x[5], hi_x[5] = -s.yaw_bound, s.yaw_bound
        lo_x[6:16] = [j.lower for j in bd.JOINTS[:10]]
        hi_x[6:16] = [j.upper for j in bd.JOINTS[:10]]
        for knee in (9, 14):
            hi_x[knee] = min(hi_x[knee], s.knee_max)
        for yaw in (6, 11):
            lo_x[yaw], hi_x[yaw] = max(lo_x[yaw], -s.yaw_bound), min(hi_x[yaw], s.yaw_bound)
        self._bound(lbz, ubz, "X", np.repeat(lo_x[:, None], n + 1, 1), np.repeat(hi_x[:, None], n + 1, 1))
        for name in ("FL", "FR"):
            o, r, c = self._layout[name]
            lo_f, hi_f = np.full((r, c), -np.inf), np.full((r, c), np.inf)
            lo_f[2::3, :], hi_f[2::3, :] = 0.0, s.max_normal_force / self.force_unit
            self._bound(lbz, ubz, name, lo_f, hi_f)
        self.lbz, self.ubz = lbz, ubz
        self._nlp = {"x": z, "p": par, "f": self.objective, "g": self.g}
        self._solvers: dict = {}
        self._progress, self._stage = (None, 1), ""

    # -- helpers -------------------------------------------------------------------------------
    def _bound(self, lbz, ubz, name, lo, hi):
        o, r, c = self._layout[name]
        lbz[o:o + r * c] = np.broadcast_to(lo, (r, c)).reshape(-1, order="F")
        ubz[o:o + r * c] = np.broadcast_to(hi, (r, c)).reshape(-1, order="F")

    def pack(self, values: dict) -> np.ndarray:
        z = np.zeros(self.nz)
        for name, (o, r, c) in self._layout.items():
            if r * c:
                z[o:o + r * c] = np.broadcast_to(np.asarray(values[name], dtype=float), (r, c)).reshape(-1, order="F")
        return z

    def unpack(self, z: np.ndarray) -> dict:
        return {name: np.asarray(z[o:o + r * c]).reshape((r, c), order="F") for name, (o, r, c) in self._layout.items()}

    def ipopt_options(self, warm: bool = False) -> dict:
        s = self.settings
        opts = {"max_iter": s.max_iter, "tol": s.tol, "constr_viol_tol": s.tol / 10,
                # stop where the objective has settled (relative change) on a feasible point
                "acceptable_tol": 1e-2, "acceptable_iter": 15, "acceptable_obj_change_tol": 1e-4,
                "acceptable_constr_viol_tol": s.tol,
                "mu_strategy": "adaptive", "nlp_scaling_method": "gradient-based", "print_level": 0, "sb": "yes"}
        if warm:
            opts.update({"warm_start_init_point": "yes", "mu_init": 1e-4, "warm_start_bound_push": 1e-6,
                         "warm_start_mult_bound_push": 1e-6, "warm_start_slack_bound_push": 1e-6})
        return opts

    def stages(self, from_scratch: bool) -> list[tuple[str, tuple[float, float, float]]]:
        """The homotopy IPOPT runs: (name, (eps W, energy weight, torque-squared weight)). From a
        kinematic guess: a torque-squared gait first (a well-conditioned problem that makes the guess
        dynamically feasible), then the energy with a wide smoothing, then the settings' smoothing;
        from a stored gait (a neighbouring speed) the last two."""
        smooth, final = ("energy_smooth", (0.05, 1.0, 0.0)), ("energy", (self.settings.smooth_abs, 1.0, 0.0))
        if not from_scratch:
            return [smooth, final]
        return [("torque", (1.0, 0.0, TORQUE_HOMOTOPY_WEIGHT)), smooth, final]

    # -- solve ---------------------------------------------------------------------------------
    def _solver(self, warm: bool):
        """The IPOPT instance (built once per kind: cold start, or warm start with multipliers)."""
        if warm not in self._solvers:
            opts = {"expand": True, "print_time": False, "ipopt": self.ipopt_options(warm=warm)}
            opts["iteration_callback"] = _Progress(self.nz, self.g.shape[0], self.lbg, self.ubg, self._report)
            self._solvers[warm] = (ca.nlpsol("gait", "ipopt", self._nlp, opts), opts["iteration_callback"])
        solver, callback = self._solvers[warm]
        callback.iteration = -1
        return solver

    def _report(self, iteration, objective, violation):
        fn, every = self._progress
        if fn is not None and iteration % every == 0:
            fn(self._stage, iteration, objective, violation)

    def solve(self, guess: dict | None = None, progress=None, progress_every: int = 10) -> GaitSolution:
        """Run the IPOPT stages of :meth:`stages` from ``guess`` (a :meth:`unpack`-style dict, e.g. a
        stored gait's; None: :func:`initial_guess` and the full homotopy). ``progress(stage, iteration,
        objective, infeasibility)`` is called every ``progress_every`` iterations."""
        z = self.pack(guess if guess is not None else initial_guess(self.settings, self.dyn))
        z = np.clip(z, self.lbz, self.ubz)
        lam_x = lam_g = None
        history, t_build, t_solve, iterations = [], 0.0, 0.0, 0
        stages = self.stages(from_scratch=guess is None)
        self._progress = (progress, progress_every)
        for name, par in stages:
            warm = lam_g is not None
            self._stage = name
            t0 = time.perf_counter()
            solver = self._solver(warm)
            t_build += time.perf_counter() - t0
            args = {"x0": z, "p": par, "lbx": self.lbz, "ubx": self.ubz, "lbg": self.lbg, "ubg": self.ubg}
            if warm:
                args.update(lam_x0=lam_x, lam_g0=lam_g)
            t0 = time.perf_counter()
            res = solver(**args)
            t_solve += time.perf_counter() - t0
            st = solver.stats()
            self.last_stats = st
            z = np.asarray(res["x"]).ravel()
            lam_x, lam_g = np.asarray(res["lam_x"]).ravel(), np.asarray(res["lam_g"]).ravel()
            iterations += int(st.get("iter_count", 0))
            history.append({"stage": name, "parameters": list(par), "status": st.get("return_status", "unknown"),
                            "iterations": int(st.get("iter_count", -1)), "objective": float(res["f"])})
        gval = np.asarray(res["g"]).ravel()
        viol = float(np.max(np.r_[0.0, self.lbg - gval, gval - self.ubg, self.lbz - z, z - self.ubz]))
        stats = {"solver": "ipopt", "status": history[-1]["status"], "success": bool(st.get("success")),
                 "iterations": iterations, "solve_time_s": t_solve, "build_time_s": t_build,
                 "constraint_violation": viol, "options": self.ipopt_options(), "stages": history,
                 "variables": self.nz, "constraints": int(self.g.shape[0])}
        return self._solution(z, par, float(res["f"]), stats)

    def _solution(self, z, par, objective, stats) -> GaitSolution:
        s, n = self.settings, self.n
        v = self.unpack(z)
        out = self._outputs(z, par)
        named = dict(zip(self._output_names, [np.asarray(o) for o in out[:len(self._output_names)]]))
        terms = {k: float(o) for k, o in zip(self._term_names, out[len(self._output_names):])}
        x = v["X"].T                                             # (N+1, 16)
        mirror = coordinate_matrix()
        # node N is node 0 of the next step: its rates and loads are node 0's, mirrored
        xd = np.vstack([named["xd"].T, named["xd"][:, 0] @ mirror.T])
        xdd = np.vstack([named["xdd"].T, named["xdd"][:, 0] @ mirror.T])
        tau = np.vstack([named["tau"].T, mirror_legs(named["tau"][:, 0])])
        f = named["forces"].T.reshape(n, 4, 3)
        forces = np.concatenate([f, mirror_points(f[0])[None]], axis=0)
        h = named["h"].ravel()
        t = np.r_[0.0, np.cumsum(h)]
        t_double = float(v["t_double"][0, 0]) if s.n_double else 0.0
        return GaitSolution(s, x, xd, xdd, tau, forces, expected_contacts(s.n_single, s.n_double), t, float(v["t_single"][0, 0]), t_double,
                            float(v["width"][0, 0]), objective, terms, stats)


# -- initial guess ---------------------------------------------------------------------------------
def _leg_ik(dyn: GaitDynamics, x: np.ndarray, targets: dict, iterations: int = 30) -> np.ndarray:
    """Leg joints of ``x`` moved (damped least squares) so that the named points reach ``targets``."""
    x = x.copy()
    names = list(targets)
    idx = np.concatenate([np.arange(3 * GAIT_POINTS.index(nm), 3 * GAIT_POINTS.index(nm) + 3) for nm in names])
    goal = np.concatenate([targets[nm] for nm in names])
    for _ in range(iterations):
        err = goal - np.asarray(dyn.points(x)).ravel()[idx]
        if np.max(np.abs(err)) < 1e-9:
            break
        jac = np.asarray(dyn.points_jacobian(x))[idx][:, 6:16]
        step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-6 * np.eye(len(idx)), err)
        x[6:16] += step
    return x


def initial_guess(settings: GaitSettings, dyn: GaitDynamics) -> dict:
    """A kinematic walking guess: the base moving forward at the speed at a constant height, swaying
    sideways as a linear inverted pendulum over the stance foot (cosh in single support, a straight
    transfer in double support, mirror-periodic), the stance foot flat, the swing foot on a sine arc;
    joints by inverse kinematics; contact forces by least squares on the base dynamics."""
    s, n, ns, nd = settings, settings.n_intervals, settings.n_single, settings.n_double
    t_double = float(np.mean(s.double_time)) if nd else 0.0
    t_single = float(np.clip(s.initial_step_time - t_double, *s.single_time))
    width = float(np.clip(s.initial_width, *s.step_width))
    step_time = t_single + t_double
    length = s.speed * step_time
    h = interval_durations(t_single, t_double, s)
    t = np.r_[0.0, np.cumsum(h)]
    omega = math.sqrt(bd.GRAVITY / max(s.initial_base_height - 0.05, 0.1))
    c, sh = math.cosh(omega * t_single / 2), math.sinh(omega * t_single / 2)
    d = width / (2 * c + omega * sh * t_double)       # LIP sway: y = w/2 - d cosh(omega (t - T_ss/2))
    y_end = width / 2 - d * c
    x = np.zeros(16)
    x[6:16] = bd.VENDOR_STANCE_LEG_L + bd.VENDOR_STANCE_LEG_R
    X = np.zeros((16, n + 1))
    for k in range(n + 1):
        x[0] = -length / 2 + s.speed * t[k]
        if t[k] <= t_single:
            x[1] = width / 2 - d * math.cosh(omega * (t[k] - t_single / 2))
        else:
            x[1] = y_end - 2 * y_end * (t[k] - t_single) / max(t_double, 1e-9)
        x[2] = s.initial_base_height
        x[3:6] = 0.0
        if k < ns:
            phase = k / ns
            swing_x = -length + 2 * length * (1 - math.cos(math.pi * phase)) / 2
            swing_z = s.initial_swing_height * math.sin(math.pi * phase)
        else:
            swing_x, swing_z = length, 0.0
        targets = {"toe_l": np.array([TOE_X, width / 2, SPHERE]), "heel_l": np.array([HEEL_X, width / 2, SPHERE]),
                   "toe_r": np.array([swing_x + TOE_X, -width / 2, SPHERE + swing_z]),
                   "heel_r": np.array([swing_x + HEEL_X, -width / 2, SPHERE + swing_z])}
        x = _leg_ik(dyn, x, targets)
        X[:, k] = x
    X[:, n] = coordinate_matrix() @ X[:, 0]
    X[0, n] += length
    forces = _least_squares_forces(dyn, X, h, length, expected_contacts(ns, nd)[:n])
    unit = dyn.mass * bd.GRAVITY
    fl = forces[:, 0:6].T / unit
    fr = forces[ns:, 6:12].T / unit
    return {"t_single": t_single, "t_double": t_double, "width": width, "X": X, "FL": fl, "FR": fr}


def node_rates(X: np.ndarray, h: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray]:
    """(xd, xdd) at nodes 0..N-1 (columns) of a periodic step X (16 x N+1) on intervals ``h``."""
    n = X.shape[1] - 1
    before = coordinate_matrix() @ X[:, n - 1]
    before[0] -= length
    x_prev = np.column_stack([before, X[:, :n - 1]])
    h_back = np.r_[h[n - 1], h[:n - 1]]
    return finite_differences(x_prev, X[:, :n], X[:, 1:], h_back, h)


def _least_squares_forces(dyn: GaitDynamics, X, h, length, contact) -> np.ndarray:
    """(N, 12) contact forces that best balance the base rows of the dynamics at each node (regularised
    toward an even share of the weight), zero at the points not in contact, fz >= 0."""
    xd, xdd = node_rates(X, h, length)
    n = X.shape[1] - 1
    weight = dyn.mass * bd.GRAVITY
    out = np.zeros((n, 12))
    for k in range(n):
        active = np.repeat(contact[k], 3)
        nominal = np.zeros(12)
        nominal[2::3] = np.where(contact[k], weight / max(contact[k].sum(), 1), 0.0)
        r0 = np.asarray(dyn.inverse_dynamics(X[:, k], xd[:, k], xdd[:, k], np.zeros(12))[0]).ravel()
        cols = []
        for j in np.flatnonzero(active):
            e = np.zeros(12)
            e[j] = 1.0
            cols.append(np.asarray(dyn.inverse_dynamics(X[:, k], xd[:, k], xdd[:, k], e)[0]).ravel() - r0)
        b = np.column_stack(cols)
        reg = 1e-2
        f = np.linalg.solve(b.T @ b + reg * np.eye(b.shape[1]), -b.T @ r0 + reg * nominal[active])
        out[k, active] = f
    out[:, 2::3] = np.maximum(out[:, 2::3], 0.0)
    return out


# -- the solution as a gait ------------------------------------------------------------------------
def solution_to_gait(sol: GaitSolution, dyn: GaitDynamics, provenance: dict | None = None):
    """The :class:`planners.gait.library.Gait` of a solution: node arrays, metrics, provenance."""
    from planners.gait.library import Gait

    s = sol.settings
    n = s.n_intervals
    x, xd = sol.x, sol.xd
    points = np.array([np.asarray(dyn.points(x[k])).reshape(8, 3)[:6] for k in range(n + 1)])
    point_vel = np.array([np.asarray(dyn.point_velocities(x[k], xd[k])).reshape(8, 3)[:6] for k in range(n + 1)])
    com = np.array([np.asarray(dyn.com(x[k])).ravel() for k in range(n + 1)])
    com_vel = np.array([np.asarray(dyn.com_velocity(x[k], xd[k])).ravel() for k in range(n + 1)])
    nodes = {"t": sol.t, "x": x, "xd": xd, "xdd": sol.xdd, "tau": sol.tau, "forces": sol.forces,
             "contact": sol.contact, "com": com, "com_velocity": com_vel, "points": points,
             "point_velocities": point_vel}
    gait = Gait(speed=s.speed, step_time=sol.step_time, single_time=sol.single_time, double_time=sol.double_time,
                step_length=sol.step_length, step_width=sol.step_width, n_single=s.n_single, n_double=s.n_double,
                nodes=nodes)
    gait.metrics = gait_metrics(gait, dyn, s)
    gait.provenance = {"settings": s.to_dict(), "solver": sol.stats, "objective_j_per_m": sol.objective,
                       "objective_terms_j_per_m": sol.energy_terms,
                       "model": {"source": "models.bruce_data (floating base, 10 leg joints, arms held at "
                                           "the nominal pose)", "mass_kg": dyn.mass,
                                 "joint_friction": dataclasses.asdict(dyn.friction) if dyn.friction else None},
                       **(provenance or {})}
    return gait


def gait_metrics(gait, dyn: GaitDynamics, settings: GaitSettings) -> dict:
    """Predicted figures of a gait: powers (W), energy per metre, CoT, posture, clearance, limits."""
    nd = gait.nodes
    n = gait.n_single + gait.n_double
    w = gait.quadrature_weights()
    p = (nd["tau"] * nd["xd"][:, 6:16])[:n]
    mean = lambda v: float(np.sum(np.asarray(v) * w) / gait.step_time)  # noqa: E731
    p_abs = mean(np.abs(p).sum(1))
    eps = settings.smooth_abs
    p_smooth = mean((np.sqrt(p ** 2 + eps ** 2) - eps).sum(1))
    fr = dyn.friction.torque(nd["xd"][:n, 6:16]) if dyn.friction is not None else np.zeros((n, 10))
    contact_power = np.zeros(n)
    for node, point in boundary_contacts(settings):
        contact_power[node] += nd["forces"][node, point] @ nd["point_velocities"][node, point]
    ns = gait.n_single
    swing = nd["points"][:ns, 2:4, 2] - SPHERE              # right toe and heel above the floor
    weight = dyn.mass * bd.GRAVITY
    tau_motor = nd["tau"][:n] @ torque_envelope()[0][:10].T
    return {
        "predicted_power_w": p_abs,
        "predicted_power_smooth_w": p_smooth,
        "positive_power_w": mean(np.maximum(p, 0.0).sum(1)),
        "net_power_w": mean(p.sum(1)),
        "friction_power_w": mean((fr * nd["xd"][:n, 6:16]).sum(1)),
        "touchdown_dissipation_w": -mean(contact_power),
        "energy_per_metre_j": p_abs / gait.speed,
        "cost_of_transport": p_abs / (weight * gait.speed),
        "knee_stance_mean_rad": float(np.mean(nd["x"][:n, 9])),
        "knee_stance_min_rad": float(np.min(nd["x"][:n, 9])),
        "knee_swing_min_rad": float(np.min(nd["x"][:ns, 14])),
        "base_height_mean_m": mean(nd["x"][:n, 2]),
        "base_height_min_m": float(np.min(nd["x"][:, 2])),
        "base_height_max_m": float(np.max(nd["x"][:, 2])),
        "com_height_mean_m": mean(nd["com"][:n, 2]),
        "com_height_range_m": float(np.ptp(nd["com"][:, 2])),
        "base_pitch_mean_rad": mean(nd["x"][:n, 4]),
        "swing_apex_m": float(np.max(np.min(swing, axis=1))),
        "swing_ankle_apex_m": float(np.max(nd["points"][:ns, 5, 2]) - ANKLE_HEIGHT),
        "max_motor_torque_nm": float(np.max(np.abs(tau_motor))),
        "max_joint_torque_nm": float(np.max(np.abs(nd["tau"]))),
        "max_joint_speed_rad_s": float(np.max(np.abs(nd["xd"][:, 6:16]))),
        "max_normal_force_n": float(np.max(nd["forces"][:, :, 2])),
        "mass_kg": dyn.mass,
    }


def guess_from_gait(gait, settings: GaitSettings) -> dict:
    """A starting point from a stored gait on the same node grid (e.g. a neighbouring speed): its
    nodes, phase durations and width; the base and swing foot stretched to the new step length."""
    if (gait.n_single, gait.n_double) != (settings.n_single, settings.n_double):
        raise GaitSettingsError(f"the starting gait has {gait.n_single}+{gait.n_double} intervals, the problem "
                                f"{settings.n_single}+{settings.n_double}; optimise on the gait's grid "
                                f"(--nodes {gait.n_single},{gait.n_double}) or start from scratch")
    X = gait.nodes["x"].T.copy()
    t_single = float(np.clip(gait.single_time, *settings.single_time))
    t_double = float(np.clip(gait.double_time, *settings.double_time)) if settings.n_double else 0.0
    length = settings.speed * (t_single + t_double)
    X[0] = X[0] * (length / gait.step_length)                 # base x (and its periodic image) stretched
    unit = float((gait.provenance.get("model") or {}).get("mass_kg", bd.total_mass())) * bd.GRAVITY
    f = gait.nodes["forces"][:-1].reshape(-1, 12) / unit
    return {"t_single": t_single, "t_double": t_double,
            "width": float(np.clip(gait.step_width, *settings.step_width)), "X": X,
            "FL": f[:, 0:6].T, "FR": f[settings.n_single:, 6:12].T}
