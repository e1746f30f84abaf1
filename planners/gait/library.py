"""Gait files and the gait library: one optimised step per file, its provenance, validation with clear
errors, interpolation by speed, and time-indexed references over any number of steps.

A gait file is JSON (``*.json``, format ``eco-mpc-gait``, version 1):

* ``speed``, ``step_time``, ``single_time``, ``double_time``, ``step_length``, ``step_width``,
  ``n_single``, ``n_double``;
* ``nodes``: arrays over the N + 1 nodes of the LEFT-stance step (node N is the first node of the
  mirrored right-stance step): ``t`` (s), ``x`` (base position m, base roll-pitch-yaw rad, 10 leg
  joints rad in model order), ``xd``, ``xdd`` (their rates), ``tau`` (10 leg actuator torques, N m,
  joint friction included), ``forces`` (world-frame forces at toe_l, heel_l, toe_r, heel_r, N),
  ``contact`` (flags, same order), ``com``, ``com_velocity`` (m, m/s), ``points`` and
  ``point_velocities`` (toe_l, heel_l, toe_r, heel_r, ankle_l, ankle_r in the world);
* ``metrics``: the predicted mean power (sum |tau qdot| over the leg joints, W, as the bench meters
  it), energy per metre, knee angle, base and CoM height, swing apex, ...;
* ``provenance``: the gait settings, the solver (status, iterations, time, options, stages),
  the objective value and its terms, the source commit, package versions and the model's mass.

The world frame of a gait: x forward, the left (stance) ankle at x = 0, y = +width/2, floor at z = 0.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from planners.gait.mirror import (coordinate_matrix, mirror_coordinates, mirror_legs, mirror_points,
                                  mirror_vectors)

FORMAT = "eco-mpc-gait"
VERSION = 1
LIBRARY_DIR = Path(__file__).resolve().parent / "library"
POINT_NAMES = ("toe_l", "heel_l", "toe_r", "heel_r", "ankle_l", "ankle_r")
PERIODICITY_TOLERANCE = 1e-6   # m / rad: what a stored gait must meet (IPOPT meets 1e-7)


class GaitFileError(ValueError):
    """A gait file is missing, unreadable or does not describe a valid gait (the message says which
    field and why)."""


#: node arrays: name -> shape after the node axis
NODE_ARRAYS = {"t": (), "x": (16,), "xd": (16,), "xdd": (16,), "tau": (10,), "forces": (4, 3), "contact": (4,),
               "com": (3,), "com_velocity": (3,), "points": (6, 3), "point_velocities": (6, 3)}
SCALARS = ("speed", "step_time", "single_time", "double_time", "step_length", "step_width")


@dataclass
class Gait:
    """One optimised step (left stance) and everything needed to repeat it as a symmetric gait."""

    speed: float
    step_time: float
    single_time: float
    double_time: float
    step_length: float
    step_width: float
    n_single: int
    n_double: int
    nodes: dict
    metrics: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)

    @property
    def n_nodes(self) -> int:
        return self.n_single + self.n_double + 1

    # -- derived -------------------------------------------------------------------------------
    def power(self) -> np.ndarray:
        """(N + 1, 10) joint power tau_j qdot_j (W)."""
        return self.nodes["tau"] * self.nodes["xd"][:, 6:16]

    def quadrature_weights(self) -> np.ndarray:
        """(N,) weights of nodes 0..N-1 on the periodic grid (they sum to the step time)."""
        h = np.diff(self.nodes["t"])
        return (np.r_[h[-1], h[:-1]] + h) / 2

    def periodicity_error(self) -> float:
        """max |x_N - (mirror(x_0) + L e_x)| (m, rad): the periodicity constraint's residual."""
        x = self.nodes["x"]
        return float(np.max(np.abs(x[-1] - mirror_coordinates(x[0], self.step_length))))

    # -- I/O -----------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"format": FORMAT, "version": VERSION,
                **{k: float(getattr(self, k)) for k in SCALARS},
                "n_single": int(self.n_single), "n_double": int(self.n_double),
                "nodes": {k: np.asarray(v).tolist() for k, v in self.nodes.items()},
                "metrics": self.metrics, "provenance": self.provenance}

    def save(self, path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_dict(), indent=1, allow_nan=False, default=_json_default) + "\n")
        return path

    @classmethod
    def from_dict(cls, d: dict, source: str = "gait") -> "Gait":
        def fail(where, why):
            raise GaitFileError(f"{source}: {where}: {why}")

        if not isinstance(d, dict):
            fail("top level", f"expected a JSON object, got {type(d).__name__}")
        if d.get("format") != FORMAT:
            fail("format", f"expected {FORMAT!r}, got {d.get('format')!r} (not a gait file)")
        if d.get("version") != VERSION:
            fail("version", f"this code reads version {VERSION}, the file is version {d.get('version')!r}")
        missing = [k for k in SCALARS + ("n_single", "n_double", "nodes") if k not in d]
        if missing:
            fail("fields", f"missing {missing}")
        scalars = {}
        for k in SCALARS:
            v = d[k]
            if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
                fail(k, f"expected a finite number, got {v!r}")
            scalars[k] = float(v)
        for k in ("n_single", "n_double"):
            if not isinstance(d[k], int) or isinstance(d[k], bool) or d[k] < 0:
                fail(k, f"expected a non-negative integer, got {d[k]!r}")
        if d["n_single"] < 2:
            fail("n_single", f"needs at least 2 intervals, got {d['n_single']}")
        n_nodes = d["n_single"] + d["n_double"] + 1
        raw = d["nodes"]
        if not isinstance(raw, dict):
            fail("nodes", "expected an object of node arrays")
        absent = [k for k in NODE_ARRAYS if k not in raw]
        if absent:
            fail("nodes", f"missing arrays {absent}")
        nodes = {}
        for k, tail in NODE_ARRAYS.items():
            try:
                arr = np.asarray(raw[k], dtype=bool if k == "contact" else float)
            except (TypeError, ValueError):
                fail(f"nodes.{k}", "not a numeric array")
            want = (n_nodes,) + tail
            if arr.shape != want:
                fail(f"nodes.{k}", f"shape {arr.shape}, expected {want} (n_single + n_double + 1 nodes)")
            if arr.dtype != bool and not np.all(np.isfinite(arr)):
                fail(f"nodes.{k}", "holds NaN or infinite values")
            nodes[k] = arr
        gait = cls(**scalars, n_single=d["n_single"], n_double=d["n_double"], nodes=nodes,
                   metrics=d.get("metrics") or {}, provenance=d.get("provenance") or {})
        problems = validate(gait)
        if problems:
            fail("content", "; ".join(problems))
        return gait

    @classmethod
    def load(cls, path) -> "Gait":
        path = Path(path)
        if not path.exists():
            raise GaitFileError(f"{path}: no such gait file")
        if path.is_dir():
            raise GaitFileError(f"{path}: is a directory, not a gait file")
        try:
            d = json.loads(path.read_text())
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise GaitFileError(f"{path}: not valid JSON ({exc})") from exc
        return cls.from_dict(d, str(path))


