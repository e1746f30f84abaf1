"""The fault matrix's report: ``faults.md`` (survival rate per cell, controllers side by side, with the
mean speed error and power of the runs that survived) and heat maps of the same three figures."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from eco_mpc.bench.faults import cell_label
from eco_mpc.bench.results import atomic_write_text
from eco_mpc.bench.tables import _is_true, _num, mean_std

#: the three figures per cell: key, title, colour map, number format
METRICS = (("survival", "survival rate", "RdYlGn", "{:.0%}"),
           ("speed_error", "mean speed error (m/s)", "RdBu_r", "{:+.3f}"),
           ("power", "mean mech. power (W)", "viridis", "{:.2f}"))


def cell_stats(rows) -> dict:
    """{(controller, cell_index): {'runs', 'survived', 'failed', 'fall_times', 'speed_error', 'power'}};
    speed error and power are means over the runs that survived, failed runs (errors) count in none."""
    groups = defaultdict(list)
    for r in rows:
        groups[(r["controller"], int(r["cell_index"]))].append(r)
    out = {}
    for key, rs in groups.items():
        ok = [r for r in rs if r.get("status") == "ok"]
        alive = [r for r in ok if _is_true(r.get("survived"))]
        se, pw = mean_std(r.get("speed_error_mps") for r in alive), mean_std(r.get("mech_power_w") for r in alive)
        out[key] = {"runs": len(ok), "survived": len(alive), "failed": len(rs) - len(ok),
                    "fall_times": sorted(t for t in (_num(r.get("fall_time_s")) for r in ok if r not in alive)
                                         if t is not None),
                    "survival": len(alive) / len(ok) if ok else None,
                    "speed_error": se[0] if se else None, "power": pw[0] if pw else None}
    return out


def _fmt(v, spec: str) -> str:
    return "n/a" if v is None else spec.format(v)


def fault_markdown(rows, cells, controllers, speed: float, duration_s: float, settle_s: float, seeds) -> str:
    stats = cell_stats(rows)
    lines = ["# Fault matrix", "",
             f"Controllers {', '.join(controllers)}; forward command {speed:g} m/s unless the cell sets the speed; "
             f"{duration_s:g} s per run, metered from {settle_s:g} s; seeds {', '.join(str(s) for s in seeds)}. "
             "Survived: runs without a fall (the bench's fall rule) to the end; the fall times follow. "
             "Speed error: forward speed along the path minus the command, and power: mean absolute "
             "mechanical power, both means over the runs that survived, from the ground truth.", "",
             "| cell | " + " | ".join(f"{c} survived | {c} speed error (m/s) | {c} power (W)" for c in controllers)
             + " |", "|---|" + "---|---|---|" * len(controllers)]
    for i, cell in enumerate(cells):
        cols = []
        for c in controllers:
            st = stats.get((c, i))
            if st is None:
                cols += ["not run", "", ""]
                continue
            surv = f"{st['survived']}/{st['runs']}"
            if st["fall_times"]:
                surv += " (fell at " + ", ".join(f"{t:.2f}" for t in st["fall_times"]) + " s)"
            if st["failed"]:
                surv += f", {st['failed']} failed"
            cols += [surv, _fmt(st["speed_error"], "{:+.3f}"), _fmt(st["power"], "{:.2f}")]
        lines.append(f"| {cell_label(cell)} | " + " | ".join(cols) + " |")
    bad = [r for r in rows if r.get("status") != "ok" or not _is_true(r.get("survived"))]
    if bad:
        lines += ["", "## Falls and failures", "", "| controller | cell | seed | time (s) | reason |",
                  "|---|---|---|---|---|"]
        for r in sorted(bad, key=lambda r: (r["controller"], int(r["cell_index"]), int(r["seed"]))):
            reason = r.get("error") if r.get("status") != "ok" else r.get("fall_reason")
            t = _num(r.get("fall_time_s"))
            lines.append(f"| {r['controller']} | {r['cell']} | {r['seed']} | {'' if t is None else f'{t:.2f}'} | "
                         f"{reason or ''} |")
    return "\n".join(lines) + "\n"


def _layout(cells) -> tuple[list[str], list[list[tuple[int, str]]], tuple[str, str] | None]:
    """(row labels, per row the (cell index, column label) of its cells, the two axis names when the
    cells form a two-axis grid). Cells that vary the same axes share a row; a two-axis product
    becomes a grid of the first axis's values (rows) by the second's (columns)."""
    names = [tuple(a for a, _ in c) for c in cells]
    pairs = [n for n in names if len(n) == 2]
    if pairs and len(set(pairs)) == 1 and len(pairs) >= 4:
        a, b = pairs[0]
        va = sorted({dict(c)[a] for c, n in zip(cells, names) if n == (a, b)})
        vb = sorted({dict(c)[b] for c, n in zip(cells, names) if n == (a, b)})
        index = {(dict(c)[a], dict(c)[b]): i for i, (c, n) in enumerate(zip(cells, names)) if n == (a, b)}
        rows = [[(index[(x, y)], f"{y:g}") if (x, y) in index else (-1, "") for y in vb] for x in va]
        return [f"{a}={x:g}" for x in va], rows, (a, b)
    labels, rows = [], []
    for i, (c, n) in enumerate(zip(cells, names)):
        label = "nominal" if not n else " + ".join(n)
        if label not in labels:
            labels.append(label)
            rows.append([])
        col = "" if not c else "/".join(f"{v:g}" for _, v in c)
        rows[labels.index(label)].append((i, col))
    return labels, rows, None


def fault_heatmaps(rows, cells, controllers, out_dir) -> list[Path]:
    """One PNG per figure (survival, speed error, power): a panel per controller, a row per axis
    (its values across), each square annotated; grey where the cell has no value."""
    from eco_mpc.bench.plots import _pyplot, _save

    stats = cell_stats(rows)
    labels, layout, grid = _layout(cells)
    width = max(len(r) for r in layout)
    plt = _pyplot()
    paths = []
    for key, title, cmap, spec in METRICS:
        values = np.full((len(controllers), len(labels), width), np.nan)
        for k, c in enumerate(controllers):
            for i, row in enumerate(layout):
                for j, (cell, _) in enumerate(row):
                    v = (stats.get((c, cell)) or {}).get(key) if cell >= 0 else None
                    if v is not None:
                        values[k, i, j] = v
        finite = values[np.isfinite(values)]
        if key == "survival":
            vmin, vmax = 0.0, 1.0
        elif key == "speed_error":
            lim = max(float(np.max(np.abs(finite))) if finite.size else 0.0, 0.01)
            vmin, vmax = -lim, lim
        else:
            vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
        fig, axes = plt.subplots(1, len(controllers), figsize=(0.9 * width * len(controllers) + 3.5,
                                                               0.42 * len(labels) + 1.4),
                                 squeeze=False, sharey=True, layout="constrained")
        cm = plt.get_cmap(cmap).with_extremes(bad="0.88")
        norm = plt.Normalize(vmin, vmax)
        for k, (ax, c) in enumerate(zip(axes[0], controllers)):
            im = ax.imshow(np.ma.masked_invalid(values[k]), cmap=cm, norm=norm, aspect="auto")
            for i, row in enumerate(layout):
                for j, (cell, col) in enumerate(row):
                    v = values[k, i, j]
                    text = spec.format(v) if np.isfinite(v) else "n/a"
                    if col and not grid:
                        text = f"{col}\n{text}"
                    if cell >= 0:
                        r, g, b, _ = cm(norm(v)) if np.isfinite(v) else (0.88, 0.88, 0.88, 1.0)
                        dark = 0.299 * r + 0.587 * g + 0.114 * b < 0.5
                        ax.text(j, i, text, ha="center", va="center", fontsize=7, color="white" if dark else "black")
            if k == 0:
                ax.set_yticks(range(len(labels)), [lab.replace(" + ", " +\n") for lab in labels], fontsize=8)
            if grid:
                ax.set_xticks(range(width), [col for _, col in layout[0]], fontsize=8)
                ax.set_xlabel(grid[1])
            else:
                ax.set_xticks([])
            ax.set_title(c, fontsize=9)
        fig.colorbar(im, ax=list(axes[0]), shrink=0.9, label=title)
        fig.suptitle(f"fault matrix: {title}", fontsize=10)
        paths.append(_save(fig, Path(out_dir) / f"faults_{key}.png"))
        plt.close(fig)
    return paths


def write_fault_report(rows, cells, controllers, out_dir, speed: float, duration_s: float, settle_s: float,
                       seeds) -> list[Path]:
    out = Path(out_dir)
    md = out / "faults.md"
    atomic_write_text(md, fault_markdown(rows, cells, controllers, speed, duration_s, settle_s, seeds))
    return [md, *fault_heatmaps(rows, cells, controllers, out)]
