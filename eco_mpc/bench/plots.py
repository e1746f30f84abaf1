"""PNG plots: the energy bench's runs over time (every run, a spread band, falls marked) and across speed
commands (power and CoT, one line per controller), and the push sweep's polar plot."""

from __future__ import annotations

import os
from collections import defaultdict
from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    tmp = path.with_name(f".{path.stem}.tmp.png")
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)
    return path


def moving_mean(x: np.ndarray, n: int, centred: bool = False) -> np.ndarray:
    """Moving mean over ``n`` samples, over the samples there are at the edges, so that a series
    shorter than the window is smoothed too (by a window as long as the series). Trailing (each point
    the mean of itself and the n - 1 before it) unless ``centred``."""
    x = np.asarray(x, dtype=float)
    n = min(int(n), len(x))
    if n <= 1:
        return x
    c = np.concatenate([[0.0], np.cumsum(x)])
    i = np.arange(len(x))
    lo = np.maximum(i - (n // 2 if centred else n - 1), 0)
    hi = np.minimum(i + (n - n // 2 if centred else 1), len(x))
    return (c[hi] - c[lo]) / (hi - lo)


def _fell(row) -> bool:
    return row.get("fell") is True or str(row.get("fell")).lower() == "true"


def _load_series(out: Path, row) -> dict | None:
    path = out / str(row.get("series") or "")
    if not row.get("series") or not path.is_file():
        return None
    with np.load(path) as f:
        return {k: f[k] for k in f.files}


PANELS = (("p_mech", "mech. power (W, 50 ms mean)"), ("energy", "energy from settle (J)"),
          ("q_knee_l", "left knee angle (rad)"), ("tau_knee_l", "left knee torque (N m)"),
          ("base_z", "base height - metered mean (mm)"))


def _panel_values(series: dict, settle: float) -> dict:
    t = series["t"]
    dt = np.diff(t, prepend=t[0] - (t[1] - t[0] if len(t) > 1 else 0.01))
    window = t > settle
    z = series["base_z"]
    z_mean = float(np.mean(z[window])) if np.any(window) else float(np.mean(z))
    return {"p_mech": moving_mean(series["p_mech"], 5, centred=True),
            "energy": np.cumsum(np.where(window, series["p_mech"] * dt, 0.0)),
            "q_knee_l": series["q_knee_l"], "tau_knee_l": series["tau_knee_l"], "base_z": (z - z_mean) * 1000.0}


def _band(runs: list[tuple[np.ndarray, dict]], key: str):
    """(t, mean, std) over the runs still going at each sample (runs that fell end early)."""
    n = max(len(t) for t, _ in runs)
    t_long = next(t for t, _ in runs if len(t) == n)
    stack = np.full((len(runs), n), np.nan)
    for i, (t, v) in enumerate(runs):
        stack[i, :len(t)] = v[key]
    return t_long, np.nanmean(stack, axis=0), np.nanstd(stack, axis=0)


def energy_plots(rows, out_dir) -> list[Path]:
    """One PNG per speed command, five panels over time (mechanical power, cumulative energy from the
    settle time, left knee angle and torque, base height about its metered mean). Per controller every
    run is a thin line, their mean a thick one with a +-1 std band; an 'x' marks where a run fell."""
    out = Path(out_dir)
    groups = defaultdict(lambda: defaultdict(list))
    for r in rows:
        if r.get("status") != "ok":
            continue
        series = _load_series(out, r)
        if series is not None and len(series.get("t", ())) > 1:
            groups[float(r["speed_cmd"])][r["controller"]].append((r, series))
    plt = _pyplot()
    paths = []
    for speed in sorted(groups):
        fig, axes = plt.subplots(len(PANELS), 1, figsize=(9, 12), sharex=True)
        settle = 0.0
        for k, (controller, runs) in enumerate(groups[speed].items()):
            color = f"C{k % 10}"
            settle = float(runs[0][0].get("settle_s") or 0.0)
            values = [(s["t"], _panel_values(s, settle)) for _, s in runs]
            n_fell = sum(_fell(r) for r, _ in runs)
            label = f"{controller} ({len(runs)} runs" + (f", {n_fell} fell)" if n_fell else ")")
            for ax, (key, _) in zip(axes, PANELS):
                for (r, _), (t, v) in zip(runs, values):
                    ax.plot(t, v[key], color=color, lw=0.5, alpha=0.35)
                    if _fell(r):
                        ax.plot(t[-1], v[key][-1], "x", color=color, ms=8, mew=2)
                t, mean, std = _band(values, key)
                ax.plot(t, mean, color=color, lw=1.6, label=label if key == "p_mech" else None)
                if len(values) > 1:
                    ax.fill_between(t, mean - std, mean + std, color=color, alpha=0.2, lw=0)
        for ax, (_, lab) in zip(axes, PANELS):
            ax.axvline(settle, color="0.6", lw=0.8, ls=":")
            ax.set_ylabel(lab)
            ax.grid(alpha=0.3)
        axes[0].legend(loc="upper right", fontsize=8)
        axes[0].set_title(f"speed command {speed:g} m/s: every run, mean and +-1 std band; x = fell; "
                          f"dotted: end of settle", fontsize=10)
        axes[-1].set_xlabel("time (s)")
        fig.tight_layout()
        paths.append(_save(fig, out / f"energy_{speed:.2f}mps.png"))
        plt.close(fig)
    return paths


def energy_speed_plot(rows, path) -> Path | None:
    """Achieved speed, mechanical power and CoT against the speed command, one line per controller:
    mean +- std over the runs that walked to the end; the number of falls written beside each point."""
    from eco_mpc.bench.tables import group_energy, mean_std

    groups = group_energy(rows)
    if not groups:
        return None
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.5), sharex=True)
    keys = (("mean_speed_mps", "achieved speed (m/s)"), ("mech_power_w", "mech. power (W)"), ("cot", "CoT"))
    controllers = list(dict.fromkeys(c for c, _ in groups))
    for k, c in enumerate(controllers):
        speeds = sorted(v for cc, v in groups if cc == c)
        color = f"C{k % 10}"
        for ax, (key, _) in zip(axes, keys):
            xs, ms, ss = [], [], []
            for v in speeds:
                stats = mean_std(r.get(key) for r in groups[(c, v)]["ok"])
                if stats is not None:
                    xs.append(v)
                    ms.append(stats[0])
                    ss.append(stats[1])
            ax.errorbar(xs, ms, yerr=ss, fmt="o-", color=color, capsize=3, label=c)
            for v in speeds:  # falls and failures written along the bottom, one row per controller
                g = groups[(c, v)]
                if g["fell"] or g["failed"]:
                    text = f"{g['fell']} fell" + (f", {g['failed']} failed" if g["failed"] else "")
                    ax.annotate(text, (v, 0.03 + 0.05 * k), xycoords=ax.get_xaxis_transform(), ha="center",
                                fontsize=7, color=color)
    lo = min(v for _, v in groups)
    hi = max(v for _, v in groups)
    if hi - lo < 1e-9:
        for ax in axes:
            ax.set_xlim(lo - 0.05, hi + 0.05)
    x0, x1 = axes[0].get_xlim()
    axes[0].plot([x0, x1], [x0, x1], color="0.6", ls=":", lw=1, label="achieved = command")
    axes[0].set_xlim(x0, x1)
    for ax, (key, lab) in zip(axes, keys):
        ax.set_xlabel("speed command (m/s)")
        ax.set_ylabel(lab)
        if key != "mean_speed_mps":  # power and CoT from 0; a speed may be negative
            ax.set_ylim(bottom=0.0, top=max(ax.get_ylim()[1], 1e-3) * 1.15)
        if not any(len(c.lines[0].get_xdata()) for c in ax.containers):
            ax.text(0.5, 0.5, "no run reported it" + (" (all below 0.02 m/s)" if key == "cot" else ""),
                    transform=ax.transAxes, ha="center", va="center", color="gray")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("energy bench across speed commands: mean +- std over the runs that walked to the end "
                 "(CoT where the robot moved at least 0.02 m/s)", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    _save(fig, path)
    plt.close(fig)
    return path


def push_polar_plot(summary, path, controller: str | None = None, timings=None) -> Path:
    """Largest force survived (min over timings) per direction, one line per pulse duration, LIP bound
    (as the force that delivers the capturable impulse over that duration) dashed with open markers,
    so that a sweep of one direction shows it too; one panel per phase. The title names the
    controller, the pulse durations and the timings."""
    plt = _pyplot()
    path = Path(path)
    phases = sorted({e["phase"] for e in summary}) or [0.0]
    fig, axes = plt.subplots(1, len(phases), subplot_kw={"projection": "polar"}, figsize=(5.5 * len(phases), 6.0),
                             squeeze=False)
    all_durations = sorted({e["duration_s"] for e in summary})
    for ax, ph in zip(axes[0], phases):
        entries = [e for e in summary if e["phase"] == ph]
        for k, dur in enumerate(sorted({e["duration_s"] for e in entries})):
            es = sorted((e for e in entries if e["duration_s"] == dur), key=lambda e: e["direction_deg"])
            th = np.radians([e["direction_deg"] for e in es])
            f = np.array([np.nan if e["min_force_n"] is None else e["min_force_n"] for e in es])
            lip = np.array([np.nan if e["lip_force_n"] is None else e["lip_force_n"] for e in es])
            color = f"C{k % 10}"
            if len(th) > 1:
                th, f, lip = np.append(th, th[0]), np.append(f, f[0]), np.append(lip, lip[0])
            ax.plot(th, f, "o-", color=color, label=f"survived, {1000 * dur:g} ms")
            if np.any(np.isfinite(lip)):
                ax.plot(th, lip, "--", color=color, lw=1, marker="D", mfc="none", ms=6,
                        label=f"LIP bound, {1000 * dur:g} ms")
        ax.set_theta_zero_location("N")  # forward up, left to the left
        tops = [e[k] for e in entries for k in ("min_force_n", "lip_force_n") if e.get(k) is not None]
        ax.set_rlim(0, 1.12 * max(tops) if tops else None)
        ax.set_title(f"phase {100 * ph:g} % of single support", fontsize=9)
        ax.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.2), fontsize=7)
    who = controller or "controller"
    pulses = ", ".join(f"{1000 * d:g}" for d in all_durations) or "-"
    when = ", ".join(timings) if timings else "-"
    fig.suptitle(f"max force survived (N) by push direction (forward up, left to the left)\n"
                 f"{who}; pulses {pulses} ms; timing {when} (min over timings)", fontsize=10)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
    return path
