"""``eco-mpc distill --teacher mpc --out DIR``: teacher data, behaviour cloning and DAgger rounds.

Resumable: rerun the same command to continue an interrupted run (finished stages are skipped, a
collection continues from its shards, a training from its last checkpoint). See
:mod:`rl_bridge.distill.pipeline` for the stages and the files.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from rl_bridge.distill.pipeline import TEACHERS, DistillConfig


def _pair(text: str) -> tuple[float, float]:
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a value or low,high, got {text!r}") from None
    if len(v) == 1:
        return v[0], v[0]
    if len(v) != 2:
        raise argparse.ArgumentTypeError(f"expected a value or low,high, got {text!r}")
    return v[0], v[1]


def add_distill_command(subparsers) -> None:
    d = DistillConfig()
    p = subparsers.add_parser("distill", help="distill a teacher into an ECO policy: behaviour cloning, then "
                                              "DAgger (resumable)")
    p.add_argument("--teacher", choices=TEACHERS, default=d.teacher,
                   help="mpc: the walker, privileged (oracle estimator), its steps locked to the ECO clock")
    p.add_argument("--out", required=True, help="run folder: data/, bc.pt, dagger_N.pt, progress.json, eval.json")
    p.add_argument("--bc-samples", type=int, default=d.bc_samples, help="teacher-driven labels (10 ms each)")
    p.add_argument("--bc-steps", type=int, default=d.bc_steps, help="behaviour-cloning gradient steps")
    p.add_argument("--dagger-rounds", type=int, default=d.dagger_rounds)
    p.add_argument("--dagger-samples", type=int, default=d.dagger_samples, help="labels per DAgger round")
    p.add_argument("--dagger-steps", type=int, default=d.dagger_steps, help="gradient steps per DAgger round")
    p.add_argument("--beta-min", type=float, default=d.beta_min,
                   help="floor of the teacher's chance per policy step in the DAgger rounds")
    p.add_argument("--beta0", type=float, default=d.beta0,
                   help="round 1's chance per policy step that the teacher drives (halved each round)")
    p.add_argument("--bc-weight", type=float, default=d.bc_weight, help="share of teacher data in DAgger batches")
    p.add_argument("--mirror-fraction", type=float, default=d.mirror_fraction, help="mirrored share of each batch")
    p.add_argument("--episode-s", type=float, default=d.episode_s)
    p.add_argument("--vx", type=_pair, default=d.vx, help="forward command range, m/s")
    p.add_argument("--vy", type=_pair, default=d.vy, help="lateral command range; a negative low as --vy=-0.05,0.05")
    p.add_argument("--yaw-rate", type=_pair, default=d.yaw_rate, help="yaw-rate command range, rad/s")
    p.add_argument("--randomization-scale", type=float, default=d.randomization_scale,
                   help="Table II ranges shrunk about their neutral values (1: the paper's)")
    p.add_argument("--no-randomize", action="store_true", help="no Table II draws, no observation noise")
    p.add_argument("--no-disturbances", action="store_true", help="no pushes and velocity kicks")
    p.add_argument("--swing-apex", type=float, default=d.swing_apex_m, help="the teacher's swing clearance, m")
    p.add_argument("--teacher-channel", choices=("torque", "eco_pd"), default=d.teacher_channel,
                   help="how the teacher drives when it acts: torque (its own torques every tick, labels fitted "
                        "over each hold) or eco_pd (its hold action through ECO's PD, as the student acts)")
    p.add_argument("--teacher-noise", type=float, default=d.teacher_noise,
                   help="eco_pd only: std of Gaussian noise on the teacher's executed action (DART), action units")
    p.add_argument("--loss-weighting", choices=("action", "torque"), default=d.loss_weighting,
                   help="per-joint weights of the cloning loss: action (equal) or torque ((Kp * 0.25)^2, the "
                        "squared torque error)")
    p.add_argument("--workers", type=int, default=d.workers, help="collection processes (0: in this process)")
    p.add_argument("--eval-s", type=float, default=d.eval_s, help="bench check of the final student, s (0: none)")
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--overwrite", action="store_true", help="delete a run already in --out first")
    p.set_defaults(func=cmd_distill)


def config_from_args(args) -> DistillConfig:
    return DistillConfig(teacher=args.teacher, bc_samples=args.bc_samples, bc_steps=args.bc_steps,
                         dagger_rounds=args.dagger_rounds, dagger_samples=args.dagger_samples,
                         dagger_steps=args.dagger_steps, beta0=args.beta0, beta_min=args.beta_min,
                         bc_weight=args.bc_weight,
                         mirror_fraction=args.mirror_fraction, episode_s=args.episode_s, vx=args.vx, vy=args.vy,
                         yaw_rate=args.yaw_rate, randomize=not args.no_randomize,
                         randomization_scale=args.randomization_scale, disturbances=not args.no_disturbances,
                         swing_apex_m=args.swing_apex, teacher_channel=args.teacher_channel,
                         teacher_noise=args.teacher_noise, loss_weighting=args.loss_weighting,
                         workers=args.workers, eval_s=args.eval_s, seed=args.seed)


def cmd_distill(args) -> int:
    from eco_mpc.report import library_output_to_stderr
    from rl_bridge.distill.pipeline import run

    cfg = config_from_args(args)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out {out} is a file, not a folder")
    if args.overwrite and out.is_dir() and (out / "config.json").exists():
        shutil.rmtree(out)
    try:
        with library_output_to_stderr():
            progress = run(cfg, out, log=lambda line: print(line, file=sys.stderr, flush=True))
    except KeyboardInterrupt:
        print(f"eco-mpc distill: interrupted; rerun the same command to continue in {out}", file=sys.stderr)
        return 130
    print(json.dumps(progress))
    return 0
