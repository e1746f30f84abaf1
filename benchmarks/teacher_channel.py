"""How well the MPC teacher walks in the student's action channel.

Runs teacher-only episodes of :func:`rl_bridge.distill.rollout.run_episode` and prints, per episode,
whether the teacher fell, when, and how far it went; then how many of them ran their whole duration.
``--channel torque`` is the walker's own torques every 1 kHz tick, ``eco_pd`` its hold action held
10 ms through ECO's PD (``--lead``: the hold action's lead, 0 the first tick's exact target;
``--noise``: Gaussian noise on the executed action, in action units, the size of a student's error).

    python -m benchmarks.teacher_channel --channel eco_pd --noise 0.15 --seconds 6
"""

from __future__ import annotations

import argparse
import os
import time

from eco_mpc.report import library_output_to_stderr
from rl_bridge.distill.labels import HOLD_LEAD_S

#: (episode seed, forward speed m/s) of the episodes, the same for every setting
EPISODES = ((1, 0.10), (2, 0.15), (3, 0.20), (4, 0.25), (5, 0.05), (6, 0.15))


def main(argv=None) -> int:
    from rl_bridge.distill.pipeline import scaled_randomization
    from rl_bridge.distill.rollout import EpisodeSpec, run_episode
    from rl_bridge.distill.teacher import TeacherConfig

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--channel", choices=("torque", "eco_pd"), default="eco_pd")
    p.add_argument("--noise", type=float, default=0.0, help="std of the executed action's noise (eco_pd)")
    p.add_argument("--lead", type=float, default=HOLD_LEAD_S, help="the hold action's lead, s (eco_pd)")
    p.add_argument("--seconds", type=float, default=6.0)
    p.add_argument("--randomization-scale", type=float, default=0.0, help="Table II ranges (0: none)")
    p.add_argument("--disturbances", action="store_true", help="Table II pushes and velocity kicks")
    args = p.parse_args(argv)
    rand = scaled_randomization(args.randomization_scale) if args.randomization_scale > 0 else None
    print(f"load average {os.getloadavg()[0]:.2f}; channel {args.channel}, noise {args.noise}, lead "
          f"{args.lead * 1e3:.1f} ms, randomization {args.randomization_scale}, disturbances {args.disturbances}")
    walked = 0
    for seed, v in EPISODES:
        t0 = time.perf_counter()
        spec = EpisodeSpec(seed=seed, command=(v, 0.0, 0.0), duration_s=args.seconds, randomize=rand is not None,
                           disturbances=args.disturbances, teacher_channel=args.channel, teacher_noise=args.noise,
                           hold_lead_s=args.lead)
        with library_output_to_stderr():
            m = run_episode(spec, TeacherConfig(), rand)["meta"]
        walked += not m["fell"]
        state = f"fell at {m['duration_s']:.2f} s" if m["fell"] else f"walked {m['duration_s']:.1f} s"
        print(f"seed {seed} {v:.2f} m/s: {state}, {m['distance_m']:.2f} m ({time.perf_counter() - t0:.1f} s wall)",
              flush=True)
    print(f"walked {walked} / {len(EPISODES)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
