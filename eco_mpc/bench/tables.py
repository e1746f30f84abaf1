"""Markdown tables: the energy bench in the shape of the ECO paper's Table IV (mean +- std over runs of
achieved speed and mean absolute mechanical power per controller and speed command), plus the other
meters; the push sweep per direction and duration (minimum over the lift-off timings) beside the LIP
bound."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from eco_mpc.bench.results import atomic_write_text


def _num(v):
    if v is None or v == "":
        return None
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if np.isfinite(x) else None


def _is_true(v) -> bool:
    return v is True or str(v).lower() == "true"


def mean_std(values) -> tuple[float, float] | None:
    """Mean and sample standard deviation (ddof 1; 0 for one value) of the non-missing values."""
    xs = [x for x in (_num(v) for v in values) if x is not None]
    if not xs:
        return None
    return float(np.mean(xs)), float(np.std(xs, ddof=1)) if len(xs) > 1 else 0.0


def _fmt(ms, digits: int, unit: str = "") -> str:
    if ms is None:
        return "n/a"
    return f"{ms[0]:.{digits}f} ± {ms[1]:.{digits}f}{unit}"


def group_energy(rows) -> dict:
    """{(controller, speed): {'ok': rows walked to the end, 'fell': n, 'failed': n}} in row order."""
    groups = defaultdict(lambda: {"ok": [], "fell": 0, "failed": 0})
    for r in rows:
        g = groups[(r["controller"], float(r["speed_cmd"]))]
        if r.get("status") != "ok":
            g["failed"] += 1
        elif _is_true(r.get("fell")):
            g["fell"] += 1
        else:
            g["ok"].append(r)
    return groups


def energy_markdown(rows) -> str:
    groups = group_energy(rows)
    controllers = list(dict.fromkeys(c for c, _ in groups))
    speeds = sorted({v for _, v in groups})
    lines = ["# Energy benchmark", "",
             "Mean ± std over the runs that walked to the end (no fall, no error); speed is the achieved "
             "mean forward speed over the metered window, power the mean absolute mechanical power "
             "sum |tau qdot| over the 10 leg joints.", "",
             "| controller | " + " | ".join(f"{v:g} m/s" for v in speeds) + " |",
             "|---|" + "---|" * len(speeds)]
    for c in controllers:
        cells = []
        for v in speeds:
            g = groups.get((c, v))
            if g is None or not g["ok"]:
                cells.append("n/a" if g is None else f"no run ok ({g['fell']} fell, {g['failed']} failed)")
                continue
            sp = mean_std(r.get("mean_speed_mps") for r in g["ok"])
            pw = mean_std(r.get("mech_power_w") for r in g["ok"])
            cells.append(f"{_fmt(sp, 3, ' m/s')}, {_fmt(pw, 2, ' W')}")
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    lines += ["", "## All meters", "",
              "CoT = P_mech / (m g v_achieved); J/m = P_mech / v_achieved; electrical = sum [tau_m w_m]+ + "
              "R i_m^2, of which Joule = sum R i_m^2.", "",
              "| controller | speed cmd | runs ok / fell / failed | CoT | J/m | positive W | motor W | "
              "electrical W | Joule W | steps |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for c in controllers:
        for v in speeds:
            g = groups.get((c, v))
            if g is None:
                continue
            ok = g["ok"]

            def col(key, digits):
                return _fmt(mean_std(r.get(key) for r in ok), digits)

            lines.append(f"| {c} | {v:g} | {len(ok)} / {g['fell']} / {g['failed']} | {col('cot', 3)} | "
                         f"{col('energy_per_m_j', 2)} | {col('positive_power_w', 2)} | {col('motor_power_w', 2)} | "
                         f"{col('electrical_power_w', 2)} | {col('joule_power_w', 2)} | {col('steps', 1)} |")
    failures = [r for r in rows if r.get("status") != "ok" or _is_true(r.get("fell"))]
    if failures:
        lines += ["", "## Falls and failures", "", "| controller | speed cmd | run | seed | reason |",
                  "|---|---|---|---|---|"]
        for r in failures:
            reason = r.get("error") or r.get("fall_reason") or ""
            lines.append(f"| {r['controller']} | {float(r['speed_cmd']):g} | {r['run']} | {r['seed']} | {reason} |")
    return "\n".join(lines) + "\n"


def write_energy_markdown(rows, path) -> Path:
    atomic_write_text(Path(path), energy_markdown(rows))
    return Path(path)


def push_summary(rows) -> list[dict]:
    """Per (direction, duration, phase): the minimum over timings of the largest force survived.

    A timing whose case failed (no walking, no lift-off, error) is listed with its reason and takes no
    part in the minimum; the LIP bound and the side label are those of the timing at the minimum.
    """
    groups = defaultdict(list)
    for r in rows:
        groups[(float(r["direction_deg"]), float(r["duration_s"]), float(r["phase"]))].append(r)
    out = []
    for (d, dur, ph), rs in sorted(groups.items()):
        ok = [r for r in rs if r.get("status") == "ok" and _num(r.get("max_force_n")) is not None]
        per_timing = {r["timing"]: (_num(r.get("max_force_n")) if r.get("status") == "ok" else None) for r in rs}
        entry = {"direction_deg": d, "duration_s": dur, "phase": ph, "per_timing": per_timing,
                 "failures": {r["timing"]: r.get("error") for r in rs if r.get("status") != "ok"}}
        if ok:
            best = min(ok, key=lambda r: (_num(r["max_force_n"]), r["timing"]))
            f = _num(best["max_force_n"])
            entry.update({"min_force_n": f, "impulse_ns": f * dur, "timing_at_min": best["timing"],
                          "side": best.get("side"), "at_max_force": _is_true(best.get("at_max_force")),
                          "lip_impulse_ns": _num(best.get("lip_impulse_ns")),
                          "lip_force_n": _num(best.get("lip_force_n"))})
        else:
            entry.update({"min_force_n": None, "impulse_ns": None, "timing_at_min": None, "side": None,
                          "at_max_force": False, "lip_impulse_ns": None, "lip_force_n": None})
        out.append(entry)
    return out


def push_markdown(rows, summary) -> str:
    timings = list(dict.fromkeys(r["timing"] for r in rows))
    controllers = sorted({r["controller"] for r in rows})
    lines = ["# Push sweep", "",
             f"Controller: {', '.join(controllers)}. Force pulses on the pelvis, direction in the heading "
             "frame (0 deg forward, 90 deg left). Largest force survived (bisection), the minimum over the "
             "timings; J = F x duration. LIP bound: capturable impulse of the LIP (at most two steps, no foot "
             "crossing; planners.capturability) for that direction, stance side, phase and measured step time, "
             "and the force that gives it over the pulse duration. '>=' marks a case that "
             "survived the largest force tried.", "",
             "| direction (deg) | duration (s) | phase | " + " | ".join(f"F {t} (N)" for t in timings)
             + " | min F (N) | J (N s) | side at min | LIP J (N s) | LIP F (N) |",
             "|---|---|---|" + "---|" * len(timings) + "---|---|---|---|---|"]
    for e in summary:
        cells = []
        for t in timings:
            v = e["per_timing"].get(t)
            cells.append("failed" if t in e["failures"] else ("" if v is None else f"{v:g}"))
        mark = ">=" if e["at_max_force"] else ""
        fmin = "n/a" if e["min_force_n"] is None else f"{mark}{e['min_force_n']:g}"
        j = "n/a" if e["impulse_ns"] is None else f"{e['impulse_ns']:.3f}"
        lj = "n/a" if e["lip_impulse_ns"] is None else f"{e['lip_impulse_ns']:.3f}"
        lf = "n/a" if e["lip_force_n"] is None else f"{e['lip_force_n']:.1f}"
        lines.append(f"| {e['direction_deg']:g} | {e['duration_s']:g} | {e['phase']:g} | " + " | ".join(cells)
                     + f" | {fmin} | {j} | {e['side'] or ''} | {lj} | {lf} |")
    failed = [r for r in rows if r.get("status") != "ok"]
    if failed:
        lines += ["", "## Failed cases", "", "| direction (deg) | duration (s) | timing | phase | reason |",
                  "|---|---|---|---|---|"]
        for r in failed:
            lines.append(f"| {float(r['direction_deg']):g} | {float(r['duration_s']):g} | {r['timing']} | "
                         f"{float(r['phase']):g} | {r.get('error')} |")
    return "\n".join(lines) + "\n"


def write_push_markdown(rows, summary, path) -> Path:
    atomic_write_text(Path(path), push_markdown(rows, summary))
    return Path(path)
