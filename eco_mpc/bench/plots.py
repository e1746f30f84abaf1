"""PNG plots: energy-bench trajectories overlaid across controllers, and the push sweep's polar plot."""

from __future__ import annotations

import os
from collections import defaultdict
from pathlib import Path

import numpy as np

LEFT_KNEE = 3  # models.JOINT_NAMES index of knee_pitch_l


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


def _smooth(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1 or len(x) < n:
        return x
    return np.convolve(x, np.ones(n) / n, mode="same")


def energy_plots(rows, out_dir) -> list[Path]:
    """One PNG per speed command, five panels (mechanical power, cumulative energy from the settle time,
    left knee angle, left knee torque, base height minus its metered mean) overlaid across controllers,
    from each (controller, speed)'s representative run saved under runs/."""
    from eco_mpc.energy import power_terms
    from models.bruce_data import N_LEG

    out = Path(out_dir)
    reps = defaultdict(dict)
    for r in rows:
        if r.get("status") == "ok" and r.get("trajectory"):
            reps[float(r["speed_cmd"])].setdefault(r["controller"], r)
    plt = _pyplot()
    paths = []
    for speed in sorted(reps):
        fig, axes = plt.subplots(5, 1, figsize=(9, 12), sharex=True)
        for controller, r in reps[speed].items():
            npz = out / r["trajectory"] / "trajectory.npz"
            if not npz.exists():
                continue
            tr = np.load(npz)
            t = tr["t"]
            settle = float(r.get("settle_s") or 0.0)
            resistance = float(r.get("winding_resistance_ohm") or 0.2)
            p = power_terms(tr["tau"][:, :N_LEG], tr["qdot"][:, :N_LEG], resistance)[:, 0]
            window = t > settle
            dt = np.diff(t, prepend=t[0] - 0.001)
            energy = np.cumsum(np.where(window, p * dt, 0.0))
            z = tr["base_pos"][:, 2]
            z_mean = float(np.mean(z[window])) if np.any(window) else float(np.mean(z))
            axes[0].plot(t, _smooth(p, 50), label=controller, lw=1)
            axes[1].plot(t, energy, label=controller, lw=1)
            axes[2].plot(t, tr["q"][:, LEFT_KNEE], label=controller, lw=1)
            axes[3].plot(t, tr["tau"][:, LEFT_KNEE], label=controller, lw=1)
            axes[4].plot(t, (z - z_mean) * 1000.0, label=controller, lw=1)
            for ax in axes:
                ax.axvline(settle, color="0.6", lw=0.8, ls=":")
        labels = ("mech. power (W, 50 ms mean)", "energy from settle (J)", "left knee angle (rad)",
                  "left knee torque (N m)", "base height - mean (mm)")
        for ax, lab in zip(axes, labels):
            ax.set_ylabel(lab)
            ax.grid(alpha=0.3)
        axes[0].legend(loc="upper right", fontsize=8)
        axes[0].set_title(f"speed command {speed:g} m/s (dotted: end of settle)")
        axes[-1].set_xlabel("time (s)")
        fig.tight_layout()
        paths.append(_save(fig, out / f"energy_{speed:.2f}mps.png"))
        plt.close(fig)
    return paths


def push_polar_plot(summary, path) -> Path:
    """Largest force survived (min over timings) per direction, one line per pulse duration, LIP bound
    (as the force that delivers the capturable impulse over that duration) dashed; one panel per phase."""
    plt = _pyplot()
    path = Path(path)
    phases = sorted({e["phase"] for e in summary}) or [0.0]
    fig, axes = plt.subplots(1, len(phases), subplot_kw={"projection": "polar"}, figsize=(5.5 * len(phases), 5.5),
                             squeeze=False)
    for ax, ph in zip(axes[0], phases):
        entries = [e for e in summary if e["phase"] == ph]
        durations = sorted({e["duration_s"] for e in entries})
        for k, dur in enumerate(durations):
            es = sorted((e for e in entries if e["duration_s"] == dur), key=lambda e: e["direction_deg"])
            th = np.radians([e["direction_deg"] for e in es])
            f = np.array([np.nan if e["min_force_n"] is None else e["min_force_n"] for e in es])
            lip = np.array([np.nan if e["lip_force_n"] is None else e["lip_force_n"] for e in es])
            color = f"C{k % 10}"
            if len(th) > 1:
                th, f, lip = np.append(th, th[0]), np.append(f, f[0]), np.append(lip, lip[0])
            ax.plot(th, f, "o-", color=color, label=f"{dur:g} s")
            if np.any(np.isfinite(lip)):
                ax.plot(th, lip, "--", color=color, lw=1, label=f"LIP {dur:g} s")
        ax.set_theta_zero_location("N")  # forward up, left to the left
        ax.set_title(f"max force survived (N), phase {ph:g}")
        ax.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.15), fontsize=7)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)
    return path
