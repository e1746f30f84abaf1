"""Ship a distilled student in the package: ``rl_bridge/shipped/NAME/``.

    python -m rl_bridge.distill.ship RUN_DIR NAME [--checkpoint dagger_6.pt] [--acceptance rows.json]
        [--command "the distill command line"]

writes, from a finished :mod:`rl_bridge.distill.pipeline` run folder,

* ``policy.pt``: the checkpoint without its optimizer state (rsl_rl / ECO layout, what
  :func:`rl_bridge.policies.load_policy` reads), ``policy.jit`` (TorchScript) and ``policy.onnx``,
  both checked against the checkpoint's actions (:func:`rl_bridge.exporters.export_policy`);
* ``curves.json`` and ``curves.png``: the cloning loss per 100 steps over the stages (behaviour
  cloning, then each DAgger round), with each stage's samples and, where the run measured them,
  the bench rows;
* ``provenance.json``: the commit, the command, the run's config, its seeds, the samples used by each
  stage (every teacher label counts, DAgger rounds included), the wall time of each stage, the
  machine, and the acceptance rows given (``--acceptance``, as written by
  ``python -m benchmarks.student_acceptance ... --json``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path

from eco_mpc.provenance import git_commit
from rl_bridge.distill.dataset import write_json
from rl_bridge.policies import SHIPPED_DIR, SHIPPED_FILES

#: the fields every provenance.json holds
PROVENANCE_FIELDS = ("name", "commit", "command", "config", "seeds", "samples", "total_samples",
                     "teacher_labels", "wall_s", "total_wall_s", "machine", "checkpoint", "stages")


def machine() -> dict:
    """The machine a run was measured on: CPU, core count, OS, Python and the load average."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "os": platform.platform(), "python": platform.python_version(),
            "load_average_1m": round(os.getloadavg()[0], 2)}


def stages_of(progress: dict, final: str) -> list[str]:
    """The training stages that led to checkpoint ``final`` (e.g. 'dagger_3'), in order."""
    if final == "bc":
        return ["bc"]
    if not final.startswith("dagger_") or not final[7:].isdigit():
        raise ValueError(f"checkpoint {final!r} is not a stage of a distillation run (bc, dagger_N)")
    return ["bc"] + [f"dagger_{r}" for r in range(1, int(final[7:]) + 1)]


def provenance(run: Path, name: str, checkpoint: str, command: str, acceptance: list | None) -> dict:
    """provenance.json's content for shipping ``checkpoint`` of run folder ``run`` as ``name``."""
    config = json.loads((run / "config.json").read_text())
    progress = json.loads((run / "progress.json").read_text())
    final = Path(checkpoint).stem
    stages = stages_of(progress, final)
    samples = {s: int(progress["samples"][s]) for s in stages if s in progress["samples"]}
    wall = {k: float(v) for k, v in progress.get("wall_s", {}).items()
            if k in stages or k in (f"data_{s}" for s in stages)}
    return {"name": name, "commit": git_commit() or "unknown", "command": command, "config": config,
            "seeds": {"run": config["seed"], "episodes": "SeedSequence([run seed, stage, episode index])",
                      "acceptance": sorted({r["seed"] for r in acceptance}) if acceptance else []},
            "samples": samples, "total_samples": int(sum(samples.values())),
            "teacher_labels": int(sum(samples.values())), "wall_s": wall, "total_wall_s": float(sum(wall.values())),
            "machine": machine(), "checkpoint": Path(checkpoint).name, "stages": stages,
            "acceptance": acceptance or []}


def curves(run: Path, checkpoint: Path, progress: dict) -> dict:
    """The cloning loss per 100 steps over the stages, with the stages' boundaries and samples."""
    import torch

    state = torch.load(str(checkpoint), map_location="cpu", weights_only=True)
    losses = [float(x) for x in state.get("bc", {}).get("losses", [])]
    stages = stages_of(progress, checkpoint.stem)
    ends, n = {}, 0
    config = json.loads((run / "config.json").read_text())
    for s in stages:
        n += (config["bc_steps"] if s == "bc" else config["dagger_steps"]) // 100
        ends[s] = n
    return {"loss_every_100_steps": losses, "stage_end_index": ends,
            "samples": {s: progress["samples"].get(s) for s in stages},
            # eval.json is the run's last bench check: of this checkpoint only if it is the run's final one
            "eval": (json.loads((run / "eval.json").read_text())
                     if (run / "eval.json").exists() and progress.get("final") == checkpoint.name else None)}