def _json_default(obj):
    """numpy values in the metrics and provenance as plain JSON."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def expected_contacts(n_single: int, n_double: int) -> np.ndarray:
    """(N + 1, 4) contact flags of the step: left foot down at nodes 0..N-1, right foot from node
    n_single (touchdown) on; node N is the mirrored node 0 (left foot just lifted)."""
    n = n_single + n_double
    c = np.zeros((n + 1, 4), dtype=bool)
    c[:n, 0:2] = True
    c[n_single:, 2:4] = True
    c[n, 0:2] = False
    return c


def validate(gait: Gait, periodicity_tolerance: float = PERIODICITY_TOLERANCE) -> list[str]:
    """What is wrong with a gait's content (empty when it is a valid periodic gait)."""
    out = []
    nd = gait.nodes
    if not (0.0 < gait.speed <= 1.0):
        out.append(f"speed {gait.speed} m/s is outside (0, 1]")
    if gait.step_time <= 0 or gait.single_time <= 0 or gait.double_time < 0:
        out.append("phase durations must be positive")
    if abs(gait.single_time + gait.double_time - gait.step_time) > 1e-9:
        out.append(f"single_time + double_time = {gait.single_time + gait.double_time} differs from "
                   f"step_time {gait.step_time}")
    if abs(gait.step_length - gait.speed * gait.step_time) > 1e-9:
        out.append(f"step_length {gait.step_length} m is not speed x step_time = {gait.speed * gait.step_time} m")
    t = nd["t"]
    if abs(t[0]) > 1e-12 or np.any(np.diff(t) <= 0) or abs(t[-1] - gait.step_time) > 1e-9:
        out.append("nodes.t must rise from 0 to step_time")
    if not np.array_equal(nd["contact"], expected_contacts(gait.n_single, gait.n_double)):
        out.append("nodes.contact is not the step's schedule (left stance, right touchdown at node n_single)")
    err = float(np.max(np.abs(nd["x"][-1] - mirror_coordinates(nd["x"][0], gait.step_length))))
    if err > periodicity_tolerance:
        out.append(f"periodicity x_N = mirror(x_0) + L violated by {err:.3g} (tolerance {periodicity_tolerance:g})")
    return out


