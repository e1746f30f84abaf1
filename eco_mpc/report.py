"""Run summaries as people read them, and the command-tracking figures the CLI adds to a walk's summary.

:func:`summary_lines` prints tick statistics in microseconds (rounded), the lateral speed (the
verdict's, along the instantaneous left axis) whenever vy was commanded, the yaw rate in rad/s (the
unit of the command) whenever a yaw rate was commanded, CoT only where the robot moved at least
:data:`eco_mpc.energy.MIN_TRANSPORT_SPEED`, and a note when the metering window was clamped. :func:`library_output_to_stderr` keeps library log lines (Warp's
module-load messages, for one) off stdout, where the one JSON line of ``--json`` goes.
"""

from __future__ import annotations

import contextlib
import math
import os
import sys

import numpy as np

# summary keys printed, in order; dict-valued timing keys (``*_ms``) are shown in microseconds
KEYS = ("controller", "fell", "fall_reason", "fall_time_s", "duration_s", "sim_time_s", "window_start_s",
        "mean_speed_mps", "mean_lateral_speed_mps", "lateral_drift_m", "mean_yaw_rate_radps", "yaw_drift_deg",
        "mech_power_w", "positive_power_w", "motor_power_w", "cot", "energy_per_m_j", "base_height_m", "steps",
        "qp_failures", "wbc_tick_ms", "controller_tick_ms", "inference_us_mean", "inference_us_max",
        "real_time_factor", "mass_kg", "seed", "privileged")
# keys of a controller's own statistics (filed under the summary's ``controller_stats``)
CONTROLLER_KEYS = frozenset(("steps", "qp_failures", "wbc_tick_ms", "controller_tick_ms", "inference_us_mean",
                             "inference_us_max"))


def _yaw(quat_wxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = (quat_wxyz[:, i] for i in range(4))
    return np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def command_tracking(trajectory: dict, window_start_s: float) -> dict:
    """Mean yaw rate (rad/s) over [window_start_s, end] of a recorded trajectory; None where the window
    holds no samples. (The lateral speed is the verdict's ``mean_lateral_speed_mps``, metered every
    tick by :class:`eco_mpc.verdict.PathMeter`.)"""
    t = np.asarray(trajectory.get("t", ()))
    k0 = int(np.searchsorted(t, window_start_s - 1e-9)) if len(t) else 0
    if len(t) < 2 or k0 >= len(t) - 1:
        return {"mean_yaw_rate_radps": None}
    yaw = _yaw(np.asarray(trajectory["base_quat"], dtype=float))
    return {"mean_yaw_rate_radps": float((yaw[-1] - yaw[k0]) / float(t[-1] - t[k0]))}


def _ticks_us(stats: dict) -> str:
    """{'n', 'median', 'p99', 'max'} in ms -> 'median 185 us, p99 351 us, max 2494 us (2000 ticks)'."""
    parts = []
    for key in ("median", "p99", "max"):
        v = stats.get(key)
        if isinstance(v, (int, float)) and math.isfinite(v):
            parts.append(f"{key} {round(1000.0 * v):d} us")
    n = stats.get("n")
    return ", ".join(parts) + (f" ({n} ticks)" if n is not None else "") if parts else "none recorded"


def _value(v) -> str:
    if isinstance(v, bool) or not isinstance(v, float):
        return str(v)
    return f"{v:.4g}"


def summary_lines(summary: dict) -> list[str]:
    """The human-readable lines of a run summary (two-space indented ``name value``)."""
    command = summary.get("command") or {}
    lines = []
    stats = summary.get("controller_stats") or {}
    for k in KEYS:
        v = stats.get(k) if k in CONTROLLER_KEYS else summary.get(k)
        if k == "mean_lateral_speed_mps" and not command.get("vy"):
            continue
        if k == "mean_yaw_rate_radps" and not command.get("yaw_rate"):
            continue
        if k == "cot" and v is None and summary.get("mean_speed_mps") is not None:
            from eco_mpc.energy import MIN_TRANSPORT_SPEED

            lines.append(f"  {k:24s} n/a (mean speed below {MIN_TRANSPORT_SPEED:g} m/s)")
            continue
        if v is None:
            continue
        if k.endswith("_tick_ms") and isinstance(v, dict):
            lines.append(f"  {k[:-3] + '_us':24s} {_ticks_us(v)}")
        elif k.startswith("inference_us"):
            lines.append(f"  {'policy_' + k:24s} {round(v):d}")
        elif k == "mean_lateral_speed_mps":
            lines.append(f"  {k:24s} {_value(v)} (commanded {command['vy']:g} m/s)")
        elif k == "mean_yaw_rate_radps":
            lines.append(f"  {k:24s} {_value(v)} (commanded {command['yaw_rate']:g} rad/s)")
        elif k == "window_start_s" and summary.get("window_clamped_from_s") is not None:
            lines.append(f"  {k:24s} {_value(v)} (clamped from {summary['window_clamped_from_s']:g} s to half "
                         f"of the {summary['duration_s']:g} s run)")
        else:
            lines.append(f"  {k:24s} {_value(v)}")
    est = summary.get("estimation")
    if est:
        parts = [f"{est.get('estimator')}"]
        for key, unit, scale, fmt in (("base_vel_xy_mps_rms", "m/s", 1.0, ".4f"), ("base_height_m_rms", "m", 1.0, ".3f"),
                                      ("tilt_deg_rms", "deg", 1.0, ".2f")):
            if est.get(key) is not None:
                parts.append(f"{key[:-4]} {est[key] * scale:{fmt}} {unit} rms")
        lines.append(f"  {'estimation':24s} " + ", ".join(parts))
    return lines


@contextlib.contextmanager
def library_output_to_stderr():
    """Send everything written to stdout inside the block, by Python or by C code through file
    descriptor 1, to stderr instead."""
    sys.stdout.flush()
    saved = None
    try:
        fd_out, fd_err = sys.__stdout__.fileno(), sys.__stderr__.fileno()
        saved = os.dup(fd_out)
        os.dup2(fd_err, fd_out)
    except (AttributeError, OSError, ValueError):
        saved = None
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        sys.stderr.flush()
        if saved is not None:
            os.dup2(saved, fd_out)
            os.close(saved)