def plot(curve: dict, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.semilogy(range(1, len(curve["loss_every_100_steps"]) + 1), curve["loss_every_100_steps"])
    for s, i in curve["stage_end_index"].items():
        ax.axvline(i, color="0.7", lw=0.8)
        ax.text(i, ax.get_ylim()[1], s, rotation=90, va="top", ha="right", fontsize=7)
    ax.set_xlabel("100 gradient steps")
    ax.set_ylabel("cloning loss (weighted MSE)")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def _run_observations(run: Path, count: int = 512, seed: int = 0):
    """``count`` observations the run's teacher data visited (what the policy will be run on)."""
    import numpy as np

    from rl_bridge.distill.dataset import load_dataset

    obs = load_dataset(run / "data" / "bc")["obs"]
    if len(obs) == 0:
        raise ValueError(f"{run}: the run holds no teacher data")
    return obs[np.random.default_rng(seed).choice(len(obs), min(count, len(obs)), replace=False)]


def export_checked(checkpoint: Path, fmt: str, out: Path, observations) -> dict:
    """Export ``checkpoint`` as ``fmt`` to ``out`` and check its actions on ``observations`` against the
    checkpoint's within RUNTIME_ATOL (the bench's states: a trained actor's float32 round-off on
    observations uniform in +-5, the export command's check, can pass 1e-5); a failing file is removed."""
    import numpy as np

    from rl_bridge.exporters import export_onnx, export_torchscript
    from rl_bridge.policies import RUNTIME_ATOL, CheckpointPolicy, load_policy

    (export_onnx if fmt == "onnx" else export_torchscript)(checkpoint, out)
    reference = CheckpointPolicy(checkpoint, runtime="torch")
    obs = np.asarray(observations, dtype=np.float64)
    diff = float(np.max(np.abs(load_policy(out, action_dim=None)(obs) - reference(obs))))
    if not diff <= RUNTIME_ATOL:
        out.unlink(missing_ok=True)
        raise ValueError(f"the {fmt} export of {checkpoint} differs from it by {diff:.3g} > {RUNTIME_ATOL:g} "
                         f"on the run's observations; nothing was written")
    return {"out": str(out), "format": fmt, "max_abs_diff": diff, "samples": len(obs)}


def ship(run: str | os.PathLike, name: str, checkpoint: str | None = None, command: str = "",
         acceptance: list | None = None, dest: str | os.PathLike | None = None) -> Path:
    """Write ``dest`` (default ``SHIPPED_DIR / name``) from run folder ``run``; return the folder."""
    import torch

    run = Path(run)
    progress = json.loads((run / "progress.json").read_text())
    src = run / (checkpoint or progress["final"])
    if not src.is_file():
        raise FileNotFoundError(f"{src}: no such checkpoint in the run folder")
    if not name.isidentifier():
        raise ValueError(f"policy name {name!r} must be a plain identifier (it is a folder and a --policy value)")
    out = Path(dest) if dest is not None else SHIPPED_DIR / name
    out.mkdir(parents=True, exist_ok=True)
    state = torch.load(str(src), map_location="cpu", weights_only=True)
    state.pop("optimizer_state_dict", None)  # training state; the shipped file is for running
    torch.save(state, out / SHIPPED_FILES["checkpoint"])
    exports = {fmt: export_checked(out / SHIPPED_FILES["checkpoint"], fmt, out / SHIPPED_FILES[fmt],
                                   _run_observations(run))
               for fmt in ("torchscript", "onnx")}
    curve = curves(run, src, progress)
    write_json(out / "curves.json", curve)
    plot(curve, out / "curves.png")
    prov = provenance(run, name, src.name, command, acceptance)
    prov["exports"] = {k: {"file": Path(v["out"]).name, "max_abs_diff": v["max_abs_diff"]} for k, v in exports.items()}
    write_json(out / "provenance.json", prov)
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="ship a distilled student in the package (rl_bridge/shipped/NAME)")
    p.add_argument("run", help="a finished eco-mpc distill run folder")
    p.add_argument("name", help="the policy's name (--policy NAME, policy:NAME)")
    p.add_argument("--checkpoint", help="checkpoint file in the run folder (default: the run's final one)")
    p.add_argument("--acceptance", help="rows written by benchmarks.student_acceptance --json")
    p.add_argument("--command", default="", help="the command line that produced the run")
    args = p.parse_args(argv)
    rows = json.loads(Path(args.acceptance).read_text()) if args.acceptance else None
    out = ship(args.run, args.name, args.checkpoint, args.command, rows)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