# -- the library -----------------------------------------------------------------------------------
def interpolate(a: Gait, b: Gait, speed: float) -> Gait:
    """The gait at ``speed`` between gaits ``a`` and ``b`` (same node grid): node arrays and the step
    length blend linearly; the step time is step_length / speed so that the speed holds exactly, and
    the phase durations scale with it."""
    if (a.n_single, a.n_double) != (b.n_single, b.n_double):
        raise ValueError(f"gaits at {a.speed} and {b.speed} m/s have different node grids "
                         f"({a.n_single}+{a.n_double} and {b.n_single}+{b.n_double} intervals)")
    if a.speed == b.speed:
        alpha = 0.0
    else:
        alpha = (speed - a.speed) / (b.speed - a.speed)
    if not (-1e-12 <= alpha <= 1 + 1e-12):
        raise ValueError(f"speed {speed} m/s is outside [{a.speed}, {b.speed}]")

    def mix(u, v):
        return (1 - alpha) * np.asarray(u, dtype=float) + alpha * np.asarray(v, dtype=float)

    length = float(mix(a.step_length, b.step_length))
    step_time = length / speed
    frac = float(mix(a.single_time / a.step_time, b.single_time / b.step_time))
    nodes = {k: (a.nodes[k].copy() if k == "contact" else mix(a.nodes[k], b.nodes[k])) for k in a.nodes}
    tau_a = a.nodes["t"] / a.step_time
    tau_b = b.nodes["t"] / b.step_time
    # node times: the blended phase grid on the new durations (single, then double support)
    ns = a.n_single
    phase = mix(tau_a, tau_b)
    single = phase[:ns + 1] / phase[ns] * frac * step_time
    double = single[-1] + (phase[ns:] - phase[ns]) / max(1.0 - phase[ns], 1e-12) * (1 - frac) * step_time
    nodes["t"] = np.r_[single, double[1:]]
    # the periodic image keeps the new step length exactly
    nodes["x"][-1] = mirror_coordinates(nodes["x"][0], length)
    return Gait(speed=speed, step_time=step_time, single_time=frac * step_time, double_time=(1 - frac) * step_time,
                step_length=length, step_width=float(mix(a.step_width, b.step_width)), n_single=a.n_single,
                n_double=a.n_double, nodes=nodes,
                metrics={k: float(mix(a.metrics[k], b.metrics[k])) for k in a.metrics
                         if k in b.metrics and isinstance(a.metrics[k], (int, float))},
                provenance={"interpolated_from": [a.provenance.get("file", a.speed), b.provenance.get("file", b.speed)],
                            "alpha": alpha})


