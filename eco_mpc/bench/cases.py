"""Bench cases: frozen parameter sets with a stable id (hash of the parameters) and derived seeds."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field


def canonical_json(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def case_id(params: dict) -> str:
    """16 hex digits of the SHA-256 of the canonical JSON of ``params``: equal parameters, equal id."""
    return hashlib.sha256(canonical_json(params).encode()).hexdigest()[:16]


def seed_for_run(base_seed: int, run: int) -> int:
    """Seed of run ``run``: a hash of (base_seed, run), in [0, 2**31), the same for every controller and
    speed so that controllers meet the same initial perturbations."""
    if run < 0:
        raise ValueError(f"run index {run} must be >= 0")
    digest = hashlib.sha256(f"eco-mpc-bench:{int(base_seed)}:{int(run)}".encode()).digest()
    return int.from_bytes(digest[:4], "little") & 0x7FFFFFFF


@dataclass(frozen=True)
class BenchSetup:
    """What every case of a sweep shares: plant and actuator sections and controller options, as the
    plain dicts of the YAML config (built into typed configs inside the worker).

    ``runtimes``: (spec, runtime) pairs, the policy runtime chosen once in the parent for each
    'policy:' spec whose options leave it at 'auto', so that every worker and every probe runs the same
    one. They are not part of the case id: runtimes give the same actions within 1e-5."""

    sim: dict = field(default_factory=dict)
    actuator: dict | None = None
    controller_options: dict = field(default_factory=dict)
    runtimes: tuple = ()

    def params(self) -> dict:
        return {"sim": self.sim, "actuator": self.actuator, "controller_options": self.controller_options}

    def options_for(self, spec: str) -> dict:
        """The controller options for ``spec``, with the parent's runtime choice for a policy."""
        options = dict(self.controller_options)
        runtime = dict(self.runtimes).get(spec)
        if runtime is not None and options.get("runtime", "auto") == "auto":
            options["runtime"] = runtime
        return options


@dataclass(frozen=True)
class EnergyCase:
    """One metered walk: ``settle_s + duration_s`` seconds at ``speed`` m/s, metered after settle_s."""

    controller: str
    speed: float
    run: int
    seed: int
    duration_s: float
    settle_s: float
    save_trajectory: bool = False
    setup: BenchSetup = field(default_factory=BenchSetup)

    def params(self) -> dict:
        d = {k: v for k, v in dataclasses.asdict(self).items() if k not in ("setup", "save_trajectory")}
        d.update(self.setup.params())
        return d

    @property
    def id(self) -> str:
        return case_id({"kind": "energy", **self.params()})

    def sort_key(self) -> tuple:
        return (self.controller, self.speed, self.run)


@dataclass(frozen=True)
class PushCase:
    """One push case: a direction (deg, heading frame), a pulse duration, a timing ('left' / 'right':
    at that foot's lift-off; 'double_stance': at the settle time) and a phase of single support."""

    controller: str
    direction_deg: float
    duration_s: float
    timing: str
    phase: float
    speed: float
    seed: int
    settle_s: float
    survive_s: float
    max_force_n: float
    resolution_n: float
    max_wait_s: float
    setup: BenchSetup = field(default_factory=BenchSetup)

    def __post_init__(self):
        if self.timing not in TIMINGS:
            raise ValueError(f"timing {self.timing!r} is not one of {TIMINGS}")
        if not (0.0 <= self.phase < 1.0):
            raise ValueError(f"phase={self.phase} must be in [0, 1) (fraction of single support)")
        if not (0.0 < self.duration_s <= 2.0):
            raise ValueError(f"push duration {self.duration_s} s is outside (0, 2]")
        if not (0.0 < self.survive_s <= 30.0):
            raise ValueError(f"survive_s={self.survive_s} is outside (0, 30]")

    def params(self) -> dict:
        d = {k: v for k, v in dataclasses.asdict(self).items() if k != "setup"}
        d.update(self.setup.params())
        return d

    @property
    def id(self) -> str:
        return case_id({"kind": "push", **self.params()})

    def sort_key(self) -> tuple:
        return (self.controller, self.direction_deg, self.duration_s, self.timing, self.phase)


TIMINGS = ("left", "right", "double_stance")


def energy_grid(controllers, speeds, runs: int, duration_s: float, settle_s: float, base_seed: int = 0,
                setup: BenchSetup | None = None) -> list[EnergyCase]:
    """controllers x speeds x runs; run 0 of each (controller, speed) keeps its trajectory for the plots."""
    if runs < 1:
        raise ValueError(f"--runs {runs} must be >= 1")
    if not controllers or not speeds:
        raise ValueError("the energy bench needs at least one controller and one speed")
    setup = setup or BenchSetup()
    return [EnergyCase(c, float(v), r, seed_for_run(base_seed, r), float(duration_s), float(settle_s),
                       save_trajectory=(r == 0), setup=setup)
            for c in controllers for v in speeds for r in range(runs)]


def push_grid(controller: str, n_directions: int, durations, timings, phases, speed: float, seed: int,
              settle_s: float, survive_s: float, max_force_n: float, resolution_n: float, max_wait_s: float,
              setup: BenchSetup | None = None) -> list[PushCase]:
    """Directions at 360/n steps from 0 (forward) x durations x timings x phases (fractions)."""
    if not (1 <= n_directions <= 360):
        raise ValueError(f"--directions {n_directions} must be in [1, 360]")
    setup = setup or BenchSetup()
    dirs = [round(360.0 * k / n_directions, 6) for k in range(n_directions)]
    return [PushCase(controller, d, float(dur), t, float(ph), float(speed), int(seed), float(settle_s),
                     float(survive_s), float(max_force_n), float(resolution_n), float(max_wait_s), setup)
            for d in dirs for dur in durations for t in timings for ph in phases]
