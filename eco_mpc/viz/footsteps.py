"""Planned and actual footsteps of a run.

Actual footsteps come from the trajectory: a touchdown is a foot (toe or heel point) going from no contact
to contact and staying down for ``min_stance_s``; the footstep is the toe/heel midpoint on the floor and
its yaw the heel-to-toe direction, read ``min_stance_s`` after touchdown (the foot has settled by then).

Files a walker may leave in the run directory (both optional; footsteps.json wins if both exist):

* ``footsteps.json``: ``{"planned": [{"side": "l", "x": m, "y": m, "yaw": rad, "t": s}, ...],
  "actual": [...]}``; ``yaw`` and ``t`` may be left out, either list may be missing.
* ``plan.npz``: arrays ``planned`` (N, 3) of x, y, yaw (m, m, rad), ``planned_side`` (N,) of 'l'/'r' or
  0 (left)/1 (right), optional ``planned_t`` (N,) in s; the same with ``actual`` for actual steps.

An ``actual`` list in a file replaces the one computed from contacts.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SIDES = ("l", "r")


@dataclass(frozen=True)
class Footstep:
    """A foot placement: side 'l' or 'r', position x, y (m, world), yaw (rad), time t (s; nan if unknown)."""

    side: str
    x: float
    y: float
    yaw: float = 0.0
    t: float = float("nan")

    def __post_init__(self):
        if self.side not in SIDES:
            raise ValueError(f"Footstep.side={self.side!r} must be 'l' or 'r'")
        for name in ("x", "y", "yaw"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"Footstep.{name}={getattr(self, name)} must be finite")


def actual_footsteps(t: np.ndarray, contact: np.ndarray, points: np.ndarray,
                     min_stance_s: float = 0.05) -> list[Footstep]:
    """Touchdowns found in the contact flags.

    t (n,) s; contact (n, 4) bools in models.CONTACT_POINTS order (toe_l, heel_l, toe_r, heel_r);
    points (n, 4, 3) world positions of those points (m). A foot down at the first sample counts as a
    touchdown at t[0]. Steps are returned in time order.
    """
    if not (0.0 <= min_stance_s <= 1.0):
        raise ValueError(f"min_stance_s={min_stance_s} must be in [0, 1] s")
    t = np.asarray(t, dtype=float)
    contact = np.asarray(contact, dtype=bool)
    if contact.shape != (len(t), 4) or points.shape != (len(t), 4, 3):
        raise ValueError(f"contact {contact.shape} and points {points.shape} must be (n, 4) and (n, 4, 3), "
                         f"n = {len(t)}")
    steps = []
    for s, side in enumerate(SIDES):
        toe, heel = 2 * s, 2 * s + 1
        down = contact[:, toe] | contact[:, heel]
        k = 0
        n = len(t)
        while k < n:
            if down[k] and (k == 0 or not down[k - 1]):
                end = k
                while end + 1 < n and down[end + 1]:
                    end += 1
                # a stance that reaches the end of the record counts even if shorter than min_stance_s
                if t[end] - t[k] >= min_stance_s or end == n - 1:
                    j = min(int(np.searchsorted(t, t[k] + min_stance_s)), end)
                    p_toe, p_heel = points[j, toe], points[j, heel]
                    if np.all(np.isfinite(p_toe)) and np.all(np.isfinite(p_heel)):
                        mid = 0.5 * (p_toe + p_heel)
                        d = p_toe - p_heel
                        steps.append(Footstep(side, float(mid[0]), float(mid[1]),
                                              float(np.arctan2(d[1], d[0])), float(t[k])))
                k = end + 1
            else:
                k += 1
    return sorted(steps, key=lambda f: f.t)


def _from_records(records, source: str) -> list[Footstep]:
    if not isinstance(records, list):
        raise ValueError(f"{source}: expected a list of footsteps, got {type(records).__name__}")
    out = []
    for i, r in enumerate(records):
        if not isinstance(r, dict) or not {"side", "x", "y"} <= set(r):
            raise ValueError(f"{source}[{i}]: a footstep needs 'side', 'x', 'y' (and optionally 'yaw', 't')")
        side = {"left": "l", "right": "r"}.get(str(r["side"]), str(r["side"]))
        out.append(Footstep(side, float(r["x"]), float(r["y"]), float(r.get("yaw", 0.0)),
                            float(r.get("t", float("nan")))))
    return out


def _from_npz(f, key: str, source: str) -> list[Footstep] | None:
    if key not in f.files:
        return None
    xy_yaw = np.asarray(f[key], dtype=float).reshape(-1, 3)
    if f"{key}_side" not in f.files:
        raise ValueError(f"{source}: '{key}' needs '{key}_side'")
    sides = [("l" if str(s) in ("0", "l") else "r" if str(s) in ("1", "r") else str(s)) for s in f[f"{key}_side"]]
    if len(sides) != len(xy_yaw):
        raise ValueError(f"{source}: '{key}' has {len(xy_yaw)} rows, '{key}_side' {len(sides)}")
    times = np.asarray(f[f"{key}_t"], dtype=float) if f"{key}_t" in f.files else np.full(len(sides), np.nan)
    return [Footstep(s, *row, t) for s, row, t in zip(sides, xy_yaw, times)]


def load_footstep_files(run_dir) -> tuple[list[Footstep], list[Footstep] | None]:
    """(planned, actual or None) from footsteps.json or plan.npz in ``run_dir``; ([], None) if neither."""
    p = Path(run_dir)
    fj, fn = p / "footsteps.json", p / "plan.npz"
    if fj.is_file():
        try:
            data = json.loads(fj.read_text())
        except json.JSONDecodeError as exc:
            raise ValueError(f"malformed {fj}: {exc}") from exc
        if not isinstance(data, dict):
            raise ValueError(f"{fj}: expected an object with 'planned' and/or 'actual'")
        planned = _from_records(data.get("planned", []), f"{fj}:planned")
        actual = _from_records(data["actual"], f"{fj}:actual") if "actual" in data else None
        return planned, actual
    if fn.is_file():
        with np.load(fn) as f:
            return _from_npz(f, "planned", str(fn)) or [], _from_npz(f, "actual", str(fn))
    return [], None