class GaitLibrary:
    """Gaits sorted by speed; :meth:`at` interpolates between the two nearest."""

    def __init__(self, gaits):
        gaits = sorted(gaits, key=lambda g: g.speed)
        if not gaits:
            raise GaitFileError("the gait library is empty")
        speeds = [g.speed for g in gaits]
        if len(set(speeds)) != len(speeds):
            raise GaitFileError(f"the gait library holds two gaits at one speed: {speeds}")
        self.gaits = gaits

    @property
    def speeds(self) -> list[float]:
        return [g.speed for g in self.gaits]

    @classmethod
    def load(cls, directory: str | os.PathLike | None = None) -> "GaitLibrary":
        """Every ``*.json`` gait in ``directory`` (default: the library stored in the package)."""
        d = Path(directory) if directory is not None else LIBRARY_DIR
        if not d.is_dir():
            raise GaitFileError(f"{d}: no such gait library directory")
        files = sorted(d.glob("*.json"))
        if not files:
            raise GaitFileError(f"{d}: holds no gait files (*.json)")
        gaits = []
        for f in files:
            g = Gait.load(f)
            g.provenance.setdefault("file", f.name)
            gaits.append(g)
        return cls(gaits)

    def at(self, speed: float) -> Gait:
        """The gait at ``speed`` (m/s): a stored one, or the blend of its two neighbours."""
        speeds = self.speeds
        if not (speeds[0] - 1e-9 <= speed <= speeds[-1] + 1e-9):
            raise ValueError(f"speed {speed} m/s is outside the library's range [{speeds[0]}, {speeds[-1]}] m/s")
        for g in self.gaits:
            if abs(g.speed - speed) < 1e-9:
                return g
        i = int(np.searchsorted(speeds, speed))
        return interpolate(self.gaits[i - 1], self.gaits[i], speed)


# -- references over time ----------------------------------------------------------------------------
def _hermite(t0, t1, y0, y1, d0, d1, t):
    h = t1 - t0
    s = ((t - t0) / h)[..., None]
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    val = h00 * y0 + h10 * h[..., None] * d0 + h01 * y1 + h11 * h[..., None] * d1
    dh00, dh10, dh01, dh11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
    der = (dh00 * y0 + dh01 * y1) / h[..., None] + dh10 * d0 + dh11 * d1
    return val, der


@dataclass
class GaitSample:
    """References at the sampled times (first axis): what a whole-body controller tracks."""

    t: np.ndarray
    step: np.ndarray            # step index (even: left stance, odd: right stance)
    phase: np.ndarray           # time into the step / step time, in [0, 1)
    base_pos: np.ndarray        # (T, 3) m, world
    base_rpy: np.ndarray        # (T, 3) rad
    base_vel: np.ndarray        # (T, 3) m/s, world
    base_rpy_rate: np.ndarray   # (T, 3) rad/s
    q: np.ndarray               # (T, 10) leg joints, model order
    qd: np.ndarray              # (T, 10)
    tau: np.ndarray             # (T, 10) feed-forward torques, N m
    com: np.ndarray             # (T, 3)
    com_vel: np.ndarray         # (T, 3)
    points: np.ndarray          # (T, 6, 3) toe_l, heel_l, toe_r, heel_r, ankle_l, ankle_r
    point_vel: np.ndarray       # (T, 6, 3)
    forces: np.ndarray          # (T, 4, 3) toe_l, heel_l, toe_r, heel_r
    contact: np.ndarray         # (T, 4) bool


class GaitReference:
    """The stored step repeated, every other step mirrored, each moved forward by the step length.

    :meth:`sample` gives base, joint, CoM and foot references at any times (cubic Hermite between the
    nodes for positions, with the nodes' rates; linear for torques and forces; a point is in contact
    over an interval when it is at both of its nodes), e.g. at 1 kHz for a walker.
    """

    def __init__(self, gait: Gait):
        self.gait = gait
        n = gait.nodes
        self._t = n["t"]
        # extended points (toe/heel and ankles) mirror as (6, 3): swap l/r within toe/heel and ankles
        self._point_swap = np.array([2, 3, 0, 1, 5, 4])

    def _mirror_points6(self, p, shift=0.0):
        out = np.asarray(p)[..., self._point_swap, :] * np.array([1.0, -1.0, 1.0])
        out[..., 0] += shift
        return out

    def sample(self, times) -> GaitSample:
        g, nd = self.gait, self.gait.nodes
        t = np.atleast_1d(np.asarray(times, dtype=float))
        if np.any(t < 0):
            raise ValueError("reference times must be >= 0")
        step = np.floor(t / g.step_time + 1e-12).astype(int)
        tau_t = np.clip(t - step * g.step_time, 0.0, g.step_time)
        k = np.clip(np.searchsorted(self._t, tau_t, side="right") - 1, 0, len(self._t) - 2)
        t0, t1 = self._t[k], self._t[k + 1]
        x, xd = _hermite(t0, t1, nd["x"][k], nd["x"][k + 1], nd["xd"][k], nd["xd"][k + 1], tau_t)
        com, com_vel = _hermite(t0, t1, nd["com"][k], nd["com"][k + 1], nd["com_velocity"][k],
                                nd["com_velocity"][k + 1], tau_t)
        shp = (-1, 18)
        pts, pts_vel = _hermite(t0, t1, nd["points"][k].reshape(shp), nd["points"][k + 1].reshape(shp),
                                nd["point_velocities"][k].reshape(shp), nd["point_velocities"][k + 1].reshape(shp), tau_t)
        pts, pts_vel = pts.reshape(-1, 6, 3), pts_vel.reshape(-1, 6, 3)
        s = ((tau_t - t0) / (t1 - t0))[:, None]
        tau = (1 - s) * nd["tau"][k] + s * nd["tau"][k + 1]
        forces = ((1 - s) * nd["forces"][k].reshape(-1, 12) + s * nd["forces"][k + 1].reshape(-1, 12)).reshape(-1, 4, 3)
        # a point is in contact over an interval when it is at both ends (so a lifting or landing foot is
        # not); where that leaves no point down (no double support), the starting node's flags
        contact = nd["contact"][k] & nd["contact"][k + 1]
        none = ~contact.any(axis=1)
        contact[none] = nd["contact"][k[none]]
        shift = step * g.step_length
        odd = step % 2 == 1
        m = coordinate_matrix()
        x = np.where(odd[:, None], x @ m.T, x)
        xd = np.where(odd[:, None], xd @ m.T, xd)
        x[:, 0] += shift
        tau = np.where(odd[:, None], mirror_legs(tau), tau)
        com = np.where(odd[:, None], mirror_vectors(com), com)
        com[:, 0] += shift
        com_vel = np.where(odd[:, None], mirror_vectors(com_vel), com_vel)
        pts = np.where(odd[:, None, None], self._mirror_points6(pts), pts)
        pts[:, :, 0] += shift[:, None]
        pts_vel = np.where(odd[:, None, None], self._mirror_points6(pts_vel), pts_vel)
        forces = np.where(odd[:, None, None], mirror_points(forces), forces)
        contact = np.where(odd[:, None], contact[:, [2, 3, 0, 1]], contact)
        return GaitSample(t, step, tau_t / g.step_time, x[:, 0:3], x[:, 3:6], xd[:, 0:3], xd[:, 3:6], x[:, 6:16],
                          xd[:, 6:16], tau, com, com_vel, pts, pts_vel, forces, contact)

    def touchdowns(self, duration: float) -> list[tuple[float, str, np.ndarray]]:
        """(time, foot 'l'/'r', ankle position) of every touchdown within ``duration`` s: the contact
        schedule a step planner would see."""
        g = self.gait
        t_td = g.nodes["t"][g.n_single]
        out, step = [], 0
        while step * g.step_time + t_td <= duration + 1e-12:
            t = step * g.step_time + t_td
            foot = "r" if step % 2 == 0 else "l"
            ankle = self.sample([t]).points[0, 5 if foot == "r" else 4]
            out.append((float(t), foot, ankle))
            step += 1
        return out


__all__ = ["FORMAT", "Gait", "GaitFileError", "GaitLibrary", "GaitReference", "GaitSample", "LIBRARY_DIR",
           "VERSION", "expected_contacts", "interpolate", "validate"]
